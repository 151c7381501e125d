"""The bounds of what cmaplan accepts, in one place (SI units).

A value beyond one of them is an error that names the file and the key, never a slowdown, an
exhausted memory or a silent wrong answer. The README's "Limits" section lists them.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

# -- scenes --------------------------------------------------------------------------------------------

#: [m] every pose's coordinates (scenes, tasks, robot descriptions) lie within this of their frame.
MAX_COORDINATE = 10.0
#: [m] the obstacles, the tool and the target stand within this distance of the robot's base.
WORKSPACE_RADIUS = 3.0
#: [m] the table's top lies within this height of the robot's base, above or below it.
TABLE_HEIGHT_RANGE = 1.0
#: [m] the largest extent of any shape: the table, an obstacle, a part of the tool or the target.
MAX_SIZE = 5.0
#: obstacles in one scene.
MAX_OBSTACLES = 1000
#: scenes that cmaplan generate writes, or cmaplan bench generates per level, at once.
MAX_SCENE_COUNT = 10_000
#: [bytes] of a scene, task or robot description file.
MAX_DOCUMENT_BYTES = 4 * 1024 * 1024

# -- tasks ---------------------------------------------------------------------------------------------

#: [kg] of the tool and of the target (the arm's payload is a few kilograms).
MAX_MASS = 20.0
#: [m] the tool's start height above the table.
MAX_START_HEIGHT = 1.0
#: [m] the DMP goals' position tolerance, per axis.
MAX_GOAL_TOLERANCE = 1.0
#: [kg/m^3] of the beads (osmium, the densest element, is 22,590).
MAX_DENSITY = 25000.0

# -- demonstrations ------------------------------------------------------------------------------------

#: [s] a demonstration's duration, first to last time stamp.
MIN_DEMONSTRATION_SECONDS = 0.1
MAX_DEMONSTRATION_SECONDS = 120.0
#: [s] the shortest interval between two samples (a recording rate of at most 10 kHz).
MIN_SAMPLE_INTERVAL = 1e-4
#: samples in one demonstration.
MAX_DEMONSTRATION_SAMPLES = 100_000
#: [bytes] of a demonstration file.
MAX_DEMONSTRATION_BYTES = 16 * 1024 * 1024
#: the tool moves at least this far over the demonstration: [m] from its start, or [rad] of turn.
MIN_DEMONSTRATION_MOTION = (0.01, 0.05)

# -- plans ---------------------------------------------------------------------------------------------

#: [s] the duration of a plan that ``cmaplan simulate`` executes (a pouring motion takes about 10 s).
MAX_PLAN_SECONDS = 300.0
#: [bytes] of a plan file.
MAX_PLAN_BYTES = 64 * 1024 * 1024

#: [bytes] of a benchmark's run file (runs.jsonl: about 1 kB a run).
MAX_RUN_FILE_BYTES = 256 * 1024 * 1024

# -- simulation ----------------------------------------------------------------------------------------

#: [s] the physics time step (the default is 1/240 s).
SIMULATION_TIME_STEP_RANGE = (1e-4, 0.1)
#: the physics solver's iterations per step (the default is 20).
MAX_SOLVER_ITERATIONS = 1000
#: beads in one simulation (a task's content.count, or SimulationSettings.beads).
MAX_BEADS = 500

# -- planning ------------------------------------------------------------------------------------------

#: seeds are unsigned 64-bit integers.
MAX_SEED = 2**64 - 1
#: the planner's iteration limit (a benchmark's or a batch's ``max_iterations``).
MAX_ITERATIONS = 10**9


def check_seed(seed, where: str = "seed") -> int:
    """``seed`` as an int; a ValueError unless it is an integer in [0, MAX_SEED]."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= seed <= MAX_SEED:
        raise ValueError(f"{where}: expected an integer in [0, 2**64 - 1], got {seed!r}")
    return int(seed)


def check_time_limit(time_limit, where: str = "time limit") -> float | None:
    """A planning time limit [s]: a finite number > 0, or None for none (the settings' iteration cap
    bounds the planner). A ValueError otherwise."""
    if time_limit is None:
        return None
    real = isinstance(time_limit, numbers.Real) and not isinstance(time_limit, bool)
    if not real or not math.isfinite(time_limit) or time_limit <= 0:
        raise ValueError(f"{where}: expected a finite time limit > 0 s, got {time_limit!r}")
    return float(time_limit)


def check_max_iterations(max_iterations, where: str = "max_iterations") -> int | None:
    """A planner iteration limit: an integer in [1, MAX_ITERATIONS], or None for the planner settings'
    own. A ValueError otherwise."""
    if max_iterations is None:
        return None
    integer = isinstance(max_iterations, numbers.Integral) and not isinstance(max_iterations, bool)
    if not integer or not 1 <= max_iterations <= MAX_ITERATIONS:
        raise ValueError(f"{where}: expected an integer in [1, {MAX_ITERATIONS:,}], got {max_iterations!r}")
    return int(max_iterations)


def real_array(value, where: str) -> np.ndarray:
    """``value`` as an array of floats; a ValueError naming ``where`` unless it holds real numbers
    (complex numbers, strings, booleans and objects are refused, not cast)."""
    array = np.asarray(value)
    if array.dtype.kind not in "iuf":
        raise ValueError(f"{where}: expected real numbers, found dtype {array.dtype}")
    return array.astype(float)
