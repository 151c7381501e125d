"""Scene files: a strict YAML description of a tabletop problem: the robot, the table, the clutter, and
where the task's tool and target are (the task itself is a task file, see :mod:`cmaplan.task`).

Format version 2, SI units (metres) and radians. The world frame has its origin at the robot's base
on the table top, z up. Every pose is ``{xyz: [x, y, z], rpy: [roll, pitch, yaw]}`` with
``R = Rz(yaw) Ry(pitch) Rx(roll)`` (the URDF convention) or ``{xyz: [...], quat_xyzw: [x, y, z, w]}``
with a unit quaternion (norm within 1e-6 of 1).

Each dataclass below lists its fields once, with the parser of each field in the field's metadata;
that list drives parsing, the error messages (unknown and missing keys) and serialisation, in the
manner of Drake's YAML-loaded config structs. Unknown keys, missing required keys, wrong types or
shapes, NaN, non-positive sizes and values beyond the bounds of :mod:`cmaplan.limits` (coordinates,
sizes, reach from the robot's base, obstacle count, file size) raise :class:`SceneError`, a
``ValueError`` whose message names the file and the place in the document, e.g.
``scene.yaml: obstacles[2]: unknown key 'colour' (expected one of: name, type, size, radius, length, pose)``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from . import _core
from .files import write_atomically
from .geometry import quaternion_from_rotation, rotation_from_quaternion, rotation_from_rpy
from .limits import (
    MAX_COORDINATE,
    MAX_DOCUMENT_BYTES,
    MAX_OBSTACLES,
    MAX_SEED,
    MAX_SIZE,
    TABLE_HEIGHT_RANGE,
    WORKSPACE_RADIUS,
    real_array,
)

SCENE_VERSION = 2
QUATERNION_TOLERANCE = 1e-6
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


class SceneError(ValueError):
    """A scene document that breaks the format: the message names the file and the place in it."""

    def __init__(self, message: str, path: Sequence[str | int] = (), source: str | None = None):
        self.message = message
        self.path = tuple(path)
        self.source = source
        super().__init__(self._text())

    def _text(self) -> str:
        location = ""
        for part in self.path:
            location += f"[{part}]" if isinstance(part, int) else (f".{part}" if location else part)
        return ": ".join(p for p in (self.source, location, self.message) if p)

    def within(self, part: str | int) -> SceneError:
        return SceneError(self.message, (part, *self.path), self.source)

    def in_file(self, source: str) -> SceneError:
        return SceneError(self.message, self.path, source)


# --------------------------------------------------------------------------------------------------
# Field parsers: each turns a YAML value into the stored Python value and back.


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"the boolean {value}"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)} items"
    if isinstance(value, dict):
        return "a mapping"
    return f"a {type(value).__name__}"


class _Spec:
    def parse(self, value: Any) -> Any:
        raise NotImplementedError

    def dump(self, value: Any) -> Any:
        return value


class _Number(_Spec):
    def __init__(self, minimum: float | None = None, exclusive: bool = False, maximum: float | None = None):
        self.minimum, self.exclusive, self.maximum = minimum, exclusive, maximum

    def expected(self) -> str:
        if self.minimum is None and self.maximum is None:
            return "a finite number"
        if self.maximum is None:
            return f"a number {'>' if self.exclusive else '>='} {self.minimum:g}"
        if self.minimum is None:
            return f"a number <= {self.maximum:g}"
        return f"a number in {'(' if self.exclusive else '['}{self.minimum:g}, {self.maximum:g}]"

    def parse(self, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SceneError(f"expected {self.expected()}, got {_kind(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise SceneError(f"expected {self.expected()}, got {value}")
        low = self.minimum is not None and (value <= self.minimum if self.exclusive else value < self.minimum)
        if low or (self.maximum is not None and value > self.maximum):
            raise SceneError(f"expected {self.expected()}, got {value!r}")
        return value


_POSITIVE = _Number(0.0, exclusive=True)
#: [m] a shape's extent (see cmaplan.limits.MAX_SIZE).
_LENGTH = _Number(0.0, exclusive=True, maximum=MAX_SIZE)
#: [m] a position's coordinate (see cmaplan.limits.MAX_COORDINATE).
_COORDINATE = _Number(-MAX_COORDINATE, maximum=MAX_COORDINATE)


class _Integer(_Spec):
    def __init__(self, minimum: int | None = None, maximum: int | None = None):
        self.minimum, self.maximum = minimum, maximum

    def parse(self, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SceneError(f"expected an integer, got {_kind(value)}")
        if (self.minimum is not None and value < self.minimum) or (
            self.maximum is not None and value > self.maximum
        ):
            raise SceneError(f"expected an integer in [{self.minimum}, {self.maximum}], got {value}")
        return value


class _Version(_Spec):
    def parse(self, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SceneError(f"expected the integer {SCENE_VERSION}, got {_kind(value)}")
        if value == 1:
            raise SceneError(
                f"unsupported version 1 (this reader reads version {SCENE_VERSION}): version 2 names a task "
                "file in 'task' and places its tool and target in 'tool' and 'target', where version 1 had "
                "'cup' and 'bowl' sections"
            )
        if value != SCENE_VERSION:
            raise SceneError(f"unsupported version {value} (this reader reads version {SCENE_VERSION})")
        return value


class _Text(_Spec):
    def __init__(self, choices: Sequence[str] | None = None):
        self.choices = tuple(choices) if choices else None

    def parse(self, value: Any) -> str:
        if not isinstance(value, str) or not value:
            raise SceneError(f"expected a non-empty string, got {_kind(value)}")
        if self.choices and value not in self.choices:
            raise SceneError(f"expected one of: {', '.join(self.choices)}; got {value!r}")
        return value


class _Vector(_Spec):
    def __init__(self, size: int | None, element: _Number | None = None, unit: str = ""):
        self.size, self.element, self.unit = size, element or _Number(), unit

    def parse(self, value: Any) -> tuple[float, ...]:
        count = "numbers" if self.size is None else f"{self.size} numbers"
        if not isinstance(value, (list, tuple)):
            raise SceneError(f"expected a list of {count}{self.unit}, got {_kind(value)}")
        if self.size is not None and len(value) != self.size:
            raise SceneError(f"expected a list of {count}{self.unit}, got {len(value)}")
        out = []
        for i, item in enumerate(value):
            try:
                out.append(self.element.parse(item))
            except SceneError as error:
                raise error.within(i) from None
        return tuple(out)

    def dump(self, value: tuple[float, ...]) -> list:
        return list(value)


class _Start(_Spec):
    """A joint configuration, or the word ``grasp_tool``."""

    def parse(self, value: Any) -> str | tuple[float, ...]:
        if isinstance(value, str):
            if value != GRASP_TOOL:
                raise SceneError(
                    f"expected a list of joint values or the string '{GRASP_TOOL}', got {value!r}"
                )
            return value
        if not isinstance(value, (list, tuple)):
            raise SceneError(
                f"expected a list of joint values or the string '{GRASP_TOOL}', got {_kind(value)}"
            )
        return _Vector(None).parse(value)

    def dump(self, value: str | tuple[float, ...]) -> str | list:
        return value if isinstance(value, str) else list(value)


class _Nested(_Spec):
    def __init__(self, cls: type):
        self.cls = cls

    def parse(self, value: Any) -> Any:
        if isinstance(value, self.cls):
            return value
        names = _field_names(self.cls)
        if not isinstance(value, dict):
            raise SceneError(f"expected a mapping with keys {', '.join(names)}; got {_kind(value)}")
        for key in value:
            if key not in names:
                raise SceneError(f"unknown key {key!r} (expected one of: {', '.join(names)})")
        return self.cls(**value)

    def dump(self, value: Any) -> dict:
        return _to_document(value)


class _ListOf(_Spec):
    def __init__(self, cls: type, maximum: int | None = None):
        self.item, self.maximum = _Nested(cls), maximum

    def parse(self, value: Any) -> tuple:
        if not isinstance(value, (list, tuple)):
            raise SceneError(f"expected a list, got {_kind(value)}")
        if self.maximum is not None and len(value) > self.maximum:
            raise SceneError(f"expected at most {self.maximum} items, got {len(value)}")
        out = []
        for i, item in enumerate(value):
            try:
                out.append(self.item.parse(item))
            except SceneError as error:
                raise error.within(i) from None
        return tuple(out)

    def dump(self, value: tuple) -> list:
        return [self.item.dump(v) for v in value]


class _Overrides(_Spec):
    """Fields of a C++ settings struct to override, as a sorted tuple of (name, value) pairs."""

    def __init__(self, settings: type, excluded: Sequence[str] = ()):
        self.settings, self.excluded = settings, tuple(excluded)

    def names(self) -> list:
        return [n for n in _settings_fields(self.settings) if n not in self.excluded]

    def parse(self, value: Any) -> tuple[tuple[str, float], ...]:
        if isinstance(value, tuple):
            value = dict(value)
        if not isinstance(value, dict):
            raise SceneError(f"expected a mapping of {self.settings.__name__} fields, got {_kind(value)}")
        names = self.names()
        out = {}
        for key, item in value.items():
            if key not in names:
                raise SceneError(f"unknown key {key!r} (expected one of: {', '.join(names)})")
            try:
                out[key] = _Number().parse(item)
            except SceneError as error:
                raise error.within(key) from None
        return tuple(sorted(out.items()))

    def dump(self, value: tuple[tuple[str, float], ...]) -> dict:
        return dict(value)


def _settings_fields(settings: type) -> list:
    return [n for n in dir(settings) if not n.startswith("_") and not callable(getattr(settings, n))]


# --------------------------------------------------------------------------------------------------
# The schema machinery: fields carry their parser; __post_init__ parses and checks.


class _Required:
    def __repr__(self) -> str:
        return "<required>"


_REQUIRED: Any = _Required()


def _field(spec: _Spec, default: Any = _REQUIRED, doc: str = "") -> Any:
    return field(default=default, metadata={"spec": spec, "doc": doc})


def _schema_fields(cls: type) -> list:
    return [f for f in dataclasses.fields(cls) if "spec" in f.metadata]


def _field_names(cls: type) -> list:
    return [f.name for f in _schema_fields(cls)]


class _Schema:
    """Parses every field through its spec (so that lists become tuples and dicts dataclasses), then
    runs the class's cross-field checks."""

    def __post_init__(self) -> None:
        for f in _schema_fields(type(self)):
            value = getattr(self, f.name)
            if value is _REQUIRED:
                raise SceneError(f"missing required key {f.name!r}")
            if value is None and f.default is None:
                continue
            try:
                object.__setattr__(self, f.name, f.metadata["spec"].parse(value))
            except SceneError as error:
                raise error.within(f.name) from None
        self._check()

    def _check(self) -> None:
        pass


def _to_document(obj: Any) -> dict:
    out = {}
    for f in _schema_fields(type(obj)):
        value = getattr(obj, f.name)
        if value is None or (value == () and f.default == ()):
            continue
        out[f.name] = f.metadata["spec"].dump(value)
    return _FlowMap(out) if isinstance(obj, Pose) else out


# --------------------------------------------------------------------------------------------------
# The scene.


@dataclass(frozen=True)
class Pose(_Schema):
    """A pose: position [m] and either RPY [rad] (R = Rz(yaw) Ry(pitch) Rx(roll)) or a unit quaternion."""

    xyz: tuple[float, float, float] = _field(_Vector(3, _COORDINATE, " [m]"), doc="position [m]")
    rpy: tuple[float, float, float] | None = _field(_Vector(3, unit=" [rad]"), None, "roll, pitch, yaw [rad]")
    quat_xyzw: tuple[float, float, float, float] | None = _field(
        _Vector(4), None, "unit quaternion x, y, z, w"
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


@dataclass(frozen=True)
class Robot(_Schema):
    """The arm: a shipped robot (``"panda"``, ``"kuka_iiwa"``) or a URDF file relative to the scene file."""

    urdf: str = _field(
        _Text(), doc="shipped robot name, or a path to a .urdf file relative to the scene file"
    )
    base_pose: Pose = _field(_Nested(Pose), _IDENTITY, "pose of the base link in the world")
    start: str | tuple[float, ...] = _field(_Start(), doc="joint configuration [rad], or 'grasp_tool'")
    base_link: str | None = _field(_Text(), None, "first link of the chain (required for a URDF path)")
    tip_link: str | None = _field(_Text(), None, "hand link of the chain (required for a URDF path)")

    def is_shipped(self) -> bool:
        return "/" not in self.urdf and "\\" not in self.urdf and not self.urdf.endswith(".urdf")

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
class Table(_Schema):
    """The table: a box; the pose is the box's centre (the top is at z = pose z + size z / 2)."""

    size: tuple[float, float, float] = _field(_Vector(3, _LENGTH, " [m]"), doc="full extents [m]")
    pose: Pose = _field(_Nested(Pose), doc="pose of the box's centre")


@dataclass(frozen=True)
class Placement(_Schema):
    """Where the task's tool (its body frame) starts, or where its target stands."""

    pose: Pose = _field(_Nested(Pose), doc="pose of the object's body frame")


@dataclass(frozen=True)
class Obstacle(_Schema):
    """A box (``size``: full extents) or a cylinder (``radius``, ``length`` along its z axis), posed at
    its centre."""

    name: str = _field(_Text(), doc="unique name")
    type: str = _field(_Text(("box", "cylinder")), doc="box or cylinder")
    size: tuple[float, float, float] | None = _field(
        _Vector(3, _LENGTH, " [m]"), None, "box: full extents [m]"
    )
    radius: float | None = _field(_LENGTH, None, "cylinder: radius [m]")
    length: float | None = _field(_LENGTH, None, "cylinder: length along z [m]")
    pose: Pose = _field(_Nested(Pose), doc="pose of the shape's centre")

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
class Scene(_Schema):
    """A tabletop problem. ``base_dir`` (the scene file's folder) resolves relative URDF paths."""

    version: int = _field(_Version(), doc=f"format version, {SCENE_VERSION}")
    robot: Robot = _field(_Nested(Robot))
    table: Table = _field(_Nested(Table))
    task: str = _field(_Text(), doc="a shipped task (pour, scoop) or a task file relative to the scene file")
    tool: Placement = _field(_Nested(Placement), doc="the tool's start pose")
    target: Placement = _field(_Nested(Placement), doc="the target's pose")
    obstacles: tuple[Obstacle, ...] = _field(
        _ListOf(Obstacle, MAX_OBSTACLES), (), "boxes and cylinders on the table"
    )
    seed: int = _field(_Integer(0, MAX_SEED), doc="seed of every random choice")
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
        self._check_start()
        try:
            self.task_definition()
        except (FileNotFoundError, ValueError) as error:  # a task file's own errors name it and the place
            raise SceneError(str(error), ("task",)) from None

    def _check_workspace(self) -> None:
        """The table's top near the base's height; the tool, the target and the obstacles within reach."""
        base = np.asarray(self.robot.base_pose.xyz)
        top = self.table.pose.xyz[2] + self.table.size[2] / 2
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

    def task_definition(self):
        """The task the scene names (:class:`cmaplan.task.TaskDefinition`), read once per file version."""
        from .task import resolve_task

        return resolve_task(self.task, self.base_dir)

    def _check_start(self) -> None:
        if isinstance(self.robot.start, str):
            return
        robot = self.base_robot_model()
        q = np.asarray(self.robot.start)
        where = ("robot", "start")
        if q.size != robot.dof:
            raise SceneError(f"expected {robot.dof} joint values for {robot.name}, got {q.size}", where)
        lower, upper = robot.lower_limits, robot.upper_limits
        for i, name in enumerate(robot.joint_names):
            if not lower[i] <= q[i] <= upper[i]:
                raise SceneError(
                    f"{name} = {float(q[i])!r} is outside its limits [{lower[i]:.4g}, {upper[i]:.4g}]",
                    (*where, i),
                )

    def urdf_path(self) -> Path | None:
        """The URDF file of a robot given by path (None for a shipped robot)."""
        if self.robot.is_shipped():
            return None
        return Path(self.base_dir or ".") / self.robot.urdf

    def base_robot_model(self) -> _core.RobotModel:
        """The arm as the URDF describes it (base at the origin, no tool)."""
        if self.robot.is_shipped():
            if self.robot.base_link is None:
                return _core.RobotModel.builtin(self.robot.urdf)
            return _core.RobotModel.from_urdf_string(
                _core.RobotModel.builtin_urdf(self.robot.urdf), self.robot.base_link, self.robot.tip_link
            )
        path = self.urdf_path()
        try:
            return _core.RobotModel.from_urdf_file(str(path), self.robot.base_link, self.robot.tip_link)
        except FileNotFoundError:
            raise SceneError(f"URDF file not found: {path}", ("robot", "urdf"), self.source) from None
        except ValueError as error:
            raise SceneError(f"{path}: {error}", ("robot", "urdf"), self.source) from None

    def robot_model(self) -> _core.RobotModel:
        """The arm placed at ``robot.base_pose`` holding the tool: its tool frame is the tool's body frame."""
        return (
            self.base_robot_model()
            .with_base_pose(self.robot.base_pose.matrix())
            .with_tool(self.task_definition().tool.grasp.matrix())
        )

    def obstacle(self, name: str) -> Obstacle:
        for obstacle in self.obstacles:
            if obstacle.name == name:
                return obstacle
        raise ValueError(f"no obstacle named {name!r} (have: {', '.join(o.name for o in self.obstacles)})")

    def to_document(self) -> dict:
        """The scene as plain YAML-ready Python data."""
        return _to_document(self)

    def to_yaml(self) -> str:
        """The scene as YAML text (comments of the original file are not kept)."""
        body = yaml.dump(
            self.to_document(),
            Dumper=_Dumper,
            sort_keys=False,
            default_flow_style=False,
            allow_unicode=True,
            width=110,
        )
        return f"# cmaplan scene, format version {SCENE_VERSION}: SI units, radians\n{body}"


# --------------------------------------------------------------------------------------------------
# YAML reading and writing.


class _FlowMap(dict):
    """A mapping written on one line (poses)."""


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(
    list,
    lambda d, v: d.represent_sequence(
        "tag:yaml.org,2002:seq", v, flow_style=not any(isinstance(item, (dict, list)) for item in v)
    ),
)
_Dumper.add_representer(
    _FlowMap, lambda d, v: d.represent_mapping("tag:yaml.org,2002:map", list(v.items()), flow_style=True)
)


class _Loader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate keys and reads 1e-3 and 2.5e3 as numbers (YAML 1.2), where
    PyYAML's YAML 1.1 rules would read them as strings."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                first = seen.get(key)
            except TypeError:
                raise SceneError(
                    f"line {key_node.start_mark.line + 1}: expected a string key, got {_kind(key)}"
                ) from None
            if first is not None:
                raise SceneError(
                    f"line {key_node.start_mark.line + 1}: duplicate key {key!r} (first at line {first})"
                )
            seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def parse_scene(text: str, source: str = "<string>", base_dir: str | Path | None = None) -> Scene:
    """Parse scene YAML text; ``source`` names it in error messages, ``base_dir`` resolves URDF paths.

    Raises
    ------
    SceneError
        (a ValueError) naming ``source`` and the place in the document.
    """
    document = _yaml_document(text, source)
    try:
        _check_top_level(document, Scene, _Version())
        return Scene(**document, base_dir=str(base_dir) if base_dir is not None else None, source=source)
    except SceneError as error:
        raise error.in_file(source) from None


def _yaml_document(text: str, source: str) -> Any:
    """The YAML document of ``text``; a SceneError naming ``source`` (and the line) if it is none."""
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
    except SceneError as error:
        raise error.in_file(source) from None
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        raise SceneError(
            f"{where}YAML syntax error: {error.problem or error.context}", source=source
        ) from None
    except yaml.YAMLError as error:
        raise SceneError(f"YAML error: {error}", source=source) from None
    except RecursionError:
        raise SceneError(
            "expected a YAML document, got one nested too deeply to read", source=source
        ) from None


def _check_top_level(document: Any, cls: type, version: _Spec) -> None:
    """A document of ``cls``: a mapping of its keys, its version (read first: it decides how to read
    the rest) supported."""
    names = _field_names(cls)
    if document is None:
        raise SceneError(f"expected a mapping with keys {', '.join(names)}; got an empty document")
    if not isinstance(document, dict):
        raise SceneError(f"expected a mapping with keys {', '.join(names)}; got {_kind(document)}")
    if "version" not in document:
        raise SceneError("missing required key 'version'")
    try:
        version.parse(document["version"])
    except SceneError as error:
        raise error.within("version") from None
    for key in document:
        if key not in names:
            raise SceneError(f"unknown key {key!r} (expected one of: {', '.join(names)})")


def _check_file(path: Path, kind: str, error: type[SceneError]) -> None:
    """FileNotFoundError when ``path`` does not exist, ``error`` when it is no regular file (a directory,
    a device such as /dev/zero, a pipe) or larger than MAX_DOCUMENT_BYTES."""
    if not path.exists():
        raise FileNotFoundError(f"{kind} file not found: {path}")
    if path.is_dir():
        raise error(f"expected a {kind} file, got a directory", source=str(path))
    if not path.is_file():
        raise error(
            f"expected a {kind} file, got a special file (a device, a pipe or a socket)", source=str(path)
        )
    size = path.stat().st_size
    if size > MAX_DOCUMENT_BYTES:
        raise error(
            f"expected a {kind} file of at most {MAX_DOCUMENT_BYTES} bytes, got {size}", source=str(path)
        )


def _cached_reader(kind: str, error: type[SceneError], parse, size: int = 32):
    """A reader of ``kind`` files: ``parse(text, shown_name, folder)`` once per path and modification
    time; a missing file is a FileNotFoundError, a directory or non-UTF-8 text an ``error``."""

    @functools.lru_cache(maxsize=size)
    def cached(resolved: str, mtime_ns: int, shown: str):
        return parse(_read_text(Path(resolved), shown, error), shown, Path(resolved).parent)

    def read(path: str | os.PathLike):
        path = Path(path)
        _check_file(path, kind, error)
        resolved = path.resolve()
        return cached(str(resolved), resolved.stat().st_mtime_ns, str(path))

    return read


def _read_text(path: Path, source: str, error: type[SceneError]) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as decode:
        raise error(f"expected UTF-8 text: {decode}", source=source) from None


def load_scene(path: str | Path) -> Scene:
    """Read a scene file.

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    SceneError
        (a ValueError) for anything else wrong, naming the file and the place in the document.
    """
    path = Path(path)
    _check_file(path, "scene", SceneError)
    return parse_scene(_read_text(path, str(path), SceneError), source=str(path), base_dir=path.parent)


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


def _shipped_names(folder: str) -> list:
    """Names of the YAML files shipped in a package folder (``scenes``, ``tasks``)."""
    files = resources.files(__package__) / folder
    return sorted(p.name[: -len(".yaml")] for p in files.iterdir() if p.name.endswith(".yaml"))


def _shipped_path(folder: str, name: str, kind: str) -> str:
    path = resources.files(__package__) / folder / f"{name}.yaml"
    if not path.is_file():
        known = ", ".join(_shipped_names(folder))
        raise ValueError(f"unknown shipped {kind} {name!r}; expected one of: {known}")
    return str(path)


def shipped_scenes() -> list:
    """Names of the scene files shipped in cmaplan/scenes."""
    return _shipped_names("scenes")


def scene_path(name: str) -> str:
    """Path of a shipped scene file (``"pour_default"``)."""
    return _shipped_path("scenes", name, "scene")
