"""Composition domain (thesis 5.6): samplers, strategies, templates, prototypes, specs."""
from __future__ import annotations

from dataclasses import dataclass

from .base import Decl, Node, Quantity, Ref
from .geometry import Vector


@dataclass(frozen=True, kw_only=True, eq=False)
class ValueSampler(Node):
    """RandomValueSampler(low, high) or IterativeValueSampler(low, high, steps)."""

    kind: str
    low: Quantity
    high: Quantity
    steps: int | None = None


@dataclass(frozen=True, kw_only=True, eq=False)
class PositionSampler(Node):
    """PlanarPositionSampler (plane, v, w), SpherePositionSampler (radius, azimuth,
    elevation) or CylinderPositionSampler (radius, angle, height)."""

    kind: str
    plane: tuple[Vector, Vector] | None = None
    v: ValueSampler | None = None
    w: ValueSampler | None = None
    radius: Quantity | None = None
    azimuth: ValueSampler | None = None
    elevation: ValueSampler | None = None
    angle: ValueSampler | None = None
    height: ValueSampler | None = None


@dataclass(frozen=True, kw_only=True, eq=False)
class PoseSamplerDecl(Decl):
    KIND = "sampler"
    sampler_kind: str
    position: PositionSampler | None
    roll: ValueSampler | None


@dataclass(frozen=True, kw_only=True, eq=False)
class GraspStrategy(Node):
    name: str | None
    role: str | None
    task: Ref | None
    configuration: Ref | None


@dataclass(frozen=True, kw_only=True, eq=False)
class Approach(Node):
    sampler: Ref | None
    frame: Ref | None


@dataclass(frozen=True, kw_only=True, eq=False)
class GraspTemplateDecl(Decl):
    KIND = "template"
    strategies: tuple[GraspStrategy, ...]
    approach: Approach | None


@dataclass(frozen=True, kw_only=True, eq=False)
class PrototypeDecl(Decl):
    KIND = "prototype"
    object: Ref | None
    task: Ref | None
    templates: tuple[GraspTemplateDecl, ...]

    def children(self) -> tuple[Decl, ...]:
        return self.templates


@dataclass(frozen=True, kw_only=True, eq=False)
class SpecificationDecl(Decl):
    KIND = "specification"
    manipulator: Ref | None
    prototype: Ref | None
