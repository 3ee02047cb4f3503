"""The physics replay of one grasp in MuJoCo: the start from the planned grasp, and the
simulation primitives the protocols (``planner.physics.protocol``) are made of.

**Start** (``grasp_start``, docs/planner.md §7.2):

1. **Close, the object held.** The object sits at its planned pose, held there (its free
   joint reset to that pose before every step); the hand starts open at the wrist pose
   (each chosen subconfiguration's ``open`` values) and every actuator's target follows a
   cosine ramp to the grasp's **planned** joint value (where the planner's digits stopped
   on contact) over ``CLOSE_TIME``, then holds until every joint is there and at rest (at
   most another ``CLOSE_TIME``).  The planner closed on a fixed object; so does the
   replay, so a digit that arrives first cannot push the object away before the others
   touch.  A coupling (mimic equality) that the planned values satisfy stays on: a
   gripper with sliding jaws comes here centred (``planner.closing.centring``: its jaws
   at one value, the wrist moved so that they stand where planned), and closes and
   squeezes coupled, as it does.  A coupling the planned values break (digits that the
   planner let stop on their own, as if the object slid, docs/planner.md §1.4) is off
   meanwhile, and each of its mimic joints moves to its own planned value.
2. **Squeeze.** Still held, the targets ramp on to ``SQUEEZE`` past the planned value, in
   each joint's closing direction (clipped to its limits; a coupled master from the
   furthest closed of its jaws), over ``SQUEEZE_TIME``: a position-controlled hand
   commanded one saturation lag past contact, each blocked digit pushing with up to its
   effort limit.
3. **Release.** The object is let go at rest and the couplings that were off come back; the scene
   settles for ``SETTLE_TIME`` with the object's motion damped (time constant
   ``SETTLE_DAMPING``, as the support it was taken from would), then ``FREE_TIME``
   undamped, nothing but the hand acting on the object.

Where the object then is, relative to its planned pose, is the record's ``start``
(``position`` in m, ``rotation``), with the number of hand-object contacts MuJoCo has.  A
grasp whose object has no contact left, or has moved beyond the hold limits, is **lost
while closing**: no test runs.

**Tests** measure the object's largest displacement (centre of mass) and rotation
relative to the hand during a test, every ``CHECK_EVERY`` steps (5 ms).  A test holds
within ``HOLD_DISPLACEMENT`` (2 cm) and ``HOLD_ROTATION`` (10°).

The replay is deterministic: MuJoCo is single-threaded here and nothing is random.
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable

import mujoco
import numpy as np

from planner.physics.model import ENGINE, SATURATION_ERROR, GraspModel

CLOSE_TIME = 0.5             # s: actuator targets ramp from open to the planned values
SQUEEZE_TIME = 0.2           # s: ... and on past them
SETTLE_TIME = 0.3            # s: after the release, the object damped ...
SETTLE_DAMPING = 0.02        # s: ... with this time constant (as the support it stood on would)
FREE_TIME = 0.1              # s: ... then free
CENTRE_TIME = 0.2            # s: a coupled gripper's jaws coming together after the release
TEST_TIME = 0.5              # s per disturbance (the default window)
# rad, m past the planned value: one saturation lag, so that a digit blocked exactly at its
# planned value pushes with its full effort (less as it sinks into the soft contact)
SQUEEZE = dict(SATURATION_ERROR)
HOLD_DISPLACEMENT = 0.02     # m
HOLD_ROTATION = math.radians(10.0)
PUSH_FRACTION = 0.10         # of the joint's range towards the required limit (docs: why 10 %)
PUSH_UNLIMITED = 0.05        # rad or m, for a joint without limits
GRAVITY = 9.81               # m/s^2
CHECK_EVERY = 5              # steps (5 ms) between two measurements of the object's pose
COUPLED = 1e-6               # rad or m: planned values this close satisfy a coupling
REST_SPEED = 0.01            # rad/s or m/s: a joint slower than this has arrived
RECORD_EVERY = 4 # measurements between two calls of the recorder (20 ms)
GRAVITY_DIRECTIONS = (("+x", (1, 0, 0)), ("-x", (-1, 0, 0)), ("+y", (0, 1, 0)),
                      ("-y", (0, -1, 0)), ("+z", (0, 0, 1)), ("-z", (0, 0, -1)))

Recorder = Callable[[str, mujoco.MjData], None]


@dataclass(frozen=True)
class Start:
    """The state the tests start from: the object's root frame relative to its planned
    pose (``position`` (3,) m, ``rotation`` rad), the hand-object ``contacts`` MuJoCo has
    and the hand ``links`` that touch; ``lost`` when no test can run (no contact, or moved
    beyond the hold limits)."""

    position: tuple[float, float, float]
    rotation: float
    contacts: int
    links: tuple[str, ...]
    stable: bool = True

    @property
    def distance(self) -> float:
        return float(np.linalg.norm(self.position))

    @property
    def lost(self) -> bool:
        return self.contacts == 0 or not held(self.distance, self.rotation)


def grasp_start(gm: GraspModel, open_q: dict[str, float], planned: dict[str, float], squeeze: dict[str, float],
                object_q: dict[str, float], record: Recorder | None = None,
                centred: dict[str, float] | None = None) -> tuple[mujoco.MjData, Start]:
    """Data after closing (object held) from ``open_q`` (every hand joint) to ``planned``
    (every hand joint), squeezing to ``squeeze`` (actuated joints), releasing and
    settling; and its ``Start``.  ``object_q``: the object's joint values at its planned pose;
    ``centred``: the targets once a coupled gripper's jaws have come together (default
    ``squeeze``).

    While the object is held, each coupling (mimic equality) that ``planned`` breaks is
    off and its mimic joint is moved to its own planned value (the planner lets coupled
    digits stop on their own, docs/planner.md §1.4, as if the object slid); it comes back
    with the release, and the object then does slide.  A coupling ``planned`` satisfies
    (a centred gripper's) stays on, so that both jaws squeeze."""
    model = gm.model
    data = mujoco.MjData(model)
    for joint, value in object_q.items():
        if joint in gm.object_joints:
            data.qpos[gm.object_joints[joint]] = value
    for joint, value in open_q.items():
        if joint in gm.hand_joints:
            data.qpos[gm.hand_joints[joint]] = value
    hold_wrist(gm, data)
    off = [eq for eq in gm.couplings if not _satisfied(gm, eq, planned)]
    data.eq_active[off] = 0
    mujoco.mj_forward(model, data)
    acts = list(gm.actuators.items())
    ids = np.array([act for _, act in acts], dtype=int)
    q0 = np.array([open_q.get(joint, 0.0) for joint, _ in acts])
    q1 = np.array([planned.get(joint, q) for (joint, _), q in zip(acts, q0)])
    q2 = np.array([squeeze.get(joint, q) for (joint, _), q in zip(acts, q1)])
    q3 = q2 if centred is None else np.array([centred.get(joint, q) for (joint, _), q in zip(acts, q2)])
    coupled = {gm.model.jnt_qposadr[gm.model.eq_obj1id[eq]] for eq in gm.couplings if eq not in off}
    followers = [(gm.hand_joints[j], open_q.get(j, 0.0), planned.get(j, open_q.get(j, 0.0)))
                 for j in gm.hand_joints if j not in gm.actuators and gm.hand_joints[j] not in coupled]
    held_at = data.qpos[gm.free_qpos:gm.free_qpos + 7].copy()
    _ramp(gm, data, ids, q0, q1, CLOSE_TIME, record, "close", _holder(gm, held_at, followers, data, CLOSE_TIME))
    hold = _holder(gm, held_at, followers, data, 0.0)
    _ramp(gm, data, ids, q1, q1, CLOSE_TIME, record, "close", hold, until=lambda: _reached(gm, data, ids, q1))
    _ramp(gm, data, ids, q1, q2, SQUEEZE_TIME, record, "squeeze", hold)
    data.qvel[:] = 0.0                 # released at rest
    with _damped(gm, SETTLE_DAMPING):
        _centre(gm, data, ids, q2, q3, off, record)
        data.eq_active[off] = 1
        _ramp(gm, data, ids, q3, q3, SETTLE_TIME, record, "settle")
    _ramp(gm, data, ids, q3, q3, FREE_TIME, record, "settle")
    return data, start_of(gm, data)


@contextmanager
def _damped(gm: GraspModel, tau: float):
    """The object's free joint damped with time constant ``tau`` (s): a drag c m v and
    c I w with c = 1 / tau, as the support it stood on would dissipate (model restored after)."""
    model = gm.model
    dof = int(model.jnt_dofadr[model.body_jntadr[gm.object_root]])
    saved = model.dof_damping[dof:dof + 6].copy()
    if tau > 0:
        mass = float(sum(model.body_mass[b] for b in gm.object_bodies))
        inertia = float(np.mean(model.body_inertia[gm.object_root]))
        model.dof_damping[dof:dof + 3] = mass / tau
        model.dof_damping[dof + 3:dof + 6] = inertia / tau
    try:
        yield
    finally:
        model.dof_damping[dof:dof + 6] = saved


def _satisfied(gm: GraspModel, eq: int, planned: dict[str, float]) -> bool:
    """Whether the planned values already satisfy the coupling ``eq`` (``q = c0 + c1
    q_master``, to ``COUPLED``): a centred gripper's jaws, which then close and squeeze
    coupled, as the gripper does."""
    model = gm.model
    name = lambda joint: (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(joint)) or "")[5:]   # noqa: E731
    follower, master = name(model.eq_obj1id[eq]), name(model.eq_obj2id[eq])
    if follower not in planned or master not in planned:
        return False
    c0, c1 = float(model.eq_data[eq][0]), float(model.eq_data[eq][1])
    return abs(planned[follower] - (c0 + c1 * planned[master])) <= COUPLED


def _centre(gm: GraspModel, data: mujoco.MjData, ids: np.ndarray, q0: np.ndarray, q1: np.ndarray,
            couplings: list[int], record: Recorder | None) -> None:
    """The object free, over ``CENTRE_TIME`` on a cosine ramp, the servos' targets go from
    ``q0`` to ``q1`` and the mimic joint of each of ``couplings``, driven kinematically, from its own
    planned value to the value its coupling gives (``q = c0 + c1 q_master``): a coupled
    gripper's jaws come together and slide the object to the centre slowly, as the planner
    assumed, instead of snapping."""
    model = gm.model
    pairs = []
    for eq in couplings:
        follower, master = int(model.eq_obj1id[eq]), int(model.eq_obj2id[eq])
        c0, c1 = float(model.eq_data[eq][0]), float(model.eq_data[eq][1])
        address = int(model.jnt_qposadr[follower])
        pairs.append((address, int(model.jnt_dofadr[follower]), int(model.jnt_qposadr[master]), c0, c1,
                      float(data.qpos[address])))
    if not pairs:
        return
    chunks = max(1, int(round(CENTRE_TIME / model.opt.timestep)) // CHECK_EVERY)
    for i in range(chunks):
        s = 0.5 * (1.0 - math.cos(math.pi * (i + 1) / chunks))
        if ids.size:
            data.ctrl[ids] = q0 + s * (q1 - q0)
        for _ in range(CHECK_EVERY):
            for address, dof, master, c0, c1, start in pairs:
                data.qpos[address] = start + s * (c0 + c1 * float(data.qpos[master]) - start)
                data.qvel[dof] = 0.0
            mujoco.mj_step(model, data)
        if record is not None and (i % RECORD_EVERY == 0 or i == chunks - 1):
            record("settle", data)


def _reached(gm: GraspModel, data: mujoco.MjData, ids: np.ndarray, target: np.ndarray) -> bool:
    """Every actuated joint within its servo's saturation lag of its target, and every
    hand joint at rest (slower than ``REST_SPEED``)."""
    model = gm.model
    joints = model.actuator_trnid[ids, 0]
    q = data.qpos[model.jnt_qposadr[joints]]
    slide = model.jnt_type[joints] == mujoco.mjtJoint.mjJNT_SLIDE
    tolerance = np.where(slide, SATURATION_ERROR["prismatic"], SATURATION_ERROR["revolute"])
    dofs = [int(model.jnt_dofadr[model.actuator_trnid[i, 0]]) for i in ids]
    return bool(np.all(np.abs(q - target) <= tolerance) and np.all(np.abs(data.qvel[dofs]) <= REST_SPEED))


def _holder(gm: GraspModel, pose: np.ndarray, followers: list[tuple[int, float, float]], data: mujoco.MjData,
            ramp: float) -> Callable[[mujoco.MjData], None]:
    """Hold the object at ``pose`` (its free joint's qpos (7,)) and move each follower
    joint (qpos address, open value, planned value) from open to planned over ``ramp``
    seconds from now (0: at planned): reset before every step."""
    model = gm.model
    dof = int(model.jnt_dofadr[model.body_jntadr[gm.object_root]])
    start = float(data.time)
    qpos_to_dof = {int(model.jnt_qposadr[j]): int(model.jnt_dofadr[j]) for j in range(model.njnt)}

    def hold(d: mujoco.MjData) -> None:
        d.qpos[gm.free_qpos:gm.free_qpos + 7] = pose
        d.qvel[dof:dof + 6] = 0.0
        s = 1.0 if ramp <= 0 else min(1.0, (d.time - start) / ramp)
        for address, q_open, q_planned in followers:
            d.qpos[address] = q_open + s * (q_planned - q_open)
            d.qvel[qpos_to_dof[address]] = 0.0
    return hold


def _ramp(gm: GraspModel, data: mujoco.MjData, ids: np.ndarray, q0: np.ndarray, q1: np.ndarray, seconds: float,
          record: Recorder | None, phase: str, hold: Callable[[mujoco.MjData], None] | None = None,
          until: Callable[[], bool] | None = None) -> None:
    """Step for ``seconds`` (or until ``until()``) with the targets ramping from q0 to q1 in
    steps of CHECK_EVERY; ``hold`` runs before every single step."""
    chunks = max(1, int(round(seconds / gm.model.opt.timestep)) // CHECK_EVERY)
    for i in range(chunks):
        if ids.size:     # a cosine ramp: the targets start and stop at rest
            data.ctrl[ids] = q0 + 0.5 * (1.0 - math.cos(math.pi * (i + 1) / chunks)) * (q1 - q0)
        if hold is None:
            mujoco.mj_step(gm.model, data, CHECK_EVERY)
        else:
            for _ in range(CHECK_EVERY):
                hold(data)
                mujoco.mj_step(gm.model, data)
            hold(data)
        if record is not None and (i % RECORD_EVERY == 0 or i == chunks - 1):
            record(phase, data)
        if until is not None and until():
            return


def hold_wrist(gm: GraspModel, data: mujoco.MjData, pose: np.ndarray | None = None) -> None:
    """Put the mocap wrist at ``pose`` (4, 4), or at the grasp's wrist pose."""
    if pose is None:
        data.mocap_pos[0] = gm.model.body_pos[gm.mocap_body]
        data.mocap_quat[0] = gm.model.body_quat[gm.mocap_body]
        return
    data.mocap_pos[0] = pose[:3, 3]
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(pose[:3, :3]).reshape(9))
    data.mocap_quat[0] = quat


def start_of(gm: GraspModel, data: mujoco.MjData) -> Start:
    """The object's offset from its planned pose (the identity) and MuJoCo's contacts."""
    rotation = data.xmat[gm.object_root].reshape(3, 3)
    angle = math.acos(max(-1.0, min(1.0, (np.trace(rotation) - 1.0) / 2.0)))
    # the environment's geoms are the world body's (0): a contact with them is no hand contact
    pairs = [(int(gm.model.geom_bodyid[data.contact[i].geom1]), int(gm.model.geom_bodyid[data.contact[i].geom2]))
             for i in range(data.ncon)]
    pairs = [p for p in pairs if 0 not in p]
    bodies = {b for p in pairs for b in p}
    links = sorted(gm.body_name(b) for b in bodies if b not in gm.object_bodies)
    stable = bool(np.isfinite(data.qpos).all()) and not data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
    return Start(tuple(float(v) for v in data.xpos[gm.object_root]), angle, len(pairs), tuple(links), stable)


def wrist_pose(data: mujoco.MjData) -> np.ndarray:
    """(4, 4) the mocap wrist's pose in the world."""
    pose = np.eye(4)
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, data.mocap_quat[0])
    pose[:3, :3] = rotation.reshape(3, 3)
    pose[:3, 3] = data.mocap_pos[0]
    return pose


def object_in_hand(gm: GraspModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """The object's centre of mass (3,) and root rotation (3, 3) in the frame of the
    hand's root link."""
    inverse = data.xmat[gm.hand_body].reshape(3, 3).T
    com = inverse @ (data.subtree_com[gm.object_root] - data.xpos[gm.hand_body])
    return com, inverse @ data.xmat[gm.object_root].reshape(3, 3)


def deviation(ref: tuple[np.ndarray, np.ndarray], now: tuple[np.ndarray, np.ndarray]) -> tuple[float, float]:
    """(displacement m, rotation rad) between two ``object_in_hand`` poses."""
    displacement = float(np.linalg.norm(now[0] - ref[0]))
    cos = (np.trace(ref[1].T @ now[1]) - 1.0) / 2.0
    return displacement, float(math.acos(max(-1.0, min(1.0, cos))))


def copy_data(gm: GraspModel, src: mujoco.MjData) -> mujoco.MjData:
    """A fresh MjData in the state of ``src`` (time, positions, velocities, controls,
    mocap, active equalities), forward-computed."""
    dst = mujoco.MjData(gm.model)
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(gm.model, spec))
    mujoco.mj_getState(gm.model, src, state, spec)
    mujoco.mj_setState(gm.model, dst, state, spec)
    mujoco.mj_forward(gm.model, dst)
    return dst


def run(gm: GraspModel, data: mujoco.MjData, seconds: float, ref: tuple[np.ndarray, np.ndarray],
        before_step: Callable[[float], None] | None = None, record: Recorder | None = None,
        name: str = "") -> tuple[float, float, bool]:
    """Step ``data`` for ``seconds``; the object's largest deviation from ``ref`` (in the
    hand's frame) sampled every CHECK_EVERY steps, and whether the simulation stayed
    finite.  ``before_step(t)``, t the time into the run (s), moves the wrist."""
    model = gm.model
    worst = (0.0, 0.0)
    chunks = max(1, int(round(seconds / model.opt.timestep)) // CHECK_EVERY)
    for i in range(chunks):
        if before_step is not None:
            before_step((i + 1) * CHECK_EVERY * model.opt.timestep)
        mujoco.mj_step(model, data, CHECK_EVERY)
        if not np.isfinite(data.qpos).all() or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            return math.inf, math.inf, False
        now = deviation(ref, object_in_hand(gm, data))
        worst = (max(worst[0], now[0]), max(worst[1], now[1]))
        if record is not None and (i % RECORD_EVERY == 0 or i == chunks - 1):
            record(name, data)
    return worst[0], worst[1], True


def disturb(gm: GraspModel, settled: mujoco.MjData, wrench: np.ndarray, per_body: bool, seconds: float = TEST_TIME,
            record: Recorder | None = None, name: str = "") -> tuple[float, float, bool]:
    """One constant-wrench test from the settled state: the largest displacement (m) and
    rotation (rad) of the object, and whether the simulation stayed finite.

    ``wrench`` (6,): force (N) and torque (N.m, about the object's centre of mass), world
    frame.  ``per_body``: the force is an acceleration field (gravity): each object body
    gets ``mass_i / total mass`` of it at its own centre of mass."""
    data = copy_data(gm, settled)
    masses = {b: float(gm.model.body_mass[b]) for b in gm.object_bodies}
    total = sum(masses.values()) or 1.0
    data.xfrc_applied[:] = 0.0          # MuJoCo keeps applied forces from step to step
    if per_body:
        for b, mass in masses.items():
            data.xfrc_applied[b, :3] = wrench[:3] * mass / total
    else:   # at the root body's centre of mass: the torque carries the lever arm
        lever = data.subtree_com[gm.object_root] - data.xipos[gm.object_root]
        data.xfrc_applied[gm.object_root, :3] = wrench[:3]
        data.xfrc_applied[gm.object_root, 3:] = wrench[3:] + np.cross(lever, wrench[:3])
    return run(gm, data, seconds, object_in_hand(gm, data), record=record, name=name)


def held(displacement: float, rotation: float) -> bool:
    return displacement <= HOLD_DISPLACEMENT and rotation <= HOLD_ROTATION


def push_threshold(lower: float | None, upper: float | None, q0: float, direction: int) -> float:
    """How far (rad or m, > 0) a joint must move from ``q0`` in ``direction`` (+1/-1)."""
    limit = upper if direction > 0 else lower
    if limit is None or not math.isfinite(limit):
        return PUSH_UNLIMITED
    room = abs(limit - q0)
    return PUSH_FRACTION * room if room > 0 else math.inf


__all__ = ["ENGINE", "Start", "copy_data", "disturb", "grasp_start", "held", "object_in_hand", "push_threshold",
           "run"]
