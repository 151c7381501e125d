"""Scene files: a strict YAML description of a tabletop problem: the robot, the table, the clutter, and
where the task's tool and target are (the task itself is a task file, see :mod:`cmaplan.task`).

Format version 2, SI units (metres) and radians. The world frame has its origin at the robot's base
on the table top, z up. Every pose is ``{xyz: [x, y, z], rpy: [roll, pitch, yaw]}`` with
``R = Rz(yaw) Ry(pitch) Rx(roll)`` (the URDF convention) or ``{xyz: [...], quat_xyzw: [x, y, z, w]}``
with a unit quaternion (norm within 1e-6 of 1).

Each dataclass below lists its fields once (see :mod:`cmaplan.schema`); that list drives parsing,
the error messages (unknown and missing keys) and serialisation, in the manner of Drake's
YAML-loaded config structs. A scene is plain data: the task and the robot it names are read, and
the start configuration checked against the robot, by :func:`cmaplan.problem.load_problem`.
Unknown keys, missing required keys, wrong types or
shapes, NaN, non-positive sizes and values beyond the bounds of :mod:`cmaplan.limits` (coordinates,
sizes, reach from the robot's base, obstacle count, file size) raise :class:`SceneError`, a
``ValueError`` whose message names the file and the place in the document, e.g.
``scene.yaml: obstacles[2]: unknown key 'colour' (expected one of: name, type, size, radius, length, pose)``.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .files import write_atomically
from .geometry import quaternion_from_rotation, rotation_from_quaternion, rotation_from_rpy
from .limits import MAX_OBSTACLES, MAX_SEED, TABLE_HEIGHT_RANGE, WORKSPACE_RADIUS, real_array
from .schema import (
    COORDINATE,
    LENGTH,
    Integer,
    ListOf,
    Nested,
    Number,
    Schema,
    SchemaError,
    Spec,
    Text,
    Vector,
    Version,
    check_file,
    describe,
    dump_yaml,
    parse_document,
    read_text,
    schema_field,
    shipped_names,
    shipped_path,
    to_document,
)

SCENE_VERSION = 2
QUATERNION_TOLERANCE = 1e-6
#: The largest clearance a scene may ask of the planned motion [m].
MAX_CLEARANCE = 0.1
#: The clearance a scene gets when it names none [m]: an arm held to its effort limits follows its plan
#: within about 0.01 rad, a centimetre at the hand; plans without it passed thin walls within 0.3 mm.
DEFAULT_CLEARANCE = 0.01
GRASP_TOOL = (
    "grasp_tool"  #: robot.start value: begin from an IK solution that grasps the tool at its start pose
)

__all__ = [
    "Obstacle",
    "Placement",
    "Pose",
    "Robot",
    "Scene",
    "SceneError",
    "Table",
    "load_scene",
    "parse_scene",
    "save_scene",
    "scene_path",
    "shipped_scenes",
]


class SceneError(SchemaError):
    """A scene document that breaks the format: the message names the file and the place in it."""


class _Start(Spec):
    """A joint configuration, or the word ``grasp_tool``."""

    def parse(self, value: Any) -> str | tuple[float, ...]:
        if isinstance(value, str):
            if value != GRASP_TOOL:
                raise SchemaError(
                    f"expected a list of joint values or the string '{GRASP_TOOL}', got {value!r}"
                )
            return value
        if not isinstance(value, (list, tuple)):
            raise SchemaError(
                f"expected a list of joint values or the string '{GRASP_TOOL}', got {describe(value)}"
            )
        return Vector(None).parse(value)

    def dump(self, value: str | tuple[float, ...]) -> str | list:
        return value if isinstance(value, str) else list(value)


_VERSION = Version(
    SCENE_VERSION,
    older={
        1: "version 2 names a task file in 'task' and places its tool and target in 'tool' and 'target', "
        "where version 1 had 'cup' and 'bowl' sections"
    },
)


# --------------------------------------------------------------------------------------------------
# The scene.


@dataclass(frozen=True)
class Pose(Schema, error=SceneError, flow=True):
    """A pose: position [m] and either RPY [rad] (R = Rz(yaw) Ry(pitch) Rx(roll)) or a unit quaternion."""

    xyz: tuple[float, float, float] = schema_field(Vector(3, COORDINATE, " [m]"), doc="position [m]")
    rpy: tuple[float, float, float] | None = schema_field(
        Vector(3, unit=" [rad]"), None, "roll, pitch, yaw [rad]"
    )
    quat_xyzw: tuple[float, float, float, float] | None = schema_field(
        Vector(4), None, "unit quaternion x, y, z, w"
    )

    def _check(self) -> None:
        if (self.rpy is None) == (self.quat_xyzw is None):
            got = "both" if self.rpy is not None else "neither"
            raise SceneError(f"expected exactly one of 'rpy', 'quat_xyzw', got {got}")
        if self.quat_xyzw is not None:
            norm = math.sqrt(sum(c * c for c in self.quat_xyzw))
            if abs(norm - 1) > QUATERNION_TOLERANCE:
                raise SceneError(
                    f"expected a unit quaternion (norm within {QUATERNION_TOLERANCE:g} of 1), "
                    f"got norm {norm:.9g}",
                    ("quat_xyzw",),
                )

    @staticmethod
    def identity() -> Pose:
        return Pose(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0))

    @staticmethod
    def from_matrix(matrix: np.ndarray) -> Pose:
        """A pose from a (4, 4) homogeneous matrix, stored with a quaternion."""
        m = real_array(matrix, "Pose.from_matrix")
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise ValueError(f"expected a finite (4, 4) matrix, got shape {m.shape}")
        return Pose(xyz=tuple(float(v) for v in m[:3, 3]), quat_xyzw=quaternion_from_rotation(m[:3, :3]))

    def matrix(self) -> np.ndarray:
        """The (4, 4) homogeneous matrix."""
        out = np.eye(4)
        out[:3, :3] = (
            rotation_from_rpy(*self.rpy) if self.rpy is not None else rotation_from_quaternion(self.quat_xyzw)
        )
        out[:3, 3] = self.xyz
        return out


_IDENTITY = Pose.identity()


def is_shipped_robot(urdf: str) -> bool:
    """Whether a scene's ``robot.urdf`` names a shipped robot rather than a URDF file's path."""
    return "/" not in urdf and "\\" not in urdf and not urdf.endswith(".urdf")


@dataclass(frozen=True)
class Robot(Schema, error=SceneError):
    """The arm: a shipped robot (``"panda"``, ``"kuka_iiwa"``) or a URDF file relative to the scene file."""

    urdf: str = schema_field(
        Text(), doc="shipped robot name, or a path to a .urdf file relative to the scene file"
    )
    base_pose: Pose = schema_field(Nested(Pose), _IDENTITY, "pose of the base link in the world")
    start: str | tuple[float, ...] = schema_field(_Start(), doc="joint configuration [rad], or 'grasp_tool'")
    base_link: str | None = schema_field(Text(), None, "first link of the chain (required for a URDF path)")
    tip_link: str | None = schema_field(Text(), None, "hand link of the chain (required for a URDF path)")
    clearance: float = schema_field(
        Number(0.0, maximum=MAX_CLEARANCE),
        DEFAULT_CLEARANCE,
        "the planned motion keeps the arm and the held tool this far from the obstacles [m], except near "
        "its start and its transitions (an arm follows its plan only so closely); 0: only contact is refused",
    )

    def is_shipped(self) -> bool:
        return is_shipped_robot(self.urdf)

    def _check(self) -> None:
        if self.is_shipped():
            known = _core.RobotModel.builtin_names()
            if self.urdf not in known:
                raise SceneError(
                    f"unknown shipped robot {self.urdf!r} (expected one of: {', '.join(known)}; "
                    "or a path to a .urdf file relative to the scene file)",
                    ("urdf",),
                )
        elif self.base_link is None or self.tip_link is None:
            raise SceneError("a URDF path needs 'base_link' and 'tip_link'")
        if (self.base_link is None) != (self.tip_link is None):
            raise SceneError("expected both 'base_link' and 'tip_link' or neither")


@dataclass(frozen=True)
class Table(Schema, error=SceneError):
    """The table: a box; the pose is the box's centre (the top is at z = pose z + size z / 2)."""

    size: tuple[float, float, float] = schema_field(Vector(3, LENGTH, " [m]"), doc="full extents [m]")
    pose: Pose = schema_field(Nested(Pose), doc="pose of the box's centre")


@dataclass(frozen=True)
class Placement(Schema, error=SceneError):
    """Where the task's tool (its body frame) starts, or where its target stands."""

    pose: Pose = schema_field(Nested(Pose), doc="pose of the object's body frame")


@dataclass(frozen=True)
class Obstacle(Schema, error=SceneError):
    """A box (``size``: full extents) or a cylinder (``radius``, ``length`` along its z axis), posed at
    its centre."""

    name: str = schema_field(Text(), doc="unique name")
    type: str = schema_field(Text(("box", "cylinder")), doc="box or cylinder")
    size: tuple[float, float, float] | None = schema_field(
        Vector(3, LENGTH, " [m]"), None, "box: full extents [m]"
    )
    radius: float | None = schema_field(LENGTH, None, "cylinder: radius [m]")
    length: float | None = schema_field(LENGTH, None, "cylinder: length along z [m]")
    pose: Pose = schema_field(Nested(Pose), doc="pose of the shape's centre")

    def _check(self) -> None:
        needs, refuses = (
            (("size",), ("radius", "length")) if self.type == "box" else (("radius", "length"), ("size",))
        )
        for key in needs:
            if getattr(self, key) is None:
                raise SceneError(f"a {self.type} obstacle needs {key!r}")
        for key in refuses:
            if getattr(self, key) is not None:
                raise SceneError(
                    f"a {self.type} obstacle takes {' and '.join(map(repr, needs))}, not {key!r}"
                )


@dataclass(frozen=True)
class Scene(Schema, error=SceneError):
    """A tabletop problem, as its file says: plain data (the task and the robot it names are read by
    :func:`cmaplan.problem.load_problem`). ``base_dir`` (the scene file's folder) resolves relative
    paths."""

    version: int = schema_field(_VERSION, doc=f"format version, {SCENE_VERSION}")
    robot: Robot = schema_field(Nested(Robot))
    table: Table = schema_field(Nested(Table))
    task: str = schema_field(
        Text(), doc="a shipped task (pour, scoop) or a task file relative to the scene file"
    )
    tool: Placement = schema_field(Nested(Placement), doc="the tool's start pose")
    target: Placement = schema_field(Nested(Placement), doc="the target's pose")
    obstacles: tuple[Obstacle, ...] = schema_field(
        ListOf(Obstacle, MAX_OBSTACLES), (), "boxes and cylinders on the table"
    )
    seed: int = schema_field(Integer(0, MAX_SEED), doc="seed of every random choice")
    base_dir: str | None = field(default=None, compare=False, repr=False)
    source: str | None = field(default=None, compare=False, repr=False)  # the file, in error messages

    def _check(self) -> None:
        seen = {}
        for i, obstacle in enumerate(self.obstacles):
            if obstacle.name in seen:
                raise SceneError(
                    f"duplicate obstacle name {obstacle.name!r} (also obstacles[{seen[obstacle.name]}])",
                    ("obstacles", i, "name"),
                )
            seen[obstacle.name] = i
        self._check_workspace()

    def _check_workspace(self) -> None:
        """The table's top near the base's height; the tool, the target and the obstacles within reach."""
        base = np.asarray(self.robot.base_pose.xyz)
        top = self.table_top()
        if abs(top - base[2]) > TABLE_HEIGHT_RANGE:
            raise SceneError(
                f"expected the table's top within {TABLE_HEIGHT_RANGE:g} m of the robot base's height "
                f"{base[2]:g} m, got its top at {top:g} m",
                ("table", "pose", "xyz"),
            )
        placed = [("tool",), ("target",)] + [("obstacles", i) for i in range(len(self.obstacles))]
        for where in placed:
            item = getattr(self, where[0]) if len(where) == 1 else self.obstacles[where[1]]
            distance = float(np.linalg.norm(np.asarray(item.pose.xyz) - base))
            if distance > WORKSPACE_RADIUS:
                raise SceneError(
                    f"expected a position within {WORKSPACE_RADIUS:g} m of the robot's base, got one "
                    f"{distance:.4g} m from it",
                    (*where, "pose", "xyz"),
                )

    def table_top(self) -> float:
        """Height of the table's top in the world [m]."""
        return self.table.pose.xyz[2] + self.table.size[2] / 2

    def urdf_path(self) -> Path | None:
        """The URDF file of a robot given by path (None for a shipped robot)."""
        if self.robot.is_shipped():
            return None
        return Path(self.base_dir or ".") / self.robot.urdf

    def error(self, message: str, where: Sequence[str | int] = ()) -> SceneError:
        """A SceneError about this scene, naming its file and the place ``where`` in it."""
        return SceneError(message, where, self.source)

    def obstacle(self, name: str) -> Obstacle:
        for obstacle in self.obstacles:
            if obstacle.name == name:
                return obstacle
        raise ValueError(f"no obstacle named {name!r} (have: {', '.join(o.name for o in self.obstacles)})")

    def to_document(self) -> dict:
        """The scene as plain YAML-ready Python data."""
        return to_document(self)

    def to_yaml(self) -> str:
        """The scene as YAML text (comments of the original file are not kept)."""
        return dump_yaml(
            self.to_document(), f"cmaplan scene, format version {SCENE_VERSION}: SI units, radians"
        )


# --------------------------------------------------------------------------------------------------
# Reading and writing.


def parse_scene(text: str, source: str = "<string>", base_dir: str | Path | None = None) -> Scene:
    """Parse scene YAML text; ``source`` names it in error messages, ``base_dir`` resolves URDF paths.

    Raises
    ------
    SceneError
        (a ValueError) naming ``source`` and the place in the document.
    """
    folder = str(base_dir) if base_dir is not None else None
    return parse_document(text, source, Scene, base_dir=folder, source=source)


def load_scene(path: str | Path) -> Scene:
    """Read a scene file (the scene alone: :func:`cmaplan.problem.load_problem` reads what it names).

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    SceneError
        (a ValueError) for anything else wrong, naming the file and the place in the document.
    """
    path = Path(path)
    check_file(path, "scene", SceneError)
    return parse_scene(read_text(path, str(path), SceneError), source=str(path), base_dir=path.parent)


def save_scene(scene: Scene, path: str | Path) -> None:
    """Write a scene file atomically (a temporary file in the same folder, then os.replace).

    A URDF given by a relative path is rewritten relative to the new file's folder.
    """
    path = Path(path)
    folder = path.parent
    if not scene.robot.is_shipped() and not os.path.isabs(scene.robot.urdf):
        moved = os.path.relpath(Path(scene.base_dir or ".") / scene.robot.urdf, folder)
        scene = dataclasses.replace(
            scene, robot=dataclasses.replace(scene.robot, urdf=Path(moved).as_posix()), base_dir=str(folder)
        )
    write_atomically(path, scene.to_yaml())


def shipped_scenes() -> list:
    """Names of the scene files shipped in cmaplan/scenes."""
    return shipped_names("scenes")


def scene_path(name: str) -> str:
    """Path of a shipped scene file (``"pour_default"``)."""
    return shipped_path("scenes", name, "scene")
