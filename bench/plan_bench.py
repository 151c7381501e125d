#!/usr/bin/env python3
"""The hybrid planner against the obstacle-aware DMP baseline on generated scenes (paper section V-A).

For each clutter level (easy, medium, hard) the script generates --scenes scenes with
cmaplan.generate (seeded by --seed), then plans each scene once with the hybrid planner (time limit
--time-limit) and once with the DMP baseline, one after the other in this one process, each plan
seeded with the scene's own seed. Per level and method it prints:

  success   solved runs / runs
  median    median computation time over all runs [s]; a run that timed out counts at the limit
  p90       90th percentile of the same times [s]
  mean ok   mean computation time over the solved runs [s] ("-" when none solved)

Computation time is the planner's own ``stats["total_seconds"]`` (problem construction excluded).
The paper reports 1.19 / 5.08 / 6.91 s (hybrid) and 0.23-0.30 s (DMP rollout) on its machine.

Usage: python bench/plan_bench.py [--scenes 10] [--time-limit 10] [--seed 0] [--levels easy hard] [--json]
                                  [--family scattered|wall|ring|canopy|beside_tool]
                                  [--plan-seed S] [--no-connect] [--paper-peer]
                                  [--threads N] [--threads-peer N]
--plan-seed plans every scene with the same seed (as ``cmaplan bench`` does) instead of its own;
--no-connect turns off the trees grown from the transitions (HybridPlannerSettings.connect_transitions).
--paper-peer also plans every scene with the planner as the paper configured it
(cmaplan.planning.paper_planner_settings: fixed goal bias 0.5, no transition trees, one region draw per
transition, raw D), same seed and limit, as method "paper", and prints its times over today's.
--threads N plans with N transition-sampling threads (HybridPlannerSettings.threads; default 1, 0: one
per core). --threads-peer N also plans every scene with the hybrid planner on N threads, same seed and
limit, as method "hybrid_Nt", and prints its times over the one-thread runs and how many of its plans
are the same plan (the planner's draws do not depend on the thread count; a plan can differ only where
a time limit cut one run's search where the other's went on).
--json prints one JSON object per level (with every run) instead of the table. A progress line per
scene goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
from cmaplan import _core
from cmaplan.demonstrations import demonstration_path, load_demonstration
from cmaplan.generate import FAMILIES, LEVELS, generate_scenes
from cmaplan.planning import METHODS, build_problem, default_planner_settings, paper_planner_settings, plan


def run_level(level: str, args: argparse.Namespace, demonstration) -> dict:
    started = time.perf_counter()
    scenes = generate_scenes(level, args.scenes, args.seed, family=args.family)
    generation = time.perf_counter() - started
    print(f"[{level}] generated {len(scenes)} scenes in {generation:.1f} s", file=sys.stderr, flush=True)
    runs = []
    for index, scene in enumerate(scenes):
        setup = build_problem(scene, demonstration)
        run = {"scene": index, "seed": scene.seed, "obstacles": len(scene.obstacles)}
        seed = scene.seed if args.plan_seed is None else args.plan_seed
        run["seed"] = seed
        paths = {}
        for method in methods(args):
            threads = args.threads
            if method == PAPER:
                planner, settings = "hybrid", paper_planner_settings(setup.task)
            else:
                planner, settings = method, default_planner_settings(setup.task)
                settings.connect_transitions = not args.no_connect
                if method == threaded(args):
                    planner, threads = "hybrid", args.threads_peer
            settings.threads = threads
            result = plan(setup, planner, seed=seed, time_limit=args.time_limit, settings=settings)
            run[method] = {"status": result.status.label, "seconds": float(result.stats["total_seconds"])}
            paths[method] = result.path
        if args.threads_peer is not None:
            one, many = paths["hybrid"], paths[threaded(args)]
            run[threaded(args)]["same_plan"] = bool(one.shape == many.shape and np.array_equal(one, many))
        runs.append(run)
        outcome = "  ".join(f"{m} {run[m]['status']} {run[m]['seconds']:.2f} s" for m in methods(args))
        print(
            f"[{level} {index + 1}/{len(scenes)}] {run['obstacles']} obstacles: {outcome}",
            file=sys.stderr,
            flush=True,
        )
    return {
        "level": level,
        "scenes": len(scenes),
        "seed": args.seed,
        "family": args.family,
        "time_limit": args.time_limit,
        "threads": args.threads,
        "generation_seconds": generation,
        "methods": {m: summarize([r[m] for r in runs], args.time_limit) for m in methods(args)},
        "runs": runs,
    }


#: The planner as the paper configured it (--paper-peer).
PAPER = "paper"


def threaded(args: argparse.Namespace) -> str | None:
    """The name of the --threads-peer runs."""
    return None if args.threads_peer is None else f"hybrid_{args.threads_peer}t"


def methods(args: argparse.Namespace) -> tuple[str, ...]:
    extra = (PAPER,) if args.paper_peer else ()
    if args.threads_peer is not None:
        extra += (threaded(args),)
    return (*METHODS, *extra)


def summarize(runs: list[dict], time_limit: float) -> dict:
    """Success rate and computation times of one method's runs on one level."""
    timeout = _core.PlanStatus.TIMEOUT.label
    solved = _core.PlanStatus.SOLVED.label
    counted = np.array([time_limit if r["status"] == timeout else r["seconds"] for r in runs])
    ok = [r["seconds"] for r in runs if r["status"] == solved]
    same = [r["same_plan"] for r in runs if "same_plan" in r]
    return {
        **({"same_plans": sum(same)} if same else {}),
        "runs": len(runs),
        "solved": len(ok),
        "success_rate": len(ok) / len(runs),
        "median_seconds": float(np.median(counted)),
        "p90_seconds": float(np.percentile(counted, 90)),
        "mean_solved_seconds": float(np.mean(ok)) if ok else None,
        "statuses": {s: sum(r["status"] == s for r in runs) for s in sorted({r["status"] for r in runs})},
    }


def print_table(levels: list[dict]) -> None:
    first = levels[0]
    print(
        f"plan_bench: {first['scenes']} {first['family']} scenes per level, seed {first['seed']}, "
        f"hybrid time limit {first['time_limit']:g} s, {first['threads']} planning thread(s) "
        f"(0: one per core, {_core.planner_threads(_core.HybridPlannerSettings(threads=0))} here)"
    )
    print(
        f"{'level':<8} {'method':<10} {'success':>13} {'median s':>9} {'p90 s':>8} {'mean ok s':>10}"
        "  outcomes"
    )
    for level in levels:
        for method, s in level["methods"].items():
            mean = "-" if s["mean_solved_seconds"] is None else f"{s['mean_solved_seconds']:.3f}"
            outcomes = ", ".join(f"{k} {v}" for k, v in s["statuses"].items())
            success = f"{s['solved']}/{s['runs']} ({100 * s['success_rate']:.0f}%)"
            print(
                f"{level['level']:<8} {method:<10} {success:>13} {s['median_seconds']:>9.3f} "
                f"{s['p90_seconds']:>8.3f} {mean:>10}  {outcomes}"
            )
        if PAPER in level["methods"]:
            paper, ours = level["methods"][PAPER], level["methods"]["hybrid"]
            median = paper["median_seconds"] / ours["median_seconds"]
            p90 = paper["p90_seconds"] / ours["p90_seconds"]
            print(
                f"{level['level']:<8} paper / hybrid: median {median:.2f}x, p90 {p90:.2f}x, "
                f"solved {paper['solved']} vs {ours['solved']}"
            )
        for method, s in level["methods"].items():
            if "same_plans" in s:
                one = level["methods"]["hybrid"]
                median = one["median_seconds"] / s["median_seconds"]
                p90 = one["p90_seconds"] / s["p90_seconds"]
                print(
                    f"{level['level']:<8} hybrid / {method}: median {median:.2f}x, p90 {p90:.2f}x faster; "
                    f"solved {one['solved']} vs {s['solved']}; "
                    f"the same plan in {s['same_plans']} of {s['runs']}"
                )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenes", type=int, default=10, help="scenes per level (default 10)")
    parser.add_argument(
        "--time-limit", type=float, default=10.0, help="hybrid planner time limit [s] (default 10)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the scene generator (default 0)")
    parser.add_argument("--levels", nargs="+", choices=tuple(LEVELS), default=list(LEVELS))
    parser.add_argument(
        "--family", default="scattered", choices=tuple(FAMILIES), help="scene family (default scattered)"
    )
    parser.add_argument(
        "--plan-seed", type=int, help="plan every scene with this seed (default: the scene's)"
    )
    parser.add_argument("--no-connect", action="store_true", help="no trees grown from the transitions")
    parser.add_argument(
        "--paper-peer", action="store_true", help="also plan with the paper's configuration ('paper')"
    )
    parser.add_argument(
        "--threads", type=int, default=1, help="planning threads (default 1; 0: one per core)"
    )
    parser.add_argument(
        "--threads-peer", type=int, help="also plan with the hybrid planner on this many threads"
    )
    parser.add_argument("--json", action="store_true", help="one JSON object per level instead of the table")
    args = parser.parse_args(argv)
    for flag, value in (("--threads", args.threads), ("--threads-peer", args.threads_peer)):
        if value is not None and not 0 <= value <= _core.MAX_SAMPLER_THREADS:
            parser.error(f"{flag} must be 0 to {_core.MAX_SAMPLER_THREADS}, got {value}")
    if args.scenes < 1:
        parser.error(f"--scenes must be >= 1, got {args.scenes}")
    if not args.time_limit > 0:
        parser.error(f"--time-limit must be > 0, got {args.time_limit}")
    demonstration = load_demonstration(demonstration_path("pour"))
    levels = []
    for level in args.levels:
        levels.append(run_level(level, args, demonstration))
        if args.json:
            print(json.dumps(levels[-1]), flush=True)
    if not args.json:
        print_table(levels)
    return 0


if __name__ == "__main__":
    sys.exit(main())
