"""From a scene and its task to a planned complex motor action.

``build_problem`` gathers what the C++ planner needs from the scene and the task it names: the robot
holding the tool by the demonstration's tool frame, the collision world, the obstacles as DMP
potentials, the trained DMP and the task space regions; ``plan`` runs the hybrid planner or the DMP
baseline on it. Nothing here knows a particular task: pouring and scooping differ only in their task
files.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from .demonstrations import check_demonstration
from .files import read_json_file
from .geometry import yaw_rotation
from .grasp import Grasp, select_grasp
from .limits import MAX_PLAN_BYTES, MAX_PLAN_SECONDS, MAX_SEED, check_seed, check_time_limit
from .problem import Problem, resolve_problem
from .scene import Placement, Pose, Scene
from .schema import Key, check_json, check_version, numeric_array, to_document
from .task import TaskDefinition
from .world import TOOL, TRACE_CLEARANCE_SHARE, collision_world, grown_world

#: The planners by name, in the paper's column order (the baseline first), and how reports name them.
METHODS = tuple(name for name, *_ in _core.planners())
METHOD_LABELS = {name: label for name, label, *_ in _core.planners()}
#: The methods whose failed plans are executed as far as they go (the DMP baseline: it has no notion
#: of failure).
EXECUTES_FAILURES = frozenset(name for name, _, _, executes in _core.planners() if executes)

#: The plan files ``cmaplan plan --out`` writes and ``load_plan`` reads.
PLAN_FORMAT = "cmaplan-plan"
PLAN_VERSION = 2
#: Version 1 files carry no fingerprint of their scene: ``cmaplan simulate`` runs them only when asked
#: to ignore scene changes.
PLAN_VERSIONS_READ = (1, 2)
#: What a plan file's fingerprint hashes.
FINGERPRINT_KEYS = ("scene", "task", "demonstration")


def approach_frame(demonstration: _core.Demonstration) -> _core.Demonstration:
    """The demonstration turned about its frame's vertical (through the target) so that its approach,
    the horizontal direction from its start toward the target, is the frame's x axis: whatever way
    the demonstration was recorded, the planner reads the same motion (the DMP's generalisation, the
    goals, the offsets, the scoring's template). Unchanged when it starts above the target."""
    start = demonstration.poses[0][:3, 3]
    if np.hypot(start[0], start[1]) < 1e-3:
        return demonstration
    turn = yaw_rotation(-float(np.arctan2(-start[1], -start[0])))
    return _core.Demonstration(demonstration.t, turn @ np.asarray(demonstration.poses))


def largest_tilt(poses: np.ndarray, upright: np.ndarray) -> float:
    """The largest angle between the tool's upright axis and the vertical over poses (m, 4, 4) [rad]."""
    axes = np.asarray(poses)[:, :3, :3] @ (upright / np.linalg.norm(upright))
    return float(np.max(np.arccos(np.clip(axes[:, 2], -1.0, 1.0))))


@dataclass
class PlanningSetup:
    """A scene turned into a planning problem, with what the simulator and reports need."""

    scene: Scene
    task: TaskDefinition
    problem: _core.MotorActionProblem
    robot: _core.RobotModel  # tool frame: the demonstration's tool frame
    tool_from_body: np.ndarray  # the tool's body frame in the robot's tool frame
    demonstration: _core.Demonstration
    grasp: Grasp | None = None  # the chosen start grasp (robot.start: grasp_tool), else None


def default_timing() -> _core.TimingSettings:
    """70 % of the joint velocity limits and 50 % of the acceleration limits: at the full limits the
    simulated arm, its motors held to the URDF's effort limits with the filled cup in the hand, lags
    its trajectory by up to 0.9 rad in places; at these it follows within about 0.02 rad."""
    return _core.TimingSettings(velocity_scale=0.7, acceleration_scale=0.5)


def default_planner_settings(task: TaskDefinition | None = None) -> _core.HybridPlannerSettings:
    """The planner's defaults with :func:`default_timing`, and the task's constraint and score weights."""
    settings = _core.HybridPlannerSettings()
    settings.timing = default_timing()
    if task is not None:
        settings.constrained = task.constraint.type == "upright"
        settings.constraint_tolerance = task.constraint.tolerance
        score = task.score_settings()
        if task.tool.spin[1] - task.tool.spin[0] >= 2 * np.pi - 1e-9:
            # A tool grasped from any side is symmetric about its upright axis: its spin is no part of
            # the motion's character.
            similarity = score.similarity
            similarity.symmetry_axis = np.asarray(task.upright_axis, dtype=float)
            score.similarity = similarity
        sampler = settings.sampler
        sampler.score = score
        settings.sampler = sampler
    return settings


def paper_planner_settings(task: TaskDefinition | None = None) -> _core.HybridPlannerSettings:
    """The hybrid planner as Sobti et al. configured it, for comparisons on the same scenes: a fixed
    goal bias of 0.5 (not scaled by the top transition's weight), no trees grown from the transitions,
    one region draw per transition (no learned reach, no other IK solutions), every rollout traced
    (no coarse trace first, its retries at random, not along the arm's self-motion), every rollout in
    the obstacles' full field, and the score's raw D (no unit from the demonstration's own
    reproductions). One thread, as every configuration here.
    The task's constraint, its delivery rule and the checks that make a plan valid are kept."""
    settings = default_planner_settings(task)
    settings.goal_bias = 0.5
    settings.weighted_goal_bias = False
    settings.connect_transitions = False
    sampler = settings.sampler
    sampler.reach_candidates = 1
    sampler.collision_retries = 0
    sampler.self_motion_steps = 0
    trace = sampler.trace
    trace.null_space_steps = 0
    sampler.trace = trace
    sampler.pretrace_stride = 0
    sampler.potential_scales = [1.0]
    sampler.relative_similarity = False
    settings.sampler = sampler
    return settings


def start_grasp(problem: Problem, world: _core.CollisionWorld) -> Grasp:
    """The start grasp of a ``robot.start: grasp_tool`` scene (see :mod:`cmaplan.grasp`)."""
    scene, task, robot = problem.scene, problem.task, problem.robot
    tool_from_body = problem.tool_from_body
    # Clearance from the clutter and the target: the tool rests on the table and the hand reaches
    # down to it (the table is still checked for collision, in `world`).
    clearance_world = world.copy()
    for body in (TOOL, *robot.link_names):
        clearance_world.allow_collision(body, "table")
    upright = np.linalg.inv(tool_from_body)[:3, :3] @ np.asarray(task.upright_axis)  # in the body frame
    return select_grasp(
        scene.tool.pose.matrix(),
        task.tool.spin,
        upright,
        robot,
        tool_from_body,
        world,
        clearance_world,
        problem.home(),
        scene.seed,
        task.tool.name,
    )


def start_state(problem: Problem, world: _core.CollisionWorld) -> tuple[Scene, np.ndarray, Grasp | None]:
    """Where a plan starts: the scene as planned (for a ``start: grasp_tool`` scene, the tool where the
    chosen grasp holds it, turned about its upright axis), the start configuration, and the grasp (None
    when the scene gives its joint angles)."""
    scene = problem.scene
    if not isinstance(scene.robot.start, str):
        return scene, np.asarray(scene.robot.start, dtype=float), None
    grasp = start_grasp(problem, world)
    return dataclasses.replace(scene, tool=Placement(pose=Pose.from_matrix(grasp.tool_pose))), grasp.q, grasp


def build_problem(
    problem: Problem | Scene,
    demonstration: _core.Demonstration | None = None,
    task: TaskDefinition | None = None,
) -> PlanningSetup:
    """The planning problem of a resolved scene (:func:`cmaplan.problem.load_problem`; a Scene is
    resolved here) and its task (see the module docstring); ``task`` replaces the task when given."""
    if isinstance(problem, Scene):
        problem = resolve_problem(problem, task)
    elif task is not None:
        problem = problem.with_task(task)
    scene, task, robot = problem.scene, problem.task, problem.robot
    if demonstration is not None:
        check_demonstration(demonstration)
    demo = approach_frame(demonstration or task.load_demonstration())
    tool_from_body = problem.tool_from_body
    world = collision_world(problem)
    potential = obstacle_potential(scene)
    hand = np.linalg.inv(robot.tool)[:3, 3]  # the tip link's origin in the tool frame
    control_points = np.array([*task.tool.control_points, hand])
    dmp = _core.CartesianDmp(task.dmp_settings())
    try:
        dmp.imitate(demo.t, demo.poses)
    except ValueError as error:  # a demonstration the DMP cannot imitate
        raise task.error(f"the DMP cannot imitate the demonstration: {error}", ("demonstration",)) from None

    target = scene.target.pose.matrix()
    final = demo.poses[-1]
    try:
        goal_region = task.goal_region(target, final)
    except ValueError as error:  # tolerances that make no region about the demonstration's final pose
        raise task.error(str(error), ("goal",)) from None
    demonstration_start = float(demo.poses[0][2, 3])
    task.check_transition_height(demonstration_start)
    transition_region = task.transition.tsr(target, demonstration_start)

    scene, start, grasp = start_state(problem, world)
    upright = np.asarray(task.upright_axis)
    heading = None if task.heading_axis is None else np.asarray(task.heading_axis)
    spill = task.spill
    lean = final[:3, :3] @ upright
    table_top = scene.table_top()
    action = _core.MotorActionProblem(
        robot=robot,
        world=world,
        potential=potential,
        control_points=control_points,
        dmp=dmp,
        transition_region=transition_region,
        goal_region=goal_region,
        start=start,
        upright_axis=upright,
        spill_radius=0.0 if spill is None else spill.radius,
        spill_tilt=np.pi if spill is None else spill.tilt,
        goal_approach_offset=-float(final[0, 3]),  # the demonstration ends this far before the target's axis
        heading_axis=heading,
        goal_lateral_offset=float(final[1, 3]),  # and this far to the left of its approach
        goal_lean_angle=float(np.arctan2(lean[1], lean[0])) if np.hypot(lean[0], lean[1]) > 1e-3 else 0.0,
        delivery=task.delivery_rule(
            target, table_top, largest_tilt(demo.poses, upright), task.demonstration_drag(demo.poses)
        ),
        clearance_world=grown_world(problem, world),
        trace_clearance_world=grown_world(problem, world, TRACE_CLEARANCE_SHARE),
    )
    return PlanningSetup(scene, task, action, robot, tool_from_body, demo, grasp)


def obstacle_potential(
    scene: Scene, settings: _core.ObstaclePotentialSettings | None = None
) -> _core.ObstaclePotential:
    """The field of the scene's obstacles that its DMP rollouts avoid (the default settings unless given)."""
    obstacles = [
        ("box", np.asarray(o.size), o.pose.matrix())
        if o.type == "box"
        else ("cylinder", np.array([o.radius, o.length]), o.pose.matrix())
        for o in scene.obstacles
    ]
    return _core.ObstaclePotential(obstacles, settings or _core.ObstaclePotentialSettings())


def plan(
    setup: PlanningSetup,
    method: str = "hybrid",
    seed: int = 0,
    time_limit: float | None = 10.0,
    settings: _core.HybridPlannerSettings | None = None,
) -> _core.PlanResult:
    """Plan with the hybrid planner (``"hybrid"``) or the obstacle-aware DMP alone (``"dmp"``).

    ``time_limit`` [s] is a finite number > 0, or None for no wall-clock limit (the settings'
    ``max_iterations`` bounds the planner: the same seed gives the same plan on any machine).
    ``seed`` is an integer in [0, 2**64 - 1]. Other values raise ValueError.
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of: {', '.join(METHODS)}")
    seed = check_seed(seed)
    time_limit = check_time_limit(time_limit)
    settings = settings or default_planner_settings(setup.task)
    settings.seed = seed
    settings.time_limit = 0.0 if time_limit is None else time_limit  # 0: the planner's "no limit"
    return _core.plan(method, setup.problem, settings)


def validation_settings(setup: PlanningSetup, result: _core.PlanResult) -> _core.ValidationSettings:
    """How to re-check a plan independently of the planner: every state and edge, the limits, and
    (when the task keeps a constraint) the tool's upright axis vertical over the motion-planned part."""
    return plan_validation_settings(setup.task, result.trajectory_handover)


def plan_validation_settings(task: TaskDefinition, handover: int) -> _core.ValidationSettings:
    """:func:`validation_settings` of a trajectory whose motion-planned part ends at sample ``handover``."""
    settings = _core.ValidationSettings(upright_axis=np.asarray(task.upright_axis))
    if task.constraint.type == "upright":
        settings.upright_begin, settings.upright_end = 0, handover + 1
    return settings


# -- plan files ----------------------------------------------------------------------------------------


def plan_fingerprint(scene: Scene, task: TaskDefinition) -> dict[str, str]:
    """Content hashes (SHA-256) of what a plan was made for: the scene as parsed (comments and layout do
    not count) with its robot's URDF file when it names one, the task as parsed, and the demonstration's
    file. A plan file keeps them, so that ``cmaplan simulate`` can tell a scene, task or demonstration
    that changed after planning."""

    def digest(data: bytes) -> str:
        return hashlib.sha256(data).hexdigest()

    def document(obj) -> bytes:
        return json.dumps(to_document(obj), sort_keys=True).encode()

    urdf = scene.urdf_path()
    return {
        "scene": digest(document(scene) + (urdf.read_bytes() if urdf is not None else b"")),
        "task": digest(document(task)),
        "demonstration": digest(Path(task.demonstration_path()).read_bytes()),
    }


def fingerprint_changes(recorded: dict[str, str], scene: Scene, task: TaskDefinition) -> list[str]:
    """What changed since a plan was made (``"scene"``, ``"task"``, ``"demonstration"``), by the plan's
    recorded fingerprint."""
    now = plan_fingerprint(scene, task)
    return [name for name in FINGERPRINT_KEYS if recorded.get(name) != now[name]]


def result_to_dict(
    result: _core.PlanResult,
    method: str,
    scene_file: str | None = None,
    fingerprint: dict[str, str] | None = None,
) -> dict:
    """A plan as JSON-ready data (what ``cmaplan plan --out`` writes); ``fingerprint`` is the
    :func:`plan_fingerprint` of its scene and task."""
    transition = result.transition
    score = transition.score
    return {
        "format": PLAN_FORMAT,
        "version": PLAN_VERSION,
        "scene": scene_file,
        "fingerprint": fingerprint,
        "method": method,
        "seed": result.seed,
        "status": result.status.label,
        "message": result.message,
        "handover": result.handover,
        "path": result.path.tolist(),
        "trajectory": {
            "times": result.trajectory.times.tolist(),
            "positions": result.trajectory.positions.tolist(),
            "handover": result.trajectory_handover,
        },
        "execution_seconds": result.trajectory.duration if len(result.trajectory) else 0.0,
        "dmp_times": list(result.dmp_times),
        "transition": {
            "q": transition.q.tolist(),
            "goal": transition.goal.tolist(),
            "score": {
                "dtw": score.dtw,
                "discontinuity": score.discontinuity,
                "completion": score.completion,
                "score": score.score,
                "accepted": score.accepted,
            },
        },
        "stats": result.stats,
        "versions": {"cmaplan": _core_version()},
    }


def _core_version() -> str:
    from . import __version__

    return __version__


@dataclass
class PlanFile:
    """A plan read back from a ``cmaplan plan --out`` file."""

    path: str
    scene_file: str
    method: str
    seed: int
    status: str
    trajectory: _core.JointTrajectory
    handover: int
    version: int = PLAN_VERSION
    fingerprint: dict[str, str] | None = None  # None in a version 1 file, which carries none


#: The keys of a plan file that :func:`load_plan` reads (a file holds more: see :func:`result_to_dict`).
PLAN_KEYS = (
    Key("format", "string", constant=PLAN_FORMAT),
    Key("scene", "string", non_empty=True, expected="the scene file's path"),
    Key("method", "string", choices=METHODS),
    Key("seed", "integer", minimum=0, maximum=MAX_SEED, expected="an integer >= 0 (at most 2**64 - 1)"),
    Key("status", "string"),
    Key("trajectory", "object"),
)
#: The keys of a plan file's ``trajectory``.
TRAJECTORY_KEYS = (
    Key("times", "list"),
    Key("positions", "list"),
    Key("handover", "integer", expected="an index into the trajectory's samples"),
)


def load_plan(path: str | os.PathLike) -> PlanFile:
    """Read and check a plan file; errors say what was expected and what was found.

    The scene is looked up as written in the plan, then relative to the plan file's folder. Version
    1 files (without a fingerprint of their scene) are read with ``fingerprint`` None. A plan longer
    than :data:`~cmaplan.limits.MAX_PLAN_SECONDS` or a file larger than
    :data:`~cmaplan.limits.MAX_PLAN_BYTES` is refused.

    Raises
    ------
    FileNotFoundError
        When the plan file, or the scene file it names, does not exist.
    ValueError
        For anything else wrong, naming the plan file and the key.
    """
    path = Path(path)
    data = read_json_file(path, "plan file", MAX_PLAN_BYTES)

    def fail(message: str) -> ValueError:
        return ValueError(f"{path}: {message}")

    if not isinstance(data, dict):
        raise fail(f"expected a JSON object, found {type(data).__name__}")
    check_version(data.get("version"), PLAN_VERSIONS_READ, fail, typed=False)
    check_json(data, PLAN_KEYS, fail, strict=False)
    check_json(data["trajectory"], TRAJECTORY_KEYS, fail, prefix="trajectory.", strict=False)
    times, positions, handover = _plan_trajectory(data["trajectory"], fail)
    return PlanFile(
        path=str(path),
        scene_file=str(_plan_scene_file(path, data["scene"])),
        method=data["method"],
        seed=data["seed"],
        status=data["status"],
        trajectory=_core.JointTrajectory(times, positions),
        handover=handover,
        version=data["version"],
        fingerprint=_plan_fingerprint_of(data, fail),
    )


def _plan_trajectory(trajectory, fail) -> tuple[np.ndarray, np.ndarray, int]:
    times = numeric_array(trajectory["times"], "trajectory.times", fail, (None,))
    # A plan that did not solve has no samples: an empty list of positions.
    positions = numeric_array(
        trajectory["positions"], "trajectory.positions", fail, (len(times), None), empty_ok=len(times) == 0
    )
    if positions.shape[1] < 1 and len(times):
        raise fail(f"key 'trajectory.positions': expected at least one joint, found shape {positions.shape}")
    if len(times) > 1 and not np.all(np.diff(times) > 0):
        raise fail("key 'trajectory': expected increasing times")
    if len(times) > 1 and times[-1] - times[0] > MAX_PLAN_SECONDS:
        raise fail(
            f"key 'trajectory.times': expected a plan of at most {MAX_PLAN_SECONDS:g} s, "
            f"found {times[-1] - times[0]:.6g} s"
        )
    handover = trajectory["handover"]
    if not 0 <= handover < max(len(times), 1):
        raise fail(
            f"key 'trajectory.handover': expected an index into the {len(times)} samples, found {handover!r}"
        )
    return times, positions, handover


def _plan_scene_file(path: Path, written: str) -> Path:
    written = Path(written)
    scene_file = written
    if not written.is_absolute() and not written.exists():
        scene_file = path.parent / written
    if not scene_file.exists():
        looked = str(written) if scene_file == written else f"{written} and {scene_file}"
        raise FileNotFoundError(f"{path}: the plan's scene file was not found (looked for {looked})")
    return scene_file


def _plan_fingerprint_of(data: dict, fail) -> dict[str, str] | None:
    if data["version"] == 1:
        return None
    fingerprint = data.get("fingerprint")
    valid = isinstance(fingerprint, dict) and all(
        isinstance(fingerprint.get(key), str) for key in FINGERPRINT_KEYS
    )
    if not valid:
        raise fail(
            f"key 'fingerprint': expected the content hashes of the plan's {', '.join(FINGERPRINT_KEYS)}, "
            f"found {fingerprint!r:.80}"
        )
    return {key: fingerprint[key] for key in FINGERPRINT_KEYS}
