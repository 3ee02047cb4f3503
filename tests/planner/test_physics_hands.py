"""The physics replay with real hands on real objects (fetched at setup): the Allegro
right hand of example-robot-data (as it comes, its names quoted) on pybullet's duck and
mug, the Franka hand inside panda.urdf (root_link) on the duck
(tests/planner/physics_corpus/).  The replay starts from the planned grasp; the negative
control moves the same grasps 15 cm back along the approach."""
from __future__ import annotations

import dataclasses
import math
from functools import lru_cache

import numpy as np
import pytest

from planner.physics import replay
from planner.physics.validate import validate_grasp
from planner.plan import plan

from .physics_corpus import corpus_analysis, corpus_problem

SPECS = {"duck.allegro_lifts_duck": 30, "mug.allegro_lifts_mug": 30, "duck.franka_lifts_duck": 30}
TOP = 10           # analytically passing grasps replayed per specification


@lru_cache(maxsize=None)
def replayed(spec: str):
    problem = corpus_problem(spec)
    result = plan(corpus_analysis(), spec, samples=SPECS[spec], seed=0, problem=problem)
    passing = [g for g in result.grasps if g.passed][:TOP]
    assert passing, f"{spec}: no grasp passes analytically"
    return problem, [(g, validate_grasp(problem, g)) for g in passing]


def _back(grasp, distance=0.15):
    back = np.eye(4)
    back[2, 3] = -distance       # the hand approaches along +z of its grasp frame: back along it
    return dataclasses.replace(grasp, wrist_pose=grasp.wrist_pose @ back)


@pytest.mark.parametrize("spec", sorted(SPECS))
def test_every_replay_runs_and_every_held_grasp_starts_near_its_plan(spec):
    problem, runs = replayed(spec)
    for grasp, physics in runs:
        assert physics.reason is None, physics.reason
        assert physics.verdict in ("held", "slips", "lost while closing")
        assert physics.start is not None and physics.hull_penetration is not None
        if physics.held:
            assert physics.start.distance <= 0.01, (grasp.rank, physics.start)
            assert physics.start.contacts > 0 and physics.tests
        if physics.verdict == "lost while closing":
            assert physics.tests == ()
            assert physics.start.contacts == 0 or not replay.held(physics.start.distance, physics.start.rotation)


@pytest.mark.parametrize("spec", sorted(SPECS))
def test_each_real_hand_holds_at_least_half_of_its_passing_grasps(spec):
    _, runs = replayed(spec)
    held = sum(p.held for _, p in runs)
    assert held * 2 >= len(runs), [(g.rank, p.verdict) for g, p in runs]


@pytest.mark.parametrize("spec", sorted(SPECS))
def test_every_servo_rings_slower_than_the_time_step_resolves(spec):
    """omega dt <= 1 for each servo (omega = sqrt(kp / M), M the joint's inertia with its
    armature), the mimic jaws given their master's armature; without the armature the
    Allegro's 10 g links would ring about 40 times too fast for the step."""
    from planner.physics.model import TIMESTEP
    from planner.physics.validate import grasp_model
    problem, runs = replayed(spec)
    gm = grasp_model(problem, runs[0][0].wrist_pose)
    m = gm.model
    worst_bare = 0.0
    for act in gm.actuators.values():
        dof = int(m.jnt_dofadr[m.actuator_trnid[act, 0]])
        kp = float(m.actuator_gainprm[act, 0])
        assert math.sqrt(kp / float(m.dof_M0[dof])) * TIMESTEP <= 1.0 + 1e-9
        bare = float(m.dof_M0[dof] - m.dof_armature[dof])
        worst_bare = max(worst_bare, math.sqrt(kp / bare) * TIMESTEP)
    for eq in gm.couplings:
        follower, master = (int(m.jnt_dofadr[m.eq_obj1id[eq]]), int(m.jnt_dofadr[m.eq_obj2id[eq]]))
        assert m.dof_armature[follower] == pytest.approx(m.dof_armature[master] * float(m.eq_data[eq][1]) ** 2)
    if "allegro" in spec:
        assert worst_bare > 10.0


@pytest.mark.parametrize("spec", sorted(SPECS))
def test_the_same_grasps_15_cm_back_hold_nothing(spec):
    problem, runs = replayed(spec)
    for grasp, _ in runs:
        physics = validate_grasp(problem, _back(grasp))
        assert not physics.held and physics.verdict == "lost while closing", (grasp.rank, physics)
        assert physics.start.contacts == 0


def test_the_allegros_refused_inertias_are_repaired_from_geometry_and_recorded():
    """Links 3.0, 7.0, 11.0 and 15.0 violate A + B >= C as shipped: MuJoCo would refuse the
    hand; the replay gives them the inertia of their collision boxes at their mass."""
    _, runs = replayed("duck.allegro_lifts_duck")
    physics = runs[0][1]
    hand = {r.link: r for r in physics.repairs if r.robot == "allegro"}
    assert set(hand) == {"link_3.0", "link_7.0", "link_11.0", "link_15.0"}
    for r in hand.values():
        assert r.problem == "violates A + B >= C" and r.fix == "geometry"
        assert r.before[0] + r.before[1] < r.before[2] and r.after[0] + r.after[1] >= r.after[2]
    duck = [r for r in physics.repairs if r.link == "baseLink"]
    # pybullet's duck: 1 kg.m^2 on 0.1 kg, thousands of times its geometry's inertia
    assert len(duck) == 1 and duck[0].fix == "geometry" and duck[0].before == (1.0, 1.0, 1.0)
    assert max(duck[0].after) < 1e-3


def test_the_franka_hand_is_replayed_from_inside_panda_urdf():
    """Only the hand below panda_hand is in the model: its finger joint is the one servo,
    its mimic the one coupling; the arm's links are not there."""
    from planner.physics.validate import grasp_model
    problem, runs = replayed("duck.franka_lifts_duck")
    assert problem.hand.tree.root == "panda_hand"
    gm = grasp_model(problem, runs[0][0].wrist_pose)
    bodies = {gm.body_name(b) for b in range(gm.model.nbody)} - {"world", "wrist"}
    assert bodies - {gm.body_name(b) for b in gm.object_bodies} == {"panda_hand", "panda_hand_tcp",
                                                                  "panda_leftfinger", "panda_rightfinger"}
    assert set(gm.actuators) == {"panda_finger_joint1"} and len(gm.couplings) == 1
    links = {link for _, p in runs for link in p.start.links}
    assert links <= {"panda_hand", "panda_leftfinger", "panda_rightfinger"}
