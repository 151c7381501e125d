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

With --spread the variants share each family x level cell instead of having a cell each: the cell's
--count scenes are the same generated scenes as without it, and scene i names variant
i mod (number of variants) as its task. Every scene of every cell is written under
--out/spread_<task>/scenes/<level>/ and run as one `cmaplan bench --scenes` (which resumes); the table
has a row per cell and one per variant over all cells. Every cell then has its full scene count and
every variant meets every family and level, in the time of one variant.

    python bench/generalisation.py --spread --levels easy medium hard --count 25 \
        --families scattered wall ring canopy beside_tool \
        --variants shipped pour_combined pour_turned pour_sideways --out reports/generalisation
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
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


def spread(
    task: str,
    variants: list[str],
    families: list[str],
    levels: list[str],
    count: int,
    seed: int,
    workers: int,
    out: Path,
) -> Path:
    """Every family x level cell's scenes (the same generated scenes as a cell of its own), scene i
    naming variants[i % len(variants)] as its task, written under out/spread_<task>/scenes/<level>/
    and run as one `cmaplan bench --scenes` (each scene's own task). Returns the results' folder."""
    from cmaplan.generate import write_scenes

    root = out / f"spread_{Path(task).stem}"
    scenes = root / "scenes"
    manifest = root / "variants.json"
    if manifest.exists() and json.loads(manifest.read_text()) != variants:
        raise SystemExit(f"{root} holds scenes spread over other variants ({manifest}): choose another --out")
    root.mkdir(parents=True, exist_ok=True)
    manifest.write_text(json.dumps(variants))
    for family in families:
        for level in levels:
            folder = scenes / level
            if len(list(folder.glob(f"{family}_*.yaml"))) == count:
                continue  # written by an earlier run
            staging = root / "generated.partial"
            shutil.rmtree(staging, ignore_errors=True)
            written = write_scenes(level, count, seed, staging, task=Path(task).stem, family=family)
            folder.mkdir(parents=True, exist_ok=True)
            for index, path in enumerate(written):
                variant = variants[index % len(variants)]
                text, replaced = re.subn(
                    r"(?m)^task: .*$", f"task: {variant_task(task, variant)}", path.read_text()
                )
                if replaced != 1:
                    raise SystemExit(f"{path}: expected one top-level 'task:' line, found {replaced}")
                (folder / f"{family}_{index:03d}.yaml").write_text(text)
            shutil.rmtree(staging)
    results = root / "runs"
    args = ["bench", "--scenes", str(scenes), "--methods", "hybrid", "--out", str(results), "--quiet"]
    args += ["--no-picture", "--workers", str(workers)]
    status = cmaplan(args)
    if status != 0:
        raise SystemExit(f"cmaplan bench failed for {root} (exit {status})")
    return results


def variant_task(task: str, variant: str) -> str:
    """The task a scene names for `variant`: the shipped task's name, or the variant's task file."""
    return task if variant == "shipped" else str(VARIANTS / f"{variant}.yaml")


def spread_family(record: dict) -> str:
    """The family of a --spread run's scene, from its file's name (<family>_<index>.yaml)."""
    return Path(record["scene_file"]).stem.rsplit("_", 1)[0]


def records_of(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "runs.jsonl").read_text().splitlines() if line.strip()]


def summary(records: list[dict]) -> dict:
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
    parser.add_argument(
        "--spread", action="store_true", help="the variants share each cell's scenes (see the module's docs)"
    )
    args = parser.parse_args()
    rows = []
    if args.spread:
        records = records_of(
            spread(
                args.task,
                args.variants,
                args.families,
                args.levels,
                args.count,
                args.scene_seed,
                args.workers,
                args.out,
            )
        )
        for family in args.families:
            for level in args.levels:
                mine = [r for r in records if spread_family(r) == family and r["level"] == level]
                rows.append(("spread", family, level, summary(mine)))
        shipped = Path(args.task).stem
        for variant in args.variants:
            name = shipped if variant == "shipped" else variant
            rows.append((variant, "all", "all", summary([r for r in records if r["task"] == name])))
    else:
        for variant in args.variants:
            task = variant_task(args.task, variant)
            for family in args.families:
                for level in args.levels:
                    folder = cell(task, family, level, args.count, args.scene_seed, args.workers, args.out)
                    s = summary(records_of(folder))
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
