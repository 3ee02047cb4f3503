"""Grasp wrench space criteria against analytic values and invariances."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from planner.quality.metrics import (
    degeneracy_reason,
    epsilon_quality,
    force_closure,
    hull_task_scale,
    task_wrench_scale,
    volume_quality,
    wrench_hull,
)
from planner.quality.wrench import friction_cone_wrenches

CROSS_POLYTOPE = np.vstack([np.eye(6), -np.eye(6)])  # +-e_i in R^6
TETRAHEDRON = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / math.sqrt(3)


def sphere_grasp(points, mu=0.5, edges=8, center=(0.0, 0.0, 0.0), tangents=None):
    """Contacts on a unit sphere about ``center``; inward normals."""
    normals = np.asarray(center) - points
    return friction_cone_wrenches(points, normals, mu, edges, center, tangents=tangents)


def test_cross_polytope_epsilon_is_inverse_sqrt_six():
    result = wrench_hull(CROSS_POLYTOPE)
    assert result.force_closure and result.reason is None
    assert result.epsilon == pytest.approx(1 / math.sqrt(6), abs=1e-9)
    assert epsilon_quality(CROSS_POLYTOPE) == pytest.approx(1 / math.sqrt(6), abs=1e-9)
    assert force_closure(CROSS_POLYTOPE)


def test_cross_polytope_volume_is_two_to_the_six_over_six_factorial():
    assert volume_quality(CROSS_POLYTOPE) == pytest.approx(2**6 / math.factorial(6), rel=1e-9)


def test_cross_polytope_task_scale():
    task = 0.5 * np.eye(6)[:1]
    assert task_wrench_scale(CROSS_POLYTOPE, task) == pytest.approx(2.0, rel=1e-9)
    # The binding task wrench decides: e_1 + e_2 reaches the facet at s = 1/2.
    both = np.array([[0.5, 0, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0]], dtype=float)
    assert task_wrench_scale(CROSS_POLYTOPE, both) == pytest.approx(0.5, rel=1e-9)


def test_task_scale_is_zero_without_force_closure_and_inf_for_zero_task():
    shifted = CROSS_POLYTOPE + np.array([2.0, 0, 0, 0, 0, 0])
    assert task_wrench_scale(shifted, 0.5 * np.eye(6)[:1]) == 0.0
    assert task_wrench_scale(CROSS_POLYTOPE, np.zeros((1, 6))) == math.inf


def test_one_hull_serves_several_task_queries():
    hull = wrench_hull(CROSS_POLYTOPE)
    assert hull_task_scale(hull, np.eye(6)[:1]) == pytest.approx(1.0)
    assert hull_task_scale(hull, -0.25 * np.eye(6)[5:]) == pytest.approx(4.0)


def test_two_antipodal_contacts_are_never_force_closure():
    points = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    for mu in (0.1, 0.5, 1.0, 3.0):
        result = wrench_hull(sphere_grasp(points, mu=mu))
        assert not result.force_closure
        assert result.epsilon == 0.0 and result.volume == 0.0
        # No torque about the contact axis: the wrenches are flat.
        assert "5 of 6" in result.reason


def test_one_contact_is_never_force_closure():
    result = wrench_hull(sphere_grasp(TETRAHEDRON[:1]))
    assert not result.force_closure
    assert result.reason == ("wrenches span only 3 of 6 dimensions: "
                             "the grasp cannot resist some wrench direction")


def test_tetrahedral_sphere_grasp_is_force_closure():
    result = wrench_hull(sphere_grasp(TETRAHEDRON, mu=0.5))
    assert result.force_closure and result.reason is None
    assert result.epsilon > 0.0 and result.volume > 0.0


def test_contacts_all_on_one_side_are_not_force_closure():
    # Two nearby contacts can only push the object one way: a full hull that
    # misses the origin.
    points = np.array([[1.0, 0, 0], [0.9, 0.43589, 0], [0.9, 0, 0.43589]])
    result = wrench_hull(sphere_grasp(points, mu=0.3))
    assert not result.force_closure and result.epsilon == 0.0
    assert result.reason.startswith("origin is outside")
    assert result.volume > 0.0


def test_origin_on_the_boundary_is_not_force_closure():
    # Add a point so the hull is full-dimensional but the origin stays on a facet.
    half_space = np.vstack([np.eye(6), -np.eye(6)[1:], np.zeros((1, 6))])
    half_space[:, 0] = np.abs(half_space[:, 0])
    result = wrench_hull(half_space)
    assert not result.force_closure
    assert "boundary" in result.reason


def test_epsilon_is_invariant_under_rigid_motion():
    rng = np.random.default_rng(7)
    points = TETRAHEDRON
    center = np.zeros(3)
    normals = center - points
    tangents = np.cross(normals, rng.normal(size=(4, 3)))
    before = epsilon_quality(friction_cone_wrenches(points, normals, 0.5, 8, center,
                                                    tangents=tangents))
    for seed in range(5):
        rotation = Rotation.random(random_state=seed).as_matrix()
        translation = rng.normal(size=3) * 10.0
        after = epsilon_quality(friction_cone_wrenches(
            points @ rotation.T + translation, normals @ rotation.T, 0.5, 8,
            rotation @ center + translation, tangents=tangents @ rotation.T))
        assert after == pytest.approx(before, rel=1e-9)


def test_epsilon_with_default_tangents_is_invariant_up_to_pyramid_error():
    # Default tangents depend on the world axes, so the pyramids turn about
    # their normals under rotation; epsilon then moves by at most the
    # inscribed/circumscribed cone ratio cos(pi / edges).
    before = epsilon_quality(sphere_grasp(TETRAHEDRON))
    rotation = Rotation.random(random_state=11).as_matrix()
    after = epsilon_quality(sphere_grasp(TETRAHEDRON @ rotation.T))
    assert after == pytest.approx(before, rel=1 - math.cos(math.pi / 8))


@pytest.mark.parametrize("k", [0.01, 0.5, 3.0, 250.0])
def test_epsilon_and_volume_scale_with_the_wrenches(k):
    w = sphere_grasp(TETRAHEDRON)
    assert epsilon_quality(k * w) == pytest.approx(k * epsilon_quality(w), rel=1e-9)
    assert volume_quality(k * w) == pytest.approx(k**6 * volume_quality(w), rel=1e-9)


def test_too_few_wrenches_is_a_reason_not_an_error():
    result = wrench_hull(CROSS_POLYTOPE[:6])
    assert not result.force_closure
    assert result.reason == "only 6 wrenches: a 6-D hull needs at least 7"
    assert wrench_hull(np.zeros((0, 6))).reason.startswith("only 0 wrenches")


@pytest.mark.parametrize("flat", [
    np.zeros((10, 6)),
    np.hstack([np.random.default_rng(0).normal(size=(20, 3)), np.zeros((20, 3))]),
    # Linear rank 6 but every point on the hyperplane x_0 = 1: no interior.
    np.hstack([np.ones((20, 1)), np.random.default_rng(1).normal(size=(20, 5))]),
])
def test_flat_wrench_sets_never_raise(flat):
    result = wrench_hull(flat)
    assert not result.force_closure
    assert result.epsilon == 0.0 and result.volume == 0.0
    assert "dimension" in result.reason
    assert degeneracy_reason(flat) == result.reason


def test_nearly_flat_sets_are_caught_before_qhull():
    rng = np.random.default_rng(5)
    w = rng.normal(size=(30, 6))
    w[:, 5] = 1e-13 * rng.normal(size=30)
    result = wrench_hull(w)
    assert not result.force_closure and "5 of 6" in result.reason


def test_malformed_wrenches_raise_value_error():
    with pytest.raises(ValueError):
        wrench_hull(np.zeros((10, 5)))
    with pytest.raises(ValueError):
        wrench_hull(np.full((10, 6), np.nan))
    with pytest.raises(ValueError):
        task_wrench_scale(CROSS_POLYTOPE, np.zeros(6))
