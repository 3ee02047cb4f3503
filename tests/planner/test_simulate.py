"""Grasp simulation: the FCL conventions it relies on, its conservative distance bounds,
and the validated SDH spray grasp of examples/URDF_NOTES.md."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from planner import collision as col
from planner.problem.model import Part, PlacedPart
from planner.sampling.samplers import ApproachPose
from planner.problem.obstacles import Obstacles, sphere_cover, surface_samples
from planner.closing.simulate import Settings, Simulator

from .workspace import problem_of, spray_problem, verified_wrist


def pose(rotation=np.eye(3), translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def make_part(kind: str, dims, origin=np.eye(4)) -> Part:
    geometry = {"box": lambda: col.box(dims), "cylinder": lambda: col.cylinder(*dims),
                "sphere": lambda: col.sphere(*dims)}[kind]()
    radius = (0.5 * float(np.linalg.norm(dims)) if kind == "box"
              else math.hypot(dims[0], dims[1] / 2) if kind == "cylinder" else dims[0])
    return Part("link", kind, tuple(dims), origin, geometry, origin[:3, 3].copy(), radius, min(dims))


# ---- FCL conventions the simulation relies on ---------------------------------------

PAIRS = [("box", (0.02, 0.02, 0.0865), "cylinder", (0.018, 0.095)),
         ("box", (0.02, 0.02, 0.0685), "box", (0.01, 0.025, 0.06)),
         ("cylinder", (0.01, 0.02), "cylinder", (0.045, 0.2)),
         ("box", (0.02, 0.015, 0.06), "sphere", (0.03,))]


@pytest.mark.parametrize("a_kind,a_dims,b_kind,b_dims", PAIRS)
def test_fcl_distance_is_the_gap_and_zero_on_overlap(a_kind, a_dims, b_kind, b_dims):
    """Separated along x by ``gap``: FCL's distance is the gap (world nearest points
    that far apart); overlapping: 0.0, no points, and collide says so."""
    a, b = make_part(a_kind, a_dims), make_part(b_kind, b_dims)
    extent_a = a_dims[0] if a_kind != "box" else a_dims[0] / 2
    extent_b = b_dims[0] if b_kind != "box" else b_dims[0] / 2
    frame = pose(Rotation.from_euler("xyz", [20, -30, 40], degrees=True).as_matrix(), (0.3, -0.1, 0.2))
    fixed = col.collision_object(b.geometry, frame)
    for gap in (0.02, 0.003, 0.0004):
        moved = col.collision_object(a.geometry, frame @ pose(translation=(-(extent_a + extent_b + gap), 0, 0)))
        near = col.nearest_points(moved, fixed)
        assert near.distance == pytest.approx(gap, abs=1e-5)       # GJK on curved shapes: ~3e-6
        assert np.linalg.norm(near.point_b - near.point_a) == pytest.approx(near.distance, abs=1e-9)
        assert not col.collide(moved, fixed)
    inside = col.collision_object(a.geometry, frame @ pose(translation=(-(extent_a + extent_b - 0.002), 0, 0)))
    near = col.nearest_points(inside, fixed)
    assert near.distance == 0.0 and near.point_a is None and col.collide(inside, fixed)


def test_fcl_touching_conventions_handled_by_the_simulation():
    """Exactly touching: a box face on a cylinder is not a collision but has distance
    0.0 (the simulation counts it as clearance 0); box faces on box faces collide with
    depth 0 (the simulation counts that as touching, not penetrating)."""
    box, cyl = col.box((0.02, 0.015, 0.06)), col.cylinder(0.04, 0.1)
    on_cylinder = col.collision_object(box, pose(translation=(0, 0.04 + 0.0075, 0)))
    assert not col.collide(on_cylinder, col.collision_object(cyl))
    assert col.nearest_points(on_cylinder, col.collision_object(cyl)).distance == 0.0
    cube = col.box((0.02, 0.02, 0.02))
    a, b = col.collision_object(cube), col.collision_object(cube, pose(translation=(0.02, 0, 0)))
    assert col.collide(a, b)
    assert np.all(col.penetrating_contacts(a, b).depths <= 1e-12)


def test_lower_bounds_never_exceed_the_true_distance():
    """The clearance bounds that let the simulation skip FCL are conservative: the
    sphere covers contain the parts' surfaces and the obstacle distances are exact."""
    rng = np.random.default_rng(5)
    simulator = Simulator(spray_problem())
    obstacles = simulator.objects
    for part in simulator.parts:   # every surface point lies in some sphere of the cover
        centres, radii = sphere_cover(part)
        surface = surface_samples(part, 0.002)
        covered = (np.linalg.norm(surface[:, None] - centres[None], axis=2) <= radii[None] + 1e-12).any(axis=1)
        assert covered.all(), part.link
    for trial in range(150):
        i = int(rng.integers(len(simulator.parts)))
        part = simulator.parts[i]
        link_pose = pose(Rotation.random(random_state=trial).as_matrix(),
                         rng.uniform((-0.08, -0.08, 0.15), (0.08, 0.08, 0.35)))
        bound = simulator.lower_bounds([i], {part.link: link_pose}, obstacles)[0]
        obj = col.collision_object(part.geometry, link_pose @ part.origin)
        for k, placed in enumerate(obstacles.placed):
            d = col.nearest_points(obj, placed.obj).distance
            assert bound[k] <= d + 1e-9, (part.link, placed.part.link)


def test_surface_samples_lie_on_the_part():
    for part in (make_part("box", (0.02, 0.015, 0.06)), make_part("cylinder", (0.01, 0.02)),
                 make_part("sphere", (0.03,))):
        points = surface_samples(part)
        placed = PlacedPart(part, part.origin, col.collision_object(part.geometry), part.center)
        d = Obstacles([placed], ["link"], [True]).distances(points)[:, 0]
        assert np.abs(d).max() < 1e-9 and len(points) > 50


# ---- the validated spray grasp ------------------------------------------------------

@pytest.fixture(scope="module")
def simulator() -> Simulator:
    return Simulator(spray_problem())


@pytest.fixture(scope="module")
def choice():
    return spray_problem().choices[0]


def placement(choice, wrist):
    return wrist @ spray_problem().hand.subconfigurations[choice.main].grasp_frame


def test_a_wrist_that_is_not_rigid_is_refused(simulator, choice):
    """The hand's FCL objects are posed without a check of their own (forward kinematics
    of a rigid wrist is rigid), so the wrist itself is checked."""
    scaled = verified_wrist().copy()
    scaled[:3, :3] *= 1.01
    with pytest.raises(ValueError, match="rigid"):
        simulator.close_from(choice, scaled)
    assert simulator.close_from(choice, verified_wrist()).ok


def test_verified_pose_closes_into_the_notes_contacts(simulator, choice):
    """URDF_NOTES: at the verified wrist the proximals end 0.4 mm off the neck at 0 rad;
    they close on past 0 until they touch (0.4 mm at a ~70 mm arm is ~0.006 rad), the
    distals reach 1.2 rad, finger 2's distal stops on the trigger's front face x = 0.05."""
    sim = simulator.close_from(choice, verified_wrist())
    assert sim.ok, sim.reason
    q = sim.joints
    for proximal, distal in (("sdh_thumb_2_joint", "sdh_thumb_3_joint"), ("sdh_finger_12_joint", "sdh_finger_13_joint")):
        assert 0.0 < q[proximal] < 0.03 and sim.stops[proximal] == proximal.replace("_joint", "_link")
        assert q[distal] == pytest.approx(1.2)
    assert q["sdh_finger_22_joint"] == pytest.approx(0.0, abs=0.03)
    assert q["sdh_finger_23_joint"] == pytest.approx(1.555, abs=0.02)
    assert sim.stops["sdh_finger_23_joint"] == "sdh_finger_23_link"
    threshold = simulator.settings.contact_threshold
    assert all(0.0 <= c.gap <= threshold for c in sim.contacts)
    hook = [c for c in sim.contacts if c.hand_link == "sdh_finger_23_link"]
    assert hook and all(c.object_link == "trigger_link" for c in hook)
    for c in hook:
        assert c.point[0] == pytest.approx(0.05, abs=1e-6) and c.normal == pytest.approx((-1, 0, 0), abs=0.05)
        assert "BottleTriggerRegion" in c.regions
    neck = {c.hand_link for c in sim.contacts if c.object_link == "base_link" and "BottleHandleRegion" in c.regions}
    assert neck == {"sdh_thumb_2_link", "sdh_finger_12_link", "sdh_finger_22_link"}
    for c in sim.contacts:
        if c.object_link == "base_link":   # on the neck surface, pushing toward its axis
            assert math.hypot(c.point[0], c.point[1]) == pytest.approx(0.018, abs=1e-6)
            assert c.normal[:2] == pytest.approx(-c.point[:2] / 0.018, abs=1e-3)
    cone = spray_problem().object.region("BottleSprayConeRegion")
    assert simulator.intersecting_links(cone.placed, sim.hand_poses) == []


def test_approach_ends_at_a_free_placement(simulator, choice):
    approach = ApproachPose(0, placement(choice, verified_wrist()), 0.05, 0.0, (0, 0, 0))
    sim = simulator.simulate(choice, approach)
    assert sim.ok and sim.approach == 0.0
    assert sim.wrist_pose == pytest.approx(verified_wrist())
    assert {c.hand_link for c in sim.contacts} == {"sdh_thumb_2_link", "sdh_finger_12_link",
                                                   "sdh_finger_22_link", "sdh_finger_23_link"}


def test_approach_stops_at_first_contact(simulator, choice):
    """A placement 4 cm deeper (+x) than the verified one: the open hand meets the neck
    first and stops within the tolerance of it, without penetrating."""
    deeper = verified_wrist()
    deeper[0, 3] += 0.04
    approach = ApproachPose(0, placement(choice, deeper), 0.05, 0.0, (0, 0, 0))
    sim = simulator.simulate(choice, approach)
    assert sim.ok, sim.reason
    assert -0.04 < sim.approach < -0.005
    opened = simulator.place(choice, approach.at(sim.approach))
    objects = [(col.collision_object(p.geometry, opened[p.link] @ p.origin), o.obj)
               for p in simulator.parts for o in simulator.objects.placed]
    gaps = [col.nearest_points(a, b).distance for a, b in objects]
    assert min(gaps) <= simulator.settings.tolerance + 2e-5         # touching (GJK: 1e-5) ...
    deepest = max((col.penetrating_contacts(a, b).depths.max(initial=0.0) for a, b in objects), default=0.0)
    assert deepest <= simulator.settings.tolerance                  # ... not inside


def test_approach_backs_off_a_start_in_collision(simulator, choice):
    """Grasp frame on the neck axis but the wrist 6 cm deep: with no room behind the
    placement (back = 0) the start collides, and the hand backs off until free."""
    deep = verified_wrist()
    deep[0, 3] += 0.06
    approach = ApproachPose(0, placement(choice, deep), 0.0, 0.0, (0, 0, 0))
    sim = simulator.simulate(choice, approach)
    assert sim.ok, sim.reason
    assert sim.approach < -0.02


def test_a_touching_proximal_stops_only_its_own_joint(simulator, choice):
    """The hand 2 mm toward bottle +y (the fingers toward the neck): finger 2's proximal
    meets the neck before its close value and stops there, while its distal joint goes
    on (GraspIt-style)."""
    shifted = verified_wrist()
    shifted[1, 3] += 0.002
    sim = simulator.close_from(choice, shifted)
    assert sim.ok, sim.reason
    assert sim.stops["sdh_finger_22_joint"] == "sdh_finger_22_link"
    assert sim.stops["sdh_finger_23_joint"] != "sdh_finger_22_link"
    assert sim.joints["sdh_finger_22_joint"] < -0.01
    assert sim.joints["sdh_finger_23_joint"] > 1.0


def test_queries_per_grasp_stay_small(choice):
    simulator = Simulator(spray_problem())
    approach = ApproachPose(0, placement(choice, verified_wrist()), 0.05, 0.0, (0, 0, 0))
    simulator.simulate(choice, approach)
    assert simulator.counts["queries"] < 120 and simulator.counts["objects"] < 60


def test_gripper_jaws_close_on_the_mug_each_to_contact():
    """The parallel gripper from above the mug, 3 mm off centre: the right jaw (a mimic
    joint) stops on the body on its own, the left goes on to the other side."""
    problem = problem_of("mug", "mug.gripper_carry_mug")
    (choice,) = problem.choices
    simulator = Simulator(problem, Settings())
    wrist = pose(np.diag([1.0, -1.0, -1.0]), (0.0, -0.003, 0.17))   # approach -z, palm 2 cm above the rim
    sim = simulator.close_from(choice, wrist)
    assert sim.ok, sim.reason
    jaws = {c.hand_link for c in sim.contacts}
    assert jaws == {"left_finger_link", "right_finger_link"}
    q = sim.joints
    # gap 0.10 - q_left - q_right = the 0.08 body; the offset shares it unevenly
    assert q["left_finger_joint"] + q["right_finger_joint"] == pytest.approx(0.02, abs=1e-3)
    assert abs(q["left_finger_joint"] - q["right_finger_joint"]) == pytest.approx(0.006, abs=1e-3)


def test_fcl_box_and_cylinder_against_a_region_cone():
    """Forbidden virtual regions are checked with FCL collide of hand elements against
    the region's shape: a phalanx box or knuckle cylinder inside, across the surface
    of, or just outside the spray cone."""
    cone = spray_problem().object.region("BottleSprayConeRegion").placed.obj
    apex = np.array([0.08, 0.0, 0.315])
    for geometry in (col.box((0.02, 0.02, 0.0685)), col.cylinder(0.01, 0.02)):
        inside = col.collision_object(geometry, pose(translation=apex + (0.2, 0, 0)))
        across = col.collision_object(geometry, pose(translation=apex + (0.2, 0.08 + 0.005, 0)))
        outside = col.collision_object(geometry, pose(translation=apex + (0.2, 0.08 + 0.02, 0)))
        behind = col.collision_object(geometry, pose(translation=apex - (0.02, 0, 0)))
        assert col.collide(inside, cone) and col.collide(across, cone)
        assert not col.collide(outside, cone) and not col.collide(behind, cone)


def test_approach_gives_up_when_it_cannot_back_off(choice):
    simulator = Simulator(spray_problem(), Settings(max_backoff=0.01))
    deep = verified_wrist()
    deep[0, 3] += 0.06
    approach = ApproachPose(0, placement(choice, deep), 0.0, 0.0, (0, 0, 0))
    sim = simulator.simulate(choice, approach)
    assert not sim.ok and "in collision even 0.01 m" in sim.reason
