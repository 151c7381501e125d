"""Task files: a complex motor action described as data (pouring, scooping, or one of your own).

A task names what the planner, the sampler, the simulator and the benchmark need to know about an
action, so that none of them knows about pouring or scooping in particular:

- ``demonstration``: the recorded motion, tool poses in the target's frame (a shipped one by name, or
  a CSV/NPZ file relative to the task file);
- ``tool``: the held object (an open ``vessel`` or a compound of ``shapes``), the demonstration's tool
  frame in it, the grasp, the points the obstacle potentials repel, where it holds content;
- ``target``: the object the action is performed on (the bowl, the plate);
- ``transition``: a task space region of transition poses relative to the target, and ``goal``: the
  tolerances of the DMP goals around the demonstration's final pose relative to the target (turned
  about the target's vertical to face the way the tool came from);
- ``constraint``: kept while motion planning (the tool's ``upright_axis`` vertical, or none);
- ``scoring``: the weights of the rollout score; ``spill``: how far the tool may lean away from the
  target; ``content`` and ``success``: the beads and the measure of a successful run in simulation.

The format is strict in the manner of scene files (see :mod:`cmaplan.scene`): unknown keys, missing
required keys, wrong types and out-of-range values are errors that name the file and the place.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .geometry import rpy_from_rotation
from .limits import MAX_BEADS, MAX_DENSITY, MAX_GOAL_TOLERANCE, MAX_MASS, MAX_START_HEIGHT
from .scene import Pose, SceneError
from .schema import (
    COORDINATE,
    LENGTH,
    NON_NEGATIVE,
    POSITIVE,
    Axis,
    Flag,
    Integer,
    ListOf,
    Nested,
    Number,
    Overrides,
    Points,
    Schema,
    SchemaError,
    Spec,
    Text,
    Vector,
    Version,
    cached_reader,
    describe,
    parse_document,
    schema_field,
    shipped_names,
    shipped_path,
)

TASK_VERSION = 2
#: How far from the spill tilt to the demonstration's largest tilt an executed pour must tilt: a trace
#: that stops two thirds of the way poured 17 to 25 of 50 beads in slow pours; at 0.9 all of them.
POUR_FRACTION = 0.9
#: How much of the demonstration's drag under the content an executed scoop must drag: plans that held
#: fewer beans than success counts mostly dragged under a third of it, and a drag gathers in proportion
#: to its length.
DRAG_FRACTION = 1.0 / 3.0
#: The versions this reader reads: version 1 gives the grasp in the robot's tip link frame, version 2 in
#: its grasp frame (the tool centre point between the fingers, from the robot's description).
TASK_VERSIONS = (1, 2)
_IDENTITY = Pose.identity()
_VERSION = Version(TASK_VERSION, "task", also=tuple(v for v in TASK_VERSIONS if v != TASK_VERSION))
_MASS = Number(0.0, exclusive=True, maximum=MAX_MASS)

#: [m] of a vessel tool's base left out of the planner's collision shape, so that a cup resting on
#: the table can be lifted off it (a DMP rollout settles and tilts by a few degrees before it lifts).
SUPPORT_ALLOWANCE = 0.005

#: pybullet's compound shapes hold at most 16 primitives: createCollisionShapeArray drops the rest
#: silently and createVisualShapeArray crashes the process.
MAX_PRIMITIVES = 16

__all__ = [
    "TaskDefinition",
    "TaskError",
    "load_task",
    "parse_task",
    "shipped_tasks",
    "task_path",
]


class TaskError(SceneError):
    """A task document that breaks the format: the message names the file and the place in it."""


_ROWS = {
    "cartesian": ("x", "y", "z", "roll", "pitch", "yaw"),
    "cylindrical": ("radius", "azimuth", "z", "roll", "pitch", "yaw"),
}


class _Bounds(Spec):
    """The six ranges of a task space region, by name: ``{x: [lo, hi], ...}``; ranges left out are 0."""

    def parse(self, value: Any) -> tuple[tuple[str, float, float], ...]:
        if isinstance(value, tuple):
            return value
        names = sorted(set(_ROWS["cartesian"] + _ROWS["cylindrical"]))
        if not isinstance(value, dict):
            raise SchemaError(
                f"expected a mapping of ranges [lower, upper] by coordinate, got {describe(value)}"
            )
        out = []
        for key, item in value.items():
            if key not in names:
                raise SchemaError(f"unknown key {key!r} (expected one of: {', '.join(names)})")
            try:
                low, high = Vector(2, COORDINATE).parse(item)
            except SchemaError as error:
                raise error.within(key) from None
            if low > high:
                raise SchemaError(f"expected lower <= upper, got [{low!r}, {high!r}]", (key,))
            out.append((key, low, high))
        return tuple(out)

    def dump(self, value: tuple) -> dict:
        return {name: [low, high] for name, low, high in value}


@dataclass(frozen=True)
class Shape(Schema, error=TaskError):
    """A box (``size``: full extents) or a cylinder (``radius``, ``length`` along its z axis) posed in an
    object's frame."""

    type: str = schema_field(Text(("box", "cylinder")), doc="box or cylinder")
    size: tuple[float, float, float] | None = schema_field(
        Vector(3, LENGTH, " [m]"), None, "box: full extents [m]"
    )
    radius: float | None = schema_field(LENGTH, None, "cylinder: radius [m]")
    length: float | None = schema_field(LENGTH, None, "cylinder: length along z [m]")
    pose: Pose = schema_field(Nested(Pose), _IDENTITY, "pose of the shape's centre in the object's frame")

    def _check(self) -> None:
        needs, refuses = (
            (("size",), ("radius", "length")) if self.type == "box" else (("radius", "length"), ("size",))
        )
        for key in needs:
            if getattr(self, key) is None:
                raise TaskError(f"a {self.type} needs {key!r}")
        for key in refuses:
            if getattr(self, key) is not None:
                raise TaskError(f"a {self.type} takes {' and '.join(map(repr, needs))}, not {key!r}")

    def collision_shape(self, frame: np.ndarray) -> _core.CollisionShape:
        """The shape for the planner's collision world, in the frame ``frame`` (the object's pose there)."""
        origin = frame @ self.pose.matrix()
        if self.type == "box":
            return _core.CollisionShape.box(np.asarray(self.size), origin)
        return _core.CollisionShape.cylinder(self.radius, self.length, origin)

    def primitive(self) -> dict:
        """The shape as a simulation primitive (see cmaplan.simulation)."""
        m = self.pose.matrix()
        out = dict(type=self.type, xyz=tuple(m[:3, 3]), rotation=m[:3, :3])
        if self.type == "box":
            out["half_extents"] = tuple(np.asarray(self.size) / 2)
        else:
            out.update(radius=self.radius, length=self.length)
        return out

    def corners(self) -> np.ndarray:
        """(8, 3) corners of the shape's bounding box (a cylinder's: its enclosing box) in the object's
        frame."""
        m = self.pose.matrix()
        half = (
            np.asarray(self.size) / 2
            if self.type == "box"
            else np.array([self.radius, self.radius, self.length / 2])
        )
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        return corners @ m[:3, :3].T + m[:3, 3]

    def bounding_radius(self) -> float:
        """The farthest any of the shape's points lies from the object's z axis (an upper bound)."""
        points = self.corners()
        return float(np.max(np.hypot(points[:, 0], points[:, 1])))


@dataclass(frozen=True)
class Vessel(Schema, error=TaskError):
    """An open cylinder (cup, bowl, plate): frame at the centre of its base, z out of the opening."""

    radius: float = schema_field(LENGTH, doc="outer radius [m]")
    height: float = schema_field(LENGTH, doc="outer height, base to rim [m]")
    wall: float = schema_field(LENGTH, doc="wall thickness [m]")
    base: float | None = schema_field(LENGTH, None, "base thickness [m] (default: the wall's)")

    @property
    def floor(self) -> float:
        """Height of the inside of the base above the body frame [m]."""
        return self.wall if self.base is None else self.base

    def _check(self) -> None:
        if self.floor >= self.height:
            raise TaskError(
                f"expected base < height, got base {self.floor!r} m >= height {self.height!r} m", ("base",)
            )
        if self.wall >= self.radius:
            raise TaskError(
                f"expected wall < radius, got wall {self.wall!r} m >= radius {self.radius!r} m", ("wall",)
            )
        if self.wall >= self.height:
            raise TaskError(
                f"expected wall < height, got wall {self.wall!r} m >= height {self.height!r} m", ("wall",)
            )


def _footprint_radius(obj: Any) -> float:
    """Radius of the circle about a tool's or target's z axis that covers it (for scene layout)."""
    if obj.vessel is not None:
        return obj.vessel.radius
    return max(s.bounding_radius() for s in obj.shapes)


def _check_body(obj: Any) -> None:
    if (obj.vessel is None) == (not obj.shapes):
        got = "both" if obj.vessel is not None else "neither"
        raise TaskError(f"expected exactly one of 'vessel', 'shapes', got {got}")
    if len(obj.shapes) > MAX_PRIMITIVES:
        raise TaskError(
            f"expected at most {MAX_PRIMITIVES} shapes (pybullet's compound limit), got {len(obj.shapes)}",
            ("shapes",),
        )


@dataclass(frozen=True)
class Tool(Schema, error=TaskError):
    """The held object. Its body frame is what the scene's ``tool.pose`` places and ``grasp`` holds."""

    name: str = schema_field(Text(), doc="name of the tool (in contacts and pictures)")
    vessel: Vessel | None = schema_field(Nested(Vessel), None, "an open cylinder (a cup)")
    shapes: tuple[Shape, ...] = schema_field(
        ListOf(Shape), (), "or a compound of boxes and cylinders (a scoop)"
    )
    holds: Shape | None = schema_field(
        Nested(Shape), None, "shapes only: the box in which content counts as held (a vessel: its interior)"
    )
    frame: Pose = schema_field(Nested(Pose), _IDENTITY, "the demonstration's tool frame in the body frame")
    grasp: Pose = schema_field(
        Nested(Pose),
        doc="the body frame in the robot's grasp frame: the tool centre point between the fingers, z the"
        " approach axis, y the closing axis (version 1 task files: in the tip link's frame)",
    )
    mass: float = schema_field(_MASS, doc="[kg]")
    start_height: float = schema_field(
        Number(0.0, maximum=MAX_START_HEIGHT),
        0.0,
        "height of the body frame above the table at the start [m]",
    )
    control_points: tuple[tuple[float, float, float], ...] = schema_field(
        Points(),
        doc="points repelled by obstacles, in the demonstration's tool frame [m] (the hand is added)",
    )
    grip: float | None = schema_field(LENGTH, None, "width the fingers close on [m] (a vessel: its diameter)")
    spin: tuple[float, float] = schema_field(
        Vector(2, unit=" [rad]"),
        (0.0, 0.0),
        "the turns about the upright axis (through the body frame's origin) that the grasp may give the "
        "tool at its start: [-pi, pi] for a tool symmetric about that axis (a cup), [0, 0] for none",
    )

    def _check(self) -> None:
        _check_body(self)
        lo, hi = self.spin
        if not -math.pi - 1e-9 <= lo <= 0.0 <= hi <= math.pi + 1e-9:
            raise TaskError(f"expected -pi <= low <= 0 <= high <= pi, got [{lo!r}, {hi!r}]", ("spin",))
        if self.holds is not None and self.holds.type != "box":
            raise TaskError("expected a box", ("holds", "type"))
        if self.vessel is not None and self.holds is not None:
            raise TaskError("a vessel holds content in its interior: 'holds' is for a tool made of shapes")

    def grip_width(self) -> float:
        if self.grip is not None:
            return self.grip
        return 2 * self.vessel.radius if self.vessel is not None else 0.02

    def planner_shapes(self, tool_from_body: np.ndarray) -> list[_core.CollisionShape]:
        """Collision shapes in the robot's tool frame. A vessel is a solid cylinder (conservative)
        without the bottom SUPPORT_ALLOWANCE, so that it can be lifted off the table it stands on."""
        if self.vessel is None:
            return [s.collision_shape(tool_from_body) for s in self.shapes]
        length = self.vessel.height - SUPPORT_ALLOWANCE
        origin = tool_from_body.copy()
        origin[:3, 3] += origin[:3, :3] @ np.array([0.0, 0.0, SUPPORT_ALLOWANCE + length / 2])
        return [_core.CollisionShape.cylinder(self.vessel.radius, length, origin)]

    def footprint_radius(self) -> float:
        """Radius of the circle about the body's z axis that covers it (for scene layout)."""
        return _footprint_radius(self)


@dataclass(frozen=True)
class Target(Schema, error=TaskError):
    """The object acted on; the regions are given in its frame. The planner treats it as a solid (a
    vessel: a solid cylinder) that the tool may touch only when ``tool_contact`` is set (scooping)."""

    name: str = schema_field(Text(), doc="name of the target")
    vessel: Vessel | None = schema_field(Nested(Vessel), None, "an open cylinder (a bowl, a plate)")
    shapes: tuple[Shape, ...] = schema_field(ListOf(Shape), (), "or a compound of boxes and cylinders")
    mass: float = schema_field(_MASS, doc="[kg]")
    tool_contact: bool = schema_field(Flag(), False, "the tool may touch and enter the target")
    clearance: float = schema_field(
        NON_NEGATIVE,
        0.01,
        "the planner keeps the robot (and a tool that may not touch it) this far away [m]",
    )

    def _check(self) -> None:
        _check_body(self)

    def planner_shapes(self) -> list[_core.CollisionShape]:
        """Collision shapes in the target's frame, grown by ``clearance``: the simulated arm's meshes
        reach a little beyond the planner's primitives, and it follows its plan within about 0.01 rad."""
        c = self.clearance
        if self.vessel is None:
            grown = []
            for s in self.shapes:
                origin = s.pose.matrix()
                if s.type == "box":
                    grown.append(_core.CollisionShape.box(np.asarray(s.size) + 2 * c, origin))
                else:
                    grown.append(_core.CollisionShape.cylinder(s.radius + c, s.length + 2 * c, origin))
            return grown
        origin = np.eye(4)
        origin[2, 3] = (self.vessel.height + c) / 2  # the base stays on the table
        return [_core.CollisionShape.cylinder(self.vessel.radius + c, self.vessel.height + c, origin)]

    def footprint_radius(self) -> float:
        """Radius of the circle about the target's z axis that covers it (for scene layout)."""
        return _footprint_radius(self)

    def height(self) -> float:
        """The highest point above the target's frame."""
        if self.vessel is not None:
            return self.vessel.height
        return max(float(s.corners()[:, 2].max()) for s in self.shapes)


@dataclass(frozen=True)
class Region(Schema, error=TaskError):
    """A task space region of the demonstration's tool frame: ``frame`` (w) in the target's frame, the
    tool frame's offset in w (Tw_e, identity by default) and the six ranges."""

    coordinates: str = schema_field(Text(tuple(_ROWS)), "cartesian", "cartesian or cylindrical")
    frame: Pose = schema_field(Nested(Pose), _IDENTITY, "the region's frame w in the target's frame")
    offset: Pose = schema_field(Nested(Pose), _IDENTITY, "the tool frame in w when the displacement is zero")
    bounds: tuple[tuple[str, float, float], ...] = schema_field(
        _Bounds(), doc="ranges by coordinate [m, rad]"
    )
    height_from_demonstration: bool = schema_field(
        Flag(),
        False,
        "the z range is about the demonstration's start height rather than the target (for a "
        "generalisation that keeps demonstrated heights: a DMP carries a start's offset far into its motion)",
    )

    def _check(self) -> None:
        rows = _ROWS[self.coordinates]
        for name, _, _ in self.bounds:
            if name not in rows:
                raise TaskError(
                    f"a {self.coordinates} region has no coordinate {name!r} (expected: {', '.join(rows)})",
                    ("bounds",),
                )
        try:
            self.tsr(np.eye(4))
        except ValueError as error:
            raise TaskError(str(error), ("bounds",)) from None

    def bounds_matrix(self) -> np.ndarray:
        rows = _ROWS[self.coordinates]
        b = np.zeros((6, 2))
        for name, low, high in self.bounds:
            b[rows.index(name)] = (low, high)
        return b

    def tsr(self, target_pose: np.ndarray, demonstration_start: float = 0.0) -> _core.TaskSpaceRegion:
        """The region at a target; ``demonstration_start`` is the demonstration's start height in the
        target's frame (used by ``height_from_demonstration``)."""
        frame = self.frame.matrix()
        if self.height_from_demonstration:
            frame[2, 3] += demonstration_start
        coordinates = (
            _core.TsrCoordinates.CYLINDRICAL
            if self.coordinates == "cylindrical"
            else _core.TsrCoordinates.CARTESIAN
        )
        offset, bounds = self.offset.matrix(), self.bounds_matrix()
        return _core.TaskSpaceRegion(target_pose @ frame, offset, bounds, coordinates)

    def lowest(self, demonstration_start: float = 0.0) -> float:
        """The region's lowest z in the target frame (for a level region frame)."""
        start = demonstration_start if self.height_from_demonstration else 0.0
        return float(self.frame.matrix()[2, 3] + start + self.bounds_matrix()[2, 0])


@dataclass(frozen=True)
class Goal(Schema, error=TaskError):
    """DMP goals: the demonstration's final tool pose relative to the target, turned about the target's
    vertical in any direction, within these tolerances (half-widths)."""

    position_tolerance: tuple[float, float, float] = schema_field(
        Vector(3, Number(0.0, maximum=MAX_GOAL_TOLERANCE), " [m]"), (0.03, 0.03, 0.03), "x, y, z [m]"
    )
    angle_tolerance: tuple[float, float] = schema_field(
        Vector(2, Number(0.0, maximum=math.pi), " [rad]"), (0.15, 0.15), "roll, pitch [rad] (yaw is free)"
    )


@dataclass(frozen=True)
class Constraint(Schema, error=TaskError):
    """What motion planning keeps: ``upright`` (the tool's upright axis vertical) or ``none``."""

    type: str = schema_field(Text(("upright", "none")), doc="upright or none")
    tolerance: float = schema_field(
        POSITIVE, 0.04, "upright: the constraint's tolerance (the axis's distance from vertical)"
    )


@dataclass(frozen=True)
class Spill(Schema, error=TaskError):
    """A rollout may lean the tool's upright axis at most ``tilt`` from vertical while the tool is more
    than ``radius`` from its goal, horizontally."""

    tilt: float = schema_field(Number(0.0, exclusive=True), doc="[rad]")
    radius: float = schema_field(NON_NEGATIVE, doc="[m]")

    def _check(self) -> None:
        if self.tilt > math.pi:
            raise TaskError(f"expected at most pi, got {self.tilt!r}", ("tilt",))


@dataclass(frozen=True)
class Delivery(Schema, error=TaskError):
    """What the executed motion (the part of a DMP rollout that IK follows, not the rollout) must do for
    a plan to count as solved; the planner rejects transitions whose motion does not."""

    tilt: float | None = schema_field(
        NON_NEGATIVE,
        None,
        "the least tilt of the upright axis from vertical the executed motion reaches [rad]; default: nine "
        "tenths of the way from spill.tilt to the demonstration's largest tilt (0 without a spill limit)",
    )
    over_opening: bool = schema_field(
        Flag(),
        False,
        "while tilted past spill.tilt, the content leaves over the target's opening: the tool's lip (the "
        "lowest point of its rim; inverted, the rim's centre) within the target's radius, and, thrown "
        "ahead as it rolls out of a tool tilted past a quarter turn, lands inside the target's rim "
        "(vessels only)",
    )
    margin: float = schema_field(
        NON_NEGATIVE,
        0.0,
        "over_opening: how far beyond the target's rim the lip may be [m] (content leaves it moving inward)",
    )
    lift: bool = schema_field(
        Flag(),
        False,
        "the executed motion lifts the tool's body frame to success.min_height above the table",
    )
    lift_tilt: float = schema_field(
        Number(0.0, exclusive=True), 0.35, "lift: the tool within this tilt of level as it does [rad]"
    )
    dip: bool = schema_field(
        Flag(),
        False,
        "before it lifts, the executed motion brings the tool's body frame (a scoop's floor) down to the "
        "top of a layer of content (the target's floor + its diameter) over the content's patch "
        "(content on_target only)",
    )
    drag: float | None = schema_field(
        NON_NEGATIVE,
        None,
        "dip: how far the tool's body frame moves horizontally down there before it lifts [m] (a scoop "
        "gathers what it drags under); default: DRAG_FRACTION of the demonstration's own drag",
    )


@dataclass(frozen=True)
class Content(Schema, error=TaskError):
    """The beads the action moves, and where they start: ``in_tool`` (a vessel tool) or ``on_target``
    (a vessel target, in a patch of ``patch_radius`` around ``patch_centre``)."""

    count: int = schema_field(Integer(1, MAX_BEADS), doc="number of beads")
    radius: float = schema_field(LENGTH, doc="[m]")
    density: float = schema_field(Number(0.0, exclusive=True, maximum=MAX_DENSITY), doc="[kg/m^3]")
    friction: float = schema_field(NON_NEGATIVE, 0.4, "lateral friction")
    rolling_friction: float = schema_field(NON_NEGATIVE, 0.0005, "rolling and spinning friction")
    restitution: float = schema_field(NON_NEGATIVE, 0.5, "restitution")
    start: str = schema_field(Text(("in_tool", "on_target")), doc="in_tool or on_target")
    patch_centre: tuple[float, float] = schema_field(
        Vector(2, unit=" [m]"), (0.0, 0.0), "on_target: [m] in the target frame"
    )
    patch_radius: float | None = schema_field(
        POSITIVE, None, "on_target: radius of the patch [m] (default: the vessel's floor)"
    )

    def _check(self) -> None:
        if self.restitution > 1:
            raise TaskError(f"expected at most 1, got {self.restitution!r}", ("restitution",))

    @property
    def mass(self) -> float:
        return self.density * 4.0 / 3.0 * math.pi * self.radius**3


@dataclass(frozen=True)
class Success(Schema, error=TaskError):
    """A run succeeds when at least ``min_beads`` beads end ``in_target`` (poured) or ``in_tool``
    (scooped, and then only while the tool is at least ``min_height`` above the table)."""

    measure: str = schema_field(Text(("in_target", "in_tool")), doc="in_target or in_tool")
    min_beads: int = schema_field(Integer(1, MAX_BEADS), doc="the fewest beads that count as success")
    min_height: float | None = schema_field(
        NON_NEGATIVE, None, "in_tool: the tool's body frame's least height above the table [m]"
    )


@dataclass(frozen=True)
class TaskDefinition(Schema, error=TaskError):
    """A complex motor action (see the module docstring). ``base_dir`` resolves the demonstration path."""

    version: int = schema_field(_VERSION, doc=f"format version, {TASK_VERSION}")
    name: str = schema_field(Text(), doc="the task's name (in records and reports)")
    demonstration: str = schema_field(Text(), doc="a shipped demonstration (pour, scoop) or a .csv/.npz path")
    generalisation: str = schema_field(
        Text(tuple(n.lower() for n in _core.Generalisation.__members__)),
        "z_rotation_dilatation",
        "how the DMP adapts the demonstration to new start and goal poses",
    )
    tool: Tool = schema_field(Nested(Tool))
    target: Target = schema_field(Nested(Target))
    upright_axis: tuple[float, float, float] = schema_field(
        Axis(), (0.0, 0.0, 1.0), "the tool axis that is vertical when the tool is upright or level"
    )
    heading_axis: tuple[float, float, float] | None = schema_field(
        Axis(),
        None,
        "the tool axis that points along the action (turned toward the target); none for a symmetric tool",
    )
    transition: Region = schema_field(
        Nested(Region), doc="transition poses of the tool frame, in the target frame"
    )
    goal: Goal = schema_field(Nested(Goal), Goal())
    constraint: Constraint = schema_field(Nested(Constraint), Constraint(type="upright"))
    spill: Spill | None = schema_field(
        Nested(Spill), None, "the content's spill limit (none: the tool may lean anywhere)"
    )
    delivery: Delivery = schema_field(Nested(Delivery), Delivery(), "what the executed motion must do")
    scoring: tuple[tuple[str, float], ...] = schema_field(
        Overrides(_core.ScoreSettings, excluded=("form", "similarity", "reference_distance")),
        (),
        "overrides of ScoreSettings",
    )
    content: Content = schema_field(Nested(Content))
    success: Success = schema_field(Nested(Success))
    base_dir: str | None = field(default=None, compare=False, repr=False)
    source: str | None = field(default=None, compare=False, repr=False)  # the file, in error messages

    def _check(self) -> None:
        if self.content.start == "in_tool" and self.tool.vessel is None:
            raise TaskError("content that starts in_tool needs a vessel tool", ("content", "start"))
        if self.content.start == "on_target" and self.target.vessel is None:
            raise TaskError("content that starts on_target needs a vessel target", ("content", "start"))
        if self.success.measure == "in_tool" and self.tool.vessel is None and self.tool.holds is None:
            raise TaskError("the in_tool measure needs a vessel tool or tool.holds", ("success", "measure"))
        if self.success.measure == "in_target" and self.target.vessel is None:
            raise TaskError("the in_target measure needs a vessel target", ("success", "measure"))
        if self.success.min_beads > self.content.count:
            raise TaskError(
                f"expected at most the content's {self.content.count} beads, got {self.success.min_beads}",
                ("success", "min_beads"),
            )
        if self.heading_axis is not None and abs(float(np.dot(self.heading_axis, self.upright_axis))) > 0.99:
            raise TaskError("expected a heading axis that is not the upright axis", ("heading_axis",))
        if self.heading_axis is not None:
            yaw = dict((n, (lo, hi)) for n, lo, hi in self.transition.bounds).get("yaw", (0.0, 0.0))
            if yaw[1] - yaw[0] < 2 * math.pi - 1e-6:
                raise TaskError(
                    "a headed tool is turned to face the target: expected the transition's yaw free "
                    f"([-pi, pi]), got [{yaw[0]!r}, {yaw[1]!r}]",
                    ("transition", "bounds", "yaw"),
                )
        if not self.transition.height_from_demonstration:  # else checked where the demonstration is read
            self.check_transition_height()
        try:
            self.score_settings()
        except ValueError as error:
            raise TaskError(str(error), ("scoring",)) from None
        if self.delivery.over_opening and (self.tool.vessel is None or self.target.vessel is None):
            raise TaskError("expected a vessel tool and a vessel target", ("delivery", "over_opening"))
        if self.delivery.over_opening and self.spill is None:
            raise TaskError(
                "the tilt past which content leaves is spill.tilt: expected a spill section",
                ("delivery", "over_opening"),
            )
        if self.delivery.drag is not None and not self.delivery.dip:
            raise TaskError("expected dip: true, the dip the drag is part of", ("delivery", "drag"))
        if self.delivery.dip and self.content.start != "on_target":
            raise TaskError("expected content that starts on_target, to dip under", ("delivery", "dip"))
        if self.delivery.lift and self.success.min_height is None:
            raise TaskError("expected success.min_height, the height to lift to", ("delivery", "lift"))

    # -- what the planner and the simulator take ----------------------------------------------------

    def delivered(self, in_target: int, in_tool: int, tool_height: float) -> int:
        """The beads a run delivers under the success measure: those in the target, or those the tool
        holds while it is at least ``success.min_height`` above the table (0 below it)."""
        if self.success.measure == "in_target":
            return in_target
        low = self.success.min_height is not None and tool_height < self.success.min_height
        return 0 if low else in_tool

    def grasp_in_tip_frame(self, grasp_frame: np.ndarray) -> np.ndarray:
        """The tool's body frame in the robot's tip link frame (4, 4), for a robot whose description
        places its grasp frame at ``grasp_frame`` on the tip link."""
        grasp = self.tool.grasp.matrix()
        return grasp if self.version == 1 else np.asarray(grasp_frame) @ grasp

    def demonstration_path(self) -> str:
        from .demonstrations import SHIPPED, demonstration_path

        if self.demonstration in SHIPPED:
            return demonstration_path(self.demonstration)
        return str(Path(self.base_dir or ".") / self.demonstration)

    def load_demonstration(self) -> _core.Demonstration:
        from .demonstrations import load_demonstration

        path = self.demonstration_path()
        try:
            return load_demonstration(path)
        except FileNotFoundError:
            raise self.error(f"demonstration file not found: {path}", ("demonstration",)) from None
        except ValueError as error:
            raise self.error(str(error), ("demonstration",)) from None

    def error(self, message: str, where: tuple = ()) -> TaskError:
        """A TaskError about this task, naming its file and the place ``where`` in it."""
        return TaskError(message, where, self.source)

    def dmp_settings(self) -> _core.DmpSettings:
        return _core.DmpSettings(generalisation=_core.Generalisation.__members__[self.generalisation.upper()])

    def score_settings(self) -> _core.ScoreSettings:
        settings = _core.ScoreSettings()
        for name, value in self.scoring:
            if value < 0 or (name == "min_completion" and value > 1):
                expected = "in [0, 1]" if name == "min_completion" else ">= 0"
                raise ValueError(f"{name}: expected {expected}, got {value!r}")
            setattr(settings, name, value)
        return settings

    def check_transition_height(self, demonstration_start: float = 0.0) -> None:
        """A TaskError unless the transition region stays above a target the tool may not touch;
        ``demonstration_start`` places a ``height_from_demonstration`` region."""
        lowest = self.transition.lowest(demonstration_start)
        if self.target.tool_contact or lowest > self.target.height():
            return
        about = " (about the demonstration's start)" if self.transition.height_from_demonstration else ""
        raise self.error(
            f"the transition region's lowest z {lowest!r} m{about} is not above the "
            f"{self.target.name} ({self.target.height()!r} m high), which the tool may not touch",
            ("transition", "bounds", "z"),
        )

    def delivery_rule(
        self,
        target_pose: np.ndarray,
        table_top: float,
        demonstration_tilt: float,
        demonstration_drag: float = 0.0,
    ) -> _core.DeliveryRule:
        """The planner's :class:`DeliveryRule` for a target placed at ``target_pose`` on a table whose top
        is at ``table_top``; ``demonstration_tilt`` is the demonstration's largest tilt [rad] and
        ``demonstration_drag`` its drag under the content (:meth:`demonstration_drag`) [m]."""
        d, rule = self.delivery, _core.DeliveryRule()
        if d.tilt is not None:
            rule.min_tilt = d.tilt
        elif self.spill is not None and demonstration_tilt > self.spill.tilt:
            rule.min_tilt = self.spill.tilt + POUR_FRACTION * (demonstration_tilt - self.spill.tilt)
        tool_from_body = self.tool_from_body()
        if d.lift:
            rule.lift_height = table_top + self.success.min_height
            rule.lift_point = tool_from_body[:3, 3]
            rule.lift_max_tilt = d.lift_tilt
        if d.dip:
            content, target = self.content, self.target.vessel
            rule.dip_point = tool_from_body[:3, 3]
            rule.dip_centre = (target_pose @ np.array([*content.patch_centre, target.floor, 1.0]))[:3]
            rule.dip_height = rule.dip_centre[2] + 2 * content.radius
            rule.dip_radius = content.patch_radius or target.radius - target.wall
            rule.dip_length = d.drag if d.drag is not None else DRAG_FRACTION * demonstration_drag
        if d.over_opening:
            vessel, target = self.tool.vessel, self.target.vessel
            rule.over_opening = True
            rule.rim_centre = (tool_from_body @ np.array([0.0, 0.0, vessel.height, 1.0]))[:3]
            rule.rim_radius = vessel.radius
            rule.opening_centre = (target_pose @ np.array([0.0, 0.0, target.height, 1.0]))[:3]
            rule.opening_radius = target.radius + d.margin
            # Poured past a quarter turn, the content rolls the tool's depth and is thrown ahead: it
            # must land inside the target's rim.
            rule.roll_length = vessel.height
            rule.landing_radius = target.radius
        return rule

    def demonstration_drag(self, poses: np.ndarray) -> float:
        """How far the demonstration's tool poses ``(m, 4, 4)``, recorded in the target's frame (its base
        on the table top), drag the tool under the content before they lift [m]; 0 without a dip."""
        if not self.delivery.dip:
            return 0.0
        rule = self.delivery_rule(np.eye(4), 0.0, 0.0)
        return float(_core.dip_travel(rule, np.asarray(self.upright_axis), poses))

    def tool_from_body(self) -> np.ndarray:
        """The tool's body frame in the demonstration's tool frame (the robot's tool frame)."""
        return np.linalg.inv(self.tool.frame.matrix())

    def goal_region(self, target_pose: np.ndarray, final: np.ndarray) -> _core.TaskSpaceRegion:
        """DMP goals around the target's axis at the demonstration's final height and tilt (``final``:
        the demonstration's last tool pose in the target frame); the sampler turns each about the vertical
        and moves it back by the demonstration's final offset (MotorActionProblem.goal_approach_offset)."""
        rpy = rpy_from_rotation(final[:3, :3])
        px, py, pz = self.goal.position_tolerance
        ar, ap = self.goal.angle_tolerance
        bounds = np.array(
            [
                [-px, px],
                [-py, py],
                [final[2, 3] - pz, final[2, 3] + pz],
                [rpy[0] - ar, rpy[0] + ar],
                [rpy[1] - ap, rpy[1] + ap],
                [-math.pi, math.pi],
            ]
        )
        return _core.TaskSpaceRegion(target_pose, np.eye(4), bounds, _core.TsrCoordinates.CARTESIAN)


# --------------------------------------------------------------------------------------------------
# Reading.


def parse_task(text: str, source: str = "<string>", base_dir: str | Path | None = None) -> TaskDefinition:
    """Parse task YAML text; ``source`` names it in error messages, ``base_dir`` resolves the
    demonstration's path.

    Raises
    ------
    TaskError
        (a ValueError) naming ``source`` and the place in the document.
    """
    folder = str(base_dir) if base_dir is not None else None
    return parse_document(text, source, TaskDefinition, base_dir=folder, source=source)


def load_task(path: str | os.PathLike) -> TaskDefinition:
    """Read a task file (cached by path and modification time).

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    TaskError
        (a ValueError) for anything else wrong, naming the file and the place in the document.
    """
    return _read_task(path)


_read_task = cached_reader("task", TaskError, lambda text, shown, folder: parse_task(text, shown, folder))


def shipped_tasks() -> list:
    """Names of the task files shipped in cmaplan/tasks."""
    return shipped_names("tasks")


def task_path(name: str) -> str:
    """Path of a shipped task file (``"pour"``, ``"scoop"``)."""
    return shipped_path("tasks", name, "task")


def is_shipped_name(reference: str) -> bool:
    """Whether a scene's task reference names a shipped task (no folder, no .yaml)."""
    return "/" not in reference and "\\" not in reference and not reference.endswith((".yaml", ".yml"))
