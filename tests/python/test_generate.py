"""Benchmark scene generation: determinism, clutter growing with the level, free space, valid grasps,
and the scene families' structures.

Overlaps are checked against a plain reference: points along each footprint's outline and their
distance to the other shapes, computed from the scene's poses, independently of the generator's own
footprint geometry.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import cmaplan
import numpy as np
import pytest
from cmaplan.generate import (
    FAMILIES,
    LAYOUT,
    LEVELS,
    TALL_HEIGHT,
    generate_scenes,
    grasp_direction,
    write_scenes,
)
from cmaplan.planning import build_problem
from cmaplan.problem import scene_task
from cmaplan.scene import Obstacle, Pose, Scene, load_scene, scene_path
from cmaplan.world import TOOL, tool_shapes

SEED = 11
PER_LEVEL = 2


@pytest.fixture(scope="module")
def scenes() -> dict[str, list[Scene]]:
    return {level: generate_scenes(level, PER_LEVEL, SEED) for level in LEVELS}


def all_scenes(scenes):
    return [(level, scene) for level in LEVELS for scene in scenes[level]]


# --------------------------------------------------------------------------------------------------
# Reference geometry in the table plane.


def height(obstacle: Obstacle) -> float:
    return obstacle.length if obstacle.type == "cylinder" else obstacle.size[2]


def outline(obstacle: Obstacle, spacing: float = 0.002) -> np.ndarray:
    """(n, 2) points on the footprint's boundary (corners included) and its centre."""
    m = obstacle.pose.matrix()
    if obstacle.type == "cylinder":
        n = max(16, math.ceil(2 * math.pi * obstacle.radius / spacing))
        angles = np.linspace(0, 2 * math.pi, n, endpoint=False)
        local = obstacle.radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    else:
        hx, hy = obstacle.size[0] / 2, obstacle.size[1] / 2
        corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy], [hx, hy]])
        local = np.concatenate(
            [
                np.linspace(a, b, max(2, math.ceil(np.linalg.norm(b - a) / spacing)), endpoint=False)
                for a, b in zip(corners[:-1], corners[1:])
            ]
        )
    local = np.concatenate([local, [[0.0, 0.0]]])
    return local @ m[:2, :2].T + m[:2, 3]


def distance_to(points: np.ndarray, obstacle: Obstacle) -> np.ndarray:
    """Distance of (n, 2) points to an obstacle's footprint (0 inside)."""
    m = obstacle.pose.matrix()
    local = (points - m[:2, 3]) @ m[:2, :2]
    if obstacle.type == "cylinder":
        return np.maximum(np.linalg.norm(local, axis=1) - obstacle.radius, 0.0)
    half = np.array(obstacle.size[:2]) / 2
    return np.linalg.norm(np.maximum(np.abs(local) - half, 0.0), axis=1)


def table_top(scene: Scene) -> float:
    return scene.table.pose.xyz[2] + scene.table.size[2] / 2


# --------------------------------------------------------------------------------------------------


def test_same_seed_same_scenes(scenes):
    again = generate_scenes("easy", PER_LEVEL, SEED)
    assert [s.to_yaml() for s in again] == [s.to_yaml() for s in scenes["easy"]]
    other = generate_scenes("easy", PER_LEVEL, SEED + 1)
    assert [s.to_yaml() for s in other] != [s.to_yaml() for s in scenes["easy"]]


def test_a_shorter_run_is_a_prefix_of_a_longer_one(scenes):
    assert generate_scenes("medium", 1, SEED)[0].to_yaml() == scenes["medium"][0].to_yaml()


def test_scenes_get_distinct_derived_seeds(scenes):
    seeds = [scene.seed for scene in scenes["hard"]]
    assert len(set(seeds)) == len(seeds)
    assert SEED not in seeds


def test_obstacle_count_and_size_grow_with_the_level(scenes):
    counts = {level: [len(s.obstacles) for s in scenes[level]] for level in LEVELS}
    for level, found in counts.items():
        low, high = LEVELS[level]["obstacles"]
        assert all(low <= n <= high for n in found), (level, found)
    assert max(counts["easy"]) < min(counts["medium"])
    assert max(counts["medium"]) < min(counts["hard"])
    # Easy clutter stays below the lowest carrying height; hard clutter includes tall objects.
    lowest_carry = dict(
        (k, lo) for k, lo, _ in cmaplan.load_task(cmaplan.task_path("pour")).transition.bounds
    )["z"]
    for scene in scenes["easy"]:
        assert max(height(o) for o in scene.obstacles) < lowest_carry
    for scene in scenes["hard"]:
        tall = sum(height(o) >= TALL_HEIGHT for o in scene.obstacles)
        assert tall >= LEVELS["hard"]["min_tall"]


def test_bowl_and_cup_placed_within_reach(scenes):
    for level, scene in all_scenes(scenes):
        base = np.array(scene.robot.base_pose.xyz[:2])
        bowl, cup = np.array(scene.target.pose.xyz[:2]), np.array(scene.tool.pose.xyz[:2])
        assert LAYOUT["target_reach"][0] <= np.linalg.norm(bowl - base) <= LAYOUT["target_reach"][1], level
        assert LAYOUT["tool_from_target"][0] <= np.linalg.norm(cup - bowl) <= LAYOUT["tool_from_target"][1], (
            level
        )
        assert scene.tool.pose.matrix()[2, 2] == pytest.approx(1.0)  # upright
        assert scene.tool.pose.xyz[2] == pytest.approx(table_top(scene))
        assert scene.target.pose.xyz[2] == pytest.approx(table_top(scene))


def test_obstacles_rest_on_the_table_apart_from_everything(scenes):
    default = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    for level, scene in all_scenes(scenes):
        assert scene.task == default.task and scene.robot.urdf == default.robot.urdf
        top, table = table_top(scene), scene.table
        bowl, cup = np.array(scene.target.pose.xyz[:2]), np.array(scene.tool.pose.xyz[:2])
        for i, obstacle in enumerate(scene.obstacles):
            where = f"{level}: {obstacle.name}"
            m = obstacle.pose.matrix()
            assert m[2, 2] == pytest.approx(1.0), where
            assert m[2, 3] == pytest.approx(top + height(obstacle) / 2), where
            points = outline(obstacle)
            table_local = np.abs(points - np.array(table.pose.xyz[:2]))
            assert np.all(table_local <= np.array(table.size[:2]) / 2), where
            gap_bowl = np.linalg.norm(points - bowl, axis=1).min() - scene_task(scene).target.vessel.radius
            assert gap_bowl >= LEVELS[level]["target_gap"] - 1e-9, where
            gap_cup = np.linalg.norm(points - cup, axis=1).min() - scene_task(scene).tool.vessel.radius
            assert gap_cup >= LAYOUT["tool_gap"] - 1e-9, where
            for other in scene.obstacles[i + 1 :]:
                gap = min(distance_to(points, other).min(), distance_to(outline(other), obstacle).min())
                assert gap >= LAYOUT["obstacle_gap"] - 1e-9, f"{where} and {other.name}: gap {gap}"


def test_some_obstacles_stand_between_the_cup_and_the_bowl(scenes):
    for level, scene in all_scenes(scenes):
        bowl, cup = np.array(scene.target.pose.xyz[:2]), np.array(scene.tool.pose.xyz[:2])
        length = np.linalg.norm(bowl - cup)
        along = (bowl - cup) / length
        between = 0
        for obstacle in scene.obstacles:
            offset = np.array(obstacle.pose.xyz[:2]) - cup
            lateral = abs(offset[0] * along[1] - offset[1] * along[0])
            between += 0 <= offset @ along <= length and lateral <= LAYOUT["corridor_half_width"] + 1e-9
        assert 1 <= between, level


def test_every_scene_has_a_valid_grasp(scenes):
    for level, scene in all_scenes(scenes):
        assert scene.robot.start == "grasp_tool"
        setup = build_problem(scene)
        assert setup.problem.world.is_valid(setup.problem.start), level
        # The start configuration really holds the cup at its start pose (turned about its axis at most).
        held = setup.robot.tool_pose(setup.problem.start) @ setup.tool_from_body
        np.testing.assert_allclose(held, setup.scene.tool.pose.matrix(), atol=1e-4)
        np.testing.assert_allclose(held[:3, 3], scene.tool.pose.xyz, atol=1e-4)


def test_clutter_keeps_away_from_the_arm_holding_the_cup(scenes):
    for level, scene in all_scenes(scenes):
        setup = build_problem(scene)
        # Only the arm and the cup against the obstacles: no table, bowl or self-contact pairs.
        world = cmaplan.CollisionWorld(setup.robot)
        world.attach(TOOL, tool_shapes(setup.task, setup.tool_from_body))
        for a, b in itertools.combinations(world.body_names, 2):
            world.allow_collision(a, b)
        for obstacle in scene.obstacles:
            if obstacle.type == "box":
                world.add_box(obstacle.name, np.asarray(obstacle.size), obstacle.pose.matrix())
            else:
                world.add_cylinder(obstacle.name, obstacle.radius, obstacle.length, obstacle.pose.matrix())
        assert world.clearance(setup.problem.start) >= LAYOUT["arm_gap"] - 1e-9, level


def test_scenes_round_trip_through_files(scenes, tmp_path):
    for level, scene in all_scenes(scenes):
        path = tmp_path / f"{level}_{scene.seed}.yaml"
        cmaplan.save_scene(scene, path)
        loaded = cmaplan.load_scene(path)
        assert loaded == scene
        assert loaded.to_yaml() == scene.to_yaml()


def test_write_scenes_writes_the_generated_scenes(scenes, tmp_path):
    paths = write_scenes("easy", PER_LEVEL, SEED, tmp_path / "out")
    assert [p.name for p in paths] == ["easy_000.yaml", "easy_001.yaml"]
    assert [cmaplan.load_scene(p) for p in paths] == scenes["easy"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["easy_000.yaml", "easy_001.yaml"]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"level": "extreme"}, "unknown clutter level 'extreme'; expected one of: easy, medium, hard"),
        ({"count": 0}, "expected a scene count >= 1, got 0"),
        ({"count": -2}, "expected a scene count >= 1, got -2"),
        ({"count": 2.5}, "expected a scene count that is an integer >= 1, got 2.5"),
        ({"count": True}, "expected a scene count that is an integer >= 1, got True"),
        ({"seed": -1}, "expected a seed that is an integer >= 0, at most 2\\*\\*64 - 1, got -1"),
        ({"seed": 2**64}, f"expected a seed that is an integer >= 0, at most 2\\*\\*64 - 1, got {2**64}"),
        ({"count": 10_001}, "expected a scene count of at most 10000, got 10001"),
    ],
)
def test_bad_arguments_raise(kwargs, message):
    args = {"level": "easy", "count": 1, "seed": 0, **kwargs}
    with pytest.raises(ValueError, match=f"^{message}$".replace("(", r"\(").replace(")", r"\)")):
        generate_scenes(**args)


def test_bad_arguments_write_no_files(tmp_path):
    with pytest.raises(ValueError, match="unknown clutter level"):
        write_scenes("extreme", 1, 0, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_base_scene_must_have_a_level_table():
    default = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    tilted = dataclasses.replace(default.table.pose, rpy=(0.1, 0.0, 0.0))
    with pytest.raises(ValueError, match="expected a level table"):
        generate_scenes(
            "easy",
            1,
            0,
            base=dataclasses.replace(default, table=dataclasses.replace(default.table, pose=tilted)),
        )


def test_an_unreachable_cup_is_reported():
    default = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    # A table far in front of the robot: no target and tool position is on it and within reach.
    far = dataclasses.replace(default.table.pose, xyz=(3.0, 0.0, -0.025))
    with pytest.raises(ValueError, match="no target and tool position fits on the table within reach"):
        generate_scenes(
            "easy",
            1,
            0,
            base=dataclasses.replace(default, table=dataclasses.replace(default.table, pose=far)),
        )


# --------------------------------------------------------------------------------------------------
# Scene families.

#: The families with structures, the levels their pouring scenes are drawn at here.
FAMILY_LEVELS = {"wall": ("easy", "hard"), "ring": ("easy", "hard"), "canopy": ("easy", "hard")}


@pytest.fixture(scope="module")
def family_scenes() -> dict[tuple[str, str], list[Scene]]:
    return {
        (family, level): generate_scenes(level, PER_LEVEL, SEED, family=family)
        for family, levels in FAMILY_LEVELS.items()
        for level in levels
    }


#: beside_tool pouring scenes drawn here: (level, seed), one scene each (drawing them takes seconds: most
#: draws of objects around the cup leave no collision-free grasp).
BESIDE = (("hard", 1), ("medium", 0))


@pytest.fixture(scope="module")
def beside_scenes() -> list[tuple[str, Scene]]:
    """beside_tool pouring scenes (the planning setup turns the grasp about the cup's axis)."""
    return [(level, generate_scenes(level, 1, seed, family="beside_tool")[0]) for level, seed in BESIDE]


def grasp_setup(scene: Scene):
    setup = build_problem(scene)
    assert setup.problem.world.is_valid(setup.problem.start)
    return setup


def resting_height(scene: Scene, obstacle: Obstacle) -> float:
    """Where an obstacle's underside is: on the table, or (a shelf board) on its posts."""
    if obstacle.name == "shelf":
        return table_top(scene) + scene.obstacle("shelf_post_1").size[2]
    return table_top(scene)


def check_scene(scene: Scene, level: str, family: str) -> None:
    """What every generated scene satisfies: on the table, apart, the target's free ring, a valid grasp."""
    default = cmaplan.load_scene(cmaplan.scene_path(f"{scene.task}_default"))
    assert scene.robot.urdf == default.robot.urdf and scene.robot.start == "grasp_tool"
    task = scene_task(scene)
    layout = LAYOUT | FAMILIES[family]["layout"]
    bowl, cup = np.array(scene.target.pose.xyz[:2]), np.array(scene.tool.pose.xyz[:2])
    low, high = layout["tool_from_target"]
    assert low - 1e-9 <= np.linalg.norm(cup - bowl) <= high + 1e-9
    free = task.target.footprint_radius() + LEVELS[level]["target_gap"]
    table = scene.table
    for i, obstacle in enumerate(scene.obstacles):
        where = f"{family} {level}: {obstacle.name}"
        m = obstacle.pose.matrix()
        assert m[2, 2] == pytest.approx(1.0), where
        assert m[2, 3] == pytest.approx(resting_height(scene, obstacle) + height(obstacle) / 2), where
        points = outline(obstacle)
        assert np.all(np.abs(points - np.array(table.pose.xyz[:2])) <= np.array(table.size[:2]) / 2), where
        over_target = obstacle.name == "shelf" and distance_to(bowl[None, :], obstacle)[0] == 0.0
        if not over_target:
            assert np.linalg.norm(points - bowl, axis=1).min() >= free - 1e-9, where
        if task.tool.start_height == 0 and not obstacle.name.startswith("beside_"):
            gap_cup = np.linalg.norm(points - cup, axis=1).min() - task.tool.vessel.radius
            assert gap_cup >= LAYOUT["tool_gap"] - 1e-9, where
        for other in scene.obstacles[i + 1 :]:
            if {obstacle.name, other.name} & {"shelf"} and "shelf_post" in obstacle.name + other.name:
                continue  # the board rests on its posts
            gap = min(distance_to(points, other).min(), distance_to(outline(other), obstacle).min())
            assert gap >= LAYOUT["obstacle_gap"] - 1e-9, f"{where} and {other.name}: gap {gap}"
    setup = grasp_setup(scene)
    np.testing.assert_allclose(
        (setup.robot.tool_pose(setup.problem.start) @ setup.tool_from_body)[:3, 3],
        scene.tool.pose.matrix()[:3, 3],
        atol=1e-4,
    )


def test_family_scenes_are_valid(family_scenes, beside_scenes):
    for (family, level), found in family_scenes.items():
        for scene in found:
            check_scene(scene, level, family)
    for level, scene in beside_scenes:
        check_scene(scene, level, "beside_tool")


def test_families_are_deterministic_and_differ(family_scenes):
    again = generate_scenes("hard", PER_LEVEL, SEED, family="wall")
    assert [s.to_yaml() for s in again] == [s.to_yaml() for s in family_scenes[("wall", "hard")]]
    texts = {family: family_scenes[(family, "hard")][0].to_yaml() for family in FAMILY_LEVELS}
    assert len(set(texts.values())) == len(texts)
    assert generate_scenes("hard", 1, SEED + 1, family="ring")[0].to_yaml() != texts["ring"]


def test_the_scattered_family_is_the_default(scenes):
    explicit = generate_scenes("hard", PER_LEVEL, SEED, family="scattered")
    assert [s.to_yaml() for s in explicit] == [s.to_yaml() for s in scenes["hard"]]


def test_families_keep_fewer_scattered_items(family_scenes):
    structures = ("wall", "ring_bottle_", "shelf", "beside_", "tall_block")
    for (family, level), found in family_scenes.items():
        fraction = FAMILIES[family]["clutter"]
        low, high = (max(1, round(n * fraction)) for n in LEVELS[level]["obstacles"])
        for scene in found:
            scattered = [o for o in scene.obstacles if not o.name.startswith(structures)]
            assert low <= len(scattered) <= high, (family, level, [o.name for o in scene.obstacles])


def segment_points(scene: Scene, n: int = 400) -> np.ndarray:
    cup, bowl = np.array(scene.tool.pose.xyz[:2]), np.array(scene.target.pose.xyz[:2])
    return cup + np.linspace(0, 1, n)[:, None] * (bowl - cup)


def test_the_wall_stands_across_the_way_roughly_midway(family_scenes):
    spec = FAMILIES["wall"]["features"]["wall"]
    for level in FAMILY_LEVELS["wall"]:
        for scene in family_scenes[("wall", level)]:
            wall = scene.obstacle("wall")
            thickness, length, tall = wall.size
            assert spec["thickness"][0] - 1e-3 <= thickness <= spec["thickness"][1] + 1e-3
            assert spec["length"][0] - 1e-3 <= length <= spec["length"][1] + 1e-3
            assert spec["height"][0] - 1e-3 <= tall <= spec["height"][1] + 1e-3
            # The segment from the cup to the bowl passes through the wall's footprint.
            assert distance_to(segment_points(scene), wall).min() == 0.0
            cup, bowl = np.array(scene.tool.pose.xyz[:2]), np.array(scene.target.pose.xyz[:2])
            along = (np.array(wall.pose.xyz[:2]) - cup) @ (bowl - cup) / np.linalg.norm(bowl - cup) ** 2
            assert 0.2 <= along <= 0.8, along


def ring_gaps(scene: Scene) -> tuple[list[Obstacle], np.ndarray, np.ndarray]:
    """The ring's bottles by angle about the target, the surface gaps between neighbours (bottle i and
    i + 1, the last and the first) and the directions of those gaps."""
    bowl = np.array(scene.target.pose.xyz[:2])
    bottles = [o for o in scene.obstacles if o.name.startswith("ring_bottle_")]
    centres = np.array([o.pose.xyz[:2] for o in bottles]) - bowl
    order = np.argsort(np.arctan2(centres[:, 1], centres[:, 0]))
    bottles, centres = [bottles[i] for i in order], centres[order]
    radii = np.array([o.radius for o in bottles])
    following = np.roll(np.arange(len(bottles)), -1)
    gaps = np.linalg.norm(centres - centres[following], axis=1) - radii - radii[following]
    middle = centres + centres[following]
    return bottles, gaps, np.arctan2(middle[:, 1], middle[:, 0])


def test_the_ring_has_exactly_one_gap_wide_enough_for_the_cup(family_scenes):
    spec = FAMILIES["ring"]["features"]["ring"]
    promised = 2 * 0.035 + 2 * LAYOUT["tool_gap"]  # the cup's diameter and its clearance on either side
    offsets = []
    for level in FAMILY_LEVELS["ring"]:
        free = 0.08 + LEVELS[level]["target_gap"]  # the bowl's radius and the level's free ring
        for scene in family_scenes[("ring", level)]:
            bottles, gaps, directions = ring_gaps(scene)
            assert spec["count"][0] <= len(bottles) <= spec["count"][1]
            for bottle in bottles:
                assert spec["height"][0] - 1e-3 <= bottle.length <= spec["height"][1] + 1e-3
                assert spec["radius"][0] - 1e-3 <= bottle.radius <= spec["radius"][1] + 1e-3
            wide = np.flatnonzero(gaps >= promised)
            assert len(wide) == 1, gaps
            others = np.delete(gaps, wide)
            assert others.max() <= promised - spec["narrower"] + 1e-3
            assert others.min() >= LAYOUT["obstacle_gap"]
            # Every bottle stands outside the bowl's free ring; no scattered item stands inside the ring.
            bowl = np.array(scene.target.pose.xyz[:2])
            reach = max(np.linalg.norm(np.array(b.pose.xyz[:2]) - bowl) + b.radius for b in bottles)
            for obstacle in scene.obstacles:
                nearest = np.linalg.norm(outline(obstacle) - bowl, axis=1).min()
                assert nearest >= free - 1e-9
                if not obstacle.name.startswith("ring_bottle_"):
                    assert nearest >= reach
            tool = np.array(scene.tool.pose.xyz[:2]) - bowl
            turn = directions[wide[0]] - math.atan2(tool[1], tool[0])
            offsets.append(abs(math.remainder(turn, 2 * math.pi)))
    # The gap opens in any direction, not only toward the cup.
    assert max(offsets) > math.radians(45), offsets


def test_the_canopy_leaves_room_for_the_action_above_the_target(family_scenes):
    spec = FAMILIES["canopy"]["features"]["canopy"]
    variants = set()
    for level in FAMILY_LEVELS["canopy"]:
        free = 0.08 + LEVELS[level]["target_gap"]
        for scene in family_scenes[("canopy", level)]:
            board = scene.obstacle("shelf")
            posts = [scene.obstacle("shelf_post_1"), scene.obstacle("shelf_post_2")]
            underside = board.pose.xyz[2] - board.size[2] / 2 - table_top(scene)
            assert all(p.size[2] == pytest.approx(underside) for p in posts)
            for post in posts:  # each panel stands under the board
                assert distance_to(outline(post), board).max() < 2e-4  # centres kept to 0.1 mm
            bowl = np.array(scene.target.pose.xyz[:2])
            if distance_to(bowl[None, :], board)[0] == 0.0:
                variants.add("over")
                assert spec["over_height"][0] - 1e-3 <= underside <= spec["over_height"][1] + 1e-3
                assert underside >= 0.55 - 1e-3  # the cup pours ~0.33 m above the bowl, the hand above it
            else:
                variants.add("beside")
                assert spec["beside_height"][0] - 1e-3 <= underside <= spec["beside_height"][1] + 1e-3
                assert np.linalg.norm(outline(board) - bowl, axis=1).min() >= free - 1e-9
    assert variants == {"over", "beside"}


def test_objects_stand_close_beside_the_cup_one_where_the_literal_grasp_comes_from(beside_scenes):
    spec = FAMILIES["beside_tool"]["features"]["beside_tool"]
    low, high = spec["gap"]
    bearing = FAMILIES["beside_tool"]["features"]["block"]["bearing"]
    for _, scene in beside_scenes:
        cup = np.array(scene.tool.pose.xyz[:2])
        task = scene_task(scene)
        rotation = scene.tool.pose.matrix()[:3, :3]  # the cup stands upright: its yaw turns it
        side = grasp_direction(task, math.atan2(rotation[1, 0], rotation[0, 0]))  # where the hand comes from
        towards = np.array([math.cos(side), math.sin(side)])
        beside = [o for o in scene.obstacles if o.name.startswith("beside_")]
        assert spec["count"][0] <= len(beside) <= spec["count"][1]
        gaps = [np.linalg.norm(outline(o) - cup, axis=1).min() - task.tool.vessel.radius for o in beside]
        assert all(low - 1e-3 <= gap <= high + 1e-3 for gap in gaps), gaps
        assert min(gaps) <= 0.08
        assert any((np.array(o.pose.xyz[:2]) - cup) @ towards > 0 for o in beside)
        # The literal grasp is not kept clear of them: it may collide, the grasp chosen about the axis not.
        block = scene.obstacle("tall_block")
        assert block.size[2] >= 0.25
        bowl, base = np.array(scene.target.pose.xyz[:2]), np.array(scene.robot.base_pose.xyz[:2])
        offset = np.array(block.pose.xyz[:2]) - bowl
        robot_side = (base - bowl) / np.linalg.norm(base - bowl)
        assert offset @ robot_side / np.linalg.norm(offset) >= math.cos(bearing) - 1e-3


@pytest.mark.parametrize("family", ["wall", "ring", "canopy", "beside_tool"])
def test_scooping_scenes_of_every_family(family):
    (scene,) = generate_scenes("medium", 1, SEED, task="scoop", family=family)
    assert scene.task == "scoop"
    task = scene_task(scene)
    assert scene.tool.pose.xyz[2] == pytest.approx(table_top(scene) + task.tool.start_height)  # held up
    check_scene(scene, "medium", family)
    names = [o.name for o in scene.obstacles]
    expected = {"wall": "wall", "ring": "ring_bottle_1", "canopy": "shelf", "beside_tool": "tall_block"}
    assert expected[family] in names


def test_unknown_family_is_a_clear_error(tmp_path):
    message = "unknown scene family 'maze'; expected one of: scattered, wall, ring, canopy, beside_tool"
    with pytest.raises(ValueError, match=f"^{message}$"):
        generate_scenes("easy", 1, 0, family="maze")
    with pytest.raises(ValueError, match="unknown scene family"):
        write_scenes("easy", 1, 0, tmp_path / "out", family="maze")
    assert not (tmp_path / "out").exists()


def test_write_scenes_names_the_family(family_scenes, tmp_path):
    paths = write_scenes("easy", PER_LEVEL, SEED, tmp_path, family="ring")
    assert [p.name for p in paths] == ["easy_ring_000.yaml", "easy_ring_001.yaml"]
    assert [cmaplan.load_scene(p) for p in paths] == family_scenes[("ring", "easy")]


def test_a_target_where_the_arm_cannot_act_is_no_layout():
    """The generator keeps a layout only where the hybrid planner finds the action without clutter: a
    plate 0.36 m from the iiwa's base is beyond its elbow for the scoop's dip (every trace stops with
    joint 4 at its limit), while the Panda scoops there."""
    from cmaplan.generate import _action_within_reach
    from cmaplan.robot import with_robot

    scene = load_scene(scene_path("scoop_default"))
    scene = dataclasses.replace(
        scene,
        tool=dataclasses.replace(scene.tool, pose=Pose(xyz=(0.5503, 0.3703, 0.16), rpy=(0.0, 0.0, 0.5923))),
        target=dataclasses.replace(scene.target, pose=Pose(xyz=(0.3202, 0.1691, 0.0), rpy=(0.0, 0.0, 0.0))),
        obstacles=(),
    )
    assert _action_within_reach(build_problem(scene), scene.seed)
    assert not _action_within_reach(build_problem(with_robot(scene, "kuka_iiwa")), scene.seed)
