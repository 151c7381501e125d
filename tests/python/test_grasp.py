"""Grasp selection for ``robot.start: grasp_tool``, and the robot descriptions it reads."""

from __future__ import annotations

import dataclasses
import math

import cmaplan
import numpy as np
import pytest
from cmaplan.grasp import GraspError, spins
from cmaplan.planning import build_problem
from cmaplan.problem import arm_model
from cmaplan.robot import load_robot_description, robot_description
from cmaplan.scene import Obstacle, Placement, Pose, SceneError


@pytest.fixture(scope="module")
def scene():
    return cmaplan.load_scene(cmaplan.scene_path("pour_default"))


def _box(name: str, xy, size=(0.04, 0.04, 0.30)) -> Obstacle:
    return Obstacle(
        name=name, type="box", size=size, pose=Pose(xyz=(xy[0], xy[1], size[2] / 2), rpy=(0, 0, 0))
    )


def _with(scene, *obstacles, tool_xy=None):
    tool = scene.tool
    if tool_xy is not None:
        tool = Placement(pose=Pose(xyz=(tool_xy[0], tool_xy[1], 0.0), rpy=(0.0, 0.0, 0.0)))
    return dataclasses.replace(scene, obstacles=tuple(obstacles), tool=tool)


def _holds_tool(setup) -> None:
    """The start configuration holds the tool where the planned scene places it."""
    hand = setup.robot.tool_pose(setup.problem.start)
    expected = setup.scene.tool.pose.matrix() @ np.linalg.inv(setup.tool_from_body)
    np.testing.assert_allclose(hand, expected, atol=1e-4)


def test_spins_cover_the_range_once_preferred_turn_first():
    full = spins(-math.pi, math.pi)
    assert full[0] == 0.0 and len(full) == 24 and len(set(np.round(full, 9))) == 24
    assert spins(0.0, 0.0) == [0.0]
    assert spins(-0.3, 0.3, steps=24) == [
        0.0,
        pytest.approx(2 * math.pi / 24),
        pytest.approx(-2 * math.pi / 24),
    ]


def test_the_scene_pose_is_kept_where_its_grasp_is_clear(scene):
    setup = build_problem(_with(scene))
    assert setup.grasp.spin == 0.0
    assert setup.grasp.clearance >= 0.01
    _holds_tool(setup)


def test_an_object_where_the_hand_would_be_turns_the_grasp(scene):
    clear = build_problem(_with(scene))
    hand = clear.robot.link_pose(clear.problem.start, "panda_hand")[:3, 3]
    cup = np.asarray(scene.tool.pose.xyz)
    # A tall box standing where the scene's literal grasp puts the hand, 9 cm from the cup's axis.
    side = (hand[:2] - cup[:2]) / np.linalg.norm(hand[:2] - cup[:2])
    blocker = _box("blocker", cup[:2] + 0.09 * side)
    blocked = _with(scene, blocker)
    setup = build_problem(blocked)
    assert setup.grasp.spin != 0.0
    assert setup.problem.world.is_valid(setup.problem.start)
    assert setup.grasp.clearance > 0.0
    _holds_tool(setup)
    # The planned scene turns the cup about its axis only: it stands where the scene put it.
    np.testing.assert_allclose(setup.scene.tool.pose.xyz, scene.tool.pose.xyz, atol=1e-9)
    np.testing.assert_allclose(setup.scene.tool.pose.matrix()[:3, 2], [0, 0, 1], atol=1e-9)
    # Deterministic under the scene's seed.
    again = build_problem(blocked)
    np.testing.assert_array_equal(again.problem.start, setup.problem.start)
    # Without the freedom to turn, the same scene has no grasp and says what is in the way.
    task = setup.task
    fixed = dataclasses.replace(task, tool=dataclasses.replace(task.tool, spin=(0.0, 0.0)))
    with pytest.raises(GraspError, match="blocker") as error:
        build_problem(blocked, task=fixed)
    assert error.value.reason == "collides"


def test_a_walled_in_cup_names_what_every_grasp_hits(scene):
    cup = np.asarray(scene.tool.pose.xyz)
    walls = [
        _box(f"wall{i}", cup[:2] + 0.075 * np.array([math.cos(a), math.sin(a)]), (0.05, 0.05, 0.30))
        for i, a in enumerate(np.linspace(0, 2 * math.pi, 8, endpoint=False))
    ]
    with pytest.raises(GraspError, match="every grasp of the cup") as error:
        build_problem(_with(scene, *walls))
    assert error.value.reason == "collides"
    assert set(error.value.objects) <= {w.name for w in walls} | {"table", "target"}
    assert any(name.startswith("wall") for name in error.value.objects)


def test_a_cup_beyond_the_arm_is_out_of_reach(scene):
    with pytest.raises(GraspError, match="out of reach") as error:
        build_problem(_with(scene, tool_xy=(1.0, -0.65)))
    assert error.value.reason == "unreachable"


def test_shipped_robots_have_descriptions(scene):
    panda = robot_description(scene)
    assert panda.tip_link == "panda_hand"
    assert "panda_leftfinger" in panda.hand_links
    home = panda.home_configuration(arm_model(scene))
    assert home.shape == (7,)
    iiwa_scene = dataclasses.replace(scene, robot=dataclasses.replace(scene.robot, urdf="kuka_iiwa"))
    iiwa = robot_description(iiwa_scene)
    assert iiwa.home_configuration(arm_model(iiwa_scene)).shape == (7,)


def test_robot_description_errors_name_the_file(tmp_path, scene):
    bad = tmp_path / "arm.yaml"
    bad.write_text("version: 1\nhome: [0, 0]\nfingers: [a]\n")
    with pytest.raises(SceneError, match=r"arm\.yaml.*unknown key 'fingers'"):
        load_robot_description(bad)
    short = tmp_path / "short.yaml"
    short.write_text("version: 1\nhome: [0.0, 0.1]\n")
    with pytest.raises(SceneError, match="expected 7 joint values"):
        load_robot_description(short).home_configuration(arm_model(scene))
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("version: 2\n")
    with pytest.raises(
        SceneError, match=r"version: unsupported robot description version 2 \(this reader reads version 1\)"
    ):
        load_robot_description(wrong)
