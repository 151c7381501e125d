"""How the robot holds the tool at the start (a scene's ``robot.start: grasp_tool``).

The task's grasp fixes the tool in the hand; the scene places the tool. A tool that is symmetric about
its upright axis (a cup) may be grasped from any side, and a task says how far the grasp may turn it
(``tool.spin``, [rad] about the upright axis through the body frame's origin). The scene's placement
is a preference, not a constraint:

1. The preferred grasp, the scene's pose held by the IK solution nearest the robot's home posture, is
   taken when it keeps ``clearance`` from every obstacle (today's grasp, unchanged where it works).
2. Otherwise every turn in the task's spin range, at ``GRASP_SPINS`` steps per revolution, is tried
   with the IK solution nearest home and a few from random seeds (other arm postures: the null
   space). Among the collision-free ones the grasp with the best score wins: clearance (up to
   ``CLEARANCE_CAP``), the margin to the joint limits, and a small preference for turns near the
   scene's pose.
3. When none is collision-free, a :class:`GraspError` says which objects every grasp hits; when IK
   finds no grasp at all, that the tool is out of reach.

Clearance is measured without the tool's support (a cup stands on the table), so it is the arm's and
the tool's distance to the clutter. Every random choice comes from the scene's seed.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from . import _core
from .geometry import axis_rotation
from .world import TOOL

#: Turns tried per revolution of a symmetric tool (15 degrees apart).
GRASP_SPINS = 24
#: IK solutions from random seeds per turn, besides the one nearest home.
POSTURES = 2
#: The preferred grasp is kept when it stays this far from every obstacle [m].
CLEARANCE = 0.01
#: Clearance beyond this adds nothing to a grasp's score [m].
CLEARANCE_CAP = 0.05
#: Score of a turn of pi away from the scene's pose (clearance and limit margin score up to 1 each).
TURN_COST = 0.25

__all__ = ["Grasp", "GraspError", "select_grasp"]


class GraspError(ValueError):
    """No collision-free grasp of the tool at its start: ``reason`` is ``"unreachable"`` (IK finds
    none) or ``"collides"`` (every grasp found hits something; ``objects`` counts what)."""

    def __init__(self, message: str, reason: str, objects: dict[str, int] | None = None):
        super().__init__(message)
        self.reason = reason
        self.objects = dict(objects or {})


@dataclass(frozen=True)
class Grasp:
    """The chosen start: the configuration, and where it holds the tool."""

    q: np.ndarray  # the robot's start configuration
    spin: float  # the tool's turn about its upright axis from the scene's pose [rad]
    tool_pose: np.ndarray  # (4, 4) the tool's body frame at the start, in the world
    clearance: float  # [m] from the arm and the tool to the obstacles, the tool's support excluded
    limit_margin: float  # the smallest distance to a joint limit, as a fraction of its range


def spins(low: float, high: float, steps: int = GRASP_SPINS) -> list[float]:
    """The turns tried within [low, high]: 0 first, then outward by ``2 pi / steps``, the positive
    turn before the negative one; a full revolution holds each turn once."""
    step = 2 * math.pi / steps
    out = [0.0]
    full = high - low >= 2 * math.pi - 1e-9
    for k in range(1, steps // 2 + 1):
        for angle in (k * step, -k * step):
            if (low - 1e-9 <= angle <= high + 1e-9) and not (full and angle <= -math.pi + 1e-9):
                out.append(angle)
    return out


def limit_margin(robot: _core.RobotModel, q: np.ndarray) -> float:
    lower, upper = np.asarray(robot.lower_limits), np.asarray(robot.upper_limits)
    return float(np.min(np.minimum(q - lower, upper - q) / (upper - lower)))


def select_grasp(
    tool_pose: np.ndarray,
    spin_range: tuple[float, float],
    upright_axis: np.ndarray,
    robot: _core.RobotModel,
    tool_from_body: np.ndarray,
    world: _core.CollisionWorld,
    clearance_world: _core.CollisionWorld,
    home: np.ndarray,
    seed: int,
    name: str = "tool",
) -> Grasp:
    """The start grasp of the tool placed at ``tool_pose`` (see the module docstring).

    ``upright_axis`` is in the tool's body frame; ``world`` decides validity and
    ``clearance_world`` (the same world with the tool allowed to touch its support) measures the
    clearance.

    Raises
    ------
    GraspError
        When no collision-free grasp exists, saying whether the tool is out of reach or which
        objects every grasp hits.
    """
    nearest = _core.IkSolver(
        robot, _core.IkSettings(mode=_core.IkMode.DISTANCE, timeout=0.0, max_restarts=200, seed=seed)
    )
    postures = _core.IkSolver(robot, _core.IkSettings(timeout=0.0, max_restarts=20, seed=seed + 1))
    body_to_tool = np.linalg.inv(tool_from_body)
    robot_bodies = {*robot.link_names, TOOL}

    def candidate(spin: float, q: np.ndarray) -> Grasp:
        pose = tool_pose @ axis_rotation(upright_axis, spin)
        return Grasp(q, spin, pose, float(clearance_world.clearance(q)), limit_margin(robot, q))

    def hand_pose(spin: float) -> np.ndarray:
        return tool_pose @ axis_rotation(upright_axis, spin) @ body_to_tool

    preferred = nearest.solve(hand_pose(0.0), home)
    if preferred.success and world.is_valid(preferred.q):
        grasp = candidate(0.0, preferred.q)
        if grasp.clearance >= CLEARANCE:
            return grasp

    valid: list[Grasp] = []
    hits: Counter = Counter()
    solved = 0
    for spin in spins(*spin_range):
        target = hand_pose(spin)
        solutions = [nearest.solve(target, home)]
        solutions += [postures.solve(target, postures.random_configuration()) for _ in range(POSTURES)]
        for result in solutions:
            if not result.success:
                continue
            solved += 1
            if world.is_valid(result.q):
                valid.append(candidate(spin, result.q))
            else:
                hits.update({b for pair in world.contacts(result.q) for b in pair} - robot_bodies)
    if valid:
        return max(valid, key=_score)
    where = ", ".join(f"{v:.3f}" for v in tool_pose[:3, 3])
    turns = len(spins(*spin_range))
    if solved == 0:
        reach = float(np.linalg.norm(tool_pose[:3, 3] - robot.base_pose[:3, 3]))
        raise GraspError(
            f"the {name} at ({where}) is out of reach: no IK solution grasps it at any of {turns} turns "
            f"about its axis ({reach:.2f} m from the robot's base); move it closer",
            "unreachable",
        )
    objects = ", ".join(f"{n} ({c} of {solved})" for n, c in hits.most_common()) or "the robot itself"
    raise GraspError(
        f"every grasp of the {name} at ({where}) collides: {solved} IK solutions over {turns} turns about "
        f"its axis hit {objects}; move the {name} or what stands beside it",
        "collides",
        dict(hits),
    )


def _score(grasp: Grasp) -> float:
    return (
        min(grasp.clearance, CLEARANCE_CAP) / CLEARANCE_CAP
        + 2.0 * grasp.limit_margin
        - TURN_COST * abs(grasp.spin) / math.pi
    )
