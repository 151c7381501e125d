"""The cmaplan-bench binary installs beside the interpreter and prints one JSON object per command."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest


def bench_binary() -> str:
    candidate = os.path.join(os.path.dirname(sys.executable), "cmaplan-bench")
    if os.path.exists(candidate):
        return candidate
    found = shutil.which("cmaplan-bench")
    assert found, "cmaplan-bench is not installed next to the Python interpreter nor on PATH"
    return found


def run_bench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([bench_binary(), *args], capture_output=True, text=True, timeout=300, check=False)


@pytest.mark.parametrize(
    "command, keys",
    [
        (["ik", "--samples", "200"], {"samples", "solve_rate", "mean_ms", "median_ms", "kdl_lma_solve_rate"}),
        (["ik", "--robot", "kuka_iiwa", "--samples", "100", "--no-peers"], {"samples", "solve_rate"}),
        (["fk", "--samples", "1000"], {"samples", "calls_per_s"}),
    ],
)
def test_bench_prints_json_with_the_documented_keys(command, keys):
    done = run_bench(*command, "--seed", "3", "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert keys <= report.keys()
    assert report["samples"] == int(command[command.index("--samples") + 1])
    if "solve_rate" in report:
        assert 0.0 <= report["solve_rate"] <= 1.0


def test_bench_rejects_unknown_commands_and_options():
    done = run_bench("teleport")
    assert done.returncode == 2
    assert "unknown command 'teleport'" in done.stderr
    done = run_bench("ik", "--sample", "10")
    assert done.returncode == 1
    assert "unknown option --sample" in done.stderr
    done = run_bench("ik", "--robot", "fetch")
    assert done.returncode == 1
    assert "unknown built-in robot 'fetch'" in done.stderr


@pytest.mark.parametrize("robot", ["panda", "kuka_iiwa"])
def test_the_collision_bench_agrees_with_fcl_checked_as_moveit_does(robot):
    """The bench's peer (one FCL object per shape, FCL's broad phase, no culling) answers every
    validity check as the collision world does: both the world's culling and the peer are right."""
    done = run_bench("collision", "--robot", robot, "--samples", "800", "--seed", "3", "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["moveit_fcl_agreement"] == 1.0
    assert 0.05 < report["moveit_fcl_valid_fraction"] < 0.95  # both answers occur
    assert report["speedup_over_moveit_fcl"] > 0
