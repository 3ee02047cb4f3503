"""The grasp planning problem of one ``GraspSpecification``, built from the analysed
semantic model (never from text).

* **Object**: every collision element of the object's URDF links as collision
  geometry, posed at the object's default joint configuration (every degree of
  freedom at 0, clipped into its limits); primitives become FCL primitives, meshes
  BVH models (loaded with trimesh, URDF scale applied).  Mass and centre of mass
  from the URDF ``<inertial>`` elements, and the object's max radius (the largest
  distance from the centre of mass to its geometry) for the torque scale.
* **Frames**: the object's base frame is its root link's frame; a ``RealRegion``'s
  origin frame is its link's frame; every other frame is placed by the object's
  ``transformations`` (Poses), chained from frames already placed.
* **Regions**: real regions (a link), marker regions (a shape over a link) and
  virtual links (a shape on a frame).  GDDL shapes: cylinder and box centred on the
  origin frame, cone with its apex at the origin opening along +z.
* **Hand**: kinematics, collision geometry per link, palm and digits, and every
  subconfiguration's grasp frame (its ``pose`` relative to the hand's base frame =
  the hand's root link frame) and joint values (open and close, SI).
* **Choices**: the feasible subconfiguration choices of the hand-feasibility check
  (thesis algorithm 3), each with its template's approach sampler and frame and the
  main strategy's subconfiguration.
* **Friction**: the ``Friction`` of the hand's material and the object's material
  (or a real region's own material, per link).  When none is stated the planner
  uses ``DEFAULT_FRICTION`` = 0.5 and says so in ``Problem.notes``.

Poses are (4, 4) homogeneous transforms in metres; "object frame" is the object's
base frame.  ``build_problem`` never raises on user input: it returns a
``ProblemError`` with the reason and the specification's error diagnostics.
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from gddl_lang import model as m
from gddl_lang.checks.feasibility import feasible_choices
from gddl_lang.diagnostics import ERROR, Diagnostic

from planner import collision as col
from planner.kinematics import KinematicTree, chain_joints, clip_to_limits, kinematic_tree, link_poses
from planner.sampling import SamplerSpec, sampler_spec
from planner.settings import CONTACT_MODELS, DEFAULT_CONTACT_RADIUS

DEFAULT_FRICTION = 0.5


# ---- data ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Part:
    """One collision element of a link, in the link frame.

    ``origin`` (4, 4): pose of the FCL geometry in the link frame.  ``center`` (3,)
    and ``radius`` (m): a bounding sphere in the link frame.  ``thickness`` (m): the
    element's smallest extent.  ``vertices``/``faces``: the mesh (link frame), for
    meshes only.
    """

    link: str
    kind: str
    dimensions: tuple[float, ...]
    origin: np.ndarray = field(repr=False)
    geometry: col.Geometry = field(repr=False)
    center: np.ndarray = field(repr=False)
    radius: float
    thickness: float
    vertices: np.ndarray | None = field(default=None, repr=False)
    faces: np.ndarray | None = field(default=None, repr=False)


@dataclass(frozen=True, eq=False)
class PlacedPart:
    """A part placed in the object frame: ``pose`` (4, 4) of its geometry, its
    collision object and its bounding sphere ``center`` (3,), object frame."""

    part: Part
    pose: np.ndarray = field(repr=False)
    obj: col.CollisionObject = field(repr=False)
    center: np.ndarray = field(repr=False)


@dataclass(frozen=True, eq=False)
class Region:
    """A region of the object.  ``kind``: RealRegion, MarkerRegion or VirtualLink.
    ``link``: the object link (real and marker regions).  ``shape``: GDDL shape
    kind (cone, cylinder, box, sphere) or None; ``dimensions`` its SI dimensions as
    written; ``frame`` (4, 4) the origin frame in the object frame; ``placed``: the
    shape as collision geometry (FCL conventions), None for real regions."""

    name: str
    qname: str
    kind: str
    link: str | None
    shape: str | None
    dimensions: tuple[float, ...]
    frame: np.ndarray = field(repr=False)
    placed: PlacedPart | None = field(default=None, repr=False)


@dataclass(frozen=True, eq=False)
class ObjectModel:
    """The object at its default configuration, everything in its base frame."""

    name: str
    qname: str
    tree: KinematicTree
    joint_values: Mapping[str, float]
    link_poses: Mapping[str, np.ndarray] = field(repr=False)
    parts: tuple[PlacedPart, ...] = field(repr=False)
    mass: float
    center_of_mass: np.ndarray = field(repr=False)
    max_radius: float
    frames: Mapping[str, np.ndarray] = field(repr=False)
    regions: tuple[Region, ...] = field(repr=False)
    friction: Mapping[str, float] = field(repr=False)      # mu per object link

    def region(self, name: str) -> Region | None:
        return next((r for r in self.regions if r.name == name or r.qname == name), None)


@dataclass(frozen=True)
class JointSetting:
    """A joint's open and close value (rad or m)."""

    joint: str
    open: float
    close: float


@dataclass(frozen=True, eq=False)
class SubConfiguration:
    """``grasp_frame`` (4, 4): the subconfiguration's grasp frame in the hand's base
    (root link) frame."""

    name: str
    grasp: str | None
    grasp_frame: np.ndarray = field(repr=False)
    values: tuple[JointSetting, ...]
    frame: str | None = None          # the task_frame's name, e.g. "{grasp}"


@dataclass(frozen=True)
class Digit:
    """A thumb or finger: its chain from ``root`` to ``tip`` (joint names)."""

    name: str
    kind: str
    root: str
    tip: str
    joints: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class HandModel:
    name: str
    qname: str
    tree: KinematicTree
    parts: Mapping[str, tuple[Part, ...]] = field(repr=False)   # by link, link frame
    palm_links: tuple[str, ...]
    digits: tuple[Digit, ...]
    subconfigurations: Mapping[str, SubConfiguration] = field(repr=False)


@dataclass(frozen=True, eq=False)
class TaskModel:
    """A primitive task with its criteria.  ``joint``/``link``: the object joint or
    link an activation task names; ``direction`` +1 / -1 (Positive / Negative)."""

    name: str
    qname: str
    kind: str
    criteria: tuple[m.Criterion, ...] = field(repr=False)
    decl: m.PrimitiveTaskDecl = field(repr=False)
    joint: str | None = None
    link: str | None = None
    direction: int = 1


@dataclass(frozen=True, eq=False)
class ChoiceModel:
    """One feasible choice: per strategy (task qname, role) its subconfiguration,
    the main strategy's subconfiguration, and the template's approach."""

    template: str
    strategies: tuple[tuple[str, str, str], ...]      # (task qname, role, subconfiguration)
    main: str
    sampler: SamplerSpec
    approach_frame: np.ndarray = field(repr=False)

    @property
    def label(self) -> str:
        return f"{self.template}: " + " + ".join(s for _, _, s in self.strategies)

    @property
    def subconfigurations(self) -> tuple[str, ...]:
        return tuple(s for _, _, s in self.strategies)


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything the planner needs for one specification.  ``roots`` and
    ``specification`` rebuild it (``rebuild``).  It pickles (to worker processes,
    whatever their start method): FCL objects are built again from their geometry,
    and the analysis travels as ``portable_analysis``, so a worker never analyses."""

    specification: str
    roots: tuple[str, ...]
    analysis: object = field(repr=False)
    object: ObjectModel = field(repr=False)
    hand: HandModel = field(repr=False)
    tasks: tuple[TaskModel, ...] = field(repr=False)
    choices: tuple[ChoiceModel, ...] = field(repr=False)
    mu: float = DEFAULT_FRICTION
    notes: tuple[str, ...] = ()
    contact_model: str | None = None        # the hand's: frictionless, point or soft; None = unstated
    contact_radius: float = DEFAULT_CONTACT_RADIUS   # m, a soft finger's contact patch radius

    def __reduce__(self):
        values = [getattr(self, f.name) for f in dataclasses.fields(self)]
        values[2] = portable_analysis(self.analysis)
        return Problem, tuple(values)


@dataclass(frozen=True)
class _SI:
    """A quantity's SI magnitude, standing in for its pint value in a portable analysis."""

    magnitude: float


def portable_analysis(analysis):
    """The parts of an analysis the planner reads while it plans (declarations,
    resolutions, SI values), as a picklable ``Analysis``: pint values become their SI
    magnitudes (``si`` answers the same; ``value`` has no units), and the
    diagnostics, timings and check results are left out."""
    if all(isinstance(v, _SI) for v in analysis.values.values()):
        return analysis
    return dataclasses.replace(
        analysis, files=dict(analysis.files), robots=dict(analysis.robots), diagnostics=(), timings={},
        extras={}, by_path={}, values={q: _SI(float(v.magnitude)) for q, v in analysis.values.items()})


@dataclass(frozen=True)
class ProblemError:
    """Why no problem could be built; ``diagnostics`` are the specification's errors."""

    specification: str
    reason: str
    diagnostics: tuple[Diagnostic, ...] = ()


class _Fail(Exception):
    """Internal: a user-input problem that stops building (becomes ProblemError)."""


# ---- building -----------------------------------------------------------------------

def build_problem(analysis, spec_name: str, roots: Sequence[str | os.PathLike] = ()) -> Problem | ProblemError:
    """The problem of specification ``spec_name`` (simple or qualified name).

    Returns a ProblemError when the specification has error diagnostics (anything in
    the declarations it depends on) or lacks what the planner needs."""
    spec = find_specification(analysis, spec_name)
    if spec is None:
        names = sorted(d.qname for d in analysis.decls(m.SpecificationDecl))
        return ProblemError(spec_name, f"no GraspSpecification '{spec_name}' (there are: "
                            f"{', '.join(names) or 'none'})")
    errors = specification_errors(analysis, spec)
    if errors:
        return ProblemError(spec.qname, f"specification '{spec.qname}' has {len(errors)} error(s)", errors)
    try:
        return _build(analysis, spec, tuple(str(r) for r in roots))
    except _Fail as fail:
        return ProblemError(spec.qname, str(fail))


def rebuild(roots: Sequence[str], spec_name: str) -> Problem | ProblemError:
    """Analyse ``roots`` and build the problem again (used by worker processes)."""
    from gddl_lang.analysis import analyze
    return build_problem(analyze(list(roots)), spec_name, roots)


def find_specification(analysis, name: str) -> m.SpecificationDecl | None:
    decl = analysis.lookup(name, "specification")
    if isinstance(decl, m.SpecificationDecl):
        return decl
    found = [d for d in analysis.decls(m.SpecificationDecl) if d.name == name or d.qname == name]
    return found[0] if len(found) == 1 else None


def _build(analysis, spec: m.SpecificationDecl, roots: tuple[str, ...]) -> Problem:
    hand_decl = _target(analysis, spec.manipulator, m.ManipulatorDecl, "manipulator")
    proto = _target(analysis, spec.prototype, m.PrototypeDecl, "prototype")
    obj_decl = _target(analysis, proto.object, m.ObjectDecl, "object")
    task_decl = _target(analysis, proto.task, m.ManipulationTaskDecl, "task")
    obj_robot = _target(analysis, obj_decl.kinematics, m.UrdfRobot, "object kinematics")
    hand_robot = _target(analysis, hand_decl.kinematics, m.UrdfRobot, "hand kinematics")
    notes: list[str] = []
    obj = _object_model(analysis, obj_decl, obj_robot, hand_decl, notes)
    hand = _hand_model(analysis, hand_decl, hand_robot)
    tasks = tuple(_task_model(analysis, t, obj_robot) for t in task_decl.tasks)
    choices = tuple(_choice_model(analysis, c, obj) for c in feasible_choices(analysis, spec))
    if not choices:
        raise _Fail(f"'{hand_decl.name}' has no feasible subconfiguration choice for '{proto.name}'")
    mu = obj.friction.get(obj.tree.root, DEFAULT_FRICTION)
    model = {v: k for k, v in CONTACT_MODELS.items()}.get(hand_decl.contact_model or "")
    radius = analysis.si(hand_decl.contact_radius) if hand_decl.contact_radius is not None else None
    if model == "soft" and radius is None:
        notes.append(f"'{hand_decl.name}' gives no contact_radius: soft-finger contacts of "
                     f"{DEFAULT_CONTACT_RADIUS * 1000:g} mm radius assumed")
    return Problem(spec.qname, roots, analysis, obj, hand, tasks, choices, mu, tuple(notes), model,
                   float(radius) if radius is not None and float(radius) > 0 else DEFAULT_CONTACT_RADIUS)


def _target(analysis, ref, cls, what: str):
    decl = analysis.target(ref)
    if not isinstance(decl, cls):
        raise _Fail(f"the {what} '{ref.text if ref is not None else '?'}' does not resolve")
    return decl


# ---- object -------------------------------------------------------------------------

def _object_model(analysis, decl: m.ObjectDecl, robot: m.UrdfRobot, hand: m.ManipulatorDecl,
                  notes: list[str]) -> ObjectModel:
    tree = kinematic_tree(robot)
    q = clip_to_limits(tree, {name: 0.0 for name in tree.dofs})
    poses = link_poses(tree, q)
    parts = []
    for link in robot.links:
        for part in link_parts(robot, link):
            pose = poses[link.name] @ part.origin
            center = poses[link.name][:3, :3] @ part.center + poses[link.name][:3, 3]
            parts.append(PlacedPart(part, pose, col.collision_object(part.geometry, pose), center))
    if not parts:
        raise _Fail(f"object '{decl.name}' has no collision geometry in its URDF")
    mass, com = _mass(robot, poses)
    radius = max(_far_distance(p, com) for p in parts)
    regions_decls = [analysis.target(r) for r in decl.regions]
    regions_decls = [r for r in regions_decls if isinstance(r, m.RegionDecl)]
    frames = _object_frames(analysis, decl, robot, poses, regions_decls)
    regions = tuple(_region(analysis, r, frames) for r in regions_decls)
    friction = _friction(analysis, decl, hand, regions_decls, robot, notes)
    return ObjectModel(decl.name, decl.qname, tree, q, poses, tuple(parts), mass, com, radius,
                       frames, regions, friction)


def link_parts(robot: m.UrdfRobot, link: m.UrdfLink) -> list[Part]:
    """The collision elements of ``link`` as parts (link frame)."""
    return [_part(robot, link.name, g) for g in link.collisions]


def _part(robot: m.UrdfRobot, link: str, g: m.UrdfGeometry) -> Part:
    origin = np.asarray(g.origin, dtype=float)
    if g.kind == "box":
        size = tuple(float(v) for v in g.params)
        return Part(link, "box", size, origin, col.box(size), origin[:3, 3].copy(),
                    0.5 * float(np.linalg.norm(size)), min(size))
    if g.kind == "cylinder":
        r, length = float(g.params[0]), float(g.params[1])
        return Part(link, "cylinder", (r, length), origin, col.cylinder(r, length),
                    origin[:3, 3].copy(), math.hypot(r, 0.5 * length), min(2 * r, length))
    if g.kind == "sphere":
        r = float(g.params[0])
        return Part(link, "sphere", (r,), origin, col.sphere(r), origin[:3, 3].copy(), r, 2 * r)
    if g.kind == "mesh":
        vertices, faces = _load_mesh(robot, g)
        local = vertices @ origin[:3, :3].T + origin[:3, 3]
        lo, hi = local.min(axis=0), local.max(axis=0)
        center = 0.5 * (lo + hi)
        radius = float(np.linalg.norm(local - center, axis=1).max())
        return Part(link, "mesh", (), origin, col.mesh(vertices, faces), center, radius,
                    float(max((hi - lo).min(), 1e-4)), local, faces)
    raise _Fail(f"link '{link}' of '{robot.name}' has unsupported geometry '{g.kind}'")


def _load_mesh(robot: m.UrdfRobot, g: m.UrdfGeometry) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) m in the geometry frame (URDF scale applied) and faces (k, 3)."""
    import trimesh

    from gddl_lang.urdf import resolve_mesh
    path = Path(g.mesh_path) if g.mesh_path else resolve_mesh(g.filename or "", Path(robot.span.path))
    if path is None:
        raise _Fail(f"mesh '{g.filename}' of '{robot.name}' not found")
    loaded = trimesh.load(str(path), force="mesh")
    vertices = np.asarray(loaded.vertices, dtype=float) * np.asarray(g.params[:3], dtype=float)
    faces = np.asarray(loaded.faces, dtype=np.int64)
    if len(faces) == 0:
        raise _Fail(f"mesh '{g.filename}' of '{robot.name}' has no faces")
    return vertices, faces


def _mass(robot: m.UrdfRobot, poses: Mapping[str, np.ndarray]) -> tuple[float, np.ndarray]:
    """Total mass (kg) and centre of mass (3,) in the object frame."""
    total, moment = 0.0, np.zeros(3)
    for link in robot.links:
        if not link.mass:
            continue
        local = np.asarray(link.inertial_origin, dtype=float) if link.inertial_origin else np.eye(4)
        total += link.mass
        moment += link.mass * (poses[link.name] @ local)[:3, 3]
    if total <= 0:
        return 0.0, np.zeros(3)
    return total, moment / total


def _far_distance(p: PlacedPart, point: np.ndarray) -> float:
    """Largest distance (m) from ``point`` to the part's geometry."""
    part, pose = p.part, p.pose
    local = pose[:3, :3].T @ (point - pose[:3, 3])
    if part.kind == "box":
        half = 0.5 * np.asarray(part.dimensions)
        return float(np.linalg.norm(np.abs(local) + half))
    if part.kind == "sphere":
        return float(np.linalg.norm(local) + part.dimensions[0])
    if part.kind == "cylinder":
        r, h = part.dimensions[0], 0.5 * part.dimensions[1]
        radial = math.hypot(local[0], local[1])
        return float(math.hypot(radial + r, abs(local[2]) + h))
    link_pose = pose @ np.linalg.inv(part.origin)
    world = part.vertices @ link_pose[:3, :3].T + link_pose[:3, 3]
    return float(np.linalg.norm(world - point, axis=1).max())


# ---- frames and poses ---------------------------------------------------------------

def pose_matrix(analysis, pose: m.PoseDecl) -> np.ndarray:
    """(4, 4) transform of a Pose: ``target`` in ``reference`` (metres).  The
    position is expressed in the orientation frame ``coordinates``: the reference's
    orientation, or the target's (then it is rotated into the reference)."""
    position = [analysis.si(q) for q in pose.position.values]
    if len(position) != 3 or any(v is None for v in position):
        raise _Fail(f"pose '{pose.name}' has no complete position")
    rotation = _rotation(analysis, pose)
    t = np.eye(4)
    t[:3, :3] = rotation
    p = np.array(position, dtype=float)
    coords = analysis.target(pose.coordinates)
    target = analysis.target(pose.target.frame)
    reference = analysis.target(pose.reference.frame)
    if (isinstance(target, m.FrameDecl) and coords is not None and coords is analysis.target(target.orientation)
            and not (isinstance(reference, m.FrameDecl) and coords is analysis.target(reference.orientation))):
        p = rotation @ p
    t[:3, 3] = p
    return t


def _rotation(analysis, pose: m.PoseDecl) -> np.ndarray:
    o = pose.orientation
    if isinstance(o, m.QuaternionValue):
        w, x, y, z = (float(v) for v in o.values)
        n = math.sqrt(w * w + x * x + y * y + z * z)
        if n == 0:
            raise _Fail(f"pose '{pose.name}' has a zero quaternion")
        w, x, y, z = w / n, x / n, y / n, z / n
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    angles = [analysis.si(q) for q in o.values]
    if len(angles) != 3 or any(a is None for a in angles):
        raise _Fail(f"pose '{pose.name}' has no complete orientation")
    return rpy_matrix(*angles)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), (3, 3)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _object_frames(analysis, decl: m.ObjectDecl, robot: m.UrdfRobot,
                   poses: Mapping[str, np.ndarray], regions: list[m.RegionDecl]) -> dict[str, np.ndarray]:
    """Frame name -> (4, 4) pose in the object frame, for every frame that can be placed."""
    known: dict[str, np.ndarray] = {}
    for r in regions:
        frame, link = analysis.target(r.origin), analysis.target(r.link)
        if r.region_kind == "RealRegion" and isinstance(frame, m.FrameDecl) and isinstance(link, m.UrdfLink):
            known.setdefault(frame.name, poses[link.name])
    if not known:   # no real region anchors a frame: the first listed frame is the base frame
        first = next((analysis.target(f) for f in decl.frames if isinstance(analysis.target(f), m.FrameDecl)), None)
        if first is not None:
            known[first.name] = np.eye(4)
    transforms = [analysis.target(t) for t in decl.transformations]
    transforms = [t for t in transforms if isinstance(t, m.PoseDecl)]
    return chain_frames(analysis, known, transforms)


def chain_frames(analysis, known: dict[str, np.ndarray], transforms: list[m.PoseDecl]) -> dict[str, np.ndarray]:
    """Place frames by walking Poses from frames already placed (either direction)."""
    known = dict(known)
    pending = list(transforms)
    progress = True
    while pending and progress:
        progress = False
        for pose in list(pending):
            target, reference = analysis.target(pose.target.frame), analysis.target(pose.reference.frame)
            if not (isinstance(target, m.FrameDecl) and isinstance(reference, m.FrameDecl)):
                pending.remove(pose)
                continue
            if reference.name in known and target.name not in known:
                known[target.name] = known[reference.name] @ pose_matrix(analysis, pose)
            elif target.name in known and reference.name not in known:
                known[reference.name] = known[target.name] @ np.linalg.inv(pose_matrix(analysis, pose))
            else:
                if reference.name in known and target.name in known:
                    pending.remove(pose)
                continue
            pending.remove(pose)
            progress = True
    return known


def _frame(frames: Mapping[str, np.ndarray], ref: m.Ref | None, analysis, what: str) -> np.ndarray:
    frame = analysis.target(ref)
    if not isinstance(frame, m.FrameDecl):
        raise _Fail(f"the {what} frame '{ref.text if ref is not None else '?'}' does not resolve")
    if frame.name not in frames:
        raise _Fail(f"the {what} frame {frame.name} is not placed: no Pose in the object's "
                    "transformations connects it to the object's base frame")
    return frames[frame.name]


# ---- regions ------------------------------------------------------------------------

def _region(analysis, r: m.RegionDecl, frames: Mapping[str, np.ndarray]) -> Region:
    link = analysis.target(r.link)
    link_name = link.name if isinstance(link, m.UrdfLink) else None
    if r.region_kind == "RealRegion":
        frame = frames.get(getattr(analysis.target(r.origin), "name", ""), np.eye(4))
        return Region(r.name, r.qname, r.region_kind, link_name, None, (), frame)
    frame = _frame(frames, r.origin, analysis, f"region {r.name}'s origin")
    if r.shape is None:
        raise _Fail(f"region '{r.name}' has no shape")
    dims = tuple(analysis.si(q) for q in r.shape.dims)
    if any(d is None or d <= 0 for d in dims):
        raise _Fail(f"region '{r.name}' has a shape without positive dimensions")
    kind = r.shape.kind.lower()
    geometry, local = shape_geometry(kind, dims)
    pose = frame @ local
    placed = PlacedPart(Part(link_name or r.name, kind, dims, local, geometry, np.zeros(3), 0.0, 0.0),
                        pose, col.collision_object(geometry, pose), pose[:3, 3].copy())
    return Region(r.name, r.qname, r.region_kind, link_name, kind, dims, frame, placed)


def shape_geometry(kind: str, dims: tuple[float, ...]) -> tuple[col.Geometry, np.ndarray]:
    """A GDDL shape as FCL geometry and its (4, 4) pose in the shape's origin frame.
    A GDDL cone has its apex at the origin and opens along +z; FCL's has its apex
    at +length/2, so it is turned over and moved up by length/2."""
    local = np.eye(4)
    if kind == "cone":
        r, length = dims
        local[:3, :3] = np.diag([1.0, -1.0, -1.0])   # rotation by pi about x
        local[2, 3] = 0.5 * length
        return col.cone(r, length), local
    if kind == "cylinder":
        return col.cylinder(*dims), local
    if kind == "box":
        return col.box(dims), local
    if kind == "sphere":
        return col.sphere(dims[0]), local
    raise _Fail(f"unknown shape '{kind}'")


# ---- friction -----------------------------------------------------------------------

def _friction(analysis, decl: m.ObjectDecl, hand: m.ManipulatorDecl, regions: list[m.RegionDecl],
              robot: m.UrdfRobot, notes: list[str]) -> dict[str, float]:
    """mu per object link: hand material against the link's material (a real
    region's own material, else the object's)."""
    hand_material = analysis.target(hand.material)
    object_material = analysis.target(decl.material)
    per_link = {link.name: object_material for link in robot.links}
    for r in regions:
        link, material = analysis.target(r.link), analysis.target(r.material)
        if r.region_kind == "RealRegion" and isinstance(link, m.UrdfLink) and isinstance(material, m.MaterialDecl):
            per_link[link.name] = material
    out = {}
    for link, material in per_link.items():
        mu = friction_coefficient(analysis, hand_material, material)
        if mu is None:
            mu = DEFAULT_FRICTION
            note = (f"no Friction between '{getattr(hand_material, 'name', None) or 'the hand (no material)'}' and "
                    f"'{getattr(material, 'name', None) or 'the object (no material)'}': mu = {DEFAULT_FRICTION} assumed")
            if note not in notes:
                notes.append(note)
        out[link] = mu
    return out


def friction_coefficient(analysis, a, b) -> float | None:
    """The coefficient of a ``Friction`` naming materials a and b (either order)."""
    if not (isinstance(a, m.MaterialDecl) and isinstance(b, m.MaterialDecl)):
        return None
    for f in analysis.decls(m.FrictionDecl):
        materials = [analysis.target(r) for r in f.materials]
        if len(materials) == 2 and f.coefficient is not None and f.coefficient >= 0:
            if (materials[0] is a and materials[1] is b) or (materials[0] is b and materials[1] is a):
                return float(f.coefficient)
    return None


# ---- hand ---------------------------------------------------------------------------

def _hand_model(analysis, decl: m.ManipulatorDecl, robot: m.UrdfRobot) -> HandModel:
    tree = kinematic_tree(robot)
    parts = {link.name: tuple(link_parts(robot, link)) for link in robot.links}
    palm: list[str] = []
    digits: list[Digit] = []
    for part in decl.parts:
        if part.part_kind == "Palm":
            palm += [analysis.target(r).name for r in part.links if isinstance(analysis.target(r), m.UrdfLink)]
            continue
        root, tip = analysis.target(part.root), analysis.target(part.tip)
        if isinstance(root, m.UrdfLink) and isinstance(tip, m.UrdfLink):
            joints = chain_joints(tree, root.name, tip.name) or ()
            digits.append(Digit(part.name, part.part_kind, root.name, tip.name, joints))
    subs = {sc.name: _subconfiguration(analysis, decl, sc) for sc in decl.subconfigurations}
    return HandModel(decl.name, decl.qname, tree, parts, tuple(palm), tuple(digits), subs)


def _subconfiguration(analysis, hand: m.ManipulatorDecl, sc: m.SubConfigurationDecl) -> SubConfiguration:
    grasp_frame = np.eye(4)
    pose = analysis.target(sc.pose)
    if isinstance(pose, m.PoseDecl):
        grasp_frame = pose_matrix(analysis, pose)
        reference = analysis.target(pose.reference.frame)
        origin = analysis.target(hand.origin)
        if origin is not None and reference is not origin:
            raise _Fail(f"subconfiguration '{sc.name}': pose '{pose.name}' is not relative to the "
                        "hand's base frame")
    values = []
    for jv in sc.values:
        joint = analysis.target(jv.joint)
        lo, hi = analysis.si(jv.open), analysis.si(jv.close)
        if not isinstance(joint, m.UrdfJoint) or lo is None or hi is None:
            raise _Fail(f"subconfiguration '{sc.name}': joint value '{jv.joint.text}' is incomplete")
        values.append(JointSetting(joint.name, float(lo), float(hi)))
    grasp = analysis.target(sc.semantics)
    frame = analysis.target(sc.task_frame)
    return SubConfiguration(sc.name, grasp.qname if grasp is not None else None, grasp_frame, tuple(values),
                            frame.name if isinstance(frame, m.FrameDecl) else None)


# ---- tasks and choices --------------------------------------------------------------

def _task_model(analysis, t: m.PrimitiveTaskDecl, obj_robot: m.UrdfRobot) -> TaskModel:
    joint = analysis.target(t.joint)
    link = analysis.target(t.link)
    return TaskModel(t.name, t.qname, t.task_kind, t.criteria, t,
                     joint=joint.name if isinstance(joint, m.UrdfJoint) and joint.robot == obj_robot.name else None,
                     link=link.name if isinstance(link, m.UrdfLink) and link.robot == obj_robot.name else None,
                     direction=-1 if t.direction == "Negative" else 1)


def _choice_model(analysis, choice, obj: ObjectModel) -> ChoiceModel:
    template = choice.template
    strategies = []
    main = None
    for s, sc in zip(template.strategies, choice.subconfigurations):
        task = analysis.target(s.task)
        strategies.append((task.qname if task is not None else (s.task.text if s.task else "?"),
                           s.role or "Auxiliary", sc.name))
        if s.role == "Main":
            main = sc.name
    if main is None:
        raise _Fail(f"template '{template.name}' has no Main strategy")
    if template.approach is None:
        raise _Fail(f"template '{template.name}' has no Approach")
    decl = analysis.target(template.approach.sampler)
    if not isinstance(decl, m.PoseSamplerDecl):
        raise _Fail(f"template '{template.name}': the approach sampler does not resolve")
    spec = sampler_spec(analysis, decl)
    if isinstance(spec, str):
        raise _Fail(f"template '{template.name}': {spec}")
    frame = _frame(obj.frames, template.approach.frame, analysis, f"template {template.name}'s approach")
    return ChoiceModel(template.name, tuple(strategies), main, spec, frame)


# ---- the specification's own errors -------------------------------------------------

def specification_errors(analysis, spec: m.SpecificationDecl) -> tuple[Diagnostic, ...]:
    """Error diagnostics that concern ``spec``: those inside the top-level
    declarations it depends on (transitively, through resolved references, plus the
    Friction declarations of the materials involved), and file-level errors (imports,
    syntax) of the files those declarations live in.  Errors of unrelated
    declarations in the same workspace (another specification) do not count."""
    tops: list[tuple[str, m.Decl]] = []
    for path, fs in analysis.files.items():
        for _, decl in fs.decls:
            tops.append((path, decl))
    refs_by_scope: dict[str, list[m.Ref]] = {}
    for fs in analysis.files.values():
        for use in fs.refs:
            if use.scope:
                refs_by_scope.setdefault(use.scope, []).append(use.ref)

    def top_of(decl: m.Decl) -> tuple[str, m.Decl] | None:
        span = decl.span
        for p, d in tops:
            if p == span.path and d.span.start <= span.start and span.end <= d.span.end:
                return p, d
        return None

    start = top_of(spec) or (spec.span.path, spec)
    seen: dict[str, tuple[str, m.Decl]] = {}
    frontier = [start]
    materials = set()
    while True:
        if not frontier:   # every dependency seen: then the Friction pairs of its materials
            frontier = [(p, d) for p, d in tops if isinstance(d, m.FrictionDecl) and d.qname not in seen
                        and any(getattr(analysis.target(r), "qname", None) in materials for r in d.materials)]
            if not frontier:
                break
        path, decl = frontier.pop()
        if decl.qname in seen:
            continue
        seen[decl.qname] = (path, decl)
        for ref in refs_by_scope.get(decl.qname, ()):
            target = analysis.target(ref)
            if target is None:
                continue
            if isinstance(target, m.MaterialDecl):
                materials.add(target.qname)
            found = top_of(target) if not isinstance(target, (m.UrdfRobot, m.UrdfLink, m.UrdfJoint)) else None
            if found is not None and found[1].qname not in seen:
                frontier.append(found)
    spans = [(p, d.span) for p, d in seen.values()]
    files = {p for p, _ in spans}
    all_spans = [(p, d.span) for p, d in tops]
    out = []
    for diag in analysis.diagnostics:
        if diag.severity != ERROR:
            continue
        s = diag.span
        inside = [sp for p, sp in all_spans if p == s.path and sp.start <= s.start < max(sp.end, sp.start + 1)]
        if any(p == s.path and sp.start <= s.start < max(sp.end, sp.start + 1) for p, sp in spans):
            out.append(diag)
        elif not inside and s.path in files:
            out.append(diag)
    return tuple(out)
