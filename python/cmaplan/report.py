"""Benchmark reports: run records turned into the paper's Fig. 5 and Table I (section V-A).

The run records are described in :mod:`cmaplan.records`.

From the records:

- :func:`cumulative_counts`: for each bead count ``b``, the runs that delivered at least ``b`` beads
  (one curve of Fig. 5, bottom row); :func:`plot_fig5` draws them per clutter level.
- :func:`table_one`: per clutter level and method, the mean computation and execution times over the
  runs that delivered at least one bead (Table I), plus the runs that reached the task's success
  threshold and the mean beads delivered; :func:`table_one_markdown`, :func:`write_table_csv`.
- :func:`scene_table_markdown`: each scene's outcome per method; :func:`worst_run`: the run of the
  hybrid planner that delivered fewest beads, pictured again by :func:`cmaplan.rerun.picture_run`.
- :func:`write_report`: all of it into a folder (``cmaplan report RUNS.jsonl --out DIR``).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

from .files import write_atomically
from .generate import LEVELS
from .planning import METHOD_LABELS, METHODS
from .records import RecordError, RunRecords, check_record, load_records

SUMMARY_FORMAT = "cmaplan-report"
SUMMARY_VERSION = 2

#: Line colours of Fig. 5: the baseline orange, the hybrid planner blue.
METHOD_COLOURS = {"dmp": "tab:orange", "hybrid": "tab:blue"}
#: The status of a run that planned.
SOLVED = "solved"
#: The beads of a run when no record says otherwise (the paper's 50).
DEFAULT_BEADS = 50
#: What the success measures count, for the figure and the table.
MEASURE_LABELS = {"in_target": "beads in the target", "in_tool": "beads held by the tool"}
#: How the figure, the table and the summary name the group of runs whose ``level`` is null.
NO_LEVEL = "no level"
#: Size of one panel of Fig. 5 [inches] and the figure's resolution [dots per inch].
PANEL_SIZE = (4.0, 3.2)
DPI = 100

__all__ = [
    "DPI",
    "METHODS",
    "NO_LEVEL",
    "PANEL_SIZE",
    "RecordError",
    "RunRecords",
    "TableRow",
    "bead_total",
    "delivered",
    "check_record",
    "cumulative_counts",
    "group_label",
    "groups_present",
    "level_label",
    "levels_present",
    "load_records",
    "plot_fig5",
    "success_beads",
    "summary",
    "table_one",
    "table_one_markdown",
    "write_report",
    "write_table_csv",
]


# --------------------------------------------------------------------------------------------------
# Fig. 5 and Table I.


def delivered(record: dict) -> int:
    """The beads a run delivered under its task's measure: 0 when it was not simulated."""
    return 0 if record["delivered"] is None else record["delivered"]


def _common(records: Iterable[dict], key: str) -> Any:
    values = sorted({r[key] for r in records})
    if len(values) > 1:
        raise ValueError(f"expected the same {key} in every run, found {values}")
    return values[0] if values else None


def success_beads(records: Iterable[dict]) -> int:
    """The fewest delivered beads that count as success, the same in every run."""
    value = _common(records, "success_beads")
    return DEFAULT_BEADS if value is None else value


def measure(records: Iterable[dict]) -> str:
    """The success measure, the same in every run (``in_target`` when there are none)."""
    return _common(records, "measure") or "in_target"


def bead_total(records: Iterable[dict]) -> int:
    """The beads of a run, the same for every simulated run; :data:`DEFAULT_BEADS` when none was.

    Raises ``ValueError`` when runs disagree: their curves and success rates would not compare.
    """
    totals = sorted({r["beads"]["total"] for r in records if r["beads"] is not None})
    if len(totals) > 1:
        raise ValueError(f"expected the same bead total in every simulated run, found {totals}")
    return totals[0] if totals else DEFAULT_BEADS


def levels_present(records: Iterable[dict]) -> list[str | None]:
    """The levels that have runs: the clutter levels in the order easy, medium, hard, then the other
    groups of scene files in alphabetical order, then ``None`` when some runs have no level."""
    present = {r["level"] for r in records}
    others = sorted(level for level in present if level is not None and level not in LEVELS)
    return [level for level in LEVELS if level in present] + others + ([None] if None in present else [])


def family_of(record: dict) -> str | None:
    """A record's scene family (None for a version 2 record)."""
    return record.get("family")


def groups_present(records: Iterable[dict]) -> list[tuple[str, str | None]]:
    """The (task, family) pairs that have runs: tasks in alphabetical order, each task's families in the
    generator's order, then scene files, then any others alphabetically, then None."""
    from .generate import FAMILIES

    known = [*FAMILIES, "files"]

    def rank(family: str | None) -> tuple:
        if family is None:
            return (2, "")
        return (0, known.index(family)) if family in known else (1, family)

    pairs = {(r["task"], family_of(r)) for r in records}
    return sorted(pairs, key=lambda pair: (pair[0], rank(pair[1])))


def group_label(task: str, family: str | None) -> str:
    """How the figure and the tables name a task and family: ``pour, wall``; the task alone for no family."""
    return task if family is None else f"{task}, {family}"


def _groups(records: Sequence[dict]) -> list[tuple[tuple[str, str | None], list[dict]]]:
    return [
        (pair, [r for r in records if (r["task"], family_of(r)) == pair]) for pair in groups_present(records)
    ]


def level_label(level: str | None) -> str:
    """How the figure, the table and the summary name a level: the runs of no level :data:`NO_LEVEL`."""
    return NO_LEVEL if level is None else level


def _select(records: Iterable[dict], method: str, level: str | None) -> list[dict]:
    return [r for r in records if r["method"] == method and r["level"] == level]


def cumulative_counts(
    records: Iterable[dict], method: str, level: str | None, total: int = DEFAULT_BEADS
) -> np.ndarray:
    """For each bead count ``b`` in ``0..total``, the runs of ``method`` at ``level`` that delivered at
    least ``b`` beads (a run that was not simulated delivered 0).

    Returns
    -------
    numpy.ndarray
        Shape ``(total + 1,)``, integers, non-increasing; element 0 is the number of runs.
    """
    if total < 0:
        raise ValueError(f"expected total >= 0, got {total}")
    poured = np.array([delivered(r) for r in _select(records, method, level)], dtype=np.int64)
    b = np.arange(total + 1)
    return (poured[None, :] >= b[:, None]).sum(axis=1)


@dataclass(frozen=True)
class TableRow:
    """One clutter level and method of Table I (times over the runs that delivered at least one bead), of
    one task and scene family."""

    level: str | None  #: None for the runs of no level
    method: str
    runs: int  #: runs of this method at this level
    solved: int  #: runs whose status is ``solved``
    poured: int  #: runs that delivered at least one bead
    mean_computation_seconds: float | None  #: over the ``poured`` runs; None when there are none
    mean_execution_seconds: float | None  #: over the ``poured`` runs; None when there are none
    success_beads: int  #: the fewest delivered beads that count as success
    successes: int  #: runs that delivered at least ``success_beads`` beads
    mean_beads: float  #: beads delivered, averaged over all ``runs``
    task: str = ""  #: the task the runs performed
    family: str | None = None  #: the scene family of the runs (None: not recorded)
    measure: str = "in_target"  #: the task's success measure

    @property
    def success_rate(self) -> float:
        """The fraction of runs that succeeded."""
        return self.successes / self.runs


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _row(level: str | None, method: str, runs: list[dict], threshold: int, **group) -> TableRow:
    poured = [r for r in runs if delivered(r) >= 1]
    return TableRow(
        level=level,
        method=method,
        runs=len(runs),
        solved=sum(r["status"] == SOLVED for r in runs),
        poured=len(poured),
        mean_computation_seconds=_mean([r["computation_seconds"] for r in poured]),
        mean_execution_seconds=_mean([r["execution_seconds"] for r in poured]),
        success_beads=threshold,
        successes=sum(delivered(r) >= threshold for r in runs),
        mean_beads=float(np.mean([delivered(r) for r in runs])),
        **group,
    )


def table_one(records: Sequence[dict]) -> list[TableRow]:
    """Table I: per task and scene family present (see :func:`groups_present`), one row per level present
    (easy, medium, hard, other groups of scene files, then the runs of no level) and method present at it
    (the obstacle-aware DMP, then the hybrid planner)."""
    rows = []
    for (task, family), group in _groups(records):
        bead_total(group)  # runs of other bead counts do not compare
        threshold, counted = success_beads(group), measure(group)
        for level in levels_present(group):
            for method in METHODS:
                runs = _select(group, method, level)
                if runs:
                    group_fields = {"task": task, "family": family, "measure": counted}
                    rows.append(_row(level, method, runs, threshold, **group_fields))
    return rows


def _cell(value: float | None, digits: int) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def table_one_markdown(rows: Sequence[TableRow], counted: str | None = None) -> str:
    """Table I as a Markdown table: a row per clutter level; the columns of the paper (computation and
    execution times of the obstacle-aware DMP, then of the hybrid planner), then per method the runs
    that delivered at least one bead (of all runs), the runs that reached the success threshold and the
    mean beads delivered (``counted``: the task's measure; the rows' own by default). A method without
    runs at a level, or without a run that delivered, shows "–".

    Rows of more than one task or scene family give a table each, under a bold line naming them.
    """
    pairs = list(dict.fromkeys((row.task, row.family) for row in rows))
    if len(pairs) > 1:
        return "\n".join(
            f"**{group_label(*pair)}**\n\n"
            + _markdown_table([row for row in rows if (row.task, row.family) == pair], counted)
            for pair in pairs
        )
    return _markdown_table(rows, counted)


def _markdown_table(rows: Sequence[TableRow], counted: str | None) -> str:
    counted = counted or (rows[0].measure if rows else "in_target")
    by_key = {(row.level, row.method): row for row in rows}
    thresholds = sorted({row.success_beads for row in rows})
    success = f">= {thresholds[0]} beads" if len(thresholds) == 1 else ">= the success beads"
    columns = ["clutter"]
    times = ("computation (s)", "execution (s)")
    columns += [f"{METHOD_LABELS[m]} {part}" for m in METHODS for part in times]
    for part in ("runs delivering", f"runs {success}", "mean beads"):
        columns += [f"{METHOD_LABELS[m]} {part}" for m in METHODS]
    alignment = "|" + "|".join([":---"] + ["---:"] * (len(columns) - 1)) + "|"
    lines = ["| " + " | ".join(columns) + " |", alignment]
    for level in levels_present([{"level": row.level} for row in rows]):
        found = [by_key.get((level, m)) for m in METHODS]
        cells = [level_label(level)]
        for row in found:
            cells += (
                ["–", "–"]
                if row is None
                else [
                    _cell(row.mean_computation_seconds, 3),
                    _cell(row.mean_execution_seconds, 2),
                ]
            )
        cells += ["–" if row is None else f"{row.poured} / {row.runs}" for row in found]
        cells += ["–" if row is None else f"{row.successes} / {row.runs}" for row in found]
        cells += ["–" if row is None else f"{row.mean_beads:.1f}" for row in found]
        lines.append("| " + " | ".join(cells) + " |")
    label = MEASURE_LABELS[counted]
    caption = (
        f"Table I: mean computation and execution times over the runs with at least one of the {label}; "
        f"success is at least {', '.join(map(str, thresholds))} {label}."
    )
    return caption + "\n\n" + "\n".join(lines) + "\n"


def _csv_fields() -> list[str]:
    return [f.name for f in dataclasses.fields(TableRow)] + ["success_rate"]


def _write_csv(rows: Sequence[TableRow], f: IO[str]) -> None:
    writer = csv.DictWriter(f, fieldnames=_csv_fields(), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        values = dataclasses.asdict(row) | {"success_rate": row.success_rate}
        writer.writerow({k: "" if v is None else v for k, v in values.items()})


def write_table_csv(rows: Sequence[TableRow], path: str | os.PathLike) -> Path:
    """Write Table I as CSV, one row per level and method (an empty cell for a mean with no runs, and for
    the level of the runs of no level)."""
    path = Path(path)
    _write_atomically(path, lambda f: _write_csv(rows, f))
    return path


def summary(records: Sequence[dict]) -> dict:
    """Per task and scene family (``groups``), per level (the runs of no level under :data:`NO_LEVEL`) and
    method: runs, solved runs, mean beads delivered and success rate. With a single task and family, its
    ``task``, ``family``, ``beads``, ``measure``, ``success_beads`` and ``levels`` are also at the top."""
    groups = []
    for (task, family), group in _groups(records):
        levels: dict[str, dict] = {}
        for row in table_one(group):
            levels.setdefault(level_label(row.level), {})[row.method] = {
                "runs": row.runs,
                "solved": row.solved,
                "mean_beads": row.mean_beads,
                "successes": row.successes,
                "success_rate": row.success_rate,
            }
        groups.append(
            {
                "task": task,
                "family": family,
                "beads": bead_total(group),
                "measure": measure(group),
                "success_beads": success_beads(group),
                "levels": levels,
            }
        )
    document = {"format": SUMMARY_FORMAT, "version": SUMMARY_VERSION}
    if len(groups) == 1:
        document |= groups[0]
    return document | {"groups": groups}


def succeeded(record: dict) -> bool:
    """Whether a run delivered at least its task's success count."""
    return record["success_beads"] is not None and delivered(record) >= record["success_beads"]


def _outcome(record: dict | None) -> str:
    if record is None:
        return "–"
    if record["beads"] is None:
        return record["status"]
    mark = "✓" if succeeded(record) else "✗"
    return f"{record['status']}: {delivered(record)} {mark}"


def scene_table_markdown(records: Sequence[dict]) -> str:
    """Every scene's outcome per method (Markdown): the plan's status, the beads delivered and whether
    that is a success (✓) or not (✗); a group of runs (task and family) per table."""
    parts = []
    for (task, family), group in _groups(records):
        methods = [m for m in METHODS if any(r["method"] == m for r in group)]
        by_scene: dict[tuple, dict[str, dict]] = {}
        for record in group:
            scene = (levels_present(group).index(record["level"]), record["scene_index"], record["scene"])
            by_scene.setdefault(scene, {})[record["method"]] = record
        lines = [
            "| clutter | scene | " + " | ".join(METHOD_LABELS[m] for m in methods) + " |",
            "|---|---|" + "---|" * len(methods),
        ]
        for (level_rank, _, scene), runs in sorted(by_scene.items()):
            level = level_label(levels_present(group)[level_rank])
            lines.append(
                f"| {level} | {scene} | " + " | ".join(_outcome(runs.get(m)) for m in methods) + " |"
            )
        label = MEASURE_LABELS[measure(group)]
        caption = (
            f"{group_label(task, family)}: each scene's outcome, the plan's status and the {label} "
            f"(✓: at least {success_beads(group)})"
        )
        parts.append(caption + "\n\n" + "\n".join(lines) + "\n")
    return "\n".join(parts)


def worst_run(records: Sequence[dict]) -> dict | None:
    """The run of the last method (the hybrid planner) that delivered fewest beads: of equal counts, one
    that did not plan before one that did, then the slowest to plan. None without such runs."""
    method = next((m for m in reversed(METHODS) if any(r["method"] == m for r in records)), None)
    runs = [r for r in records if r["method"] == method]
    if not runs:
        return None
    return min(runs, key=lambda r: (delivered(r), r["status"] == SOLVED, -r["computation_seconds"]))


def plot_fig5(records: Sequence[dict], path: str | os.PathLike, total: int | None = None) -> Path:
    """Draw Fig. 5 (bottom row) as a PNG: a panel per clutter level present, the runs with at least
    ``b`` beads delivered over ``b = 0..total``, the obstacle-aware DMP in orange and the hybrid
    planner in blue. Runs of more than one task or scene family give a row of panels each.

    ``total`` defaults to each task's :func:`bead_total`. The figure is ``PANEL_SIZE`` inches per
    panel at ``DPI``; it is written through a temporary file in the same folder.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    groups = _groups(records)
    if not groups:
        raise ValueError(f"expected runs to plot, found none (levels: {', '.join(LEVELS)})")
    columns = max(len(levels_present(group)) for _, group in groups)
    width, height = PANEL_SIZE
    figure = Figure(figsize=(width * columns, height * len(groups)), dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    grid = figure.subplots(len(groups), columns, squeeze=False)
    for row, ((task, family), group) in zip(grid, groups):
        label = MEASURE_LABELS[measure(group)]
        beads_total = bead_total(group) if total is None else total
        levels = levels_present(group)
        for ax in row[len(levels) :]:
            ax.set_visible(False)
        for ax, level in zip(row, levels):
            title = level_label(level)
            if len(groups) > 1:
                title = f"{group_label(task, family)}: {title}"
            _plot_panel(ax, group, level, beads_total, label, title, MaxNLocator)
        row[0].set_ylabel("runs with at least b beads")
    if len(groups) == 1:
        (task, _), group = groups[0]
        beads_total = bead_total(group) if total is None else total
        figure.suptitle(f"{task}: runs with at least b of {beads_total} {MEASURE_LABELS[measure(group)]}")
    else:
        figure.suptitle("runs with at least b beads delivered, per task and scene family")
    path = Path(path)
    _write_atomically(path, lambda f: figure.savefig(f, format="png", dpi=DPI), binary=True)
    return path


def _plot_panel(
    ax, records: Sequence[dict], level: str | None, total: int, label: str, title: str, locator
) -> None:
    """One panel of Fig. 5: the runs of each method at a level with at least b beads delivered."""
    # The runs with at least x beads are constant on (b - 1, b]: each count is held to the left of its b,
    # from x = -1 on, so that the count at b = 0 (all runs) shows as well.
    beads = np.arange(-1, total + 1)
    runs = 0
    for method in METHODS:
        counts = cumulative_counts(records, method, level, total)
        if counts[0] == 0:
            continue
        runs = max(runs, int(counts[0]))
        ax.step(
            beads,
            np.concatenate([counts[:1], counts]),
            where="pre",
            color=METHOD_COLOURS[method],
            label=METHOD_LABELS[method],
        )
    ax.set_title(title)
    ax.set_xlim(-1, total)
    ax.set_ylim(0, runs * 1.05 + 0.5)
    ax.yaxis.set_major_locator(locator(integer=True))
    ax.set_xlabel(f"{label}, b")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize="small")


def write_report(
    records_path: str | os.PathLike,
    out_dir: str | os.PathLike,
    allow_partial_tail: bool = False,
    on_warning: Callable[[str], Any] | None = None,
    pictures: bool = True,
) -> dict[str, Path]:
    """Read a run file and write its report to ``out_dir``: ``fig5.png`` (:func:`plot_fig5`),
    ``table1.md`` (:func:`table_one_markdown`), ``table1.csv`` (:func:`write_table_csv`), ``scenes.md``
    (:func:`scene_table_markdown`), ``worst_run.png`` (the :func:`worst_run` planned and executed
    again, :func:`cmaplan.rerun.picture_run`; with ``pictures``, when its scene can be had again, else a
    warning) and ``summary.json`` (:func:`summary`, plus the run file, the warnings and the worst run's
    key). Runs of several tasks or scene families are reported per task and family.

    Every file is written through a temporary file in ``out_dir``, so none is left half-written.
    ``on_warning`` is called with each of the loader's warnings (a skipped partial last line, by number).

    Returns
    -------
    dict
        ``{"fig5": path, "table1_markdown": path, "table1_csv": path, "scenes": path, "summary": path}``
        and ``"worst_run": path`` when it was pictured.
    """
    records = load_records(records_path, allow_partial_tail=allow_partial_tail)
    for warning in records.warnings if on_warning is not None else ():
        on_warning(warning)
    if not records:
        raise ValueError(f"{records_path}: expected at least one run record, found none")
    out = Path(out_dir)
    rows = table_one(records)
    paths = {
        "fig5": out / "fig5.png",
        "table1_markdown": out / "table1.md",
        "table1_csv": out / "table1.csv",
        "summary": out / "summary.json",
    }
    plot_fig5(records, paths["fig5"])
    markdown = table_one_markdown(rows)
    _write_atomically(paths["table1_markdown"], lambda f: f.write(markdown))
    write_table_csv(rows, paths["table1_csv"])
    paths["scenes"] = out / "scenes.md"
    _write_atomically(paths["scenes"], lambda f: f.write(scene_table_markdown(records)))
    worst = worst_run(records)
    unpictured = None
    if worst is not None and pictures:
        from . import rerun

        try:
            paths["worst_run"] = rerun.picture_run(worst, records_path, out / "worst_run.png")
        except (ValueError, OSError) as error:  # its scene cannot be had again: the report goes on
            unpictured = f"no picture of the worst run ({worst['key']}): {error}"
            if on_warning is not None:
                on_warning(unpictured)
    document = summary(records) | {
        "records": str(records_path),
        "warnings": list(records.warnings),
        "worst_run": None
        if worst is None
        else {
            "key": worst["key"],
            "picture": paths["worst_run"].name if "worst_run" in paths else None,
            "why_no_picture": unpictured,
        },
    }
    _write_atomically(paths["summary"], lambda f: f.write(json.dumps(document, indent=2) + "\n"))
    return paths


def _write_atomically(path: Path, write: Callable[[IO], Any], binary: bool = False) -> None:
    """Call ``write`` on an in-memory file, then write its content to ``path`` atomically."""
    buffer: IO = io.BytesIO() if binary else io.StringIO(newline="")
    write(buffer)
    write_atomically(path, buffer.getvalue())
