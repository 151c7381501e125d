"""Robot descriptions: what the planner and the simulator need to know about an arm beyond its URDF.

A description is a small YAML file beside the URDF, with the URDF's file stem (``urdf/panda.yaml``
beside ``urdf/panda.urdf``)::

    version: 1
    base_link: panda_link0          # the chain the planner uses
    tip_link: panda_hand
    acceleration_limits: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]  # [rad/s^2], one per chain joint
    home: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]   # a natural posture; grasp IK starts here
    hand_links: [panda_hand, panda_leftfinger, panda_rightfinger]  # links that touch a held tool
    finger_joints: [panda_finger_joint1, panda_finger_joint2]      # prismatic joints closed on it
    grasp_frame: {xyz: [0.0, 0.0, 0.1034], rpy: [0.0, 0.0, 0.0]}   # the tool centre point on the tip link
    visual_urdf: pybullet_data/franka_panda/panda.urdf  # the meshes pictures show (cmaplan.visuals)

Task files (version 2) give their grasps in the grasp frame, so that one task suits every robot whose
description places that frame; a version 1 task file's grasp is in the tip link's frame.
Every key but ``version`` is optional. A robot without a description file gets the chain the scene
names, the middle of its joint limits as home, its tip link as its hand, no fingers and the tip link's
frame as its grasp frame. The format is
strict in the manner of scene files: unknown keys and wrong types are errors naming the file.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from . import _core
from .scene import Pose, Scene, SceneError, is_shipped_robot
from .schema import (
    Names,
    Nested,
    Number,
    Schema,
    Text,
    Vector,
    Version,
    cached_reader,
    parse_document,
    schema_field,
)

ROBOT_VERSION = 1

__all__ = ["RobotDescription", "load_robot_description", "robot_description", "with_robot"]


@dataclass(frozen=True)
class RobotDescription(Schema, error=SceneError):
    """An arm's description (see the module docstring)."""

    version: int = schema_field(
        Version(ROBOT_VERSION, "robot description"), doc=f"format version, {ROBOT_VERSION}"
    )
    base_link: str | None = schema_field(Text(), None, "first link of the planning chain")
    tip_link: str | None = schema_field(Text(), None, "last link of the planning chain (the hand or flange)")
    acceleration_limits: tuple[float, ...] | None = schema_field(
        Vector(None, Number(0.0, exclusive=True), unit=" [rad/s^2]"),
        None,
        "the chain's joint acceleration limits, one per joint (URDF carries none; default: unknown, and"
        " plans are timed with cmaplan's default limit)",
    )
    home: tuple[float, ...] | None = schema_field(Vector(None, unit=" [rad]"), None, "a natural posture")
    hand_links: tuple[str, ...] = schema_field(Names(), (), "links that touch a held tool")
    finger_joints: tuple[str, ...] = schema_field(Names(), (), "prismatic joints closed on a held tool")
    grasp_frame: Pose = schema_field(
        Nested(Pose),
        Pose(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)),
        "the tool centre point between the fingers in the tip link's frame: z the approach axis (out of"
        " the hand), y the closing axis (the fingers move along it)",
    )
    visual_urdf: str | None = schema_field(
        Text(),
        None,
        "a URDF with the same links whose visual elements (meshes) pictures show in place of this URDF's:"
        " a path relative to this file, or pybullet_data/... in pybullet's data folder (cmaplan.visuals)",
    )

    def home_configuration(self, robot: _core.RobotModel) -> np.ndarray:
        """``home`` for ``robot`` (checked against its joints), or the middle of its joint limits."""
        lower, upper = np.asarray(robot.lower_limits), np.asarray(robot.upper_limits)
        if self.home is None:
            return 0.5 * (lower + upper)
        home = np.asarray(self.home, dtype=float)
        if home.size != robot.dof:
            raise SceneError(
                f"expected {robot.dof} joint values for {robot.name}, got {home.size}", ("home",)
            )
        outside = [n for i, n in enumerate(robot.joint_names) if not lower[i] <= home[i] <= upper[i]]
        if outside:
            raise SceneError(f"outside the joint limits: {', '.join(outside)}", ("home",))
        return home

    def touch_links(self, robot: _core.RobotModel) -> tuple[str, ...]:
        """The links that may touch a held tool: ``hand_links`` (the tip link when none are named)."""
        return self.hand_links or (robot.tip_link,)


def parse_robot_description(text: str, source: str = "<string>") -> RobotDescription:
    """Parse robot description YAML; errors name ``source`` and the place."""
    return parse_document(text, source, RobotDescription)


def load_robot_description(path: str | Path) -> RobotDescription:
    """Read a robot description file (cached by path and modification time)."""
    return _read_description(path)


_read_description = cached_reader(
    "robot description", SceneError, lambda text, shown, folder: parse_robot_description(text, shown)
)


def description_path(scene: Scene) -> Path:
    """Where a scene's robot description would be: beside its URDF, with the URDF's stem."""
    urdf = scene.urdf_path()
    if urdf is None:
        return Path(str(resources.files("cmaplan") / "urdf" / f"{scene.robot.urdf}.yaml"))
    return urdf.with_suffix(".yaml")


def robot_description(scene: Scene) -> RobotDescription:
    """The description of a scene's robot, or the defaults when it has none (see the module docstring)."""
    path = description_path(scene)
    if not path.is_file():
        return RobotDescription(version=ROBOT_VERSION)
    return load_robot_description(path)  # its errors name the description file


def with_robot(scene: Scene, urdf: str | os.PathLike) -> Scene:
    """The scene with another robot: a shipped robot's name (``"kuka_iiwa"``) or a URDF file's path,
    relative to the working directory (made absolute, so the scene may be written anywhere). A URDF
    file's chain comes from the description beside it (see the module docstring). The robot's base
    pose and start are kept; a start given as joint values must suit the new robot."""
    urdf = os.fspath(urdf)
    if is_shipped_robot(urdf):
        robot = dataclasses.replace(scene.robot, urdf=urdf, base_link=None, tip_link=None)
        return dataclasses.replace(scene, robot=robot)
    path = Path(os.path.abspath(urdf))
    if not path.is_file():
        raise FileNotFoundError(f"robot: no URDF file at {path}")
    description = path.with_suffix(".yaml")
    chain = load_robot_description(description) if description.is_file() else None
    if chain is None or chain.base_link is None or chain.tip_link is None:
        raise SceneError(
            f"robot {path}: expected its chain's base_link and tip_link in a description file at "
            f"{description}"
        )
    robot = dataclasses.replace(
        scene.robot, urdf=path.as_posix(), base_link=chain.base_link, tip_link=chain.tip_link
    )
    return dataclasses.replace(scene, robot=robot)
