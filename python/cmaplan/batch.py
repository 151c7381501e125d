"""Planning many scenes without simulating them: one plan file a scene and an index, on any executor.

``plan_batch(scenes, out)`` plans every scene file with one method, seed and limit, on the worker
processes of this machine or on a Ray cluster (:mod:`cmaplan.executors`). Each plan is written to
``out`` as ``cmaplan plan --out`` writes it (the same format, the scene's absolute path and its
fingerprint, so ``cmaplan simulate`` runs it), at the scene's path under the scenes' common folder
with ``.json`` for ``.yaml``. ``out/index.json`` lists every scene with its plan file, status,
message and times::

    {"format": "cmaplan-plan-batch", "version": 1, "complete": true,
     "method": "hybrid", "seed": 0, "time_limit": 10.0, "max_iterations": null,
     "wall_seconds": 61.2,
     "plans": [{"scene": "/data/scenes/easy/a.yaml", "plan": "easy/a.json", "status": "solved",
                "message": "...", "planning_seconds": 0.21, "seconds": 1.9}, ...]}

``status`` is the planner's (``solved``, ``timeout``, ...), ``invalid_start`` (no grasp of the tool),
``invalid_scene`` (a scene, task or robot file that does not load or make a problem) or ``error``
(the planner raised, or the worker died twice); ``plan`` is null when no plan was made.
``planning_seconds`` is the planner's time, ``seconds`` the task's from reading the scene to the plan
document. A scene's failure is its entry's, never the batch's. Files are written atomically: the plan
files as they arrive, the index at the end (``complete`` false after Ctrl-C, with the scenes planned
so far).

Every scene's text is read here and shipped with its task; what a scene names (its task file, the
task's demonstration, a robot's URDF) is read by the worker at the same absolute path. Plans come
back to this process, which writes them: the workers need no access to ``out``.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .benchmark import Progress, scene_files
from .executors import Executor, Lost, make_executor
from .files import exclusive_lock, write_json_atomically
from .limits import check_max_iterations, check_seed, check_time_limit

INDEX_FORMAT = "cmaplan-plan-batch"
INDEX_VERSION = 1
INDEX_NAME = "index.json"


@dataclass(frozen=True)
class PlanJob:
    """One scene to plan: its file's absolute path and text, and how to plan it."""

    scene_file: str
    scene_yaml: str
    method: str
    seed: int
    time_limit: float | None
    max_iterations: int | None


def plan_scene(job: PlanJob) -> dict:
    """Plan one scene: its index entry, with the plan document under ``"document"`` (None when no plan
    was made). Never raises for the scene's own failure."""
    from .grasp import GraspError
    from .planning import build_problem, default_planner_settings, plan, plan_fingerprint, result_to_dict
    from .problem import resolve_problem
    from .scene import parse_scene

    started = time.perf_counter()
    entry = {"status": "error", "message": "", "planning_seconds": None, "document": None}
    try:
        scene = parse_scene(job.scene_yaml, source=job.scene_file, base_dir=os.path.dirname(job.scene_file))
        problem = resolve_problem(scene)
        setup = build_problem(problem)
    except GraspError as error:  # no collision-free grasp of the tool at its start
        entry.update(status="invalid_start", message=str(error))
    except ValueError as error:
        entry.update(status="invalid_scene", message=str(error))
    else:
        try:
            settings = default_planner_settings(setup.task)
            settings.threads = 1  # the batch's workers share the cores: one planning thread each
            if job.max_iterations is not None:
                settings.max_iterations = job.max_iterations
            result = plan(setup, job.method, seed=job.seed, time_limit=job.time_limit, settings=settings)
            fingerprint = plan_fingerprint(problem.scene, problem.task)
            document = result_to_dict(result, job.method, job.scene_file, fingerprint)
        except Exception as error:  # one broken scene is its entry's error, not the batch's
            entry.update(message=f"{type(error).__name__}: {error}")
        else:
            entry.update(
                status=result.status.label,
                message=result.message,
                planning_seconds=float(result.stats["total_seconds"]),
                document=document,
            )
    entry["seconds"] = time.perf_counter() - started
    return entry


def batch_scenes(paths: Sequence[str | os.PathLike]) -> list[Path]:
    """The scene files of ``paths`` (files, and folders read as ``cmaplan bench --scenes`` reads them),
    absolute, in order; a missing file or a scene given twice is an error."""
    if isinstance(paths, (str, os.PathLike)):
        raise ValueError(f"expected a sequence of scene files, got the single path {str(paths)!r}")
    scenes: list[Path] = []
    for given in paths:
        path = Path(given)
        if path.is_dir():
            scenes.extend(p.absolute() for p in scene_files(path))
        elif path.is_file():
            scenes.append(path.absolute())
        else:
            raise FileNotFoundError(f"scene file not found: {path}")
    if not scenes:
        raise ValueError("expected at least one scene file")
    seen: set[Path] = set()
    for path in scenes:
        if path in seen:
            raise ValueError(f"{path}: the scene is given twice")
        seen.add(path)
    return scenes


def plan_names(scenes: Sequence[Path]) -> list[str]:
    """The plan files' paths in the output folder: each scene's path under the scenes' common folder,
    ``.json`` for its suffix."""
    root = Path(os.path.commonpath([p.parent for p in scenes]))
    return [p.relative_to(root).with_suffix(".json").as_posix() for p in scenes]


def plan_batch(
    scenes: Sequence[str | os.PathLike],
    out: str | os.PathLike,
    method: str = "hybrid",
    seed: int = 0,
    time_limit: float | None = 10.0,
    max_iterations: int | None = None,
    executor: Executor | None = None,
    progress: bool = False,
) -> dict:
    """Plan every scene (see the module docstring) into ``out``; the index written there.

    ``time_limit`` [s] is a finite number > 0, or None for none (then ``max_iterations``, or the
    planner's default of 200000, bounds each plan, and a plan is the same on any machine).
    ``executor`` defaults to the worker processes of this machine, one a core; the caller closes one it
    gave. Bad settings are ValueErrors; a missing scene file is a FileNotFoundError.
    """
    from .planning import METHODS

    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of: {', '.join(METHODS)}")
    seed = check_seed(seed)
    time_limit = check_time_limit(time_limit)
    max_iterations = check_max_iterations(max_iterations)
    paths = batch_scenes(scenes)
    names = plan_names(paths)
    jobs = [
        PlanJob(str(p), p.read_text(encoding="utf-8"), method, seed, time_limit, max_iterations)
        for p in paths
    ]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    index_path = out / INDEX_NAME
    with exclusive_lock(index_path, "another cmaplan plan-batch is writing into this folder"):
        if executor is not None:
            return _plan_locked(jobs, names, out, index_path, executor, progress)
        with make_executor("local", min(os.cpu_count() or 1, len(jobs))) as local:
            return _plan_locked(jobs, names, out, index_path, local, progress)


def _plan_locked(jobs, names, out: Path, index_path: Path, executor: Executor, progress: bool) -> dict:
    first = jobs[0]
    index = {
        "format": INDEX_FORMAT,
        "version": INDEX_VERSION,
        "complete": False,
        "method": first.method,
        "seed": first.seed,
        "time_limit": first.time_limit,
        "max_iterations": first.max_iterations,
        "wall_seconds": 0.0,
        "plans": [],
    }
    entries: dict[int, dict] = {}
    bar = Progress(len(jobs)) if progress else None
    started = time.perf_counter()
    try:
        for i, entry in executor.run(plan_scene, jobs):
            if isinstance(entry, Lost):
                entry = {
                    "status": "error",
                    "message": f"not planned: {entry.message}",
                    "planning_seconds": None,
                }
                entry.update(document=None, seconds=None)
            document = entry.pop("document")
            if document is not None:
                write_json_atomically(out / names[i], document)
            entries[i] = {
                "scene": jobs[i].scene_file,
                "plan": names[i] if document is not None else None,
            } | entry
            if bar is not None:
                bar.advance(f"{Path(jobs[i].scene_file).name}: {entry['status']}")
        index["complete"] = True
    finally:  # after Ctrl-C too: the index of the plans written so far
        index["wall_seconds"] = time.perf_counter() - started
        index["plans"] = [entries[i] for i in sorted(entries)]
        write_json_atomically(index_path, index)
    return index
