"""Sweeps in lockstep: the digits of a hand close together, one bound computation per
round, with exactly the results of closing them one after the other; and the bounds
do not depend on which fine covers were guessed."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from planner.closing.simulate import Simulator
from planner.closing.sweep import Sweep
from planner.plan import plan
from planner.results.result import to_json

from .workspace import SPRAY_SPEC, analysis_of, spray_problem


def one_by_one(self, sweeps):
    """Each sweep to its end before the next starts, every request answered alone."""
    results = []
    for sweep in sweeps:
        try:
            request = next(sweep)
            while True:
                request = sweep.send(self._answer([request])[0])
        except StopIteration as stop:
            results.append(stop.value)
    return results


def plan_json(**kwargs):
    analysis = analysis_of("spray_bottle")
    data = to_json(plan(analysis, SPRAY_SPEC, samples=24, seed=3, **kwargs))
    timings = data.pop("timings")
    return data, (timings["queries"], timings["objects"])


def test_digits_in_lockstep_close_as_one_by_one(monkeypatch):
    """The SDH's three digits share their bound computations, and the plan (every
    grasp, its joints, stops, contacts and quality, and the FCL work done) is the one
    of closing each digit on its own."""
    rounds = []
    answer = Sweep._answer

    def counted(self, requests):
        rounds.append(len(requests))
        return answer(self, requests)

    monkeypatch.setattr(Sweep, "_answer", counted)
    together = plan_json()
    assert max(rounds) >= 3      # the three digits were answered in one round
    monkeypatch.setattr(Sweep, "run_together", one_by_one)
    alone = plan_json()
    assert together == alone
    assert len(together[0]["grasps"]) == 24


@pytest.mark.parametrize("guess", ["none", "all", "random"])
def test_bounds_do_not_depend_on_the_guessed_fine_covers(guess):
    """Whichever fine covers are taken with the rows, the bounds are those of
    taking the rows first and then the fine covers of the near parts only."""
    rng = np.random.default_rng(11)
    simulator = Simulator(spray_problem())
    obstacles = simulator.objects
    parts = list(range(len(simulator.parts)))
    for trial in range(40):
        poses = [np.eye(4) for _ in parts]
        for pose in poses:
            pose[:3, :3] = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
            pose[:3, 3] = rng.uniform((-0.06, -0.06, 0.15), (0.06, 0.06, 0.35))
        simulator._near[:] = {"none": False, "all": True}.get(guess, rng.random(len(parts)) < 0.5)
        got = simulator._bounds(parts, poses, obstacles)
        rows = simulator._cover_bounds(("test rows",), [(simulator.coarse_centers[i], simulator.coarse_radii[i],
                                                         poses[i]) for i in parts], obstacles)
        near = rows.min(axis=1) <= 0.0
        want = rows.copy()
        for i in np.nonzero(near)[0]:
            fine = simulator._cover_bounds(("test fine", i), [(simulator.cover_centers[i], simulator.cover_radii[i],
                                                               poses[i])], obstacles)[0]
            want[i] = np.maximum(rows[i], fine)
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(simulator._near, near)   # the next guess
