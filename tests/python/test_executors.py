"""The executors: worker processes of this machine and a Ray cluster run every task once, a task whose
worker dies is run again and then given up, and a small benchmark gives the same records on both.

The Ray tests use the session's local Ray cluster of 2 CPUs (conftest.ray_cluster); they are skipped
when Ray is not installed, and fail instead when CMAPLAN_REQUIRE_RAY=1 (as scripts/run.sh test sets).
"""

from __future__ import annotations

import socket
import subprocess
import sys
import threading

import dying
import pytest
from cmaplan import benchmark, cli
from cmaplan.benchmark import BenchmarkConfig, benchmark_runs, run_benchmark
from cmaplan.executors import (
    RAY_INSTALL,
    InProcess,
    Lost,
    ProcessPool,
    check_reachable,
    make_executor,
)
from cmaplan.records import ERROR_STATUS, load_records
from interrupt import interrupted

#: Two easy scenes x both methods under an iteration limit: the same records on any executor.
SMALL = dict(levels=("easy",), count=2, time_limit=60.0, max_iterations=3000, workers=2)
#: What differs between two runs of the same record: the times measured.
TIMING = ("computation_seconds", "simulation_seconds")


def without_timing(records: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in TIMING} for r in records]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# -- choosing an executor ------------------------------------------------------------------------------


def test_the_local_executor_is_a_pool_or_this_process():
    assert isinstance(make_executor("local", 3), ProcessPool) and make_executor("local", 3).workers == 3
    assert isinstance(make_executor("local", 1), InProcess)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (("cluster", 2, None), "unknown executor 'cluster'; expected one of: local, ray"),
        (("local", 2, "10.0.0.1:6379"), "an address is for the ray executor"),
        (("local", 0, None), "expected workers >= 1, got 0"),
        (("ray", True, None), "expected workers >= 1, got True"),
        (("ray", 4, "10.0.0.1:6379"), "the cluster at 10.0.0.1:6379 has its own"),
    ],
)
def test_bad_executor_settings_are_errors(arguments, message):
    with pytest.raises(ValueError, match=message):
        make_executor(*arguments)


def test_without_ray_the_ray_executor_says_how_to_install_it(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    with pytest.raises(ImportError, match=r"pip install 'cmaplan\[ray\]'"):
        make_executor("ray")
    assert cli.main(["bench", "--executor", "ray", "--count", "1", "--out", str(tmp_path)]) == 1
    assert f"cmaplan bench: error: the ray executor needs Ray, which is not installed: {RAY_INSTALL}" in (
        capsys.readouterr().err
    )
    assert not (tmp_path / "runs.jsonl").exists()


def test_an_address_needs_the_ray_executor(tmp_path, capsys):
    assert cli.main(["bench", "--address", "10.0.0.1:6379", "--count", "1", "--out", str(tmp_path)]) == 1
    assert "--address: the address of a Ray cluster, for --executor ray" in capsys.readouterr().err


def test_an_unreachable_cluster_is_a_connection_error_naming_it():
    address = f"127.0.0.1:{free_port()}"
    with pytest.raises(ConnectionError, match=f"cannot reach a Ray cluster at {address}.*ray start --head"):
        check_reachable(address)
    check_reachable("auto")  # left to Ray


def test_bench_on_an_unreachable_ray_cluster_fails_at_once(tmp_path, ray_cluster):
    # A child process: this one is connected to the test cluster, which an executor would use.
    address = f"127.0.0.1:{free_port()}"
    argv = ["bench", "--executor", "ray", "--address", address, "--count", "1", "--out", str(tmp_path)]
    code = f"import sys; from cmaplan.cli import main; sys.exit(main({argv!r}))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    assert f"cmaplan bench: error: cannot reach a Ray cluster at {address}" in done.stderr
    assert not (tmp_path / "runs.jsonl").exists()


# -- running tasks ---------------------------------------------------------------------------------------


def test_every_task_runs_once_and_its_result_comes_back(executor):
    results = dict(executor.run(dying.negate, list(range(7))))
    assert results == {i: -i for i in range(7)}


def test_a_task_whose_worker_dies_once_is_run_again(executor, tmp_path):
    function = dying.Dying(dying.negate, str(tmp_path), once=("3",))
    results = dict(executor.run(function, list(range(6))))
    assert results == {i: -i for i in range(6)}
    assert dying.attempts(tmp_path, "3") == 2


def test_a_task_whose_worker_dies_twice_is_lost_and_the_others_go_on(executor, tmp_path):
    function = dying.Dying(dying.negate, str(tmp_path), always=("2",))
    results = dict(executor.run(function, list(range(6))))
    lost = results.pop(2)
    assert isinstance(lost, Lost) and "died twice" in lost.message, lost
    assert results == {i: -i for i in range(6) if i != 2}
    assert dying.attempts(tmp_path, "2") == 2


def test_a_worker_killed_mid_task_costs_only_a_second_attempt(executor, tmp_path):
    function = dying.Dying(dying.negate, str(tmp_path), announce=("4",))
    killer = threading.Thread(target=dying.kill_when_announced, args=(tmp_path, "4"))
    killer.start()
    results = dict(executor.run(function, list(range(6))))
    killer.join()
    assert results == {i: -i for i in range(6)}
    assert dying.attempts(tmp_path, "4") == 2


def test_an_exception_of_the_task_function_propagates(executor):
    with pytest.raises(TypeError, match="bad operand type for unary -: 'str'"):
        dict(executor.run(dying.negate, [1, "x", 3]))


# -- the benchmark on either executor --------------------------------------------------------------------


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> list[dict]:
    """The small benchmark's records, on two worker processes of this machine."""
    path = tmp_path_factory.mktemp("reference") / "runs.jsonl"
    return run_benchmark(BenchmarkConfig(**SMALL), path, progress=False, executor=ProcessPool(2))


def test_the_small_benchmark_is_planned_and_simulated(reference):
    assert [r["key"] for r in reference] == [run.key for run in benchmark_runs(BenchmarkConfig(**SMALL))]
    assert all(r["delivered"] is not None for r in reference), reference  # every plan executed
    assert all(r["status"] == "solved" for r in reference if r["method"] == "hybrid"), reference


def test_a_benchmark_gives_the_same_records_on_every_executor_despite_dying_workers(
    executor, reference, tmp_path, monkeypatch
):
    """One run's worker is killed mid-run (run again: the same record), another's dies at every attempt
    (an error record; the benchmark goes on); resuming runs that one again."""
    config = BenchmarkConfig(**SMALL)
    keys = [run.key for run in benchmark_runs(config)]
    killed, doomed = keys[1], keys[2]
    attempts = tmp_path / "attempts"
    attempts.mkdir()
    real_execute_run = benchmark.execute_run
    dies = dying.Dying("cmaplan.benchmark:execute_run", str(attempts), always=(doomed,), announce=(killed,))
    monkeypatch.setattr(benchmark, "execute_run", dies)
    killer = threading.Thread(target=dying.kill_when_announced, args=(attempts, killed))
    killer.start()
    path = tmp_path / "runs.jsonl"
    records = run_benchmark(config, path, progress=False, executor=executor)
    killer.join()

    assert [r["key"] for r in records] == keys
    assert dying.attempts(attempts, killed) == 2 and dying.attempts(attempts, doomed) == 2
    lost = records[2]
    assert lost["status"] == ERROR_STATUS and lost["message"].startswith("not run: its ")
    assert "died twice" in lost["message"] and lost["beads"] is None
    expected = without_timing(reference)
    assert without_timing(records[:2] + records[3:]) == expected[:2] + expected[3:]

    # Resuming runs the error record's run again, and only it.
    monkeypatch.setattr(benchmark, "execute_run", real_execute_run)
    resumed = []
    records = run_benchmark(config, path, progress=False, on_record=resumed.append, executor=executor)
    assert [r["key"] for r in resumed] == [doomed]
    assert without_timing(records) == expected
    assert without_timing(sorted(load_records(path), key=lambda r: keys.index(r["key"]))) == expected


def test_ctrl_c_stops_a_benchmark_on_ray_after_whole_records(tmp_path, ray_cluster):
    # A child process with a Ray cluster of its own, interrupted after its first record.
    out = tmp_path / "bench"
    argv = ["bench", "--executor", "ray", "--workers", "2", "--count", "2", "--levels", "easy", "--quiet"]
    body = (
        "import sys\n"
        "from cmaplan import benchmark\n"
        "from cmaplan.cli import main\n"
        "append, stdout = benchmark.append_record, sys.stdout\n"
        "sys.stdout = sys.stderr  # the test reads 'started' alone\n"
        "def announce(path, record):\n"
        "    append(path, record)\n"
        "    print('started', file=stdout, flush=True)\n"
        "benchmark.append_record = announce\n"
        f"sys.exit(main({[*argv, '--out', str(out)]!r}))\n"
    )
    code, _ = interrupted(tmp_path / "child.py", body, "started", timeout=120)
    assert code == 130
    records = load_records(out / "runs.jsonl")  # strict: whole records only
    assert 1 <= len(records) < 4
