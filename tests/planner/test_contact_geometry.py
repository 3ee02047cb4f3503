"""Analytic closest surface points and inward normals of primitives."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from planner import collision as col
from planner.contacts import geometry as cg

# Shapes used throughout: (kind, dimensions, surface function, implicit
# function that is < 0 inside, 0 on and > 0 outside the surface).
R, L = 0.6, 1.4  # radius and length, metres
H = L / 2
SIZE = (0.8, 1.2, 2.0)
SLANT = np.array([L, R]) / math.hypot(L, R)  # cone side's outward (rho, z) normal


def implicit(kind, p):
    rho, z = np.hypot(p[:, 0], p[:, 1]), p[:, 2]
    if kind == "sphere":
        return np.linalg.norm(p, axis=1) - R
    if kind == "box":
        return np.max(np.abs(p) - 0.5 * np.array(SIZE), axis=1)
    if kind == "cylinder":
        return np.maximum(rho - R, np.abs(z) - H)
    return np.maximum(-z - H, SLANT[0] * rho + SLANT[1] * (z - H))  # cone


SHAPES = {
    "sphere": ((R,), lambda q: cg.sphere_surface(R, q)),
    "box": (SIZE, lambda q: cg.box_surface(SIZE, q)),
    "cylinder": ((R, L), lambda q: cg.cylinder_surface(R, L, q)),
    "cone": ((R, L), lambda q: cg.cone_surface(R, L, q)),
}


def queries(seed=0, n=400, spread=1.5):
    return np.random.default_rng(seed).uniform(-spread, spread, size=(n, 3))


def surface_samples(kind, n=60):
    """Dense points on the true surface, for brute-force nearest checks."""
    t = np.linspace(0.0, 1.0, n)
    phi = np.linspace(0.0, 2 * np.pi, 2 * n, endpoint=False)
    if kind == "sphere":
        theta, ph = np.meshgrid(np.linspace(0, np.pi, n), phi)
        return R * np.stack([np.sin(theta) * np.cos(ph), np.sin(theta) * np.sin(ph),
                             np.cos(theta)], axis=-1).reshape(-1, 3)
    if kind == "box":
        h = 0.5 * np.array(SIZE)
        u, v = np.meshgrid(2 * t - 1, 2 * t - 1)
        faces = []
        for axis in range(3):
            others = [i for i in range(3) if i != axis]
            for side in (-1.0, 1.0):
                f = np.zeros(u.shape + (3,))
                f[..., axis] = side * h[axis]
                f[..., others[0]] = u * h[others[0]]
                f[..., others[1]] = v * h[others[1]]
                faces.append(f.reshape(-1, 3))
        return np.vstack(faces)
    a, s = np.meshgrid(phi, t)
    ring = np.stack([np.cos(a), np.sin(a)], axis=-1)
    disks = [np.concatenate([R * s[..., None] * ring, np.full(s.shape + (1,), -H)], axis=-1)]
    if kind == "cylinder":
        disks.append(np.concatenate([R * s[..., None] * ring, np.full(s.shape + (1,), H)], axis=-1))
        side = np.concatenate([R * ring, (-H + L * s)[..., None]], axis=-1)
    else:
        side = np.concatenate([R * (1 - s)[..., None] * ring, (-H + L * s)[..., None]], axis=-1)
    return np.vstack([d.reshape(-1, 3) for d in disks + [side]])


@pytest.mark.parametrize("kind", SHAPES)
def test_points_lie_on_the_surface(kind):
    result = SHAPES[kind][1](queries())
    np.testing.assert_allclose(implicit(kind, result.points), 0.0, atol=1e-12)


@pytest.mark.parametrize("kind", SHAPES)
def test_signed_distance_matches_the_gap_and_the_side(kind):
    q = queries(1)
    result = SHAPES[kind][1](q)
    np.testing.assert_allclose(np.abs(result.signed_distances),
                               np.linalg.norm(q - result.points, axis=1), atol=1e-12)
    outside = implicit(kind, q) > 1e-9
    inside = implicit(kind, q) < -1e-9
    assert np.all(result.signed_distances[outside] > 0)
    assert np.all(result.signed_distances[inside] < 0)


@pytest.mark.parametrize("kind", SHAPES)
def test_outside_queries_lie_along_the_outward_normal(kind):
    q = queries(2)
    result = SHAPES[kind][1](q)
    outside = result.signed_distances > 1e-6
    assert outside.sum() > 50
    np.testing.assert_allclose(
        q[outside] - result.points[outside],
        -result.signed_distances[outside, None] * result.inward_normals[outside], atol=1e-12)


@pytest.mark.parametrize("kind", SHAPES)
def test_normals_are_unit_and_support_the_shape(kind):
    # The plane through each point with the returned normal touches the
    # convex shape without cutting it, also at edges, rims and the apex.
    result = SHAPES[kind][1](queries(3, n=150))
    np.testing.assert_allclose(np.linalg.norm(result.inward_normals, axis=1), 1.0, atol=1e-12)
    samples = surface_samples(kind)
    outward_reach = np.einsum("nk,nmk->nm", -result.inward_normals,
                              samples[None] - result.points[:, None, :])
    assert np.all(outward_reach <= 1e-12)


@pytest.mark.parametrize("kind", SHAPES)
def test_stepping_along_the_normal_from_a_face_enters_the_shape(kind):
    q = queries(6)
    result = SHAPES[kind][1](q)
    face = result.signed_distances < 0  # inside queries always map to a face
    step = 1e-4
    assert np.all(implicit(kind, result.points[face] + step * result.inward_normals[face]) < 0)
    assert np.all(implicit(kind, result.points - step * result.inward_normals) > 0)


@pytest.mark.parametrize("kind", SHAPES)
def test_closest_point_is_no_farther_than_any_surface_sample(kind):
    q = queries(4, n=150)
    result = SHAPES[kind][1](q)
    samples = surface_samples(kind)
    brute = np.min(np.linalg.norm(q[:, None, :] - samples[None], axis=2), axis=1)
    gap = np.linalg.norm(q - result.points, axis=1)
    assert np.all(gap <= brute + 1e-12)
    assert np.all(brute - gap < 0.05)  # the samples are dense enough to tell


@pytest.mark.parametrize("kind,make", [
    ("box", lambda: col.box(SIZE)), ("cylinder", lambda: col.cylinder(R, L)),
    ("cone", lambda: col.cone(R, L)), ("sphere", lambda: col.sphere(R)),
])
def test_agrees_with_fcl_distance_outside(kind, make):
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("xyz", [15, -35, 60], degrees=True).as_matrix()
    pose[:3, 3] = (0.3, -0.2, 1.0)
    shape = col.collision_object(make(), pose)
    dimensions = SHAPES[kind][0]
    rng = np.random.default_rng(5)
    q = pose[:3, 3] + 2.5 * rng.normal(size=(40, 3))
    analytic = cg.primitive_surface(kind, dimensions, pose, q)
    probe_radius = 1e-3
    for point, target, d in zip(q, analytic.points, analytic.signed_distances):
        if d < 0.01:
            continue
        probe = np.eye(4)
        probe[:3, 3] = point
        near = col.nearest_points(shape, col.collision_object(col.sphere(probe_radius), probe))
        assert near.distance == pytest.approx(d - probe_radius, abs=1e-5)
        # FCL's GJK witness points drift along the surface where the distance
        # is flat (up to ~2 mm on this cone); the analytic point is never farther.
        assert np.linalg.norm(point - near.point_a) >= d - 1e-9
        np.testing.assert_allclose(near.point_a, target, atol=5e-3)


def test_box_faces_edges_and_inside():
    q = np.array([[0.0, 0.0, 5.0],     # above the top face
                  [1.0, 1.0, 0.0],     # off the +x +y edge
                  [0.3, 0.0, 0.1],     # inside, nearest the +x face
                  [0.4, 0.1, -0.2]])   # exactly on the +x face
    result = cg.box_surface(SIZE, q)
    np.testing.assert_allclose(result.points, [[0, 0, 1.0], [0.4, 0.6, 0], [0.4, 0, 0.1],
                                               [0.4, 0.1, -0.2]], atol=1e-12)
    edge = -np.array([0.6, 0.4, 0.0]) / np.hypot(0.6, 0.4)
    np.testing.assert_allclose(result.inward_normals,
                               [[0, 0, -1], edge, [-1, 0, 0], [-1, 0, 0]], atol=1e-12)
    np.testing.assert_allclose(result.signed_distances, [4.0, np.hypot(0.6, 0.4), -0.1, 0.0],
                               atol=1e-12)


def test_cylinder_side_cap_rim_and_axis():
    q = np.array([[2.0, 0.0, 0.1],     # beside the side
                  [0.1, 0.2, 3.0],     # above the top cap
                  [0.0, 0.0, -0.65],   # on the axis, inside, near the bottom cap
                  [1.0, 0.0, 1.0]])    # off the top rim
    result = cg.cylinder_surface(R, L, q)
    np.testing.assert_allclose(result.points[:3], [[R, 0, 0.1], [0.1, 0.2, H], [0, 0, -H]],
                               atol=1e-12)
    np.testing.assert_allclose(result.inward_normals[:3], [[-1, 0, 0], [0, 0, -1], [0, 0, 1]],
                               atol=1e-12)
    np.testing.assert_allclose(result.points[3], [R, 0, H], atol=1e-12)
    rim = -np.array([0.4, 0.0, 0.3]) / 0.5
    np.testing.assert_allclose(result.inward_normals[3], rim, atol=1e-12)


def test_cone_base_slant_and_apex():
    q = np.array([[0.1, 0.0, -3.0],    # below the base
                  [0.0, 0.0, 3.0],     # above the apex
                  [0.0, 0.0, -0.6]])   # on the axis just above the base
    result = cg.cone_surface(R, L, q)
    np.testing.assert_allclose(result.points, [[0.1, 0, -H], [0, 0, H], [0, 0, -H]], atol=1e-12)
    np.testing.assert_allclose(result.inward_normals, [[0, 0, 1], [0, 0, -1], [0, 0, 1]],
                               atol=1e-12)
    # Beside the slant, mid-height: the inward normal is the slant's.
    side = cg.cone_surface(R, L, np.array([[0.0, 2.0, 0.0]]))
    np.testing.assert_allclose(side.inward_normals[0], [0.0, -SLANT[0], -SLANT[1]], atol=1e-12)


def test_sphere_centre_gets_a_normal_anyway():
    result = cg.sphere_surface(R, np.zeros((1, 3)))
    np.testing.assert_allclose(np.linalg.norm(result.inward_normals), 1.0)
    assert result.signed_distances[0] == pytest.approx(-R)


@pytest.mark.parametrize("kind", SHAPES)
def test_world_frame_results_follow_the_pose(kind):
    dimensions, local_surface = SHAPES[kind]
    pose = np.eye(4)
    pose[:3, :3] = Rotation.random(random_state=8).as_matrix()
    pose[:3, 3] = (1.0, 2.0, -3.0)
    q_local = queries(9, n=50)
    q_world = q_local @ pose[:3, :3].T + pose[:3, 3]
    local = local_surface(q_local)
    world = cg.primitive_surface(kind, dimensions, pose, q_world)
    rotation, origin = pose[:3, :3], pose[:3, 3]
    np.testing.assert_allclose(world.points, local.points @ rotation.T + origin, atol=1e-12)
    np.testing.assert_allclose(world.inward_normals, local.inward_normals @ rotation.T, atol=1e-12)
    np.testing.assert_allclose(world.signed_distances, local.signed_distances, atol=1e-12)


def test_bad_arguments_raise():
    with pytest.raises(ValueError):
        cg.sphere_surface(-1.0, np.zeros((1, 3)))
    with pytest.raises(ValueError):
        cg.box_surface((1.0, 1.0), np.zeros((1, 3)))
    with pytest.raises(ValueError):
        cg.cone_surface(1.0, 1.0, np.zeros(3))
    with pytest.raises(ValueError):
        cg.primitive_surface("mesh", (), np.eye(4), np.zeros((1, 3)))
