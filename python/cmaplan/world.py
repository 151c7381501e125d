"""Build the planner's collision world from a scene."""

from __future__ import annotations

import numpy as np

from . import _core
from .scene import Scene

#: [m] of the cup's base not checked for collision (see cup_shapes).
SUPPORT_ALLOWANCE = 0.005

#: A home configuration of the Panda, used to seed IK toward natural arm postures.
PANDA_HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def cup_shapes(scene: Scene, tool_from_cup: np.ndarray | None = None) -> list[_core.CollisionShape]:
    """The cup as a collision primitive (a solid cylinder: conservative) in the robot's tool frame.

    ``tool_from_cup`` is the cup frame (base centre) in the tool frame; identity when the tool frame
    is the cup frame.
    """
    origin = np.eye(4) if tool_from_cup is None else np.asarray(tool_from_cup, dtype=float)
    # The bottom SUPPORT_ALLOWANCE of the cup is left out, so that a cup resting on the table can be
    # lifted off it: a DMP rollout settles and tilts by a few degrees before it lifts.
    length = scene.cup.height - SUPPORT_ALLOWANCE
    origin = origin @ translation(0.0, 0.0, SUPPORT_ALLOWANCE + length / 2)
    return [_core.CollisionShape.cylinder(scene.cup.radius, length, origin)]


def collision_world(
    scene: Scene, robot: _core.RobotModel | None = None, tool_from_cup: np.ndarray | None = None
) -> _core.CollisionWorld:
    """Table, bowl and obstacles as obstacles; the cup attached to the robot's tool frame.

    The robot's base link may touch the table it stands on. The links allowed to touch the cup are
    those in contact with it when the hand holds it: the fingers and the hand. The bowl is modelled as
    a solid cylinder, so the cup never dips into it.
    """
    robot = robot or scene.robot_model()
    world = _core.CollisionWorld(robot)
    world.add_box("table", np.asarray(scene.table.size), scene.table.pose.matrix())
    world.allow_collision(robot.base_link, "table")  # the base stands on the table
    bowl_centre = scene.bowl.pose.matrix() @ translation(0.0, 0.0, scene.bowl.height / 2)
    world.add_cylinder("bowl", scene.bowl.radius, scene.bowl.height, bowl_centre)
    for obstacle in scene.obstacles:
        if obstacle.type == "box":
            world.add_box(obstacle.name, np.asarray(obstacle.size), obstacle.pose.matrix())
        else:
            world.add_cylinder(obstacle.name, obstacle.radius, obstacle.length, obstacle.pose.matrix())
    shapes = cup_shapes(scene, tool_from_cup)
    world.attach("cup", shapes, touch_links=_links_touching(robot, shapes))
    return world


def _links_touching(robot: _core.RobotModel, shapes: list[_core.CollisionShape]) -> list[str]:
    """Robot links in contact with a held object (rigid in the tool frame: any configuration shows it)."""
    # Only object-link contacts matter here: skip the self-collision sampling of the default matrix.
    probe = _core.CollisionWorld(robot, _core.CollisionSettings(self_collision_samples=0))
    probe.attach("cup", shapes)
    q = np.clip(PANDA_HOME if robot.dof == 7 else np.zeros(robot.dof), robot.lower_limits, robot.upper_limits)
    return sorted({a if b == "cup" else b for a, b in probe.contacts(q) if "cup" in (a, b)})


def translation(x: float, y: float, z: float) -> np.ndarray:
    """A 4x4 pure translation."""
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t
