"""Contact models (frictionless, point with friction, soft finger) and robust hulls,
against analytic facts; JointPush on prismatic joints and rigid link groups."""
from __future__ import annotations

import math

import numpy as np
import pytest

from planner.quality import metrics as quality
from planner.quality.metrics import hull_task_scale, wrench_hull
from planner.quality.task_wrench import joint_push_ok
from planner.quality.wrench import contact_wrenches, friction_cone_wrenches


def _sphere_points(rng, n):
    p = rng.normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1)[:, None]


@pytest.mark.parametrize("n", [4, 7, 12, 30])
def test_frictionless_contacts_on_a_sphere_are_never_force_closure(n):
    """Every normal passes through the centre: no moment about it can be resisted."""
    rng = np.random.default_rng(n)
    for _ in range(5):
        p = _sphere_points(rng, n)
        hull = wrench_hull(contact_wrenches(p, -p, 0.0, "frictionless"))
        assert not hull.force_closure and ("span only 3 of 6" in hull.reason or n < 7)


def test_zero_friction_is_frictionless_whatever_the_model():
    rng = np.random.default_rng(1)
    p = _sphere_points(rng, 5)
    smooth = contact_wrenches(p, -p, 0.0, "frictionless")
    for model in ("point", "soft"):
        np.testing.assert_allclose(contact_wrenches(p, -p, 0.0, model, torsion=0.01), smooth)
    assert smooth.shape == (5, 6)


def test_frictionless_contacts_on_a_cube_can_hold_it():
    """Seven or more frictionless contacts can be force closure (Mishra et al. 1987):
    two per face of a unit cube, offset so their normals' moments cancel."""
    points, normals = [], []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side in (-1.0, 1.0):
            for offset in (-0.3, 0.3):
                p = np.zeros(3)
                p[axis], p[u if side > 0 else v] = 0.5 * side, offset
                points.append(p)
                n = np.zeros(3)
                n[axis] = -side
                normals.append(n)
    hull = wrench_hull(contact_wrenches(np.array(points), np.array(normals), 0.0, "frictionless"))
    assert hull.force_closure and hull.epsilon > 0


def test_the_soft_finger_adds_the_two_torsion_poles():
    w = contact_wrenches(np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, -1.0]]), 0.5, "soft",
                         edges=4, torque_scale=2.0, torsion=0.01)
    assert w.shape == (6, 6)
    poles = w[4:]
    np.testing.assert_allclose(poles[:, :3], [[0, 0, -1], [0, 0, -1]])
    np.testing.assert_allclose(poles[:, 3:], [[0, 0, -0.02], [0, 0, 0.02]])    # lever x n = 0 here


def test_a_soft_pinch_resists_torsion_about_its_axis_a_point_pinch_does_not():
    """Two opposite contacts on a box's x faces: with point contacts nothing resists a
    moment about x (the wrenches span 5 dimensions); soft fingers do, and their
    largest pure moment about x per unit normal force is 2 * torsion (both fingers)."""
    points = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
    normals = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    point = wrench_hull(contact_wrenches(points, normals, 0.5, "point"))
    assert not point.force_closure and "5 of 6" in point.reason
    torsion = 0.004
    soft = wrench_hull(contact_wrenches(points, normals, 0.5, "soft", edges=16, torsion=torsion))
    assert soft.force_closure
    # unit total normal force (L1 GWS): the largest moment about x is torsion per unit
    scale = hull_task_scale(soft, np.array([[0, 0, 0, 1.0, 0, 0]]))
    assert scale == pytest.approx(torsion, rel=1e-6)


def test_a_superset_of_wrenches_never_has_a_smaller_epsilon():
    """Finer cones contain the coarser ones: epsilon may only grow (no precision loss
    turns into a verdict)."""
    rng = np.random.default_rng(7)
    for _ in range(12):
        p = _sphere_points(rng, int(rng.integers(3, 5)))
        coarse = friction_cone_wrenches(p, -p, 0.5, 8)
        fine = np.vstack([coarse, friction_cone_wrenches(p, -p, 0.5, 32)])
        assert wrench_hull(fine).epsilon >= wrench_hull(coarse).epsilon - 1e-9   # joggle: ~1e-11


def test_a_qhull_precision_failure_is_retried_not_a_verdict(monkeypatch):
    """Fault injection: the first Qhull call fails as on a precision error; the retry
    (default options) gives the same verdict and epsilon as an undisturbed build."""
    rng = np.random.default_rng(3)
    p = _sphere_points(rng, 4)
    w = friction_cone_wrenches(p, -p, 0.6, 8)
    expected = wrench_hull(w)
    real, calls = quality.ConvexHull, []

    def failing_once(points, *args, **kwargs):
        calls.append(kwargs.get("qhull_options"))
        if len(calls) == 1:
            raise quality.QhullError("QH6271 qhull precision error: initial simplex is flat")
        return real(points, *args, **kwargs)

    monkeypatch.setattr(quality, "ConvexHull", failing_once)
    got = wrench_hull(w)
    assert calls[:2] == ["QJ", None]
    assert got.force_closure == expected.force_closure
    assert got.epsilon == pytest.approx(expected.epsilon, rel=1e-6)


def test_a_prismatic_joint_is_pushed_along_its_axis():
    """A drawer sliding along +x: a finger pulling from behind the knob (normal +x, into
    the knob) opens it; one pushing on the front face (normal -x) closes it, also when
    the contact point lies far off the axis (no moment formula)."""
    origin, axis = np.zeros(3), np.array([1.0, 0.0, 0.0])
    far = np.array([0.3, 0.2, 0.1])
    assert joint_push_ok(far, np.array([1.0, 0.0, 0.0]), origin, axis, +1, 0.3, prismatic=True)[0]
    ok, why = joint_push_ok(far, np.array([-1.0, 0.0, 0.0]), origin, axis, +1, 0.3, prismatic=True)
    assert not ok and "slide" in why
    assert joint_push_ok(far, np.array([-1.0, 0.0, 0.0]), origin, axis, -1, 0.3, prismatic=True)[0]
    # sideways normal: only friction can pull along the axis
    side = np.array([0.0, 1.0, 0.0])
    assert joint_push_ok(far, side, origin, axis, +1, 0.3, prismatic=True)[0]
    assert not joint_push_ok(far, side, origin, axis, +1, 0.0, prismatic=True)[0]
