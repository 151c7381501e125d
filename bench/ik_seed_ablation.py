#!/usr/bin/env python3
"""IK seeded from nearby earlier solutions against IK from the start, on the same generated scenes.

Plans every scene of ``--family`` (hard clutter, ``--scenes`` scenes of scene seed ``--seed``) with
the hybrid planner on one thread, once with ``TransitionSamplerSettings.ik_seed_distance`` 0 (every
region draw's IK from the problem's start) and once with the default (from the nearest earlier
collision-free solution within that distance), each scene with its own seed and a 10 s limit, and
prints per setting: solved, median and 90th percentile computation time, the share of draws without
IK or with the arm in collision, and rollouts per second.

Usage: python bench/ik_seed_ablation.py [--family wall] [--scenes 25] [--seed 9091] [--time-limit 10]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from cmaplan import _core
from cmaplan.generate import FAMILIES, generate_scenes
from cmaplan.planning import build_problem, default_planner_settings, plan


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--family", default="scattered", choices=tuple(FAMILIES))
    parser.add_argument("--scenes", type=int, default=25)
    parser.add_argument("--seed", type=int, default=9091, help="scene seed (default 9091)")
    parser.add_argument("--time-limit", type=float, default=10.0)
    args = parser.parse_args(argv)
    if args.scenes < 1 or not args.time_limit > 0:
        parser.error("expected --scenes >= 1 and --time-limit > 0")
    default = _core.TransitionSamplerSettings().ik_seed_distance
    rows: dict[float, list] = {0.0: [], default: []}
    for index, scene in enumerate(generate_scenes("hard", args.scenes, args.seed, family=args.family)):
        setup = build_problem(scene)
        for distance, runs in rows.items():
            settings = default_planner_settings(setup.task)
            settings.threads = 1
            sampler = settings.sampler
            sampler.ik_seed_distance = distance
            settings.sampler = sampler
            result = plan(setup, "hybrid", seed=scene.seed, time_limit=args.time_limit, settings=settings)
            s = result.stats
            runs.append(
                (
                    result.solved,
                    s["total_seconds"],
                    s["transition_draws"],
                    s["transition_no_ik"],
                    s["transition_in_collision"],
                    s["rollouts_tried"],
                )
            )
        progress = {d: r[-1][:2] for d, r in rows.items()}
        print(f"[{index + 1}/{args.scenes}]", progress, file=sys.stderr, flush=True)
    print(f"ik_seed_ablation: {args.scenes} hard {args.family} scenes, seed {args.seed}, one thread")
    for distance, runs in rows.items():
        a = np.array(runs, dtype=float)
        seconds, draws = a[:, 1], a[:, 2].sum()
        print(
            f"ik_seed_distance {distance:g}: solved {int(a[:, 0].sum())}/{len(runs)}, "
            f"median {np.median(seconds):.3f} s, p90 {np.percentile(seconds, 90):.3f} s, "
            f"no IK {a[:, 3].sum() / draws:.1%}, arm in collision {a[:, 4].sum() / draws:.1%}, "
            f"{a[:, 5].sum() / seconds.sum():.0f} rollouts/s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
