"""``cmaplan demo``: the paper's experiment on a task's shipped cluttered scene, planned by both methods.

Loads the task's default scene (``pour_default``, ``scoop_default``) and its demonstration, plans with
the obstacle-aware DMP alone (the paper's baseline) and with the hybrid planner, validates both timed
trajectories independently, executes them in physics (the baseline as far as its IK trace reached even
when it failed; the hybrid planner only a solved plan) and counts the beads the task's success measure
counts (poured into the bowl, held in the scoop). It prints a summary per method and writes to the
report folder:

- ``plan_dmp.json``, ``plan_hybrid.json``: the plans (``cmaplan plan --out``'s format);
- ``runs.jsonl``: a run record per method (:mod:`cmaplan.records`' format, ``level`` null);
- ``summary.json``: the plans' and the executions' figures per method;
- ``scene.png``: the scene before the motion; ``path_hybrid.png``, ``path_dmp.png``: the planned tool
  path (the demonstration's tool frame), the motion-planned part in
  :data:`~cmaplan.render.PLANNED_COLOUR`, the DMP's in :data:`~cmaplan.render.DMP_COLOUR`;
  ``action_hybrid_1.png`` .. ``action_hybrid_4.png``: the hybrid execution at :data:`ACTION_FRAMES` of its
  trajectory; ``end_hybrid.png``, ``end_dmp.png``: the executions' end states after settling;
- ``recording_dmp.json``, ``recording_hybrid.json``: each execution's states over time
  (:mod:`cmaplan.recording`; ``cmaplan replay`` shows one in a browser), and ``action_dmp.webp``,
  ``action_hybrid.webp``: each execution in motion (:mod:`cmaplan.animation`), its phases captioned.

The robot is drawn with its visual meshes (:mod:`cmaplan.visuals`). What it is doing goes to stderr:
which planner runs, how far each execution and each animation got.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import _core, animation, benchmark, render
from .files import write_json_atomically
from .planning import (
    PlanningSetup,
    build_problem,
    plan,
    plan_fingerprint,
    result_to_dict,
    validation_settings,
)
from .progress import Progress, say
from .recording import Recorder, write_recording
from .records import new_record, plan_fields, simulation_fields, write_records
from .report import METHOD_LABELS, METHODS
from .robot import with_robot
from .scene import load_scene, save_scene, scene_path
from .simulation import ActionSimulation, SimulationResult, SimulationSettings

#: The animations' size [pixels]: small enough to keep, large enough to see the beads.
ANIMATION_SIZE = (480, 360)
#: When the pictures of the hybrid execution are taken: fractions of its trajectory's duration.
ACTION_FRAMES = (0.25, 0.6, 0.75, 1.0)


def draw_path(
    simulation: ActionSimulation, setup: PlanningSetup, trajectory: _core.JointTrajectory, handover: int
) -> list[int]:
    """Markers along a trajectory's tool frame (the demonstration's: a cup's rim centre): before
    ``handover`` in ``render.PLANNED_COLOUR``, from it on in ``render.DMP_COLOUR``; the marker bodies."""
    return render.add_plan_path(simulation.p, simulation.client, tool_path(setup, trajectory), handover)


def tool_path(setup: PlanningSetup, trajectory: _core.JointTrajectory) -> np.ndarray:
    """The positions (n, 3) of a trajectory's tool frame (the demonstration's: a cup's rim centre)."""
    return np.asarray(setup.robot.tool_poses(np.asarray(trajectory.positions)))[:, :3, 3].reshape(-1, 3)


def picture(simulation: ActionSimulation, camera: render.Camera, path: Path, written: list[Path]) -> None:
    """Render a simulation world, write the PNG and note its path in ``written``."""
    written.append(render.write_png(path, render.render(simulation.p, simulation.client, camera)))


def simulate_method(
    setup: PlanningSetup,
    result: _core.PlanResult,
    settings: SimulationSettings,
    camera: render.Camera,
    out: Path,
    method: str,
    gui: bool,
    written: list[Path],
    recorded: tuple[str, dict[str, str]],
) -> SimulationResult:
    """Execute a plan in physics, record it and picture it: its end state (``end_METHOD.png``), for the
    hybrid planner the execution at :data:`ACTION_FRAMES` (``action_hybrid_K.png``, seen from the side
    of the target by ``render.action_camera``), and the whole execution (``recording_METHOD.json``,
    rendered afterwards as ``action_METHOD.webp`` at :data:`ANIMATION_SIZE`); the files' paths are
    appended to ``written``. ``recorded``: the scene file and the plan's fingerprint, for the recording."""
    trajectory = result.trajectory
    with ActionSimulation(setup, settings, gui=gui, meshes=True) as simulation:
        duration = float(trajectory.duration)
        frames = list(ACTION_FRAMES) if method == "hybrid" else []
        close = render.action_camera(setup.scene, camera.width, camera.height)
        taken: list[Path] = []
        recorder = Recorder(simulation)
        settle = settings.hold_after + settings.settle_after
        bar = Progress(round(duration + settle, 1), unit="s simulated", what=f"  executing {method}:")

        def on_step(t: float) -> None:
            recorder(t)
            bar.update(round(t, 1))
            # Each frame once, at the first step at or after its time (the last motion step reaches 1.0).
            if len(taken) < len(frames) and t >= frames[len(taken)] * duration - 1e-9:
                picture(simulation, close, out / f"action_{method}_{len(taken) + 1}.png", taken)

        executed = simulation.execute(trajectory, on_step=on_step)
        bar.update(bar.total)
        if len(taken) != len(frames):
            raise RuntimeError(
                f"expected {len(frames)} pictures of the {method} execution, took {len(taken)}"
            )
        written += taken
        picture(simulation, camera, out / f"end_{method}.png", written)
        scene_file, fingerprint = recorded
        recording = recorder.recording(
            trajectory,
            result.trajectory_handover,
            method,
            scene_file,
            fingerprint,
            tool_path(setup, trajectory),
        )
        written.append(write_recording(out / f"recording_{method}.json", recording))
        written.append(
            animate_execution(simulation, recording, out / f"action_{method}.webp", METHOD_LABELS[method])
        )
    return executed


def animate_execution(simulation: ActionSimulation, recording, path: Path, title: str) -> Path:
    """The animation of a recorded execution, seen by :func:`render.animation_camera`, with progress."""
    camera = render.animation_camera(simulation.scene, *ANIMATION_SIZE)
    bar = Progress(len(animation.frame_times(recording)), unit="frames", what=f"  rendering {path.name}:")
    return animation.animate(simulation, recording, path, camera, title, on_frame=bar.advance)


def run_record(
    setup: PlanningSetup,
    method: str,
    seed: int,
    scene_name: str,
    result: _core.PlanResult,
    simulated: SimulationResult | None,
) -> dict:
    """The run record of one method (see :mod:`cmaplan.records`): a single scene, so no clutter level."""
    task = setup.task
    record = new_record(
        benchmark.run_key(task.name, "demo", 0, method, seed), task, None, 0, scene_name, method, seed
    )
    record.update(plan_fields(result))
    if simulated is not None:
        record.update(simulation_fields(simulated))
    return record


def _report_line(setup: PlanningSetup, method: str, entry: dict, checked) -> str:
    line = f"  {METHOD_LABELS[method]:>18}: {entry['status']:<12}"
    line += f" computation {entry['computation_seconds']:.3f} s"
    if entry["status"] == "solved":
        line += f", score {entry['score']:.2f}"
        line += ", validated" if checked.valid else f", INVALID: {checked.summary()}"
    else:
        line += f" ({entry['message']})"
    beads = entry["beads"]
    if beads is None:
        return line + "; not executed"
    contacts = ", ".join(entry["contacts"]) or "none"
    line += f"\n  {'':>18}  executed {entry['execution_seconds']:.2f} s"
    line += " (as far as the plan reached)" if entry["status"] != "solved" else ""
    task = setup.task
    if task.success.measure == "in_target":
        line += f": {beads['target']} of {beads['total']} beads in the {task.target.name}"
    else:
        line += f": {beads['tool']} of {beads['total']} beads held in the {task.tool.name}"
        line += f" {entry['tool_height']:.2f} m above the table"
    line += f" (success from {task.success.min_beads}), contacts: {contacts}"
    if entry["tool_dropped"]:
        line += f", the {task.tool.name} was dropped"
    return line


def run_demo(
    seed: int = 0,
    out: str = "reports/demo",
    time_limit: float = 10.0,
    gui: bool = False,
    task: str = "pour",
    robot: str | None = None,
) -> int:
    """Plan, validate, execute and picture both methods on a shipped task's default scene (see the
    module docstring).

    ``gui=True`` shows the executions in a pybullet window. ``robot`` replaces the scene's robot (a
    shipped robot's name or a URDF file's path); the scene is then written into ``out`` as
    ``<task>_default_<robot>.yaml``, which the plan files and recordings name. Returns 0 when the
    hybrid plan is solved, valid and executed; 1 otherwise.
    """
    scene_file = scene_path(f"{task}_default")
    scene = load_scene(scene_file)
    folder = Path(out)
    if robot is not None:
        scene = with_robot(scene, robot)
        folder.mkdir(parents=True, exist_ok=True)
        scene_file = str(folder / f"{task}_default_{Path(robot).stem}.yaml")
        save_scene(scene, scene_file)
        scene = load_scene(scene_file)
    scene_name = Path(scene_file).stem
    setup = build_problem(scene)
    fingerprint = plan_fingerprint(scene, setup.task)
    world = setup.problem.world
    settings = SimulationSettings(seed=seed)
    camera = render.scene_camera(setup.scene)
    print(
        f"cmaplan demo: {setup.task.name}, {Path(scene_file).name}: {len(setup.scene.obstacles)} obstacles, "
        f"seed {seed}"
    )
    summary = {
        "task": setup.task.name,
        "scene": str(scene_file),
        "seed": seed,
        "beads": setup.task.content.count,
        "measure": setup.task.success.measure,
        "success_beads": setup.task.success.min_beads,
        "methods": {},
    }
    results, checks = {}, {}
    written: list[Path] = []
    for method in METHODS:
        say(f"  planning {METHOD_LABELS[method]} (at most {time_limit:g} s)")
        result = plan(setup, method, seed=seed, time_limit=time_limit)
        results[method] = result
        checks[method] = None
        if result.solved:
            checks[method] = _core.validate_trajectory(
                world, result.trajectory, validation_settings(setup, result)
            )
        data = result_to_dict(result, method, str(scene_file), fingerprint)
        write_json_atomically(folder / f"plan_{method}.json", data)

    # The pictures before the motion, in a world of their own: the markers never meet an execution.
    with render.start_simulation(setup, settings) as pictures:
        picture(pictures, camera, folder / "scene.png", written)
        for method in METHODS:
            trajectory = results[method].trajectory
            if len(trajectory) == 0:
                continue
            markers = draw_path(pictures, setup, trajectory, results[method].trajectory_handover)
            picture(pictures, camera, folder / f"path_{method}.png", written)
            for marker in markers:
                pictures.p.removeBody(marker, physicsClientId=pictures.client)

    records = []
    for method in METHODS:
        result, checked = results[method], checks[method]
        executable = benchmark.executes(result, method)
        simulated = (
            simulate_method(
                setup, result, settings, camera, folder, method, gui, written, (str(scene_file), fingerprint)
            )
            if executable
            else None
        )
        record = run_record(setup, method, seed, scene_name, result, simulated)
        records.append(record)
        score = result.transition.score
        entry = {
            "status": record["status"],
            "message": record["message"],
            "computation_seconds": record["computation_seconds"],
            "execution_seconds": record["execution_seconds"],
            "score": round(score.score, 4),
            "dtw": round(score.dtw, 3),
            "completion": round(score.completion, 3),
            "valid": None if checked is None else checked.valid,
            "simulated": simulated is not None,
            "beads": record["beads"],
            "delivered": record["delivered"],
            "contacts": record["contacts"],
            "moved_obstacles": record["moved_obstacles"],
            "tool_dropped": record["tool_dropped"],
            "tool_height": None if simulated is None else simulated.tool_height,
            "max_tracking_error": record["max_tracking_error"],
            "simulation_seconds": record["simulation_seconds"],
        }
        summary["methods"][method] = entry
        print(_report_line(setup, method, entry, checked))
    write_records(folder / "runs.jsonl", records)
    summary["pictures"] = [path.name for path in written if path.suffix != ".json"]
    summary["recordings"] = [path.name for path in written if path.suffix == ".json"]
    write_json_atomically(folder / "summary.json", summary)
    print(f"  plans, runs, summary and pictures written to {out}/")
    hybrid = summary["methods"]["hybrid"]
    return 0 if hybrid["status"] == "solved" and hybrid["valid"] and hybrid["simulated"] else 1
