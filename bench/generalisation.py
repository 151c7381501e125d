#!/usr/bin/env python3
"""The hybrid planner beyond the shipped demonstration and generator: demonstration variants
(bench/variants) x scene families x clutter levels, planned and executed in physics.

Each cell is one `cmaplan bench` run (hybrid planner only) into its own folder under --out, so a cell
that was interrupted resumes; the table printed at the end (and written to --out/table.md) gives per
cell the runs that delivered the task's success count, the invalid starts (no collision-free grasp),
and the computation time's median and 90th percentile.

    python bench/generalisation.py --levels hard --count 10 \
        --families scattered wall ring canopy beside_tool \
        --variants shipped pour_combined pour_turned --out reports/generalisation
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from cmaplan.cli import main as cmaplan

VARIANTS = Path(__file__).resolve().parent / "variants"


def cell(task: str, family: str, level: str, count: int, seed: int, workers: int, out: Path) -> Path:
    folder = out / f"{Path(task).stem}__{family}__{level}"
    args = ["bench", "--task", task, "--family", family, "--levels", level, "--count", str(count)]
    args += [
        "--scene-seed",
        str(seed),
        "--methods",
        "hybrid",
        "--out",
        str(folder),
        "--quiet",
        "--no-picture",
    ]
    args += ["--workers", str(workers)]
    status = cmaplan(args)
    if status != 0:
        raise SystemExit(f"cmaplan bench failed for {folder.name} (exit {status})")
    return folder


def summary(folder: Path) -> dict:
    records = [json.loads(line) for line in (folder / "runs.jsonl").read_text().splitlines() if line.strip()]
    delivered = sum((r.get("delivered") or 0) >= r["success_beads"] for r in records)
    solved = [r for r in records if r["status"] == "solved"]
    times = np.array([r["computation_seconds"] for r in records if r.get("computation_seconds") is not None])
    return {
        "runs": len(records),
        "delivered": delivered,
        "solved": len(solved),
        "solved_delivered": sum((r.get("delivered") or 0) >= r["success_beads"] for r in solved),
        "invalid_start": sum(r["status"] == "invalid_start" for r in records),
        "median": float(np.median(times)) if len(times) else float("nan"),
        "p90": float(np.percentile(times, 90)) if len(times) else float("nan"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="pour", help="pour or scoop: the shipped task and its variants")
    parser.add_argument(
        "--variants", nargs="+", default=["shipped"], help="'shipped' or names in bench/variants"
    )
    parser.add_argument("--families", nargs="+", default=["scattered"])
    parser.add_argument("--levels", nargs="+", default=["hard"])
    parser.add_argument("--count", type=int, default=25)
    parser.add_argument("--scene-seed", type=int, default=9091)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("reports/generalisation"))
    args = parser.parse_args()
    rows = []
    for variant in args.variants:
        task = args.task if variant == "shipped" else str(VARIANTS / f"{variant}.yaml")
        for family in args.families:
            for level in args.levels:
                s = summary(cell(task, family, level, args.count, args.scene_seed, args.workers, args.out))
                rows.append((variant, family, level, s))
                print(variant, family, level, s, flush=True)
    lines = [
        "| demonstration | family | level | delivered | solved (of them delivered) | invalid start "
        "| median s | p90 s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for variant, family, level, s in rows:
        lines.append(
            f"| {variant} | {family} | {level} | {s['delivered']}/{s['runs']} | {s['solved']} "
            f"({s['solved_delivered']}) | {s['invalid_start']} | {s['median']:.2f} | {s['p90']:.2f} |"
        )
    table = "\n".join(lines) + "\n"
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
