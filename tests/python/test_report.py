"""Benchmark reports: cumulative bead counts, Table I, the strict run-file loader, Fig. 5, the report folder.

The records are made by hand, so every count and mean below is worked out from them directly.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from cmaplan.render import DMP_COLOUR, PLANNED_COLOUR
from cmaplan.report import (
    DPI,
    PANEL_SIZE,
    RecordError,
    cumulative_counts,
    load_records,
    plot_fig5,
    scene_table_markdown,
    table_one,
    table_one_markdown,
    worst_run,
    write_report,
    write_table_csv,
)
from records import make_record

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run(
    level: str, method: str, scene: int, bowl: int | None, computation: float = 1.0, execution: float = 10.0
) -> dict:
    """A run record; ``bowl=None`` is a run that was not solved and so not simulated."""
    record = make_record(level, method, scene, bowl, computation=computation, execution=execution)
    if bowl is None:
        record["simulation_seconds"] = 0.0
    return record


# easy: the DMP pours 0 (simulated), 10, 45 and 50 beads in four scenes and fails to plan a fifth;
# the hybrid planner pours 44, 49 and 50 beads. hard: only the hybrid planner, 0 and 46 beads.
RECORDS = [
    run("easy", "dmp", 0, 0, computation=0.1, execution=5.0),
    run("easy", "dmp", 1, 10, computation=0.2, execution=40.0),
    run("easy", "dmp", 2, 45, computation=0.3, execution=50.0),
    run("easy", "dmp", 3, 50, computation=0.4, execution=60.0),
    run("easy", "dmp", 4, None, computation=0.5),
    run("easy", "hybrid", 0, 44, computation=1.0, execution=60.0),
    run("easy", "hybrid", 1, 49, computation=2.0, execution=62.0),
    run("easy", "hybrid", 2, 50, computation=6.0, execution=70.0),
    run("hard", "hybrid", 0, None, computation=10.0),
    run("hard", "hybrid", 1, 46, computation=7.0, execution=71.0),
]


def write_lines(path, lines, end="\n"):
    path.write_text("\n".join(lines) + end)
    return path


def write_records(path, records=RECORDS):
    return write_lines(path, [json.dumps(r) for r in records])


# --------------------------------------------------------------------------------------------------
# Cumulative counts (Fig. 5's curves).


def test_cumulative_counts_of_hand_made_runs():
    dmp = cumulative_counts(RECORDS, "dmp", "easy")
    # b = 0: all 5 runs; 1..10: 3 (10, 45, 50); 11..45: 2 (45, 50); 46..50: 1 (50).
    np.testing.assert_array_equal(dmp, [5] + [3] * 10 + [2] * 35 + [1] * 5)
    hybrid = cumulative_counts(RECORDS, "hybrid", "easy")
    # 0..44: 3 (44, 49, 50); 45..49: 2 (49, 50); 50: 1.
    np.testing.assert_array_equal(hybrid, [3] * 45 + [2] * 5 + [1])
    # The unsolved hard run counts as 0 beads poured: it counts at b = 0 only.
    np.testing.assert_array_equal(cumulative_counts(RECORDS, "hybrid", "hard"), [2] + [1] * 46 + [0] * 4)
    assert dmp.shape == (51,)


def test_cumulative_counts_of_absent_runs_and_other_totals():
    np.testing.assert_array_equal(cumulative_counts(RECORDS, "dmp", "hard"), np.zeros(51))
    np.testing.assert_array_equal(cumulative_counts(RECORDS, "dmp", "medium", total=3), [0, 0, 0, 0])
    np.testing.assert_array_equal(cumulative_counts(RECORDS, "dmp", "easy", total=10), [5] + [3] * 10)
    with pytest.raises(ValueError, match="expected total >= 0, got -1"):
        cumulative_counts(RECORDS, "dmp", "easy", total=-1)


# --------------------------------------------------------------------------------------------------
# Table I.


def test_table_one_means_over_runs_that_poured():
    rows = table_one(RECORDS)
    assert [(r.level, r.method) for r in rows] == [("easy", "dmp"), ("easy", "hybrid"), ("hard", "hybrid")]
    dmp, hybrid, hard = rows
    # DMP: the runs with beads in the bowl are scenes 1-3 (scene 0 poured none, scene 4 did not plan).
    assert (dmp.runs, dmp.solved, dmp.poured, dmp.successes) == (5, 4, 3, 2)
    assert dmp.mean_computation_seconds == pytest.approx((0.2 + 0.3 + 0.4) / 3)
    assert dmp.mean_execution_seconds == pytest.approx((40.0 + 50.0 + 60.0) / 3)
    assert dmp.mean_beads == pytest.approx((0 + 10 + 45 + 50 + 0) / 5)
    assert dmp.success_beads == 45
    assert dmp.success_rate == pytest.approx(2 / 5)
    assert (hybrid.runs, hybrid.solved, hybrid.poured, hybrid.successes) == (3, 3, 3, 2)
    assert hybrid.mean_computation_seconds == pytest.approx(3.0)
    assert hybrid.mean_execution_seconds == pytest.approx(64.0)
    assert hybrid.mean_beads == pytest.approx(143 / 3)
    assert (hard.runs, hard.poured, hard.successes) == (2, 1, 1)
    assert hard.mean_computation_seconds == pytest.approx(7.0)  # the unsolved run's 10 s is not counted
    assert hard.mean_execution_seconds == pytest.approx(71.0)
    assert hard.mean_beads == pytest.approx(23.0)


def test_table_one_without_a_run_that_poured():
    (row,) = table_one([run("medium", "dmp", 0, 0), run("medium", "dmp", 1, None)])
    assert (row.runs, row.poured, row.successes, row.mean_beads) == (2, 0, 0, 0.0)
    assert row.mean_computation_seconds is None and row.mean_execution_seconds is None
    text = table_one_markdown([row])
    assert "| medium | – | – | – | – | 0 / 2 | – | 0 / 2 | – | 0.0 | – |" in text


def test_table_one_refuses_mixed_bead_totals():
    other = run("easy", "dmp", 9, 20)
    other["beads"] = {"total": 100, "target": 20, "tool": 80, "elsewhere": 0}
    with pytest.raises(ValueError, match=r"same bead total .* \[50, 100\]"):
        table_one([*RECORDS, other])


def test_markdown_has_a_row_per_level_in_the_papers_columns():
    text = table_one_markdown(table_one(RECORDS))
    lines = [line for line in text.splitlines() if line.startswith("|")]
    header = [cell.strip() for cell in lines[0].strip("|").split("|")]
    assert header[:5] == [
        "clutter",
        "obstacle-aware DMP computation (s)",
        "obstacle-aware DMP execution (s)",
        "hybrid planner computation (s)",
        "hybrid planner execution (s)",
    ]
    assert "obstacle-aware DMP runs >= 45 beads" in header
    assert len(lines) == 4  # header, alignment, easy, hard (no medium runs)
    easy = "| easy | 0.300 | 50.00 | 3.000 | 64.00 | 3 / 5 | 3 / 3 | 2 / 5 | 2 / 3 | 21.0 | 47.7 |"
    assert lines[2] == easy
    assert lines[3] == "| hard | – | – | 7.000 | 71.00 | – | 1 / 2 | – | 1 / 2 | – | 23.0 |"
    assert all(line.count("|") == lines[0].count("|") for line in lines)


def test_csv_has_a_row_per_level_and_method(tmp_path):
    path = write_table_csv(table_one(RECORDS), tmp_path / "table1.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    expected = [("easy", "dmp"), ("easy", "hybrid"), ("hard", "hybrid")]
    assert [(r["level"], r["method"]) for r in rows] == expected
    assert float(rows[0]["mean_computation_seconds"]) == pytest.approx(0.3)
    assert (rows[0]["runs"], rows[0]["poured"], rows[0]["successes"]) == ("5", "3", "2")
    assert float(rows[0]["success_rate"]) == pytest.approx(0.4)


# --------------------------------------------------------------------------------------------------
# The strict loader.


def test_load_records_reads_every_line(tmp_path):
    records = load_records(write_records(tmp_path / "runs.jsonl"))
    assert records == RECORDS
    assert records.warnings == ()


def test_bad_json_mid_file_names_the_line(tmp_path):
    lines = [json.dumps(r) for r in RECORDS[:3]]
    lines[1] = lines[1][:-5]
    path = write_lines(tmp_path / "runs.jsonl", lines)
    with pytest.raises(RecordError, match=r"runs\.jsonl:2: expected one JSON object per line, found invalid"):
        load_records(path)
    # Not the last line: refused even when a partial tail is allowed.
    with pytest.raises(RecordError, match=r"runs\.jsonl:2: "):
        load_records(path, allow_partial_tail=True)


def test_missing_key_names_the_key(tmp_path):
    broken = dict(RECORDS[1])
    del broken["seed"]
    path = write_records(tmp_path / "runs.jsonl", [RECORDS[0], broken])
    with pytest.raises(RecordError, match=r"runs\.jsonl:2: missing key 'seed'"):
        load_records(path)


def test_missing_bead_count_names_the_key(tmp_path):
    broken = run("easy", "dmp", 0, 10)
    del broken["beads"]["tool"]
    with pytest.raises(RecordError, match=r":1: missing key 'beads\.tool'"):
        load_records(write_records(tmp_path / "runs.jsonl", [broken]))


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("seed", "0", "key 'seed': expected an integer, found str \"0\""),
        ("seed", True, "key 'seed': expected an integer, found bool true"),
        ("computation_seconds", None, "key 'computation_seconds': expected a number, found null"),
        ("execution_seconds", "8.4", "key 'execution_seconds': expected a number or null, found str \"8.4\""),
        ("level", "", "key 'level': expected a non-empty string or null, found an empty string"),
        ("family", "", "key 'family': expected a non-empty string or null, found an empty string"),
        ("family", 3, "key 'family': expected a string or null, found int 3"),
        ("scene_file", ["a.yaml"], "key 'scene_file': expected a string or null, found list [\"a.yaml\"]"),
        ("method", "rrt", "key 'method': expected one of dmp, hybrid, found 'rrt'"),
        ("version", 1, "key 'version': expected 3 or 2, found 1"),
        ("version", "3", "key 'version': expected an integer, found str \"3\""),
        ("measure", "in_bowl", "key 'measure': expected one of in_target, in_tool, found 'in_bowl'"),
        ("delivered", None, "key 'delivered': expected a value for a simulated run, found null"),
        ("tool_dropped", 1, "key 'tool_dropped': expected a boolean or null, found int 1"),
        ("moved_obstacles", [3], "key 'moved_obstacles': expected a list of strings, found list [3]"),
        ("beads", [50, 47], "key 'beads': expected an object or null, found list [50, 47]"),
        ("contacts", "bottle", "key 'contacts': expected a list of strings, found str \"bottle\""),
        ("colour", "red", "unknown key 'colour'"),
    ],
)
def test_wrong_type_names_the_key_expected_and_found(tmp_path, key, value, message):
    broken = dict(RECORDS[1], **{key: value})
    path = write_records(tmp_path / "runs.jsonl", [RECORDS[0], broken, RECORDS[2]])
    with pytest.raises(RecordError) as error:
        load_records(path)
    assert str(error.value).startswith(f"{path}:2: {message}")


def test_bead_counts_must_add_up(tmp_path):
    broken = run("easy", "dmp", 0, 10)
    broken["beads"]["target"] = 60
    with pytest.raises(RecordError, match=r"expected target \+ tool \+ elsewhere = total \(50\), found 100"):
        load_records(write_records(tmp_path / "runs.jsonl", [broken]))


def test_delivered_beads_cannot_exceed_those_counted(tmp_path):
    broken = run("easy", "dmp", 0, 10)
    broken["delivered"] = 11
    with pytest.raises(
        RecordError, match=r"key 'delivered': expected at most beads\.target \(10\), found 11"
    ):
        load_records(write_records(tmp_path / "runs.jsonl", [broken]))


def test_nan_is_refused(tmp_path):
    path = write_lines(tmp_path / "runs.jsonl", [json.dumps(RECORDS[0]).replace("0.1", "NaN")])
    with pytest.raises(RecordError, match=r":1: expected finite numbers, found NaN"):
        load_records(path)


def test_duplicate_run_key_is_an_error(tmp_path):
    path = write_records(tmp_path / "runs.jsonl", [RECORDS[0], RECORDS[1], RECORDS[0]])
    message = r":3: key 'key': duplicate run 'pour/easy/00/dmp/0', first on line 1$"
    with pytest.raises(RecordError, match=message):
        load_records(path)


def test_duplicate_key_in_one_object_is_an_error(tmp_path):
    line = json.dumps(RECORDS[0])[:-1] + ', "seed": 1}'
    with pytest.raises(RecordError, match=r":1: key 'seed' appears twice in one object"):
        load_records(write_lines(tmp_path / "runs.jsonl", [line]))


def test_partial_tail_refused_by_default_and_skipped_when_allowed(tmp_path):
    lines = [json.dumps(r) for r in RECORDS[:3]]
    lines.append(json.dumps(RECORDS[3])[:57])  # an interrupted benchmark: half a line, no newline
    path = write_lines(tmp_path / "runs.jsonl", lines, end="")
    with pytest.raises(RecordError, match=r"runs\.jsonl:4: expected one JSON object per line"):
        load_records(path)
    records = load_records(path, allow_partial_tail=True)
    assert records == RECORDS[:3]
    (warning,) = records.warnings
    assert warning.startswith(f"{path}:4: skipped a partial last line (57 bytes")


def test_partial_tail_cut_inside_a_character_is_skipped(tmp_path):
    path = tmp_path / "runs.jsonl"
    path.write_bytes((json.dumps(RECORDS[0]) + "\n").encode() + '{"message": "é'.encode()[:-1])
    assert load_records(path, allow_partial_tail=True) == RECORDS[:1]


def test_complete_last_line_without_newline_is_read(tmp_path):
    path = write_lines(tmp_path / "runs.jsonl", [json.dumps(r) for r in RECORDS[:2]], end="")
    records = load_records(path, allow_partial_tail=True)
    assert records == RECORDS[:2] and records.warnings == ()


def test_invalid_last_line_with_newline_is_not_a_partial_tail(tmp_path):
    lines = [json.dumps(RECORDS[0]), json.dumps(RECORDS[1])[:40]]
    with pytest.raises(RecordError, match=r":2: expected one JSON object per line"):
        load_records(write_lines(tmp_path / "runs.jsonl", lines), allow_partial_tail=True)


# --------------------------------------------------------------------------------------------------
# Fig. 5 and the report folder.


def test_fig5_is_a_png_of_a_panel_per_level(tmp_path):
    from matplotlib.image import imread

    path = plot_fig5(RECORDS, tmp_path / "fig" / "fig5.png")
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = imread(path)
    width, height = PANEL_SIZE
    assert image.shape[:2] == (round(height * DPI), round(2 * width * DPI))  # easy and hard
    for colour in ((1.0, 0.498, 0.055), (0.122, 0.467, 0.706)):  # tab:orange (the DMP), tab:blue (hybrid)
        assert (np.abs(image[..., :3] - colour).max(axis=-1) < 0.02).sum() > 100, colour
    assert [p.name for p in path.parent.iterdir()] == ["fig5.png"]  # no temporary file left behind


def test_fig5_refuses_no_records(tmp_path):
    with pytest.raises(ValueError, match="expected runs to plot, found none"):
        plot_fig5([], tmp_path / "fig5.png")
    assert not (tmp_path / "fig5.png").exists()


def test_write_report_writes_every_file(tmp_path):
    records = write_records(tmp_path / "runs.jsonl", [*RECORDS, run("medium", "dmp", 0, 30)])
    paths = write_report(records, tmp_path / "report")
    assert {name: p.name for name, p in paths.items()} == {
        "fig5": "fig5.png",
        "table1_markdown": "table1.md",
        "table1_csv": "table1.csv",
        "scenes": "scenes.md",
        "summary": "summary.json",
    }  # and no picture of the worst run: these records name no scene that can be had again
    assert sorted(p.name for p in (tmp_path / "report").iterdir()) == sorted(p.name for p in paths.values())
    width, height = PANEL_SIZE
    assert imread_shape(paths["fig5"]) == (round(height * DPI), round(3 * width * DPI))
    rows = [line.split("|")[1].strip() for line in paths["table1_markdown"].read_text().splitlines()[4:]]
    assert rows == ["easy", "medium", "hard"]
    summary = json.loads(paths["summary"].read_text())
    assert summary["success_beads"] == 45 and summary["task"] == "pour" and summary["warnings"] == []
    assert summary["levels"]["easy"]["dmp"] == {
        "runs": 5,
        "solved": 4,
        "mean_beads": 21.0,
        "successes": 2,
        "success_rate": 0.4,
    }
    assert summary["levels"]["hard"].keys() == {"hybrid"}


def test_runs_of_no_level_are_read_and_reported_after_the_levels(tmp_path):
    # A single-scene run (cmaplan demo): level null, grouped under "no level" after easy and hard.
    single = [
        dict(
            run("easy", method, 0, bowl, computation=0.2, execution=seconds),
            key=f"pour/demo/00/{method}/0",
            level=None,
            scene="pour_default",
        )
        for method, bowl, seconds in (("dmp", 12, 3.0), ("hybrid", 48, 8.0))
    ]
    path = write_records(tmp_path / "runs.jsonl", [*RECORDS, *single])
    assert [r["level"] for r in load_records(path)[-2:]] == [None, None]
    rows = table_one(load_records(path))
    assert [(r.level, r.method) for r in rows][-3:] == [("hard", "hybrid"), (None, "dmp"), (None, "hybrid")]
    assert (rows[-1].runs, rows[-1].successes, rows[-1].mean_execution_seconds) == (1, 1, 8.0)
    np.testing.assert_array_equal(cumulative_counts(single, "dmp", None)[[0, 12, 13]], [1, 1, 0])
    paths = write_report(path, tmp_path / "report")
    width, height = PANEL_SIZE
    # A panel each for easy, hard and no level.
    assert imread_shape(paths["fig5"]) == (round(height * DPI), round(3 * width * DPI))
    rows = [line.split("|")[1].strip() for line in paths["table1_markdown"].read_text().splitlines()[4:]]
    assert rows == ["easy", "hard", "no level"]
    summary = json.loads(paths["summary"].read_text())
    assert summary["levels"]["no level"]["hybrid"]["mean_beads"] == 48.0
    with paths["table1_csv"].open() as f:
        assert [r["level"] for r in csv.DictReader(f)][-2:] == ["", ""]


def test_level_must_be_a_string_or_null(tmp_path):
    path = write_records(tmp_path / "runs.jsonl", [dict(RECORDS[0], level=3)])
    with pytest.raises(RecordError, match=r":1: key 'level': expected a string or null, found int 3$"):
        load_records(path)


def test_write_report_passes_on_a_partial_tail_warning(tmp_path):
    path = write_lines(tmp_path / "runs.jsonl", [json.dumps(RECORDS[0]), '{"format": "cmap'], end="")
    with pytest.raises(RecordError):
        write_report(path, tmp_path / "report")
    assert not (tmp_path / "report").exists()
    paths = write_report(path, tmp_path / "report", allow_partial_tail=True)
    (warning,) = json.loads(paths["summary"].read_text())["warnings"]
    assert "partial last line" in warning


def test_write_report_refuses_an_empty_run_file(tmp_path):
    path = tmp_path / "runs.jsonl"
    path.write_text("")
    with pytest.raises(ValueError, match="expected at least one run record, found none"):
        write_report(path, tmp_path / "report")


def imread_shape(path):
    from matplotlib.image import imread

    return imread(path).shape[:2]


# -- each scene's outcome, the worst run -------------------------------------------------------------


def test_the_scene_table_gives_each_scenes_outcome_per_method():
    text = scene_table_markdown(RECORDS)
    lines = text.splitlines()
    assert lines[0].startswith("pour, scattered: each scene's outcome") and "(✓: at least 45)" in lines[0]
    assert lines[2] == "| clutter | scene | obstacle-aware DMP | hybrid planner |"
    rows = [line for line in lines[4:] if line.startswith("| ")]
    assert rows[0] == "| easy | easy_00 | solved: 0 ✗ | solved: 44 ✗ |"
    assert rows[2] == "| easy | easy_02 | solved: 45 ✓ | solved: 50 ✓ |"
    assert rows[4] == "| easy | easy_04 | dmp_failed | – |"  # not planned, not executed; no hybrid run
    assert rows[5] == "| hard | hard_00 | – | timeout |"
    assert len(rows) == 7


def test_the_worst_run_is_the_hybrid_planners_that_delivered_fewest():
    assert worst_run(RECORDS)["key"] == "pour/hard/00/hybrid/0"  # not planned: 0 beads
    solved = [r for r in RECORDS if r["status"] == "solved"]
    assert worst_run(solved)["key"] == "pour/easy/00/hybrid/0"  # 44 beads
    assert worst_run([r for r in RECORDS if r["method"] == "dmp"])["key"] == "pour/easy/04/dmp/0"
    assert worst_run([]) is None


def test_the_worst_run_is_planned_and_executed_again_for_its_picture(tmp_path):
    # A demo's records: the shipped scooping scene, no benchmark settings.
    records = [
        make_record(
            None,
            "hybrid",
            0,
            3,
            task="scoop",
            scene_name="scoop_default",
            total=40,
            success_beads=5,
            key="scoop/demo/00/hybrid/0",
        ),
        make_record(None, "dmp", 0, 1, task="scoop", scene_name="scoop_default", total=40, success_beads=5),
    ]
    path = write_records(tmp_path / "runs.jsonl", records)
    paths = write_report(path, tmp_path / "report")
    from matplotlib.image import imread

    image = imread(paths["worst_run"])[..., :3]
    assert image.shape == (600, 800, 3)
    near = lambda rgb: (np.abs(image - np.asarray(rgb[:3])).max(axis=-1) < 0.12).sum()  # noqa: E731
    assert near(PLANNED_COLOUR) > 50 and near(DMP_COLOUR) > 30  # the plan's tool path, drawn again
    assert (image[:30].min(axis=-1) > 0.75).mean() > 0.5  # the caption band
    summary = json.loads(paths["summary"].read_text())
    assert summary["worst_run"] == {
        "key": "scoop/demo/00/hybrid/0",
        "picture": "worst_run.png",
        "why_no_picture": None,
    }


def test_a_worst_run_whose_scene_is_unknown_is_reported_without_a_picture(tmp_path):
    path = write_records(tmp_path / "runs.jsonl", RECORDS)  # generated scenes, no settings file
    warnings = []
    paths = write_report(path, tmp_path / "report", on_warning=warnings.append)
    assert "worst_run" not in paths and not (tmp_path / "report" / "worst_run.png").exists()
    (warning,) = warnings
    assert warning.startswith("no picture of the worst run (pour/hard/00/hybrid/0): its scene 'hard_00'")
    summary = json.loads(paths["summary"].read_text())
    assert summary["worst_run"]["picture"] is None and summary["worst_run"]["why_no_picture"] == warning
    assert summary["warnings"] == []
