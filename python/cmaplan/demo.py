"""``cmaplan demo``: the shipped cluttered pouring scene, planned by both methods.

Loads the scene and the pouring demonstration, plans with the obstacle-aware DMP alone (the paper's
baseline) and with the hybrid planner, validates both timed trajectories independently, prints a
summary and writes the plans and a summary to the report folder.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from . import _core
from .planning import build_problem, plan, result_to_dict
from .scene import load_scene, scene_path


def write_json_atomically(path: Path, data: dict) -> None:
    """Write ``data`` as JSON to ``path`` through a temporary file, so no half-written file remains."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=2)
            f.write("\n")
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def run_demo(seed: int = 0, out: str = "reports/demo", time_limit: float = 10.0) -> int:
    scene_file = scene_path("pour_default")
    setup = build_problem(load_scene(scene_file))
    world = setup.problem.world
    print(f"cmaplan demo: {Path(scene_file).name}: {len(setup.scene.obstacles)} obstacles, seed {seed}")
    summary = {"scene": str(scene_file), "seed": seed, "methods": {}}
    for method in ("dmp", "hybrid"):
        result = plan(setup, method, seed=seed, time_limit=time_limit)
        trajectory = result.trajectory
        checked = None
        if result.solved:
            settings = _core.ValidationSettings(upright_begin=0, upright_end=result.trajectory_handover + 1)
            checked = _core.validate_trajectory(world, trajectory, settings)
        score = result.transition.score
        entry = {
            "status": result.status.label,
            "message": result.message,
            "computation_seconds": round(result.stats["total_seconds"], 4),
            "execution_seconds": round(trajectory.duration, 3) if len(trajectory) else None,
            "score": round(score.score, 4),
            "dtw": round(score.dtw, 3),
            "completion": round(score.completion, 3),
            "valid": None if checked is None else checked.valid,
        }
        summary["methods"][method] = entry
        label = {"dmp": "obstacle-aware DMP", "hybrid": "hybrid planner"}[method]
        line = f"  {label:>20}: {entry['status']:<12} computation {entry['computation_seconds']:.3f} s"
        if result.solved:
            line += f", execution {entry['execution_seconds']:.2f} s, score {entry['score']:.2f}"
            line += ", validated" if checked.valid else f", INVALID: {checked.summary()}"
        else:
            line += f" ({result.message})"
        print(line)
        write_json_atomically(Path(out) / f"plan_{method}.json", result_to_dict(result, method, str(scene_file)))
    write_json_atomically(Path(out) / "summary.json", summary)
    print(f"  plans and summary written to {out}/")
    hybrid = summary["methods"]["hybrid"]
    return 0 if hybrid["status"] == "solved" and hybrid["valid"] else 1
