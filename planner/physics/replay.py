"""The physics replay of one grasp in MuJoCo, and its verdict.

Protocol (docs/planner.md, "Physics validation"):

1. **Close.** The hand starts at its open configuration at the wrist pose (each chosen
   subconfiguration's ``open`` values; other joints at the grasp's values); every
   actuator's target ramps linearly to its ``close`` value over ``CLOSE_TIME``, then
   the scene settles for ``SETTLE_TIME``.  Nothing but the hand acts on the object.
2. **Tests**, each from the settled state, for ``TEST_TIME``: gravity along +x, -x,
   +y, -y, +z and -z of the object's base frame (the six directions of DexGraspNet's
   validation, Wang et al. 2023), applied as ``m_i g`` at each object body's centre of
   mass; then every vertex of each primitive task's task wrench space
   (``planner.quality.task_wrench``: the wrench the grasp must apply, so the environment's
   wrench on the object is its negative), applied at the object's centre of mass.
   How far the object moved while the hand closed is not judged: the planner closes
   on a fixed object, the replay on a free one, so a jaw that touches first centres it.
3. **Verdict.** A test holds when the object's centre of mass moved at most
   ``HOLD_DISPLACEMENT`` (2 cm) and the object turned at most
   ``HOLD_ROTATION`` (10°) relative to the hand, measured every ``CHECK_EVERY`` steps
   (5 ms) of the test.  The grasp
   holds when every test holds.  A joint-activation task passes when, after the close,
   its joint moved in the task's direction by at least ``PUSH_FRACTION`` of its range
   towards that limit (``PUSH_UNLIMITED`` rad or m for a joint without limits).

The wrenches are fixed in the object's base frame as it was at the start (the object
stays within the hold limits while a test holds, so this differs from a body-fixed
wrench by at most 10°).  Gravity is off otherwise: the hand is held by its (absent) arm.
The replay is deterministic: MuJoCo is single-threaded here and nothing is random.
"""
from __future__ import annotations

import math
from typing import Callable

import mujoco
import numpy as np

from planner.physics.model import ENGINE, GraspModel

CLOSE_TIME = 0.5             # s: actuator targets ramp from open to close
SETTLE_TIME = 0.3            # s
TEST_TIME = 0.5              # s per disturbance
HOLD_DISPLACEMENT = 0.02     # m
HOLD_ROTATION = math.radians(10.0)
PUSH_FRACTION = 0.10         # of the joint's range towards the required limit (docs: why 10 %)
PUSH_UNLIMITED = 0.05        # rad or m, for a joint without limits
GRAVITY = 9.81               # m/s^2
CHECK_EVERY = 5              # steps (5 ms) between two measurements of the object's pose
GRAVITY_DIRECTIONS = (("+x", (1, 0, 0)), ("-x", (-1, 0, 0)), ("+y", (0, 1, 0)),
                      ("-y", (0, -1, 0)), ("+z", (0, 0, 1)), ("-z", (0, 0, -1)))

Recorder = Callable[[str, mujoco.MjData], None]


def close_hand(gm: GraspModel, start: dict[str, float], target: dict[str, float],
               record: Recorder | None = None) -> mujoco.MjData:
    """Data after closing from ``start`` (hand joint → value, every hand joint) towards
    ``target`` (actuated joint → value) and settling."""
    model = gm.model
    data = mujoco.MjData(model)
    for joint, value in start.items():
        if joint in gm.hand_joints:
            data.qpos[gm.hand_joints[joint]] = value
    data.mocap_pos[0] = model.body_pos[gm.mocap_body]
    data.mocap_quat[0] = model.body_quat[gm.mocap_body]
    mujoco.mj_forward(model, data)
    steps = int(round(CLOSE_TIME / model.opt.timestep)) // CHECK_EVERY
    acts = list(gm.actuators.items())
    q0 = np.array([start.get(joint, 0.0) for joint, _ in acts])
    q1 = np.array([target.get(joint, q) for (joint, _), q in zip(acts, q0)])
    ids = np.array([act for _, act in acts], dtype=int)
    for i in range(steps + int(round(SETTLE_TIME / model.opt.timestep)) // CHECK_EVERY):
        if ids.size:     # the targets ramp in steps of CHECK_EVERY time steps
            data.ctrl[ids] = q0 + min(1.0, (i + 1) / steps) * (q1 - q0)
        mujoco.mj_step(model, data, CHECK_EVERY)
        if record is not None and i % 4 == 0:
            record("close", data)
    return data


def object_pose(gm: GraspModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """The object's centre of mass (3,) in the world (= initial object frame) and its
    root link's rotation (3, 3); the hand is fixed in the world, so relative to it."""
    return data.subtree_com[gm.object_root].copy(), data.xmat[gm.object_root].reshape(3, 3).copy()


def _deviation(ref: tuple[np.ndarray, np.ndarray], now: tuple[np.ndarray, np.ndarray]) -> tuple[float, float]:
    displacement = float(np.linalg.norm(now[0] - ref[0]))
    cos = (np.trace(ref[1].T @ now[1]) - 1.0) / 2.0
    return displacement, float(math.acos(max(-1.0, min(1.0, cos))))


def disturb(gm: GraspModel, settled: mujoco.MjData, wrench: np.ndarray, per_body: bool,
            record: Recorder | None = None, name: str = "") -> tuple[float, float, bool]:
    """The largest displacement (m) and rotation (rad) of the object during one test
    (sampled every ``CHECK_EVERY`` steps), and whether the simulation stayed finite.

    ``wrench`` (6,): force (N) and torque (N.m, about the object's centre of mass), world
    frame.  ``per_body``: the force is an acceleration field (gravity): each object body
    gets ``mass_i / total mass`` of it at its own centre of mass."""
    model = gm.model
    data = mujoco.MjData(model)
    _copy_state(model, settled, data)
    mujoco.mj_forward(model, data)
    ref = object_pose(gm, data)
    masses = {b: float(model.body_mass[b]) for b in gm.object_bodies}
    total = sum(masses.values()) or 1.0
    data.xfrc_applied[:] = 0.0          # MuJoCo keeps applied forces from step to step
    if per_body:
        for b, mass in masses.items():
            data.xfrc_applied[b, :3] = wrench[:3] * mass / total
    else:   # at the root body's centre of mass: the torque carries the lever arm
        lever = data.subtree_com[gm.object_root] - data.xipos[gm.object_root]
        data.xfrc_applied[gm.object_root, :3] = wrench[:3]
        data.xfrc_applied[gm.object_root, 3:] = wrench[3:] + np.cross(lever, wrench[:3])
    worst = (0.0, 0.0)
    for i in range(int(round(TEST_TIME / model.opt.timestep)) // CHECK_EVERY):
        mujoco.mj_step(model, data, CHECK_EVERY)
        if not np.isfinite(data.qpos).all() or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            return math.inf, math.inf, False
        now = _deviation(ref, object_pose(gm, data))
        worst = (max(worst[0], now[0]), max(worst[1], now[1]))
        if record is not None and i % 4 == 0:
            record(name, data)
    return worst[0], worst[1], True


def held(displacement: float, rotation: float) -> bool:
    return displacement <= HOLD_DISPLACEMENT and rotation <= HOLD_ROTATION


def push_threshold(lower: float | None, upper: float | None, q0: float, direction: int) -> float:
    """How far (rad or m, > 0) a joint must move from ``q0`` in ``direction`` (+1/-1)."""
    limit = upper if direction > 0 else lower
    if limit is None or not math.isfinite(limit):
        return PUSH_UNLIMITED
    room = abs(limit - q0)
    return PUSH_FRACTION * room if room > 0 else math.inf


def _copy_state(model: mujoco.MjModel, src: mujoco.MjData, dst: mujoco.MjData) -> None:
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, src, state, spec)
    mujoco.mj_setState(model, dst, state, spec)


__all__ = ["ENGINE", "close_hand", "disturb", "held", "object_pose", "push_threshold"]
