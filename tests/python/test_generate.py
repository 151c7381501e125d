"""Benchmark scene generation: determinism, clutter growing with the level, free space, valid grasps.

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
from cmaplan.generate import LAYOUT, LEVELS, TALL_HEIGHT, generate_scenes, write_scenes
from cmaplan.planning import build_problem
from cmaplan.scene import Obstacle, Scene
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
    lowest_carry = cmaplan.PouringTransitionSettings().min_height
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
            gap_bowl = (
                np.linalg.norm(points - bowl, axis=1).min() - scene.task_definition().target.vessel.radius
            )
            assert gap_bowl >= LEVELS[level]["target_gap"] - 1e-9, where
            gap_cup = np.linalg.norm(points - cup, axis=1).min() - scene.task_definition().tool.vessel.radius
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
        world.attach(TOOL, tool_shapes(scene, setup.tool_from_body))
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
        ({"seed": -1}, "expected a seed that is an integer >= 0, got -1"),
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
