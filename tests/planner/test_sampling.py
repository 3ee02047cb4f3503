"""Pose samplers (thesis 5.6): reproducible with a seed, and inside their shapes."""
from __future__ import annotations

import math

import numpy as np
import pytest

from planner.sampling.samplers import SamplerSpec, ValueSpec, sample_approaches, sample_values

from .workspace import spray_problem, verified_wrist

FRAME = np.eye(4)
FRAME[:3, :3] = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])   # turned 90 deg about z
FRAME[:3, 3] = (0.1, -0.2, 0.3)


def rigid(t):
    r = t[:3, :3]
    return np.allclose(r.T @ r, np.eye(3), atol=1e-12) and np.linalg.det(r) > 0


PLANAR = SamplerSpec("planar", ValueSpec("random", -0.02, 0.02), ValueSpec("random", -0.01, 0.03),
                     ValueSpec("random", -0.3, 0.3, angle=True), u=(0.0, 1.0, 0.0), v=(0.0, 0.0, 1.0))
SPHERE = SamplerSpec("sphere", ValueSpec("iterative", -math.pi, math.pi, 8, angle=True),
                     ValueSpec("random", math.radians(45), math.radians(90), angle=True), radius=0.2)
CYLINDER = SamplerSpec("cylinder", ValueSpec("iterative", 0.0, 2 * math.pi, 12, angle=True),
                       ValueSpec("random", -0.02, 0.02), radius=0.15)


@pytest.mark.parametrize("spec", [PLANAR, SPHERE, CYLINDER], ids=["planar", "sphere", "cylinder"])
def test_same_seed_same_poses(spec):
    a = sample_approaches(spec, FRAME, 20, np.random.default_rng(7))
    b = sample_approaches(spec, FRAME, 20, np.random.default_rng(7))
    c = sample_approaches(spec, FRAME, 20, np.random.default_rng(8))
    assert all(np.array_equal(x.placement, y.placement) for x, y in zip(a, b))
    assert not all(np.array_equal(x.placement, y.placement) for x, y in zip(a, c))
    assert all(rigid(x.placement) for x in a)


def test_planar_poses_lie_in_the_plane_and_ranges():
    local = [np.linalg.inv(FRAME) @ s.placement for s in sample_approaches(PLANAR, FRAME, 200, np.random.default_rng(1))]
    for t in local:
        x, y, z = t[:3, 3]
        assert abs(x) < 1e-12                                  # in the plane spanned by y and z
        assert -0.02 <= y <= 0.02 and -0.01 <= z <= 0.03       # v along u = y, w along v = z
        assert t[:3, 2] == pytest.approx((1, 0, 0), abs=1e-12)  # approach along u x v = +x
    rolls = [math.atan2(t[2, 0], t[1, 0]) for t in local]      # x axis turned about the approach
    assert min(rolls) >= -0.3 - 1e-12 and max(rolls) <= 0.3 + 1e-12 and np.ptp(rolls) > 0.4
    s = sample_approaches(PLANAR, FRAME, 1, np.random.default_rng(1))[0]
    assert (s.back, s.forward) == (0.05, 0.0)


def test_sphere_poses_face_the_centre():
    samples = sample_approaches(SPHERE, FRAME, 64, np.random.default_rng(2))
    for s in samples:
        local = np.linalg.inv(FRAME) @ s.placement
        p = local[:3, 3]
        assert np.linalg.norm(p) == pytest.approx(0.2)
        assert local[:3, 2] == pytest.approx(-p / 0.2)             # z points at the centre
        elevation = math.asin(p[2] / 0.2)
        assert math.radians(45) - 1e-9 <= elevation <= math.radians(90) + 1e-9
        assert (s.back, s.forward) == (0.0, pytest.approx(0.2))
    azimuths = sorted({round(s.values[0], 9) for s in samples})
    assert azimuths == pytest.approx(list(np.linspace(-math.pi, math.pi, 8, endpoint=False)))


def test_cylinder_poses_face_the_axis():
    samples = sample_approaches(CYLINDER, FRAME, 24, np.random.default_rng(3))
    for s in samples:
        local = np.linalg.inv(FRAME) @ s.placement
        p = local[:3, 3]
        assert math.hypot(p[0], p[1]) == pytest.approx(0.15) and -0.02 <= p[2] <= 0.02
        assert local[:3, 2] == pytest.approx(-np.array([p[0], p[1], 0]) / 0.15)
        assert local[:3, 1] == pytest.approx((0, 0, 1))            # y along the cylinder axis
    angles = [s.values[0] for s in samples]
    assert angles[:12] == pytest.approx(list(np.arange(12) * math.pi / 6))  # 360 deg: end left out
    assert angles[12:] == pytest.approx(angles[:12])


def test_iterative_members_form_a_grid():
    specs = (ValueSpec("iterative", 0.0, 1.0, 3), ValueSpec("random", 5.0, 6.0), ValueSpec("iterative", -1.0, 1.0, 2))
    values = sample_values(specs, 7, np.random.default_rng(0))
    assert values[:, 0].tolist() == [0.0, 0.5, 1.0, 0.0, 0.5, 1.0, 0.0]     # first fastest, ends included
    assert values[:, 2].tolist() == [-1.0, -1.0, -1.0, 1.0, 1.0, 1.0, -1.0]
    assert np.all((values[:, 1] >= 5.0) & (values[:, 1] <= 6.0))


def test_spray_sampler_centre_is_the_verified_grasp():
    """With v = w = roll = 0 the spray sampler places {grasp} so that the SDH base is at
    the validated pose of examples/URDF_NOTES.md."""
    problem = spray_problem()
    (choice,) = problem.choices
    spec = choice.sampler
    assert spec.kind == "planar"
    assert spec.first.high - spec.first.low <= 0.004 and spec.second.high - spec.second.low <= 0.01
    centred = SamplerSpec("planar", ValueSpec("random", 0, 0), ValueSpec("random", 0, 0), None, spec.u, spec.v)
    (s,) = sample_approaches(centred, choice.approach_frame, 1, np.random.default_rng(0))
    grasp_frame = problem.hand.subconfigurations[choice.main].grasp_frame
    assert s.placement @ np.linalg.inv(grasp_frame) == pytest.approx(verified_wrist(), abs=1e-9)
