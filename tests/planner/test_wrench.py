"""Friction cone linearisation: shapes, unit normal component, rim of radius mu."""

import numpy as np
import pytest

from planner.quality.wrench import friction_cone_wrenches


def _random_contacts(rng, n):
    points = rng.normal(size=(n, 3))
    normals = rng.normal(size=(n, 3))
    return points, normals / np.linalg.norm(normals, axis=1)[:, None]


def test_shape_is_contacts_times_edges_by_six():
    points, normals = _random_contacts(np.random.default_rng(1), 5)
    assert friction_cone_wrenches(points, normals, 0.4, edges=7).shape == (35, 6)


def test_zero_contacts_give_empty_array():
    w = friction_cone_wrenches(np.zeros((0, 3)), np.zeros((0, 3)), 0.5)
    assert w.shape == (0, 6)


def test_every_force_has_unit_normal_component_and_tangential_magnitude_mu():
    mu, edges = 0.35, 8
    points, normals = _random_contacts(np.random.default_rng(2), 6)
    forces = friction_cone_wrenches(points, normals, mu, edges=edges)[:, :3]
    n = np.repeat(normals, edges, axis=0)
    normal_part = np.sum(forces * n, axis=1)
    tangential = forces - normal_part[:, None] * n
    np.testing.assert_allclose(normal_part, 1.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(tangential, axis=1), mu, atol=1e-12)


def test_edges_are_spread_evenly_around_the_cone():
    w = friction_cone_wrenches(np.zeros((1, 3)), np.array([[0.0, 0.0, 2.0]]), 0.5, edges=4)
    tangential = w[:, :2]
    # Consecutive edges are a quarter turn apart and the rim sums to zero.
    np.testing.assert_allclose(np.sum(tangential, axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(tangential[:-1] * tangential[1:], axis=1), 0.0, atol=1e-12)


def test_torque_is_lever_cross_force_times_scale():
    rng = np.random.default_rng(3)
    points, normals = _random_contacts(rng, 3)
    center = np.array([0.1, -0.2, 0.3])
    w = friction_cone_wrenches(points, normals, 0.5, edges=5, center=center, torque_scale=4.0)
    lever = np.repeat(points - center, 5, axis=0)
    np.testing.assert_allclose(w[:, 3:], 4.0 * np.cross(lever, w[:, :3]), atol=1e-12)


def test_explicit_tangents_rotate_the_pyramid():
    normal = np.array([[0.0, 0.0, 1.0]])
    w = friction_cone_wrenches(np.zeros((1, 3)), normal, 0.5, edges=4,
                               tangents=np.array([[0.0, 1.0, 0.3]]))
    np.testing.assert_allclose(w[0, :3], [0.0, 0.5, 1.0], atol=1e-12)


def test_per_contact_friction_coefficients():
    points, normals = _random_contacts(np.random.default_rng(4), 2)
    w = friction_cone_wrenches(points, normals, np.array([0.2, 0.8]), edges=3)
    tangential = w[:, :3] - np.repeat(normals, 3, axis=0)
    np.testing.assert_allclose(np.linalg.norm(tangential, axis=1), [0.2] * 3 + [0.8] * 3)


@pytest.mark.parametrize("kwargs", [
    dict(points=np.zeros((2, 3)), normals=np.ones((3, 3)), mu=0.5),
    dict(points=np.zeros((2, 2)), normals=np.ones((2, 2)), mu=0.5),
    dict(points=np.zeros((1, 3)), normals=np.ones((1, 3)), mu=0.0),
    dict(points=np.zeros((1, 3)), normals=np.ones((1, 3)), mu=-1.0),
    dict(points=np.zeros((1, 3)), normals=np.ones((1, 3)), mu=0.5, edges=2),
    dict(points=np.zeros((1, 3)), normals=np.zeros((1, 3)), mu=0.5),
    dict(points=np.full((1, 3), np.nan), normals=np.ones((1, 3)), mu=0.5),
    dict(points=np.zeros((1, 3)), normals=np.ones((1, 3)), mu=0.5, center=(0.0, 0.0)),
])
def test_programmer_errors_raise_value_error(kwargs):
    with pytest.raises(ValueError):
        friction_cone_wrenches(**kwargs)
