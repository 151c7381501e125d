"""The benchmark runner: the runs of a configuration, the run file and resuming it, one real run.

Bookkeeping tests replace ``benchmark.execute_run`` by a fake that returns a made-up record at once and
counts its calls; one test plans and simulates a real scene with both methods.
"""

from __future__ import annotations

import io
import json

import pytest
from cmaplan import benchmark
from cmaplan.benchmark import (
    BenchmarkConfig,
    Progress,
    append_record,
    benchmark_runs,
    finished_records,
    run_benchmark,
)
from cmaplan.generate import generate_scenes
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
        ({"seed": -1}, "seed to be an integer >= 0, got -1"),
        ({"scene_seed": -3}, "scene_seed to be an integer >= 0, got -3"),
        ({"workers": 0}, "workers >= 1, got 0"),
        ({"workers": True}, "workers >= 1, got True"),
        ({"time_limit": 0.0}, "time limit > 0 s, got 0.0"),
        ({"time_limit": float("inf")}, "time limit > 0 s, got inf"),
        ({"time_limit": "2"}, "time limit > 0 s, got '2'"),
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
    for change in ({"scene_seed": 1}, {"time_limit": 3.0}, {"seed": 2}):
        with pytest.raises(ValueError, match="other settings"):
            run_benchmark(BenchmarkConfig(**{**SMALL, **change}), path, progress=False)
    assert path.read_bytes() == before
