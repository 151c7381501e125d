"""cmaplan: sampling-based motion planning for complex motor actions.

Planning of actions such as pouring and scooping, learned from one demonstration, in cluttered scenes:
obstacle-aware movement primitives rolled out from task space regions, a weighted multi-goal tree
that reaches the most promising of them (Sobti, Shome, Chaudhuri, Kavraki, IROS 2021).
"""

from __future__ import annotations

from importlib import resources as _resources

# Robot model and inverse kinematics.
from ._core import IkMode, IkResult, IkSettings, IkSolver, IkTrace, IkTraceSettings, RobotModel

# Collision.
from ._core import CheckStats, CollisionSettings, CollisionShape, CollisionWorld

# Movement primitives, DTW, scoring.
from ._core import CartesianDmp, DmpRollout, DmpSettings, Generalisation, forcing_map
from ._core import ObstaclePotential, ObstaclePotentialSettings, Superquadric
from ._core import Demonstration, DtwMethod, FeatureSet, SimilaritySettings, dtw, fastdtw, warping_path_cost
from ._core import similarity_cost, similarity_features
from ._core import ScoreForm, ScoreParts, ScoreSettings, combine_score, score_rollout

# Task space regions, planning, trajectories.
from ._core import PouringGoalSettings, PouringTransitionSettings, TaskSpaceRegion, TsrCoordinates
from ._core import pouring_goal_region, pouring_transition_region
from ._core import HybridPlanner, HybridPlannerSettings, MotorActionProblem, PlanResult, PlanStatus
from ._core import TransitionCandidate, TransitionSamplerSettings, plan_dmp_baseline
from ._core import JointTrajectory, TimingSettings, ValidationReport, ValidationSettings
from ._core import concatenate_trajectories, effective_limits, retime_timed_path, time_parameterize_path
from ._core import DEFAULT_ACCELERATION_LIMIT, DEFAULT_VELOCITY_LIMIT, validate_trajectory

# The Python driver.
from .demonstrations import demonstration_path, load_demonstration, save_demonstration
from .scene import Scene, SceneError, load_scene, parse_scene, save_scene, scene_path, shipped_scenes
from .generate import LEVELS, generate_scenes, write_scenes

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
    "PouringGoalSettings", "PouringTransitionSettings", "TaskSpaceRegion", "TsrCoordinates",
    "pouring_goal_region", "pouring_transition_region",
    "HybridPlanner", "HybridPlannerSettings", "MotorActionProblem", "PlanResult", "PlanStatus",
    "TransitionCandidate", "TransitionSamplerSettings", "plan_dmp_baseline",
    "JointTrajectory", "TimingSettings", "ValidationReport", "ValidationSettings", "concatenate_trajectories",
    "effective_limits", "retime_timed_path", "time_parameterize_path", "DEFAULT_ACCELERATION_LIMIT",
    "DEFAULT_VELOCITY_LIMIT", "validate_trajectory",
    # driver
    "demonstration_path", "load_demonstration", "save_demonstration",
    "Scene", "SceneError", "load_scene", "parse_scene", "save_scene", "scene_path", "shipped_scenes",
    "LEVELS", "generate_scenes", "write_scenes",
]
