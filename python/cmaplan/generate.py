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

A scene *family* (see :data:`FAMILIES`) adds structures to the clutter: ``scattered`` (the default)
has none; ``wall`` stands a thin wall across the way from the tool to the target; ``ring`` surrounds
the target with bottles, leaving one gap for the tool; ``canopy`` puts a shelf board over or beside the
target; ``beside_tool`` stands objects close beside the tool and a tall block beside the target. The
level still sets the number and size of the scattered items in every family.

A draw is accepted only when the robot can grasp the tool: :func:`cmaplan.planning.build_problem`
finds an IK solution for the grasp and that start configuration is collision-free. Otherwise the
next random draw is tried. All draws come from ``numpy.random.default_rng(seed)``, so a seed always
gives the same scenes, and the first ``k`` scenes of a longer run are the ``k`` scenes of
a shorter one.

``write_scenes("hard", 25, 0, "scenes/hard")`` writes ``scenes/hard/hard_000.yaml`` ... ``hard_024.yaml``;
``write_scenes("hard", 25, 0, "scenes/hard", family="wall")`` writes ``hard_wall_000.yaml`` ...
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from .geometry import yaw_rotation
from .limits import MAX_SCENE_COUNT, MAX_SEED
from .planning import build_problem, default_planner_settings, plan
from .problem import Problem, resolve_problem
from .robot import with_robot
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

#: The family of a scene when none is named: the level's clutter alone.
DEFAULT_FAMILY = "scattered"

#: Scene families. Per family:
#:
#: - ``clutter``: the fraction of the level's scattered items (their number range is scaled and rounded,
#:   at least 1 item); the level still sets their kinds and sizes;
#: - ``corridor``: how many fewer of them than the level's ``between`` stand in the corridor (the
#:   family's structures take their place there); ``None``: none of them;
#: - ``layout``: entries of :data:`LAYOUT` that differ for the target and the tool (e.g. a tool farther
#:   from the target, outside a ring);
#: - ``features``: the structures placed before the scattered items, in order, each with its
#:   parameters (lengths in metres, angles in radians; (min, max) ranges are drawn uniformly):
#:
#:   - ``wall``: a thin box across the tool-to-target line; ``thickness``, ``height``, ``length``;
#:     ``position``: its centre's place in the free stretch of that line between the tool's and the
#:     target's keep-outs (0: at the tool's end, 1: at the target's); ``offset``: its centre's lateral
#:     offset from the line; ``yaw_jitter``: its turn from square across the line;
#:   - ``ring``: ``count`` bottles (``radius``, ``height``) on a circle around the target, their nearest
#:     point at least the level's ``target_gap`` from the target (plus up to ``spread``), with one gap in
#:     a random direction at least the tool's width plus ``tool_gap`` on either side wide (plus
#:     ``gap``); the other gaps are ``narrower`` than that, and at least ``obstacle_gap``. Scattered items
#:     keep out of the ring and of a ``passage`` this long outside the gap;
#:   - ``canopy``: a shelf board (``thickness``, ``depth``) resting on two panels (``post`` thick, as
#:     deep as the board) at its ends, in one of the ``variants``: ``over`` the target, its underside
#:     ``over_height`` above the table and its panels ``over_reach`` beyond the target's free ring (the
#:     target's centre at most ``depth / 2 - cover`` from the board's middle line), or ``beside`` it,
#:     ``beside_length`` long, its underside ``beside_height`` high and its near edge ``beside_gap``
#:     outside the free ring. Scattered items keep out from under the board;
#:   - ``beside_tool``: ``count`` household ``items`` (at scale 1) standing ``gap`` from the tool's side,
#:     the first of them on the side the grasp of the tool's start yaw comes from (its direction from the
#:     tool's axis within ``grasp_side`` of the hand's). The arm of that grasp is not kept clear of them:
#:     the grasp check (:func:`cmaplan.planning.build_problem`) decides;
#:   - ``block``: a tall box (``size`` ranges: depth, width, height) beside the target on the robot's
#:     side (within ``bearing`` of the direction to the robot's base), ``gap`` outside the free ring.
FAMILIES: dict[str, dict] = {
    "scattered": {"clutter": 1.0, "corridor": 0, "layout": {}, "features": {}},
    "wall": {
        "clutter": 0.6,
        "corridor": 1,
        "layout": {"tool_from_target": (0.35, 0.50)},
        "features": {
            "wall": {
                "thickness": (0.01, 0.02),
                "height": (0.20, 0.35),
                "length": (0.25, 0.45),
                "position": (0.35, 0.65),
                "offset": 0.03,
                "yaw_jitter": 0.25,
            }
        },
    },
    "ring": {
        "clutter": 0.5,
        "corridor": None,
        # The ring needs room around the target: farther from the base and the table's sides.
        "layout": {
            "target_reach": (0.50, 0.65),
            "target_bearing": math.radians(35.0),
            "tool_from_target": (0.40, 0.50),
        },
        "features": {
            "ring": {
                "count": (6, 10),
                "radius": (0.030, 0.040),
                "height": (0.20, 0.30),
                "spread": 0.04,
                "gap": (0.002, 0.04),
                "narrower": 0.02,
                "passage": 0.10,
            }
        },
    },
    "canopy": {
        "clutter": 0.7,
        "corridor": 0,
        "layout": {},
        "features": {
            "canopy": {
                "variants": ("over", "beside"),
                "thickness": (0.018, 0.03),
                "depth": (0.20, 0.30),
                "post": (0.02, 0.03),
                "over_height": (0.55, 0.65),
                "over_reach": (0.01, 0.10),
                "cover": 0.03,
                "beside_height": (0.30, 0.45),
                "beside_length": (0.35, 0.50),
                "beside_gap": (0.0, 0.05),
            }
        },
    },
    "beside_tool": {
        "clutter": 0.6,
        "corridor": 0,
        "layout": {"target_reach": (0.45, 0.65)},  # room for the block between the target and the base
        "features": {
            "beside_tool": {
                "count": (2, 3),
                "items": ("can", "jar", "bottle", "tissue_box", "cereal_box"),
                "gap": (0.03, 0.08),
                "grasp_side": math.radians(88.0),
            },
            "block": {
                "size": ((0.04, 0.06), (0.15, 0.22), (0.25, 0.35)),
                "bearing": 0.6,
                "gap": (0.005, 0.04),
            },
        },
    },
}

__all__ = [
    "ATTEMPTS",
    "DEFAULT_FAMILY",
    "FAMILIES",
    "ITEMS",
    "LAYOUT",
    "LEVELS",
    "TALL_HEIGHT",
    "Footprint",
    "footprint_gap",
    "generate_scenes",
    "grasp_direction",
    "obstacle_footprint",
    "scene_name",
    "tool_footprints",
    "tool_width",
    "write_scenes",
]


def generate_scenes(
    level: str,
    count: int,
    seed: int,
    base: Scene | None = None,
    task: str = "pour",
    family: str = DEFAULT_FAMILY,
    robot: str | None = None,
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
    family : str
        The scene family (see :data:`FAMILIES`): ``"scattered"`` (the level's clutter alone), ``"wall"``,
        ``"ring"``, ``"canopy"`` or ``"beside_tool"``.
    robot : str, optional
        Another robot for the base scene (see :func:`cmaplan.robot.with_robot`): a shipped robot's
        name or a URDF file's path.

    Returns
    -------
    list of Scene
        Scenes whose ``robot.start`` is ``grasp_tool`` and whose ``seed`` is a per-scene seed drawn
        from ``seed``.

    Raises
    ------
    ValueError
        For an unknown level or family, a count below 1, a negative seed, an unusable base scene, or
        when no valid scene is found within :data:`ATTEMPTS` draws.
    """
    params = _level_parameters(level)
    _family_parameters(family)
    _check_count(count)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed <= MAX_SEED:
        raise ValueError(f"expected a seed that is an integer >= 0, at most 2**64 - 1, got {seed!r}")
    base = base if base is not None else load_scene(scene_path(f"{task}_default"))
    base = resolve_problem(base if robot is None else with_robot(base, robot))
    frame = _Frame(base.scene)
    demonstration = base.task.load_demonstration()
    rng = np.random.default_rng(int(seed))
    return [_draw_scene(level, params, family, base, frame, rng, demonstration) for _ in range(count)]


def write_scenes(
    level: str,
    count: int,
    seed: int,
    out_dir: str | Path,
    base: Scene | None = None,
    task: str = "pour",
    family: str = DEFAULT_FAMILY,
    robot: str | None = None,
) -> list[Path]:
    """Generate scenes (see :func:`generate_scenes`) and write them as :func:`scene_name` ``.yaml``
    (``<level>_<index>.yaml``; ``<level>_<family>_<index>.yaml`` for a family other than scattered).

    Each file is written atomically; ``out_dir`` is created when missing.

    Returns
    -------
    list of Path
        The files written, in order.
    """
    scenes = generate_scenes(level, count, seed, base, task, family, robot)
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for index, scene in enumerate(scenes):
        path = folder / f"{scene_name(level, index, family)}.yaml"
        save_scene(scene, path)
        paths.append(path)
    return paths


def scene_name(level: str, index: int, family: str = DEFAULT_FAMILY) -> str:
    """The name of a generated scene (its file's, without ``.yaml``): ``hard_007``, ``hard_wall_007``."""
    if family == DEFAULT_FAMILY:
        return f"{level}_{index:03d}"
    return f"{level}_{family}_{index:03d}"


def _level_parameters(level: str) -> dict:
    if not isinstance(level, str) or level not in LEVELS:
        raise ValueError(f"unknown clutter level {level!r}; expected one of: {', '.join(LEVELS)}")
    return LEVELS[level]


def _family_parameters(family: str) -> dict:
    if not isinstance(family, str) or family not in FAMILIES:
        raise ValueError(f"unknown scene family {family!r}; expected one of: {', '.join(FAMILIES)}")
    spec = FAMILIES[family]
    unknown = [name for name in spec.get("features", {}) if name not in _FEATURES]
    if unknown:
        raise ValueError(
            f"scene family {family!r}: unknown feature {unknown[0]!r}; "
            f"expected one of: {', '.join(_FEATURES)}"
        )
    return spec


def _clutter_parameters(params: dict, spec: dict) -> dict:
    """The level's parameters for a family's scattered items: fewer of them, fewer in the corridor."""
    fraction, corridor = spec.get("clutter", 1.0), spec.get("corridor", 0)
    if fraction == 1.0 and corridor == 0:
        return params
    low, high = (max(1, round(n * fraction)) for n in params["obstacles"])
    between = 0 if corridor is None else max(0, params["between"] - corridor)
    return params | {"obstacles": (low, high), "between": between, "min_tall": min(params["min_tall"], low)}


def _check_count(count: int) -> None:
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)):
        raise ValueError(f"expected a scene count that is an integer >= 1, got {count!r}")
    if count < 1:
        raise ValueError(f"expected a scene count >= 1, got {count}")
    if count > MAX_SCENE_COUNT:
        raise ValueError(f"expected a scene count of at most {MAX_SCENE_COUNT}, got {count}")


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
        return local @ yaw_rotation(self.yaw)[:2, :2].T + self.centre

    def point_distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of (n, 2) points to the shape (0 inside a rectangle, negative inside a disc)."""
        offset = np.atleast_2d(points) - self.centre
        if self.radius is not None:
            return np.linalg.norm(offset, axis=1) - self.radius
        local = offset @ yaw_rotation(self.yaw)[:2, :2]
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
        for axis in yaw_rotation(yaw)[:2, :2].T:
            pa, pb = ca @ axis, cb @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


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
        local = np.abs((points - self.table.centre) @ yaw_rotation(self.table.yaw)[:2, :2])
        return bool(np.all(local <= np.asarray(self.table.half) - margin - extra))


# --------------------------------------------------------------------------------------------------
# Drawing a scene.


def _draw_scene(level, params, family, base: Problem, frame, rng, demonstration) -> Scene:
    spec = FAMILIES[family]
    layout = LAYOUT | spec.get("layout", {})
    clutter = _clutter_parameters(params, spec)
    scene_seed = int(rng.integers(0, 2**32))
    layouts, clutters = ATTEMPTS["grasps"], ATTEMPTS["clutters"]
    rejection = "no layout drawn"
    kind = level if family == DEFAULT_FAMILY else f"{level} {family}"
    for _ in range(layouts):
        task = next(
            filter(None, (_draw_task_layout(base, frame, rng, layout) for _ in range(ATTEMPTS["positions"]))),
            None,
        )
        if task is None:
            raise ValueError(
                f"no target and tool position fits on the table within reach in {ATTEMPTS['positions']} "
                "draws; check the base scene's table, robot base pose and the task's tool and target sizes"
            )
        target_xy, tool_xy, tool_yaw = task
        empty = _compose(base, frame, target_xy, tool_xy, tool_yaw, (), scene_seed)
        try:
            setup = build_problem(base.with_scene(empty), demonstration)
        except ValueError as error:
            rejection = str(error)
            continue
        if not setup.problem.world.is_valid(setup.problem.start):
            rejection = "the grasping configuration collides with the table or the target"
            continue
        if not _action_within_reach(setup, scene_seed):
            rejection = (
                f"the arm cannot perform the action at the target even without clutter (no plan in "
                f"{REACH_ITERATIONS} iterations)"
            )
            continue
        arm = _ArmProbe(empty, setup)
        site = _Site(
            frame,
            rng,
            base.task,
            params,
            target_xy,
            tool_xy,
            tool_yaw,
            arm,
            lambda obstacles, empty=empty: _grasp_setup(
                base.with_scene(dataclasses.replace(empty, obstacles=tuple(obstacles))), demonstration
            ),
            lambda chosen, empty=empty: _ArmProbe(empty, chosen),
        )
        for _ in range(clutters):
            obstacles, missing = _draw_obstacles(clutter, spec, site)
            if missing == "clutter":
                rejection = f"the {kind} clutter did not fit around the tool, the target and the arm"
                continue
            if obstacles is None:
                rejection = (
                    f"the {family} family's {missing} found no place on the table clear of the tool, the "
                    "target, the base and the arm (with a collision-free grasp) in "
                    f"{ATTEMPTS['places']} draws"
                )
                break  # a structure that found no place in its draws needs another layout
            scene = dataclasses.replace(empty, obstacles=obstacles)
            if _grasp_valid(base.with_scene(scene), demonstration):
                return scene
            rejection = "no collision-free grasp with the obstacles in place"
    raise ValueError(
        f"could not generate a valid {kind} scene in {layouts} layouts of {clutters} clutter draws each "
        f"(last rejection: {rejection}); check the base scene's robot and table and the task's tool"
    )


#: Iterations within which the hybrid planner must find the action on a layout without clutter.
REACH_ITERATIONS = 1000


def _action_within_reach(setup, seed: int) -> bool:
    """Whether the hybrid planner finds the action on the layout alone (the table, the tool and the
    target) within REACH_ITERATIONS: a target where the arm cannot perform the demonstrated action at
    all (a plate nearer the iiwa's base than its elbow can fold for the scoop's dip) makes a scene
    that measures the arm's reach, not planning in clutter. Iteration-bounded, so deterministic."""
    settings = default_planner_settings(setup.task)
    settings.max_iterations = REACH_ITERATIONS
    return plan(setup, "hybrid", seed=seed, time_limit=None, settings=settings).solved


class _ArmProbe:
    """The arm holding the tool at its grasping configuration, checked against clutter alone.

    The grasp does not depend on the obstacles (IK from the home posture with the scene's seed), so
    an obstacle is admitted only where it stays ``arm_gap`` away from that configuration: clutter is
    placed around the arm instead of whole layouts being rejected. Contacts among the robot's links
    and the tool are allowed, so the clearance measures the distance to the clutter only.
    """

    def __init__(self, empty: Scene, setup):
        self.world = _core.CollisionWorld(setup.robot)
        self.world.attach(TOOL, tool_shapes(setup.task, setup.tool_from_body))
        for a, b in itertools.combinations(self.world.body_names, 2):
            self.world.allow_collision(a, b)
        self.q = setup.problem.start
        self.names: list[str] = []

    def clear(self) -> None:
        for name in self.names:
            self.world.remove_obstacle(name)
        self.names = []

    def admits_all(self, obstacles: Sequence[Obstacle]) -> bool:
        """Add all the obstacles when the arm clears every one of them; none of them otherwise."""
        before = len(self.names)
        if all(self.admits(obstacle) for obstacle in obstacles):
            return True
        for name in self.names[before:]:
            self.world.remove_obstacle(name)
        del self.names[before:]
        return False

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


def _grasp_valid(problem: Problem, demonstration: _core.Demonstration) -> bool:
    return _grasp_setup(problem, demonstration) is not None


def _grasp_setup(problem: Problem, demonstration: _core.Demonstration):
    """The scene's planning setup when its start grasp is collision-free, else None."""
    try:
        setup = build_problem(problem, demonstration)
    except ValueError:
        return None
    return setup if setup.problem.world.is_valid(setup.problem.start) else None


def _draw_task_layout(base: Problem, frame: _Frame, rng: np.random.Generator, layout: dict = LAYOUT):
    """The target's centre, the tool's centre and the tool's yaw, or None when the draw misses the table."""
    task = base.task
    reach = layout["target_reach"]
    target = _round(frame.world(rng.uniform(*reach), rng.uniform(-1, 1) * layout["target_bearing"]))
    margin = layout["table_margin"]
    if not frame.on_table(Footprint(target, radius=task.target.footprint_radius()), margin):
        return None
    angle = rng.uniform(-math.pi, math.pi)
    tool = _round(
        target + rng.uniform(*layout["tool_from_target"]) * np.array([math.cos(angle), math.sin(angle)])
    )
    distance, bearing = frame.polar(tool)
    low, high = layout["tool_reach"]
    if not (low <= distance <= high and abs(bearing) <= layout["tool_bearing"]):
        return None
    if not frame.on_table(Footprint(tool, radius=task.tool.footprint_radius()), margin):
        return None
    # The tool's x axis points away from the base (a cup's grasp approaches along it: a radial side grasp).
    return target, tool, round(frame.yaw + bearing, 4)


@dataclass
class _Site:
    """What a scene's obstacles are placed around: the table, the target, the tool and the arm holding it."""

    frame: _Frame
    rng: np.random.Generator
    task: object  # the TaskDefinition
    level: dict  # the level's parameters (LEVELS)
    target_xy: np.ndarray
    tool_xy: np.ndarray
    tool_yaw: float
    arm: _ArmProbe
    #: The planning setup when the robot grasps the tool collision-free among these obstacles alone (the
    #: acceptance check), else None.
    grasp: Callable[[Sequence[Obstacle]], object]
    #: The arm probe of a setup's grasp.
    probe: Callable[[object], _ArmProbe]


def _draw_obstacles(params: dict, spec: dict, site: _Site) -> tuple[tuple[Obstacle, ...] | None, str]:
    """A family's structures, then its scattered items (``params``: the level's, scaled for the family);
    (None, what did not fit) when something finds no free place."""
    site.arm.clear()
    site = dataclasses.replace(site)  # a structure may replace the arm probe for what follows it
    task, frame = site.task, site.frame
    tool = _tool_keep_out(task, site.tool_xy)
    others = [
        Footprint(site.target_xy, radius=task.target.footprint_radius() + site.level["target_gap"]),
        Footprint(frame.origin, radius=LAYOUT["base_clearance"]),
    ]
    placed: list[Footprint] = []
    obstacles: list[Obstacle] = []
    for name, feature in spec.get("features", {}).items():
        drawn = _FEATURES[name](feature, site, tool, others, placed)
        if drawn is None:
            return None, name
        parts, keep_out = drawn
        obstacles += parts
        placed += [obstacle_footprint(o) for o in parts]
        others += keep_out
    clutter = _draw_clutter(
        params, frame, site.rng, site.target_xy, site.tool_xy, site.arm, tool + others, placed
    )
    if clutter is None:
        return None, "clutter"
    return tuple(obstacles) + clutter, ""


def _draw_clutter(
    params, frame, rng, target_xy, tool_xy, arm: _ArmProbe, keep_out: list[Footprint], placed: list[Footprint]
) -> tuple[Obstacle, ...] | None:
    """Scattered obstacles of one level around a target, a tool, the arm holding it and what is ``placed``
    already, or None when one of them finds no free place."""
    placed = list(placed)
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


# --------------------------------------------------------------------------------------------------
# The tool's outline, for structures placed relative to it.


def tool_footprints(task, tool_xy: np.ndarray, tool_yaw: float) -> list[Footprint]:
    """The tool's outline in the table plane at its start: a vessel's disc, or per shape the rectangle
    covering it in the tool's frame (turned by the tool's yaw)."""
    centre = np.asarray(tool_xy, dtype=float)
    if task.tool.vessel is not None:
        return [Footprint(centre, radius=task.tool.vessel.radius)]
    rotation = yaw_rotation(tool_yaw)[:2, :2]
    outline = []
    for shape in task.tool.shapes:
        corners = shape.corners()[:, :2]
        low, high = corners.min(axis=0), corners.max(axis=0)
        middle = centre + rotation @ ((low + high) / 2)
        outline.append(Footprint(middle, half=tuple((high - low) / 2), yaw=tool_yaw))
    return outline


def tool_width(task) -> float:
    """The tool's narrower extent in the table plane (a vessel's diameter) [m]."""
    if task.tool.vessel is not None:
        return 2 * task.tool.vessel.radius
    corners = np.concatenate([shape.corners()[:, :2] for shape in task.tool.shapes])
    return float((corners.max(axis=0) - corners.min(axis=0)).min())


def grasp_direction(task, tool_yaw: float) -> float | None:
    """The direction in the table plane from the tool's axis to the hand holding it at the tool's start
    yaw [rad], the side the grasp comes from; None for a hand straight above the axis."""
    # The grasp frame in the tool's body frame, and a hand's depth behind it along the approach axis.
    grasp_frame = np.linalg.inv(task.tool.grasp.matrix())
    hand = grasp_frame[:3, 3] - 0.1 * grasp_frame[:3, 2]
    if math.hypot(hand[0], hand[1]) < 1e-6:
        return None
    return tool_yaw + math.atan2(hand[1], hand[0])


# --------------------------------------------------------------------------------------------------
# The families' structures. Each takes its parameters (FAMILIES), the site, the tool's keep-out, the
# other keep-outs and the footprints placed so far, and returns (its obstacles, keep-outs they add for
# what follows), or None when it finds no free place in ATTEMPTS["places"] draws.


def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def _box(name: str, centre: np.ndarray, size: Sequence[float], yaw: float, bottom: float) -> Obstacle:
    """An upright box whose underside is at height ``bottom``."""
    x, y = (float(v) for v in _round(centre))
    size = tuple(round(float(v), 3) for v in size)
    pose = Pose(xyz=(x, y, round(bottom + size[2] / 2, 6)), rpy=(0.0, 0.0, round(float(yaw) % math.pi, 3)))
    return Obstacle(name=name, type="box", size=size, pose=pose)


def _cylinder(name: str, centre: np.ndarray, radius: float, length: float, top: float) -> Obstacle:
    x, y = (float(v) for v in _round(centre))
    pose = Pose(xyz=(x, y, round(top + length / 2, 6)), rpy=(0.0, 0.0, 0.0))
    return Obstacle(name=name, type="cylinder", radius=radius, length=length, pose=pose)


def _stands_free(obstacles, site: _Site, keep_out, placed) -> bool:
    """Whether obstacles standing on the table are on it, outside the keep-outs and apart from what is
    placed and from each other."""
    placed = list(placed)
    for obstacle in obstacles:
        shape = obstacle_footprint(obstacle)
        if not _free(shape, site.frame, keep_out, placed):
            return False
        placed.append(shape)
    return True


def _draw_wall(spec: dict, site: _Site, tool, others, placed):
    rng, task = site.rng, site.task
    along = site.target_xy - site.tool_xy
    length = float(np.linalg.norm(along))
    direction, across = along / length, np.array([-along[1], along[0]]) / length
    # The free stretch of the line: from the tool's keep-out (a held tool: its axis) to the target's.
    start = tool[0].radius if tool else 0.0
    end = length - task.target.footprint_radius() - site.level["target_gap"]
    for _ in range(ATTEMPTS["places"]):
        thickness, height, width = (float(rng.uniform(*spec[k])) for k in ("thickness", "height", "length"))
        low, high = start + thickness / 2, end - thickness / 2
        if high <= low:
            return None
        centre = (
            site.tool_xy
            + (low + rng.uniform(*spec["position"]) * (high - low)) * direction
            + rng.uniform(-1, 1) * spec["offset"] * across
        )
        yaw = math.atan2(direction[1], direction[0]) + rng.uniform(-1, 1) * spec["yaw_jitter"]
        wall = _box("wall", centre, (thickness, width, height), yaw, site.frame.top)
        if _stands_free([wall], site, tool + others, placed) and site.arm.admits_all([wall]):
            return [wall], []
    return None


def _ring_angle(chords: np.ndarray, radius: float) -> float:
    """The angle the centre-to-centre chords of neighbouring bottles span on a circle."""
    return float(np.sum(2 * np.arcsin(np.minimum(chords / (2 * radius), 1.0))))


def _ring_chords(pairs: np.ndarray, narrow: float, wide: float) -> np.ndarray:
    """Centre-to-centre chords of neighbouring bottles (``pairs``: the sums of their radii): the narrow
    gap between bottle i and i + 1, the wide one between the last and the first."""
    return pairs + np.append(np.full(len(pairs) - 1, narrow), wide)


def _ring_radius(pairs: np.ndarray, narrow: float, wide: float) -> float:
    """The circle on which the bottles close the ring with these gaps (the chords span 2 pi); it grows
    with the narrow gap."""
    chords = _ring_chords(pairs, narrow, wide)
    low, high = float(chords.max()) / 2, 10.0
    for _ in range(60):
        middle = (low + high) / 2
        low, high = (middle, high) if _ring_angle(chords, middle) > 2 * math.pi else (low, middle)
    return high


def _draw_ring(spec: dict, site: _Site, tool, others, placed):
    rng, task, gap = site.rng, site.task, LAYOUT["obstacle_gap"]
    free = task.target.footprint_radius() + site.level["target_gap"]
    promised = tool_width(task) + 2 * LAYOUT["tool_gap"]
    for _ in range(ATTEMPTS["places"]):
        count = int(rng.integers(spec["count"][0], spec["count"][1] + 1))
        radii = np.round(rng.uniform(*spec["radius"], count), 3)
        heights = np.round(rng.uniform(*spec["height"], count), 3)
        wide = promised + float(rng.uniform(*spec["gap"]))
        pairs = radii + np.roll(radii, -1)
        least = free + float(radii.max()) + gap
        # 2 mm over obstacle_gap: the narrow gaps stay apart after the centres are rounded.
        low = max(least, _ring_radius(pairs, gap + 0.002, wide))
        high = min(least + spec["spread"], _ring_radius(pairs, promised - spec["narrower"], wide))
        if high < low:
            continue  # this many bottles do not close a ring of the wanted gaps around this target
        radius = float(rng.uniform(low, high))
        narrow_low, narrow_high = 0.0, promised  # the narrow gap that closes the ring on this circle
        for _ in range(50):
            middle = (narrow_low + narrow_high) / 2
            if _ring_angle(_ring_chords(pairs, middle, wide), radius) < 2 * math.pi:
                narrow_low = middle
            else:
                narrow_high = middle
        chords = _ring_chords(pairs, narrow_low, wide)
        direction = float(rng.uniform(-math.pi, math.pi))
        angle = direction + math.asin(min(chords[-1] / (2 * radius), 1.0))  # the wide gap centred on it
        bottles = []
        for k in range(count):
            centre = site.target_xy + radius * _unit(angle)
            name = f"ring_bottle_{k + 1}"
            bottles.append(_cylinder(name, centre, float(radii[k]), float(heights[k]), site.frame.top))
            angle += 2 * math.asin(min(chords[k] / (2 * radius), 1.0))
        if not (_stands_free(bottles, site, tool + others, placed) and site.arm.admits_all(bottles)):
            continue
        # Scattered items keep out of the ring and of the way through its gap.
        outer = radius + float(radii.max()) + gap
        far = outer + spec["passage"]
        passage = Footprint(
            site.target_xy + (radius + far) / 2 * _unit(direction),
            half=((far - radius) / 2, wide / 2),
            yaw=direction,
        )
        return bottles, [Footprint(site.target_xy, radius=outer), passage]
    return None


def _draw_canopy(spec: dict, site: _Site, tool, others, placed):
    rng, task, top = site.rng, site.task, site.frame.top
    free = task.target.footprint_radius() + site.level["target_gap"]
    variant = spec["variants"][int(rng.integers(len(spec["variants"])))]
    base = [Footprint(site.frame.origin, radius=LAYOUT["base_clearance"])]
    for _ in range(ATTEMPTS["places"]):
        # Sizes in millimetres before the panels are placed under the board's ends.
        sizes = (rng.uniform(*spec[key]) for key in ("thickness", "depth", "post"))
        thickness, depth, post = (round(float(size), 3) for size in sizes)
        if variant == "over":
            underside = float(rng.uniform(*spec["over_height"]))
            half = free + post + float(rng.uniform(*spec["over_reach"]))
            yaw = float(rng.uniform(0.0, math.pi))
            shift = rng.uniform(-1, 1) * max(0.0, depth / 2 - spec["cover"])
            centre = site.target_xy + shift * _unit(yaw + math.pi / 2)
        else:
            underside = float(rng.uniform(*spec["beside_height"]))
            half = float(rng.uniform(*spec["beside_length"])) / 2
            side = float(rng.uniform(-math.pi, math.pi))
            yaw = side + math.pi / 2  # the board's length along the target's edge
            centre = site.target_xy + (free + depth / 2 + rng.uniform(*spec["beside_gap"])) * _unit(side)
        # Rounded as the file keeps them, so that the panels stand exactly under the board's ends.
        underside, half, yaw = round(underside, 3), round(2 * half, 3) / 2, round(yaw % math.pi, 3)
        board = _box("shelf", centre, (2 * half, depth, thickness), yaw, top + underside)
        posts = [
            _box(f"shelf_post_{k + 1}", centre + end * _unit(yaw), (post, depth, underside), yaw, top)
            for k, end in enumerate((post / 2 - half, half - post / 2))
        ]
        if not _stands_free(posts, site, tool + others, placed):
            continue
        # The board is raised: on the table's extent, clear of the robot's base and of what is placed;
        # over the target and its free ring (variant over) by design.
        shape = obstacle_footprint(board)
        if not _free(shape, site.frame, base, placed):
            continue
        if variant == "beside" and any(footprint_gap(shape, o) <= 0.0 for o in others):
            continue
        if site.arm.admits_all([*posts, board]):
            return [board, *posts], [shape]
    return None


def _beside(shape_at, outline, direction: float, gap: float) -> Footprint:
    """The footprint ``shape_at(centre)`` moved out from the tool along ``direction`` until it stands
    ``gap`` from the tool's outline."""
    origin = np.mean([part.centre for part in outline], axis=0) if len(outline) > 1 else outline[0].centre
    ray = _unit(direction)
    low, high = 0.0, 1.0
    for _ in range(30):
        middle = (low + high) / 2
        shape = shape_at(origin + middle * ray)
        low, high = (middle, high) if min(footprint_gap(shape, o) for o in outline) < gap else (low, middle)
    return shape_at(origin + high * ray)


def _draw_beside_tool(spec: dict, site: _Site, tool, others, placed):
    rng, task = site.rng, site.task
    outline = tool_footprints(task, site.tool_xy, site.tool_yaw)
    grasp = grasp_direction(task, site.tool_yaw)
    for _ in range(ATTEMPTS["places"]):
        count = int(rng.integers(spec["count"][0], spec["count"][1] + 1))
        objects: list[Obstacle] = []
        for k in range(count):
            item = spec["items"][int(rng.integers(len(spec["items"])))]
            kind, ranges = ITEMS[item]
            dims = tuple(round(float(rng.uniform(*r)), 3) for r in ranges)
            if k == 0 and grasp is not None:  # on the side the grasp comes from
                direction = grasp + rng.uniform(-1, 1) * spec["grasp_side"]
            else:
                direction = float(rng.uniform(-math.pi, math.pi))
            gap = float(rng.uniform(*spec["gap"]))

            def shape_at(centre, dims=dims, kind=kind, direction=direction):
                centre = _round(centre)
                if kind == "cylinder":
                    return Footprint(centre, radius=dims[0])
                return Footprint(centre, half=(dims[0] / 2, dims[1] / 2), yaw=round(direction % math.pi, 3))

            shape = _beside(shape_at, outline, direction, gap)
            low, high = spec["gap"]
            if not low <= min(footprint_gap(shape, o) for o in outline) <= high:
                break
            objects.append(_obstacle(f"beside_{item}_{k + 1}", item, shape, dims, site.frame.top))
            # Clear of the table's edge, the target's ring, the base and each other; near the tool by
            # design, and not kept clear of the arm of the start's grasp: the grasp check decides, here
            # already, so that the rest is drawn only around objects the robot can grasp the tool among.
            chosen = site.grasp(objects) if _stands_free(objects, site, others, placed) else None
            if chosen is None:
                break
        else:
            # What follows keeps clear of the arm of the grasp the check found among these objects (a
            # grasp at another rotation about the tool's axis, when the planning setup chooses one).
            site.arm = site.probe(chosen)
            return objects, []
    return None


def _draw_block(spec: dict, site: _Site, tool, others, placed):
    rng, task = site.rng, site.task
    free = task.target.footprint_radius() + site.level["target_gap"]
    offset = site.frame.origin - site.target_xy
    robot_side = math.atan2(offset[1], offset[0])
    for _ in range(ATTEMPTS["places"]):
        depth, width, height = (float(rng.uniform(*r)) for r in spec["size"])
        side = robot_side + rng.uniform(-1, 1) * spec["bearing"]
        centre = site.target_xy + (free + depth / 2 + rng.uniform(*spec["gap"])) * _unit(side)
        block = _box("tall_block", centre, (depth, width, height), side, site.frame.top)
        if _stands_free([block], site, tool + others, placed) and site.arm.admits_all([block]):
            return [block], []
    return None


#: The structures a family may name in its ``features``.
_FEATURES = {
    "wall": _draw_wall,
    "ring": _draw_ring,
    "canopy": _draw_canopy,
    "beside_tool": _draw_beside_tool,
    "block": _draw_block,
}


def _compose(base: Problem, frame, target_xy, tool_xy, tool_yaw, obstacles, seed) -> Scene:
    top = frame.top
    height = top + base.task.tool.start_height
    tool = Placement(
        pose=Pose(xyz=(float(tool_xy[0]), float(tool_xy[1]), height), rpy=(0.0, 0.0, float(tool_yaw)))
    )
    target = Placement(pose=Pose(xyz=(float(target_xy[0]), float(target_xy[1]), top), rpy=(0.0, 0.0, 0.0)))
    robot = dataclasses.replace(base.scene.robot, start=GRASP_TOOL)
    return dataclasses.replace(
        base.scene, robot=robot, tool=tool, target=target, obstacles=tuple(obstacles), seed=seed
    )


def _round(point: np.ndarray) -> np.ndarray:
    """Positions to 0.1 mm: short scene files, and every check sees the coordinates written."""
    return np.round(np.asarray(point, dtype=float), 4)
