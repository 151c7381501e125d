"""cmaplan: sampling-based motion planning for complex motor actions.

Planning of actions such as pouring and scooping, learned from one demonstration, in cluttered scenes:
obstacle-aware movement primitives rolled out from task space regions, a weighted multi-goal tree
that reaches the most promising of them (Sobti, Shome, Chaudhuri, Kavraki, IROS 2021).
"""

from __future__ import annotations

from importlib import resources as _resources

# Robot model and inverse kinematics.
# Collision.
# Movement primitives, DTW, scoring.
# Task space regions, planning, trajectories.
from ._core import (
    DEFAULT_ACCELERATION_LIMIT,
    DEFAULT_VELOCITY_LIMIT,
    CartesianDmp,
    CheckStats,
    CollisionSettings,
    CollisionShape,
    CollisionWorld,
    Demonstration,
    DmpRollout,
    DmpSettings,
    DtwMethod,
    FeatureSet,
    Generalisation,
    HybridPlanner,
    HybridPlannerSettings,
    IkMode,
    IkResult,
    IkSettings,
    IkSolver,
    IkTrace,
    IkTraceSettings,
    JointTrajectory,
    MotorActionProblem,
    ObstaclePotential,
    ObstaclePotentialSettings,
    PlanResult,
    PlanStatus,
    RobotModel,
    ScoreForm,
    ScoreParts,
    ScoreSettings,
    SimilaritySettings,
    Superquadric,
    TaskSpaceRegion,
    TimingSettings,
    TransitionCandidate,
    TransitionSamplerSettings,
    TsrCoordinates,
    ValidationReport,
    ValidationSettings,
    combine_score,
    concatenate_trajectories,
    dtw,
    effective_limits,
    fastdtw,
    forcing_map,
    plan_dmp_baseline,
    retime_timed_path,
    score_rollout,
    similarity_cost,
    similarity_features,
    time_parameterize_path,
    validate_trajectory,
    warping_path_cost,
)

# The Python driver.
from .demonstrations import demonstration_path, load_demonstration, save_demonstration
from .generate import LEVELS, generate_scenes, write_scenes
from .problem import Problem, load_problem
from .scene import Scene, SceneError, load_scene, parse_scene, save_scene, scene_path, shipped_scenes
from .task import TaskDefinition, TaskError, load_task, parse_task, shipped_tasks, task_path

__version__ = "0.1.0"


def urdf_path(name: str) -> str:
    """Path of a shipped URDF file (``"panda"``, ``"kuka_iiwa"``)."""
    path = _resources.files(__name__) / "urdf" / f"{name}.urdf"
    if not path.is_file():
        known = ", ".join(RobotModel.builtin_names())
        raise ValueError(f"unknown shipped robot {name!r}; expected one of: {known}")
    return str(path)


__all__ = [
    # robot
    "IkMode", "IkResult", "IkSettings", "IkSolver", "IkTrace", "IkTraceSettings", "RobotModel", "urdf_path",
    # collision
    "CheckStats", "CollisionSettings", "CollisionShape", "CollisionWorld",
    # movement primitives
    "CartesianDmp", "DmpRollout", "DmpSettings", "Generalisation", "forcing_map",
    "ObstaclePotential", "ObstaclePotentialSettings", "Superquadric",
    "Demonstration", "DtwMethod", "FeatureSet", "SimilaritySettings", "dtw", "fastdtw", "warping_path_cost",
    "similarity_cost", "similarity_features",
    "ScoreForm", "ScoreParts", "ScoreSettings", "combine_score", "score_rollout",
    # planning
    "TaskSpaceRegion", "TsrCoordinates",
    "HybridPlanner", "HybridPlannerSettings", "MotorActionProblem", "PlanResult", "PlanStatus",
    "TransitionCandidate", "TransitionSamplerSettings", "plan_dmp_baseline",
    "JointTrajectory", "TimingSettings", "ValidationReport", "ValidationSettings", "concatenate_trajectories",
    "effective_limits", "retime_timed_path", "time_parameterize_path", "DEFAULT_ACCELERATION_LIMIT",
    "DEFAULT_VELOCITY_LIMIT", "validate_trajectory",
    # driver
    "demonstration_path", "load_demonstration", "save_demonstration",
    "Problem", "load_problem",
    "Scene", "SceneError", "load_scene", "parse_scene", "save_scene", "scene_path", "shipped_scenes",
    "TaskDefinition", "TaskError", "load_task", "parse_task", "shipped_tasks", "task_path",
    "LEVELS", "generate_scenes", "write_scenes",
]
