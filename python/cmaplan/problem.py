"""A scene with what it names: the task, the robot and its description, read and checked once.

A scene file is plain data that names a task (a shipped one or a task file) and a robot (a shipped
one or a URDF file, with an optional description beside it, see :mod:`cmaplan.robot`).
:func:`load_problem` reads the scene and everything it names, and checks what only they tell
together (the start configuration against the robot's joints and limits); the planning problem
(:func:`cmaplan.planning.build_problem`), the collision world, the simulation, the benchmark and the
scene generator take the :class:`Problem` it returns instead of reading the files again.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from .robot import RobotDescription, description_path, robot_description
from .scene import Scene, load_scene
from .task import TaskDefinition, is_shipped_name, load_task, task_path

__all__ = ["Problem", "arm_model", "load_problem", "resolve_problem", "scene_task"]


@dataclass(frozen=True)
class Problem:
    """A scene resolved: its task, its robot's description, and the arm it places."""

    scene: Scene
    task: TaskDefinition
    description: RobotDescription
    #: the arm at the scene's ``robot.base_pose``, its tool frame the tip link's
    arm: _core.RobotModel
    #: the arm holding the task's tool: its tool frame is the demonstration's tool frame
    robot: _core.RobotModel

    @property
    def tool_from_body(self) -> np.ndarray:
        """The tool's body frame in the robot's tool frame."""
        return self.task.tool_from_body()

    def home(self) -> np.ndarray:
        """The robot's home configuration (its description's, or the middle of its joint limits)."""
        return self.description.home_configuration(self.robot)

    def with_scene(self, scene: Scene) -> Problem:
        """The same task in an edited scene; the arm is kept when the scene places the same one (its
        start is checked again)."""
        same_arm = dataclasses.replace(scene.robot, start=self.scene.robot.start) == self.scene.robot
        if not same_arm or scene.urdf_path() != self.scene.urdf_path():
            return resolve_problem(scene, self.task)
        _check_start(scene, self.arm)
        return dataclasses.replace(self, scene=scene)

    def with_task(self, task: TaskDefinition) -> Problem:
        """The same scene with another task (the arm holds that task's tool)."""
        return dataclasses.replace(self, task=task, robot=_holding(self.arm, task, self.description))


def scene_task(scene: Scene) -> TaskDefinition:
    """The task a scene names: a shipped task, or a task file relative to the scene's folder (read
    once per file version). Its errors are SceneErrors at the scene's ``task`` key."""
    reference = scene.task
    try:
        shipped = is_shipped_name(reference)
        return load_task(task_path(reference) if shipped else Path(scene.base_dir or ".") / reference)
    except (FileNotFoundError, ValueError) as error:  # a task file's own errors name it and the place
        raise scene.error(str(error), ("task",)) from None


def arm_model(scene: Scene, description: RobotDescription | None = None) -> _core.RobotModel:
    """The scene's arm as its URDF describes it (base at the origin, no tool), with the acceleration
    limits of its description (``description``, default: the one beside its URDF) when the scene's
    chain is the description's."""
    robot = scene.robot
    if robot.is_shipped() and robot.base_link is None:
        return _core.RobotModel.builtin(robot.urdf)  # its chain and limits from urdf/<name>.yaml
    description = description or robot_description(scene)
    same_chain = (description.base_link, description.tip_link) == (robot.base_link, robot.tip_link)
    limits = description.acceleration_limits if same_chain else None
    if robot.is_shipped():
        urdf = _core.RobotModel.builtin_urdf(robot.urdf)
        chain = robot.base_link, robot.tip_link
        return _core.RobotModel.from_urdf_string(urdf, *chain, acceleration_limits=limits)
    path = scene.urdf_path()
    try:
        return _core.RobotModel.from_urdf_file(
            str(path), robot.base_link, robot.tip_link, acceleration_limits=limits
        )
    except FileNotFoundError:
        raise scene.error(f"URDF file not found: {path}", ("robot", "urdf")) from None
    except ValueError as error:
        where = description_path(scene) if "acceleration_limits" in str(error) else path
        raise scene.error(f"{where}: {error}", ("robot", "urdf")) from None


def _check_start(scene: Scene, arm: _core.RobotModel) -> None:
    """A start configuration given as joint values: one per joint of the arm, each within its limits."""
    if isinstance(scene.robot.start, str):
        return
    q = np.asarray(scene.robot.start)
    where = ("robot", "start")
    if q.size != arm.dof:
        raise scene.error(f"expected {arm.dof} joint values for {arm.name}, got {q.size}", where)
    lower, upper = arm.lower_limits, arm.upper_limits
    for i, name in enumerate(arm.joint_names):
        if not lower[i] <= q[i] <= upper[i]:
            raise scene.error(
                f"{name} = {float(q[i])!r} is outside its limits [{lower[i]:.4g}, {upper[i]:.4g}]",
                (*where, i),
            )


def _holding(arm: _core.RobotModel, task: TaskDefinition, description: RobotDescription) -> _core.RobotModel:
    """The arm holding the task's tool: the task's grasp placed in the robot's grasp frame."""
    tool_in_tip = task.grasp_in_tip_frame(description.grasp_frame.matrix())
    return arm.with_tool(tool_in_tip @ np.linalg.inv(task.tool_from_body()))


def resolve_problem(scene: Scene, task: TaskDefinition | None = None) -> Problem:
    """A scene resolved (see the module docstring); ``task`` replaces the task the scene names.

    Raises
    ------
    SceneError
        (a ValueError) naming the scene file and the key: a task, URDF or robot description that
        cannot be read (their own messages name them), a start that does not fit the robot.
    """
    description = robot_description(scene)  # its errors name the description file
    base = arm_model(scene, description)
    _check_start(scene, base)
    task = task if task is not None else scene_task(scene)
    arm = base.with_base_pose(scene.robot.base_pose.matrix())
    return Problem(scene, task, description, arm, _holding(arm, task, description))


def load_problem(path: str | Path) -> Problem:
    """Read a scene file and everything it names (see :func:`resolve_problem`).

    Raises
    ------
    FileNotFoundError
        When the scene file does not exist.
    SceneError
        (a ValueError) for anything else wrong, naming the scene file and the key.
    """
    return resolve_problem(load_scene(path))
