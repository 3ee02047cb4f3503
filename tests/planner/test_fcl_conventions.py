"""Pins python-fcl's conventions on this machine and shows that
planner.collision normalises them.

The raw FCL behaviour is read through collision's private ``_fcl_*``
helpers, so this file needs no ``import fcl`` (collision is the only module
that imports it) and pins exactly what the wrapper relies on.  If python-fcl
changes one of these conventions, the ``test_raw_*`` tests fail first.
"""

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from planner import collision as col
from planner.contacts import geometry as cg

ICOSPHERE = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
# Icosphere faces lie up to ~0.01 m inside the unit sphere, and a facet's
# closest point may sit a few centimetres off the true sphere's one.
MESH_TOLERANCE = 0.05


def make(kind):
    return {
        "sphere": lambda: col.sphere(1.0),
        "box": lambda: col.box((2.0, 2.0, 2.0)),
        "cylinder": lambda: col.cylinder(1.0, 2.0),
        "cone": lambda: col.cone(1.0, 2.0),
        "mesh": lambda: col.mesh(ICOSPHERE.vertices, ICOSPHERE.faces),
    }[kind]()


def pose(rotation=np.eye(3), translation=(0.0, 0.0, 0.0)):
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


FRAME = pose(Rotation.from_euler("xyz", [30, -50, 70], degrees=True).as_matrix(), (4.0, -2.0, 7.0))


def overlapping_pair(kind_a, kind_b, gap=-0.2):
    """a and b touching along the x axis of FRAME, each with unit extent along
    x, overlapping by -gap; every FCL result is checked against FRAME's x."""
    a = col.collision_object(make(kind_a), FRAME)
    b = col.collision_object(make(kind_b), FRAME @ pose(translation=(2.0 + gap, 0.0, 0.0)))
    return a, b, FRAME[:3, 0]


# (a, b, does FCL's raw contact normal point from o1 to o2?)
CONTACT_PAIRS = [
    ("sphere", "sphere", True),
    ("box", "sphere", True),
    ("cylinder", "box", True),
    ("mesh", "mesh", True),
    ("mesh", "sphere", True),
    ("mesh", "box", True),
    ("sphere", "mesh", False),  # shape-mesh: FCL flips the normal
    ("box", "mesh", False),
    ("cylinder", "mesh", False),
]


@pytest.mark.parametrize("kind_a,kind_b,o1_to_o2", CONTACT_PAIRS)
def test_raw_fcl_contact_normal_direction(kind_a, kind_b, o1_to_o2):
    a, b, a_to_b = overlapping_pair(kind_a, kind_b)
    _, normals, _ = col._fcl_contacts(a, b, 64)
    assert len(normals) > 0
    along = normals @ a_to_b
    if o1_to_o2:
        assert np.all(along > 0.5)
    else:
        assert np.all(along < -0.5)


def test_raw_sphere_mesh_depths_are_negative_and_per_triangle():
    a, b, _ = overlapping_pair("sphere", "mesh")
    points, _, depths = col._fcl_contacts(a, b, 64)
    assert len(depths) > 1  # one contact per intersecting triangle
    assert np.all(depths <= 0.0)
    assert len(np.unique(np.round(points, 6), axis=0)) > 1


@pytest.mark.parametrize("kind_a,kind_b", [(a, b) for a, b, _ in CONTACT_PAIRS])
def test_wrapper_contact_normals_point_from_a_to_b(kind_a, kind_b):
    a, b, a_to_b = overlapping_pair(kind_a, kind_b)
    contacts = col.penetrating_contacts(a, b)
    assert len(contacts.normals) > 0
    np.testing.assert_allclose(np.linalg.norm(contacts.normals, axis=1), 1.0)
    assert np.all(contacts.normals @ a_to_b > 0.5)
    assert np.all(contacts.depths >= 0.0)
    assert contacts.exact == (kind_a != "mesh" and kind_b != "mesh")
    # Swapping the arguments reverses the normals.
    swapped = col.penetrating_contacts(b, a)
    assert np.all(swapped.normals @ a_to_b < -0.5)


@pytest.mark.parametrize("ball", ["sphere", "mesh"])
@pytest.mark.parametrize("cone_first", [True, False])
def test_wrapper_cone_contact_normals(ball, cone_first):
    # A unit sphere pressed 0.1 m into the cone's slanted side.
    slant = np.array([2.0, 0.0, 1.0]) / np.sqrt(5.0)  # outward, for radius 1, length 2
    centre = np.array([0.5, 0.0, 0.0]) + 0.9 * slant
    cone = col.collision_object(make("cone"), FRAME)
    other = col.collision_object(make(ball), FRAME @ pose(translation=centre))
    out_of_cone = FRAME[:3, :3] @ slant
    if cone_first:
        normals = col.penetrating_contacts(cone, other).normals
    else:
        normals = -col.penetrating_contacts(other, cone).normals
    assert len(normals) > 0
    assert np.all(normals @ out_of_cone > 0.8)


def test_exact_contacts_of_primitives():
    a, b, a_to_b = overlapping_pair("sphere", "sphere")
    contacts = col.penetrating_contacts(a, b)
    np.testing.assert_allclose(contacts.normals, [a_to_b], atol=1e-9)
    np.testing.assert_allclose(contacts.depths, [0.2], atol=1e-9)
    np.testing.assert_allclose(contacts.points, [FRAME[:3, 3] + 0.9 * a_to_b], atol=1e-9)


def test_no_contacts_when_apart():
    a, b, _ = overlapping_pair("box", "mesh", gap=0.5)
    contacts = col.penetrating_contacts(a, b)
    assert contacts.points.shape == (0, 3) and contacts.normals.shape == (0, 3)
    assert not col.collide(a, b)


# Separated pairs with distinct poses, so world and local frames differ.
POSE_A = pose(Rotation.from_euler("xyz", [10, 20, 30], degrees=True).as_matrix(), (1.0, 2.0, 3.0))
POSE_B = pose(Rotation.from_euler("xyz", [-40, 5, 70], degrees=True).as_matrix(), (4.0, -1.0, 5.0))


def separated_pair(kind_a, kind_b):
    """a and b (sphere or mesh sphere, unit radius) apart; their true closest
    points in world coordinates."""
    a = col.collision_object(make(kind_a), POSE_A)
    b = col.collision_object(make(kind_b), POSE_B)
    centre_a, centre_b = POSE_A[:3, 3], POSE_B[:3, 3]
    u = (centre_b - centre_a) / np.linalg.norm(centre_b - centre_a)
    return a, b, centre_a + u, centre_b - u


def local(pose_, point):
    return pose_[:3, :3].T @ (point - pose_[:3, 3])


def world(pose_, point):
    return pose_[:3, :3] @ point + pose_[:3, 3]


# (a, b, frame FCL reports nearest points in, whether FCL swaps them)
NEAREST_PAIRS = [
    ("sphere", "sphere", "world", False),
    ("mesh", "mesh", "world", False),
    ("mesh", "sphere", "local", False),
    ("sphere", "mesh", "local", True),
]


@pytest.mark.parametrize("kind_a,kind_b,frame,swapped", NEAREST_PAIRS)
def test_raw_fcl_nearest_point_frames_for_spheres(kind_a, kind_b, frame, swapped):
    a, b, world_a, world_b = separated_pair(kind_a, kind_b)
    _, p1, p2 = col._fcl_nearest_points(a, b)
    if frame == "world":
        expected = (world_a, world_b)
    else:
        expected = (local(POSE_A, world_a), local(POSE_B, world_b))
    if swapped:
        expected = expected[::-1]
    np.testing.assert_allclose(p1, expected[0], atol=MESH_TOLERANCE)
    np.testing.assert_allclose(p2, expected[1], atol=MESH_TOLERANCE)


OFF_SIDE = np.array([3.0, 0.0, -0.5])  # unit sphere centre beside a shape, in its frame


def closest_on_shape(kind):
    """Closest point (shape frame) of ``make(kind)`` to OFF_SIDE, analytically;
    for a convex shape it is also the shape's nearest point to the sphere."""
    query = OFF_SIDE[None]
    surface = {
        "sphere": lambda: cg.sphere_surface(1.0, query),
        "mesh": lambda: cg.sphere_surface(1.0, query),  # the icosphere, roughly
        "box": lambda: cg.box_surface((2.0, 2.0, 2.0), query),
        "cylinder": lambda: cg.cylinder_surface(1.0, 2.0, query),
        "cone": lambda: cg.cone_surface(1.0, 2.0, query),
    }[kind]()
    return surface.points[0]


def on_ball(shape_point):
    """The unit sphere's nearest point to ``shape_point`` (shape frame)."""
    u = shape_point - OFF_SIDE
    return OFF_SIDE + u / np.linalg.norm(u)


@pytest.mark.parametrize("shape_kind,ball_kind,shape_first,swapped", [
    ("box", "sphere", True, False),
    ("cylinder", "sphere", True, False),
    ("cone", "sphere", True, False),
    ("box", "mesh", False, False),      # mesh-shape: world, except spheres
    ("cylinder", "mesh", False, False),
    ("cone", "mesh", False, False),
    ("box", "mesh", True, True),        # shape-mesh: world, swapped
    ("cylinder", "mesh", True, True),
    ("cone", "mesh", True, True),
])
def test_raw_fcl_nearest_points_are_world_for_non_spheres(shape_kind, ball_kind, shape_first,
                                                          swapped):
    # The non-sphere sits at POSE_A, a unit sphere (mesh or not) beside it.
    shape = col.collision_object(make(shape_kind), POSE_A)
    ball = col.collision_object(make(ball_kind), POSE_A @ pose(translation=OFF_SIDE))
    o1, o2 = (shape, ball) if shape_first else (ball, shape)
    _, p1, p2 = col._fcl_nearest_points(o1, o2)
    point_o1, point_o2 = (p2, p1) if swapped else (p1, p2)
    p_shape, p_ball = (point_o1, point_o2) if shape_first else (point_o2, point_o1)
    expected = closest_on_shape(shape_kind)
    np.testing.assert_allclose(p_shape, world(POSE_A, expected), atol=MESH_TOLERANCE)
    np.testing.assert_allclose(p_ball, world(POSE_A, on_ball(expected)), atol=MESH_TOLERANCE)


@pytest.mark.parametrize("kind_a", ["box", "cylinder", "cone", "sphere", "mesh"])
@pytest.mark.parametrize("kind_b", ["sphere", "mesh"])
@pytest.mark.parametrize("ball_first", [False, True])
def test_wrapper_nearest_points_are_world_for_every_pair(kind_a, kind_b, ball_first):
    shape = col.collision_object(make(kind_a), POSE_A)
    ball = col.collision_object(make(kind_b), POSE_A @ pose(translation=OFF_SIDE))
    if ball_first:
        result = col.nearest_points(ball, shape)
        p_shape, p_ball = result.point_b, result.point_a
    else:
        result = col.nearest_points(shape, ball)
        p_shape, p_ball = result.point_a, result.point_b
    assert result.reason is None
    expected = closest_on_shape(kind_a)
    np.testing.assert_allclose(p_shape, world(POSE_A, expected), atol=MESH_TOLERANCE)
    np.testing.assert_allclose(p_ball, world(POSE_A, on_ball(expected)), atol=MESH_TOLERANCE)
    assert result.distance == pytest.approx(np.linalg.norm(p_ball - p_shape), abs=1e-6)
    # GJK (cone, cylinder) is accurate to about 1e-6 m, and not exactly symmetric.
    assert col.distance(shape, ball) == pytest.approx(result.distance, abs=1e-5)


@pytest.mark.parametrize("kind_a,kind_b", [p[:2] for p in NEAREST_PAIRS])
def test_wrapper_nearest_points_of_spheres_are_world(kind_a, kind_b):
    a, b, world_a, world_b = separated_pair(kind_a, kind_b)
    result = col.nearest_points(a, b)
    assert result.reason is None
    np.testing.assert_allclose(result.point_a, world_a, atol=MESH_TOLERANCE)
    np.testing.assert_allclose(result.point_b, world_b, atol=MESH_TOLERANCE)
    expected = np.linalg.norm(world_b - world_a)
    assert result.distance == pytest.approx(expected, abs=MESH_TOLERANCE)
    assert col.distance(a, b) == pytest.approx(result.distance, abs=1e-9)


@pytest.mark.parametrize("kind_a,kind_b,raw", [
    ("sphere", "sphere", -1.0), ("box", "sphere", -1.0), ("cylinder", "box", -1.0),
    ("mesh", "box", -1.0), ("box", "mesh", -1.0), ("mesh", "cylinder", -1.0),
    ("mesh", "mesh", 0.0),
])
def test_raw_overlap_distance(kind_a, kind_b, raw):
    a, b, _ = overlapping_pair(kind_a, kind_b)
    assert col._fcl_nearest_points(a, b)[0] == raw


@pytest.mark.parametrize("kind_a,kind_b", [("sphere", "mesh"), ("mesh", "sphere")])
def test_raw_sphere_mesh_overlap_distance_is_near_zero_of_either_sign(kind_a, kind_b):
    # Not -1 like other primitive pairs, and sometimes slightly positive, so
    # the sign cannot tell overlap: the wrapper calls collide first.
    values = []
    for a, b in random_pairs(kind_a, kind_b, 60, seed=0, turns=99, reach=(0.3, 1.9)):
        assert col.collide(a, b)
        values.append(col._fcl_nearest_points(a, b)[0])
    values = np.array(values)
    assert np.all(np.abs(values) < 1e-12)
    assert np.any(values >= 0.0)


@pytest.mark.parametrize("kind_a,kind_b", [p[:2] for p in CONTACT_PAIRS])
def test_wrapper_distance_is_zero_on_overlap(kind_a, kind_b):
    a, b, _ = overlapping_pair(kind_a, kind_b)
    assert col.collide(a, b)
    assert col.distance(a, b) == 0.0
    result = col.nearest_points(a, b)
    assert result.distance == 0.0 and result.point_a is None and "overlap" in result.reason


def test_fcl_meshes_are_surfaces_ours_are_solids():
    """FCL alone misses a body wholly inside a closed mesh; collision.py tests it with
    the winding number: inside collides (distance 0), outside is untouched."""
    import fcl
    inner = col.collision_object(col.sphere(0.1))
    shell = col.collision_object(make("mesh"))
    assert fcl.collide(inner._fcl, shell._fcl, fcl.CollisionRequest(), fcl.CollisionResult()) == 0
    assert col.collide(inner, shell) and col.collide(shell, inner)
    assert col.distance(inner, shell) == 0.0
    outside = col.collision_object(col.sphere(0.1), pose(translation=(2.0, 0.0, 0.0)))
    assert not col.collide(outside, shell) and col.distance(outside, shell) > 0.5
    small = col.collision_object(col.mesh(*_cube(0.2)), pose(translation=(0.1, 0.0, 0.0)))
    assert col.collide(small, shell)                # a mesh inside a mesh too


def _cube(side: float):
    import trimesh
    m = trimesh.creation.box(extents=(side, side, side))
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_primitives_are_centred_and_z_aligned_with_cone_apex_up():
    probe = col.sphere(0.05)
    def touches(geometry, point):
        return col.collide(col.collision_object(geometry),
                           col.collision_object(probe, pose(translation=point)))
    cone, cylinder = col.cone(1.0, 2.0), col.cylinder(1.0, 2.0)
    assert touches(cone, (0.9, 0.0, -0.9))      # wide near the base at -z
    assert not touches(cone, (0.9, 0.0, 0.9))   # narrow near the apex at +z
    assert touches(cone, (0.0, 0.0, 1.0))
    assert touches(cylinder, (0.0, 0.0, 1.0)) and not touches(cylinder, (0.0, 0.0, 1.1))
    assert touches(cylinder, (0.9, 0.0, 0.9)) and not touches(cylinder, (1.1, 0.0, 0.0))
    box = col.box((2.0, 4.0, 6.0))
    assert touches(box, (0.0, 0.0, 2.9)) and not touches(box, (0.0, 0.0, 3.1))
    assert not touches(box, (1.1, 0.0, 0.0))


@pytest.mark.parametrize("bad", [np.eye(3), np.diag([2.0, 1.0, 1.0, 1.0]),
                                 np.diag([-1.0, 1.0, 1.0, 1.0])])
def test_pose_must_be_rigid(bad):
    with pytest.raises(ValueError):
        col.collision_object(col.sphere(1.0), bad)


def test_pose_is_read_only():
    obj = col.collision_object(col.sphere(1.0), np.eye(4))
    with pytest.raises(ValueError):
        obj.pose[0, 3] = 1.0


@pytest.mark.parametrize("build", [
    lambda: col.sphere(0.0), lambda: col.box((1.0, -1.0, 1.0)), lambda: col.cone(1.0, np.inf),
    lambda: col.mesh(np.zeros((3, 3)), np.array([[0, 1, 3]])),
    lambda: col.mesh(np.zeros((3, 2)), np.array([[0, 1, 2]])),
    lambda: col.mesh(np.zeros((3, 3)), np.array([[0.0, 1.0, 2.0]])),
])
def test_bad_geometry_raises(build):
    with pytest.raises(ValueError):
        build()


@pytest.mark.parametrize("kind_a", ["box", "cylinder", "cone", "sphere", "mesh"])
@pytest.mark.parametrize("kind_b", ["box", "cylinder", "sphere", "mesh"])
def test_distance_without_points_is_the_nearest_points_distance(kind_a, kind_b):
    """``distance`` asks FCL for no nearest points (the closing's probes need none);
    separated or overlapping, it gives exactly ``nearest_points``' distance."""
    for a, b in random_pairs(kind_a, kind_b, 25, seed=3, turns=50, reach=(0.5, 3.5)):
        assert col.distance(a, b) == col.nearest_points(a, b).distance


def random_pairs(kind_a: str, kind_b: str, count: int, seed: int, turns: int, reach: tuple[float, float]):
    """``count`` pairs of objects of the two kinds, randomly turned, the second's centre
    in a random direction at a distance drawn from ``reach``."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        turn_a, turn_b = (Rotation.random(random_state=s).as_matrix() for s in (k, turns + k))
        u = rng.normal(size=3)
        offset = rng.uniform(*reach) * u / np.linalg.norm(u)
        yield (col.collision_object(make(kind_a), pose(turn_a)),
               col.collision_object(make(kind_b), pose(turn_b, offset)))
