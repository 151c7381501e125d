"""Random benchmark scenes at three degrees of clutter (paper section V-A, Fig. 5), for any task.

Every scene keeps the robot, the table and the task of a base scene (by default the shipped
``<task>_default``, e.g. ``pour_default``) and draws anew:

1. the target (the bowl, the plate), on the table in front of the robot within the arm's comfortable
   reach;
2. the tool's start (the cup standing upright, the scoop held at its start height), 0.30-0.50 m from
   the target (the demonstrations start 22-40 cm away), its x axis pointing away from the robot's
   base, so that the hand grasps a cup radially;
3. household clutter: boxes (books, tissue boxes, cereal boxes) and cylinders (cans, jars, bottles)
   standing on the table, their number and size growing with the level, the first few of them in the
   corridor between the tool and the target. None overlaps the tool, another obstacle, the robot's
   base, a free ring around the target that leaves room for the action, or comes near the arm
   grasping the tool.

A draw is accepted only when the robot can grasp the tool: :func:`cmaplan.planning.build_problem`
finds an IK solution for the grasp and that start configuration is collision-free. Otherwise the
next random draw is tried. All draws come from ``numpy.random.default_rng(seed)``, so a seed always
gives the same scenes, and the first ``k`` scenes of a longer run are the ``k`` scenes of
a shorter one.

``write_scenes("hard", 25, 0, "scenes/hard")`` writes ``scenes/hard/hard_000.yaml`` ... ``hard_024.yaml``.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from .planning import build_problem
from .scene import GRASP_TOOL, Obstacle, Placement, Pose, Scene, load_scene, save_scene, scene_path
from .world import TOOL, tool_shapes

#: The clutter levels. Per level:
#:
#: - ``obstacles``: (fewest, most) obstacles, drawn uniformly;
#: - ``between``: how many of them are placed in the corridor between the tool's start and the target
#:   (at least one is; the others only when they fit, otherwise they go around it);
#: - ``items``: the household objects drawn from (see :data:`ITEMS`), uniformly;
#: - ``min_tall``: at least this many of them are tall items (bottles, cereal boxes: those reaching
#:   :data:`TALL_HEIGHT` at scale 1), which stand above the lowest transition height (0.15 m by
#:   default) and so block the tool's way at carrying height;
#: - ``scale``: (min, max) of a uniform size factor per object, applied to all its dimensions;
#: - ``target_gap``: free ring around the target [m], from its edge to the nearest obstacle.
LEVELS: dict[str, dict] = {
    "easy": {
        "obstacles": (2, 3),
        "between": 1,
        "items": ("can", "jar", "book", "tissue_box"),
        "min_tall": 0,
        "scale": (0.8, 1.0),
        "target_gap": 0.10,
    },
    "medium": {
        "obstacles": (4, 6),
        "between": 2,
        "items": ("can", "jar", "book", "book_stack", "tissue_box", "bottle"),
        "min_tall": 1,
        "scale": (0.9, 1.1),
        "target_gap": 0.08,
    },
    "hard": {
        "obstacles": (7, 10),
        "between": 3,
        "items": ("can", "jar", "book_stack", "tissue_box", "bottle", "cereal_box"),
        "min_tall": 3,
        "scale": (1.0, 1.2),
        "target_gap": 0.07,
    },
}

#: Household objects at scale 1: a cylinder has (radius, height) ranges, a box (depth, width,
#: height) ranges [m]; each dimension is drawn uniformly from its range, then scaled.
ITEMS: dict[str, tuple[str, tuple[tuple[float, float], ...]]] = {
    "can": ("cylinder", ((0.030, 0.034), (0.10, 0.125))),
    "jar": ("cylinder", ((0.035, 0.045), (0.09, 0.14))),
    "bottle": ("cylinder", ((0.030, 0.040), (0.20, 0.30))),
    "book": ("box", ((0.15, 0.24), (0.10, 0.17), (0.02, 0.05))),
    "book_stack": ("box", ((0.15, 0.24), (0.10, 0.17), (0.06, 0.14))),
    "tissue_box": ("box", ((0.11, 0.13), (0.11, 0.25), (0.08, 0.13))),
    "cereal_box": ("box", ((0.05, 0.08), (0.15, 0.20), (0.20, 0.30))),
}

#: An item whose height range at scale 1 reaches this is "tall" [m].
TALL_HEIGHT = 0.20

#: Where the target, the tool and the clutter go, in the robot's base frame (x forward, z up) [m, rad].
LAYOUT = {
    "target_reach": (0.35, 0.65),  # target centre's distance from the base
    "target_bearing": math.radians(60.0),  # |bearing| of the target from the robot's forward axis
    "tool_from_target": (0.30, 0.50),  # tool start's distance from the target centre
    "tool_reach": (0.30, 0.75),  # tool centre's distance from the base
    "tool_bearing": math.radians(80.0),  # |bearing| of the tool from the robot's forward axis
    "clutter_reach": (0.20, 0.90),  # obstacle centres' distance from the base
    "clutter_spread": 0.45,  # obstacle centres within this of the tool-target midpoint
    "corridor_half_width": 0.10,  # lateral offset of a corridor obstacle's centre from the tool-target line
    "corridor_yaw_jitter": 0.3,  # a corridor box's yaw from across the corridor
    "tool_gap": 0.04,  # from the tool's footprint to any obstacle (the fingers close around a cup)
    "arm_gap": 0.02,  # from the arm grasping the tool to any obstacle
    "obstacle_gap": 0.01,  # between two obstacles
    "base_clearance": 0.20,  # from the base axis to any obstacle
    "table_margin": 0.02,  # from the table's edge to anything on it
}

#: Draws tried before giving up: target and tool positions per grasp check, grasp checks (target and
#: tool layouts) per scene, clutter layouts per target and tool layout, positions per obstacle.
ATTEMPTS = {"positions": 1000, "grasps": 100, "clutters": 20, "places": 60}

__all__ = [
    "ATTEMPTS",
    "ITEMS",
    "LAYOUT",
    "LEVELS",
    "TALL_HEIGHT",
    "Footprint",
    "footprint_gap",
    "generate_scenes",
    "obstacle_footprint",
    "write_scenes",
]


def generate_scenes(
    level: str, count: int, seed: int, base: Scene | None = None, task: str = "pour"
) -> list[Scene]:
    """Draw ``count`` benchmark scenes of a clutter level.

    Parameters
    ----------
    level : str
        ``"easy"``, ``"medium"`` or ``"hard"`` (see :data:`LEVELS`).
    count : int
        Number of scenes, at least 1.
    seed : int
        Seed of every random choice (``numpy.random.default_rng(seed)``), at least 0.
    base : Scene, optional
        Robot, table and task to keep; the shipped ``<task>_default`` scene by default. Its table must
        be level.
    task : str
        The shipped task whose default scene is the base when ``base`` is None (``"pour"``, ``"scoop"``).

    Returns
    -------
    list of Scene
        Scenes whose ``robot.start`` is ``grasp_tool`` and whose ``seed`` is a per-scene seed drawn
        from ``seed``.

    Raises
    ------
    ValueError
        For an unknown level, a count below 1, a negative seed, an unusable base scene, or when no
        valid scene is found within :data:`ATTEMPTS` draws.
    """
    params = _level_parameters(level)
    _check_count(count)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"expected a seed that is an integer >= 0, got {seed!r}")
    base = base if base is not None else load_scene(scene_path(f"{task}_default"))
    frame = _Frame(base)
    demonstration = base.task_definition().load_demonstration()
    rng = np.random.default_rng(int(seed))
    return [_draw_scene(level, params, base, frame, rng, demonstration) for _ in range(count)]


def write_scenes(
    level: str, count: int, seed: int, out_dir: str | Path, base: Scene | None = None, task: str = "pour"
) -> list[Path]:
    """Generate scenes (see :func:`generate_scenes`) and write them as ``<level>_<index>.yaml``.

    Each file is written atomically; ``out_dir`` is created when missing.

    Returns
    -------
    list of Path
        The files written, in order.
    """
    scenes = generate_scenes(level, count, seed, base, task)
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for index, scene in enumerate(scenes):
        path = folder / f"{level}_{index:03d}.yaml"
        save_scene(scene, path)
        paths.append(path)
    return paths


def _level_parameters(level: str) -> dict:
    if not isinstance(level, str) or level not in LEVELS:
        raise ValueError(f"unknown clutter level {level!r}; expected one of: {', '.join(LEVELS)}")
    return LEVELS[level]


def _check_count(count: int) -> None:
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)):
        raise ValueError(f"expected a scene count that is an integer >= 1, got {count!r}")
    if count < 1:
        raise ValueError(f"expected a scene count >= 1, got {count}")


# --------------------------------------------------------------------------------------------------
# Footprints: everything stands upright on the table, so two objects are apart exactly when their
# footprints (discs and rotated rectangles in the table plane) are.


@dataclass(frozen=True, eq=False)
class Footprint:
    """A disc (``radius``) or a rectangle (``half`` extents, rotated by ``yaw``) in the table plane."""

    centre: np.ndarray  # (2,)
    radius: float | None = None
    half: tuple[float, float] | None = None
    yaw: float = 0.0

    def corners(self) -> np.ndarray:
        """(4, 2) corners of a rectangle."""
        hx, hy = self.half
        local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        return local @ _rotation2(self.yaw).T + self.centre

    def point_distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of (n, 2) points to the shape (0 inside a rectangle, negative inside a disc)."""
        offset = np.atleast_2d(points) - self.centre
        if self.radius is not None:
            return np.linalg.norm(offset, axis=1) - self.radius
        local = offset @ _rotation2(self.yaw)
        return np.linalg.norm(np.maximum(np.abs(local) - np.asarray(self.half), 0.0), axis=1)


def footprint_gap(a: Footprint, b: Footprint) -> float:
    """Distance between two footprints; <= 0 when they touch or overlap."""
    if a.radius is not None and b.radius is not None:
        return float(np.linalg.norm(a.centre - b.centre) - a.radius - b.radius)
    if a.radius is not None:
        a, b = b, a
    if b.radius is not None:
        return float(a.point_distance(b.centre)[0] - b.radius)
    if _rectangles_overlap(a, b):
        return 0.0
    # Two disjoint convex polygons are nearest at a corner of one of them.
    return float(min(b.point_distance(a.corners()).min(), a.point_distance(b.corners()).min()))


def _rectangles_overlap(a: Footprint, b: Footprint) -> bool:
    """Separating axis test over the four edge normals."""
    ca, cb = a.corners(), b.corners()
    for yaw in (a.yaw, b.yaw):
        for axis in _rotation2(yaw).T:
            pa, pb = ca @ axis, cb @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def _rotation2(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def obstacle_footprint(obstacle: Obstacle) -> Footprint:
    """The footprint of an upright obstacle (a box's yaw is read from its pose)."""
    m = obstacle.pose.matrix()
    centre = m[:2, 3].copy()
    if obstacle.type == "cylinder":
        return Footprint(centre, radius=obstacle.radius)
    return Footprint(
        centre, half=(obstacle.size[0] / 2, obstacle.size[1] / 2), yaw=math.atan2(m[1, 0], m[0, 0])
    )


# --------------------------------------------------------------------------------------------------
# The base scene's frames.


class _Frame:
    """The robot's base frame in the plane and the table top, from the base scene."""

    def __init__(self, base: Scene):
        table = base.table.pose.matrix()
        if table[2, 2] < math.cos(1e-6):
            raise ValueError("expected a level table (roll and pitch 0) in the base scene")
        robot = base.robot.base_pose.matrix()
        self.top = float(table[2, 3] + base.table.size[2] / 2)
        self.table = Footprint(
            table[:2, 3].copy(),
            half=(base.table.size[0] / 2, base.table.size[1] / 2),
            yaw=math.atan2(table[1, 0], table[0, 0]),
        )
        self.origin = robot[:2, 3].copy()
        self.yaw = math.atan2(robot[1, 0], robot[0, 0])

    def world(self, distance: float, bearing: float) -> np.ndarray:
        """A point at a distance and bearing from the robot's base."""
        angle = self.yaw + bearing
        return self.origin + distance * np.array([math.cos(angle), math.sin(angle)])

    def polar(self, point: np.ndarray) -> tuple[float, float]:
        """(distance, bearing) of a point from the robot's base."""
        offset = point - self.origin
        bearing = math.atan2(offset[1], offset[0]) - self.yaw
        return float(np.linalg.norm(offset)), math.remainder(bearing, 2 * math.pi)

    def on_table(self, shape: Footprint, margin: float) -> bool:
        """Whether the footprint lies on the table top, at least ``margin`` inside its edge."""
        points = shape.corners() if shape.radius is None else shape.centre[None, :]
        extra = 0.0 if shape.radius is None else shape.radius
        local = np.abs((points - self.table.centre) @ _rotation2(self.table.yaw))
        return bool(np.all(local <= np.asarray(self.table.half) - margin - extra))


# --------------------------------------------------------------------------------------------------
# Drawing a scene.


def _draw_scene(level, params, base, frame, rng, demonstration) -> Scene:
    scene_seed = int(rng.integers(0, 2**32))
    layouts, clutters = ATTEMPTS["grasps"], ATTEMPTS["clutters"]
    rejection = "no layout drawn"
    for _ in range(layouts):
        task = next(
            filter(None, (_draw_task_layout(base, frame, rng) for _ in range(ATTEMPTS["positions"]))), None
        )
        if task is None:
            raise ValueError(
                f"no target and tool position fits on the table within reach in {ATTEMPTS['positions']} "
                "draws; check the base scene's table, robot base pose and the task's tool and target sizes"
            )
        target_xy, tool_xy, tool_yaw = task
        empty = _compose(base, frame, target_xy, tool_xy, tool_yaw, (), scene_seed)
        try:
            setup = build_problem(empty, demonstration)
        except ValueError as error:
            rejection = str(error)
            continue
        if not setup.problem.world.is_valid(setup.problem.start):
            rejection = "the grasping configuration collides with the table or the target"
            continue
        arm = _ArmProbe(empty, setup)
        for _ in range(clutters):
            obstacles = _draw_clutter(params, base, frame, rng, target_xy, tool_xy, arm)
            if obstacles is None:
                rejection = f"the {level} clutter did not fit around the tool, the target and the arm"
                continue
            scene = dataclasses.replace(empty, obstacles=obstacles)
            if _grasp_valid(scene, demonstration):
                return scene
            rejection = "no collision-free grasp with the obstacles in place"
    raise ValueError(
        f"could not generate a valid {level} scene in {layouts} layouts of {clutters} clutter draws each "
        f"(last rejection: {rejection}); check the base scene's robot and table and the task's tool"
    )


class _ArmProbe:
    """The arm holding the tool at its grasping configuration, checked against clutter alone.

    The grasp does not depend on the obstacles (IK from the home posture with the scene's seed), so
    an obstacle is admitted only where it stays ``arm_gap`` away from that configuration: clutter is
    placed around the arm instead of whole layouts being rejected. Contacts among the robot's links
    and the tool are allowed, so the clearance measures the distance to the clutter only.
    """

    def __init__(self, empty: Scene, setup):
        self.world = _core.CollisionWorld(setup.robot)
        self.world.attach(TOOL, tool_shapes(empty, setup.tool_from_body))
        for a, b in itertools.combinations(self.world.body_names, 2):
            self.world.allow_collision(a, b)
        self.q = setup.problem.start
        self.names: list[str] = []

    def clear(self) -> None:
        for name in self.names:
            self.world.remove_obstacle(name)
        self.names = []

    def admits(self, obstacle: Obstacle) -> bool:
        """Add the obstacle when the arm clears it; leave the world as it was otherwise."""
        if obstacle.type == "box":
            self.world.add_box(obstacle.name, np.asarray(obstacle.size), obstacle.pose.matrix())
        else:
            self.world.add_cylinder(obstacle.name, obstacle.radius, obstacle.length, obstacle.pose.matrix())
        if self.world.clearance(self.q) >= LAYOUT["arm_gap"]:
            self.names.append(obstacle.name)
            return True
        self.world.remove_obstacle(obstacle.name)
        return False


def _grasp_valid(scene: Scene, demonstration: _core.Demonstration) -> bool:
    try:
        setup = build_problem(scene, demonstration)
    except ValueError:
        return False
    return bool(setup.problem.world.is_valid(setup.problem.start))


def _draw_task_layout(base: Scene, frame: _Frame, rng: np.random.Generator):
    """The target's centre, the tool's centre and the tool's yaw, or None when the draw misses the table."""
    task = base.task_definition()
    reach = LAYOUT["target_reach"]
    target = _round(frame.world(rng.uniform(*reach), rng.uniform(-1, 1) * LAYOUT["target_bearing"]))
    margin = LAYOUT["table_margin"]
    if not frame.on_table(Footprint(target, radius=task.target.footprint_radius()), margin):
        return None
    angle = rng.uniform(-math.pi, math.pi)
    tool = _round(
        target + rng.uniform(*LAYOUT["tool_from_target"]) * np.array([math.cos(angle), math.sin(angle)])
    )
    distance, bearing = frame.polar(tool)
    low, high = LAYOUT["tool_reach"]
    if not (low <= distance <= high and abs(bearing) <= LAYOUT["tool_bearing"]):
        return None
    if not frame.on_table(Footprint(tool, radius=task.tool.footprint_radius()), margin):
        return None
    # The tool's x axis points away from the base (a cup's grasp approaches along it: a radial side grasp).
    return target, tool, round(frame.yaw + bearing, 4)


def _draw_clutter(
    params, base, frame, rng, target_xy, tool_xy, arm: _ArmProbe
) -> tuple[Obstacle, ...] | None:
    """Obstacles of one level around a target, a tool and the arm holding it, or None when one of them
    finds no free place."""
    arm.clear()
    task = base.task_definition()
    keep_out = [
        *_tool_keep_out(task, tool_xy),
        Footprint(target_xy, radius=task.target.footprint_radius() + params["target_gap"]),
        Footprint(frame.origin, radius=LAYOUT["base_clearance"]),
    ]
    placed: list[Footprint] = []
    obstacles = []
    names: dict[str, int] = {}
    for index, item in enumerate(_draw_items(params, rng)):
        name = f"{item}_{names.get(item, 0) + 1}"
        # A short corridor may hold fewer than ``between`` obstacles: the others go around it, but
        # the first one must stand in it.
        if index == 0 < params["between"]:
            regions = (True,)
        else:
            regions = (True, False) if index < params["between"] else (False,)
        context = (frame, rng, target_xy, tool_xy, keep_out, placed, arm)
        obstacle = next(filter(None, (_place(name, item, params, c, *context) for c in regions)), None)
        if obstacle is None:
            return None
        placed.append(obstacle_footprint(obstacle))
        names[item] = names.get(item, 0) + 1
        obstacles.append(obstacle)
    return tuple(obstacles)


def _tool_keep_out(task, tool_xy) -> list[Footprint]:
    """The tool's start footprint, kept ``tool_gap`` clear of clutter when the tool stands on the table
    (the fingers close around it). A tool held above the table at the start has none: the arm probe
    keeps the clutter clear of the arm and the tool it holds."""
    if task.tool.start_height > 0:
        return []
    return [Footprint(tool_xy, radius=task.tool.footprint_radius() + LAYOUT["tool_gap"])]


def _place(name, item, params, in_corridor, frame, rng, target_xy, tool_xy, keep_out, placed, arm):
    """An obstacle at a free place of its region (the corridor or the clutter around), or None."""
    for _ in range(ATTEMPTS["places"]):
        shape, dims = _draw_shape(item, params, frame, rng, target_xy, tool_xy, in_corridor)
        if shape is None or not _free(shape, frame, keep_out, placed):
            continue
        obstacle = _obstacle(name, item, shape, dims, frame.top)
        if arm.admits(obstacle):
            return obstacle
    return None


def _draw_items(params: dict, rng: np.random.Generator) -> list[str]:
    """The level's item names: ``min_tall`` tall ones, the rest from all items, in random order."""
    count = int(rng.integers(params["obstacles"][0], params["obstacles"][1] + 1))
    items = list(params["items"])
    tall = [name for name in items if _is_tall(name)]
    chosen = [tall[int(rng.integers(len(tall)))] for _ in range(params["min_tall"])]
    chosen += [items[int(rng.integers(len(items)))] for _ in range(count - len(chosen))]
    return [chosen[i] for i in rng.permutation(len(chosen))]


def _is_tall(item: str) -> bool:
    return ITEMS[item][1][-1][1] >= TALL_HEIGHT


def _draw_shape(item, params, frame, rng, target_xy, tool_xy, in_corridor):
    """A footprint and the (rounded) dimensions of one item at a random place of its region."""
    kind, ranges = ITEMS[item]
    scale = rng.uniform(*params["scale"])
    dims = tuple(round(float(rng.uniform(*r)) * scale, 3) for r in ranges)
    yaw = float(rng.uniform(0.0, math.pi))
    if in_corridor:
        along = target_xy - tool_xy
        across = np.array([-along[1], along[0]]) / np.linalg.norm(along)
        offset = rng.uniform(-1, 1) * LAYOUT["corridor_half_width"]
        centre = tool_xy + rng.uniform(0.0, 1.0) * along + offset * across
        # A box stands across the corridor, its thinner side along it, like a wall in the way.
        thin = 0.0 if dims[0] <= dims[1] else math.pi / 2
        yaw = math.atan2(along[1], along[0]) + thin + rng.uniform(-1, 1) * LAYOUT["corridor_yaw_jitter"]
    else:
        radius = LAYOUT["clutter_spread"] * math.sqrt(rng.uniform())
        angle = rng.uniform(-math.pi, math.pi)
        centre = (target_xy + tool_xy) / 2 + radius * np.array([math.cos(angle), math.sin(angle)])
        low, high = LAYOUT["clutter_reach"]
        if not low <= frame.polar(centre)[0] <= high:
            return None, dims
    centre = _round(centre)
    yaw = round(yaw % math.pi, 3) if kind == "box" else 0.0
    if kind == "cylinder":
        return Footprint(centre, radius=dims[0]), dims
    return Footprint(centre, half=(dims[0] / 2, dims[1] / 2), yaw=yaw), dims


def _free(
    shape: Footprint, frame: _Frame, keep_out: Sequence[Footprint], placed: Sequence[Footprint]
) -> bool:
    if not frame.on_table(shape, LAYOUT["table_margin"]):
        return False
    if any(footprint_gap(shape, other) <= 0.0 for other in keep_out):
        return False
    return all(footprint_gap(shape, other) >= LAYOUT["obstacle_gap"] for other in placed)


def _obstacle(name: str, item: str, shape: Footprint, dims: tuple, top: float) -> Obstacle:
    x, y = (float(v) for v in shape.centre)
    height = dims[-1]
    pose = Pose(xyz=(x, y, round(top + height / 2, 6)), rpy=(0.0, 0.0, float(shape.yaw)))
    if ITEMS[item][0] == "cylinder":
        return Obstacle(name=name, type="cylinder", radius=dims[0], length=height, pose=pose)
    return Obstacle(name=name, type="box", size=dims, pose=pose)


def _compose(base, frame, target_xy, tool_xy, tool_yaw, obstacles, seed) -> Scene:
    top = frame.top
    height = top + base.task_definition().tool.start_height
    tool = Placement(
        pose=Pose(xyz=(float(tool_xy[0]), float(tool_xy[1]), height), rpy=(0.0, 0.0, float(tool_yaw)))
    )
    target = Placement(pose=Pose(xyz=(float(target_xy[0]), float(target_xy[1]), top), rpy=(0.0, 0.0, 0.0)))
    robot = dataclasses.replace(base.robot, start=GRASP_TOOL)
    return dataclasses.replace(
        base, robot=robot, tool=tool, target=target, obstacles=tuple(obstacles), seed=seed
    )


def _round(point: np.ndarray) -> np.ndarray:
    """Positions to 0.1 mm: short scene files, and every check sees the coordinates written."""
    return np.round(np.asarray(point, dtype=float), 4)
