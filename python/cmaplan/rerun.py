"""A recorded run planned and executed again, for its picture (``worst_run.png`` of ``cmaplan report``).

A run record names its scene, method and seed, not its plan. :func:`run_of_record` finds the run again
from the benchmark's settings file beside the run file (``runs.jsonl.settings.json``: the scene seed,
the family, the scene folder, the task and the time limit), regenerating its scene as the benchmark did
(the generator draws scenes in order, so the first ``index + 1`` hold it), or from a shipped scene (the
demo's records). :func:`picture_run` plans it with the record's method and seed, executes it in physics
and pictures the end state with the planned tool path drawn and a caption with the record's outcome.
Planning within a time limit can end elsewhere than it did, so the caption gives both counts.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from . import render
from .files import write_atomically


def run_of_record(record: dict, records_path: str | os.PathLike):
    """The :class:`cmaplan.benchmark.Run` a record was made by. Raises ValueError when it cannot be had
    again (no settings file, a scene folder that changed)."""
    from .benchmark import BenchmarkConfig, Run, benchmark_runs
    from .scene import scene_path, shipped_scenes

    settings_path = Path(f"{records_path}.settings.json")
    if settings_path.is_file():
        settings = json.loads(settings_path.read_text(encoding="utf-8"))
        files = settings.get("scenes") is not None
        config = BenchmarkConfig(
            task=settings.get("task"),
            scenes=settings.get("scenes"),
            levels=("easy",) if files else (record["level"],),
            count=1 if files else record["scene_index"] + 1,
            scene_seed=settings.get("scene_seed", 0),
            methods=(record["method"],),
            seed=record["seed"],
            time_limit=settings.get("time_limit", 10.0),
            family=settings.get("family") if not files else "scattered",
            workers=1,
        )
        for run in benchmark_runs(config):
            if run.key == record["key"]:
                return run
        raise ValueError(f"the benchmark's settings ({settings_path}) no longer give the run {record['key']}")
    if record["scene"] in shipped_scenes():
        path = Path(scene_path(record["scene"]))
        return Run(
            key=record["key"],
            task=record["task"],
            level=record["level"],
            scene_index=record["scene_index"],
            scene_name=record["scene"],
            scene_yaml=path.read_text(encoding="utf-8"),
            method=record["method"],
            seed=record["seed"],
            time_limit=10.0,
            scene_file=str(path),
            base_dir=str(path.parent),
        )
    raise ValueError(
        f"its scene {record['scene']!r} is neither a shipped scene nor described by a benchmark settings "
        f"file ({settings_path} is missing)"
    )


def picture_run(record: dict, records_path: str | os.PathLike, out: str | os.PathLike) -> Path:
    """Plan and execute a recorded run again and write a picture of its end state (see the module
    docstring); returns the PNG's path."""
    from .benchmark import executes, load_benchmark_task
    from .planning import build_problem, plan
    from .problem import scene_task
    from .progress import say
    from .scene import parse_scene
    from .simulation import ActionSimulation, SimulationSettings

    run = run_of_record(record, records_path)
    say(f"  planning and executing {run.key} again for its picture")
    scene = parse_scene(run.scene_yaml, source=run.scene_file or run.scene_name, base_dir=run.base_dir)
    task = load_benchmark_task(run.task_file) if run.task_file is not None else scene_task(scene)
    setup = build_problem(scene, task=task)
    result = plan(setup, run.method, seed=run.seed, time_limit=run.time_limit)
    trajectory = result.trajectory
    camera = render.scene_camera(setup.scene)
    with ActionSimulation(setup, SimulationSettings(seed=run.seed), meshes=True) as simulation:
        if executes(result, run.method):
            outcome = str(simulation.execute(trajectory).delivered)
        else:
            simulation.prepare(np.asarray(setup.problem.start))
            outcome = f"{result.status.label}, not executed"
        if len(trajectory) > 1:
            points = np.asarray(setup.robot.tool_poses(np.asarray(trajectory.positions)))[:, :3, 3]
            render.add_plan_path(simulation.p, simulation.client, points, result.trajectory_handover)
        image = render.render(simulation.p, simulation.client, camera)
    recorded = "not executed" if record["beads"] is None else f"{record['delivered']} delivered"
    text = f"worst run {record['key']}: {record['status']}, {recorded} (again: {outcome})"
    return write_atomically(out, render.png_bytes(render.caption_image(image, text)))
