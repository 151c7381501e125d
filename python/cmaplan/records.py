"""Run records: the file format of a benchmark's runs (``runs.jsonl``), written by
:mod:`cmaplan.benchmark` and :mod:`cmaplan.demo` and read by :mod:`cmaplan.report`.

The benchmark writes one JSON object per run to a JSON Lines file (format ``cmaplan-run``, version 3)::

    {"format": "cmaplan-run", "version": 3, "key": "pour/easy/07/hybrid/0", "task": "pour",
     "level": "easy", "family": "scattered", "scene_index": 7, "scene": "easy_007", "scene_file": null,
     "method": "hybrid", "seed": 0,
     "status": "solved", "message": "...", "computation_seconds": 0.21, "execution_seconds": 8.4,
     "measure": "in_target", "success_beads": 45,
     "beads": {"total": 50, "target": 47, "tool": 1, "elsewhere": 2}, "delivered": 47,
     "contacts": ["water_bottle"], "moved_obstacles": [], "tool_dropped": false,
     "max_tracking_error": 0.012, "simulation_seconds": 3.1,
     "versions": {"cmaplan": "0.1.0", "pybullet": "3.2.7", "python": "3.11.7"}}

``measure`` and ``success_beads`` are the task's success measure (``in_target``: beads delivered into
the target, as poured; ``in_tool``: beads held by the tool, as scooped) and the fewest beads that count
as success; ``delivered`` is the count the measure takes from ``beads``.

``task`` is the name of the task the run performed (a task that replaced the scenes' own, when the
benchmark was given one). ``level`` is a clutter level (easy, medium, hard), another group of scene files
(the folder they are in, or ``custom``), or ``null`` for a run on a single scene of no level (the pouring
scene of ``cmaplan demo``): such runs are grouped under :data:`NO_LEVEL` in the figure, the table and the
summary, after the levels. ``family`` is the scene family of generated scenes (``scattered``, ``wall``,
...), ``files`` for scene files, or ``null``; ``scene_file`` the scene file a run read, or ``null`` for a
generated scene. Runs of more than one task or family are reported per task and family.

Version 2 records (without ``family`` and ``scene_file``) are read as well: their family is ``null``.

``beads``, ``delivered``, ``tool_dropped``, ``max_tracking_error`` and ``execution_seconds`` are ``null``
for a run that was not simulated because it was not solved (``simulation_seconds`` may be ``null`` then
too); such a run delivered 0 beads. A simulated run
has an ``execution_seconds``, and its bead counts add up to ``total``. Times are seconds, never negative.

:func:`load_records` reads the file strictly: every line is one record with exactly the keys above, of
the types above, and no two records share a ``key``. Errors are :class:`RecordError`, a ``ValueError``
naming the file, the line and the key, e.g.
``runs.jsonl:3: key 'seed': expected an integer, found str "0"``.

The keys are listed once, in :data:`KEYS`: they drive the checks (:func:`check_record`) and the
record a run starts from (:func:`new_record`).
"""

from __future__ import annotations

import json
import os
import platform
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from .files import write_atomically
from .limits import MAX_RUN_FILE_BYTES
from .planning import METHODS
from .schema import Key, check_json, check_version, found, json_defaults

RECORD_FORMAT = "cmaplan-run"
RECORD_VERSION = 3
#: The record versions :func:`load_records` reads.
RECORD_VERSIONS = (2, 3)
#: The task success measures a record names (see :class:`cmaplan.task.Success`).
MEASURES = ("in_target", "in_tool")
#: The status of a run that raised (recorded, and run again when a benchmark resumes).
ERROR_STATUS = "error"

__all__ = [
    "ERROR_STATUS",
    "KEYS",
    "RECORD_FORMAT",
    "RECORD_VERSION",
    "RECORD_VERSIONS",
    "RecordError",
    "RunRecords",
    "check_record",
    "load_records",
    "new_record",
    "plan_fields",
    "simulation_fields",
    "write_records",
]


class RecordError(ValueError):
    """A run record that breaks the format: the message names the file, the line and the key."""


class RunRecords(list):
    """The records of a run file, in file order, and the warnings raised while reading it.

    A plain ``list`` of record dicts with one more attribute, ``warnings``: a tuple of messages (a
    skipped partial last line).
    """

    def __init__(self, records: Iterable[dict] = (), warnings: Sequence[str] = ()):
        super().__init__(records)
        self.warnings = tuple(warnings)


#: The keys of a record, in the order they are written; their defaults make a run's record before
#: anything ran (status error, nothing simulated).
KEYS = (
    Key("format", "string", constant=RECORD_FORMAT, default=RECORD_FORMAT),
    Key("version", "integer", default=RECORD_VERSION),
    Key("key", "string"),
    Key("task", "string"),
    Key("level", "string", nullable=True, non_empty=True),
    Key("family", "string", nullable=True, non_empty=True, default=None),
    Key("scene_index", "integer", minimum=0),
    Key("scene", "string"),
    Key("scene_file", "string", nullable=True, non_empty=True, default=None),
    Key("method", "string", choices=METHODS),
    Key("seed", "integer"),
    Key("status", "string", default=ERROR_STATUS),
    Key("message", "string", default=""),
    Key("computation_seconds", "number", minimum=0, default=0.0),
    Key("execution_seconds", "number", nullable=True, minimum=0, default=None),
    Key("measure", "string", choices=MEASURES),
    Key("success_beads", "integer", minimum=0),
    Key("beads", "object", nullable=True, default=None),
    Key("delivered", "integer", nullable=True, minimum=0, default=None),
    Key("contacts", "strings", default=[]),
    Key("moved_obstacles", "strings", default=[]),
    Key("tool_dropped", "boolean", nullable=True, default=None),
    Key("max_tracking_error", "number", nullable=True, minimum=0, default=None),
    Key("simulation_seconds", "number", nullable=True, minimum=0, default=None),
    Key("versions", "string map"),
)
#: The keys version 3 added.
ADDED_IN_3 = ("family", "scene_file")
#: The bead counts of a simulated run.
BEAD_KEYS = tuple(Key(part, "integer", minimum=0) for part in ("total", "target", "tool", "elsewhere"))
#: What only a simulated run has (null when it was not simulated).
SIMULATED = ("execution_seconds", "delivered", "max_tracking_error", "tool_dropped")


def versions() -> dict[str, str]:
    """The versions of cmaplan, pybullet and Python, as a record keeps them."""
    from . import __version__

    try:
        from importlib.metadata import version

        pybullet_version = version("pybullet")
    except Exception:  # pragma: no cover - pybullet installed without metadata
        pybullet_version = "unknown"
    return {"cmaplan": __version__, "pybullet": pybullet_version, "python": platform.python_version()}


def new_record(
    key: str,
    task,
    level: str | None,
    scene_index: int,
    scene: str,
    method: str,
    seed: int,
    family: str | None = None,
    scene_file: str | None = None,
) -> dict:
    """A run record of a task (a :class:`~cmaplan.task.TaskDefinition`) before anything ran: status
    error, nothing simulated."""
    record = {k.name: None for k in KEYS} | json_defaults(KEYS)
    record.update(
        key=key,
        task=task.name,
        level=level,
        family=family,
        scene_index=scene_index,
        scene=scene,
        scene_file=scene_file,
        method=method,
        seed=seed,
        measure=task.success.measure,
        success_beads=task.success.min_beads,
        versions=versions(),
    )
    return record


def plan_fields(result) -> dict:
    """A record's fields from a PlanResult."""
    return {
        "status": result.status.label,
        "message": result.message,
        "computation_seconds": float(result.stats["total_seconds"]),
    }


def simulation_fields(simulated) -> dict:
    """A record's fields from a SimulationResult."""
    return {
        "execution_seconds": simulated.execution_seconds,
        "beads": simulated.beads.to_dict(),
        "delivered": simulated.delivered,
        "contacts": simulated.contacts,
        "moved_obstacles": simulated.moved_obstacles,
        "tool_dropped": simulated.tool_dropped,
        "max_tracking_error": simulated.max_tracking_error,
        "simulation_seconds": simulated.wall_seconds,
    }


def check_record(record: Any) -> None:
    """Raise :class:`RecordError` unless ``record`` is a valid run record (format version 3, or 2)."""
    if not isinstance(record, dict):
        raise RecordError(f"expected a JSON object, found {found(record)}")
    if "version" in record:
        check_version(record["version"], tuple(reversed(RECORD_VERSIONS)), RecordError)
    keys = [k for k in KEYS if record.get("version") != 2 or k.name not in ADDED_IN_3]
    check_json(record, keys, RecordError)
    beads = record["beads"]
    if beads is not None:
        check_json(beads, BEAD_KEYS, RecordError, prefix="beads.")
        placed = beads["target"] + beads["tool"] + beads["elsewhere"]
        if placed != beads["total"]:
            raise RecordError(
                f"key 'beads': expected target + tool + elsewhere = total ({beads['total']}), found {placed}"
            )
    for key in SIMULATED:
        value = record[key]
        if (beads is None) != (value is None):
            expected = "a value for a simulated run" if beads is not None else "null for a run not simulated"
            raise RecordError(f"key '{key}': expected {expected}, found {found(value)}")
    if beads is not None:
        part = "target" if record["measure"] == "in_target" else "tool"
        if record["delivered"] > beads[part]:
            raise RecordError(
                f"key 'delivered': expected at most beads.{part} ({beads[part]}), found {record['delivered']}"
            )


def write_records(path: Path, records: list[dict]) -> None:
    """Write run records as JSON Lines, each checked first, the whole file replaced in one step."""
    for record in records:
        check_record(record)
    write_atomically(path, "".join(json.dumps(record) + "\n" for record in records))


# --------------------------------------------------------------------------------------------------
# Reading a run file.


def _object_without_duplicates(pairs: list[tuple[str, Any]]) -> dict:
    record = {}
    for key, value in pairs:
        if key in record:
            raise RecordError(f"key '{key}' appears twice in one object")
        record[key] = value
    return record


def _reject_constant(name: str) -> None:
    raise RecordError(f"expected finite numbers, found {name}")


def _parse_line(line: bytes) -> Any:
    """The JSON value on one line; ``json.JSONDecodeError`` or ``UnicodeDecodeError`` if it is none."""
    return json.loads(
        line.decode("utf-8"), object_pairs_hook=_object_without_duplicates, parse_constant=_reject_constant
    )


def _read_run_file(path: Path) -> bytes:
    """A run file's bytes; a RecordError for a special file (a device, a pipe) or one larger than
    MAX_RUN_FILE_BYTES, which are never read."""
    if path.exists() and not path.is_dir() and not path.is_file():
        raise RecordError(f"{path}: expected a run file, got a special file (a device, a pipe or a socket)")
    if path.is_file() and path.stat().st_size > MAX_RUN_FILE_BYTES:
        raise RecordError(
            f"{path}: expected a run file of at most {MAX_RUN_FILE_BYTES} bytes, got {path.stat().st_size}"
        )
    return path.read_bytes()


def load_records(path: str | os.PathLike, allow_partial_tail: bool = False) -> RunRecords:
    """Read a run file (JSON Lines, one record per line), strictly.

    Every line must be a valid record (see :func:`check_record`) and no two may share a ``key``.

    Parameters
    ----------
    path
        The run file.
    allow_partial_tail
        Skip a last line that is not valid JSON and has no newline after it: what an interrupted
        benchmark leaves behind. The skipped line is reported in the result's ``warnings``. With
        ``False`` (the default) such a line is an error like any other.

    Returns
    -------
    RunRecords
        The records in file order (a list of dicts) with the ``warnings``.

    Raises
    ------
    RecordError
        ``"FILE:LINE: message"`` for the first line that breaks the format.
    """
    source = str(path)
    data = _read_run_file(Path(path))
    lines = data.split(b"\n")
    if lines[-1] == b"":  # the newline that ends the last line
        lines.pop()
    records: list[dict] = []
    warnings: list[str] = []
    seen: dict[str, int] = {}
    for number, line in enumerate(lines, start=1):
        try:
            try:
                record = _parse_line(line)
            except RecursionError:
                raise RecordError(
                    "expected one JSON object per line, found one nested too deeply to read"
                ) from None
            except (json.JSONDecodeError, UnicodeDecodeError) as error:
                if allow_partial_tail and number == len(lines) and not data.endswith(b"\n"):
                    warnings.append(
                        f"{source}:{number}: skipped a partial last line ({len(line)} bytes, "
                        "no newline, not valid JSON): the benchmark was interrupted"
                    )
                    break
                raise RecordError(f"expected one JSON object per line, found invalid JSON: {error}") from None
            check_record(record)
            if record["key"] in seen:
                first = seen[record["key"]]
                raise RecordError(f"key 'key': duplicate run {record['key']!r}, first on line {first}")
        except RecordError as error:
            raise RecordError(f"{source}:{number}: {error}") from None
        seen[record["key"]] = number
        records.append(record)
    return RunRecords(records, warnings)
