"""Physics validation time per grasp next to planning time per candidate, and the
agreement of analytic force closure with the physics verdict, on the three examples
(seed 0, 60 samples; every grasp replayed).  Prints one table per measure, all measured in
this run:  python benchmarks/bench_physics.py [--samples N] [--top K]"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from gddl_lang.analysis import analyze
from planner.physics.validate import validate_grasp
from planner.plan import plan
from planner.problem.build import build_problem

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = (("mug", "gripper_carry_mug"), ("hot_pan", "gripper_carry_hot_pan"),
            ("spray_bottle", "sdh_spray_with_spray_bottle"))


def force_closure(grasp) -> bool:
    """Analytic force closure: every ForceClosure criterion passed (else epsilon > 0)."""
    fc = [c for c in grasp.criteria if c.criterion == "ForceClosure"]
    if fc:
        return all(c.passed for c in fc)
    return any(c.criterion == "EpsilonQuality" and (c.value or 0) > 0 for c in grasp.criteria)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=60)
    ap.add_argument("--top", type=int, default=0, help="replay only the best K grasps (0: all)")
    args = ap.parse_args()
    cells = {(a, b): 0 for a in (True, False) for b in (True, False)}
    per_example = {}
    print(f"{'example':<14}{'candidates':>11}{'plan s/cand':>13}{'grasps':>8}{'physics s/grasp':>17}"
          f"{'ratio':>8}{'held top 5':>12}{'push ok':>9}")
    for folder, spec in EXAMPLES:
        roots = [str(ROOT / "examples" / folder), str(ROOT / "examples" / "hands")]
        analysis = analyze(roots)
        problem = build_problem(analysis, spec, roots)
        t0 = time.perf_counter()
        result = plan(analysis, spec, samples=args.samples, seed=0, problem=problem)
        per_candidate = (time.perf_counter() - t0) / max(result.candidates, 1)
        grasps = result.grasps[:args.top] if args.top else result.grasps
        t0 = time.perf_counter()
        verdicts = [validate_grasp(problem, g) for g in grasps]
        per_grasp = (time.perf_counter() - t0) / max(len(grasps), 1)
        mine = {key: 0 for key in cells}
        for g, v in zip(grasps, verdicts):
            cells[(force_closure(g), v.held)] += 1
            mine[(force_closure(g), v.held)] += 1
        per_example[folder] = mine
        pushes = [v.joint_push for v in verdicts[:5] if v.joint_push is not None]
        print(f"{folder:<14}{result.candidates:>11}{per_candidate:>13.3f}{len(grasps):>8}{per_grasp:>17.3f}"
              f"{per_grasp / per_candidate:>8.1f}{sum(v.held for v in verdicts[:5]):>10}/5"
              f"{(str(sum(p.direction_ok for p in pushes)) + '/' + str(len(pushes))) if pushes else '-':>9}")
    print("\nanalytic force closure vs physics hold (all replayed grasps)")
    print(f"{'':<22}{'held':>8}{'not held':>10}   per example (held / not held)")
    for fc in (True, False):
        detail = ", ".join(f"{name} {c[(fc, True)]}/{c[(fc, False)]}" for name, c in per_example.items())
        print(f"{'force closure' if fc else 'no force closure':<22}{cells[(fc, True)]:>8}{cells[(fc, False)]:>10}   {detail}")


if __name__ == "__main__":
    main()
