"""Build the planner's collision world from a resolved scene (:class:`cmaplan.problem.Problem`)."""

from __future__ import annotations

import numpy as np

from . import _core
from .problem import Problem
from .task import TaskDefinition

#: The names of the held tool and of the target in the collision world.
TOOL = "tool"
TARGET = "target"


def tool_shapes(task: TaskDefinition, tool_from_body: np.ndarray | None = None) -> list[_core.CollisionShape]:
    """The task's tool as collision primitives in the robot's tool frame.

    ``tool_from_body`` is the tool's body frame in the robot's tool frame; the task's (the body frame
    in the demonstration's tool frame) when None.
    """
    origin = task.tool_from_body() if tool_from_body is None else np.asarray(tool_from_body, dtype=float)
    return task.tool.planner_shapes(origin)


def collision_world(problem: Problem) -> _core.CollisionWorld:
    """Table, target and obstacles as obstacles; the tool attached to the robot's tool frame.

    The robot's base link may touch the table it stands on. The links allowed to touch the tool are
    those in contact with it when the hand holds it: the fingers and the hand. The target is a solid
    (a vessel: a solid cylinder, so a cup never dips into a bowl); the tool may touch it only when the
    task says so (a scoop drags through a plate).
    """
    scene, task, robot = problem.scene, problem.task, problem.robot
    world = _core.CollisionWorld(robot)
    world.add_box("table", np.asarray(scene.table.size), scene.table.pose.matrix())
    world.allow_collision(robot.base_link, "table")  # the base stands on the table
    target_shapes = task.target.planner_shapes()
    target_names = (
        [TARGET] if len(target_shapes) == 1 else [f"{TARGET}/{i}" for i in range(len(target_shapes))]
    )
    for name, shape in zip(target_names, target_shapes):
        world.add_obstacle(name, shape, scene.target.pose.matrix())
    _add_obstacles(world, problem, 0.0)
    shapes = tool_shapes(task, problem.tool_from_body)
    world.attach(TOOL, shapes, touch_links=_links_touching(robot, shapes, problem.home()))
    if task.target.tool_contact:
        for name in target_names:
            world.allow_collision(TOOL, name)
    return world


#: The share of the scene's clearance that a transition's traced DMP motion keeps from the obstacles
#: (away from its transition; the tree keeps all of it). The simulated arms follow a trace to 6-8 mrad
#: per joint, a few millimetres at their links; a trace held to the whole clearance fails in rings of
#: bottles around the target, where the hand pours between them.
TRACE_CLEARANCE_SHARE = 0.5


def grown_world(
    problem: Problem, world: _core.CollisionWorld, share: float = 1.0
) -> _core.CollisionWorld | None:
    """A copy of ``world`` (:func:`collision_world`) with the scene's obstacles grown by ``share`` of
    the scene's ``robot.clearance``, which the planned motion keeps clear away from its start and its
    transitions; None without a clearance. The table and the target keep their size: the tool stands
    on the one, and the other has its own clearance (the task's)."""
    clearance = share * problem.scene.robot.clearance
    if clearance <= 0:
        return None
    grown = world.copy()  # the same allowed-collision matrix and attached tool, not built again
    for obstacle in problem.scene.obstacles:
        grown.remove_obstacle(obstacle.name)
    _add_obstacles(grown, problem, clearance)
    return grown


def _add_obstacles(world: _core.CollisionWorld, problem: Problem, clearance: float) -> None:
    """The scene's obstacles, each grown by ``clearance`` [m] on every side."""
    for obstacle in problem.scene.obstacles:
        if obstacle.type == "box":
            world.add_box(obstacle.name, np.asarray(obstacle.size) + 2 * clearance, obstacle.pose.matrix())
        else:
            radius, length = obstacle.radius + clearance, obstacle.length + 2 * clearance
            world.add_cylinder(obstacle.name, radius, length, obstacle.pose.matrix())


def _links_touching(
    robot: _core.RobotModel, shapes: list[_core.CollisionShape], home: np.ndarray
) -> list[str]:
    """Robot links in contact with a held object (rigid in the tool frame: any configuration shows it;
    the home posture keeps the links clear of each other)."""
    # Only object-link contacts matter here: skip the self-collision sampling of the default matrix.
    probe = _core.CollisionWorld(robot, _core.CollisionSettings(self_collision_samples=0))
    probe.attach(TOOL, shapes)
    return sorted({a if b == TOOL else b for a, b in probe.contacts(home) if TOOL in (a, b)})
