"""Completion: what may be written at a cursor, worked out from the CURRENT text (which
may be broken) and the last good `Analysis` (which may be older than the text).

The context comes from a small scanner over the current text, from the start of the
top-level declaration around the cursor up to the cursor: the stack of open `{ ( [`
with the keyword before each (`Object {`, `PositionVector(`), the member whose value is
being written (`link:`), whether the cursor follows a number (unit completion), and
whether it is at the start of a top-level line (declaration snippets).

What each position accepts is not a second hand-written table: `_SPECIMEN` below is a
GDDL text with every member of every element, lowered by the real lowering once; the
same scanner walks it and records, per context key, the kinds of the references
(Ref.expect, from lower.py), the dimensions of the quantities (Quantity.expect), the
member keywords, blocks, enum words and nested types met there. A test checks that the
specimen uses every member keyword of gddl.tx.

Names are offered as they would be written at the cursor: the shortest suffix of the
qualified name that the binder's lookup (binder.candidates, same order) resolves to the
same symbol from the cursor's package, enclosing declaration and imports. Per-analysis
data (symbols by kind, unit dimensions, written forms) is cached, so a completion costs
a scan of one declaration plus dictionary look-ups.
"""
from __future__ import annotations

import re
import weakref
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Iterable, NamedTuple

from .. import model as m
from .. import units as u
from ..analysis import STDLIB_PATH, Analysis, unit_evaluator
from ..binder import STDLIB_NAMESPACE, FileScope, Symbol, candidates, file_scope, kind_label
from ..evaluate import UnitEvaluator
from ..keywords import ENUMS, TOP_LEVEL_TYPES
from ..lower import RefUse, clean_name
from ..source import parse_file
from ..span import Span
from .si_text import si_text

# Item.kind values: LSP CompletionItemKind names in snake_case.
TYPE, MEMBER, KEYWORD, ENUM_MEMBER, UNIT_KIND, SNIPPET, REFERENCE, MODULE = (
    "class", "property", "keyword", "enum_member", "unit", "snippet", "reference", "module")


@dataclass(frozen=True)
class Item:
    """One completion. `insert_text` is LSP snippet syntax when `is_snippet`; it
    replaces the text from `replace_from` (a code-point offset) to the cursor, which is
    the name, unit symbol or `{frame` being typed (equal to the cursor when nothing is
    typed yet)."""

    label: str
    kind: str
    detail: str = ""
    insert_text: str = ""
    is_snippet: bool = False
    sort_text: str = ""
    documentation: str | None = None
    replace_from: int | None = None


# ---- tokens and the scanner ----------------------------------------------------------
_ID = r"[^\W\d]\w*"
_TOKEN = re.compile(rf"""
    (?P<str>"(?:[^"\\\n]|\\.)*"?)
  | (?P<com>//[^\n]*|/\*.*?(?:\*/|\Z))
  | (?P<frame>\{{[ \t]*{_ID}[ \t]*\}})
  | (?P<orient>\[[ \t]*{_ID}[ \t]*\])
  | (?P<num>[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)
  | (?P<name>{_ID}(?:\.{_ID})*(?:\.\*)?)
  | (?P<ws>\s+)
  | (?P<p>.)
""", re.X | re.S)
_NAMEISH = ("name", "frame", "orient")
_ALIASES = {"Gripper": "Manipulator", "DextrousHand": "Manipulator",
            "AnthropomorphicHand": "Manipulator", "Thumb": "Finger"}
_MANIPULATOR_KINDS = ("Manipulator", "Gripper", "DextrousHand", "AnthropomorphicHand")


class _Tok(NamedTuple):
    kind: str      # str, com, frame, orient, num, name, or the punctuation character
    text: str
    start: int
    end: int


def _tokens(text: str, start: int, end: int) -> Iterable[_Tok]:
    """Tokens of text[start:end] without whitespace. `[x]` right after `:` is a list of
    one name and `{ x }` right after a block keyword is a block of one word, so both
    are split into their brackets and the name."""
    prev = prev2 = None
    for mt in _TOKEN.finditer(text, start, end):
        kind = mt.lastgroup
        if kind == "ws":
            continue
        word, s, e = mt.group(), mt.start(), mt.end()
        if kind == "p":
            kind = word
        if kind == "com":
            yield _Tok(kind, word, s, e)
            continue
        if (kind == "orient" and prev == ":") or (kind == "frame" and prev == "name" and prev2 not in (":", "=")):
            inner = word[1:-1].strip()
            i = s + word.index(inner)
            yield _Tok(word[0], word[0], s, s + 1)
            yield _Tok("name", inner, i, i + len(inner))
            yield _Tok(word[-1], word[-1], e - 1, e)
            prev2, prev = "name", word[-1]
            continue
        yield _Tok(kind, word, s, e)
        prev2, prev = prev, kind


@dataclass
class _Frame:
    kind: str              # "{", "(" or "["
    label: str | None      # block or call keyword (Object, PositionVector); None for lists
    name: str | None       # the declaration (or joint) named before `: Label`
    member: str | None     # the member whose value this bracket is in ("*" = a name)
    start: int
    arg: int = 0           # commas seen, for calls
    bar: bool = False      # after `|` in the current argument
    package: bool = False


Key = tuple  # (block label, member, call label, argument, after bar, mode)


class _Scanner:
    def __init__(self, norm, modes: set[str]) -> None:
        self.stack: list[_Frame] = []
        self.hist: list[_Tok] = []
        self.norm = norm       # (block label, name token) -> member keyword or "*"
        self.modes = modes     # words between a member and its quantity (velocity, force)

    def block(self) -> _Frame | None:
        return next((f for f in reversed(self.stack) if f.kind == "{" and not f.package), None)

    def label(self) -> str | None:
        b = self.block()
        return b.label if b is not None else None

    def feed(self, t: _Tok) -> None:
        k, h = t.kind, self.hist
        if k == "com":
            return
        top = self.stack[-1] if self.stack else None
        if k == "{":
            label, name, member, package = self._head()
            self.stack.append(_Frame("{", label, name, member, t.start, package=package))
        elif k == "(":
            label = h[-1].text if h and h[-1].kind == "name" else None
            name = member = None
            if len(h) >= 3 and h[-2].kind in (":", "=") and h[-3].kind in _NAMEISH:
                name, member = h[-3].text, self.norm(self.label(), h[-3])
            elif top is not None and top.kind in "([":
                member = top.member
            self.stack.append(_Frame("(", label, name, member, t.start))
        elif k == "[":
            member = None
            if len(h) >= 2 and h[-1].kind == ":" and h[-2].kind in _NAMEISH:
                member = self.norm(self.label(), h[-2])
            self.stack.append(_Frame("[", None, None, member, t.start))
        elif k in ")]}":
            want = {")": "(", "]": "[", "}": "{"}[k]
            for i in range(len(self.stack) - 1, -1, -1):
                if self.stack[i].kind == want:
                    del self.stack[i:]
                    break
        elif k == "," and top is not None and top.kind == "(":
            top.arg += 1
            top.bar = False
        elif k == "|" and top is not None and top.kind == "(":
            top.bar = True
        h.append(t)

    def _head(self):
        """(label, declaration name, member, is package) of a `{` about to open."""
        h = self.hist
        i = len(h) - 1
        if i < 0:
            return None, None, None, False
        if h[i].kind == "name" and i >= 1 and h[i - 1].kind == "name" and h[i - 1].text == "package":
            return "package", h[i].text, None, True
        if h[i].kind == "str" and i >= 2 and h[i - 1].text == "by":
            i -= 2
        if h[i].kind != "name":
            return None, None, None, False
        label = _ALIASES.get(h[i].text, h[i].text)
        if i >= 2 and h[i - 1].kind in (":", "=") and h[i - 2].kind in _NAMEISH:
            return label, h[i - 2].text, self.norm(self.label(), h[i - 2]), False
        return label, None, None, False

    def where(self, hist: list[_Tok] | None = None) -> tuple[str, object]:
        """Role of the position after `hist` (default: everything fed) and its key:
        ("top", None), ("decl_type", name token), ("import", None), ("key", Key),
        ("value", Key) or ("none", None)."""
        h = self.hist if hist is None else hist
        frames = [f for f in self.stack if not f.package]
        last = h[-1] if h else None
        lk = last.kind if last is not None else None
        if not frames:
            if lk in (":", "=") and len(h) >= 2 and h[-2].kind in _NAMEISH:
                return "decl_type", h[-2]
            if lk == "name" and last.text == "import":
                return "import", None
            return "top", None
        top, label = frames[-1], self.label()
        if top.kind == "(":
            if lk in ("(", ",", "|"):
                return "value", (label, top.member, top.label, top.arg, top.bar, None)
            return "none", None
        if top.kind == "[":
            if lk in ("[", ","):
                return "value", (label, top.member, None, None, False, None)
            return "none", None
        if lk in (":", "=") and len(h) >= 2 and h[-2].kind in _NAMEISH:
            return "value", (label, self.norm(label, h[-2]), None, None, False, None)
        if (lk == "name" and last.text in self.modes and len(h) >= 3 and h[-2].kind == ":"
                and h[-3].kind == "name"):
            return "value", (label, self.norm(label, h[-3]), None, None, False, last.text)
        return "key", (label, None, None, None, False, None)


def _general(key: Key) -> list[Key]:
    """The key itself, then looser forms for a call (any member, any argument)."""
    block, member, call, arg, bar, mode = key
    if call is None:
        return [key]
    return [key, (None, None, call, arg, bar, None), (block, member, call, None, bar, mode),
            (None, None, call, None, bar, None)]


# ---- what each position accepts, derived from a specimen text ---------------------------
_SPECIMEN = """\
import spec.units.*
import "robot.urdf"
package spec.units {
  dim: Dimension { Length: 1 Mass: 1 Time: 1 Current: 1 Temperature: 1 Amount: 1
                   LuminousIntensity: 1 PlaneAngle: 1 SolidAngle: 1 }
  unit_a: Unit { name: unit_a dimension: dim documentation: "text" }
  unit_b: ScaledUnit { name: unit_b base: unit_a scale: 2.0 documentation: "text" }
}
p: Point
[o]: OrientationFrame
{f}: Frame(p, [o])
B: Body
pose_a: Pose({f}|B, {f}|B, [o], PositionVector(0 m, 0 m, 0 m), RollPitchYawAngle(0 rad, 0 rad, 0 rad))
pose_b: Pose({f}, {f}, [o], PositionVector(0 m, 0 m, 0 m), Quaternion(1, 0, 0, 0))
force_a: Force({f}|B, [o], ForceVector(0 N, 0 N, 0 N))
torque_a: Torque({f}|B, [o], TorqueVector(0 N.m, 0 N.m, 0 N.m))
wrench_a: Wrench({f}|B, [o], ForceVector(0 N, 0 N, 0 N), TorqueVector(0 N.m, 0 N.m, 0 N.m))
aff: Affordance { description: "text" }
mat: Material { description: "text" }
fr: Friction { materials: [mat, mat] coefficient: 0.5 }
real: RealRegion { origin: {f} link: r.l body: B material: mat }
marker_1: MarkerRegion { origin: {f} link: r.l shape: Cone(1 m, 1 m) body: B }
marker_2: MarkerRegion { origin: {f} link: r.l shape: Cylinder(1 m, 1 m) }
marker_3: MarkerRegion { origin: {f} link: r.l shape: Box(1 m, 1 m, 1 m) }
marker_4: MarkerRegion { origin: {f} link: r.l shape: Sphere(1 m) }
virtual_1: VirtualLink { origin: {f} shape: Cone(1 m, 1 m) body: B }
virtual_2: VirtualLink { origin: {f} shape: Cylinder(1 m, 1 m) }
virtual_3: VirtualLink { origin: {f} shape: Box(1 m, 1 m, 1 m) }
virtual_4: VirtualLink { origin: {f} shape: Sphere(1 m) }
obj: Object {
  kinematics: r
  offered_affordances: [aff]
  regions: [real]
  frames: [{f}]
  transformations: [pose_a]
  material: mat
  description: "text"
}
motion_v: MotionSpec {
  xt: velocity 0 m.s^-1  yt: velocity 0 m.s^-1  zt: velocity 0 m.s^-1
  axt: velocity 0 rad.s^-1  ayt: velocity 0 rad.s^-1  azt: velocity 0 rad.s^-1
}
motion_f: MotionSpec {
  xt: force 0 N  yt: force 0 N  zt: force 0 N  axt: force 0 N.m  ayt: force 0 N.m  azt: force 0 N.m
}
task: ManipulationTask {
  description: "text"
  required_affordances: [aff]
  gravity: AccelerationVector(0 m.s^-2, 0 m.s^-2, 0 m.s^-2)
  Decomposition {
    t1: DirectManipulationTask {
      Evaluation {
        ForceClosure
        EpsilonQuality { threshold: 0.1 }
        VolumeQuality { threshold: 0.1 }
        TaskWrenchSpace { threshold: 0.1 }
        RegionUsage {
          real: Required
          real: Hint
          real: Forbidden
        }
      }
      type: MotionOriented
      task_frame: {f}
      motion: [motion_v]
      wrenches: [force_a]
      description: "text"
    }
    t2: DirectManipulationTask {
      Evaluation {
        EpsilonQuality
        VolumeQuality
        TaskWrenchSpace
      }
      type: ContactOriented
      task_frame: {f}
    }
    t3: ToolUseTask {
      Evaluation {
        ForceClosure
      }
      task_frame: {f}
      tool_frame: {f}
      motion: [motion_v]
      wrenches: [force_a]
      description: "text"
    }
    t4: JointActivationTask {
      Evaluation {
        ForceClosure
      }
      direction: Positive
      joint: r.j
      force: 1 N
      description: "text"
    }
    t5: JointActivationTask {
      Evaluation {
        ForceClosure
      }
      direction: Negative
      joint: r.j
    }
    t6: LinkActivationTask {
      Evaluation {
        ForceClosure
      }
      link: r.l
      force: 1 N
      description: "text"
    }
  }
}
VF: VirtualFinger
tax: GraspTaxonomy by "author" {
  description: "text"
  cat: Category {
    description: "text"
    sub: Category {
      description: "text"
    }
    g: Grasp {
      description: "text"
      id: 0
      virtual_fingers: [VF, VF]
      Example {
        author: "text"
        description: "text"
        image: "text"
      }
    }
  }
}
hand: Manipulator {
  kinematics: r
  grasp_taxonomy: tax
  material: mat
  contact_model: Frictionless
  contact_model: PointContactWithFriction
  contact_model: SoftFinger
  contact_radius: 5 mm
  description: "text"
  KinematicAnnotation {
    origin: {f}
    palm: Palm {
      links: [r.l, r.l]
    }
    thumb: Thumb {
      root: r.l
      tip: r.l
    }
    finger: Finger {
      root: r.l
      tip: r.l
    }
  }
  SubConfigurations {
    sc: SubConfiguration {
      semantics: tax.cat.g
      task_frame: {f}
      pose: pose_a
      VirtualFingerMap {
        VF: [palm, palm]
      }
      Values {
        r.j: JointValue { open: 0 rad close: 0 rad }
      }
    }
  }
}
planar_1: PlanarPoseSampler {
  position_sampler: PlanarPositionSampler {
    plane: Plane(PositionVector(0 m, 1 m, 0 m), PositionVector(0 m, 0 m, 1 m))
    v: RandomValueSampler(0 m, 1 m)
    w: IterativeValueSampler(0 m, 1 m, 3)
  }
  roll: RandomValueSampler(0 rad, 1 rad)
}
planar_2: PlanarPoseSampler {
  position_sampler: PlanarPositionSampler {
    plane: Plane(PositionVector(0 m, 1 m), PositionVector(0 m, 0 m))
    v: IterativeValueSampler(0 m, 1 m, 3)
    w: RandomValueSampler(0 m, 1 m)
  }
  roll: IterativeValueSampler(0 rad, 1 rad, 3)
}
sphere_1: SpherePoseSampler {
  position_sampler: SpherePositionSampler {
    radius: 1 m
    azimuth: RandomValueSampler(0 rad, 1 rad)
    elevation: IterativeValueSampler(0 rad, 1 rad, 3)
  }
  roll: RandomValueSampler(0 rad, 1 rad)
}
sphere_2: SpherePoseSampler {
  position_sampler: SpherePositionSampler {
    radius: 1 m
    azimuth: IterativeValueSampler(0 rad, 1 rad, 3)
    elevation: RandomValueSampler(0 rad, 1 rad)
  }
  roll: IterativeValueSampler(0 rad, 1 rad, 3)
}
cylinder_1: CylinderPoseSampler {
  position_sampler: CylinderPositionSampler {
    radius: 1 m
    angle: RandomValueSampler(0 rad, 1 rad)
    height: IterativeValueSampler(0 m, 1 m, 3)
  }
  roll: RandomValueSampler(0 rad, 1 rad)
}
cylinder_2: CylinderPoseSampler {
  position_sampler: CylinderPositionSampler {
    radius: 1 m
    angle: IterativeValueSampler(0 rad, 1 rad, 3)
    height: RandomValueSampler(0 m, 1 m)
  }
  roll: IterativeValueSampler(0 rad, 1 rad, 3)
}
proto: GraspPrototype {
  object: obj
  task: task
  description: "text"
  GraspTemplates {
    tmpl: GraspTemplate {
      Strategies {
        GraspStrategy {
          role: Main
          task: task.t1
          configuration: tax.cat.g
        }
        GraspStrategy {
          role: Auxiliary
          task: task.t4
          configuration: tax.cat.g
        }
      }
      Approach {
        sampler: planar_1
        frame: {f}
      }
    }
  }
}
spec: GraspSpecification { manipulator: hand prototype: proto description: "text" }
"""


@dataclass
class _Tables:
    members: dict = field(default_factory=dict)      # block label -> {member keyword}
    blocks: dict = field(default_factory=dict)       # block label -> {nested block keyword}
    bare: dict = field(default_factory=dict)         # block label -> {bare keyword}
    key_refs: dict = field(default_factory=dict)     # block label -> kinds of names used as keys
    value_refs: dict = field(default_factory=dict)   # Key -> kinds of references
    types: dict = field(default_factory=dict)        # Key -> {type keyword followed by { or (}
    enums: dict = field(default_factory=dict)        # Key -> {enum word}
    dims: dict = field(default_factory=dict)         # Key -> {dimension class}
    plain: set = field(default_factory=set)          # Keys where a plain number goes
    modes: set = field(default_factory=set)          # velocity, force

    def norm(self, label, tok: _Tok) -> str:
        return tok.text if tok.text in self.members.get(label, ()) else "*"

    def lookup(self, table: dict, key: Key):
        for k in _general(key):
            if k in table:
                return table[k]
        return None


def _add(table: dict, key, values: Iterable[str]) -> None:
    table.setdefault(key, {}).update(dict.fromkeys(values))


@lru_cache(maxsize=1)
def _tables() -> _Tables:
    fs = parse_file(_SPECIMEN, "<completion specimen>")
    bad = [d.message for d in fs.diagnostics if d.code == "syntax-error"]
    if bad:   # a bug of ours (the tests parse the specimen)
        raise RuntimeError(f"completion specimen does not parse: {bad}")
    unit_starts = {f.symbol.span.start for q in fs.quantities for f in q.factors}
    refs = {use.ref.span.start: use.ref.expect for use in fs.refs if use.ref.span.start not in unit_starts}
    quantities = {q.span.start: q for q in fs.quantities}
    names: set[int] = set()
    todo = [d for _, d in fs.decls]
    while todo:
        d = todo.pop()
        names.add(d.name_span.start)
        todo.extend(d.children())
    t = _Tables()
    sc = _Scanner(lambda label, tok: "*" if tok.start in refs or tok.start in names else tok.text, t.modes)
    toks = [x for x in _tokens(_SPECIMEN, 0, len(_SPECIMEN)) if x.kind != "com"]
    for i, tok in enumerate(toks):
        nxt = toks[i + 1].kind if i + 1 < len(toks) else None
        h = sc.hist
        if tok.kind == "num":
            q = quantities.get(tok.start)
            if q is not None and len(h) >= 2 and h[-1].kind == "name" and h[-2].kind == ":":
                t.modes.add(h[-1].text)
            role, key = sc.where()
            if role == "value":
                for k in _general(key):
                    if q is not None:
                        _add(t.dims, k, q.expect)
                    elif not (h and h[-1].kind == "^"):
                        t.plain.add(k)
        elif tok.kind in _NAMEISH and tok.start not in unit_starts:
            role, key = sc.where()
            if tok.start in refs:
                if role == "value":
                    for k in _general(key):
                        t.value_refs[k] = t.value_refs.get(k, frozenset()) | refs[tok.start]
                elif role == "key":
                    t.key_refs[key[0]] = t.key_refs.get(key[0], frozenset()) | refs[tok.start]
            elif tok.kind == "name" and role == "key" and tok.start not in names:
                table = t.members if nxt == ":" else t.blocks if nxt == "{" else t.bare
                _add(table, key[0], [tok.text])
            elif tok.kind == "name" and role == "value":
                if nxt in ("{", "("):
                    for k in _general(key):
                        _add(t.types, k, [tok.text])
                elif tok.text in ENUMS:
                    _add(t.enums, key, [tok.text])
        sc.feed(tok)
    return t


# ---- snippets -------------------------------------------------------------------------
def _manipulator(kind: str) -> str:
    return (kind + " {\n  kinematics: ${2:robot}\n  grasp_taxonomy: ${3:taxonomy}\n\n"
            "  KinematicAnnotation {\n    origin: {${4:base}}\n"
            "    ${5:palm}: Palm {\n      links: [${6:robot.base_link}]\n    }\n  }\n\n"
            "  SubConfigurations {\n    $0\n  }\n}")


# Bodies of declarations (placeholders from $2: $1 is the name) and of values ($1 on).
_BODIES: dict[str, str] = {
    "Dimension": "Dimension { ${2|Length,Mass,Time,Current,Temperature,Amount,LuminousIntensity,"
                 "PlaneAngle,SolidAngle|}: ${3:1} }",
    "Unit": "Unit {\n  name: ${2:unit_name}\n  dimension: ${3:length}\n  documentation: \"${4:what it is}\"\n}",
    "ScaledUnit": "ScaledUnit {\n  name: ${2:unit_name}\n  base: ${3:m}\n  scale: ${4:0.0254}\n"
                  "  documentation: \"${5:what it is}\"\n}",
    "Point": "Point",
    "OrientationFrame": "OrientationFrame",
    "Frame": "Frame(${2:origin}, [${3:orientation}])",
    "Body": "Body",
    "Pose": "Pose(\n  {${2:target}}|${3:TargetBody},\n  {${4:reference}}|${5:ReferenceBody},\n"
            "  [${6:orientation}],\n  PositionVector(${7:0 m}, ${8:0 m}, ${9:0 m}),\n"
            "  RollPitchYawAngle(${10:0 rad}, ${11:0 rad}, ${12:0 rad})\n)",
    "Force": "Force({${2:frame}}, [${3:orientation}], ForceVector(${4:0 N}, ${5:0 N}, ${6:0 N}))",
    "Torque": "Torque({${2:frame}}, [${3:orientation}], TorqueVector(${4:0 N.m}, ${5:0 N.m}, ${6:0 N.m}))",
    "Wrench": "Wrench({${2:frame}}, [${3:orientation}], ForceVector(${4:0 N}, ${5:0 N}, ${6:0 N}), "
              "TorqueVector(${7:0 N.m}, ${8:0 N.m}, ${9:0 N.m}))",
    "Affordance": "Affordance {\n  description: \"${2:Enables ...}\"\n}",
    "RealRegion": "RealRegion {\n  origin: {${2:frame}}\n  link: ${3:robot.link}\n  body: ${4:RegionBody}\n}",
    "MarkerRegion": "MarkerRegion {\n  origin: {${2:frame}}\n  link: ${3:robot.link}\n"
                    "  shape: ${4:Cylinder(1 cm, 5 cm)}\n  body: ${5:RegionBody}\n}",
    "VirtualLink": "VirtualLink {\n  origin: {${2:frame}}\n  shape: ${3:Cone(20 cm, 50 cm)}\n"
                   "  body: ${4:RegionBody}\n}",
    "Object": "Object {\n  kinematics: ${2:robot}\n  offered_affordances: [${3:affordance}]\n"
              "  regions: [${4:Region}]\n  frames: [{${5:frame}}]\n  transformations: [${6:pose}]\n$0}",
    "Material": "Material {\n  description: \"${2:surface}\"\n}",
    "Friction": "Friction {\n  materials: [${2:material}, ${3:other_material}]\n  coefficient: ${4:0.5}\n}",
    "MotionSpec": "MotionSpec {\n  xt: velocity ${2:0 m.s^-1}\n  yt: velocity ${3:0 m.s^-1}\n"
                  "  zt: velocity ${4:0 m.s^-1}\n  axt: velocity ${5:0 rad.s^-1}\n"
                  "  ayt: velocity ${6:0 rad.s^-1}\n  azt: velocity ${7:0 rad.s^-1}\n}",
    "ManipulationTask": "ManipulationTask {\n  required_affordances: [${2:affordance}]\n\n"
                        "  Decomposition {\n    ${3:carry}: DirectManipulationTask {\n"
                        "      Evaluation { ForceClosure }\n"
                        "      type: ${4|MotionOriented,ContactOriented|}\n"
                        "      task_frame: {${5:grasp}}\n      motion: [${6:motion}]\n    }$0\n  }\n}",
    "DirectManipulationTask": "DirectManipulationTask {\n"
                              "  Evaluation { ${2|ForceClosure,EpsilonQuality,VolumeQuality,TaskWrenchSpace|} }\n"
                              "  type: ${3|MotionOriented,ContactOriented|}\n  task_frame: {${4:grasp}}\n"
                              "  motion: [${5:motion}]\n}",
    "ToolUseTask": "ToolUseTask {\n  Evaluation { ${2|TaskWrenchSpace,ForceClosure,EpsilonQuality,VolumeQuality|} }\n"
                   "  task_frame: {${3:task_frame}}\n  tool_frame: {${4:tool_frame}}\n"
                   "  motion: [${5:motion}]\n  wrenches: [${6:wrench}]\n}",
    "JointActivationTask": "JointActivationTask {\n  Evaluation {\n    RegionUsage {\n"
                           "      ${2:Region}: ${3|Required,Hint,Forbidden|}\n    }\n  }\n"
                           "  direction: ${4|Positive,Negative|}\n  joint: ${5:robot.joint}\n}",
    "LinkActivationTask": "LinkActivationTask {\n  Evaluation { ${2|ForceClosure,EpsilonQuality,VolumeQuality,"
                          "TaskWrenchSpace|} }\n  link: ${3:robot.link}\n  force: ${4:1 N}\n}",
    "VirtualFinger": "VirtualFinger",
    "GraspTaxonomy": "GraspTaxonomy by \"${2:author}\" {\n  description: \"${3:what it groups}\"\n\n"
                     "  ${4:category}: Category {\n    ${5:grasp}: Grasp {\n      id: ${6:0}\n"
                     "      virtual_fingers: [${7:VF1}]\n    }\n  }\n}",
    "Category": "Category {\n  description: \"${2:what it groups}\"\n$0}",
    "Grasp": "Grasp {\n  description: \"${2:what it is}\"\n  id: ${3:0}\n  virtual_fingers: [${4:VF1}]\n}",
    "Palm": "Palm {\n  links: [${2:robot.link}]\n}",
    "Thumb": "Thumb {\n  root: ${2:robot.root_link}\n  tip: ${3:robot.tip_link}\n}",
    "Finger": "Finger {\n  root: ${2:robot.root_link}\n  tip: ${3:robot.tip_link}\n}",
    "SubConfiguration": "SubConfiguration {\n  semantics: ${2:taxonomy.category.grasp}\n"
                        "  task_frame: {${3:grasp}}\n  pose: ${4:grasp_pose}\n\n  VirtualFingerMap {\n"
                        "    ${5:VF1}: [${6:palm}]\n  }\n\n  Values {\n"
                        "    ${7:robot.joint}: JointValue { open: ${8:0 rad} close: ${9:1 rad} }\n  }\n}",
    "JointValue": "JointValue { open: ${2:0 rad} close: ${3:1 rad} }",
    "PlanarPoseSampler": "PlanarPoseSampler {\n  position_sampler: PlanarPositionSampler {\n"
                         "    plane: Plane(PositionVector(${2:0 m}, ${3:1 m}, ${4:0 m}), "
                         "PositionVector(${5:0 m}, ${6:0 m}, ${7:1 m}))\n"
                         "    v: RandomValueSampler(${8:-1 cm}, ${9:1 cm})\n"
                         "    w: RandomValueSampler(${10:-1 cm}, ${11:1 cm})\n  }\n"
                         "  roll: RandomValueSampler(${12:-10 deg}, ${13:10 deg})\n}",
    "SpherePoseSampler": "SpherePoseSampler {\n  position_sampler: SpherePositionSampler {\n"
                         "    radius: ${2:20 cm}\n"
                         "    azimuth: IterativeValueSampler(${3:-180 deg}, ${4:180 deg}, ${5:8})\n"
                         "    elevation: RandomValueSampler(${6:45 deg}, ${7:90 deg})\n  }\n}",
    "CylinderPoseSampler": "CylinderPoseSampler {\n  position_sampler: CylinderPositionSampler {\n"
                           "    radius: ${2:15 cm}\n"
                           "    angle: IterativeValueSampler(${3:0 deg}, ${4:360 deg}, ${5:12})\n"
                           "    height: RandomValueSampler(${6:-2 cm}, ${7:2 cm})\n  }\n}",
    "GraspPrototype": "GraspPrototype {\n  object: ${2:object}\n  task: ${3:task}\n\n  GraspTemplates {\n"
                      "    ${4:template}: GraspTemplate {\n      Strategies {\n        GraspStrategy {\n"
                      "          role: Main\n          task: ${3:task}.${5:primitive_task}\n"
                      "          configuration: ${6:taxonomy.category.grasp}\n        }\n      }\n\n"
                      "      Approach {\n        sampler: ${7:sampler}\n        frame: {${8:frame}}\n"
                      "      }\n    }\n  }\n}",
    "GraspTemplate": "GraspTemplate {\n  Strategies {\n    GraspStrategy {\n      role: Main\n"
                     "      task: ${2:task.primitive_task}\n      configuration: ${3:taxonomy.category.grasp}\n"
                     "    }\n  }\n\n  Approach {\n    sampler: ${4:sampler}\n    frame: {${5:frame}}\n  }\n}",
    "GraspSpecification": "GraspSpecification {\n  manipulator: ${2:hand}\n  prototype: ${3:prototype}\n}",
    # values and blocks (placeholders from $1)
    "GraspStrategy": "GraspStrategy {\n  role: ${1|Main,Auxiliary|}\n  task: ${2:task.primitive_task}\n"
                     "  configuration: ${3:taxonomy.category.grasp}\n}",
    "Approach": "Approach {\n  sampler: ${1:sampler}\n  frame: {${2:frame}}\n}",
    "Example": "Example {\n  author: \"${1:author}\"\n  description: \"${2:grasp name}\"\n  image: \"${3:url}\"\n}",
    "Evaluation": "Evaluation {\n  ${1|ForceClosure,EpsilonQuality,VolumeQuality,TaskWrenchSpace|}\n}",
    "RegionUsage": "RegionUsage {\n  ${1:Region}: ${2|Required,Hint,Forbidden|}\n}",
    "PlanarPositionSampler": "PlanarPositionSampler {\n  plane: Plane(PositionVector(${1:0 m}, ${2:1 m}, ${3:0 m}), "
                             "PositionVector(${4:0 m}, ${5:0 m}, ${6:1 m}))\n"
                             "  v: RandomValueSampler(${7:-1 cm}, ${8:1 cm})\n"
                             "  w: RandomValueSampler(${9:-1 cm}, ${10:1 cm})\n}",
    "SpherePositionSampler": "SpherePositionSampler {\n  radius: ${1:20 cm}\n"
                             "  azimuth: IterativeValueSampler(${2:-180 deg}, ${3:180 deg}, ${4:8})\n"
                             "  elevation: RandomValueSampler(${5:45 deg}, ${6:90 deg})\n}",
    "CylinderPositionSampler": "CylinderPositionSampler {\n  radius: ${1:15 cm}\n"
                               "  angle: IterativeValueSampler(${2:0 deg}, ${3:360 deg}, ${4:12})\n"
                               "  height: RandomValueSampler(${5:-2 cm}, ${6:2 cm})\n}",
    "Plane": "Plane(PositionVector(${1:0 m}, ${2:1 m}, ${3:0 m}), PositionVector(${4:0 m}, ${5:0 m}, ${6:1 m}))",
    "PositionVector": "PositionVector(${1:0 m}, ${2:0 m}, ${3:0 m})",
    "ForceVector": "ForceVector(${1:0 N}, ${2:0 N}, ${3:0 N})",
    "TorqueVector": "TorqueVector(${1:0 N.m}, ${2:0 N.m}, ${3:0 N.m})",
    "AccelerationVector": "AccelerationVector(${1:0 m.s^-2}, ${2:0 m.s^-2}, ${3:-9.81 m.s^-2})",
    "RollPitchYawAngle": "RollPitchYawAngle(${1:0 rad}, ${2:0 rad}, ${3:0 rad})",
    "Quaternion": "Quaternion(${1:1}, ${2:0}, ${3:0}, ${4:0})",
    "Cone": "Cone(${1:2 cm}, ${2:5 cm})",
    "Cylinder": "Cylinder(${1:2 cm}, ${2:5 cm})",
    "Box": "Box(${1:1 cm}, ${2:1 cm}, ${3:1 cm})",
    "Sphere": "Sphere(${1:1 cm})",
    "EpsilonQuality": "EpsilonQuality { threshold: ${1:0.1} }",
    "VolumeQuality": "VolumeQuality { threshold: ${1:0.1} }",
    "TaskWrenchSpace": "TaskWrenchSpace { threshold: ${1:0.1} }",
}
for _kind in _MANIPULATOR_KINDS:
    _BODIES[_kind] = _manipulator(_kind)

# Name placeholders of declaration snippets.
_NAMES = {
    "Dimension": "force", "Unit": "N", "ScaledUnit": "inch", "Point": "origin",
    "OrientationFrame": "[orientation]", "Frame": "{frame}", "Body": "ObjectBody", "Pose": "frame_pose",
    "Force": "push", "Torque": "twist", "Wrench": "load", "Affordance": "spray_affordance",
    "RealRegion": "BodyRegion", "MarkerRegion": "HandleRegion", "VirtualLink": "ConeRegion",
    "Object": "my_object", "Material": "plastic", "Friction": "rubber_on_plastic", "MotionSpec": "move_up",
    "ManipulationTask": "my_task", "VirtualFinger": "VF1", "GraspTaxonomy": "my_taxonomy",
    "PlanarPoseSampler": "approach_sampler", "SpherePoseSampler": "approach_sampler",
    "CylinderPoseSampler": "approach_sampler", "GraspPrototype": "my_prototype",
    "GraspSpecification": "my_specification", "DirectManipulationTask": "carry", "ToolUseTask": "cut",
    "JointActivationTask": "press", "LinkActivationTask": "touch", "Category": "category", "Grasp": "grasp",
    "Palm": "palm", "Thumb": "thumb", "Finger": "finger", "SubConfiguration": "power_grasp",
    "JointValue": "robot.joint", "GraspTemplate": "approach_template",
}
for _kind in _MANIPULATOR_KINDS:
    _NAMES[_kind] = "hand"

_SNIPPET_VALUE = {"length": "0 m", "angle": "0 rad", "force": "0 N", "torque": "0 N.m",
                  "velocity": "0 m.s^-1", "angular_velocity": "0 rad.s^-1",
                  "acceleration": "0 m.s^-2", "mass": "0 kg", "time": "0 s"}


def declaration_snippet(type_name: str) -> str | None:
    """`${1:name}: Type {...}` for a declaration type (top level or nested), or None."""
    body = _BODIES.get(type_name)
    if body is None:
        return None
    name = _NAMES.get(type_name, "name")
    if name[:1] in "{[":
        head = f"{name[0]}${{1:{name[1:-1]}}}{name[-1]}"
    else:
        head = f"${{1:{name}}}"
    return f"{head}: {body}"


def plain_text(snippet: str) -> str:
    """A snippet with every placeholder replaced by its default (first choice) and the
    tab stops dropped: the text a client without snippet support would insert."""
    prev = None
    while prev != snippet:
        prev = snippet
        snippet = re.sub(r"\$\{\d+:((?:[^${}\\]|\\.)*)\}", lambda mt: mt.group(1), snippet)
        snippet = re.sub(r"\$\{\d+\|((?:[^,|\\]|\\.)*)[^}]*\|\}", lambda mt: mt.group(1), snippet)
    snippet = re.sub(r"\$\d+|\$\{\d+\}", "", snippet)
    return re.sub(r"\\([$}\\,|])", r"\1", snippet)


def _body_for(type_name: str, dims: Iterable[str] = ()) -> str:
    """A value's snippet; value samplers get bounds in the expected dimension."""
    if type_name in ("RandomValueSampler", "IterativeValueSampler"):
        zero = next((_SNIPPET_VALUE[d] for d in dims if d in _SNIPPET_VALUE), "0 m")
        value, unit = zero.split(" ", 1)
        low, high = f"-1 {unit}", f"1 {unit}"
        steps = ", ${3:10}" if type_name == "IterativeValueSampler" else ""
        return f"{type_name}(${{1:{low}}}, ${{2:{high}}}{steps})"
    body = _BODIES.get(type_name)
    if body is None:
        return f"{type_name} {{\n  $0\n}}"
    return body


# ---- per-analysis cache ----------------------------------------------------------------
_NOWHERE = Span("", 0, 0, 0, 0, 0, 0)
ROBOT, LINK, JOINT, UNIT = frozenset({"robot"}), frozenset({"link"}), frozenset({"joint"}), frozenset({"unit"})


def resolve_text(analysis: Analysis, text: str, kinds: frozenset[str], namespace: str = "",
                 scope: str | None = None, fscope: FileScope = FileScope((), ())) -> Symbol | None:
    """What `text` written at a position accepting `kinds` resolves to (the binder's
    lookup order, binder.candidates)."""
    use = RefUse(m.Ref(span=_NOWHERE, text=text, expect=kinds), namespace, scope)
    by_qname = analysis.index.by_qname
    for qname in candidates(use, fscope):
        for sym in by_qname.get(qname, ()):
            if sym.kind in kinds:
                return sym
    return None


class _Cache:
    def __init__(self, analysis: Analysis) -> None:
        self.analysis = analysis
        self._by_kinds: dict[frozenset, list[Symbol]] = {}
        self._forms: dict[tuple, tuple[str, ...]] = {}
        self._visible_units: dict[tuple, dict] = {}
        self._unit_choices: dict[tuple, list] = {}
        self._evaluator: UnitEvaluator | None = None
        self._maps: dict[str, dict] | None = None

    def symbols(self, kinds: frozenset[str]) -> list[Symbol]:
        out = self._by_kinds.get(kinds)
        if out is None:
            out = sorted(self.analysis.index.of_kinds(kinds), key=lambda s: s.qname)
            self._by_kinds[kinds] = out
        return out

    def forms(self, sym: Symbol, kinds: frozenset[str], namespace: str, scope: str | None,
              fscope: FileScope) -> tuple[str, ...]:
        """Every way of writing `sym` here that resolves to it, shortest first."""
        key = (id(sym), kinds, namespace, scope, fscope)
        out = self._forms.get(key)
        if out is None:
            parts = sym.qname.split(".")
            bare_only = sym.kind in ("frame", "orientation_frame")   # {a.b} is not a name
            found = []
            for i in range(len(parts) - 1, -1, -1):
                text = ".".join(parts[i:])
                if resolve_text(self.analysis, text, kinds, namespace, scope, fscope) is sym:
                    found.append(text)
                if bare_only:
                    break
            out = self._forms[key] = tuple(found)
        return out

    @property
    def evaluator(self) -> UnitEvaluator:
        if self._evaluator is None:
            self._evaluator = unit_evaluator(self.analysis)
        return self._evaluator

    def unit_info(self, decl: m.Decl) -> tuple[float, tuple[int, ...]] | None:
        """(SI factor, dimension vector) of a unit declaration."""
        return self.evaluator.unit(decl)

    def visible_units(self, namespace: str, fscope: FileScope) -> dict:
        """symbol -> (Symbol, SI factor, dimension, detail) of the units writable in a
        quantity here (units are never nested in a declaration, so the enclosing
        declaration does not matter)."""
        key = (namespace, fscope)
        out = self._visible_units.get(key)
        if out is None:
            out = {}
            for sym in self.symbols(UNIT):
                name = sym.element.name
                if name in out or resolve_text(self.analysis, name, UNIT, namespace, None, fscope) is not sym:
                    continue
                info = self.unit_info(sym.element)
                if info is not None:
                    factor, dim = info
                    scale = "" if abs(factor - 1.0) < 1e-12 else f", 1 {name} = {si_text(u.si_quantity(factor, dim))}"
                    detail = f"{getattr(sym.element, 'unit_name', None) or name} ({_class_name(dim)}{scale})"
                    out[name] = (sym, factor, dim, detail)
            self._visible_units[key] = out
        return out

    def unit_choices(self, namespace: str, fscope: FileScope, dims: tuple[str, ...],
                     factors: tuple[tuple[str, int], ...]) -> list[tuple]:
        key = (namespace, fscope, dims, factors)
        out = self._unit_choices.get(key)
        if out is None:
            out = self._unit_choices[key] = _rank_units(self.visible_units(namespace, fscope), dims, factors)
        return out

    def maps(self) -> dict[str, dict]:
        """region qname -> robots of the objects listing it; task qname -> robots and
        region qnames of the objects of its prototypes."""
        if self._maps is None:
            a = self.analysis
            region_robots: dict[str, set] = {}
            task_robots: dict[str, set] = {}
            task_regions: dict[str, set] = {}
            for obj in a.decls(m.ObjectDecl):
                robot = a.target(obj.kinematics)
                for r in obj.regions:
                    region = a.target(r)
                    if region is not None and isinstance(robot, m.UrdfRobot):
                        region_robots.setdefault(region.qname, set()).add(robot.name)
            for proto in a.decls(m.PrototypeDecl):
                task, obj = a.target(proto.task), a.target(proto.object)
                if task is None or not isinstance(obj, m.ObjectDecl):
                    continue
                robot = a.target(obj.kinematics)
                if isinstance(robot, m.UrdfRobot):
                    task_robots.setdefault(task.qname, set()).add(robot.name)
                regions = {a.target(r).qname for r in obj.regions if a.target(r) is not None}
                task_regions.setdefault(task.qname, set()).update(regions)
            self._maps = {"region_robots": region_robots, "task_robots": task_robots,
                          "task_regions": task_regions}
        return self._maps


_CACHES: "weakref.WeakKeyDictionary[Analysis, _Cache]" = weakref.WeakKeyDictionary()


def _cache(analysis: Analysis) -> _Cache:
    c = _CACHES.get(analysis)
    if c is None:
        c = _CACHES[analysis] = _Cache(analysis)
    return c


def written_form(analysis: Analysis, sym: Symbol, kinds: frozenset[str], path: str,
                 namespace: str = "", scope: str | None = None, fscope: FileScope | None = None) -> str | None:
    """The shortest way to write `sym` at a position accepting `kinds` in file `path`,
    package `namespace`, inside top-level declaration `scope`; None if it cannot be."""
    if fscope is None:
        fs = analysis.files.get(path)
        fscope = file_scope(fs) if fs is not None else FileScope((), ())
    forms = _cache(analysis).forms(sym, kinds, namespace, scope, fscope)
    return forms[0] if forms else None


# ---- the cursor's context ---------------------------------------------------------------
_PREFIX = re.compile(rf"(?:{_ID}\.)*(?:{_ID})?\Z")
_DECL_LINE = re.compile(rf"(?:(import|package)\b|(?:\{{[ \t]*\w+[ \t]*\}}|\[[ \t]*\w+[ \t]*\]|{_ID})"
                        rf"[ \t]*[:=][ \t]*({_ID})?)")
_TOP = frozenset(TOP_LEVEL_TYPES)
_NEXT_TOP = re.compile(rf"\n(?=(?:import|package)\b|(?:\{{[ \t]*\w+[ \t]*\}}|\[[ \t]*\w+[ \t]*\]|{_ID})"
                       rf"[ \t]*[:=][ \t]*(?:{'|'.join(TOP_LEVEL_TYPES)})\b)")
_IMPORT = re.compile(rf"^[ \t]*import[ \t]+({_ID}(?:\.{_ID})*(?:\.\*)?)", re.M)


def _decl_start(text: str, pos: int) -> int:
    """Start of the line that opens the top-level declaration (or package) before `pos`:
    the nearest line at column 0 that starts `import`, `package` or `name: TopType`."""
    i = text.rfind("\n", 0, pos) + 1
    while True:
        if i < len(text) and not text[i].isspace():
            mt = _DECL_LINE.match(text, i)
            if mt and (mt.group(1) or mt.group(2) in _TOP):
                return i
        if i == 0:
            return 0
        i = text.rfind("\n", 0, i - 1) + 1


def _file_scope(text: str) -> FileScope:
    targets = _IMPORT.findall(text)
    return FileScope(tuple(t for t in targets if not t.endswith(".*")),
                     tuple(t[:-2] for t in targets if t.endswith(".*")))


def _unterminated(t: _Tok) -> bool:
    if t.kind == "str":
        return len(t.text) < 2 or not t.text.endswith('"') or t.text.endswith('\\"')
    if t.kind == "com":
        return t.text.startswith("//") or not t.text.endswith("*/")
    return False


@dataclass
class _Ctx:
    analysis: Analysis
    cache: _Cache
    tables: _Tables
    text: str
    offset: int
    sc: _Scanner
    namespace: str
    scope: str | None
    fscope: FileScope
    qualifier: str          # "spray_bottle." when that much of a name is typed
    replace_from: int
    bracket: str            # "{" or "[" when a frame or orientation frame name is begun
    closing: bool           # the matching "}" or "]" follows the cursor already

    def outer(self) -> _Frame | None:
        return next((f for f in self.sc.stack if not f.package), None)

    def entries(self, frame: _Frame, want: str | None = None) -> dict[str, str | None]:
        """Members given at the top of the block opened by `frame` -> their first value
        word (None for a list or block value); scans the whole block, not only up to
        the cursor (or up to member `want` with its value)."""
        end = _NEXT_TOP.search(self.text, self.offset)
        end = end.start() if end else len(self.text)
        out: dict[str, str | None] = {}
        depth, pending, prev = 0, None, None
        for t in _tokens(self.text, frame.start, end):
            if t.kind == "com":
                continue
            if t.kind in ("{", "(", "["):
                depth += 1
                pending = None
            elif t.kind in ("}", ")", "]"):
                depth -= 1
                if depth <= 0:
                    break
            elif depth == 1 and t.kind == ":" and prev is not None and prev.kind in _NAMEISH \
                    and not prev.start <= self.offset <= prev.end:
                pending = prev.text
                out.setdefault(pending, None)
            elif depth == 1 and pending is not None:
                if t.kind in _NAMEISH and out.get(pending) is None:
                    out[pending] = t.text
                    if pending == want:
                        break
                pending = None
            prev = t
        return out

    def member_value(self, member: str, kinds: frozenset[str], kind: str) -> Symbol | None:
        """The symbol named by `member:` of the enclosing top-level declaration (current
        text first, then the analysis's version of that declaration)."""
        outer = self.outer()
        if outer is None or outer.kind != "{":
            return None
        text = self.entries(outer, member).get(member)
        if text is None and self.scope:
            decl = self.analysis.lookup(self.scope, kind)
            ref = getattr(decl, {"kinematics": "kinematics", "task": "task",
                                 "grasp_taxonomy": "taxonomy"}.get(member, member), None)
            text = ref.text if isinstance(ref, m.Ref) else None
        if text is None:
            return None
        return resolve_text(self.analysis, text, kinds, self.namespace, self.scope, self.fscope)


def _context(analysis: Analysis, text: str, offset: int) -> tuple[_Ctx, list[_Tok]] | None:
    tables = _tables()
    mt = _PREFIX.search(text, max(0, offset - 256), offset)
    dotted = mt.group() if mt else ""
    dstart = offset - len(dotted)
    word = dotted.rsplit(".", 1)[-1]
    start = _decl_start(text, dstart)
    sc = _Scanner(tables.norm, tables.modes)
    last = None
    for t in _tokens(text, start, dstart):
        sc.feed(t)
        last = t
    if last is not None and last.end == dstart and _unterminated(last):
        return None      # inside a string or a comment
    h = sc.hist
    bracket, replace_from = "", dstart
    if h and h[-1].kind in ("{", "[") and h[-1].end == dstart and "." not in dotted:
        before = h[-2].kind if len(h) >= 2 else None
        opener = h[-1].kind
        if before in ("(", ",", "|", "[") or (opener == "{" and before == ":"):
            bracket, replace_from = opener, dstart - 1
            h.pop()
            if sc.stack and sc.stack[-1].kind == opener:
                sc.stack.pop()
    closing = bool(bracket) and text[offset:offset + 1] == {"{": "}", "[": "]"}[bracket]
    namespace = ".".join(f.name for f in sc.stack if f.package and f.name)
    outer = next((f for f in sc.stack if not f.package), None)
    scope = None
    if outer is not None and outer.name:
        name = clean_name(outer.name)
        scope = f"{namespace}.{name}" if namespace else name
    ctx = _Ctx(analysis, _cache(analysis), tables, text, offset, sc, namespace, scope, _file_scope(text),
               dotted[:len(dotted) - len(word)], replace_from, bracket, closing)
    return ctx, h


def complete(analysis: Analysis, path: str, text: str, offset: int) -> list[Item]:
    """Completions at code-point `offset` of `text`, the current (possibly broken)
    content of file `path`; `analysis` may be older than `text`."""
    offset = max(0, min(offset, len(text)))
    found = _context(analysis, text, offset)
    if found is None:
        return []
    ctx, h = found
    if h and h[-1].kind == "^" and not ctx.bracket:
        return []          # an exponent goes here
    word_start = offset - len(ctx.text[ctx.replace_from:offset].rsplit(".", 1)[-1])
    if not ctx.bracket:
        unit = _unit_context(h, ctx.qualifier, text, ctx.replace_from)
        if unit is not None:
            number, factors = unit
            role, key = ctx.sc.where(h[:number])
            return _unit_items(ctx, key if role == "value" else None, factors, word_start)
    role, key = ctx.sc.where()
    if role == "value":
        return _value_items(ctx, key)
    if ctx.bracket:
        return []
    if role == "key":
        return _key_items(ctx, key[0])
    line_start = text.rfind("\n", 0, ctx.replace_from) + 1
    at_line_start = not text[line_start:ctx.replace_from].strip()
    if role == "decl_type":
        return _decl_type_items(ctx, key)
    if role == "import":
        return _import_items(ctx)
    if role == "top" and at_line_start and not ctx.qualifier:
        return _top_items(ctx)
    return []


# ---- units ---------------------------------------------------------------------------
def _unit_context(h: list[_Tok], qualifier: str, text: str, dstart: int):
    """(index of the quantity's number in h, [(symbol, power)] written before the one
    being typed) when the cursor is on a unit factor, else None."""
    factors = [(s, 1) for s in qualifier.split(".") if s]
    i = len(h) - 1
    if i < 0:
        return None
    t = h[i]
    if t.kind == "num":
        if i > 0 and h[i - 1].kind == "^":
            return None
        if "\n" in text[t.end:dstart] or (t.text.endswith(".") and t.end == dstart):
            return None
        return i, factors
    if t.kind != ".":
        return None
    chain: list[tuple[str, int]] = []
    j = i - 1
    while j >= 0:
        power = 1
        if h[j].kind == "num" and j >= 1 and h[j - 1].kind == "^":
            try:
                power = int(h[j].text)
            except ValueError:
                return None
            j -= 2
        if j < 0 or h[j].kind != "name":
            return None
        parts = h[j].text.split(".")
        chain[:0] = [(p, 1) for p in parts[:-1]] + [(parts[-1], power)]
        j -= 1
        if j >= 0 and h[j].kind == ".":
            j -= 1
            continue
        if j >= 0 and h[j].kind == "num" and not (j >= 1 and h[j - 1].kind == "^"):
            return j, chain + factors
        return None
    return None


def _expected_dims(ctx: _Ctx, key: Key | None) -> tuple[str, ...] | None:
    """Dimension classes expected at a quantity position; () where a plain number goes,
    None when unknown."""
    if key is None:
        return None
    t = ctx.tables
    for k in _general(key):
        if k in t.dims:
            dims = tuple(t.dims[k])
            if key[0] == "JointValue":
                dims = _joint_dims(ctx) or dims
            return dims
        if k in t.plain:
            return ()
    return None


def _joint_dims(ctx: _Ctx) -> tuple[str, ...] | None:
    block = ctx.sc.block()
    if block is None or not block.name:
        return None
    sym = resolve_text(ctx.analysis, block.name, JOINT, ctx.namespace, ctx.scope, ctx.fscope)
    joint = sym.element if sym is not None else None
    if isinstance(joint, m.UrdfJoint):
        if joint.joint_type in ("revolute", "continuous"):
            return ("angle",)
        if joint.joint_type == "prismatic":
            return ("length",)
    return None


_BASE_SYMBOLS = ("m", "kg", "s", "A", "K", "mol", "cd", "rad", "sr")
_COMMON_SCALED = ("cm", "mm", "deg")


def _si_expression(d: tuple[int, ...]) -> str:
    if d == u.DIMENSION_CLASSES["torque"]:
        return "N.m"
    pos = [s + (f"^{p}" if p != 1 else "") for s, p in zip(_BASE_SYMBOLS, d) if p > 0]
    neg = [f"{s}^{p}" for s, p in zip(_BASE_SYMBOLS, d) if p < 0]
    return ".".join(pos + neg)


def _class_name(d: tuple[int, ...]) -> str:
    return next((n for n, v in u.DIMENSION_CLASSES.items() if v == d), None) or u.describe(d)


def _unit_items(ctx: _Ctx, key: Key | None, factors: list[tuple[str, int]], word_start: int) -> list[Item]:
    dims = _expected_dims(ctx, key)
    if dims == ():
        return []          # a plain number goes here (threshold, steps, Quaternion, ...)
    ranked = ctx.cache.unit_choices(ctx.namespace, ctx.fscope, dims or (), tuple(factors))
    return [Item(label, UNIT_KIND, detail, label, False, sort, doc, word_start)
            for label, detail, sort, doc in ranked]


def _rank_units(visible: dict, dims: tuple[str, ...], factors: tuple[tuple[str, int], ...]) -> list[tuple]:
    """(label, detail, sort text, documentation) of the unit completions, best first:
    units (or `unit^-1`) of exactly the dimension still missing, SI compounds for it,
    then units sharing a base dimension with it, then the rest."""
    sofar, known = u.DIMENSIONLESS, True
    for symbol, power in factors:
        info = visible.get(symbol)
        if info is None:
            known = False
            break
        sofar = u.add(sofar, info[2], power)
    targets = [u.add(u.DIMENSION_CLASSES[c], sofar, -1) for c in dims if c in u.DIMENSION_CLASSES] \
        if known else []
    zero = u.DIMENSIONLESS
    items: list[tuple[tuple, tuple]] = []

    def add(label: str, rank: int, sub: int, detail: str, doc: str | None = None) -> None:
        items.append(((rank, sub, label.lower(), label), (label, detail, f"{rank}{sub}{label}", doc)))

    for name, (sym, factor, dim, detail) in visible.items():
        sub = 1 if abs(factor - 1.0) < 1e-12 else 2
        if not targets:
            rank = 1
        elif dim in targets:
            rank = 0
        elif any(a and b for t in targets for a, b in zip(dim, t)):
            rank = 1
        else:
            rank = 2
        add(name, rank, sub, detail, sym.element.doc)
        if targets and dim != zero and tuple(-x for x in dim) in targets:
            add(f"{name}^-1", 0, sub, f"{detail}, to the power -1", sym.element.doc)
    if targets and not factors:
        for t in targets:
            expr = _si_expression(t)
            symbols = [f.split("^")[0] for f in expr.split(".")]
            if len(symbols) < 2 or not all(s in visible for s in symbols):
                continue
            add(expr, 0, 0, f"{_class_name(t)} in SI units")
            first_dim = visible[symbols[0]][2]
            for alt in _COMMON_SCALED:
                if alt in visible and visible[alt][2] == first_dim:
                    add(".".join([alt] + expr.split(".")[1:]), 0, 1, _class_name(t))
    items.sort(key=lambda x: x[0])
    seen, out = set(), []
    for _, item in items:
        if item[0] not in seen:
            seen.add(item[0])
            out.append(item)
    return out


# ---- references ----------------------------------------------------------------------
def _reference_items(ctx: _Ctx, kinds: frozenset[str], rank: int = 0) -> list[Item]:
    if ctx.bracket == "{":
        kinds = kinds & {"frame"}
    elif ctx.bracket == "[":
        kinds = kinds & {"orientation_frame"}
    if not kinds:
        return []
    syms = ctx.cache.symbols(kinds)
    preferred = _narrow(ctx, kinds, syms)
    if preferred is not None:
        syms = preferred
    else:
        rank += 1
    out = []
    for sym in syms:
        if sym.path == STDLIB_PATH and sym.kind not in ("unit", "dimension"):
            continue
        forms = ctx.cache.forms(sym, kinds, ctx.namespace, ctx.scope, ctx.fscope)
        if ctx.qualifier:
            forms = tuple(f for f in forms if f.startswith(ctx.qualifier))
        if not forms:
            continue
        label = forms[0]
        insert = label[:-1] if ctx.closing and label[-1:] in "}]" else label
        sym_rank = rank + _demote(sym)
        out.append(Item(label, REFERENCE, _detail(sym, label), insert, False, f"{sym_rank}{label}",
                        sym.element.doc, ctx.replace_from))
    return out


def _demote(sym: Symbol) -> int:
    """Fixed and mimic joints last: they take no value and no activation."""
    el = sym.element
    if isinstance(el, m.UrdfJoint) and (not el.movable or el.mimic):
        return 1
    return 0


def _detail(sym: Symbol, label: str) -> str:
    el = sym.element
    if isinstance(el, m.UrdfJoint):
        limits = ""
        if el.lower is not None and el.upper is not None:
            unit = "m" if el.joint_type == "prismatic" else "rad"
            limits = f" [{el.lower:g}, {el.upper:g}] {unit}"
        mimic = f", mimics {el.mimic}" if el.mimic else ""
        return f"{el.joint_type} joint of {el.robot}{limits}{mimic}"
    if isinstance(el, m.UrdfLink):
        return f"link of {el.robot}"
    what = kind_label(sym.kind)
    return what if label == sym.qname else f"{what} {sym.qname}"


def _narrow(ctx: _Ctx, kinds: frozenset[str], syms: list[Symbol]) -> list[Symbol] | None:
    """The symbols the context singles out (the object's robot's links, the prototype's
    primitive tasks, ...); None when the context says nothing more."""
    outer = ctx.outer()
    label = outer.label if outer is not None else None
    if kinds & (LINK | JOINT):
        robots = _robots(ctx, label)
        if robots:
            return [s for s in syms if getattr(s.element, "robot", None) in robots]
        return None
    if kinds == frozenset({"region"}) and label == "ManipulationTask" and ctx.scope:
        regions = ctx.cache.maps()["task_regions"].get(ctx.scope)
        return [s for s in syms if s.qname in regions] if regions else None
    if kinds == frozenset({"primitive_task"}) and label == "GraspPrototype":
        task = ctx.member_value("task", frozenset({"task"}), "prototype")
        if task is not None and isinstance(task.element, m.ManipulationTaskDecl):
            qnames = {t.qname for t in task.element.tasks}
            return [s for s in syms if s.qname in qnames]
        return None
    if kinds == frozenset({"grasp"}) and label == "Manipulator":
        tax = ctx.member_value("grasp_taxonomy", frozenset({"taxonomy"}), "manipulator")
        if tax is not None:
            return [s for s in syms if s.qname.startswith(tax.qname + ".")]
        return None
    if kinds == frozenset({"hand_part"}) and label == "Manipulator" and ctx.scope:
        return [s for s in syms if s.qname.startswith(ctx.scope + ".")]
    return None


def _robots(ctx: _Ctx, label: str | None) -> set[str] | None:
    if label in ("Object", "Manipulator"):
        sym = ctx.member_value("kinematics", ROBOT, "object" if label == "Object" else "manipulator")
        return {sym.element.name} if sym is not None else None
    if label in ("RealRegion", "MarkerRegion", "VirtualLink") and ctx.scope:
        return ctx.cache.maps()["region_robots"].get(ctx.scope)
    if label == "ManipulationTask" and ctx.scope:
        return ctx.cache.maps()["task_robots"].get(ctx.scope)
    return None


# ---- the other positions ---------------------------------------------------------------
def _snippet_item(label: str, snippet: str, kind: str, detail: str, rank: int, ctx: _Ctx) -> Item:
    return Item(label, kind, detail, snippet, "$" in snippet, f"{rank}{label}", None, ctx.replace_from)


def _value_items(ctx: _Ctx, key: Key) -> list[Item]:
    t = ctx.tables
    out: list[Item] = []
    kinds = t.lookup(t.value_refs, key)
    if kinds:
        out += _reference_items(ctx, kinds)
    if ctx.bracket or ctx.qualifier:
        return out
    for name in t.enums.get(key, ()):
        out.append(Item(name, ENUM_MEMBER, "", name, False, f"0{name}", None, ctx.replace_from))
    block, member, _, _, _, mode = key
    for name in t.types.get(key, ()):
        dims = _expected_dims(ctx, (block, member, name, 0, False, mode))   # of its arguments
        out.append(_snippet_item(name, _body_for(name, dims or ()), TYPE, f"{name} value", 0, ctx))
    return out


def _key_items(ctx: _Ctx, label: str | None) -> list[Item]:
    t = ctx.tables
    out: list[Item] = []
    kinds = t.key_refs.get(label)
    if kinds:
        out += _reference_items(ctx, kinds)
    if ctx.qualifier:
        return out
    block = ctx.sc.block()
    present = ctx.entries(block) if block is not None else {}
    for name in t.members.get(label, ()):
        if name not in present:
            out.append(Item(name, MEMBER, f"member of {label}", f"{name}: ", False, f"1{name}", None,
                            ctx.replace_from))
    bare = t.bare.get(label, {})
    for name in bare:
        out.append(Item(name, KEYWORD, "", name, False, f"1{name}", None, ctx.replace_from))
    for name in t.blocks.get(label, ()):
        if name not in bare:
            out.append(_snippet_item(name, _body_for(name), KEYWORD, f"{name} block", 1, ctx))
    for name in t.types.get((label, "*", None, None, False, None), ()):
        snippet = declaration_snippet(name)
        if snippet is not None:
            out.append(_snippet_item(name, snippet, SNIPPET, f"{name} declaration", 2, ctx))
    return out


def _decl_type_items(ctx: _Ctx, name_tok: _Tok) -> list[Item]:
    if name_tok.kind == "frame":
        types = ["Frame"]
    elif name_tok.kind == "orient":
        types = ["OrientationFrame"]
    else:
        types = [x for x in TOP_LEVEL_TYPES if x not in ("Frame", "OrientationFrame")]
    return [_snippet_item(x, _BODIES[x], TYPE, f"{x} declaration", 0, ctx) for x in types]


def _top_items(ctx: _Ctx) -> list[Item]:
    out = [_snippet_item(x, declaration_snippet(x), SNIPPET, f"{x} declaration", 1, ctx)
           for x in TOP_LEVEL_TYPES]
    out.append(_snippet_item("import", "import ${1:package}.*", KEYWORD, "import a package", 0, ctx))
    out.append(_snippet_item("import \"...urdf\"", "import \"${1:robot.urdf}\"", KEYWORD,
                             "import a URDF robot", 0, ctx))
    out.append(_snippet_item("package", "package ${1:name} {\n  $0\n}", KEYWORD, "a package", 0, ctx))
    return out


def _import_items(ctx: _Ctx) -> list[Item]:
    out = []
    for ns in sorted(ctx.analysis.index.namespaces):
        if ns == STDLIB_NAMESPACE or ns.startswith(STDLIB_NAMESPACE + "."):
            continue
        label = f"{ns}.*"
        out.append(Item(label, MODULE, "every name of the package", label, False, f"0{label}", None,
                        ctx.replace_from))
    return out
