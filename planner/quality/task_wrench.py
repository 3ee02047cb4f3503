"""The task wrench space (TWS) of a primitive task, and the joint-push check.

Conventions (thesis 5.4, "Wrench-based grasp evaluation"):

* **Sign.** A task wrench is a wrench the grasp must *apply to the object*, the same
  convention as the grasp wrench space of ``planner.quality.wrench`` (contact forces pushing on
  the object). So the rows can be passed as they are to
  ``planner.quality.metrics.task_wrench_scale(gws, tws)``. Gravity ``g`` therefore gives
  ``-m g`` (the grasp carries the weight: ``g = (0, 0, -9.81)`` gives ``(0, 0, +9.81 m)``).
* **Force axes** (``xt: force 10 N``, ``axt: force 0.2 N.m``): in the task frame
  formalism the object exerts the stated force or torque on its environment along that
  axis of the task frame; the environment pushes back, and the grasp must apply the
  stated value: **a stated force f along an axis gives +f** (one sign, as stated). A force
  acts at the task frame's origin, so it also has a moment about ``center``. **A zero
  force means that axis is free** (force-controlled to zero: nothing to resist).
* **Velocity axes** (``yt: velocity 10 cm.s^-1``): the TFF gives no accelerations, so a
  heuristic (the thesis suggests one) is used: the object is brought from rest to the
  stated twist, and back to rest, within ``ACCELERATION_TIME`` (0.5 s). One MotionSpec
  is one twist: linear acceleration ``a = v / t_acc`` (force ``m a`` at the centre of
  mass) and angular acceleration ``alpha = omega / t_acc`` about the task frame's axes
  through its origin (torque ``I alpha`` with ``I = m r^2``, ``r = 1 / torque_scale``, an
  upper bound of the moment of inertia of a body within ``r`` of its centre, plus the
  force ``m alpha x (c - o)`` that moves the centre of mass when the rotation axis misses
  it). Accelerating and braking give the inertial wrench with **both signs**.
* **Gravity** from ``gravity:`` of the ManipulationTask (an ``AccelerationVector`` in the
  object's base frame), acting at the centre of mass. Without it the object is weightless.
* **Explicit wrenches** (``wrenches: [Force(...), Torque(...), Wrench(...)]``) are
  stated like force axes (the grasp applies them as written) at their target frame,
  which must be the task frame or a frame of ``frame_poses``; components are in the
  orientation frame ``[coordinates]``, which must be the orientation of one of those
  frames. Wrenches that cannot be placed are left out, with a note.

Each MotionSpec is one phase of the task: its vertices are ``G + F +- I`` (gravity,
forces, inertial wrench of its twist). The TWS is the convex hull of the vertices of all
phases (with no motion: the single wrench ``G + F``). Torques are multiplied by
``torque_scale`` (1/m, 1 / object max radius, as in the GWS) so that both spaces have
the same units.

Units: SI (kg, m, s, N, N.m, rad); wrench rows (fx, fy, fz, s tx, s ty, s tz) with forces in
N and torques in N.m times ``torque_scale``, all in the object's base frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from gddl_lang import model as m

ACCELERATION_TIME = 0.5    # s: time to reach a stated velocity from rest (and to stop again)
_LINEAR_AXES = {"xt": 0, "yt": 1, "zt": 2}
_ANGULAR_AXES = {"axt": 0, "ayt": 1, "azt": 2}
# Wrench rows closer than this (relative to the largest row norm) are merged.
_MERGE_TOLERANCE = 1e-12


@dataclass(frozen=True, eq=False)
class TaskWrenchSpace:
    """The TWS vertices (k, 6) in the object frame, and notes on what was left out."""

    wrenches: np.ndarray
    notes: tuple[str, ...] = ()


def task_wrenches(analysis, primitive_task: m.PrimitiveTaskDecl, mass_kg: float, center: np.ndarray,
                  torque_scale: float, task_frame_pose: np.ndarray) -> np.ndarray:
    """Vertices of the task wrench space of ``primitive_task``, shape (k, 6), object frame.

    Args:
        analysis: the ``gddl_lang`` Analysis the task comes from.
        primitive_task: a primitive task of a ManipulationTask of that analysis.
        mass_kg: the object's mass (from its URDF inertials), kg, >= 0.
        center: (3,) the object's centre of mass in its base frame, m: where gravity and
            inertial forces act, and the torque reference (as for the GWS).
        torque_scale: 1/m factor on torques (1 / object max radius), > 0.
        task_frame_pose: (4, 4) the task frame in the object base frame (after grasping,
            the grasp frame's pose).

    Returns:
        (k, 6) wrenches the grasp must apply (module docstring); (0, 6) when the task
        asks for nothing (no gravity, no motion, no force).
    """
    return task_wrench_space(analysis, primitive_task, mass_kg, center, torque_scale,
                             task_frame_pose).wrenches


def task_wrench_space(analysis, primitive_task: m.PrimitiveTaskDecl, mass_kg: float, center: np.ndarray,
                      torque_scale: float, task_frame_pose: np.ndarray, *,
                      frame_poses: Mapping[str, np.ndarray] | None = None) -> TaskWrenchSpace:
    """``task_wrenches`` with notes; ``frame_poses`` maps frame names (``{knife_edge}``)
    to their (4, 4) poses in the object frame, for explicit wrenches on other frames."""
    c = _vector(center, "center")
    pose = np.asarray(task_frame_pose, dtype=float)
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
        raise ValueError(f"task_frame_pose must be a finite (4, 4) matrix, got shape {pose.shape}")
    if not math.isfinite(mass_kg) or mass_kg < 0:
        raise ValueError(f"mass_kg must be finite and >= 0, got {mass_kg!r}")
    if not math.isfinite(torque_scale) or torque_scale <= 0:
        raise ValueError(f"torque_scale must be finite and > 0, got {torque_scale!r}")
    notes: list[str] = []
    base = _gravity(analysis, primitive_task, mass_kg, notes)
    base = base + _explicit_wrenches(analysis, primitive_task, c, pose, frame_poses or {}, notes)
    phases = []
    for ref in primitive_task.motions:
        spec = analysis.target(ref)
        if not isinstance(spec, m.MotionSpecDecl):
            notes.append(f"motion '{ref.text}' is left out: it does not resolve to a MotionSpec")
            continue
        force, inertial = _motion(analysis, spec, mass_kg, c, torque_scale, pose, notes)
        phases.append((force, inertial))
    rows = [base + f + s * i for f, i in phases for s in (1.0, -1.0)] if phases else [base]
    rows = [np.concatenate([w[:3], torque_scale * w[3:]]) for w in rows]
    return TaskWrenchSpace(_distinct_nonzero(np.array(rows).reshape(-1, 6)), tuple(notes))


def _gravity(analysis, task: m.PrimitiveTaskDecl, mass_kg: float, notes: list[str]) -> np.ndarray:
    """The wrench (unscaled) that holds the object against gravity, about its COM."""
    owner = next((t for t in analysis.decls(m.ManipulationTaskDecl) if any(p is task for p in t.tasks)), None)
    wrench = np.zeros(6)
    if owner is None or owner.gravity is None:
        return wrench
    g = [analysis.si(q) for q in owner.gravity.values]
    if len(g) != 3 or any(v is None for v in g):
        notes.append(f"gravity of '{owner.qname}' is left out: its components do not evaluate")
        return wrench
    wrench[:3] = -mass_kg * np.array(g, dtype=float)
    return wrench


def _motion(analysis, spec: m.MotionSpecDecl, mass_kg: float, c: np.ndarray, torque_scale: float,
            pose: np.ndarray, notes: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """(constant wrench of the force axes, inertial wrench of the twist), unscaled, object frame."""
    rotation, origin = pose[:3, :3], pose[:3, 3]
    force_t, torque_t, velocity_t, omega_t = (np.zeros(3) for _ in range(4))
    for axis in spec.axes:
        value = analysis.si(axis.value)
        if value is None:
            notes.append(f"axis {axis.axis} of '{spec.qname}' is left out: its value does not evaluate")
            continue
        linear = axis.axis in _LINEAR_AXES
        index = _LINEAR_AXES[axis.axis] if linear else _ANGULAR_AXES[axis.axis]
        if axis.mode == "force":
            (force_t if linear else torque_t)[index] = value
        else:
            (velocity_t if linear else omega_t)[index] = value
    force, torque = rotation @ force_t, rotation @ torque_t
    constant = np.concatenate([force, np.cross(origin - c, force) + torque])
    alpha = rotation @ omega_t / ACCELERATION_TIME
    radius = 1.0 / torque_scale
    inertial_force = mass_kg * (rotation @ velocity_t / ACCELERATION_TIME + np.cross(alpha, c - origin))
    inertial = np.concatenate([inertial_force, mass_kg * radius ** 2 * alpha])
    return constant, inertial


def _explicit_wrenches(analysis, task: m.PrimitiveTaskDecl, c: np.ndarray, task_pose: np.ndarray,
                       frame_poses: Mapping[str, np.ndarray], notes: list[str]) -> np.ndarray:
    """Sum (unscaled, object frame) of the task's Force/Torque/Wrench declarations."""
    total = np.zeros(6)
    if not task.wrenches:
        return total
    poses: dict[m.Decl, np.ndarray] = {}
    task_frame = analysis.target(task.task_frame)
    if isinstance(task_frame, m.FrameDecl):
        poses[task_frame] = task_pose
    for name, p in frame_poses.items():
        frame = next((f for f in analysis.decls(m.FrameDecl) if f.name == name or f.qname == name), None)
        if frame is not None:
            poses[frame] = np.asarray(p, dtype=float)
    for ref in task.wrenches:
        decl = analysis.target(ref)
        if not isinstance(decl, m.WrenchDecl):
            notes.append(f"wrench '{ref.text}' is left out: it does not resolve")
            continue
        target = analysis.target(decl.target.frame)
        if target not in poses:
            notes.append(f"wrench '{decl.qname}' is left out: its frame '{decl.target.frame.text}' is not placed")
            continue
        coordinates = analysis.target(decl.coordinates)
        rotation = next((p[:3, :3] for f, p in poses.items() if analysis.target(f.orientation) is coordinates), None)
        if rotation is None:
            notes.append(f"wrench '{decl.qname}' is left out: orientation '{decl.coordinates.text}' is not placed")
            continue
        values = []
        for vector in (decl.force, decl.torque):
            si = [0.0, 0.0, 0.0] if vector is None else [analysis.si(q) for q in vector.values]
            values.append(si)
        if any(len(v) != 3 or None in v for v in values):
            notes.append(f"wrench '{decl.qname}' is left out: its components do not evaluate")
            continue
        force, torque = rotation @ np.array(values[0]), rotation @ np.array(values[1])
        total += np.concatenate([force, np.cross(poses[target][:3, 3] - c, force) + torque])
    return total


def _distinct_nonzero(rows: np.ndarray) -> np.ndarray:
    if rows.size == 0:
        return np.zeros((0, 6))
    scale = float(np.abs(rows).max())
    if scale == 0.0:
        return np.zeros((0, 6))
    keep: list[np.ndarray] = []
    for w in rows:
        if np.abs(w).max() <= _MERGE_TOLERANCE * scale:
            continue
        if not any(np.abs(w - k).max() <= _MERGE_TOLERANCE * scale for k in keep):
            keep.append(w)
    return np.array(keep).reshape(-1, 6)


# ---- joint activation ----

def joint_push_ok(point: np.ndarray, normal: np.ndarray, joint_origin: np.ndarray, joint_axis: np.ndarray,
                  direction: int, mu: float, prismatic: bool = False) -> tuple[bool, str | None]:
    """Can a contact move a joint in the stated direction?

    A prismatic joint (``prismatic``) moves when the contact force has a positive
    component along ``direction * axis``: the largest over the cone, per unit normal
    force, is ``n . a + mu |a - (a . n) n|``.  A revolute joint turns by the moment:

    A point contact at ``point`` (m, object frame) with unit INWARD normal ``normal`` (into
    the joint's child link) can apply any force ``f = lambda (n + t)``, ``t . n = 0``,
    ``|t| <= mu``, ``lambda >= 0`` (its Coulomb friction cone). The moment about the
    joint axis (through ``joint_origin`` along ``joint_axis``) per unit normal force is
    ``(r x f) . a = f . (a x r)`` with ``r = point - joint_origin`` and
    ``a = direction * axis``; its largest value over the cone is
    ``n . g + mu |g - (g . n) n|`` for ``g = a x r``. The joint can be pushed when that
    is positive (above 1e-9 m relative to the moment arm).

    Args:
        direction: +1 (``Positive``: the joint value increases) or -1 (``Negative``).
        mu: friction coefficient, >= 0.

    Returns:
        (True, None), or (False, reason).
    """
    p, n, o, axis = (_vector(v, name) for v, name in ((point, "point"), (normal, "normal"),
                                                        (joint_origin, "joint_origin"), (joint_axis, "joint_axis")))
    if direction not in (1, -1):
        raise ValueError(f"direction must be +1 or -1, got {direction!r}")
    if not math.isfinite(mu) or mu < 0:
        raise ValueError(f"mu must be finite and >= 0, got {mu!r}")
    n, axis = _unit(n, "normal"), _unit(axis, "joint_axis")
    if prismatic:
        a = direction * axis
        best = float(a @ n + mu * np.linalg.norm(a - (a @ n) * n))
        if best > 1e-9:
            return True, None
        sense = "positive" if direction > 0 else "negative"
        return False, (f"a contact pushing inside its friction cone (mu {mu:g}) cannot slide the joint in the "
                       f"{sense} direction: at most {best:.3g} N along it per N of normal force")
    r = p - o
    arm = float(np.linalg.norm(r - (r @ axis) * axis))
    sense = "positive" if direction > 0 else "negative"
    if arm <= 1e-12:
        return False, "the contact lies on the joint axis: it has no moment arm"
    g = np.cross(direction * axis, r)
    tangential = g - (g @ n) * n
    best = float(g @ n + mu * np.linalg.norm(tangential))
    if best > 1e-9 * max(arm, 1e-3):
        return True, None
    return False, (f"a contact pushing inside its friction cone (mu {mu:g}) cannot turn the joint in the "
                   f"{sense} direction: at most {best:.3g} N.m per N of normal force")


def _vector(v, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite (3,) vector, got {v!r}")
    return a


def _unit(v: np.ndarray, name: str) -> np.ndarray:
    length = float(np.linalg.norm(v))
    if length < 1e-12:
        raise ValueError(f"{name} must be non-zero")
    return v / length
