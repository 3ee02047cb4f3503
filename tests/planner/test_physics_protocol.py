"""The replay's start from the planned grasp and its two protocols (planner.physics.replay,
planner.physics.protocol) on the examples: the mug in the parallel gripper, the SDH on the
spray bottle."""
from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from planner.physics import protocol, replay
from planner.physics.validate import validate_grasp
from planner.problem.kinematics import link_poses

from .test_physics import MUG, _spray, planned
from .workspace import problem_of

JAWS = ("left_finger_link", "right_finger_link")


def test_the_replay_starts_where_the_plan_put_the_object():
    """The planner lets each jaw of the coupled gripper stop on its own (docs/planner.md
    §1.4); the replay closes both jaws together with the wrist moved by half the difference
    of their planned travels (planner.closing.centring), so that the jaws stand where they
    were planned and the held mug need not slide: when the tests begin it is within 2 mm
    of its planned pose (sliding it there left it off by that half difference, up to
    4.9 mm here), turned less than a degree, touched by both jaws."""
    problem = problem_of(*MUG)
    grasps = planned(*MUG, 20).grasps[:6]
    assert max(abs(g.joints["left_finger_joint"] - g.joints["right_finger_joint"]) / 2 for g in grasps) > 4e-3
    for grasp in grasps:
        physics = validate_grasp(problem, grasp)
        start = physics.start
        assert physics.verdict == "held", (grasp.rank, physics)
        assert start.distance < 2e-3, (grasp.rank, start)
        assert math.degrees(start.rotation) < 1.0, start
        assert start.contacts >= 2 and set(start.links) == {"left_finger_link", "right_finger_link"}


def test_the_jaws_reach_their_planned_poses_together_while_the_object_is_held():
    problem = problem_of(*MUG)
    grasp = next(g for g in planned(*MUG, 20).grasps
                 if abs(g.joints["left_finger_joint"] - g.joints["right_finger_joint"]) > 2e-3)
    tree = problem.hand.tree
    want = link_poses(tree, grasp.joints, grasp.wrist_pose, follow_mimics=False)
    seen = {}

    def record(phase, gm, data):
        body = lambda link: mujoco.mj_name2id(gm.model, mujoco.mjtObj.mjOBJ_BODY, f"hand/{link}")   # noqa: E731
        if phase == "close":
            seen["close"] = ({j: float(data.qpos[a]) for j, a in gm.hand_joints.items()},
                             data.xpos[gm.object_root].copy(), {link: data.xpos[body(link)].copy() for link in JAWS})
    validate_grasp(problem, grasp, record)
    joints, position, links = seen["close"]
    assert np.allclose(position, 0.0)                       # held at its planned pose
    assert joints["left_finger_joint"] == pytest.approx(joints["right_finger_joint"], abs=2e-4)    # together
    for link in JAWS:                                       # each jaw where the planner stopped it
        assert np.linalg.norm(links[link] - want[link][:3, 3]) < 3e-4, link


def test_a_centred_gripper_squeezes_coupled_and_keeps_its_squeeze_after_the_release():
    """The centred jaws satisfy the gripper's coupling, so it stays on while the hand
    closes and squeezes the held mug: both jaws push, and after the release the servo
    still pushes with a good part of its effort.  (Driving the mimic jaw to its master
    only after the release undid the squeeze: the Franka's pads then let the duck go.)"""
    problem = problem_of(*MUG)
    grasp = next(g for g in planned(*MUG, 20).grasps
                 if abs(g.joints["left_finger_joint"] - g.joints["right_finger_joint"]) > 2e-3)
    seen = []
    validate_grasp(problem, grasp, lambda phase, gm, data: seen.append(
        (phase, data.eq_active[list(gm.couplings)].copy(), abs(float(data.actuator_force[0])),
         float(gm.model.actuator_forcerange[0, 1]))))
    held = [s for s in seen if s[0] in ("close", "squeeze")]
    assert held and all(active.all() for _, active, _, _ in held)
    phase, _, force, effort = [s for s in seen if s[0] == "settle"][-1]
    assert force >= 0.25 * effort, (force, effort)


def test_a_coupling_the_planned_values_break_is_off_while_the_object_is_held():
    """Jaws that stopped on their own (the mug's grasp as planned, not centred) break the
    gripper's coupling: it is off while the hand closes on the held mug, each jaw goes to
    its own planned value, and the coupling comes back with the release."""
    from planner.physics.validate import grasp_model, squeeze_targets, start_and_target
    problem = problem_of(*MUG)
    grasp = next(g for g in planned(*MUG, 20).grasps
                 if abs(g.joints["left_finger_joint"] - g.joints["right_finger_joint"]) > 2e-3)
    choice = next(c for c in problem.choices if c.label == grasp.choice)
    gm = grasp_model(problem, grasp.wrist_pose)
    open_q, _ = start_and_target(problem, choice, grasp)
    want = {j: grasp.joints.get(j, open_q[j]) for j in open_q}
    seen = []

    def record(phase, data):
        seen.append((phase, data.eq_active[list(gm.couplings)].copy(),
                     {j: float(data.qpos[a]) for j, a in gm.hand_joints.items()}))
    replay.grasp_start(gm, open_q, want, squeeze_targets(problem, choice, grasp), dict(problem.object.joint_values),
                       record, squeeze_targets(problem, choice, grasp, centred=True))
    closed = [s for s in seen if s[0] == "close"]
    assert closed and not any(active.any() for _, active, _ in closed)
    joints = closed[-1][2]
    for joint in ("left_finger_joint", "right_finger_joint"):
        assert joints[joint] == pytest.approx(want[joint], abs=5e-4), joint
    assert seen[-1][1].all()
