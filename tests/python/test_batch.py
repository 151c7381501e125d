"""Batch planning: every scene planned into a plan file of cmaplan plan's format and listed in the
index, the same plans on every executor, one scene's failure its own entry."""

from __future__ import annotations

import json
import shutil

import dying
import pytest
from cmaplan import batch, cli
from cmaplan.batch import INDEX_NAME, batch_scenes, plan_batch, plan_names
from cmaplan.executors import InProcess
from cmaplan.files import exclusive_lock
from cmaplan.generate import write_scenes
from cmaplan.planning import fingerprint_changes, load_plan
from cmaplan.problem import load_problem

#: Iteration-bounded planning without a time limit: the same plans on any executor.
BOUNDED = dict(time_limit=None, max_iterations=3000)


def without_times(value):
    """A plan document or index entry without what is measured in seconds."""
    if isinstance(value, dict):
        return {k: without_times(v) for k, v in value.items() if not k.endswith("seconds")}
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    """Two easy scenes in ``easy/``, a medium one in ``medium/``, and a scene whose task file is missing
    in ``broken/``."""
    root = tmp_path_factory.mktemp("scenes")
    write_scenes("easy", 2, 0, root / "easy")
    write_scenes("medium", 1, 0, root / "medium")
    broken = root / "broken" / "no_task.yaml"
    broken.parent.mkdir()
    text = (root / "easy" / "easy_000.yaml").read_text()
    broken.write_text(text.replace("task: pour", "task: missing_task.yaml"))
    assert broken.read_text() != text
    return root


def test_a_batch_plans_every_scene_into_a_plan_file_and_the_index(executor, scenes, tmp_path):
    out = tmp_path / "plans"
    index = plan_batch([scenes], out, seed=0, executor=executor, **BOUNDED)
    assert json.loads((out / INDEX_NAME).read_text()) == index
    assert index["complete"] and index["method"] == "hybrid" and index["max_iterations"] == 3000
    entries = {entry["plan"] or entry["scene"]: entry for entry in index["plans"]}
    assert [e["scene"] for e in index["plans"]] == [str(p) for p in batch_scenes([scenes])]

    broken = entries[str(scenes / "broken" / "no_task.yaml")]
    assert broken["status"] == "invalid_scene" and broken["plan"] is None
    assert "missing_task.yaml" in broken["message"] and broken["planning_seconds"] is None
    assert not (out / "broken").exists()
    for name in ("easy/easy_000.json", "easy/easy_001.json", "medium/medium_000.json"):
        entry = entries[name]
        assert entry["status"] == "solved", entry
        assert entry["planning_seconds"] > 0 and entry["seconds"] >= entry["planning_seconds"]
        plan = load_plan(out / name)  # a plan file as cmaplan plan writes it, for cmaplan simulate
        assert plan.status == "solved" and plan.scene_file == entry["scene"]
        problem = load_problem(plan.scene_file)
        assert fingerprint_changes(plan.fingerprint, problem.scene, problem.task) == []


def test_the_plans_are_the_same_on_every_executor_and_as_cmaplan_plan_writes_them(executor, scenes, tmp_path):
    easy = sorted((scenes / "easy").glob("*.yaml"))
    here = plan_batch(easy, tmp_path / "here", executor=InProcess(), **BOUNDED)
    there = plan_batch(easy, tmp_path / "there", executor=executor, **BOUNDED)
    assert without_times(there["plans"]) == without_times(here["plans"])
    for entry in here["plans"]:
        a = json.loads((tmp_path / "here" / entry["plan"]).read_text())
        b = json.loads((tmp_path / "there" / entry["plan"]).read_text())
        assert without_times(a) == without_times(b)

    # cmaplan plan writes the same document (its time limit is not reached on an easy scene).
    scene = easy[0]
    assert cli.main(["plan", str(scene), "--time-limit", "60", "--out", str(tmp_path / "single.json")]) == 0
    single = json.loads((tmp_path / "single.json").read_text())
    batched = json.loads((tmp_path / "here" / "easy_000.json").read_text())
    assert without_times(single) == without_times(batched)


def test_a_scene_whose_worker_dies_twice_is_an_error_entry_and_the_batch_goes_on(
    executor, scenes, tmp_path, monkeypatch
):
    easy = sorted((scenes / "easy").glob("*.yaml"))
    doomed = str(easy[0])
    attempts = tmp_path / "attempts"
    attempts.mkdir()
    monkeypatch.setattr(
        batch, "plan_scene", dying.Dying("cmaplan.batch:plan_scene", str(attempts), always=(doomed,))
    )
    index = plan_batch(easy, tmp_path / "plans", executor=executor, **BOUNDED)
    lost, kept = index["plans"]
    assert lost["scene"] == doomed and lost["status"] == "error" and lost["plan"] is None
    assert lost["message"].startswith("not planned: its ") and "died twice" in lost["message"]
    assert kept["status"] == "solved" and (tmp_path / "plans" / kept["plan"]).exists()
    assert dying.attempts(attempts, doomed) == 2 and index["complete"]


# -- bookkeeping (a stand-in planner) -------------------------------------------------------------------


def fake_plan(job) -> dict:
    """An index entry and a small document, at once."""
    return {
        "status": "solved",
        "message": "fake",
        "planning_seconds": 0.1,
        "document": {"scene": job.scene_file},
    }


def test_plan_files_follow_the_scenes_folders():
    from pathlib import Path

    paths = [Path("/d/s/easy/a.yaml"), Path("/d/s/hard/a.yaml"), Path("/d/s/b.yaml")]
    assert plan_names(paths) == ["easy/a.json", "hard/a.json", "b.json"]
    assert plan_names([Path("/d/s/a.yaml")]) == ["a.json"]


def test_an_interrupted_batch_writes_the_index_of_the_plans_so_far(scenes, tmp_path, monkeypatch):
    calls = []

    def interrupted(job):
        calls.append(job)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return fake_plan(job)

    monkeypatch.setattr(batch, "plan_scene", interrupted)
    with pytest.raises(KeyboardInterrupt):
        plan_batch([scenes], tmp_path, executor=InProcess())
    index = json.loads((tmp_path / INDEX_NAME).read_text())
    assert not index["complete"] and [e["scene"] for e in index["plans"]] == [j.scene_file for j in calls[:2]]
    assert sorted(p.name for p in tmp_path.rglob("*.json")) == sorted(
        [INDEX_NAME, "no_task.json", "easy_000.json"]
    )


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        ({"method": "rrt"}, ValueError, "unknown method 'rrt'; expected one of: dmp, hybrid"),
        ({"seed": -1}, ValueError, r"seed: expected an integer in \[0, 2\*\*64 - 1\], got -1"),
        ({"time_limit": 0}, ValueError, "expected a finite time limit > 0 s, got 0"),
        (
            {"max_iterations": 0},
            ValueError,
            r"max_iterations: expected an integer in \[1, 1,000,000,000\], got 0",
        ),
        ({"scenes": ["missing.yaml"]}, FileNotFoundError, "scene file not found: missing.yaml"),
        ({"scenes": []}, ValueError, "expected at least one scene file"),
        (
            {"scenes": "a.yaml"},
            ValueError,
            "expected a sequence of scene files, got the single path 'a.yaml'",
        ),
    ],
)
def test_bad_settings_are_errors_before_anything_runs(scenes, tmp_path, change, error, message):
    settings = {"scenes": [scenes / "easy"], "out": tmp_path / "out", "executor": InProcess()} | change
    with pytest.raises(error, match=message):
        plan_batch(**settings)
    assert not (tmp_path / "out").exists()


def test_a_scene_given_twice_is_an_error(scenes):
    scene = scenes / "easy" / "easy_000.yaml"
    with pytest.raises(ValueError, match="easy_000.yaml: the scene is given twice"):
        batch_scenes([scene, scenes / "easy"])


def test_a_folder_another_batch_writes_is_refused(scenes, tmp_path, monkeypatch):
    monkeypatch.setattr(batch, "plan_scene", fake_plan)
    with exclusive_lock(tmp_path / INDEX_NAME, "held by the test"):
        with pytest.raises(OSError, match="another cmaplan plan-batch is writing into this folder"):
            plan_batch([scenes / "easy"], tmp_path, executor=InProcess())


def test_the_command_plans_a_folder_and_exits_3_when_a_scene_is_not_solved(scenes, tmp_path, capsys):
    argv = ["plan-batch", str(scenes), "--out", str(tmp_path / "all"), "--workers", "2", "--quiet"]
    assert cli.main([*argv, "--time-limit", "60", "--max-iterations", "3000"]) == 3
    out = capsys.readouterr().out
    assert "4 scenes on 2 worker processes" in out and "1 invalid_scene, 3 solved in" in out
    assert (tmp_path / "all" / "medium" / "medium_000.json").exists()

    easy = tmp_path / "easy"
    shutil.copytree(scenes / "easy", easy)
    assert (
        cli.main(["plan-batch", str(easy / "easy_000.yaml"), "--out", str(tmp_path / "one"), "--quiet"]) == 0
    )
    assert "1 solved in" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--executor", "cluster"], "invalid choice: 'cluster'"),
        (["--time-limit", "0"], "--time-limit: expected a finite time limit > 0 s, got 0.0"),
        (["--max-iterations", "-3"], "--max-iterations: expected an integer in [1, 1,000,000,000], got -3"),
        (["--workers", "0"], "--workers: expected workers >= 1, got 0"),
        (["--address", "10.0.0.1:6379"], "--address: the address of a Ray cluster, for --executor ray"),
    ],
)
def test_bad_command_options_are_errors(scenes, tmp_path, capsys, options, message):
    argv = ["plan-batch", str(scenes / "easy"), "--out", str(tmp_path / "out"), *options]
    try:
        code = cli.main(argv)
    except SystemExit as exit:  # argparse's own errors
        code = exit.code
    assert code in (1, 2)
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
