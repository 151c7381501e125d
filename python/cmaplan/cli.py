"""The ``cmaplan`` command line."""

from __future__ import annotations

import argparse
import sys


def _demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    return run_demo(seed=args.seed, out=args.out, time_limit=args.time_limit)


def _plan(args: argparse.Namespace) -> int:
    from .demo import write_json_atomically
    from .planning import build_problem, plan, result_to_dict
    from .scene import load_scene

    setup = build_problem(load_scene(args.scene))
    result = plan(setup, args.method, seed=args.seed, time_limit=args.time_limit)
    stats = result.stats
    print(
        f"cmaplan plan: {args.method}: {result.status.label} in {stats['total_seconds']:.3f} s: {result.message}"
    )
    if args.out:
        from pathlib import Path

        write_json_atomically(Path(args.out), result_to_dict(result, args.method, str(args.scene)))
        print(f"  plan written to {args.out}")
    return 0 if result.solved else 3


def _generate(args: argparse.Namespace) -> int:
    from .generate import write_scenes

    paths = write_scenes(args.level, args.count, args.seed, args.out)
    print(f"cmaplan generate: {len(paths)} {args.level} scenes written to {args.out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cmaplan", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the end-to-end demo on the default scene")
    demo.add_argument("--seed", type=int, default=0, help="seed of every random choice")
    demo.add_argument("--out", default="reports/demo", help="folder for the demo's outputs")
    demo.add_argument("--time-limit", type=float, default=10.0, help="planning time limit [s]")
    demo.set_defaults(run=_demo)
    plan = sub.add_parser("plan", help="plan a scene with the hybrid planner or the DMP baseline")
    plan.add_argument("scene", help="scene file (YAML)")
    plan.add_argument("--method", choices=("hybrid", "dmp"), default="hybrid")
    plan.add_argument("--seed", type=int, default=0, help="seed of every random choice")
    plan.add_argument("--time-limit", type=float, default=10.0, help="planning time limit [s]")
    plan.add_argument("--out", help="write the plan as JSON here")
    plan.set_defaults(run=_plan)
    gen = sub.add_parser("generate", help="write seeded benchmark scenes of a clutter level")
    gen.add_argument("level", choices=("easy", "medium", "hard"))
    gen.add_argument("--count", type=int, default=25, help="scenes to write (the paper uses 25)")
    gen.add_argument("--seed", type=int, default=0, help="seed of every random choice")
    gen.add_argument("--out", required=True, help="output folder")
    gen.set_defaults(run=_generate)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, FileNotFoundError) as error:
        print(f"cmaplan {args.command}: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
