"""The kernels' instruction set: chosen by CMAPLAN_SIMD or at run time, every path giving the same forces."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from cmaplan import _core

SETS = ("scalar", "avx2", "avx512")


def _in_a_fresh_process(simd: str) -> subprocess.CompletedProcess:
    code = "from cmaplan import _core; print(_core.instruction_set())"
    env = {**os.environ, "CMAPLAN_SIMD": simd}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)


def test_the_environment_variable_chooses_the_starting_set():
    supported = _core.supported_instruction_set()
    assert _in_a_fresh_process("scalar").stdout.strip() == "scalar"
    # Asking for more than the CPU has gives what it has.
    assert _in_a_fresh_process("avx512").stdout.strip() == supported
    unknown = _in_a_fresh_process("sse9")
    assert unknown.stdout.strip() == supported
    assert "CMAPLAN_SIMD: expected scalar, avx2 or avx512, got 'sse9'" in unknown.stderr


def test_every_path_gives_the_same_forces():
    potential = _core.ObstaclePotential()
    for k in range(7):  # more obstacles than one AVX2 block holds
        pose = np.eye(4)
        pose[:3, 3] = [0.1 * k - 0.3, 0.05 * (k % 3), 0.15]
        potential.add(
            "box" if k % 2 else "cylinder", np.array([0.08, 0.06, 0.2]) if k % 2 else [0.04, 0.2], pose
        )
    rng = np.random.default_rng(5)
    points = rng.uniform([-0.5, -0.3, 0.0], [0.5, 0.3, 0.4], size=(200, 3))
    velocities = rng.normal(0.0, 0.3, size=(200, 3))
    forces = {}
    try:
        for name in SETS:
            if _core.set_instruction_set(name) == name:
                forces[name] = np.array([potential.force(x, v) for x, v in zip(points, velocities)])
    finally:
        _core.set_instruction_set("avx512")
    assert "scalar" in forces and np.abs(forces["scalar"]).max() > 1.0  # the points feel the obstacles
    for name, found in forces.items():
        scale = np.linalg.norm(forces["scalar"], axis=1) + 1e-9
        assert np.max(np.linalg.norm(found - forces["scalar"], axis=1) / scale) < 1e-4, name
    with pytest.raises(ValueError, match="expected scalar, avx2 or avx512, got 'mmx'"):
        _core.set_instruction_set("mmx")
