"""A short recorded execution shared by the recording, animation and replay tests: the start of the
hybrid plan on the pouring demo scene (part of its tree path, called the tree path and the DMP's
action here), held briefly, recorded at 25 states a second."""

from __future__ import annotations

import json
from pathlib import Path

import cmaplan
import numpy as np
from cmaplan import _core
from cmaplan.demo import tool_path
from cmaplan.planning import build_problem, default_timing, plan, plan_fingerprint, result_to_dict
from cmaplan.recording import Recorder, Recording
from cmaplan.simulation import ActionSimulation, SimulationSettings

SECONDS = 1.2  # of the plan executed
SETTINGS = dict(settle_before=0.3, hold_after=0.3, settle_after=0.2, seed=0)


def short_plan() -> tuple:
    """The pouring demo's planning setup, its hybrid plan, and the plan's first :data:`SECONDS` timed
    again to stop at rest there (so that it passes the validator), with its handover in the middle."""
    scene_file = cmaplan.scene_path("pour_default")
    setup = build_problem(cmaplan.load_scene(scene_file))
    result = plan(setup, "hybrid", seed=0, time_limit=10)
    assert result.solved
    times, positions = np.asarray(result.trajectory.times), np.asarray(result.trajectory.positions)
    waypoints = positions[times <= times[0] + SECONDS]
    trajectory = _core.time_parameterize_path(setup.robot, waypoints, default_timing())
    middle = waypoints[len(waypoints) // 2]
    handover = int(np.argmin(np.linalg.norm(np.asarray(trajectory.positions) - middle, axis=1)))
    assert 0 < handover < len(trajectory) - 1
    return scene_file, setup, result, trajectory, handover


def record_short_run(with_meshes: bool = True) -> tuple[Recording, object, str]:
    """Execute the short plan, recorded; returns the recording, the planning setup and the scene file."""
    scene_file, setup, _, trajectory, handover = short_plan()
    with ActionSimulation(setup, SimulationSettings(**SETTINGS), meshes=with_meshes) as simulation:
        recorder = Recorder(simulation, rate=25.0)
        simulation.execute(trajectory, on_step=recorder)
        # Of the scene as written (the setup's has the tool where the grasp holds it), as plan files keep it.
        fingerprint = plan_fingerprint(cmaplan.load_scene(scene_file), setup.task)
        recording = recorder.recording(
            trajectory, handover, "hybrid", str(scene_file), fingerprint, tool_path(setup, trajectory)
        )
    return recording, setup, str(scene_file)


def write_short_plan_file(folder: Path) -> Path:
    """The short plan as a plan file (``cmaplan plan --out``'s format)."""
    scene_file, setup, result, trajectory, handover = short_plan()
    fingerprint = plan_fingerprint(cmaplan.load_scene(scene_file), setup.task)
    data = result_to_dict(result, "hybrid", str(scene_file), fingerprint)
    data["trajectory"] = {
        "times": np.asarray(trajectory.times).tolist(),
        "positions": np.asarray(trajectory.positions).tolist(),
        "handover": handover,
    }
    path = folder / "short_plan.json"
    path.write_text(json.dumps(data))
    return path
