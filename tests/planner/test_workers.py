"""Worker processes get the built problem (inherited when forked, pickled when spawned)
and never analyse the workspace again; their plans are the serial plan."""
from __future__ import annotations

import pickle
import shutil

import pytest

from gddl_lang.analysis import analyze
from planner.plan import plan
from planner.problem import Problem, build_problem
from planner.result import to_json

from .workspace import EXAMPLES, SPRAY_SPEC, analysis_of, problem_of

EXAMPLE_SPECS = [("spray_bottle", SPRAY_SPEC), ("mug", "mug.gripper_carry_mug"),
                 ("hot_pan", "hot_pan.gripper_carry_hot_pan")]


def without_timings(result) -> dict:
    data = to_json(result)
    data.pop("timings")
    return data


@pytest.mark.parametrize("name,spec", EXAMPLE_SPECS)
def test_a_pickled_problem_plans_like_the_original(name, spec):
    problem = problem_of(name, spec)
    copy = pickle.loads(pickle.dumps(problem))
    assert isinstance(copy, Problem) and copy is not problem
    original = plan(analysis_of(name), spec, samples=6, seed=0, problem=problem)
    copied = plan(copy.analysis, spec, samples=6, seed=0, problem=copy)
    assert original.candidates > 0
    assert without_timings(copied) == without_timings(original)


@pytest.mark.parametrize("context", ["fork", "spawn"])
def test_workers_give_the_serial_plan_without_the_files(tmp_path, context):
    """The workspace is copied, analysed and its problem built, then the copy is deleted:
    a worker that analysed or read a file again would fail.  Two workers, forked or
    spawned, give exactly the serial plan (grasps, failures, counts)."""
    for folder in ("spray_bottle", "hands"):
        shutil.copytree(EXAMPLES / folder, tmp_path / folder)
    analysis = analyze([tmp_path / "spray_bottle", tmp_path / "hands"])
    problem = build_problem(analysis, SPRAY_SPEC)
    assert isinstance(problem, Problem)
    serial = plan(analysis, SPRAY_SPEC, samples=12, seed=3, problem=problem)
    shutil.rmtree(tmp_path / "spray_bottle")
    shutil.rmtree(tmp_path / "hands")
    parallel = plan(analysis, SPRAY_SPEC, samples=12, seed=3, workers=2, problem=problem, context=context)
    assert serial.candidates > 0
    assert without_timings(parallel) == without_timings(serial)
    assert parallel.timings["queries"] == serial.timings["queries"]
