"""The benchmark runner: the runs of a configuration, the run file and resuming it, one real run.

Bookkeeping tests replace ``benchmark.execute_run`` by a fake that returns a made-up record at once and
counts its calls; one test plans and simulates a real scene with both methods.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
from pathlib import Path

import cmaplan
import pytest
from cmaplan import benchmark
from cmaplan.benchmark import (
    BenchmarkConfig,
    Progress,
    append_record,
    benchmark_runs,
    check_settings,
    finished_records,
    run_benchmark,
)
from cmaplan.files import LockedError, exclusive_lock
from cmaplan.generate import generate_scenes, write_scenes
from cmaplan.report import RecordError, load_records
from cmaplan.scene import parse_scene
from records import make_record

#: Two easy scenes x both methods: four runs, no physics (with the fake run function).
SMALL = dict(levels=("easy",), count=2, time_limit=2.0, workers=1)


def fake_record(run: benchmark.Run, bowl: int = 40) -> dict:
    """A valid record for a run, as if it had been planned and simulated."""
    return make_record(
        run.level,
        run.method,
        run.scene_index,
        bowl,
        task=run.task,
        computation=0.5,
        execution=8.0,
        seed=run.seed,
        key=run.key,
        scene_name=run.scene_name,
        family=run.family,
        scene_file=run.scene_file,
    )


class FakeRuns:
    """A stand-in for ``execute_run``: records the keys it was called for; raises on call ``interrupt_at``."""

    def __init__(self, interrupt_at: int | None = None):
        self.keys: list[str] = []
        self.interrupt_at = interrupt_at

    def __call__(self, run: benchmark.Run) -> dict:
        self.keys.append(run.key)
        if len(self.keys) == self.interrupt_at:
            raise KeyboardInterrupt
        return fake_record(run)


@pytest.fixture
def fake_runs(monkeypatch):
    fake = FakeRuns()
    monkeypatch.setattr(benchmark, "execute_run", fake)
    return fake


def keys_in(path) -> list[str]:
    return [record["key"] for record in load_records(path)]


# -- the runs of a configuration ---------------------------------------------------------------------


def test_both_methods_run_on_the_same_scenes():
    runs = benchmark_runs(BenchmarkConfig(levels=("easy", "medium"), count=2, workers=1))
    assert len(runs) == 2 * 2 * 2
    by_scene: dict[tuple[str, int], dict[str, benchmark.Run]] = {}
    for run in runs:
        by_scene.setdefault((run.level, run.scene_index), {})[run.method] = run
    assert sorted(by_scene) == [("easy", 0), ("easy", 1), ("medium", 0), ("medium", 1)]
    for (level, index), methods in by_scene.items():
        assert sorted(methods) == ["dmp", "hybrid"]
        assert methods["dmp"].scene_yaml == methods["hybrid"].scene_yaml
        assert methods["dmp"].scene_name == methods["hybrid"].scene_name == f"{level}_{index:03d}"
    # Different scenes of a level are different scenes.
    assert by_scene[("easy", 0)]["dmp"].scene_yaml != by_scene[("easy", 1)]["dmp"].scene_yaml


def test_run_keys_are_unique_and_stable():
    config = BenchmarkConfig(**SMALL)
    keys = [run.key for run in benchmark_runs(config)]
    assert len(set(keys)) == len(keys) == 4
    assert keys == [run.key for run in benchmark_runs(config)]
    assert "pour/easy/01/hybrid/0" in keys
    # The planning seed is part of the key: a second seed's runs do not count as the first's.
    other = [run.key for run in benchmark_runs(BenchmarkConfig(**SMALL | {"seed": 1}))]
    assert not set(keys) & set(other)


def test_scenes_are_generated_deterministically_from_the_scene_seed():
    config = BenchmarkConfig(levels=("easy",), count=1, scene_seed=3, workers=1)
    first, second = benchmark_runs(config), benchmark_runs(config)
    assert [r.scene_yaml for r in first] == [r.scene_yaml for r in second]
    assert first[0].scene_yaml == generate_scenes("easy", 1, 3)[0].to_yaml()
    parse_scene(first[0].scene_yaml, source="easy_00")  # a scene file the planner reads back
    other = benchmark_runs(BenchmarkConfig(levels=("easy",), count=1, scene_seed=4, workers=1))
    assert other[0].scene_yaml != first[0].scene_yaml


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"levels": ("easy", "crowded")}, "unknown clutter level 'crowded'"),
        ({"levels": ()}, "at least one level"),
        ({"levels": ("easy", "easy")}, "'easy' twice"),
        ({"levels": "easy"}, "got the string 'easy'"),
        ({"methods": ("dmp", "rrt")}, "unknown method 'rrt'"),
        ({"methods": ("hybrid", "hybrid")}, "'hybrid' twice"),
        ({"count": 0}, "scene count >= 1, got 0"),
        ({"count": 2.0}, "scene count >= 1, got 2.0"),
        ({"count": 10**9}, "scene count of at most 10000, got 1000000000"),
        ({"seed": -1}, r"seed to be an integer in \[0, 2\*\*64 - 1\], got -1"),
        ({"scene_seed": -3}, r"scene_seed to be an integer in \[0, 2\*\*64 - 1\], got -3"),
        ({"workers": 0}, "workers >= 1, got 0"),
        ({"workers": True}, "workers >= 1, got True"),
        ({"time_limit": 0.0}, "time limit > 0 s, got 0.0"),
        ({"time_limit": float("inf")}, "time limit > 0 s, got inf"),
        ({"time_limit": "2"}, "time limit > 0 s, got '2'"),
        ({"max_iterations": 0}, r"max_iterations: expected an integer in \[1, 1,000,000,000\], got 0"),
        ({"max_iterations": 2.5}, r"max_iterations: expected an integer in \[1, 1,000,000,000\], got 2.5"),
    ],
)
def test_config_errors_name_the_setting(settings, message):
    config = BenchmarkConfig(**SMALL | settings)
    with pytest.raises(ValueError, match=message):
        config.check()
    with pytest.raises(ValueError, match=message):
        benchmark_runs(config)


# -- the run file --------------------------------------------------------------------------------------


def test_run_writes_one_record_per_run_in_order(tmp_path, fake_runs):
    path = tmp_path / "out" / "runs.jsonl"
    seen = []
    records = run_benchmark(BenchmarkConfig(**SMALL), path, progress=False, on_record=seen.append)
    expected = [run.key for run in benchmark_runs(BenchmarkConfig(**SMALL))]
    assert fake_runs.keys == expected
    assert [r["key"] for r in records] == expected
    assert [r["key"] for r in seen] == expected
    assert keys_in(path) == expected
    assert path.read_bytes().endswith(b"\n")


def test_resume_drops_a_partial_line_and_skips_finished_runs(tmp_path, fake_runs):
    config = BenchmarkConfig(**SMALL)
    runs = benchmark_runs(config)
    path = tmp_path / "runs.jsonl"
    finished = [fake_record(runs[0], bowl=11), fake_record(runs[2], bowl=22)]
    partial = json.dumps(fake_record(runs[1]))[:57]  # the interrupted write of a third record
    check_settings(path, config)
    path.write_text("".join(json.dumps(r) + "\n" for r in finished) + partial)

    records = run_benchmark(config, path, progress=False)

    assert fake_runs.keys == [runs[1].key, runs[3].key]  # not again for the two finished runs
    loaded = load_records(path)  # strict: the partial line is gone
    assert loaded.warnings == ()
    assert sorted(r["key"] for r in loaded) == sorted(run.key for run in runs)
    assert loaded[:2] == finished  # the finished records kept as they were, in front
    assert [r["key"] for r in records] == [run.key for run in runs]
    assert records[0]["delivered"] == 11 and records[2]["delivered"] == 22


def test_finished_records_rewrites_the_file_without_the_partial_line(tmp_path):
    run = benchmark_runs(BenchmarkConfig(**SMALL))[0]
    path = tmp_path / "runs.jsonl"
    whole = json.dumps(fake_record(run)) + "\n"
    path.write_text(whole + '{"format": "cmaplan-run", "vers')
    assert finished_records(path) == [fake_record(run)]
    assert path.read_text() == whole
    assert finished_records(tmp_path / "none.jsonl") == []


def test_a_last_record_without_its_newline_is_kept_and_the_next_appended_on_a_new_line(tmp_path, fake_runs):
    config = BenchmarkConfig(**SMALL)
    runs = benchmark_runs(config)
    path = tmp_path / "runs.jsonl"
    check_settings(path, config)
    path.write_text(json.dumps(fake_record(runs[0])))  # complete, but the newline was not written
    run_benchmark(config, path, progress=False)
    assert fake_runs.keys == [run.key for run in runs[1:]]
    assert keys_in(path) == [run.key for run in runs]


def test_an_interrupted_benchmark_resumes_without_repeating_runs(tmp_path, monkeypatch):
    config = BenchmarkConfig(**SMALL)
    runs = benchmark_runs(config)
    path = tmp_path / "runs.jsonl"
    interrupted = FakeRuns(interrupt_at=3)
    monkeypatch.setattr(benchmark, "execute_run", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_benchmark(config, path, progress=False)
    assert interrupted.keys == [run.key for run in runs[:3]]
    assert keys_in(path) == [run.key for run in runs[:2]]  # two whole records, nothing of the third

    resumed = FakeRuns()
    monkeypatch.setattr(benchmark, "execute_run", resumed)
    records = run_benchmark(config, path, progress=False)
    assert resumed.keys == [run.key for run in runs[2:]]
    assert keys_in(path) == [run.key for run in runs]
    assert len(records) == len(runs)


def test_a_finished_benchmark_runs_nothing_again(tmp_path, fake_runs):
    config = BenchmarkConfig(**SMALL)
    path = tmp_path / "runs.jsonl"
    first = run_benchmark(config, path, progress=False)
    before = path.read_bytes()
    fake_runs.keys.clear()
    assert run_benchmark(config, path, progress=False) == first
    assert fake_runs.keys == []
    assert path.read_bytes() == before


def test_append_record_checks_the_record_first(tmp_path):
    run = benchmark_runs(BenchmarkConfig(**SMALL))[0]
    path = tmp_path / "runs.jsonl"
    bad = fake_record(run) | {"seed": "0"}
    with pytest.raises(RecordError, match="key 'seed': expected an integer"):
        append_record(path, bad)
    assert not path.exists()
    append_record(path, fake_record(run))
    append_record(path, fake_record(benchmark_runs(BenchmarkConfig(**SMALL))[1]))
    assert len(path.read_text().splitlines()) == 2


# -- progress ------------------------------------------------------------------------------------------


def test_progress_prints_a_line_every_tenth_off_a_terminal():
    stream = io.StringIO()
    bar = Progress(20, stream=stream)
    for _ in range(20):
        bar.advance()
    counts = [line.split()[0] for line in stream.getvalue().splitlines()]
    assert counts == ["0/20"] + [f"{2 * k}/20" for k in range(1, 11)]


def test_progress_redraws_one_line_on_a_terminal():
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    stream = Terminal()
    bar = Progress(2, done=1, stream=stream)
    bar.advance("easy_00 hybrid: 50 beads")
    text = stream.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n") and text.count("\n") == 1
    assert "2/2 runs" in text and "easy_00 hybrid: 50 beads" in text


# -- a real run ----------------------------------------------------------------------------------------


def test_one_easy_scene_planned_and_simulated_with_both_methods(tmp_path, monkeypatch):
    config = BenchmarkConfig(levels=("easy",), count=1, time_limit=2.0, workers=2)  # two worker processes
    path = tmp_path / "runs.jsonl"
    records = run_benchmark(config, path, progress=False)

    loaded = load_records(path)
    assert sorted(loaded, key=lambda r: r["key"]) == sorted(records, key=lambda r: r["key"])
    by_method = {r["method"]: r for r in records}
    assert sorted(by_method) == ["dmp", "hybrid"]
    for record in records:
        assert record["level"] == "easy" and record["scene"] == "easy_000" and record["seed"] == 0
        assert record["computation_seconds"] > 0
        assert set(record["versions"]) == {"cmaplan", "pybullet", "python"}
    hybrid = by_method["hybrid"]
    assert hybrid["status"] == "solved", hybrid["message"]
    assert hybrid["beads"] is not None and hybrid["beads"]["total"] == 50
    assert hybrid["beads"]["target"] > 0 and hybrid["delivered"] == hybrid["beads"]["target"]
    assert hybrid["measure"] == "in_target" and hybrid["success_beads"] == 45
    assert hybrid["execution_seconds"] > 0

    # Run again: everything is finished, nothing is planned or simulated.
    def no_run(run):
        raise AssertionError(f"ran {run.key} again")

    monkeypatch.setattr(benchmark, "execute_run", no_run)
    assert run_benchmark(config, path, progress=False) == records


def test_a_run_that_raises_is_recorded_as_an_error_and_run_again_on_resume(tmp_path, monkeypatch):
    config = BenchmarkConfig(**SMALL)
    runs = benchmark_runs(config)
    path = tmp_path / "runs.jsonl"
    # The real execute_run, with the simulator failing for the first hybrid run only.
    import cmaplan.simulation

    real_simulate = cmaplan.simulation.simulate
    calls = []

    def flaky_simulate(setup, trajectory, settings=None, gui=False):
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError("physics server lost")
        return real_simulate(setup, trajectory, settings, gui)

    monkeypatch.setattr(cmaplan.simulation, "simulate", flaky_simulate)
    record = benchmark.execute_run(runs[1])  # hybrid on scene 0: planned, then the simulation raises
    assert record["status"] == benchmark.ERROR_STATUS
    assert record["message"] == "RuntimeError: physics server lost"
    assert record["beads"] is None

    # A run file holding that error record: resuming runs that run again and replaces its record.
    fake = FakeRuns()
    monkeypatch.setattr(benchmark, "execute_run", fake)
    check_settings(path, config)
    append_record(path, fake_record(runs[0]))
    append_record(path, record)
    run_benchmark(config, path, progress=False)
    assert runs[1].key in fake.keys and runs[0].key not in fake.keys
    statuses = {r["key"]: r["status"] for r in load_records(path)}
    assert statuses[runs[1].key] == "solved" and len(statuses) == len(runs)


def test_resuming_with_other_settings_is_refused(tmp_path, fake_runs):
    path = tmp_path / "runs.jsonl"
    run_benchmark(BenchmarkConfig(**SMALL), path, progress=False)
    before = path.read_bytes()
    for change in ({"scene_seed": 1}, {"time_limit": 3.0}, {"seed": 2}, {"max_iterations": 500}):
        with pytest.raises(ValueError, match="other settings"):
            run_benchmark(BenchmarkConfig(**{**SMALL, **change}), path, progress=False)
    assert path.read_bytes() == before


# -- scene files, scene families, a task replacing the scenes' ---------------------------------------


@pytest.fixture(scope="module")
def scene_folder(tmp_path_factory) -> Path:
    """Three scene files: one directly in the folder (level custom), two in hard/."""
    root = tmp_path_factory.mktemp("scenes")
    write_scenes("easy", 1, 0, root)
    write_scenes("easy", 2, 1, root / "hard", family="wall")
    return root


def variant_task(folder: Path, name: str = "pour_variant", **changes: str) -> Path:
    """A copy of the shipped pouring task under another name, with lines replaced."""
    text = Path(cmaplan.task_path("pour")).read_text().replace("name: pour\n", f"name: {name}\n")
    for old, new in changes.items():
        assert old in text
        text = text.replace(old, new)
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path


def test_runs_on_every_scene_file_of_a_folder(scene_folder):
    runs = benchmark_runs(BenchmarkConfig(scenes=scene_folder, methods=("hybrid",), workers=1))
    assert [(r.level, r.scene_name, r.scene_index) for r in runs] == [
        ("custom", "easy_000", 0),
        ("hard", "hard/easy_wall_000", 0),
        ("hard", "hard/easy_wall_001", 1),
    ]
    assert [r.key for r in runs] == [
        "pour/files/easy_000/hybrid/0",
        "pour/files/hard/easy_wall_000/hybrid/0",
        "pour/files/hard/easy_wall_001/hybrid/0",
    ]
    for run in runs:
        path = scene_folder / f"{run.scene_name}.yaml"
        assert run.family == "files" and run.scene_file == str(path) and run.base_dir == str(path.parent)
        assert run.scene_yaml == path.read_text() and run.task == "pour" and run.task_file is None
    # Both methods on each file, in file order.
    both = benchmark_runs(BenchmarkConfig(scenes=scene_folder, workers=1))
    assert [(r.scene_name, r.method) for r in both][:2] == [("easy_000", "dmp"), ("easy_000", "hybrid")]


def test_generated_runs_of_a_family(fake_runs, tmp_path):
    config = BenchmarkConfig(levels=("easy",), count=1, methods=("hybrid",), family="ring", workers=1)
    (run,) = benchmark_runs(config)
    assert run.key == "pour/ring/easy/00/hybrid/0" and run.family == "ring"
    assert run.scene_name == "easy_ring_000" and run.scene_file is None
    assert run.scene_yaml == generate_scenes("easy", 1, 0, family="ring")[0].to_yaml()
    (record,) = run_benchmark(config, tmp_path / "runs.jsonl", progress=False)
    assert (record["family"], record["scene"], record["scene_file"]) == ("ring", "easy_ring_000", None)


def test_a_task_file_replaces_the_scenes_task(tmp_path, scene_folder):
    path = variant_task(tmp_path)
    generated = benchmark_runs(BenchmarkConfig(task=str(path), **SMALL))
    assert [r.key for r in generated][:2] == ["pour_variant/easy/00/dmp/0", "pour_variant/easy/00/hybrid/0"]
    assert {(r.task, r.task_file) for r in generated} == {("pour_variant", str(path.resolve()))}
    # The scenes generated for the shipped task it varies (same cup and bowl): the pouring scenes.
    assert generated[0].scene_yaml == generate_scenes("easy", 1, 0)[0].to_yaml()
    files = benchmark_runs(BenchmarkConfig(task=str(path), scenes=scene_folder, methods=("dmp",), workers=1))
    assert [r.key for r in files][0] == "pour_variant/files/easy_000/dmp/0"
    assert {r.task_file for r in files} == {str(path.resolve())}
    # A shipped task with a default scene is generated from it, replacing nothing.
    assert {r.task_file for r in benchmark_runs(BenchmarkConfig(task="scoop", **SMALL))} == {None}


@pytest.mark.parametrize(
    "settings, error, message",
    [
        ({"family": "maze"}, ValueError, "unknown scene family 'maze'; expected one of: scattered, wall"),
        ({"scenes": "missing"}, FileNotFoundError, "scene folder not found"),
        ({"task": "stir"}, ValueError, "unknown task 'stir'; expected a shipped task"),
        ({"task": "missing.yaml"}, FileNotFoundError, "task file not found"),
    ],
)
def test_scene_and_task_errors_name_the_setting(tmp_path, settings, error, message):
    with pytest.raises(error, match=message):
        BenchmarkConfig(**SMALL | settings).check()


def test_a_scene_folder_needs_scene_files_and_takes_no_family(tmp_path, scene_folder):
    with pytest.raises(ValueError, match="expected scene files"):
        BenchmarkConfig(scenes=tmp_path, workers=1).check()
    with pytest.raises(ValueError, match="a scene family is for generated scenes"):
        BenchmarkConfig(scenes=scene_folder, family="wall", workers=1).check()


def test_a_task_without_scenes_to_generate_is_refused(tmp_path):
    path = variant_task(tmp_path, "stir", **{"name: cup": "name: spoon"})
    with pytest.raises(ValueError, match="no scenes to generate for it"):
        BenchmarkConfig(task=str(path), **SMALL).check()


def test_scene_file_runs_resume_and_refuse_other_settings(tmp_path, scene_folder, fake_runs):
    path = tmp_path / "runs.jsonl"
    config = BenchmarkConfig(scenes=scene_folder, methods=("hybrid",), workers=1)
    records = run_benchmark(config, path, progress=False)
    assert [(r["level"], r["family"], r["scene_file"]) for r in records] == [
        ("custom", "files", str(scene_folder / "easy_000.yaml")),
        ("hard", "files", str(scene_folder / "hard" / "easy_wall_000.yaml")),
        ("hard", "files", str(scene_folder / "hard" / "easy_wall_001.yaml")),
    ]
    settings = json.loads(path.with_name("runs.jsonl.settings.json").read_text())
    assert settings["scenes"] == str(scene_folder.resolve()) and settings["family"] == "files"
    assert settings["task"] is None
    fake_runs.keys.clear()
    assert run_benchmark(config, path, progress=False) == records
    assert fake_runs.keys == []
    other = tmp_path / "other"
    other.mkdir()
    (other / "a.yaml").write_text((scene_folder / "easy_000.yaml").read_text())
    for change in ({"scenes": other}, {"task": "pour"}):
        with pytest.raises(ValueError, match="other settings"):
            run_benchmark(dataclasses.replace(config, **change), path, progress=False)
    generated = tmp_path / "generated.jsonl"
    run_benchmark(BenchmarkConfig(**SMALL), generated, progress=False)
    with pytest.raises(ValueError, match="other settings"):
        run_benchmark(BenchmarkConfig(**SMALL | {"family": "wall"}), generated, progress=False)


def test_runs_without_their_settings_file_are_not_resumed(tmp_path, fake_runs):
    path = tmp_path / "runs.jsonl"
    run_benchmark(BenchmarkConfig(**SMALL), path, progress=False)
    before = path.read_bytes()
    path.with_name("runs.jsonl.settings.json").unlink()
    fake_runs.keys.clear()
    with pytest.raises(
        ValueError, match="holds runs but its settings file .*runs.jsonl.settings.json is missing"
    ):
        run_benchmark(BenchmarkConfig(**SMALL | {"seed": 5}), path, progress=False)
    assert path.read_bytes() == before and fake_runs.keys == []


def test_a_run_file_another_benchmark_writes_is_refused(tmp_path, fake_runs):
    path = tmp_path / "runs.jsonl"
    with exclusive_lock(path, "held by the test"):
        with pytest.raises(LockedError, match=f"pid {os.getpid()} on "):
            run_benchmark(BenchmarkConfig(**SMALL), path, progress=False)
    assert fake_runs.keys == [] and not path.exists()
    assert len(run_benchmark(BenchmarkConfig(**SMALL), path, progress=False)) == 4


def test_a_settings_file_from_before_families_resumes(tmp_path, fake_runs):
    path = tmp_path / "runs.jsonl"
    old = {"task": "pour", "scene_seed": 0, "time_limit": 2.0, "seed": 0}
    path.with_name("runs.jsonl.settings.json").write_text(json.dumps(old))
    assert len(run_benchmark(BenchmarkConfig(**SMALL), path, progress=False)) == 4


def test_runs_carry_the_iteration_limit_to_the_planner(monkeypatch):
    import cmaplan.planning

    seen = []

    def planned(setup, method, seed, time_limit, settings):
        seen.append((method, settings.max_iterations, time_limit))
        raise RuntimeError("stop after planning")  # recorded as an error; nothing to simulate

    monkeypatch.setattr(cmaplan.planning, "plan", planned)
    runs = benchmark_runs(BenchmarkConfig(**SMALL | {"max_iterations": 1234, "count": 1}))
    assert [run.max_iterations for run in runs] == [1234, 1234]
    records = [benchmark.execute_run(run) for run in runs]
    assert seen == [("dmp", 1234, 2.0), ("hybrid", 1234, 2.0)]
    assert [r["message"] for r in records] == ["RuntimeError: stop after planning"] * 2
    default = benchmark_runs(BenchmarkConfig(**SMALL | {"count": 1}))[0]
    assert default.max_iterations is None
