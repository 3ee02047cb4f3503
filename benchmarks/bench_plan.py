"""Planner throughput on the spray bottle with the SDH, against a ceiling measured in the
same run.

Per candidate (a sampled pose that was simulated and evaluated) it prints the time in
forward kinematics, collision checking (distance bounds and FCL) and the grasp wrench
space hull, and the candidates per second achieved.  The ceiling is what a closing
costs at the very least: the hull of the candidate's wrenches plus the minimum number of
collision queries a closing needs, each at the measured cost of one query at a new
configuration (posing the link's FCL object and asking FCL), where the minimum is

* one query per hand collision element that ends within a sweep step of the object
  (each must be checked in its final configuration at least once), and
* per joint group stopped by a contact, ceil(log2(sweep step / tolerance)) queries
  (a bisection that locates the stop to the tolerance).

Each candidate's ceiling is measured right after the candidate itself, so both see the
same machine load.  Then the same samples run with ``--workers`` processes (default 2)
for the speed-up, with the default start method (workers inherit the problem) and with
``spawn`` (each worker analyses the workspace again, a fixed start-up cost); the best of
``--repeats`` runs counts.  Goals: at least half the ceiling on one core; 2 workers at
least 1.7x on two cores.

    python benchmarks/bench_plan.py [--samples 60] [--seed 1] [--workers 2]
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gddl_lang.analysis import analyze  # noqa: E402
from planner import collision as col  # noqa: E402
from planner.criteria import evaluate, grasp_wrenches  # noqa: E402
from planner.plan import plan, sample_jobs  # noqa: E402
from planner.problem import build_problem  # noqa: E402
from planner.quality import wrench_hull  # noqa: E402
from planner.simulate import Simulator  # noqa: E402

SPEC = "sdh_spray_with_spray_bottle"


def workspace() -> list[str]:
    hands = ROOT / "examples" / "hands"
    roots = [ROOT / "examples" / "spray_bottle"] + ([hands] if hands.is_dir() else [])
    return [str(r) for r in roots]


def query_seconds(simulator: Simulator, poses, pairs: int = 20) -> float:
    """Mean seconds of one collision query at a new configuration: posing a hand
    part's FCL object and asking FCL its distance to an object part."""
    every = [(p, poses[p.link] @ p.origin, o.obj) for p in simulator.parts for o in simulator.objects.placed]
    start = time.perf_counter()
    for k in range(pairs):
        part, pose, other = every[(7 * k) % len(every)]
        col.nearest_points(col.collision_object(part.geometry, pose), other)
    return (time.perf_counter() - start) / pairs


def fcl_call_seconds(simulator: Simulator, poses, repetitions: int = 300) -> float:
    """Mean seconds of the FCL distance call alone (objects posed beforehand)."""
    objects = [(col.collision_object(p.geometry, poses[p.link] @ p.origin), o.obj)
               for p in simulator.parts for o in simulator.objects.placed]
    start = time.perf_counter()
    for k in range(repetitions):
        a, b = objects[k % len(objects)]
        col.nearest_points(a, b)
    return (time.perf_counter() - start) / repetitions


def minimum_queries(simulator: Simulator, sim) -> int:
    """The minimum collision queries of one closing (module docstring)."""
    parts = list(range(len(simulator.parts)))
    bounds = simulator.lower_bounds(parts, sim.hand_poses, simulator.objects).min(axis=1)
    near = int(np.sum(bounds <= simulator.step))
    tolerance = simulator.settings.tolerance
    groups = {sim.stops[j] for j in sim.stops if sim.stops[j] is not None}
    return near + len(groups) * math.ceil(math.log2(max(simulator.step / tolerance, 2.0)))


def measure(problem, jobs) -> dict[str, float]:
    """One serial pass: each candidate is simulated and evaluated as ``plan`` does,
    and right after it, its ceiling is measured (its hull built again, a sample of
    posed queries timed), so that both see the same machine load."""
    simulator = Simulator(problem)
    totals = {"candidates": 0, "seconds": 0.0, "kinematics": 0.0, "collision": 0.0, "hull": 0.0,
              "ceiling_hull": 0.0, "ceiling_queries": 0.0, "ceiling": 0.0, "min_queries": 0.0,
              "queries": 0.0, "objects": 0.0, "passed": 0}
    for job in jobs:
        choice = problem.choices[job.choice]
        before = (dict(simulator.timings), dict(simulator.counts))
        t0 = time.perf_counter()
        sim = simulator.simulate(choice, job.approach)
        if not sim.ok or not sim.contacts:
            continue
        e = evaluate(problem, choice, sim, simulator)
        seconds = time.perf_counter() - t0
        totals["candidates"] += 1
        totals["passed"] += e.passed
        totals["seconds"] += seconds
        totals["hull"] += e.hull_seconds
        for key in ("kinematics", "collision"):
            totals[key] += simulator.timings[key] - before[0][key]
        for key in ("queries", "objects"):
            totals[key] += simulator.counts[key] - before[1][key]
        wrenches = grasp_wrenches(problem, sim.contacts)
        t1 = time.perf_counter()
        wrench_hull(wrenches)
        hull = time.perf_counter() - t1
        n = minimum_queries(simulator, sim)
        query = query_seconds(simulator, sim.hand_poses)
        totals["ceiling_hull"] += hull
        totals["ceiling_queries"] += n * query
        totals["min_queries"] += n
        totals["ceiling"] += hull + n * query
    totals["fcl_call"] = fcl_call_seconds(simulator, sim.hand_poses)
    return totals


def best_wall(run, repeats: int) -> float:
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        walls.append(time.perf_counter() - t0)
    return min(walls)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=60)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2, help="runs per timing; the best counts")
    args = parser.parse_args()

    analysis = analyze(workspace())
    problem = build_problem(analysis, SPEC)
    jobs = sample_jobs(problem, args.samples, args.seed)
    plan(analysis, SPEC, samples=4, seed=args.seed, problem=problem)          # warm-up

    m = measure(problem, jobs)
    n = max(m["candidates"], 1)
    per = {k: m[k] / n for k in ("kinematics", "collision", "hull")}
    per["other"] = m["seconds"] / n - sum(per.values())
    print(f"spray bottle + SDH: {args.samples} samples (seed {args.seed}), {m['candidates']} candidates, "
          f"{m['passed']} passing every criterion; cpus: {os.cpu_count()}, load {os.getloadavg()[0]:.2f}")
    print("per candidate (ms): " + ", ".join(f"{k} {1e3 * v:.2f}" for k, v in per.items())
          + f"; total {1e3 * m['seconds'] / n:.2f}")
    print(f"  collision per candidate: {m['queries'] / n:.1f} FCL calls, {m['objects'] / n:.1f} posed FCL objects")
    print(f"ceiling per candidate (ms): hull {1e3 * m['ceiling_hull'] / n:.2f} + {m['min_queries'] / n:.1f} "
          f"queries x {1e6 * m['ceiling_queries'] / max(m['min_queries'], 1):.0f} us (of which the FCL call "
          f"{1e6 * m['fcl_call']:.0f} us) = {1e3 * m['ceiling'] / n:.2f}")
    print(f"candidates/s on one core: achieved {n / m['seconds']:.1f}, ceiling {n / m['ceiling']:.1f}, "
          f"ratio {m['ceiling'] / m['seconds']:.2f} (goal >= 0.5)")

    def serial():
        plan(analysis, SPEC, samples=args.samples, seed=args.seed, problem=problem)

    wall = best_wall(serial, args.repeats)
    for context in (None, "spawn"):
        def parallel(context=context):
            plan(analysis, SPEC, samples=args.samples, seed=args.seed, workers=args.workers,
                 problem=problem, context=context)
        wall_k = best_wall(parallel, args.repeats)
        label = context or "default start method (fork on Linux)"
        print(f"--workers {args.workers} [{label}]: {wall_k:.2f} s vs {wall:.2f} s serial, "
              f"speed-up {wall / wall_k:.2f}x (goal >= 1.7x)")
    check = plan(analysis, SPEC, samples=args.samples, seed=args.seed, workers=args.workers, problem=problem)
    reference = plan(analysis, SPEC, samples=args.samples, seed=args.seed, problem=problem)
    same = [g.wrist_pose.tolist() for g in check.grasps] == [g.wrist_pose.tolist() for g in reference.grasps]
    print(f"same grasps with and without workers: {same}")


if __name__ == "__main__":
    main()
