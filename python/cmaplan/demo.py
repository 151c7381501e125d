"""``cmaplan demo``: an end-to-end run on the shipped pouring scene.

Loads the scene, builds the robot holding the cup and the collision world, grasps the cup by IK from
the robot's home posture, samples transition configurations around the bowl from the pouring task
space region, and reports what it found.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from . import _core
from .scene import load_scene, scene_path
from .world import PANDA_HOME, collision_world


def write_json_atomically(path: Path, data: dict) -> None:
    """Write ``data`` as JSON to ``path`` through a temporary file, so no half-written file remains."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=2)
            f.write("\n")
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def grasp_configuration(scene, robot: _core.RobotModel, world: _core.CollisionWorld, seed: int) -> np.ndarray:
    """IK to the cup's start pose, nearest the home posture, collision-free."""
    settings = _core.IkSettings(mode=_core.IkMode.DISTANCE, timeout=0.0, max_restarts=200, seed=seed)
    solver = _core.IkSolver(robot, settings)
    result = solver.solve(scene.cup.pose.matrix(), PANDA_HOME)
    if not result.success:
        raise ValueError("no IK solution grasps the cup at its start pose; move the cup within reach")
    if not world.is_valid(result.q):
        contacts = ", ".join(f"{a}-{b}" for a, b in world.contacts(result.q))
        raise ValueError(f"the grasp configuration is in collision ({contacts})")
    return result.q


def run_demo(seed: int = 0, out: str = "reports/demo") -> int:
    scene = load_scene(scene_path("pour_default"))
    robot = scene.robot_model()
    world = collision_world(scene, robot)
    started = time.perf_counter()
    start = grasp_configuration(scene, robot, world, seed)

    region = scene.transition_region()
    solver = _core.IkSolver(robot, _core.IkSettings(timeout=0.0, max_restarts=20, seed=seed + 1))
    candidates = region.sample(200, seed)
    reached, valid, best = 0, 0, None
    for pose in candidates:
        result = solver.solve(pose, start)
        if not result.success:
            continue
        reached += 1
        if world.is_valid(result.q):
            valid += 1
            clearance = world.clearance(result.q)
            if best is None or clearance > best[0]:
                best = (clearance, result.q)
    elapsed = time.perf_counter() - started

    summary = {
        "scene": "pour_default",
        "seed": seed,
        "robot": robot.name,
        "start_configuration": start.round(4).tolist(),
        "start_clearance_m": round(world.clearance(start), 4),
        "transition_samples": len(candidates),
        "transition_ik_solved": reached,
        "transition_valid": valid,
        "best_transition_clearance_m": None if best is None else round(best[0], 4),
        "best_transition_configuration": None if best is None else best[1].round(4).tolist(),
        "seconds": round(elapsed, 3),
    }
    print(f"cmaplan demo: {robot.name} grasps the cup (clearance {summary['start_clearance_m']} m)")
    print(
        f"  transition region around the bowl: {len(candidates)} samples, {reached} reachable by IK, "
        f"{valid} collision-free"
    )
    if best is not None:
        print(f"  most open transition configuration: clearance {best[0]:.3f} m")
    print(f"  {elapsed:.2f} s; summary written to {Path(out) / 'summary.json'}")
    write_json_atomically(Path(out) / "summary.json", summary)
    return 0
