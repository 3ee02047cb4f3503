"""Test helper: a copy of an example workspace whose object URDF has every primitive
collision (and visual) element replaced by a triangle mesh of the same shape, written
at test time (trimesh), so that the planner can be run on the same object as primitives
and as meshes."""
from __future__ import annotations

import shutil
from pathlib import Path

import trimesh
from lxml import etree

REPO = Path(__file__).resolve().parents[2]
CYLINDER_SECTIONS = 96     # facets around a cylinder: 0.05 mm sagitta on a 4 cm radius


def meshed_copy(example: str, urdf_name: str, target: Path) -> Path:
    """Copy examples/<example> and examples/hands into ``target`` with the object URDF's
    primitives as STL meshes; returns ``target``."""
    shutil.copytree(REPO / "examples" / example, target / example)
    shutil.copytree(REPO / "examples" / "hands", target / "hands")
    urdf = target / example / "urdf" / urdf_name
    tree = etree.parse(str(urdf))
    (urdf.parent / "meshes").mkdir(exist_ok=True)
    for k, geometry in enumerate(tree.iter("geometry")):
        shape = geometry[0]
        mesh = _mesh(shape)
        if mesh is None:
            continue
        name = f"meshes/part_{k}.stl"
        mesh.export(str(urdf.parent / name))
        geometry.remove(shape)
        etree.SubElement(geometry, "mesh", filename=name)
    tree.write(str(urdf), xml_declaration=True, encoding="utf-8")
    return target


def _mesh(shape) -> trimesh.Trimesh | None:
    if shape.tag == "box":
        return trimesh.creation.box(extents=[float(v) for v in shape.get("size").split()])
    if shape.tag == "cylinder":
        return trimesh.creation.cylinder(radius=float(shape.get("radius")), height=float(shape.get("length")),
                                         sections=CYLINDER_SECTIONS)
    if shape.tag == "sphere":
        return trimesh.creation.icosphere(subdivisions=3, radius=float(shape.get("radius")))
    return None
