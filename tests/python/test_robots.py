"""Any arm does the tasks: the KUKA iiwa beside the Panda, and an arm that exists only as test data."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import cmaplan
import numpy as np
import pytest
from cmaplan import _core
from cmaplan.planning import build_problem, default_planner_settings, plan, validation_settings
from cmaplan.robot import with_robot
from cmaplan.scene import load_scene, scene_path
from cmaplan.simulation import simulate

#: A six-joint arm that exists only as test data (UR5 proportions, primitives, a parallel gripper),
#: with its description beside it.
ARM6 = Path(__file__).resolve().parents[1] / "data" / "arm6" / "arm6.urdf"


@pytest.fixture(scope="module")
def iiwa_pour():
    return build_problem(with_robot(load_scene(scene_path("pour_default")), "kuka_iiwa"))


@pytest.mark.parametrize("task", ["pour", "scoop"])
def test_the_iiwa_grasps_each_tool_at_its_start_pose_without_collision(task):
    setup = build_problem(with_robot(load_scene(scene_path(f"{task}_default")), "kuka_iiwa"))
    start = np.asarray(setup.problem.start)
    assert setup.problem.world.is_valid(start)
    body = setup.problem.robot.tool_pose(start) @ setup.tool_from_body
    np.testing.assert_allclose(body[:3, 3], setup.scene.tool.pose.matrix()[:3, 3], atol=1e-3)


def test_the_sampler_learns_which_tip_poses_an_arm_reaches(iiwa_pour):
    """Of eight region draws the sampler keeps the one in its best-recorded cell of tip poses: for the
    iiwa, whose elbow folds to 120 degrees only, far fewer draws then have no IK than when each draw
    is taken as it comes."""
    rates = {}
    for candidates in (1, 8):
        settings = default_planner_settings(iiwa_pour.task)
        settings.sampler.reach_candidates = candidates
        settings.max_iterations = 400
        no_ik = draws = 0
        for seed in range(4):
            stats = plan(iiwa_pour, "hybrid", seed=seed, time_limit=60, settings=settings).stats
            no_ik += stats["transition_no_ik"]
            draws += stats["transition_draws"]
        rates[candidates] = no_ik / draws
    assert rates[8] < 0.5 * rates[1], rates


def test_generated_and_benchmarked_scenes_take_another_robot(tmp_path):
    from cmaplan.benchmark import BenchmarkConfig, benchmark_runs
    from cmaplan.generate import generate_scenes
    from cmaplan.scene import parse_scene

    scenes = generate_scenes("easy", 2, 5, robot="kuka_iiwa")
    assert [s.robot.urdf for s in scenes] == ["kuka_iiwa", "kuka_iiwa"]
    runs = benchmark_runs(BenchmarkConfig(levels=("easy",), count=1, methods=("hybrid",), robot="kuka_iiwa"))
    assert parse_scene(runs[0].scene_yaml).robot.urdf == "kuka_iiwa"
    with pytest.raises(FileNotFoundError, match="no URDF file at"):
        BenchmarkConfig(robot=str(tmp_path / "arm.urdf")).check()


def test_a_urdf_path_robot_takes_its_chain_from_the_description_beside_it(tmp_path):
    from cmaplan.robot import with_robot
    from cmaplan.scene import SceneError

    urdf = tmp_path / "arm.urdf"
    urdf.write_text("<robot name='arm'/>")
    scene = load_scene(scene_path("pour_default"))
    with pytest.raises(SceneError, match=r"expected its chain.s base_link and tip_link"):
        with_robot(scene, urdf)
    (tmp_path / "arm.yaml").write_text("version: 1\nbase_link: base\ntip_link: flange\n")
    robot = with_robot(scene, urdf).robot
    assert (robot.urdf, robot.base_link, robot.tip_link) == (urdf.as_posix(), "base", "flange")


@pytest.mark.parametrize("robot", ["kuka_iiwa", ARM6], ids=["kuka_iiwa", "arm6"])
def test_a_pour_by_another_arm_plans_validates_and_fills_the_bowl(robot):
    """Nothing assumes a Panda or seven joints: the iiwa and a six-joint arm plan the shipped pour
    (under an iteration limit, so the same plan on any machine), the validator passes it, and pybullet
    pours the beads into the bowl."""
    setup = build_problem(with_robot(load_scene(scene_path("pour_default")), robot))
    settings = default_planner_settings(setup.task)
    settings.max_iterations = 3000
    result = plan(setup, "hybrid", seed=1, time_limit=None, settings=settings)
    assert result.status == _core.PlanStatus.SOLVED, result.message
    assert result.trajectory.dof == setup.problem.robot.dof
    report = _core.validate_trajectory(
        setup.problem.world, result.trajectory, validation_settings(setup, result)
    )
    assert report, report.problems[:3]
    simulated = simulate(setup, result.trajectory)
    assert simulated.beads.target >= setup.task.success.min_beads, simulated.beads
    assert not simulated.tool_dropped
    assert simulated.moved_obstacles == []


def test_acceleration_limits_come_from_the_description_beside_the_urdf(tmp_path):
    from cmaplan.problem import resolve_problem
    from cmaplan.robot import load_robot_description
    from cmaplan.scene import SceneError

    # The shipped Panda: its description's limits, in the library's model and in a scene that names
    # its chain as well.
    panda = load_robot_description(Path(cmaplan.urdf_path("panda")).with_suffix(".yaml"))
    assert panda.acceleration_limits == (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)
    builtin = _core.RobotModel.builtin("panda")
    np.testing.assert_array_equal(builtin.acceleration_limits, panda.acceleration_limits)
    scene = load_scene(scene_path("pour_default"))
    named = dataclasses.replace(
        scene, robot=dataclasses.replace(scene.robot, base_link="panda_link0", tip_link="panda_hand")
    )
    np.testing.assert_array_equal(resolve_problem(named).arm.acceleration_limits, panda.acceleration_limits)

    # A user's arm: the limits in its description, or an error naming the file when they do not fit.
    for name in ("arm6.urdf", "arm6.yaml"):
        (tmp_path / name).write_bytes((ARM6.parent / name).read_bytes())
    description = tmp_path / "arm6.yaml"
    description.write_text(description.read_text() + "acceleration_limits: [9, 8, 7, 6, 5, 4]\n")
    arm = resolve_problem(with_robot(scene, tmp_path / "arm6.urdf")).arm
    np.testing.assert_array_equal(arm.acceleration_limits, [9, 8, 7, 6, 5, 4])
    description.write_text(description.read_text().replace("[9, 8, 7, 6, 5, 4]", "[9, 8]"))
    with pytest.raises(SceneError, match=r"arm6\.yaml: acceleration_limits: expected 6 values, got 2"):
        resolve_problem(with_robot(scene, tmp_path / "arm6.urdf"))
    description.write_text(description.read_text().replace("[9, 8]", "[9, 8, 7, 6, 5, -4]"))
    with pytest.raises(SceneError, match=r"acceleration_limits\[5\]: expected a number > 0, got -4"):
        resolve_problem(with_robot(scene, tmp_path / "arm6.urdf"))
