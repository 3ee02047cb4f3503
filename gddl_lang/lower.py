"""Lowering: textX objects of one parsed text into the frozen semantic model.

textX objects are duck-typed here (class name, attributes, `_tx_position`), so this module
does not import textX. Missing and repeated members become diagnostics; every reference
and quantity met is also recorded, with the scope it was written in, for the binder.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from . import literals
from . import model as m
from .diagnostics import Diagnostic
from .span import LineIndex, Span

K = frozenset
ROBOT, LINK, JOINT = K({"robot"}), K({"link"}), K({"joint"})
FRAME, ORIENT, POINT, BODY, POSE = (K({"frame"}), K({"orientation_frame"}), K({"point"}),
                                    K({"body"}), K({"pose"}))
AFFORDANCE, REGION, OBJECT, MATERIAL = (K({"affordance"}), K({"region"}), K({"object"}),
                                        K({"material"}))
MOTION, WRENCH, TASK, PRIMITIVE = K({"motion"}), K({"wrench"}), K({"task"}), K({"primitive_task"})
VFINGER, TAXONOMY, GRASP, MANIPULATOR = (K({"virtual_finger"}), K({"taxonomy"}), K({"grasp"}),
                                         K({"manipulator"}))
HAND_PART, SAMPLER, PROTOTYPE, DIMENSION, UNIT = (K({"hand_part"}), K({"sampler"}),
                                                  K({"prototype"}), K({"dimension"}), K({"unit"}))

VECTOR_DIMENSIONS = {"PositionVector": ("length",), "ForceVector": ("force",),
                     "TorqueVector": ("torque",), "AccelerationVector": ("acceleration",),
                     "RollPitchYawAngle": ("angle",)}
LINEAR_AXES = ("xt", "yt", "zt")


@dataclass(frozen=True)
class RefUse:
    """A reference with where it was written: the package namespace ('' = default) and
    the qualified name of the enclosing top-level declaration (for local names)."""

    ref: m.Ref
    namespace: str
    scope: str | None


@dataclass
class Lowered:
    """What lowering one parsed text yields (mutable while it is built)."""

    imports: list[m.Import] = field(default_factory=list)
    decls: list[tuple[str, m.Decl]] = field(default_factory=list)   # (namespace, decl)
    refs: list[RefUse] = field(default_factory=list)
    quantities: list[m.Quantity] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)     # names of declarations lost to syntax errors


def clean_name(raw: str) -> str:
    """`{ a }` -> `{a}`; other names unchanged."""
    if raw[:1] in "{[":
        return raw[0] + raw[1:-1].strip() + raw[-1]
    return raw


class Lowerer:
    def __init__(self, path: str, index: LineIndex, base: int, out: Lowered) -> None:
        self.path, self.index, self.base, self.out = path, index, base, out
        self.namespace = ""
        self.scope: str | None = None

    # ---- positions and diagnostics -------------------------------------------------
    def span(self, obj) -> Span:
        start = self.base + obj._tx_position
        return self.index.span(self.path, start, self.base + obj._tx_position_end)

    def name_span(self, obj, raw: str) -> Span:
        start = self.base + obj._tx_position
        return self.index.span(self.path, start, start + len(raw))

    def error(self, code: str, message: str, span: Span) -> None:
        self.out.diagnostics.append(Diagnostic(code, message, span))

    def number(self, text: str, span: Span) -> float:
        """A NUM literal's value; an infinite or underflowing one is an invalid-value."""
        value, problem = literals.number(text)
        if problem:
            self.error("invalid-value", problem, span)
        return value

    def one(self, obj, attr: str, owner: str, span: Span, required: bool = False):
        """The single value of member `attr`: reports repeats and (if required) absence."""
        value = getattr(obj, attr, None)
        if isinstance(value, list):
            if len(value) > 1:
                where = self.span(value[1]) if hasattr(value[1], "_tx_position") else span
                self.error("duplicate-field", f"{owner} gives '{_member(attr)}' more than once", where)
            value = value[0] if value else None
        if value == "":
            value = None
        if value is None and required:
            self.error("missing-field", f"{owner} has no '{_member(attr)}'", span)
        return value

    def many(self, obj, attr: str) -> list:
        value = getattr(obj, attr, None)
        return value if isinstance(value, list) else ([] if value in (None, "") else [value])

    # ---- leaves ----------------------------------------------------------------------
    def ref(self, obj, expect: frozenset[str]) -> m.Ref | None:
        if obj is None:
            return None
        ref = m.Ref(span=self.span(obj), text=clean_name(obj.name), expect=expect)
        self.out.refs.append(RefUse(ref, self.namespace, self.scope))
        return ref

    def refs(self, objs, expect: frozenset[str]) -> tuple[m.Ref, ...]:
        return tuple(self.ref(o, expect) for o in objs)

    def quantity(self, obj, expect: tuple[str, ...] = ()) -> m.Quantity | None:
        if obj is None:
            return None
        factors = tuple(
            m.UnitFactor(span=self.span(f), power=int(f.power) if f.power not in (None, "") else 1,
                         symbol=self._unit_ref(f))
            for f in obj.factors)
        q = m.Quantity(span=self.span(obj), value=self.number(obj.value, self.span(obj)), factors=factors,
                       expect=expect)
        self.out.quantities.append(q)
        return q

    def _unit_ref(self, factor) -> m.Ref:
        start = self.base + factor._tx_position
        span = self.index.span(self.path, start, start + len(factor.symbol))
        ref = m.Ref(span=span, text=factor.symbol, expect=UNIT)
        self.out.refs.append(RefUse(ref, self.namespace, self.scope))
        return ref

    def vector(self, obj, count: tuple[int, ...] = (3,), expect: tuple[str, ...] | None = None):
        if obj is None:
            return None
        kind = type(obj).__name__
        dims = expect or VECTOR_DIMENSIONS.get(kind, ())
        values = tuple(self.quantity(q, dims) for q in obj.values)
        if len(values) not in count:
            want = " or ".join(str(c) for c in count)
            self.error("invalid-value", f"{kind} takes {want} components, not {len(values)}",
                       self.span(obj))
        return m.Vector(span=self.span(obj), kind=kind, values=values)

    def attached(self, obj) -> m.Attached:
        return m.Attached(span=self.span(obj), frame=self.ref(obj.frame, FRAME),
                          body=self.ref(obj.body, BODY))

    def shape(self, obj) -> m.Shape | None:
        if obj is None:
            return None
        kind = type(obj).__name__
        names = {"Cone": ("radius", "length"), "Cylinder": ("radius", "length"),
                 "Box": ("x", "y", "z"), "Sphere": ("radius",)}[kind]
        dims = tuple(self.quantity(getattr(obj, n), ("length",)) for n in names)
        return m.Shape(span=self.span(obj), kind=kind, dims=dims)

    # ---- top level -------------------------------------------------------------------
    def model(self, tx_model) -> None:
        # textX returns '' rather than a model for a text with nothing but comments.
        for item in getattr(tx_model, "items", ()):
            self.top_item(item)

    def file_import(self, item, span: Span) -> m.Import:
        """`import "file" as name with { arg: "value" }`; a repeated argument is reported."""
        alias = getattr(item, "alias", None)
        args: list[tuple[str, str]] = []
        for arg in getattr(getattr(item, "args", None), "items", None) or ():
            text = arg.text if arg.text else str(arg.number)
            if any(name == arg.name for name, _ in args):
                self.error("duplicate-field", f"xacro argument '{arg.name}' is given twice", self.span(arg))
                continue
            args.append((arg.name, text))
        return m.Import(span=span, path=item.path, alias=alias.name if alias is not None else None,
                        alias_span=self.name_span(alias, alias.name) if alias is not None else None,
                        args=tuple(args))

    def top_item(self, item) -> None:
        cls = type(item).__name__
        if cls == "Import":
            span = self.span(item)
            if item.target is None:          # `import "…"`: the empty `import ""` too
                problem = _import_path_problem(item.path)
                if problem:
                    self.error("import-not-found", problem, span)
                else:
                    self.out.imports.append(self.file_import(item, span))
            else:
                self.out.imports.append(m.Import(span=span, target=item.target.name,
                                                 target_span=self.span(item.target)))
        elif cls == "Package":
            outer = self.namespace
            name = item.qname.name
            self.namespace = f"{outer}.{name}" if outer else name
            for sub in item.items:
                self.top_item(sub)
            self.namespace = outer
        else:
            self.decl(item)

    def decl(self, item) -> None:
        name = clean_name(item.name)
        qname = f"{self.namespace}.{name}" if self.namespace else name
        self.scope = qname
        body = item.body
        cls = type(body).__name__
        common = dict(name=name, qname=qname, span=self.span(item),
                      name_span=self.name_span(item, item.name))
        builder = getattr(self, "b_" + cls.removesuffix("Body"))
        decl = builder(body, common, f"{_article(cls)} '{name}'")
        self.out.decls.append((self.namespace, decl))
        self.scope = None

    def nested(self, item, parent_qname: str) -> dict:
        name = item.name
        return dict(name=name, qname=f"{parent_qname}.{name}", span=self.span(item),
                    name_span=self.name_span(item, name))

    # ---- units -----------------------------------------------------------------------
    def b_Dimension(self, b, c, owner):
        seen: dict[str, int] = {}
        for e in b.exponents:
            if e.base in seen:
                self.error("duplicate-field", f"{owner} gives '{e.base}' more than once", self.span(e))
            seen[e.base] = seen.get(e.base, 0) + int(e.power)
        return m.DimensionDecl(**c, exponents=tuple(seen.items()))

    def b_Unit(self, b, c, owner):
        return m.UnitDecl(**c, unit_name=self.one(b, "unit_name", owner, c["name_span"]),
                          doc=self.one(b, "documentation", owner, c["name_span"]),
                          dimension=self.ref(self.one(b, "dimension", owner, c["name_span"], True), DIMENSION))

    def b_ScaledUnit(self, b, c, owner):
        scale = self.one(b, "scale", owner, c["name_span"], True)
        return m.ScaledUnitDecl(**c, unit_name=self.one(b, "unit_name", owner, c["name_span"]),
                                doc=self.one(b, "documentation", owner, c["name_span"]),
                                base=self.ref(self.one(b, "base", owner, c["name_span"], True), UNIT),
                                scale=self._scale(scale, c["name_span"]))

    def _scale(self, text: str | None, span: Span) -> float | None:
        """A ScaledUnit's scale: a finite number above 0 (a scale of 0 or -3 is no unit)."""
        if text is None:
            return None
        value, problem = literals.number(text)
        if problem is None and value <= 0:
            problem = f"a ScaledUnit's scale must be above 0, got {text}"
        if problem:
            self.error("invalid-value", problem, span)
            return None
        return value

    # ---- geometry --------------------------------------------------------------------
    def b_Point(self, b, c, owner):
        return m.PointDecl(**c)

    def b_OrientationFrame(self, b, c, owner):
        return m.OrientationFrameDecl(**c)

    def b_Body(self, b, c, owner):
        return m.BodyDecl(**c)

    def b_Frame(self, b, c, owner):
        return m.FrameDecl(**c, point=self.ref(b.point, POINT), orientation=self.ref(b.orientation, ORIENT))

    def b_Pose(self, b, c, owner):
        if type(b.orientation).__name__ == "Quaternion":
            q = b.orientation
            orientation = m.QuaternionValue(span=self.span(q), values=tuple(self.number(v, self.span(q)) for v in q.values))
            if len(q.values) != 4:
                self.error("invalid-value", f"Quaternion takes 4 numbers (w, x, y, z), not {len(q.values)}",
                           self.span(q))
        else:
            orientation = self.vector(b.orientation)
        return m.PoseDecl(**c, target=self.attached(b.target), reference=self.attached(b.reference),
                          coordinates=self.ref(b.coordinates, ORIENT), position=self.vector(b.position),
                          orientation=orientation)

    def _wrench(self, b, c, kind):
        return m.WrenchDecl(**c, wrench_kind=kind, target=self.attached(b.target),
                            coordinates=self.ref(b.coordinates, ORIENT),
                            force=self.vector(getattr(b, "force", None)),
                            torque=self.vector(getattr(b, "torque", None)))

    def b_Force(self, b, c, owner):
        return self._wrench(b, c, "Force")

    def b_Torque(self, b, c, owner):
        return self._wrench(b, c, "Torque")

    def b_Wrench(self, b, c, owner):
        return self._wrench(b, c, "Wrench")

    # ---- object ----------------------------------------------------------------------
    def b_Affordance(self, b, c, owner):
        return m.AffordanceDecl(**c, doc=b.description or None)

    def b_Material(self, b, c, owner):
        return m.MaterialDecl(**c, doc=b.description or None)

    def b_Friction(self, b, c, owner):
        coefficient = self.one(b, "coefficient", owner, c["name_span"], True)
        materials = self.refs(self.many(b, "materials"), MATERIAL)
        if len(materials) != 2:
            self.error("invalid-value", f"{owner} names {len(materials)} materials; a friction "
                       "coefficient is for a pair of materials", c["name_span"])
        if coefficient is not None and float(coefficient) < 0:
            self.error("invalid-value", f"{owner} has friction coefficient {coefficient}; it must "
                       "not be negative (0 is a frictionless contact)", c["name_span"])
        return m.FrictionDecl(**c, materials=materials,
                              coefficient=float(coefficient) if coefficient is not None else None)

    def _region(self, b, c, owner, kind):
        ns = c["name_span"]
        return m.RegionDecl(
            **c, region_kind=kind,
            origin=self.ref(self.one(b, "origin", owner, ns, True), FRAME),
            link=self.ref(self.one(b, "link", owner, ns, kind != "VirtualLink"), LINK),
            body=self.ref(self.one(b, "body", owner, ns), BODY),
            shape=self.shape(self.one(b, "shape", owner, ns, kind != "RealRegion")),
            material=self.ref(self.one(b, "material", owner, ns), MATERIAL))

    def b_RealRegion(self, b, c, owner):
        return self._region(b, c, owner, "RealRegion")

    def b_MarkerRegion(self, b, c, owner):
        return self._region(b, c, owner, "MarkerRegion")

    def b_VirtualLink(self, b, c, owner):
        return self._region(b, c, owner, "VirtualLink")

    def b_Object(self, b, c, owner):
        ns = c["name_span"]
        return m.ObjectDecl(
            **c, doc=self.one(b, "description", owner, ns),
            kinematics=self.ref(self.one(b, "kinematics", owner, ns, True), ROBOT),
            affordances=self.refs(self.many(b, "affordances"), AFFORDANCE),
            regions=self.refs(self.many(b, "regions"), REGION),
            frames=self.refs(self.many(b, "frames"), FRAME),
            transformations=self.refs(self.many(b, "transformations"), POSE),
            material=self.ref(self.one(b, "material", owner, ns), MATERIAL))

    # ---- task ------------------------------------------------------------------------
    def b_MotionSpec(self, b, c, owner):
        axes, seen = [], set()
        for a in b.axes:
            if a.axis in seen:
                self.error("duplicate-field", f"{owner} specifies axis '{a.axis}' more than once", self.span(a))
            seen.add(a.axis)
            linear = a.axis in LINEAR_AXES
            dims = {("velocity", True): ("velocity",), ("velocity", False): ("angular_velocity",),
                    ("force", True): ("force",), ("force", False): ("torque",)}[(a.mode, linear)]
            axes.append(m.AxisSpec(span=self.span(a), axis=a.axis, mode=a.mode,
                                   value=self.quantity(a.value, dims)))
        return m.MotionSpecDecl(**c, axes=tuple(axes))

    def b_ManipulationTask(self, b, c, owner):
        ns = c["name_span"]
        tasks = []
        decomposition = self.one(b, "decomposition", owner, ns, True)
        for t in decomposition.tasks if decomposition is not None else []:
            tasks.append(self.primitive(t, c["qname"]))
        return m.ManipulationTaskDecl(
            **c, doc=self.one(b, "description", owner, ns),
            affordances=self.refs(self.many(b, "affordances"), AFFORDANCE),
            gravity=self.vector(self.one(b, "gravity", owner, ns)), tasks=tuple(tasks))

    def primitive(self, t, parent: str) -> m.PrimitiveTaskDecl:
        c = self.nested(t, parent)
        b = t.body
        kind = type(b).__name__.removesuffix("Body")
        owner, ns = f"{kind} '{t.name}'", c["name_span"]
        evaluation = self.many(b, "evaluation")
        if len(evaluation) > 1:
            self.error("duplicate-field", f"{owner} has more than one Evaluation block", self.span(evaluation[1]))
        criteria = self.criteria_of(evaluation)
        if not evaluation:
            self.error("missing-field", f"{owner} has no Evaluation: every primitive task is "
                       "evaluated by at least one criterion", ns)
        fields = dict(task_kind=kind, criteria=criteria, doc=self.one(b, "description", owner, ns))
        if kind in ("DirectManipulationTask", "ToolUseTask"):
            fields.update(task_frame=self.ref(self.one(b, "task_frame", owner, ns, True), FRAME),
                          motions=self.refs(self.many(b, "motions"), MOTION),
                          wrenches=self.refs(self.many(b, "wrenches"), WRENCH))
            if kind == "DirectManipulationTask":
                fields["task_type"] = self.one(b, "type", owner, ns, True)
            else:
                fields["tool_frame"] = self.ref(self.one(b, "tool_frame", owner, ns), FRAME)
        elif kind == "JointActivationTask":
            fields.update(direction=self.one(b, "direction", owner, ns, True),
                          joint=self.ref(self.one(b, "joint", owner, ns, True), JOINT),
                          force=self.quantity(self.one(b, "force", owner, ns), ("force", "torque")))
        else:
            fields.update(link=self.ref(self.one(b, "link", owner, ns, True), LINK),
                          force=self.quantity(self.one(b, "force", owner, ns), ("force",)))
        return m.PrimitiveTaskDecl(**c, **fields)

    def criteria_of(self, evaluations) -> tuple[m.Criterion, ...]:
        out = []
        for e in evaluations:
            for crit in e.criteria:
                threshold = getattr(crit, "threshold", None)
                usages = tuple(m.Usage(span=self.span(u), region=self.ref(u.region, REGION), usage=u.usage)
                               for u in getattr(crit, "usages", []))
                out.append(m.Criterion(span=self.span(crit), kind=crit.kw, usages=usages,
                                       threshold=float(threshold) if threshold not in (None, "") else None))
        return tuple(out)

    # ---- hand ------------------------------------------------------------------------
    def b_VirtualFinger(self, b, c, owner):
        return m.VirtualFingerDecl(**c)

    def b_GraspTaxonomy(self, b, c, owner):
        members = tuple(self.category(x, c["qname"]) for x in self.many(b, "members"))
        return m.TaxonomyDecl(**c, author=b.author or None, members=members,
                              doc=self.one(b, "description", owner, c["name_span"]))

    def category(self, x, parent: str) -> m.Decl:
        c = self.nested(x, parent)
        owner = f"{type(x).__name__.removesuffix('Decl')} '{x.name}'"
        doc = self.one(x, "description", owner, c["name_span"])
        if type(x).__name__ == "CategoryDecl":
            members = tuple(self.category(y, c["qname"]) for y in self.many(x, "members"))
            return m.CategoryDecl(**c, members=members, doc=doc)
        grasp_id = self.one(x, "grasp_id", owner, c["name_span"])
        examples = tuple(m.GraspExample(span=self.span(e), author=e.author[0] if e.author else None,
                                        description=e.description[0] if e.description else None,
                                        image=e.image[0] if e.image else None)
                         for e in self.many(x, "examples"))
        return m.GraspDecl(**c, doc=doc, grasp_id=int(grasp_id) if grasp_id is not None else None,
                           virtual_fingers=self.refs(self.many(x, "virtual_fingers"), VFINGER),
                           examples=examples)

    def b_Manipulator(self, b, c, owner):
        owner = f"{b.kind} '{c['name']}'"
        ns = c["name_span"]
        annotation = self.one(b, "annotation", owner, ns, True)
        parts, origin = [], None
        if annotation is not None:
            origin = self.ref(self.one(annotation, "origin", owner, ns), FRAME)
            for p in annotation.parts:
                pc = self.nested(p, c["qname"])
                pb = p.body
                pkind = getattr(pb, "kind", "Palm") or "Palm"
                powner = f"{pkind} '{p.name}'"
                if pkind == "Palm":
                    parts.append(m.HandPartDecl(**pc, part_kind="Palm", links=self.refs(self.many(pb, "links"), LINK)))
                else:
                    parts.append(m.HandPartDecl(
                        **pc, part_kind=pkind,
                        root=self.ref(self.one(pb, "root", powner, pc["name_span"], True), LINK),
                        tip=self.ref(self.one(pb, "tip", powner, pc["name_span"], True), LINK)))
        subs = []
        block = self.one(b, "subconfigurations", owner, ns)
        for s in block.items if block is not None else []:
            subs.append(self.subconfiguration(s, c["qname"]))
        return m.ManipulatorDecl(
            **c, manipulator_kind=b.kind, doc=self.one(b, "description", owner, ns),
            kinematics=self.ref(self.one(b, "kinematics", owner, ns, True), ROBOT),
            taxonomy=self.ref(self.one(b, "taxonomy", owner, ns, True), TAXONOMY),
            material=self.ref(self.one(b, "material", owner, ns), MATERIAL),
            origin=origin, parts=tuple(parts), subconfigurations=tuple(subs),
            contact_model=self.one(b, "contact_model", owner, ns),
            contact_radius=self.quantity(self.one(b, "contact_radius", owner, ns), ("length",)))

    def subconfiguration(self, s, parent: str) -> m.SubConfigurationDecl:
        c = self.nested(s, parent)
        owner, ns = f"SubConfiguration '{s.name}'", c["name_span"]
        fmap = self.one(s, "finger_map", owner, ns)
        entries = tuple(m.FingerMapEntry(span=self.span(e), finger=self.ref(e.finger, VFINGER),
                                         parts=self.refs(e.parts, HAND_PART))
                        for e in (fmap.entries if fmap is not None else []))
        values = []
        block = self.one(s, "values", owner, ns, True)
        for v in block.entries if block is not None else []:
            vowner = f"JointValue of '{v.joint.name}'"
            values.append(m.JointValue(
                span=self.span(v), joint=self.ref(v.joint, JOINT),
                open=self.quantity(self.one(v, "open", vowner, self.span(v), True), ("length", "angle")),
                close=self.quantity(self.one(v, "close", vowner, self.span(v), True), ("length", "angle"))))
        return m.SubConfigurationDecl(
            **c, semantics=self.ref(self.one(s, "semantics", owner, ns, True), GRASP),
            task_frame=self.ref(self.one(s, "task_frame", owner, ns, True), FRAME),
            pose=self.ref(self.one(s, "pose", owner, ns), POSE),
            finger_map=entries, values=tuple(values))

    # ---- composition -----------------------------------------------------------------
    def value_sampler(self, v, dims: tuple[str, ...]) -> m.ValueSampler | None:
        if v is None:
            return None
        kind = type(v).__name__
        steps = getattr(v, "steps", None)
        if steps not in (None, "") and int(steps) < 1:
            self.error("invalid-value", f"{kind} needs at least 1 step, not {steps}", self.span(v))
        return m.ValueSampler(span=self.span(v), kind=kind, low=self.quantity(v.low, dims),
                              high=self.quantity(v.high, dims),
                              steps=int(steps) if steps not in (None, "") else None)

    def position_sampler(self, p, owner: str, ns: Span) -> m.PositionSampler | None:
        if p is None:
            return None
        kind = type(p).__name__
        pown = f"{kind} of {owner}"
        span = self.span(p)
        if kind == "PlanarPositionSampler":
            plane = self.one(p, "plane", pown, span, True)
            return m.PositionSampler(
                span=span, kind=kind,
                plane=(self.vector(plane.u, (2, 3)), self.vector(plane.v, (2, 3))) if plane else None,
                v=self.value_sampler(self.one(p, "v", pown, span, True), ("length",)),
                w=self.value_sampler(self.one(p, "w", pown, span, True), ("length",)))
        if kind == "SpherePositionSampler":
            return m.PositionSampler(
                span=span, kind=kind,
                radius=self.quantity(self.one(p, "radius", pown, span, True), ("length",)),
                azimuth=self.value_sampler(self.one(p, "azimuth", pown, span, True), ("angle",)),
                elevation=self.value_sampler(self.one(p, "elevation", pown, span, True), ("angle",)))
        return m.PositionSampler(
            span=span, kind=kind,
            radius=self.quantity(self.one(p, "radius", pown, span, True), ("length",)),
            angle=self.value_sampler(self.one(p, "angle", pown, span, True), ("angle",)),
            height=self.value_sampler(self.one(p, "height", pown, span, True), ("length",)))

    def _pose_sampler(self, b, c, owner, kind):
        ns = c["name_span"]
        return m.PoseSamplerDecl(
            **c, sampler_kind=kind,
            position=self.position_sampler(self.one(b, "position", owner, ns, True), owner, ns),
            roll=self.value_sampler(self.one(b, "roll", owner, ns), ("angle",)))

    def b_PlanarPoseSampler(self, b, c, owner):
        return self._pose_sampler(b, c, owner, "PlanarPoseSampler")

    def b_SpherePoseSampler(self, b, c, owner):
        return self._pose_sampler(b, c, owner, "SpherePoseSampler")

    def b_CylinderPoseSampler(self, b, c, owner):
        return self._pose_sampler(b, c, owner, "CylinderPoseSampler")

    def b_GraspPrototype(self, b, c, owner):
        ns = c["name_span"]
        templates = []
        block = self.one(b, "templates", owner, ns, True)
        for t in block.items if block is not None else []:
            templates.append(self.template(t, c["qname"]))
        return m.PrototypeDecl(**c, doc=self.one(b, "description", owner, ns),
                               object=self.ref(self.one(b, "object", owner, ns, True), OBJECT),
                               task=self.ref(self.one(b, "task", owner, ns, True), TASK),
                               templates=tuple(templates))

    def template(self, t, parent: str) -> m.GraspTemplateDecl:
        c = self.nested(t, parent)
        owner, ns = f"GraspTemplate '{t.name}'", c["name_span"]
        strategies = []
        block = self.one(t, "strategies", owner, ns, True)
        for s in block.items if block is not None else []:
            sown, sspan = "GraspStrategy", self.span(s)
            strategies.append(m.GraspStrategy(
                span=sspan, name=s.name or None, role=self.one(s, "role", sown, sspan, True),
                task=self.ref(self.one(s, "task", sown, sspan, True), PRIMITIVE),
                configuration=self.ref(self.one(s, "configuration", sown, sspan, True), GRASP)))
        a = self.one(t, "approach", owner, ns, True)
        approach = None
        if a is not None:
            aspan = self.span(a)
            approach = m.Approach(span=aspan,
                                  sampler=self.ref(self.one(a, "sampler", "Approach", aspan, True), SAMPLER),
                                  frame=self.ref(self.one(a, "frame", "Approach", aspan, True), FRAME))
        return m.GraspTemplateDecl(**c, strategies=tuple(strategies), approach=approach)

    def b_GraspSpecification(self, b, c, owner):
        ns = c["name_span"]
        return m.SpecificationDecl(
            **c, doc=self.one(b, "description", owner, ns),
            manipulator=self.ref(self.one(b, "manipulator", owner, ns, True), MANIPULATOR),
            prototype=self.ref(self.one(b, "prototype", owner, ns, True), PROTOTYPE))


_MEMBER_NAMES = {"unit_name": "name", "affordances": "offered_affordances", "motions": "motion",
                 "taxonomy": "grasp_taxonomy", "grasp_id": "id", "position": "position_sampler",
                 "annotation": "KinematicAnnotation", "subconfigurations": "SubConfigurations",
                 "decomposition": "Decomposition", "templates": "GraspTemplates",
                 "strategies": "Strategies", "approach": "Approach", "values": "Values",
                 "finger_map": "VirtualFingerMap", "task_type": "type", "type": "type"}


def _member(attr: str) -> str:
    return _MEMBER_NAMES.get(attr, attr)


def _article(cls: str) -> str:
    return cls.removesuffix("Body")


def lower(tx_model, path: str, index: LineIndex, base: int, out: Lowered, namespace: str = "") -> None:
    """Lower one parsed text (a whole file, or a chunk of it starting at offset `base`)."""
    lowerer = Lowerer(path, index, base, out)
    lowerer.namespace = namespace
    lowerer.model(tx_model)


def _import_path_problem(path: str | None) -> str | None:
    """Why an import's file path cannot name a file (empty, a NUL or a line break in it)."""
    if not path or not path.strip():
        return 'the import path is empty: write the file to import, e.g. import "robots/mug.urdf"'
    if "\0" in path or "\n" in path or "\r" in path:
        return "the import path contains a NUL character or a line break"
    return None
