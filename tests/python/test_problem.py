"""A scene resolved with its task and robot: read once, checked together, edited without rereading."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import cmaplan
import numpy as np
import pytest
from cmaplan.problem import arm_model, resolve_problem, scene_task


@pytest.fixture(scope="module")
def problem():
    return cmaplan.load_problem(cmaplan.scene_path("pour_default"))


def test_the_problem_holds_what_the_scene_names(problem):
    scene = problem.scene
    assert problem.task == cmaplan.load_task(cmaplan.task_path(scene.task)) == scene_task(scene)
    assert problem.robot.dof == problem.arm.dof == arm_model(scene).dof == 7
    np.testing.assert_allclose(problem.arm.base_pose, scene.robot.base_pose.matrix())
    # The robot's tool frame is the demonstration's tool frame: the tool's body sits at tool_from_body.
    q = problem.home()
    body = problem.robot.tool_pose(q) @ problem.tool_from_body
    hand = problem.arm.tool_pose(q)
    grasp_frame = problem.description.grasp_frame.matrix()  # the tool centre point on the tip link
    np.testing.assert_allclose(body, hand @ grasp_frame @ problem.task.tool.grasp.matrix(), atol=1e-9)


def test_a_scene_file_alone_reads_no_task(tmp_path):
    text = Path(cmaplan.scene_path("pour_default")).read_text().replace("task: pour", "task: nowhere.yaml")
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    assert cmaplan.load_scene(path).task == "nowhere.yaml"
    with pytest.raises(cmaplan.SceneError, match=r"scene\.yaml: task: task file not found: .*nowhere\.yaml"):
        cmaplan.load_problem(path)


def test_an_edited_scene_keeps_the_arm_and_checks_its_start(problem):
    moved = dataclasses.replace(problem.scene, obstacles=problem.scene.obstacles[:1])
    edited = problem.with_scene(moved)
    assert edited.scene == moved and edited.arm is problem.arm and edited.task is problem.task
    started = dataclasses.replace(moved, robot=dataclasses.replace(moved.robot, start=(0.0,) * 6))
    with pytest.raises(cmaplan.SceneError, match=r"robot\.start: expected 7 joint values for panda, got 6"):
        problem.with_scene(started)
    iiwa = dataclasses.replace(moved, robot=dataclasses.replace(moved.robot, urdf="kuka_iiwa"))
    assert problem.with_scene(iiwa).arm.name != problem.arm.name


def test_another_task_changes_the_held_tool(problem):
    scoop = cmaplan.load_task(cmaplan.task_path("scoop"))
    other = problem.with_task(scoop)
    assert other.task is scoop and other.scene is problem.scene
    np.testing.assert_allclose(other.robot.tool, resolve_problem(problem.scene, scoop).robot.tool)
    assert not np.allclose(other.robot.tool, problem.robot.tool)
