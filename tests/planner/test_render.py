"""planner.results.render: a headless PNG of a grasp that is valid, of reasonable size and not blank."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.image import imread

from planner.results.render import render_grasp

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _pose(xyz) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, 3] = xyz
    return pose


def _scene():
    tetra = (np.array([[0, 0, 0], [0.02, 0, 0], [0, 0.02, 0], [0, 0, 0.02]]),
             np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]))
    obj = [("cylinder", _pose([0, 0, 0.05]), (0.04, 0.10)),
           ("box", _pose([0.077, 0, 0.05]), (0.01, 0.012, 0.07)),
           ("cone", _pose([0, 0, 0.10]), (0.03, 0.05))]
    hand = [("box", _pose([0, 0, 0.14]), (0.04, 0.13, 0.02)),
            ("box", _pose([0, 0.0475, 0.10]), (0.02, 0.015, 0.06)),
            ("box", _pose([0, -0.0475, 0.10]), (0.02, 0.015, 0.06)),
            ("sphere", _pose([0, 0, 0.17]), (0.01,)),
            ("mesh", _pose([0.03, 0.03, 0.15]), tetra)]
    contacts = np.array([[0, 0.04, 0.09], [0, -0.04, 0.09]])
    normals = np.array([[0, -1.0, 0], [0, 1.0, 0]])
    return obj, hand, contacts, normals


def test_renders_a_non_blank_png(tmp_path):
    path = tmp_path / "grasp.png"
    obj, hand, contacts, normals = _scene()
    render_grasp(path, obj, hand, contacts, normals, 0.4, "gripper_carry_mug #1")
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert 10_000 < len(data) < 5_000_000
    image = imread(path)
    assert image.shape[0] >= 400 and image.shape[1] >= 400
    assert float(image[..., :3].std()) > 0.02            # not a blank canvas
    # the hand colour (blue dominant) and the contacts (red dominant) are in the picture
    rgb = image[..., :3]
    assert np.any((rgb[..., 2] > rgb[..., 0] + 0.2))
    assert np.any((rgb[..., 0] > rgb[..., 1] + 0.4) & (rgb[..., 0] > rgb[..., 2] + 0.4))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grasp.png"]     # no temporary left


def test_no_contacts_and_overwrite(tmp_path):
    path = tmp_path / "grasp.png"
    path.write_bytes(b"old")
    obj, hand, _, _ = _scene()
    render_grasp(path, obj, hand, np.zeros((0, 3)), np.zeros((0, 3)), 0.5, "no contacts")
    assert path.read_bytes()[:8] == PNG_SIGNATURE


def test_headless_in_a_fresh_interpreter(tmp_path):
    code = ("import os; os.environ.pop('DISPLAY', None); import numpy as np; from planner.results.render import render_grasp; "
            f"render_grasp({str(tmp_path / 'g.png')!r}, [('sphere', np.eye(4), (0.05,))], [], "
            "np.array([[0.05, 0, 0]]), np.array([[-1.0, 0, 0]]), 0.5, 't'); "
            "import matplotlib; assert 'matplotlib.pyplot' not in __import__('sys').modules")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env={"PATH": ""})
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "g.png").read_bytes()[:8] == PNG_SIGNATURE


@pytest.mark.parametrize("part", [("torus", np.eye(4), (1.0,)), ("box", np.eye(4), (1.0, 2.0)),
                                  ("sphere", np.eye(3), (1.0,)), ("cylinder", np.eye(4), (-1.0, 1.0))])
def test_malformed_parts_are_refused(tmp_path, part):
    with pytest.raises(ValueError):
        render_grasp(tmp_path / "x.png", [part], [], np.zeros((0, 3)), np.zeros((0, 3)), 0.5, "bad")
