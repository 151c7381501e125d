"""The paper's benchmark, for any task: both methods on generated scenes or on scene files, planned and
simulated, one record a run.

For each clutter level, ``count`` scenes of a scene family are generated from ``scene_seed`` (the same
scenes for both methods), or every scene file in a folder is read (``scenes``); every (scene, method)
run plans with the given planning ``seed`` and time limit (and ``max_iterations``), simulates the plan
with the beads, and appends one JSON line to the run file: written whole and flushed to disk before the
next, so an interrupted benchmark resumes where it stopped (finished runs are not repeated; a
half-written last line is dropped). Runs are spread over the worker processes of this machine or over
a Ray cluster (:mod:`cmaplan.executors`); a run whose worker dies is run once more, then recorded as an
error. A task given as a file (or a shipped task without a default scene) replaces the scenes' own task
in every run: a variant of a task (another demonstration, say) on the same scenes. Afterwards
``report.write_report`` turns the run file into Fig. 5 and Table I.

A run carries its scene's text to the worker; the files the scene names (a task file, the task's
demonstration, a robot's URDF) and a replacing task file are read by the worker at the same absolute
paths, so on a cluster they live on storage every node mounts at the same place (or in the installed
package: the shipped tasks, demonstrations and robots)."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from . import report
from .executors import Executor, Lost, make_executor
from .files import exclusive_lock, write_atomically, write_json_atomically
from .generate import DEFAULT_FAMILY, FAMILIES, LEVELS, generate_scenes, scene_name
from .limits import MAX_SCENE_COUNT, MAX_SEED, check_max_iterations, check_time_limit
from .planning import METHODS
from .progress import Progress
from .records import ERROR_STATUS, check_record, load_records, new_record, plan_fields, simulation_fields
from .scene import is_shipped_robot

#: The ``family`` of runs on scene files, and the ``level`` of scene files directly in the folder.
FILES_FAMILY = "files"
CUSTOM_LEVEL = "custom"
#: The task benchmarked on generated scenes when none is given.
DEFAULT_TASK = "pour"


@dataclass(frozen=True)
class Run:
    """One benchmark run: a scene (as YAML text) and a method."""

    key: str
    task: str  # the name of the task performed
    level: str
    scene_index: int
    scene_name: str
    scene_yaml: str
    method: str
    seed: int
    time_limit: float
    family: str = DEFAULT_FAMILY  # the scene family, FILES_FAMILY for a scene file
    scene_file: str | None = None  # the scene file read (None: a generated scene)
    base_dir: str | None = None  # the folder the scene's relative paths start from
    task_file: str | None = None  # the task replacing the scene's: a shipped name or a file's path
    max_iterations: int | None = None  # the planner's iteration limit (None: the settings' default)


@dataclass
class BenchmarkConfig:
    """What to run. The defaults are the paper's: 3 levels x 25 scenes x both methods.

    ``task`` is a shipped task (``pour``, ``scoop``) or a task file. On generated scenes (``scenes`` None)
    it defaults to ``pour``; a shipped task with a default scene is generated from that scene, another
    task (a file) replaces the task of the scenes generated for the shipped task with the same tool and
    target. On scene files (``scenes``: a folder, read recursively) each scene's own task runs unless
    ``task`` is given, which replaces it. ``family`` is the generated scenes' family (see
    :data:`cmaplan.generate.FAMILIES`); ``levels``, ``count``, ``scene_seed`` and ``family`` do not apply
    to scene files.
    """

    task: str | None = None
    levels: Sequence[str] = ("easy", "medium", "hard")
    count: int = 25
    scene_seed: int = 0
    methods: Sequence[str] = METHODS
    seed: int = 0
    time_limit: float = 10.0
    workers: int = field(default_factory=lambda: os.cpu_count() or 1)
    family: str = DEFAULT_FAMILY
    scenes: str | os.PathLike | None = None
    max_iterations: int | None = None
    robot: str | None = None  # replaces every scene's robot: a shipped name or a URDF file's path

    def check(self) -> None:
        """Raise ValueError naming the first setting out of its range (FileNotFoundError for a missing
        task file or scene folder)."""
        if not isinstance(self.family, str) or self.family not in FAMILIES:
            raise ValueError(f"unknown scene family {self.family!r}; expected one of: {', '.join(FAMILIES)}")
        if self.scenes is not None:
            if self.family != DEFAULT_FAMILY:
                raise ValueError("a scene family is for generated scenes, not for scene files")
            scene_files(self.scenes)
        if self.task is not None or self.scenes is None:
            load_benchmark_task(self.task_reference())
        if self.scenes is None:
            generator_task(self.task_reference())
        for name in ("levels", "methods"):
            values = getattr(self, name)
            if isinstance(values, str):
                raise ValueError(f"expected a sequence of {name}, got the string {values!r}")
            repeated = sorted({v for v in values if list(values).count(v) > 1})
            if repeated:  # the same run twice: two records of one key, which the run file rejects
                names = ", ".join(map(repr, repeated))
                raise ValueError(f"expected each of the {name} once, got {names} twice")
        for level in self.levels:
            if level not in LEVELS:
                raise ValueError(f"unknown clutter level {level!r}; expected one of: {', '.join(LEVELS)}")
        for method in self.methods:
            if method not in METHODS:
                raise ValueError(f"unknown method {method!r}; expected one of: {', '.join(METHODS)}")
        if not self.levels or not self.methods:
            raise ValueError("expected at least one level and one method")
        if isinstance(self.count, bool) or not isinstance(self.count, int) or self.count < 1:
            raise ValueError(f"expected a scene count >= 1, got {self.count!r}")
        if self.count > MAX_SCENE_COUNT:
            raise ValueError(f"expected a scene count of at most {MAX_SCENE_COUNT}, got {self.count}")
        for name in ("scene_seed", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
                raise ValueError(f"expected {name} to be an integer in [0, 2**64 - 1], got {value!r}")
        if self.time_limit is None:
            raise ValueError("expected a finite time limit > 0 s, got None")
        check_time_limit(self.time_limit)
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise ValueError(f"expected workers >= 1, got {self.workers!r}")
        check_max_iterations(self.max_iterations)
        if self.robot is not None:
            if not isinstance(self.robot, str) or not self.robot:
                raise ValueError(
                    f"expected a robot: a shipped robot's name or a URDF file's path, got {self.robot!r}"
                )
            if not is_shipped_robot(self.robot) and not Path(self.robot).is_file():
                raise FileNotFoundError(f"robot: no URDF file at {self.robot}")

    def task_reference(self) -> str | None:
        """The task setting as runs take it: a shipped task's name or a task file's absolute path; None
        for scene files that keep their own tasks."""
        if self.task is None:
            return None if self.scenes is not None else DEFAULT_TASK
        if _is_task_name(self.task):
            return self.task
        return str(Path(self.task).resolve())

    def replacing_task(self) -> str | None:
        """The task that replaces the scenes' own in every run (a reference, see :meth:`task_reference`),
        or None."""
        reference = self.task_reference()
        if reference is None or (self.scenes is None and reference in _generator_tasks()):
            return None
        return reference


def _is_task_name(reference: str) -> bool:
    from .task import is_shipped_name

    return is_shipped_name(reference)


def load_benchmark_task(reference: str):
    """A task (:class:`~cmaplan.task.TaskDefinition`) by shipped name or by file path."""
    from .task import load_task, shipped_tasks, task_path

    if not isinstance(reference, str) or not reference:
        raise ValueError(f"expected a task name or a task file, got {reference!r}")
    if _is_task_name(reference):
        if reference not in shipped_tasks():
            raise ValueError(
                f"unknown task {reference!r}; expected a shipped task ({', '.join(shipped_tasks())}) "
                "or a task file (.yaml)"
            )
        return load_task(task_path(reference))
    return load_task(reference)


def _generator_tasks() -> list[str]:
    """The shipped tasks with a default scene to generate scenes from."""
    from .scene import shipped_scenes

    return [name[: -len("_default")] for name in shipped_scenes() if name.endswith("_default")]


def generator_task(reference: str) -> str:
    """The shipped task whose default scene the benchmark's scenes are generated from: the task itself
    when it has one, else the one with the same tool and target (a variant of it)."""
    tasks = _generator_tasks()
    if reference in tasks:
        return reference
    task = load_benchmark_task(reference)
    matches = []
    for name in tasks:
        shipped = load_benchmark_task(name)
        if (shipped.tool.name, shipped.target.name) == (task.tool.name, task.target.name):
            matches.append(name)
    if len(matches) != 1:
        raise ValueError(
            f"task {task.name!r} ({task.tool.name} and {task.target.name}): no scenes to generate for it; "
            f"scenes are generated for {', '.join(tasks)} (a task with the same tool and target as one of "
            "them replaces its task), or give scene files"
        )
    return matches[0]


def scene_files(folder: str | os.PathLike) -> list[Path]:
    """The scene files (``*.yaml``) in a folder and its sub-folders, sorted by their path in it."""
    root = Path(folder)
    if not root.is_dir():
        if not root.exists():
            raise FileNotFoundError(f"scene folder not found: {root}")
        raise ValueError(f"{root}: expected a folder of scene files, got a file")
    files = sorted(
        (p for p in root.rglob("*.yaml") if p.is_file()), key=lambda p: p.relative_to(root).as_posix()
    )
    if not files:
        raise ValueError(f"{root}: expected scene files (*.yaml), found none")
    return files


def scene_file_level(relative: Path) -> str:
    """The level of a scene file: the sub-folder it is in (its first, under the scene folder), or
    :data:`CUSTOM_LEVEL` for a file directly in it."""
    return relative.parts[0] if len(relative.parts) > 1 else CUSTOM_LEVEL


def run_key(task: str, level: str, index: int, method: str, seed: int, family: str | None = None) -> str:
    """The key of a run on a generated scene (the family named unless it is the default)."""
    where = level if family in (None, DEFAULT_FAMILY) else f"{family}/{level}"
    return f"{task}/{where}/{index:02d}/{method}/{seed}"


def file_run_key(task: str, scene: str, method: str, seed: int) -> str:
    """The key of a run on a scene file (``scene``: its path in the scene folder, without ``.yaml``)."""
    return f"{task}/{FILES_FAMILY}/{scene}/{method}/{seed}"


def benchmark_runs(config: BenchmarkConfig) -> list[Run]:
    """Every run of the benchmark: scenes generated (deterministically) or read once for both methods."""
    config.check()
    replacing = config.replacing_task()
    replacement = None if replacing is None else load_benchmark_task(replacing)
    common = dict(
        seed=config.seed,
        time_limit=config.time_limit,
        task_file=replacing,
        max_iterations=config.max_iterations,
    )
    runs = []
    if config.scenes is not None:
        from .problem import scene_task
        from .robot import with_robot
        from .scene import load_scene

        root = Path(config.scenes)
        indices: dict[str, int] = {}
        for path in scene_files(root):
            relative = path.relative_to(root)
            scene = load_scene(path)
            if config.robot is not None:
                scene = with_robot(scene, config.robot)
            task = (replacement or scene_task(scene)).name
            level = scene_file_level(relative)
            index = indices[level] = indices.get(level, -1) + 1
            name = relative.with_suffix("").as_posix()
            for method in config.methods:
                runs.append(
                    Run(
                        key=file_run_key(task, name, method, config.seed),
                        task=task,
                        level=level,
                        scene_index=index,
                        scene_name=name,
                        scene_yaml=scene.to_yaml() if config.robot else path.read_text(encoding="utf-8"),
                        method=method,
                        family=FILES_FAMILY,
                        scene_file=str(path),
                        base_dir=os.path.abspath(path.parent),  # the same from a Ray worker's folder
                        **common,
                    )
                )
        return runs
    base = generator_task(config.task_reference())
    task = replacement.name if replacement is not None else base
    for level in config.levels:
        scenes = generate_scenes(
            level, config.count, config.scene_seed, task=base, family=config.family, robot=config.robot
        )
        for index, scene in enumerate(scenes):
            text = scene.to_yaml()
            for method in config.methods:
                runs.append(
                    Run(
                        key=run_key(task, level, index, method, config.seed, config.family),
                        task=task,
                        level=level,
                        scene_index=index,
                        scene_name=scene_name(level, index, config.family),  # as write_scenes names the file
                        scene_yaml=text,
                        method=method,
                        family=config.family,
                        **common,
                    )
                )
    return runs


def executes(result, method: str) -> bool:
    """Whether a plan is executed: the baseline as far as its IK trace reached (a DMP has no notion of
    failure), the hybrid planner only a solved plan."""
    from .planning import EXECUTES_FAILURES

    return len(result.trajectory) > 1 and (result.solved or method in EXECUTES_FAILURES)


def execute_run(run: Run) -> dict:
    """Plan and simulate one run; the record (never raises for a plan or simulation failure)."""
    from .grasp import GraspError
    from .planning import build_problem, default_planner_settings, plan
    from .simulation import SimulationSettings, simulate

    scene, task = _run_scene_and_task(run)
    record = _new_run_record(run, task)
    try:
        setup = build_problem(scene, task=task)
    except GraspError as error:  # no collision-free grasp of the tool at its start
        record.update(status="invalid_start", message=str(error))
        return record
    except ValueError as error:
        record.update(status="invalid_scene", message=str(error))
        return record
    try:
        settings = default_planner_settings(setup.task)
        settings.threads = 1  # the benchmark's workers share the cores: one planning thread each
        if run.max_iterations is not None:
            settings.max_iterations = run.max_iterations
        result = plan(setup, run.method, seed=run.seed, time_limit=run.time_limit, settings=settings)
        record.update(plan_fields(result))
        if not executes(result, run.method):
            return record
        simulated = simulate(setup, result.trajectory, SimulationSettings(seed=run.seed))
    except Exception as error:  # one broken run is recorded (and retried on resume), not fatal
        record.update(status=ERROR_STATUS, message=f"{type(error).__name__}: {error}")
        return record
    record.update(simulation_fields(simulated))
    return record


def lost_record(run: Run, why: str) -> dict:
    """The record of a run whose worker died twice: status error (run again on resume)."""
    record = _new_run_record(run, _run_scene_and_task(run)[1])
    record.update(status=ERROR_STATUS, message=f"not run: {why}")
    return record


def _run_scene_and_task(run: Run):
    """A run's scene, and the task it performs: the replacing task, which plans, is simulated
    (setup.task) and names the record's task and measure, or else the scene's own."""
    from .problem import scene_task
    from .scene import parse_scene

    scene = parse_scene(run.scene_yaml, source=run.scene_file or run.scene_name, base_dir=run.base_dir)
    return scene, load_benchmark_task(run.task_file) if run.task_file is not None else scene_task(scene)


def _new_run_record(run: Run, task) -> dict:
    return new_record(
        run.key,
        task,
        run.level,
        run.scene_index,
        run.scene_name,
        run.method,
        run.seed,
        family=run.family,
        scene_file=run.scene_file,
    )


# -- the run file ------------------------------------------------------------------------------------


def finished_records(path: Path) -> list[dict]:
    """The records already in a run file (none if it does not exist). A half-written last line and the
    records of runs that raised an error (to be run again) are dropped from the file."""
    if not path.exists():
        return []
    records = load_records(path, allow_partial_tail=True)
    kept = [r for r in records if r["status"] != ERROR_STATUS]
    if records.warnings or len(kept) != len(records) or not _ends_a_line(path):
        # Rewrite the file without them (and with the newline its last record may lack), so that new
        # records start on a line of their own and no key appears twice.
        write_atomically(path, "".join(json.dumps(r) + "\n" for r in kept))
    return kept


def check_settings(path: Path, config: BenchmarkConfig) -> None:
    """Tie a run file to the settings that made it: resuming with other settings would mix runs of
    different scenes or limits under the same keys. Writes ``<runs>.settings.json`` the first time;
    a mismatch, or runs without a settings file, is a ValueError."""
    settings_path = path.with_name(path.name + ".settings.json")
    settings = benchmark_settings(config)
    if settings_path.exists():
        try:
            recorded = json.loads(settings_path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as error:
            raise ValueError(f"{settings_path}: not a settings file ({error})") from None
        if isinstance(recorded, dict):  # a file from before families, scene folders or iteration limits
            before = {"family": DEFAULT_FAMILY, "scenes": None, "max_iterations": None, "robot": None}
            recorded = before | recorded
        if recorded != settings:
            raise ValueError(
                f"{path} holds runs made with other settings ({recorded}; now {settings}): "
                "resume with the same settings or write to another folder"
            )
    elif path.exists() and path.stat().st_size > 0:
        raise ValueError(
            f"{path} holds runs but its settings file {settings_path} is missing, so the settings that "
            "made them are unknown: restore the settings file, or move the run file away to start over"
        )
    else:  # a new run file
        write_json_atomically(settings_path, settings)


def benchmark_settings(config: BenchmarkConfig) -> dict:
    """The settings that change a benchmark's runs, as its settings file keeps them."""
    files = config.scenes is not None
    return {
        "task": config.task_reference(),
        "scene_seed": config.scene_seed,
        "time_limit": config.time_limit,
        "seed": config.seed,
        "family": FILES_FAMILY if files else config.family,
        "scenes": str(Path(config.scenes).resolve()) if files else None,
        "max_iterations": config.max_iterations,
        "robot": None if config.robot is None else _robot_reference(config.robot),
    }


def _robot_reference(robot: str) -> str:
    """A robot as the settings file keeps it: a shipped name, or a URDF file's absolute path."""
    return robot if is_shipped_robot(robot) else str(Path(robot).resolve())


def _ends_a_line(path: Path) -> bool:
    """Whether a file is empty or ends with a newline."""
    with open(path, "rb") as f:
        if f.seek(0, os.SEEK_END) == 0:
            return True
        f.seek(-1, os.SEEK_END)
        return f.read(1) == b"\n"


def append_record(path: Path, record: dict) -> None:
    """Append one record as one line, in one write, flushed to disk."""
    check_record(record)
    line = (json.dumps(record) + "\n").encode()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line)
        os.fsync(fd)
    finally:
        os.close(fd)


# -- running -----------------------------------------------------------------------------------------


def run_benchmark(
    config: BenchmarkConfig,
    path: str | os.PathLike,
    progress: bool = True,
    on_record: Callable[[dict], None] | None = None,
    executor: Executor | None = None,
) -> list[dict]:
    """Run every unfinished run of the benchmark, appending records to ``path``; all records at the end.

    The runs go to ``executor`` (default: ``config.workers`` processes of this machine, see
    :func:`cmaplan.executors.make_executor`), which the caller closes when it gave one.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    runs = benchmark_runs(config)
    with exclusive_lock(path, "another cmaplan bench is writing these run records"):
        if executor is not None:
            return _run_locked(config, path, runs, progress, on_record, executor)
        with make_executor("local", config.workers) as local:
            return _run_locked(config, path, runs, progress, on_record, local)


def _run_locked(
    config: BenchmarkConfig,
    path: Path,
    runs: list[Run],
    progress: bool,
    on_record: Callable[[dict], None] | None,
    executor: Executor,
) -> list[dict]:
    check_settings(path, config)
    done = {record["key"]: record for record in finished_records(path)}
    todo = [run for run in runs if run.key not in done]
    bar = Progress(len(runs), len(runs) - len(todo)) if progress else None
    records = dict(done)
    if len(todo) == 1 and executor.name == "local":
        executor = make_executor("local", 1)  # one run: no worker process to start
    for index, outcome in executor.run(execute_run, todo):
        record = lost_record(todo[index], outcome.message) if isinstance(outcome, Lost) else outcome
        append_record(path, record)
        records[record["key"]] = record
        if on_record is not None:
            on_record(record)
        if bar is not None:
            bar.advance(f"{record['scene']} {record['method']}: {report.delivered(record)} beads")
    order = {run.key: i for i, run in enumerate(runs)}
    return sorted(records.values(), key=lambda r: order.get(r["key"], len(order)))
