"""From a scene and a demonstration to a planned complex motor action.

``build_problem`` gathers what the C++ planner needs: the robot holding the cup by its rim frame (the
frame the pouring demonstration is recorded in), the collision world, the obstacles as DMP
potentials, the trained DMP and the task space regions; ``plan`` runs the hybrid planner or the DMP
baseline on it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from .demonstrations import demonstration_path, load_demonstration
from .scene import Scene
from .world import PANDA_HOME, collision_world, translation

METHODS = ("hybrid", "dmp")

#: The plan files ``cmaplan plan --out`` writes and ``load_plan`` reads.
PLAN_FORMAT = "cmaplan-plan"
PLAN_VERSION = 1

#: A rollout may lean the cup at most this far from upright [rad] ...
POUR_SPILL_TILT = float(np.radians(45.0))
#: ... until its rim centre is within the bowl's radius plus this margin [m] of the rollout's goal
#: (horizontally; the goal is the demonstration's end over the near side of the bowl).
POUR_SPILL_MARGIN = 0.02


def _yaw_rotation(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    r = np.eye(4)
    r[:2, :2] = [[c, -s], [s, c]]
    return r


def _minimal_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation about a @ b's perpendicular that takes unit vector a onto unit vector b."""
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        axis = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        s, c = 0.0, -1.0
        axis /= np.linalg.norm(axis)
        return 2 * np.outer(axis, axis) - np.eye(3)
    k = axis / s
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * skew + (1 - c) * skew @ skew


@dataclass
class PlanningSetup:
    """A scene turned into a planning problem, with what the simulator and reports need."""

    scene: Scene
    problem: _core.MotorActionProblem
    robot: _core.RobotModel  # tool frame: the cup's rim centre
    tool_from_cup: np.ndarray  # the cup's base frame in the tool frame
    demonstration: _core.Demonstration


def default_dmp_settings() -> _core.DmpSettings:
    """Pouring generalises by a rotation about the vertical: 'up' must stay up."""
    return _core.DmpSettings(generalisation=_core.Generalisation.Z_ROTATION_DILATATION)


def default_timing() -> _core.TimingSettings:
    """70 % of the joint velocity limits and 50 % of the acceleration limits: at the full limits the
    simulated arm, its motors held to the URDF's effort limits with the filled cup in the hand, lags
    its trajectory by up to 0.9 rad in places; at these it follows within about 0.02 rad."""
    return _core.TimingSettings(velocity_scale=0.7, acceleration_scale=0.5)


def default_planner_settings() -> _core.HybridPlannerSettings:
    """The planner's defaults with :func:`default_timing`."""
    settings = _core.HybridPlannerSettings()
    settings.timing = default_timing()
    return settings


def grasp_configuration(
    scene: Scene, robot: _core.RobotModel, tool_from_cup: np.ndarray, seed: int
) -> np.ndarray:
    """IK to the cup's start pose, nearest the home posture (the planner checks it for collision)."""
    settings = _core.IkSettings(mode=_core.IkMode.DISTANCE, timeout=0.0, max_restarts=200, seed=seed)
    target = scene.cup.pose.matrix() @ np.linalg.inv(tool_from_cup)
    result = _core.IkSolver(robot, settings).solve(target, PANDA_HOME)
    if not result.success:
        raise ValueError("no IK solution grasps the cup at its start pose; move the cup within reach")
    return result.q


def build_problem(scene: Scene, demonstration: _core.Demonstration | None = None) -> PlanningSetup:
    """The planning problem of a pouring scene (see the module docstring)."""
    if scene.task.type != "pour":
        raise ValueError(
            f"task type {scene.task.type!r} is not supported by this planner yet (expected 'pour')"
        )
    demo = demonstration or load_demonstration(demonstration_path("pour"))
    cup = scene.cup
    tool_from_cup = translation(0.0, 0.0, -cup.height)  # the demonstration's tool frame is the rim centre
    robot = scene.robot_model().with_tool(scene.cup.grasp.matrix() @ np.linalg.inv(tool_from_cup))
    world = collision_world(scene, robot, tool_from_cup)
    obstacles = [
        ("box", np.asarray(o.size), o.pose.matrix())
        if o.type == "box"
        else ("cylinder", np.array([o.radius, o.length]), o.pose.matrix())
        for o in scene.obstacles
    ]
    potential = _core.ObstaclePotential(obstacles)
    control_points = np.array(
        [
            [0.0, 0.0, -cup.height / 2],  # cup body
            [cup.radius, 0.0, 0.0],  # rim, both sides
            [-cup.radius, 0.0, 0.0],
            np.linalg.inv(robot.tool)[:3, 3],  # the hand: the tip link's origin in the tool frame
        ]
    )
    dmp = _core.CartesianDmp(default_dmp_settings())
    dmp.imitate(demo.t, demo.poses)

    bowl = scene.bowl.pose.matrix()
    final = demo.poses[-1]
    tilt = float(np.arccos(np.clip(final[2, 2], -1.0, 1.0)))
    goal_overrides = dict(height=float(final[2, 3]), tilt=tilt, cup_height=0.0)
    goal_settings = _core.PouringGoalSettings(**goal_overrides)
    goal_region = _core.pouring_goal_region(bowl, goal_settings)
    transition_region = _core.pouring_transition_region(bowl, scene.task.transition_settings())

    start = (
        grasp_configuration(scene, robot, tool_from_cup, scene.seed)
        if isinstance(scene.robot.start, str)
        else np.asarray(scene.robot.start, dtype=float)
    )
    # The baseline's goal: the demonstration's final pose over the bowl, facing away from the cup.
    cup_start = (robot.tool_pose(start))[:3, 3]
    approach = bowl[:3, 3] - cup_start
    yaw = float(np.arctan2(approach[1], approach[0]))
    nominal_goal = translation(*bowl[:3, 3]) @ _yaw_rotation(yaw) @ translation(final[0, 3], 0.0, final[2, 3])
    # The demonstration's final tilt toward the bowl, reached from the start orientation by tilting
    # only (the cup's spin about its axis is the start's, as in the transition sampler).
    start_rotation = robot.tool_pose(start)[:3, :3]
    goal_axis = _yaw_rotation(yaw)[:3, :3] @ final[:3, 2]
    nominal_goal[:3, :3] = _minimal_rotation(start_rotation[:, 2], goal_axis) @ start_rotation
    problem = _core.MotorActionProblem(
        robot=robot,
        world=world,
        potential=potential,
        control_points=control_points,
        dmp=dmp,
        transition_region=transition_region,
        goal_region=goal_region,
        nominal_goal=nominal_goal,
        start=start,
        upright_axis=np.array([0.0, 0.0, 1.0]),
        spill_radius=scene.bowl.radius + POUR_SPILL_MARGIN,
        spill_tilt=POUR_SPILL_TILT,
        goal_approach_offset=-float(final[0, 3]),  # the demonstration ends this far before the bowl's axis
    )
    return PlanningSetup(scene, problem, robot, tool_from_cup, demo)


def plan(
    setup: PlanningSetup,
    method: str = "hybrid",
    seed: int = 0,
    time_limit: float = 10.0,
    settings: _core.HybridPlannerSettings | None = None,
) -> _core.PlanResult:
    """Plan with the hybrid planner (``"hybrid"``) or the obstacle-aware DMP alone (``"dmp"``)."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of: {', '.join(METHODS)}")
    settings = settings or default_planner_settings()
    settings.seed = seed
    settings.time_limit = time_limit
    if method == "dmp":
        return _core.plan_dmp_baseline(setup.problem, settings.sampler, seed, settings.timing)
    return _core.HybridPlanner(setup.problem, settings).solve()


def result_to_dict(result: _core.PlanResult, method: str, scene_file: str | None = None) -> dict:
    """A plan as JSON-ready data (what ``cmaplan plan --out`` writes)."""
    transition = result.transition
    score = transition.score
    return {
        "format": PLAN_FORMAT,
        "version": PLAN_VERSION,
        "scene": scene_file,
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


def load_plan(path: str | os.PathLike) -> PlanFile:
    """Read and check a plan file; errors say what was expected and what was found.

    The scene is looked up as written in the plan, then relative to the plan file's folder.

    Raises
    ------
    FileNotFoundError
        When the plan file, or the scene file it names, does not exist.
    ValueError
        For anything else wrong, naming the plan file and the key.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"plan file not found: {path}") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: expected a plan file, found a directory") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"{path}: not a JSON plan file ({error})") from None

    def fail(message: str) -> ValueError:
        return ValueError(f"{path}: {message}")

    def integer(value) -> bool:
        return isinstance(value, int) and not isinstance(value, bool)

    if not isinstance(data, dict):
        raise fail(f"expected a JSON object, found {type(data).__name__}")
    if data.get("format") != PLAN_FORMAT:
        raise fail(f"key 'format': expected {PLAN_FORMAT!r}, found {data.get('format')!r}")
    if not integer(data.get("version")) or data["version"] != PLAN_VERSION:
        raise fail(f"key 'version': expected {PLAN_VERSION}, found {data.get('version')!r}")
    for key in ("scene", "method", "seed", "status", "trajectory"):
        if key not in data:
            raise fail(f"missing key {key!r}")
    if data["method"] not in METHODS:
        raise fail(f"key 'method': expected one of {', '.join(METHODS)}, found {data['method']!r}")
    if not isinstance(data["scene"], str) or not data["scene"]:
        raise fail(f"key 'scene': expected the scene file's path, found {data['scene']!r}")
    if not integer(data["seed"]) or data["seed"] < 0:
        raise fail(f"key 'seed': expected an integer >= 0, found {data['seed']!r}")
    if not isinstance(data["status"], str):
        raise fail(f"key 'status': expected a string, found {data['status']!r}")
    trajectory = data["trajectory"]
    if not isinstance(trajectory, dict) or not {"times", "positions", "handover"} <= trajectory.keys():
        raise fail("key 'trajectory': expected an object with 'times', 'positions' and 'handover'")
    arrays = {}
    for key in ("times", "positions"):
        try:
            values = np.asarray(trajectory[key])
        except ValueError:  # rows of different lengths
            values = None
        if values is None or values.dtype.kind not in "iuf":
            kinds = {"U": "strings", "b": "booleans", "O": "nulls, objects or mixed values"}
            found = "rows of different lengths" if values is None else kinds.get(values.dtype.kind, "others")
            raise fail(f"key 'trajectory.{key}': expected numbers, found {found}")
        arrays[key] = values.astype(float)
    times, positions = arrays["times"], arrays["positions"]
    if times.shape == (0,) and positions.shape == (0,):  # a plan that did not solve: no samples
        positions = positions.reshape(0, 0)
    elif times.ndim != 1 or positions.ndim != 2 or len(times) != len(positions) or positions.shape[1] < 1:
        raise fail(
            f"key 'trajectory': expected n times and n x dof positions (dof >= 1), found shapes "
            f"{times.shape} and {positions.shape}"
        )
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(positions))):
        raise fail("key 'trajectory': expected finite numbers, found NaN or infinity")
    if len(times) > 1 and not np.all(np.diff(times) > 0):
        raise fail("key 'trajectory': expected increasing times")
    handover = trajectory["handover"]
    if not integer(handover) or not 0 <= handover < max(len(times), 1):
        raise fail(
            f"key 'trajectory.handover': expected an index into the {len(times)} samples, found {handover!r}"
        )
    written = Path(data["scene"])
    scene_file = written
    if not written.is_absolute() and not written.exists():
        scene_file = path.parent / written
    if not scene_file.exists():
        looked = str(written) if scene_file == written else f"{written} and {scene_file}"
        raise FileNotFoundError(f"{path}: the plan's scene file was not found (looked for {looked})")
    return PlanFile(
        path=str(path),
        scene_file=str(scene_file),
        method=data["method"],
        seed=data["seed"],
        status=data["status"],
        trajectory=_core.JointTrajectory(times, positions),
        handover=handover,
    )
