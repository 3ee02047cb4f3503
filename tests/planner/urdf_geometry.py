"""Test helper: an independent reading of a URDF for checking the planner's contacts.

Forward kinematics and point-to-surface distances written here from the URDF text
(lxml), sharing no code with the planner: a contact the planner reports must be within
the contact threshold of the hand link it names, posed from the result's wrist pose and
joint values alone, and on the object's surface at its default configuration.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from lxml import etree


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _origin(element) -> np.ndarray:
    t = np.eye(4)
    o = element.find("origin") if element is not None else None
    if o is not None:
        t[:3, 3] = [float(v) for v in (o.get("xyz") or "0 0 0").split()]
        t[:3, :3] = _rpy(*[float(v) for v in (o.get("rpy") or "0 0 0").split()])
    return t


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


@dataclass
class Shape:
    kind: str
    pose: np.ndarray            # (4, 4) in the link frame
    size: tuple[float, ...]
    mesh: trimesh.Trimesh | None = None


class Robot:
    """Links, joints and collision shapes of one URDF file."""

    def __init__(self, path: Path) -> None:
        root = etree.parse(str(path)).getroot()
        self.joints = []
        for j in root.iter("joint"):
            axis = j.find("axis")
            limit = j.find("limit")
            self.joints.append((j.get("name"), j.get("type"), j.find("parent").get("link"),
                                j.find("child").get("link"), _origin(j),
                                np.array([float(v) for v in (axis.get("xyz") if axis is not None else "1 0 0").split()]),
                                (float(limit.get("lower", 0)), float(limit.get("upper", 0))) if limit is not None else None))
        names = [link.get("name") for link in root.iter("link")]
        self.root = next(n for n in names if n not in {j[3] for j in self.joints})
        self.shapes: dict[str, list[Shape]] = {}
        for link in root.iter("link"):
            for c in link.iter("collision"):
                g = c.find("geometry")[0]
                pose = _origin(c)
                if g.tag == "box":
                    shape = Shape("box", pose, tuple(float(v) for v in g.get("size").split()))
                elif g.tag == "cylinder":
                    shape = Shape("cylinder", pose, (float(g.get("radius")), float(g.get("length"))))
                elif g.tag == "sphere":
                    shape = Shape("sphere", pose, (float(g.get("radius")),))
                else:
                    mesh = trimesh.load(str(path.parent / g.get("filename")), force="mesh")
                    if g.get("scale"):
                        mesh.apply_scale([float(v) for v in g.get("scale").split()])
                    shape = Shape("mesh", pose, (), mesh)
                self.shapes.setdefault(link.get("name"), []).append(shape)

    def poses(self, values: dict[str, float], base: np.ndarray = np.eye(4), clip: bool = False) -> dict[str, np.ndarray]:
        """Every link's pose for joint ``values`` (missing ones 0), the root at ``base``."""
        out = {self.root: np.asarray(base, dtype=float)}
        pending = list(self.joints)
        while pending:
            rest = []
            for name, kind, parent, child, origin, axis, limit in pending:
                if parent not in out:
                    rest.append((name, kind, parent, child, origin, axis, limit))
                    continue
                q = float(values.get(name, 0.0))
                if clip and limit is not None and kind != "continuous":
                    q = min(max(q, limit[0]), limit[1])
                motion = np.eye(4)
                if kind in ("revolute", "continuous"):
                    motion[:3, :3] = _axis_angle(axis, q)
                elif kind == "prismatic":
                    motion[:3, 3] = q * axis / np.linalg.norm(axis)
                out[child] = out[parent] @ origin @ motion
            if len(rest) == len(pending):
                raise ValueError("the URDF's joints do not form a tree")
            pending = rest
        return out

    def distance(self, link: str, link_pose: np.ndarray, point: np.ndarray) -> float:
        """Signed distance (m) from a point to the link's collision geometry (negative
        inside), the least over its elements."""
        best = math.inf
        for s in self.shapes.get(link, []):
            pose = link_pose @ s.pose
            local = pose[:3, :3].T @ (np.asarray(point) - pose[:3, 3])
            best = min(best, _shape_distance(s, local))
        return best


def _shape_distance(s: Shape, p: np.ndarray) -> float:
    if s.kind == "sphere":
        return float(np.linalg.norm(p) - s.size[0])
    if s.kind == "box":
        q = np.abs(p) - 0.5 * np.asarray(s.size)
        return float(np.linalg.norm(np.maximum(q, 0)) + min(q.max(), 0.0))
    if s.kind == "cylinder":
        radial, axial = math.hypot(p[0], p[1]) - s.size[0], abs(p[2]) - 0.5 * s.size[1]
        return float(math.hypot(max(radial, 0), max(axial, 0)) + min(max(radial, axial), 0.0))
    closest, distance, _ = trimesh.proximity.closest_point(s.mesh, p[None])
    inside = s.mesh.contains(p[None])[0] if s.mesh.is_watertight else False
    return float(-distance[0] if inside else distance[0])
