#!/usr/bin/env python3
"""The transition sampler's defaults against the same sampler with some settings changed, on the same
generated scenes.

Plans every scene (``--scenes`` scenes of ``--level`` clutter, scene seed ``--seed``, ``--family``)
with the hybrid planner on ``--threads`` threads (default one), once with the defaults and once per
``--peer`` (settings of ``TransitionSamplerSettings`` given as ``name=value``, the value a Python
literal, ``trace.name=value`` for its ``IkTraceSettings``; several ``name=value`` joined by commas make
one peer), each scene with its own seed and a ``--time-limit`` limit, and prints per configuration:
solved, median, 90th percentile and mean computation time (a miss counts at the limit), the share of
draws without IK or with the arm in collision, and rollouts per second.

Usage: python bench/sampler_ablation.py --peer ik_seed_distance=0 [--family wall] [--scenes 25]
                                        [--seed 9091] [--level hard] [--time-limit 10] [--threads 1]
"""

from __future__ import annotations

import argparse
import ast
import re
import sys

import numpy as np
from cmaplan import _core
from cmaplan.generate import FAMILIES, LEVELS, generate_scenes
from cmaplan.planning import build_problem, default_planner_settings, plan


def parse_peer(text: str) -> dict:
    """``name=value[,name=value...]`` as a dict, each name a TransitionSamplerSettings field or
    ``trace.`` and an IkTraceSettings field."""
    peer = {}
    fields = {name for name in dir(_core.TransitionSamplerSettings) if not name.startswith("_")}
    fields |= {f"trace.{name}" for name in dir(_core.IkTraceSettings) if not name.startswith("_")}
    # Commas inside brackets belong to a value (a list of potential_scales).
    for part in re.split(r",(?![^\[\]]*\])", text):
        name, sep, value = part.partition("=")
        name = name.strip()
        if not sep or name not in fields:
            raise argparse.ArgumentTypeError(
                "expected name=value with a TransitionSamplerSettings field (or trace. and an "
                f"IkTraceSettings field) as the name, got {part!r}"
            )
        try:
            peer[name] = ast.literal_eval(value.strip())
        except (ValueError, SyntaxError) as error:
            raise argparse.ArgumentTypeError(f"{name}: expected a Python literal, got {value!r}") from error
    return peer


def configure(sampler, peer: dict) -> None:
    """Sets the peer's fields on a TransitionSamplerSettings (its trace's through ``trace.``)."""
    trace = sampler.trace
    for name, value in peer.items():
        if name.startswith("trace."):
            setattr(trace, name.removeprefix("trace."), value)
        else:
            setattr(sampler, name, value)
    sampler.trace = trace


def label(peer: dict) -> str:
    return ", ".join(f"{name}={value!r}" for name, value in peer.items()) or "defaults"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--peer", type=parse_peer, action="append", required=True)
    parser.add_argument("--family", default="scattered", choices=tuple(FAMILIES))
    parser.add_argument("--level", default="hard", choices=tuple(LEVELS))
    parser.add_argument("--scenes", type=int, default=25)
    parser.add_argument("--seed", type=int, default=9091, help="scene seed (default 9091)")
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--threads", type=int, default=1, help="planning threads (0: one per core)")
    args = parser.parse_args(argv)
    if args.scenes < 1 or not args.time_limit > 0 or args.threads < 0:
        parser.error("expected --scenes >= 1, --time-limit > 0 and --threads >= 0")
    configurations = [{}, *args.peer]
    rows: list[list] = [[] for _ in configurations]
    for index, scene in enumerate(generate_scenes(args.level, args.scenes, args.seed, family=args.family)):
        setup = build_problem(scene)
        for peer, runs in zip(configurations, rows):
            settings = default_planner_settings(setup.task)
            settings.threads = args.threads
            sampler = settings.sampler
            configure(sampler, peer)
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
        progress = "  ".join(f"{'ok' if r[-1][0] else 'miss'} {r[-1][1]:.2f} s" for r in rows)
        print(f"[{index + 1}/{args.scenes}] {progress}", file=sys.stderr, flush=True)
    print(
        f"sampler_ablation: {args.scenes} {args.level} {args.family} scenes, scene seed {args.seed}, "
        f"{args.threads or 'one per core'} planning thread(s), {args.time_limit:g} s limit"
    )
    for peer, runs in zip(configurations, rows):
        a = np.array(runs, dtype=float)
        seconds, draws = a[:, 1], max(a[:, 2].sum(), 1.0)
        print(
            f"{label(peer)}: solved {int(a[:, 0].sum())}/{len(runs)}, "
            f"median {np.median(seconds):.3f} s, p90 {np.percentile(seconds, 90):.3f} s, "
            f"mean {seconds.mean():.3f} s, "
            f"no IK {a[:, 3].sum() / draws:.1%}, arm in collision {a[:, 4].sum() / draws:.1%}, "
            f"{a[:, 5].sum() / seconds.sum():.0f} rollouts/s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
