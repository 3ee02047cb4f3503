"""The MuJoCo model of one grasp: the object free, the hand held at the wrist pose.

Built with MuJoCo's ``MjSpec`` from the same URDF files the planner analysed
(``planner.physics.robots`` reads them):

* **Object**: its URDF (MuJoCo's own URDF importer, static links kept as bodies:
  ``fusestatic`` off) with a free joint on its root link, placed at the identity: the
  world frame is the object's base frame at the start (``planner.physics.replay`` holds
  it there while the hand closes).  Its own joints stay, with the URDF's limits (and damping/friction when the URDF states
  them); masses and inertias come from the URDF ``<inertial>`` elements, repaired where
  MuJoCo would refuse them or they are implausible (``planner.physics.inertia``).
* **Hand**: its URDF, or the subtree below ``root_link`` of a larger robot (an arm with its
  hand), on a free joint at the grasp's wrist pose (that link in the object frame) and
  welded (stiffly, as the contacts) to a *mocap* body there: the arm.  The wrist moves
  only when a protocol moves the mocap body, and then with real velocities.  One position actuator per
  actuated (non-mimic) joint of the attached subtree with force limit = the URDF
  ``effort`` (``DEFAULT_EFFORT`` when absent), stiffness ``effort / SATURATION_ERROR`` (so
  it pushes with its full effort once the joint lags its target by 0.01 rad or 1 mm: a
  finger blocked by the object squeezes with its rated effort) and critical damping.
  Mimic joints become joint equality constraints (MuJoCo's URDF importer does this).
  Every hand joint gets at least ``HAND_DAMPING`` for a stable close, and each servo's
  joint (and its mimics) at least the armature (rotor inertia) ``kp * TIMESTEP^2`` at
  which the step still resolves the servo's ringing (``_armature``).
* **Contacts**: only hand-object pairs collide (``contype``/``conaffinity``).  The
  object's geoms carry the contact parameters (``priority`` 1, so MuJoCo uses them for
  each hand-object pair): sliding friction = the GDDL ``Friction`` of the pair for that
  object link, and ``condim`` from the hand's contact model: frictionless → 1, point
  with friction → 3, soft finger → 4 with torsional coefficient ``(2/3) mu a`` (a
  uniform-pressure disk of the hand's ``contact_radius`` a, as ``planner.criteria.evaluate``).
  Meshes are MuJoCo meshes, which MuJoCo collides as their convex hulls: a concave one
  is cut into convex parts first (``planner.physics.parts``), and
  ``planner.physics.penetration`` measures what remains for each planned contact.

Gravity is off in the model: ``planner.physics.replay`` applies the disturbances.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from gddl_lang import model as m

from planner.results.physics_record import PhysicsRepair
from planner.physics.robots import ModelError, robot_spec
from planner.physics.scenery import add_scenery
from planner.problem.model import Environment

ENGINE = f"mujoco {mujoco.__version__}"
DEFAULT_EFFORT = 5.0          # N.m (revolute) or N (prismatic) when the URDF has no effort
# rad (revolute) or m (prismatic): the actuator gives its full effort beyond this lag, so
# a finger blocked by the object before its close value squeezes with its URDF effort.
SATURATION_ERROR = {"revolute": 0.01, "continuous": 0.01, "prismatic": 0.001}
HAND_DAMPING = 0.05           # N.m.s/rad (N.s/m) on every hand joint
TIMESTEP = 0.001              # s
IMPRATIO = 10.0               # frictional-to-normal constraint impedance ratio
# Contacts and couplings stiffer than MuJoCo's defaults (0.02 s; 0.9, 0.95): its soft
# constraints scale with the lighter body's mass, and a 0.1 kg object squeezed by a finger
# would sink millimetres into it (docs/planner.md §7.1).  0.004 s is twice the step MuJoCo
# asks for at least.
CONTACT_SOLREF = (0.004, 1.0)         # time constant (s), damping ratio
CONTACT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)   # impedance at 0 and at 1 mm of penetration
_HAND, _OBJECT = 1, 2         # contype bits: hand geoms collide with object geoms only


def _quiet(message: str) -> None:
    """MuJoCo's warnings would go to stdout and to MUJOCO_LOG.TXT in the working folder (a
    file outside the workspace); the replay reads the simulation's warning counters instead
    (``planner.physics.replay``)."""


mujoco.set_mju_user_warning(_quiet)


@dataclass(frozen=True, eq=False)
class GraspModel:
    """A compiled model of one grasp.

    ``actuators``: hand joint name → actuator id.  ``hand_joints``: hand joint name →
    qpos address.  ``object_joints``: object joint name → qpos address (the free joint
    excluded).  ``object_bodies``: body ids of the object's links.  ``object_root``:
    body id of the object's root link; ``free_qpos``: qpos address of its free joint
    (position (3,), then quaternion w x y z).  ``mocap_body``: body id of the wrist (a
    mocap body) the hand's root body ``hand_body`` is welded to.
    ``couplings``: the joint equalities of the hand (its mimic joints).  ``repairs``: the
    inertias changed (``planner.physics.inertia``).  ``spec``: the specification the model
    was compiled from (``planner.physics.export`` writes it).
    """

    model: mujoco.MjModel = field(repr=False)
    actuators: dict[str, int]
    hand_joints: dict[str, int]
    object_joints: dict[str, int]
    object_bodies: tuple[int, ...]
    object_root: int
    free_qpos: int
    mocap_body: int
    hand_body: int
    couplings: tuple[int, ...] = ()
    repairs: tuple[PhysicsRepair, ...] = ()
    spec: mujoco.MjSpec | None = field(default=None, repr=False)

    def body_name(self, body: int) -> str:
        """The URDF link name of a body (without the ``obj/`` or ``hand/`` prefix)."""
        name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, body) or ""
        return name.split("/", 1)[1] if "/" in name else name


def build_model(object_robot: m.UrdfRobot, hand_robot: m.UrdfRobot, wrist_pose: np.ndarray,
                friction: dict[str, float], default_mu: float, contact_model: str,
                contact_radius: float, root_link: str | None = None, cache: Path | None = None,
                decompose: bool = True, scenery: Environment | None = None) -> GraspModel:
    """The MuJoCo model of a grasp.

    Args:
        object_robot / hand_robot: the URDF robots of the problem (semantic model).
        wrist_pose: (4, 4) the hand's root link (``root_link``, else the URDF's root) in
            the object base frame, m.
        friction: Coulomb coefficient per object link; ``default_mu`` for other links.
        contact_model: ``frictionless``, ``point`` or ``soft``.
        contact_radius: a soft finger's contact radius, m.
        cache: the workspace's mesh cache (convex parts of concave meshes), or None;
            ``decompose`` False replays concave meshes as their hulls.
        root_link: the link the hand starts at inside a larger robot (None: the robot's
            root, ``hand_robot.root``: the root link a manipulator's ``root_link`` names).
        scenery: what is around the object, as static geoms (``planner.physics.scenery``).
    Raises ModelError when a URDF cannot be read or compiled by MuJoCo.
    """
    scene = mujoco.MjSpec()
    scene.modelname = "grasp"
    scene.option.timestep = TIMESTEP
    scene.option.gravity = [0.0, 0.0, 0.0]
    scene.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Elliptic friction cones and a high impratio: MuJoCo's advice against the creep of soft
    # contacts under sustained tangential load (documentation, "Computation: Contact").
    scene.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    scene.option.impratio = IMPRATIO
    scene.compiler.fusestatic = False
    obj, obj_root, obj_repairs = robot_spec(object_robot, None, cache, decompose)
    hand, hand_root, hand_repairs = robot_spec(hand_robot, root_link or hand_robot.root, cache, decompose)
    obj_root.add_freejoint(name="object_free")
    root_name = f"obj/{obj_root.name}"
    _object_contacts(obj, friction, default_mu, contact_model, contact_radius)
    for geom in hand.geoms:
        geom.contype, geom.conaffinity = _HAND, _OBJECT
    efforts = _hand_efforts(hand)
    scene.worldbody.add_frame().attach_body(obj_root, "obj/", "")
    pos, quat = [float(v) for v in wrist_pose[:3, 3]], _wxyz(wrist_pose[:3, :3])
    scene.worldbody.add_body(name="wrist", mocap=True, pos=pos, quat=quat)
    attached = scene.worldbody.add_frame().attach_body(hand_root, "hand/", "")
    attached.pos, attached.quat = pos, quat              # the wrist pose is this link's
    attached.add_freejoint(name="wrist_free")
    # the arm: the hand welded to the mocap wrist, so that a moving wrist moves it with
    # real velocities (a mocap body has none, and friction would not drag the object)
    weld = scene.add_equality(type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY, name="arm",
                              name1=attached.name, name2="wrist")
    weld.solref, weld.solimp = list(CONTACT_SOLREF), list(CONTACT_SOLIMP)
    # data: anchor (3), relative pose (position 3, quaternion 4), torque scale, ...: the anchor
    # at the hand's origin and the identity (the MjSpec default anchor lies 1 m away, which
    # turned the wrist's small rotational compliance into millimetres of sag)
    data = np.array(weld.data, dtype=float)
    data[:11] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    weld.data = data
    hand_joints = {j.name: j for j in scene.joints}
    gains = {}
    for j in hand_robot.joints:
        if not j.movable or j.mimic or f"hand/{j.name}" not in hand_joints:
            continue
        effort = efforts.get(j.name, DEFAULT_EFFORT)
        gains[j.name] = effort / SATURATION_ERROR[j.joint_type]
        act = scene.add_actuator(name=f"act/{j.name}", target=f"hand/{j.name}",
                                 trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=gains[j.name])
        act.forcelimited = True
        act.forcerange = [-effort, effort]
    _armature(hand_robot, hand_joints, gains)
    for eq in scene.equalities:      # the arm, and the hand's couplings (mimic joints), as stiff as the contacts
        eq.solref = list(CONTACT_SOLREF)
        eq.solimp = list(CONTACT_SOLIMP)
    if scenery:
        add_scenery(scene, scenery, _HAND, _OBJECT, CONTACT_SOLREF, CONTACT_SOLIMP)
    _drop_unused(scene)
    try:
        model = scene.compile()
    except Exception as error:     # MuJoCo raises ValueError with its compiler message
        raise ModelError(f"MuJoCo cannot compile the grasp: {error}") from None
    _damp_actuators(model, scene)
    return _grasp_model(model, scene, root_name, attached.name, tuple(obj_repairs + hand_repairs))


def _object_contacts(obj: mujoco.MjSpec, friction: dict[str, float], default_mu: float, contact_model: str,
                     contact_radius: float) -> None:
    torsional = contact_model == "soft"
    condim = {"frictionless": 1, "point": 3, "soft": 4}[contact_model]
    for geom in obj.geoms:
        mu = float(friction.get(geom.parent.name, default_mu))
        geom.friction = [mu, (2.0 / 3.0) * mu * contact_radius if torsional else 0.0, 0.0]
        geom.condim = condim
        geom.priority = 1
        geom.solref = list(CONTACT_SOLREF)
        geom.solimp = list(CONTACT_SOLIMP)
        geom.contype, geom.conaffinity = _OBJECT, _HAND


def _hand_efforts(hand: mujoco.MjSpec) -> dict[str, float]:
    """Each hand joint's effort limit (MuJoCo's import of ``<limit effort>``), damping floored."""
    efforts = {}
    for joint in hand.joints:
        joint.damping = np.maximum(np.asarray(joint.damping, dtype=float), HAND_DAMPING)
        effort = float(np.asarray(joint.actfrcrange)[1])
        if not (math.isfinite(effort) and effort > 0):
            effort = DEFAULT_EFFORT
            joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
        efforts[joint.name] = effort
    return efforts


def _armature(hand_robot: m.UrdfRobot, joints: dict[str, mujoco.MjsJoint], gains: dict[str, float]) -> None:
    """Each servo's joint, and each joint that mimics it, gets at least the armature (rotor
    inertia, kg m^2 or kg) ``kp * TIMESTEP^2``: a servo of stiffness kp
    on a joint of inertia I rings at omega = sqrt(kp / I), and the step resolves it only
    while omega * TIMESTEP <= 1.  A finger link of 10 g (the Allegro's) under a servo
    pushing 15 N.m at 0.01 rad has omega * TIMESTEP near 40: its contact forces then
    chatter and the object works loose (docs/planner.md §7.1).  A URDF has no armature;
    a geared motor's is its rotor inertia times the gear ratio squared."""
    for j in hand_robot.joints:
        master = j.mimic or j.name
        joint = joints.get(f"hand/{j.name}")
        if joint is None or master not in gains:
            continue
        floor = gains[master] * TIMESTEP ** 2 * (j.multiplier ** 2 if j.mimic else 1.0)
        joint.armature = max(float(joint.armature), floor)


def _drop_unused(scene: mujoco.MjSpec) -> None:
    """Delete the meshes no geom uses (an arm's links when only its hand is attached), so
    that MuJoCo neither reads nor compiles them."""
    used = {g.meshname for g in scene.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH}
    for mesh in list(scene.meshes):
        if mesh.name not in used:
            scene.delete(mesh)


def _grasp_model(model: mujoco.MjModel, scene: mujoco.MjSpec, root_name: str, hand_name: str,
                 repairs: tuple[PhysicsRepair, ...]) -> GraspModel:
    name = lambda kind, i: mujoco.mj_id2name(model, kind, i)   # noqa: E731
    joints = {name(mujoco.mjtObj.mjOBJ_JOINT, i): int(model.jnt_qposadr[i]) for i in range(model.njnt)}
    hand_joints = {n[5:]: a for n, a in joints.items() if n.startswith("hand/")}
    object_joints = {n[4:]: a for n, a in joints.items() if n.startswith("obj/") and n != "obj/object_free"}
    bodies = tuple(i for i in range(model.nbody) if (name(mujoco.mjtObj.mjOBJ_BODY, i) or "").startswith("obj/"))
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root_name)
    if root < 0:
        raise ModelError(f"the object's root link {root_name[4:]} is missing from the MuJoCo model")
    actuators = {name(mujoco.mjtObj.mjOBJ_ACTUATOR, i)[4:]: i for i in range(model.nu)}
    hand_ids = {i for i in range(model.njnt) if (name(mujoco.mjtObj.mjOBJ_JOINT, i) or "").startswith("hand/")}
    couplings = tuple(i for i in range(model.neq) if model.eq_type[i] == mujoco.mjtEq.mjEQ_JOINT
                      and int(model.eq_obj1id[i]) in hand_ids)
    return GraspModel(model, actuators, hand_joints, object_joints, bodies, root, joints["obj/object_free"],
                      mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "wrist"),
                      mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, hand_name), couplings, repairs, scene)


def _damp_actuators(model: mujoco.MjModel, scene: mujoco.MjSpec) -> None:
    """Critical damping for each position servo: kv = 2 sqrt(kp M), M the joint's
    diagonal inertia at qpos0 (the implicit integrator takes kv implicitly, so stiff
    servos stay stable at the time step); written into the spec too, for the export."""
    for i, act in zip(range(model.nu), scene.actuators):
        dof = model.jnt_dofadr[model.actuator_trnid[i, 0]]
        kp = float(model.actuator_gainprm[i, 0])
        model.actuator_biasprm[i, 2] = -2.0 * math.sqrt(kp * float(model.dof_M0[dof]))
        bias = np.array(act.biasprm, dtype=float)
        bias[2] = model.actuator_biasprm[i, 2]
        act.biasprm = bias


def _wxyz(rotation: np.ndarray) -> list[float]:
    x, y, z, w = Rotation.from_matrix(rotation).as_quat()
    return [float(w), float(x), float(y), float(z)]
