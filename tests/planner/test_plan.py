"""End-to-end planning: the spray bottle with the SDH, the mug and the hot pan with the
parallel gripper; reproducibility, workers, progress, cancellation, JSON and the CLI."""
from __future__ import annotations

import json
import shutil

import pytest

from gddl_cli.main import main
from planner.plan import PlanCancelled, PlanError, plan, rank, run_jobs, sample_jobs
from planner.settings import Settings
from planner.results.result import read_json, write_json

from .workspace import SPRAY_SPEC, analysis_of, problem_of, spray_problem, spray_workspace

SAMPLES, SEED = 12, 1


@pytest.fixture(scope="module")
def spray_plan():
    return plan(analysis_of("spray_bottle"), SPRAY_SPEC, samples=SAMPLES, seed=SEED, problem=spray_problem())


def criteria_of(grasp):
    return {(c.task, c.criterion): c for c in grasp.criteria}


def test_spray_bottle_has_a_grasp_passing_every_criterion(spray_plan):
    assert spray_plan.candidates > 0
    best = spray_plan.grasps[0]
    assert best.rank == 1 and best.passed
    assert all(c.passed for c in best.criteria)
    assert any(c.hand_link == "sdh_finger_23_link" and c.object_link == "trigger_link" for c in best.contacts)
    by = criteria_of(best)
    assert by[("spray_task.spray", "RegionUsage(BottleSprayConeRegion: Forbidden)")].value == 0.0
    assert by[("spray_task.spray", "RegionUsage(BottleTriggerRegion: Required)")].value >= 1
    assert by[("spray_task.spray", "JointPush")].passed
    assert by[("spray_task.carry", "ForceClosure")].value > 0
    assert best.choice == "rear_approach_strategy: small_cylindrical_power_grasp + hook_finger_2"


def test_ranking_puts_passing_grasps_first(spray_plan):
    grasps = spray_plan.grasps
    assert [g.rank for g in grasps] == list(range(1, len(grasps) + 1))
    passed = [g.passed for g in grasps]
    assert passed == sorted(passed, reverse=True)
    scores = [g.score for g in grasps if g.passed]
    assert scores == sorted(scores, reverse=True)
    assert spray_plan.timings["hull"] > 0 and spray_plan.timings["collision"] > 0


def test_same_seed_same_plan_with_workers(spray_plan):
    """Two worker processes (spawned, so they rebuild the problem) give the grasps of
    the serial run."""
    parallel = plan(analysis_of("spray_bottle"), SPRAY_SPEC, samples=SAMPLES, seed=SEED, workers=2,
                    problem=spray_problem(), context="spawn")
    assert [g.wrist_pose.tolist() for g in parallel.grasps] == [g.wrist_pose.tolist() for g in spray_plan.grasps]
    assert [g.score for g in parallel.grasps] == [g.score for g in spray_plan.grasps]
    other = plan(analysis_of("spray_bottle"), SPRAY_SPEC, samples=4, seed=SEED + 1, problem=spray_problem())
    assert other.grasps[0].wrist_pose.tolist() not in [g.wrist_pose.tolist() for g in spray_plan.grasps]


def test_run_jobs_in_chunks_gives_the_plan(spray_plan):
    """Chunks of sample jobs run apart (as distributed tasks do) and ranked together give
    the plan's grasps; the failures and counts add up."""
    problem = spray_problem()
    jobs = sample_jobs(problem, SAMPLES, SEED)
    graded, failures, queries = [], [], 0.0
    for chunk in (jobs[:5], jobs[5:]):
        g, f, stats = run_jobs(problem, Settings(), chunk)
        graded += g
        failures += f
        queries += stats["queries"]
    assert [g.wrist_pose.tolist() for g in rank(graded)] == [g.wrist_pose.tolist() for g in spray_plan.grasps]
    assert [g.score for g in rank(graded)] == [g.score for g in spray_plan.grasps]
    assert sorted(f.sample for f in failures) == [f.sample for f in spray_plan.failures]
    assert len(graded) + len(failures) == SAMPLES and queries == spray_plan.timings["queries"]


def test_progress_and_cancellation():
    seen = []
    plan(analysis_of("spray_bottle"), SPRAY_SPEC, samples=3, seed=0, problem=spray_problem(),
         progress=lambda done, total: seen.append((done, total)))
    assert seen == [(1, 3), (2, 3), (3, 3)]
    calls = []

    def cancel():
        calls.append(1)
        return len(calls) > 2

    with pytest.raises(PlanCancelled) as cancelled:
        plan(analysis_of("spray_bottle"), SPRAY_SPEC, samples=10, seed=0, problem=spray_problem(), cancel=cancel)
    assert cancelled.value.partial.candidates <= 2


def test_specification_with_errors_is_refused():
    with pytest.raises(PlanError) as error:
        plan(analysis_of("spray_bottle"), "gripper_spray_with_spray_bottle", samples=2)
    assert [d.code for d in error.value.error.diagnostics] == ["hand-cannot-perform-task"]


def test_json_round_trip(spray_plan, tmp_path):
    write_json(tmp_path / "plan.json", spray_plan)
    data = json.loads((tmp_path / "plan.json").read_text())
    assert data["schema"] == "gddl-plan/1" and data["specification"] == SPRAY_SPEC
    back = read_json(tmp_path / "plan.json")
    assert [g.score for g in back.grasps] == [g.score for g in spray_plan.grasps]


@pytest.mark.parametrize("name,spec,region", [("mug", "mug.gripper_carry_mug", None),
                                              ("hot_pan", "hot_pan.gripper_carry_hot_pan", "PanBodyRegion")])
def test_parallel_gripper_carries_the_other_examples(name, spec, region):
    result = plan(analysis_of(name), spec, samples=16, seed=0, problem=problem_of(name, spec))
    best = result.grasps[0]
    assert best.passed
    assert {c.hand_link for c in best.contacts} >= {"left_finger_link", "right_finger_link"}
    assert criteria_of(best)[(f"{spec.split('.')[0]}.carry_{'mug' if name == 'mug' else 'pan'}_task.carry",
                              "ForceClosure")].passed
    if region:   # the hot body is never touched, the handle is
        assert all(region not in c.regions for c in best.contacts)
        assert all(c.object_link == "handle_link" for c in best.contacts)


def test_cli_plans_writes_and_renders(tmp_path, capsys):
    out, png = tmp_path / "result.json", tmp_path / "grasp.png"
    code = main(["plan", *map(str, spray_workspace()), "--spec", SPRAY_SPEC, "--samples", "6", "--seed", "1",
                 "--out", str(out), "--render", str(png)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "rank" in text and "yes" in text and read_json(out).grasps[0].passed
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_exit_codes(tmp_path, capsys):
    roots = list(map(str, spray_workspace()))
    assert main(["plan", *roots, "--spec", "gripper_spray_with_spray_bottle", "--samples", "2"]) == 2
    assert "hand-cannot-perform-task" in capsys.readouterr().out
    assert main(["plan", *roots, "--spec", "no_such_spec"]) == 2
    assert main(["plan", str(tmp_path / "nope"), "--spec", SPRAY_SPEC]) == 2
    assert main(["plan", *roots, "--spec", SPRAY_SPEC, "--samples", "0"]) == 2
    capsys.readouterr()
    assert main(["plan", *roots, "--spec", SPRAY_SPEC, "--out", str(tmp_path / "no" / "r.json")]) == 2
    assert "no such folder" in capsys.readouterr().err


def test_cli_reports_an_unwritable_output_without_a_traceback(tmp_path, capsys):
    roots = list(map(str, spray_workspace()))
    out = tmp_path / "taken"
    out.mkdir()                     # a folder where the file should go: the write fails
    assert main(["plan", *roots, "--spec", SPRAY_SPEC, "--samples", "1", "--out", str(out)]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_cli_exits_one_when_no_grasp_passes(tmp_path, capsys):
    """A copy of the workspace whose sampler places the hand 40 cm above the bottle."""
    roots = []
    for root in spray_workspace():
        shutil.copytree(root, tmp_path / root.name)
        roots.append(str(tmp_path / root.name))
    samplers = tmp_path / "spray_bottle" / "samplers.gddl"
    text = samplers.read_text(encoding="utf-8")
    samplers.write_text(text.replace("w: RandomValueSampler(-3 mm, 3 mm)", "w: RandomValueSampler(-41 cm, -40 cm)"),
                        encoding="utf-8")
    assert main(["plan", *roots, "--spec", SPRAY_SPEC, "--samples", "2"]) == 1
    assert "0 passing" in capsys.readouterr().out
