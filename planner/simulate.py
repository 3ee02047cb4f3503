"""Grasp simulation (thesis algorithm 1): approach until contact, close until contact.

For one feasible choice and one sampled ``ApproachPose``:

1. **Approach.**  The hand, every joint at its subconfiguration's ``open`` value, is
   placed so that the main subconfiguration's grasp frame lies on the approach path,
   and moves along the approach direction from the path's start (``back`` metres
   before the sampled placement, backed off further while that start is in
   collision) toward its end (``forward`` metres beyond it: 0 for a planar sampler,
   whose plane is the goal; the radius for sphere and cylinder samplers, whose
   centre or axis is).  It stops at the first contact, or at the end of the path.
2. **Close.**  Every joint of the chosen subconfigurations moves from ``open`` to
   ``close``, all on one parameter t in [0, 1] (q = open + t (close - open)); a mimic
   joint moves with its master's values.  When a hand link touches the object (or a
   palm link), the joints on its path to the root stop and the joints further out go
   on (GraspIt-style), so a proximal touching the handle does not stop its distal.
   A mimic joint is on its own links' path, not on its master's: a gripper jaw that
   touches first stops while the other goes on, as if the object, free to slide,
   were centred between them (the gripper problem of thesis 6.1).  Digits that
   share no joint close independently; hand links of different digits do not
   collide with each other.
3. **Contacts.**  At the final configuration every hand collision element within
   ``contact_threshold`` of an object link is in contact.  Where the element's
   surface runs along the object within the threshold for more than
   ``PATCH_EXTENT`` (a phalanx along a handle, a jaw on a flat side: line and face
   contacts), the two ends of that patch are contacts, so that two parallel jaws can
   hold an object in force closure; otherwise FCL's nearest point is.  Contact points
   and inward normals are recomputed on the object's exact primitive surface with
   ``planner.contact_geometry`` (also at edges); for meshes they are FCL's nearest
   point and the hand-to-object direction (or the nearest face's normal).  Each
   contact lists the regions that contain it.

Collision checking is conservative advancement: every moving collision element has a
bound on how far its points move per unit of the motion parameter (from its
distance to the moving joints' axes), so a clearance ``g`` proves it free for
``g / bound`` more.  Clearances come first from cheap lower bounds (sphere covers of
the hand elements against the exact distance to the object's primitives), and from
FCL only where a bound is not positive.  An unproven step moves no point further
than ``TUNNEL_FRACTION`` of the thinnest hand and nearby object element together,
so nothing passes through anything between two checks (an element may graze an edge
by less than half a step).  The first contact is bracketed and refined by bisection
until the touching element moves less than ``tolerance`` across the bracket.

FCL conventions relied on (pinned by tests/planner/test_simulate.py): distances of
separated primitives are accurate (GJK, about 1e-5 m on curved shapes); 0.0 means
overlap *or* exact tangency (a box face on a cylinder), so a zero is confirmed with a
collision test; touching primitives may collide with depth 0 or, for parallel box
faces, with no directed contact, so penetration is judged by depth (and the hand
element's surface samples) against ``tolerance``.

Units: metres, radians; poses (4, 4) in the object's base frame.
"""
from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from planner import collision as col
from planner import contact_geometry as cg
from planner.kinematics import joint_values, link_poses, subtree_links, update_poses
from planner.problem import ChoiceModel, Part, PlacedPart, Problem, Region
from planner.result import Contact
from planner.sampling import ApproachPose

_EPS = 1e-12
_MAX_STEP = 0.05           # m, the longest unproven step of any point
SURFACE_SPACING = 0.0025   # m, grid of hand surface points for contact patches
COVER_SPACING = 0.0075     # m, cell size of the sphere covers behind the distance bounds
COVER_CELLS = 12           # at most this many cells along an axis
FINE_RANGE = 0.0           # m, row-cover bounds up to this are refined with the fine cover
PATCH_EXTENT = 0.002       # m, a patch shorter than this is one contact point
# An unproven step moves every point of a part less than this fraction of the part's
# and the nearby obstacle's thinnest extents together, so it cannot pass through.
TUNNEL_FRACTION = 0.75


@dataclass(frozen=True)
class Settings:
    """Simulation settings (metres).

    contact_threshold: a hand link this close to the object touches it.
    tolerance: resolution of every contact search (max point displacement), and
        the penetration depth below which touching elements count as touching.
    sweep_step: largest unproven step of any point; None = ``TUNNEL_FRACTION`` of
        the element's and the nearest obstacles' thinnest extents together (so no
        element passes through another between two checks), at most 0.05.
    max_backoff: how far behind the path start the approach may back off.
    """

    contact_threshold: float = 1e-3
    tolerance: float = 5e-4
    sweep_step: float | None = None
    max_backoff: float = 0.3


@dataclass(frozen=True, eq=False)
class Simulation:
    """One simulated grasp.

    ``wrist_pose`` (4, 4): hand root link in the object frame.  ``joints``: every
    movable hand joint's final value.  ``hand_poses``: every hand link's pose,
    object frame.  ``approach``: metres travelled beyond the placement (negative
    when the approach stopped before it).  ``stops``: for each closing joint the
    hand link whose contact stopped it, or None when it reached ``close``.
    ``ok`` is False (with ``reason``) when no grasp could be simulated.
    """

    ok: bool
    reason: str | None
    wrist_pose: np.ndarray = field(repr=False)
    joints: Mapping[str, float] = field(default_factory=dict)
    contacts: tuple[Contact, ...] = ()
    hand_poses: Mapping[str, np.ndarray] = field(default_factory=dict, repr=False)
    approach: float = 0.0
    stops: Mapping[str, str | None] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class _Closing:
    """Per choice: open and close values of every movable joint (a mimic joint's
    from its master's), the closing joints (those that move) in independent groups,
    the links each closing joint moves and its reach."""

    open: Mapping[str, float]
    close: Mapping[str, float]
    groups: tuple[tuple[str, ...], ...]          # closing joints per independent group
    moved: Mapping[str, frozenset[str]]          # joint -> links below it
    reach: Mapping[str, np.ndarray]              # joint -> (n_parts,) displacement per unit value, m


class Obstacles:
    """Fixed collision elements (object parts, palm parts) in the object frame, with
    exact point distances for primitives (a bounding sphere for meshes)."""

    def __init__(self, placed: list[PlacedPart], links: list[str], is_object: list[bool]) -> None:
        # Kept ordered by kind (boxes, cylinders and cones, the rest), so that
        # `distances` works on one slice per kind; every index k refers to this order.
        order = sorted(range(len(placed)), key=lambda i: _KIND_GROUP.get(placed[i].part.kind, 2))
        placed = [placed[i] for i in order]
        self.placed = placed
        self.links = [links[i] for i in order]
        self.is_object = np.array([is_object[i] for i in order], dtype=bool)
        self._objects: list[col.CollisionObject | None] = [p.obj for p in placed]
        self._frames = None
        self.thickness = np.array([p.part.thickness for p in placed])

    def __len__(self) -> int:
        return len(self.placed)

    def obj(self, k: int, make: Callable[[Part, np.ndarray], col.CollisionObject]) -> col.CollisionObject:
        if self._objects[k] is None:
            self._objects[k] = make(self.placed[k].part, self.placed[k].pose)
        return self._objects[k]

    def distances(self, points: np.ndarray) -> np.ndarray:
        """(m, n_obstacles) distance (m) from each point to each obstacle; negative
        inside a primitive; for a mesh, to its bounding sphere."""
        if self._frames is None:
            self._frames = _frames(self.placed)
        stacked, offsets, half, kinds = self._frames
        # local_k = (p - o_k) R_k = p R_k - o_k R_k, for every obstacle k in one product;
        # obstacles are sorted by kind, so each kind is a slice (no copies, no masks)
        local = (points @ stacked).reshape(points.shape[0], -1, 3)
        local -= offsets
        out = np.empty(local.shape[:2])
        box, cyl, sph = kinds
        if box.stop > box.start:
            q = np.abs(local[:, box])
            q -= half[box]
            inside = q.max(axis=2)
            np.minimum(inside, 0.0, out=inside)
            np.maximum(q, 0.0, out=q)
            d = np.sqrt((q * q).sum(axis=2))
            d += inside
            out[:, box] = d
        if cyl.stop > cyl.start:
            loc = local[:, cyl]
            radial = np.hypot(loc[..., 0], loc[..., 1])
            radial -= half[cyl, 0]
            axial = np.abs(loc[..., 2])
            axial -= half[cyl, 2]
            inside = np.maximum(radial, axial)
            np.minimum(inside, 0.0, out=inside)
            np.maximum(radial, 0.0, out=radial)
            np.maximum(axial, 0.0, out=axial)
            d = np.sqrt(radial * radial + axial * axial)
            d += inside
            out[:, cyl] = d
        if sph.stop > sph.start:
            loc = local[:, sph]
            d = np.sqrt((loc * loc).sum(axis=2))
            d -= half[sph, 0]
            out[:, sph] = d
        return out


_KIND_GROUP = {"box": 0, "cylinder": 1, "cone": 1}


def _frames(placed: list[PlacedPart]):
    """Obstacle frames for ``Obstacles.distances`` (the obstacles ordered by kind: boxes,
    cylinders and cones, spheres and meshes): the rotations side by side (3, 3k), the
    origins in their own frames (k, 3), half extents (k, 3) (box: half sides; cylinder
    and cone: radius, radius, half length; sphere and mesh: radius) and the three
    kinds' slices. A cone is bounded by its cylinder and a mesh by its bounding sphere
    (lower bounds)."""
    k = len(placed)
    rotations, origins, half = np.zeros((k, 3, 3)), np.zeros((k, 3)), np.zeros((k, 3))
    counts = [0, 0, 0]
    for j, p in enumerate(placed):
        kind, dims = p.part.kind, p.part.dimensions
        counts[_KIND_GROUP.get(kind, 2)] += 1
        if kind == "mesh":
            rotations[j], origins[j], half[j] = np.eye(3), p.center, p.part.radius
            continue
        rotations[j], origins[j] = p.pose[:3, :3], p.pose[:3, 3]
        if kind == "box":
            half[j] = 0.5 * np.asarray(dims)
        elif kind in ("cylinder", "cone"):
            half[j] = (dims[0], dims[0], 0.5 * dims[1])
        else:
            half[j] = dims[0]
    stacked = np.concatenate(list(rotations), axis=1) if k else np.zeros((3, 0))   # (3, 3k)
    offsets = np.einsum("ki,kij->kj", origins, rotations)                            # o_k R_k
    b, c = counts[0], counts[0] + counts[1]
    return stacked, offsets, half, (slice(0, b), slice(b, c), slice(c, k))

def point_distance(kind: str, dims: tuple[float, ...], pose: np.ndarray, points: np.ndarray,
                   center: np.ndarray, radius: float) -> np.ndarray:
    """(m,) distance (m) from (m, 3) points to a primitive posed at ``pose`` (FCL
    conventions); negative inside (minus the depth, for box and sphere; a lower
    bound for the cylinder).  Meshes: the distance to their bounding sphere."""
    if kind == "mesh":
        return np.linalg.norm(points - center, axis=1) - radius
    local = (points - pose[:3, 3]) @ pose[:3, :3]
    if kind == "sphere":
        return np.linalg.norm(local, axis=1) - dims[0]
    if kind == "box":
        q = np.abs(local) - 0.5 * np.asarray(dims)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        return outside + np.minimum(q.max(axis=1), 0.0)
    if kind in ("cylinder", "cone"):   # a cone is bounded by its cylinder (a lower bound)
        radial = np.hypot(local[:, 0], local[:, 1]) - dims[0]
        axial = np.abs(local[:, 2]) - 0.5 * dims[1]
        outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
        return outside + np.minimum(np.maximum(radial, axial), 0.0)
    raise ValueError(f"unknown kind {kind!r}")


def row_cover(part: Part) -> tuple[np.ndarray, np.ndarray]:
    """A few spheres that cover ``part`` (link frame): a row along the long axis of
    a box or cylinder, as many as it is long over thick; else the bounding sphere."""
    if part.kind not in ("box", "cylinder"):
        return part.center.reshape(1, 3), np.array([part.radius])
    if part.kind == "box":
        dims = np.asarray(part.dimensions, dtype=float)
        axis = int(np.argmax(dims))
        others = np.delete(dims, axis)
        length, rho, thin = dims[axis], 0.5 * float(np.hypot(*others)), float(others.min())
    else:
        r, length = part.dimensions
        axis, rho, thin = 2, r, 2 * r
    k = max(1, int(math.ceil(length / thin - 1e-9)))
    delta = length / k
    offsets = np.zeros((k, 3))
    offsets[:, axis] = -0.5 * length + delta * (np.arange(k) + 0.5)
    return offsets @ part.origin[:3, :3].T + part.origin[:3, 3], np.full(k, math.hypot(rho, 0.5 * delta))


def sphere_cover(part: Part, spacing: float = COVER_SPACING,
                 cells: int = COVER_CELLS) -> tuple[np.ndarray, np.ndarray]:
    """Spheres that cover the surface of ``part``: centres (k, 3) in its link frame
    and radii (k,).  A box or cylinder is cut into a grid of equal cells (about
    ``spacing`` apart, at most ``cells`` along an axis); each cell that meets the
    part's surface gets the sphere through its corners.  Since the point of a part
    nearest to anything outside it lies on its surface, the distance from a sphere
    centre less its radius bounds the part's distance from below, within about a
    cell's half diagonal.  Spheres and meshes: their bounding sphere."""
    if part.kind not in ("box", "cylinder"):
        return part.center.reshape(1, 3), np.array([part.radius])
    if part.kind == "box":
        size = np.asarray(part.dimensions, dtype=float)
    else:
        r, length = part.dimensions
        size = np.array([2 * r, 2 * r, length])
    counts = np.clip(np.ceil(size / spacing - 1e-9), 1, cells).astype(int)
    cell = size / counts
    axes = [-0.5 * size[d] + cell[d] * (np.arange(counts[d]) + 0.5) for d in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    rho = 0.5 * float(np.linalg.norm(cell))
    if part.kind == "box":
        depth = (0.5 * size - np.abs(grid)).min(axis=1)          # >= 0 inside the box
        signed = -depth
    else:
        radial = np.hypot(grid[:, 0], grid[:, 1]) - r
        axial = np.abs(grid[:, 2]) - 0.5 * length
        signed = (np.hypot(np.maximum(radial, 0), np.maximum(axial, 0))
                  + np.minimum(np.maximum(radial, axial), 0))
    keep = np.abs(signed) <= rho + 1e-12                          # the cell meets the surface
    centers = grid[keep] @ part.origin[:3, :3].T + part.origin[:3, 3]
    return centers, np.full(int(keep.sum()), rho)


def surface_samples(part: Part, spacing: float = SURFACE_SPACING) -> np.ndarray | None:
    """Points (m, 3) on the surface of a box, cylinder or sphere part (link frame)
    at about ``spacing`` metres apart; None for meshes."""
    if part.kind == "box":
        half = 0.5 * np.asarray(part.dimensions, dtype=float)
        out = []
        for axis in range(3):
            a, b = [d for d in range(3) if d != axis]
            ua = np.linspace(-half[a], half[a], max(2, int(math.ceil(2 * half[a] / spacing)) + 1))
            ub = np.linspace(-half[b], half[b], max(2, int(math.ceil(2 * half[b] / spacing)) + 1))
            ga, gb = np.meshgrid(ua, ub, indexing="ij")
            for side in (-1.0, 1.0):
                face = np.zeros((ga.size, 3))
                face[:, a], face[:, b], face[:, axis] = ga.ravel(), gb.ravel(), side * half[axis]
                out.append(face)
        local = np.concatenate(out)
    elif part.kind == "cylinder":
        r, length = part.dimensions
        around = max(8, int(math.ceil(2 * math.pi * r / spacing)))
        angles = 2 * math.pi * np.arange(around) / around
        heights = np.linspace(-0.5 * length, 0.5 * length, max(2, int(math.ceil(length / spacing)) + 1))
        side = np.array([(r * math.cos(t), r * math.sin(t), h) for h in heights for t in angles])
        caps = []
        for radius in np.linspace(0.0, r, max(2, int(math.ceil(r / spacing)) + 1))[1:]:
            n = max(6, int(math.ceil(2 * math.pi * radius / spacing)))
            ring = 2 * math.pi * np.arange(n) / n
            for z in (-0.5 * length, 0.5 * length):
                caps.append(np.column_stack([radius * np.cos(ring), radius * np.sin(ring), np.full(n, z)]))
        local = np.concatenate([side] + caps + [np.array([[0, 0, -0.5 * length], [0, 0, 0.5 * length]])])
    elif part.kind == "sphere":
        r = part.dimensions[0]
        n = max(32, int(math.ceil(4 * math.pi * r * r / spacing ** 2)))
        k = np.arange(n) + 0.5
        polar, azimuth = np.arccos(1 - 2 * k / n), math.pi * (1 + 5 ** 0.5) * k
        local = r * np.column_stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth),
                                     np.cos(polar)])
    else:
        return None
    return local @ part.origin[:3, :3].T + part.origin[:3, 3]


class Simulator:
    """Simulates grasps of one problem; keeps per-choice setup and counters.

    ``counts``: collision ``queries`` (FCL distance calls) and ``objects`` (FCL
    objects posed); ``timings``: seconds in ``kinematics`` and ``collision``.
    """

    def __init__(self, problem: Problem, settings: Settings = Settings()) -> None:
        self.problem = problem
        self.settings = settings
        hand, obj = problem.hand, problem.object
        self.tree = hand.tree
        self.parts: list[Part] = [p for link in self.tree.links for p in hand.parts.get(link, ())]
        self.part_links = [p.link for p in self.parts]
        self.link_parts: dict[str, list[int]] = {}
        for i, p in enumerate(self.parts):
            self.link_parts.setdefault(p.link, []).append(i)
        covers = [sphere_cover(p) for p in self.parts]
        self.cover_centers = [c for c, _ in covers]
        self.cover_radii = [r for _, r in covers]
        coarse = [row_cover(p) for p in self.parts]
        self.coarse_centers = [c for c, _ in coarse]
        self.coarse_radii = [r for _, r in coarse]
        self.thickness = np.array([p.thickness for p in self.parts])
        self.surface = [surface_samples(p) for p in self.parts]
        self._singles: dict[int, Obstacles] = {}
        self.objects = Obstacles(list(obj.parts), [p.part.link for p in obj.parts], [True] * len(obj.parts))
        step = settings.sweep_step if settings.sweep_step is not None else _MAX_STEP
        self.step = float(min(max(step, 4 * settings.tolerance), _MAX_STEP))
        self.neighbours = self._neighbours()
        self._closings: dict[str, _Closing] = {}
        self._posed: dict[int, col.CollisionObject] = {}
        self.counts = {"queries": 0, "objects": 0}
        self._layouts: dict = {}      # (cover, parts) -> (row starts, radii column) for _cover_bounds
        self.timings = {"kinematics": 0.0, "collision": 0.0}

    # ---- public ---------------------------------------------------------------------

    def simulate(self, choice: ChoiceModel, approach: ApproachPose) -> Simulation:
        """Approach, close and collect contacts for one sampled pose."""
        closing = self._closing(choice)
        grasp_frame = self.problem.hand.subconfigurations[choice.main].grasp_frame
        to_wrist = np.linalg.inv(grasp_frame)
        t0 = time.perf_counter()
        open_local = link_poses(self.tree, closing.open)
        self.timings["kinematics"] += time.perf_counter() - t0
        s, reason = self._approach(approach, to_wrist, open_local)
        wrist = approach.at(s) @ to_wrist
        if reason is not None:
            return Simulation(False, reason, wrist)
        values, stops = self._close(closing, wrist)
        t0 = time.perf_counter()
        poses = link_poses(self.tree, values, wrist, follow_mimics=False)
        self.timings["kinematics"] += time.perf_counter() - t0
        contacts, penetrating = self._contacts(poses)
        joints = dict(values)
        if penetrating:
            return Simulation(False, f"hand link(s) {', '.join(sorted(penetrating))} penetrate the object",
                              wrist, joints, contacts, poses, s, stops)
        return Simulation(True, None, wrist, joints, contacts, poses, s, stops)

    def place(self, choice: ChoiceModel, grasp_pose: np.ndarray,
              values: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
        """Hand link poses (object frame) with the main grasp frame at ``grasp_pose``
        and the DOFs at ``values`` (default: the choice's open values)."""
        closing = self._closing(choice)
        grasp_frame = self.problem.hand.subconfigurations[choice.main].grasp_frame
        wrist = np.asarray(grasp_pose, dtype=float) @ np.linalg.inv(grasp_frame)
        return link_poses(self.tree, closing.open if values is None else values, wrist,
                          follow_mimics=values is None)

    def close_from(self, choice: ChoiceModel, wrist: np.ndarray) -> Simulation:
        """Close the hand at a fixed ``wrist`` pose (no approach) and collect contacts."""
        closing = self._closing(choice)
        values, stops = self._close(closing, np.asarray(wrist, dtype=float))
        poses = link_poses(self.tree, values, wrist, follow_mimics=False)
        contacts, penetrating = self._contacts(poses)
        joints = dict(values)
        ok = not penetrating
        return Simulation(ok, None if ok else f"hand link(s) {', '.join(sorted(penetrating))} penetrate the object",
                          np.asarray(wrist, dtype=float), joints, contacts, poses, 0.0, stops)

    def intersecting_links(self, placed: PlacedPart, poses: Mapping[str, np.ndarray]) -> list[str]:
        """Hand links whose collision geometry intersects ``placed`` (object frame;
        e.g. a virtual region's shape) at the link ``poses``: FCL collide, after an
        exact-distance prefilter."""
        t0 = time.perf_counter()
        obstacles = Obstacles([placed], [placed.part.link], [False])
        bounds = self.lower_bounds(list(range(len(self.parts))), poses, obstacles)[:, 0]
        out = set()
        for i in np.nonzero(bounds <= 0.0)[0]:
            part = self.parts[i]
            if part.link in out:
                continue
            obj = self.make_object(part, poses[part.link] @ part.origin)
            self.counts["queries"] += 1
            if col.collide(obj, placed.obj):
                out.add(part.link)
        self.timings["collision"] += time.perf_counter() - t0
        return sorted(out)

    def hand_part_poses(self, poses: Mapping[str, np.ndarray]) -> list[tuple[Part, np.ndarray]]:
        """Every hand collision element with its geometry pose (object frame)."""
        return [(p, poses[p.link] @ p.origin) for p in self.parts]

    def make_object(self, part: Part, pose: np.ndarray) -> col.CollisionObject:
        """An FCL object for ``part`` with geometry pose ``pose`` (counted); the
        last one made for each part is reused while its pose stays the same."""
        key = id(part)
        cached = self._posed.get(key)
        if cached is not None and np.array_equal(cached.pose, pose):
            return cached
        self.counts["objects"] += 1
        obj = col.collision_object(part.geometry, pose)
        self._posed[key] = obj
        return obj

    # ---- setup ----------------------------------------------------------------------

    def _neighbours(self) -> set[tuple[str, str]]:
        """Pairs of hand links joined by a joint (they may touch at the joint)."""
        out = set()
        for j in self.tree.joints:
            out.add((j.parent, j.child))
            out.add((j.child, j.parent))
        return out

    def _closing(self, choice: ChoiceModel) -> _Closing:
        cached = self._closings.get(choice.label)
        if cached is not None:
            return cached
        subs = self.problem.hand.subconfigurations
        given_open, given_close = {}, {}
        for name in choice.subconfigurations:
            for v in subs[name].values:
                if v.joint in self.tree.dofs:
                    given_open[v.joint], given_close[v.joint] = v.open, v.close
        open_ = joint_values(self.tree, given_open)
        close = joint_values(self.tree, {**given_open, **given_close})
        # Every joint that moves closes on its own, mimic joints included: a follower
        # whose link touches first stops while its master goes on.
        active = [j.name for j in self.tree.joints
                  if j.movable and abs(close[j.name] - open_[j.name]) > 1e-12]
        moved = {j: frozenset(subtree_links(self.tree, j)) for j in active}
        groups: list[set[str]] = []
        for j in active:
            joined = [g for g in groups if any(moved[j] & moved[k] for k in g)]
            merged = {j}.union(*joined) if joined else {j}
            groups = [g for g in groups if g not in joined] + [merged]
        order = {j.name: i for i, j in enumerate(self.tree.joints)}
        closing = _Closing(open_, close, tuple(tuple(sorted(g, key=order.get)) for g in groups),
                           moved, {j: self._reach(j) for j in active})
        self._closings[choice.label] = closing
        return closing

    def _reach(self, name: str) -> np.ndarray:
        """(n_parts,) bound on how far a part's points move per unit of joint ``name`` (m)."""
        out = np.zeros(len(self.parts))
        joint = self.tree.joint(name)
        below = set(subtree_links(self.tree, name))
        for i, part in enumerate(self.parts):
            if part.link in below:
                out[i] = 1.0 if joint.kind == "prismatic" else self._arm(name, part)
        return out

    def _arm(self, joint: str, part: Part) -> float:
        """Upper bound on the distance from ``joint``'s origin to ``part``'s points."""
        length, link = float(np.linalg.norm(part.center)) + part.radius, part.link
        while True:
            j = self.tree.parent_joint(link)
            if j is None or j.name == joint:
                return length
            length += float(np.linalg.norm(j.origin[:3, 3]))
            if j.kind == "prismatic" and j.lower is not None:
                length += max(abs(j.lower), abs(j.upper))
            link = j.parent

    # ---- approach -------------------------------------------------------------------

    def _approach(self, approach: ApproachPose, to_wrist: np.ndarray,
                  open_local: Mapping[str, np.ndarray]) -> tuple[float, str | None]:
        """Travel s (m, relative to the placement) where the approach stops."""
        direction = approach.direction.copy()
        base = approach.at(0.0) @ to_wrist
        rest = {link: base @ pose for link, pose in open_local.items()}

        def poses_at(s: float) -> dict[str, np.ndarray]:
            out = {}
            for link, pose in rest.items():
                t = pose.copy()
                t[:3, 3] += s * direction
                out[link] = t
            return out

        parts = list(range(len(self.parts)))
        bounds = np.ones(len(parts))
        start, back = -approach.back, max(approach.back, 0.05)
        limit = -approach.back - self.settings.max_backoff
        while True:
            gaps, steps, hits = self._probe(parts, poses_at(start), self.objects)
            if not hits:
                break
            if start <= limit + 1e-12:
                return start, (f"the approach start is in collision even {self.settings.max_backoff:g} m "
                               "behind the path")
            start = max(start - back, limit)
            back *= 2.0
        s, _ = self._advance(parts, poses_at, bounds, start, approach.forward, self.objects, (gaps, steps))
        return s, None

    # ---- closing --------------------------------------------------------------------

    def _close(self, closing: _Closing, wrist: np.ndarray) -> tuple[dict[str, float], dict[str, str | None]]:
        """Final DOF values and which link stopped each closing joint."""
        values = dict(closing.open)
        stops: dict[str, str | None] = {}
        t0 = time.perf_counter()
        base = link_poses(self.tree, values, wrist)
        self.timings["kinematics"] += time.perf_counter() - t0
        palm = self._palm_obstacles(base, closing)
        obstacles = self._with_palm(palm)
        fixed = dict(values)
        for group in closing.groups:
            self._close_group(closing, list(group), base, fixed, obstacles, stops)
        values.update({j: fixed[j] for group in closing.groups for j in group})
        return values, stops

    def _close_group(self, closing: _Closing, moving: list[str], base: Mapping[str, np.ndarray],
                     fixed: dict[str, float], obstacles: Obstacles, stops: dict[str, str | None]) -> None:
        """Close one group of joints that share links (a digit) from open to close;
        a contact stops only the joints that move the touching link."""
        t = 0.0
        while moving:
            links = frozenset().union(*(closing.moved[j] for j in moving))
            parts = [i for i, link in enumerate(self.part_links) if link in links]
            bounds = sum(abs(closing.close[j] - closing.open[j]) * closing.reach[j] for j in moving)[parts]
            names = list(moving)

            def poses_at(u: float, names=names, fixed=fixed) -> dict[str, np.ndarray]:
                q = dict(fixed)
                for j in names:
                    q[j] = closing.open[j] + u * (closing.close[j] - closing.open[j])
                t1 = time.perf_counter()
                out = update_poses(self.tree, base, names, q)
                self.timings["kinematics"] += time.perf_counter() - t1
                return out

            u, touching = self._advance(parts, poses_at, bounds, t, 1.0, obstacles, None,
                                        exclude=self._excluded(parts, obstacles))
            for j in names:
                fixed[j] = closing.open[j] + u * (closing.close[j] - closing.open[j])
            if not touching:
                for j in names:
                    stops[j] = None
                break
            stopped = [j for j in names if closing.moved[j] & touching] or names
            for j in stopped:
                stops[j] = min(closing.moved[j] & touching, default=None)
            moving = [j for j in names if j not in stopped]
            t = u

    def _palm_obstacles(self, base: Mapping[str, np.ndarray], closing: _Closing) -> list[tuple[PlacedPart, str]]:
        """Palm parts (static while closing) in the object frame, without FCL objects yet."""
        moved = frozenset().union(*closing.moved.values()) if closing.moved else frozenset()
        out = []
        for link in self.problem.hand.palm_links:
            if link in moved:
                continue
            for i in self.link_parts.get(link, ()):
                part = self.parts[i]
                pose = base[link] @ part.origin
                center = base[link][:3, :3] @ part.center + base[link][:3, 3]
                out.append((PlacedPart(part, pose, None, center), link))
        return out

    def _with_palm(self, palm: list[tuple[PlacedPart, str]]) -> Obstacles:
        placed = list(self.objects.placed) + [p for p, _ in palm]
        links = list(self.objects.links) + [link for _, link in palm]
        return Obstacles(placed, links, [True] * len(self.objects.placed) + [False] * len(palm))

    def _excluded(self, parts: list[int], obstacles: Obstacles) -> np.ndarray:
        """(n_parts, n_obstacles) True where a moving part and a palm part are
        neighbours (joined by a joint) and may touch."""
        out = np.zeros((len(parts), len(obstacles.placed)), dtype=bool)
        for a, i in enumerate(parts):
            for k, link in enumerate(obstacles.links):
                if not obstacles.is_object[k] and ((self.part_links[i], link) in self.neighbours
                                                    or self.part_links[i] == link):
                    out[a, k] = True
        return out

    # ---- conservative advancement ---------------------------------------------------

    def _advance(self, parts: list[int], poses_at: Callable[[float], Mapping[str, np.ndarray]],
                 bounds: np.ndarray, t0: float, t1: float, obstacles: Obstacles,
                 probe0: tuple[np.ndarray, np.ndarray] | None,
                 exclude: np.ndarray | None = None) -> tuple[float, frozenset[str]]:
        """First contact of the moving ``parts`` on [t0, t1] (free at t0).

        ``bounds`` (n,) m per unit t; ``probe0`` the (gaps, steps) at t0 when known.
        Returns (t, touching links): the last free t within tolerance of the first
        contact, or (t1, empty) when none occurs."""
        n = len(parts)
        if n == 0 or t1 <= t0:
            return t1, frozenset()
        bounds = np.maximum(np.asarray(bounds, dtype=float), _EPS)
        if probe0 is None:
            gaps, steps, hits = self._probe(parts, poses_at(t0), obstacles, exclude)
            if hits:   # touching already at the start: nothing can move
                return t0, hits
        else:
            gaps, steps = probe0
        last = np.full(n, t0)
        gaps, steps = np.array(gaps, dtype=float), np.array(steps, dtype=float)
        t_free = t0
        while True:
            proven = last + gaps / bounds
            check = last + np.maximum(gaps, steps) / bounds
            t_next = min(t1, float(check.min()))
            # Parts not proven free at t_next are checked there, and so is the part
            # whose step runs out first (to renew its clearance).
            due = np.nonzero((proven < t_next) | (check <= t_next))[0]
            if due.size == 0:
                return t1, frozenset()
            g, st, hits = self._probe([parts[a] for a in due], poses_at(t_next), obstacles,
                                      exclude[due] if exclude is not None else None)
            if hits:
                return self._refine(parts, poses_at, bounds, t_free, t_next, hits, obstacles,
                                    exclude, last, gaps)
            last[due], gaps[due], steps[due] = t_next, g, st
            t_free = t_next
            if t_next >= t1:
                return t1, frozenset()

    def _refine(self, parts: list[int], poses_at, bounds: np.ndarray, lo: float, hi: float,
                hits: frozenset[str], obstacles: Obstacles, exclude, last: np.ndarray,
                gaps: np.ndarray) -> tuple[float, frozenset[str]]:
        """Shrink [lo (free), hi (touching)] until the touching parts move less than
        the tolerance across it; the free end's clearances may prove a longer step
        than halving."""
        tol = self.settings.tolerance
        links = np.array([self.part_links[i] for i in parts], dtype=object)
        while True:
            hit = np.isin(links, list(hits))
            speed = float(bounds[hit].max()) if hit.any() else float(bounds.max())
            if (hi - lo) * speed <= tol:
                return lo, hits
            guess = lo + float((gaps[hit] / bounds[hit]).min()) if hit.any() else lo
            mid = max(0.5 * (lo + hi), min(guess, lo + 0.9 * (hi - lo)))
            due = np.nonzero(last + gaps / bounds < mid)[0]
            if due.size == 0:
                lo = mid
                continue
            g, _, h = self._probe([parts[a] for a in due], poses_at(mid), obstacles,
                                  exclude[due] if exclude is not None else None)
            if h:
                hi, hits = mid, h
                continue
            lo = mid
            last[due], gaps[due] = mid, g
            if hit.any() and float(gaps[hit].min()) <= tol:
                return lo, hits

    def _distance(self, a: col.CollisionObject, b: col.CollisionObject) -> float | None:
        """FCL clearance of a and b (m), None when they collide.  FCL's distance can
        be 0 for separated, nearly tangent primitives (a box face along a cylinder):
        a zero distance is confirmed by a collision test, and when that says apart
        the clearance counts as 0 (touching, not colliding)."""
        self.counts["queries"] += 1
        d = col.nearest_points(a, b).distance
        if d > 0.0:
            return d
        self.counts["queries"] += 1
        return None if col.collide(a, b) else 0.0

    def lower_bounds(self, parts: list[int], poses: Mapping[str, np.ndarray],
                      obstacles: Obstacles) -> np.ndarray:
        """(n_parts, n_obstacles) lower bounds on the distances (m): from a row of
        spheres over each part, refined with its fine surface cover (within about a
        cell of the truth) where the row's bound is below ``FINE_RANGE``; the
        obstacles' point distances are exact."""
        coarse = self._cover_bounds(parts, poses, obstacles, self.coarse_centers, self.coarse_radii)
        near = [a for a in range(len(parts)) if coarse[a].min() <= FINE_RANGE]
        if near:
            fine = self._cover_bounds([parts[a] for a in near], poses, obstacles,
                                      self.cover_centers, self.cover_radii)
            coarse[near] = np.maximum(coarse[near], fine)
        return coarse

    def _cover_bounds(self, parts: list[int], poses: Mapping[str, np.ndarray], obstacles: Obstacles,
                      cover_centers: list[np.ndarray], cover_radii: list[np.ndarray]) -> np.ndarray:
        key = (id(cover_radii), tuple(parts))
        layout = self._layouts.get(key)
        if layout is None:      # which rows belong to which part: the same for every step
            sizes = [len(cover_centers[i]) for i in parts]
            layout = ([0] + list(itertools.accumulate(sizes))[:-1],
                      np.concatenate([cover_radii[i] for i in parts])[:, None])
            self._layouts[key] = layout
        starts, radii = layout
        links = self.part_links
        centers = np.concatenate([cover_centers[i] @ poses[links[i]][:3, :3].T + poses[links[i]][:3, 3]
                                  for i in parts])
        d = obstacles.distances(centers)
        d -= radii
        return np.minimum.reduceat(d, starts, axis=0)

    def _probe(self, parts: list[int], poses: Mapping[str, np.ndarray], obstacles: Obstacles,
               exclude: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, frozenset[str]]:
        """For each part: its clearance to the obstacles (m; a lower bound, exact
        where FCL was asked), its safe unproven step (m) and, as a set, the links of
        the parts that touch (distance 0).  FCL is asked only where the lower bound
        is not positive."""
        t0 = time.perf_counter()
        bound = self.lower_bounds(parts, poses, obstacles)
        if exclude is not None:
            bound = np.where(exclude, np.inf, bound)
        if self.settings.sweep_step is not None:
            steps = np.full(len(parts), self.step)
        else:   # less than the part plus the thinnest obstacle within reach: nothing tunnels
            close = np.where(bound < _MAX_STEP, obstacles.thickness, np.inf).min(axis=1)
            close += self.thickness[parts]
            close *= TUNNEL_FRACTION    # np.clip's dispatch costs more than these two
            steps = np.minimum(np.maximum(close, 4 * self.settings.tolerance), _MAX_STEP)
        near = bound <= 0.0
        gaps = np.where(near, np.inf, bound).min(axis=1)
        hits = set()
        for a in np.nonzero(near.max(axis=1))[0]:
            i = parts[a]
            obj = self.make_object(self.parts[i], poses[self.part_links[i]] @ self.parts[i].origin)
            for k in np.nonzero(near[a])[0]:
                d = self._distance(obj, obstacles.obj(int(k), self.make_object))
                if d is None:
                    hits.add(self.part_links[i])
                    gaps[a] = 0.0
                    break
                gaps[a] = min(gaps[a], d)
        self.timings["collision"] += time.perf_counter() - t0
        return gaps, steps, frozenset(hits)

    # ---- contacts -------------------------------------------------------------------

    def _contacts(self, poses: Mapping[str, np.ndarray]) -> tuple[tuple[Contact, ...], set[str]]:
        """Contacts of every hand link within the threshold of an object part, and
        the hand links that penetrate the object."""
        t0 = time.perf_counter()
        threshold = self.settings.contact_threshold
        out, penetrating = [], set()
        sphere = self.lower_bounds(list(range(len(self.parts))), poses, self.objects)
        for i in np.nonzero((sphere <= threshold).any(axis=1))[0]:
            part = self.parts[i]
            pose = poses[part.link] @ part.origin
            obj = self.make_object(part, pose)
            for k in np.nonzero(sphere[i] <= threshold)[0]:
                placed = self.objects.placed[k]
                self.counts["queries"] += 1
                near = col.nearest_points(obj, placed.obj)
                if near.distance > threshold:
                    continue
                if near.point_a is None and self._penetrates(int(i), poses[part.link], obj, int(k)):
                    penetrating.add(part.link)
                    contact = self._penetration_contact(obj, placed, part.link)
                    out.extend([contact] if contact is not None else [])
                    continue
                hand_points = self._patch(i, poses[part.link], int(k), near.point_a)
                if hand_points is None:
                    continue
                out.extend(self._surface_contacts(placed, hand_points, near.point_b, part.link))
        self.timings["collision"] += time.perf_counter() - t0
        return tuple(out), penetrating

    def _penetrates(self, i: int, link_pose: np.ndarray, obj: col.CollisionObject, k: int) -> bool:
        """Whether hand part ``i`` (FCL object ``obj``), found at distance 0 from
        object part ``k``, is inside it by more than the tolerance.  FCL reports
        touching primitives as colliding, with depths of 1e-6 m or, for parallel
        box faces, with no directed contact at all; those count as touching (then
        the part's surface samples decide).  A mesh on either side: any collision."""
        placed = self.objects.placed[k]
        self.counts["queries"] += 1
        if not col.collide(obj, placed.obj):
            return False
        c = col.penetrating_contacts(obj, placed.obj, max_contacts=8)
        if not c.exact or self.surface[i] is None:
            return True
        if len(c.depths):
            return float(c.depths.max()) > self.settings.tolerance
        points = self.surface[i] @ link_pose[:3, :3].T + link_pose[:3, 3]
        return float(self._single(k).distances(points)[:, 0].min()) < -self.settings.tolerance

    def _patch(self, i: int, link_pose: np.ndarray, k: int, nearest: np.ndarray | None) -> np.ndarray | None:
        """Hand points (m, 3) standing for the contact of hand part ``i`` with object
        part ``k``: the ends of the patch of the part's surface within the contact
        threshold (a line or face contact, longer than ``PATCH_EXTENT``), else FCL's
        nearest point on the hand (or, when FCL gave none, the closest surface
        sample).  With a mesh on either side: FCL's nearest point.  None when no
        point is within the threshold after all."""
        if self.objects.placed[k].part.kind == "mesh" or self.surface[i] is None:
            return None if nearest is None else np.asarray([nearest])
        points = self.surface[i] @ link_pose[:3, :3].T + link_pose[:3, 3]
        d = self._single(k).distances(points)[:, 0]
        patch = points[d <= self.settings.contact_threshold]
        single = np.asarray([nearest]) if nearest is not None else (
            points[[int(np.argmin(d))]] if float(d.min()) <= self.settings.contact_threshold + SURFACE_SPACING
            else None)
        if len(patch) < 2:
            return single
        centred = patch - patch.mean(axis=0)
        axis = np.linalg.svd(centred, full_matrices=False)[2][0]
        along = centred @ axis
        ends = patch[[int(np.argmin(along)), int(np.argmax(along))]]
        extent = float(np.linalg.norm(ends[1] - ends[0]))
        if extent < PATCH_EXTENT:
            return single if single is not None else ends[:1]
        # Pull the ends in by up to the threshold: the band within the threshold
        # overhangs the object's edges, where the nearest surface point is an edge.
        inset = min(self.settings.contact_threshold, 0.25 * extent)
        return ends + np.outer([inset, -inset], (ends[1] - ends[0]) / extent)

    def _single(self, k: int) -> Obstacles:
        if k not in self._singles:
            self._singles[k] = Obstacles([self.objects.placed[k]], [self.objects.links[k]], [True])
        return self._singles[k]

    def _surface_contacts(self, placed: PlacedPart, hand_points: np.ndarray, object_point: np.ndarray,
                          hand_link: str) -> list[Contact]:
        """Contacts at the object surface points closest to ``hand_points`` (m, 3),
        with the inward surface normals there."""
        part = placed.part
        if part.kind == "mesh":
            point = np.asarray(object_point if object_point is not None else hand_points[0], dtype=float)
            direction = point - hand_points[0]
            normal = direction if np.linalg.norm(direction) > 1e-6 else -_mesh_normal(placed, point)
            return [Contact(point, normal, hand_link, part.link, self._regions_of(point, part.link))]
        s = cg.primitive_surface(part.kind, part.dimensions, placed.pose, np.asarray(hand_points))
        return [Contact(p, n, hand_link, part.link, self._regions_of(p, part.link))
                for p, n in zip(s.points, s.inward_normals)]

    def _penetration_contact(self, obj: col.CollisionObject, placed: PlacedPart,
                             hand_link: str) -> Contact | None:
        c = col.penetrating_contacts(obj, placed.obj, max_contacts=8)
        if len(c.points) == 0:
            return None
        point = c.points.mean(axis=0)
        if placed.part.kind == "mesh":
            normal = c.normals[0]
            return Contact(point, normal, hand_link, placed.part.link, self._regions_of(point, placed.part.link))
        return self._surface_contacts(placed, np.asarray([point]), point, hand_link)[0]

    def _regions_of(self, point: np.ndarray, link: str) -> tuple[str, ...]:
        return regions_containing(self.problem.object.regions, point, link, self.settings.contact_threshold)


def regions_containing(regions: tuple[Region, ...], point: np.ndarray, link: str,
                       tolerance: float) -> tuple[str, ...]:
    """Names of the regions that contain ``point`` (object frame) on object ``link``:
    a real region by its link, a marker region by its link and shape, a virtual
    link by its shape (within ``tolerance`` m of the shape)."""
    out = []
    query = np.asarray([point], dtype=float)
    for r in regions:
        if r.kind == "RealRegion":
            if r.link == link:
                out.append(r.name)
            continue
        if (r.kind == "MarkerRegion" and r.link != link) or r.placed is None:
            continue
        # exact for box, cylinder and sphere; for a cone its bounding cylinder first
        d = point_distance(r.shape, r.dimensions, r.placed.pose, query, r.placed.center, 0.0)[0]
        if r.shape == "cone" and d <= tolerance:
            d = cg.primitive_surface("cone", r.dimensions, r.placed.pose, query).signed_distances[0]
        if d <= tolerance:
            out.append(r.name)
    return tuple(out)


def _mesh_normal(placed: PlacedPart, point: np.ndarray) -> np.ndarray:
    """Outward normal (3,) of the mesh face nearest to ``point`` (object frame)."""
    part = placed.part
    link_pose = placed.pose @ np.linalg.inv(part.origin)
    v = part.vertices @ link_pose[:3, :3].T + link_pose[:3, 3]
    tri = v[part.faces]                                    # (k, 3, 3)
    centroid = tri.mean(axis=1)
    k = int(np.argmin(np.linalg.norm(centroid - point, axis=1)))
    n = np.cross(tri[k, 1] - tri[k, 0], tri[k, 2] - tri[k, 0])
    length = np.linalg.norm(n)
    return n / length if length > 0 else np.array([0.0, 0.0, 1.0])
