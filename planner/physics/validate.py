"""Validate planned grasps in physics: one ``PhysicsResult`` per grasp.

``validate_grasp`` builds the grasp's MuJoCo model (``model``), measures how deep the
planned contacts lie inside the replayed geometry (``penetration``), starts from the
planned grasp (``replay.grasp_start``), runs the chosen protocol's tests (``protocol``) and
returns the verdict.  A grasp that cannot be replayed (a URDF MuJoCo cannot read, an
unknown subconfiguration choice) gets ``held = False``, verdict ``not replayed`` and the
reason.
"""
from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from gddl_lang import model as m
from gddl_lang.checks.common import hand_robot

from planner.closing.centring import centred_grasp
from planner.criteria.evaluate import contact_model, task_frame_pose
from planner.physics import protocol as protocols
from planner.physics import replay
from planner.physics.lift import run_lift
from planner.physics.parts import cache_for
from planner.physics.model import ENGINE, GraspModel, ModelError, build_model
from planner.physics.penetration import HULL_TOLERANCE, contact_depths
from planner.problem.build import find_specification
from planner.problem.model import ChoiceModel, Problem
from planner.quality.task_wrench import task_wrench_space
from planner.results.result import (GraspResult, JointPushCheck, PhysicsResult, PhysicsStart,
                                    PhysicsTest, PlanResult)


def robots(problem: Problem) -> tuple[m.UrdfRobot, m.UrdfRobot]:
    """The object's and the hand's URDF robots (semantic model) of the problem."""
    a = problem.analysis
    spec = find_specification(a, problem.specification)
    hand = a.target(spec.manipulator)
    obj = a.target(a.target(spec.prototype).object)
    return a.target(obj.kinematics), hand_robot(a, hand)


def grasp_model(problem: Problem, wrist_pose: np.ndarray, scenery: bool = True) -> GraspModel:
    """The replay's MuJoCo model of ``problem`` with the hand's root link at ``wrist_pose``
    (4, 4, object frame, m): the problem's friction and contact model, concave meshes cut
    into convex parts through the workspace's cache, and the environment when
    ``scenery``.  Raises ModelError when MuJoCo cannot build it."""
    obj_robot, hand_robot = robots(problem)
    return build_model(obj_robot, hand_robot, wrist_pose, dict(problem.object.friction), problem.mu,
                       contact_model(problem), problem.contact_radius, root_link=hand_robot.root,
                       cache=cache_for(problem.roots), scenery=problem.environment if scenery else None)


def _choice(problem: Problem, grasp: GraspResult) -> ChoiceModel | None:
    return next((c for c in problem.choices if c.label == grasp.choice), None)


def start_and_target(problem: Problem, choice: ChoiceModel, grasp: GraspResult) -> tuple[dict, dict]:
    """Open configuration (every hand joint) and close targets (actuated joints), SI."""
    tree = problem.hand.tree
    start = {j: grasp.joints.get(j, 0.0) for j in (jt.name for jt in tree.joints if jt.movable)}
    target = {j: start[j] for j in tree.dofs}
    for setting in problem.hand.settings(choice.subconfigurations).values():
        start[setting.joint] = setting.open
        target[setting.joint] = setting.close
    for jt in tree.joints:                     # mimic joints follow their master
        if jt.movable and jt.mimic and jt.mimic in start:
            start[jt.name] = jt.multiplier * start[jt.mimic] + jt.offset
    return start, target


def squeeze_targets(problem: Problem, choice: ChoiceModel, grasp: GraspResult,
                    centred: bool = False) -> dict[str, float]:
    """Per actuated joint the squeeze target: its planned value moved ``replay.SQUEEZE``
    further the way it closes (open → close), within its limits; joints that do not
    close keep their planned value.

    ``centred``: the targets once a coupled gripper's jaws have come together (after the
    release, ``replay.grasp_start``): a master joint's from the mean of its own planned
    value and its mimics' (mapped back to it), where the jaws meet the centred object."""
    tree = problem.hand.tree
    out = {j: grasp.joints.get(j, 0.0) for j in tree.dofs}
    for name in choice.subconfigurations:
        for s in problem.hand.subconfigurations[name].values:
            if s.joint not in out or s.close == s.open:
                continue
            joint = tree.joint(s.joint)
            reached = [out[s.joint]]
            if centred:
                reached += [(grasp.joints[f.name] - f.offset) / f.multiplier for f in tree.joints
                            if f.mimic == s.joint and f.name in grasp.joints and f.multiplier]
            value = float(np.mean(reached)) + math.copysign(replay.SQUEEZE[joint.kind], s.close - s.open)
            lower = -math.inf if joint.lower is None else joint.lower
            upper = math.inf if joint.upper is None else joint.upper
            out[s.joint] = min(max(value, lower), upper)
    return out


def task_disturbances(problem: Problem, choice: ChoiceModel, wrist: np.ndarray) -> list[tuple[str, np.ndarray]]:
    """Per primitive task with a task wrench space, its vertices as disturbances on the
    object: (name, (6,) force N and torque N.m about the centre of mass, object frame)."""
    obj = problem.object
    scale = 1.0 / obj.max_radius
    out = []
    for task in problem.tasks:
        if task.kind not in ("DirectManipulationTask", "ToolUseTask"):
            continue
        frame = task_frame_pose(problem, choice, task, wrist)
        if isinstance(frame, str):
            continue
        rows = task_wrench_space(problem.analysis, task.decl, obj.mass, obj.center_of_mass, scale, frame,
                                 frame_poses=obj.frames).wrenches
        for k, w in enumerate(rows):
            out.append((f"task {task.name} #{k + 1}", -np.concatenate([w[:3], w[3:] / scale])))
    return out


def lift_direction(problem: Problem) -> np.ndarray:
    """(3,) where the lift test raises the object: the first support plane's normal, else
    against the task's gravity (``task_gravity``)."""
    support = next((e for e in problem.environment.elements if e.kind == "support"), None)
    if support is not None:
        return support.normal.copy()
    g = task_gravity(problem)
    return -g / np.linalg.norm(g)


def task_gravity(problem: Problem) -> np.ndarray:
    """(3,) m/s^2 in the object frame: the first ``gravity`` its ManipulationTask states,
    else -z (``replay.GRAVITY``)."""
    a = problem.analysis
    for task in problem.tasks:
        owner = next((t for t in a.decls(m.ManipulationTaskDecl) if any(p is task.decl for p in t.tasks)), None)
        if owner is not None and owner.gravity is not None:
            g = [a.si(q) for q in owner.gravity.values]
            if len(g) == 3 and all(v is not None for v in g) and any(g):
                return np.array(g, dtype=float)
    return np.array([0.0, 0.0, -replay.GRAVITY])


def validate_grasp(problem: Problem, grasp: GraspResult, record=None, protocol: str = "six",
                   window: float | None = None, lift: bool = False) -> PhysicsResult:
    """The physics verdict on ``grasp`` under ``protocol`` (``six`` or ``acronym``, each test
    ``window`` s, default ``protocol.DEFAULT_WINDOW``), in the problem's environment, after
    the ``lift`` test when asked (``planner.physics.lift``).  ``record(phase, model, data)``,
    when given, sees the simulation every 20 ms (``model`` the ``GraspModel``)."""
    window = protocols.DEFAULT_WINDOW[protocol] if window is None else float(window)
    fail = lambda reason: PhysicsResult(ENGINE, False, reason=reason, verdict="not replayed",   # noqa: E731
                                        protocol=protocol, window=window)
    choice = _choice(problem, grasp)
    if choice is None:
        return fail(f"unknown subconfiguration choice '{grasp.choice}'")
    if not problem.object.mass > 0:     # MuJoCo would invent one from the geometry
        return fail(f"the URDF of '{problem.object.name}' gives the object no mass (<inertial>): "
                    "its weight cannot be simulated")
    planned_grasp, grasp = grasp, centred_grasp(problem, grasp)    # a coupled gripper's jaws together
    try:
        gm = grasp_model(problem, grasp.wrist_pose)
    except ModelError as error:
        return fail(str(error))
    object_q = dict(problem.object.joint_values)
    depths = _planned_depths(gm, grasp, object_q)
    open_q, _ = start_and_target(problem, choice, grasp)
    planned = {j: grasp.joints.get(j, open_q.get(j, 0.0)) for j in open_q}
    if record is not None:
        seen, record = record, (lambda phase, data: seen(phase, gm, data))
    settled, start = replay.grasp_start(gm, open_q, planned, squeeze_targets(problem, choice, grasp), object_q,
                                        record, squeeze_targets(problem, choice, grasp, centred=True))
    if not start.stable:
        return fail("MuJoCo's simulation became unstable while the hand closed (bad accelerations)")
    tests: list[PhysicsTest] = []
    pushed = settled
    if lift and not start.lost:
        outcome, settled = run_lift(gm, settled, lift_direction(problem), record=record)
        tests.append(PhysicsTest(outcome.name, outcome.finite and replay.held(outcome.displacement, outcome.rotation),
                                 outcome.displacement, outcome.rotation))
    if not start.lost and all(t.held for t in tests):
        if protocol == "acronym":
            outcomes = protocols.run_acronym(gm, settled, task_gravity(problem), window, record)
        else:
            outcomes = protocols.run_six(gm, settled, problem.object.mass,
                                         task_disturbances(problem, choice, planned_grasp.wrist_pose), window,
                                         record)
        tests += [PhysicsTest(o.name, o.finite and replay.held(o.displacement, o.rotation), o.displacement,
                              o.rotation) for o in outcomes]
    held = not start.lost and all(t.held for t in tests)
    verdict = "lost while closing" if start.lost else ("held" if held else "slips")
    return PhysicsResult(ENGINE, held, tuple(tests), _joint_push(problem, gm, pushed), None, verdict, protocol,
                         window, PhysicsStart(start.position, start.rotation, start.contacts, start.links),
                         float(depths.max()) if depths.size else 0.0,
                         tuple(int(i) for i in np.flatnonzero(depths > HULL_TOLERANCE)),
                         tuple(gm.repairs),
                         tuple(float(v) for v in grasp.wrist_pose[:3, 3] - planned_grasp.wrist_pose[:3, 3]))


def _planned_depths(gm: GraspModel, grasp: GraspResult, object_q: dict[str, float]) -> np.ndarray:
    """How deep each planned contact lies inside the replayed object (``penetration``)."""
    data = mujoco.MjData(gm.model)
    for joint, value in object_q.items():
        if joint in gm.object_joints:
            data.qpos[gm.object_joints[joint]] = value
    mujoco.mj_kinematics(gm.model, data)
    points = np.array([c.point for c in grasp.contacts]).reshape(-1, 3)
    return contact_depths(gm, data, points, [c.object_link for c in grasp.contacts])


def _joint_push(problem: Problem, gm, settled) -> JointPushCheck | None:
    task = next((t for t in problem.tasks if t.kind == "JointActivationTask" and t.joint), None)
    if task is None or task.joint not in gm.object_joints:
        return None
    joint = problem.object.tree.joint(task.joint)
    q0 = float(problem.object.joint_values.get(task.joint, 0.0))
    moved = float(settled.qpos[gm.object_joints[task.joint]]) - q0
    need = replay.push_threshold(joint.lower, joint.upper, q0, task.direction)
    return JointPushCheck(task.joint, moved, math.isfinite(need) and task.direction * moved >= need)


def validate_plan(problem: Problem, result: PlanResult, count: int, protocol: str = "six",
                  window: float | None = None, lift: bool = False) -> PlanResult:
    """``result`` with the first ``count`` grasps (best first) replayed in physics."""
    grasps = tuple(dataclasses.replace(g, physics=validate_grasp(problem, g, protocol=protocol, window=window,
                                                                 lift=lift))
                   if i < count else g for i, g in enumerate(result.grasps))
    return dataclasses.replace(result, grasps=grasps)
