"""A replayed grasp as a self-contained MuJoCo scene (``--physics-export DIR``).

``export_scene`` writes ``DIR/<name>.xml``, the MJCF of the grasp's model
(``planner.physics.model``: object, hand under its mocap wrist, actuators, contact
parameters, inertias as repaired) with its mesh files copied into ``DIR/meshes/`` and
referred to relatively, so the folder can be moved and opened as it is (``python -m
mujoco.viewer --mjcf=DIR/grasp-1.xml``, or ``mujoco.MjModel.from_xml_path``).  Its keyframe
``planned_start`` is the planned grasp: the object at its planned pose (the world frame is
the object frame), the hand at the planned joint values (a coupled gripper's sliding jaws
together, the wrist moved so that they stand where planned: ``planner.closing.centring``,
as the replay has them), the actuators' targets at the
squeeze of the replay (``planner.physics.replay``).  Gravity is off, as in the replay; set
``option/gravity`` to weigh the object.
"""
from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import mujoco
import numpy as np
from lxml import etree

from gddl_lang.files.safe_io import write_atomic

from planner.physics.model import GraspModel
from planner.closing.centring import centred_grasp
from planner.physics.validate import grasp_model, squeeze_targets, start_and_target
from planner.problem.model import Problem
from planner.physics.robots import ModelError
from planner.results.result import GraspResult


def export_scene(folder: str | os.PathLike, name: str, problem: Problem, grasp: GraspResult) -> Path:
    """Write the grasp's scene to ``folder/name.xml`` (and its meshes); returns the file.
    Raises ModelError when the grasp cannot be modelled, OSError when it cannot be written."""
    choice = next((c for c in problem.choices if c.label == grasp.choice), None)
    if choice is None:
        raise ModelError(f"unknown subconfiguration choice '{grasp.choice}'")
    grasp = centred_grasp(problem, grasp)    # a coupled gripper's jaws at one value, as the replay has them
    gm = grasp_model(problem, grasp.wrist_pose, scenery=False)
    open_q, _ = start_and_target(problem, choice, grasp)
    planned = {j: grasp.joints.get(j, v) for j, v in open_q.items()}
    spec = gm.spec
    spec.add_key(name="planned_start", qpos=_planned_qpos(gm, planned, dict(problem.object.joint_values)),
                 ctrl=_targets(gm, squeeze_targets(problem, choice, grasp)),
                 mpos=np.array(gm.model.body_pos[gm.mocap_body]), mquat=np.array(gm.model.body_quat[gm.mocap_body]))
    spec.compile()
    target = Path(folder)
    (target / "meshes").mkdir(parents=True, exist_ok=True)
    copies = {str(Path(mesh.file)): _copy_mesh(Path(mesh.file), target / "meshes") for mesh in spec.meshes
              if mesh.file}           # convex parts (planner.physics.parts) are written inline
    out = target / f"{name}.xml"
    write_atomic(out, _relative(spec.to_xml(), copies))
    return out


def _relative(xml: str, copies: dict[str, str]) -> bytes:
    """The MJCF text with each mesh file replaced by its copy (MuJoCo's writer keeps the
    absolute paths the model was compiled from) and no mesh folder of the compiler."""
    root = etree.fromstring(xml.encode("utf-8"))
    for compiler in root.iter("compiler"):
        for attribute in ("meshdir", "assetdir", "texturedir"):
            compiler.attrib.pop(attribute, None)
    for mesh in root.iter("mesh"):
        if mesh.get("file") in copies:
            mesh.set("file", copies[mesh.get("file")])
    return etree.tostring(root, xml_declaration=False, encoding="utf-8", pretty_print=True)


def _planned_qpos(gm: GraspModel, hand: dict[str, float], obj: dict[str, float]) -> np.ndarray:
    qpos = np.array(gm.model.qpos0, dtype=float)
    qpos[gm.free_qpos:gm.free_qpos + 7] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    for joint, value in hand.items():
        if joint in gm.hand_joints:
            qpos[gm.hand_joints[joint]] = value
    for joint, value in obj.items():
        if joint in gm.object_joints:
            qpos[gm.object_joints[joint]] = value
    return qpos


def _targets(gm: GraspModel, targets: dict[str, float]) -> np.ndarray:
    ctrl = np.zeros(gm.model.nu)
    for joint, act in gm.actuators.items():
        ctrl[act] = targets.get(joint, 0.0)
    return ctrl


def _copy_mesh(source: Path, folder: Path) -> str:
    """Copy a mesh file into ``folder`` under a name that keeps two different files of the
    same name apart (a digest of its path); returns the path relative to the scene."""
    digest = hashlib.sha256(str(source.resolve()).encode("utf-8")).hexdigest()[:10]
    name = f"{source.stem}-{digest}{source.suffix}"
    destination = folder / name
    if not destination.exists():
        partial = destination.with_name(f".{name}.partial")
        shutil.copyfile(source, partial)
        os.replace(partial, destination)
    return f"meshes/{name}"
