"""Scooping: the demonstration reproduces, an easy scene scoops beans, a scoop that misses holds none."""

from __future__ import annotations

import dataclasses

import cmaplan
import numpy as np
import pytest
from cmaplan import _core
from cmaplan.planning import build_problem, default_planner_settings, plan
from cmaplan.simulation import ActionSimulation, SimulationSettings, simulate
from cmaplan.task import load_task, task_path


@pytest.fixture(scope="module")
def task():
    return load_task(task_path("scoop"))


@pytest.fixture(scope="module")
def easy():
    """An easy generated scooping scene and its hybrid plan (iteration-bounded: the same on any machine)."""
    setup = build_problem(cmaplan.generate_scenes("easy", 1, 0, task="scoop")[0])
    settings = default_planner_settings(setup.task)
    settings.max_iterations = 2000
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=settings)
    assert result.status == _core.PlanStatus.SOLVED, result.message
    return setup, result


def test_the_scooping_demonstration_reproduces_under_its_own_conditions(task):
    demo = task.load_demonstration()
    dmp = _core.CartesianDmp(task.dmp_settings())
    dmp.imitate(demo.t, demo.poses)
    dmp.configure(start=demo.poses[0], goal=demo.poses[-1])
    times, poses = dmp.rollout()
    # Compared at the demonstration's times: within a centimetre everywhere (the largest deviation is
    # the recording's tremor at the start), within 3 mm on average.
    nearest = [int(np.argmin(np.abs(times - (t - demo.t[0])))) for t in demo.t]
    errors = np.linalg.norm(poses[nearest, :3, 3] - demo.poses[:, :3, 3], axis=1)
    assert errors.max() < 0.01 and errors.mean() < 0.003
    lowest = poses[:, 2, 3].min()
    assert lowest == pytest.approx(demo.poses[:, 2, 3].min(), abs=0.003)  # the dip reaches the plate
    assert poses[-1][2, 3] >= task.success.min_height + 0.03  # and the scoop ends carried up


def test_a_headed_task_draws_transitions_facing_the_target(easy):
    setup, result = easy
    start = np.asarray(result.transition.poses)[0]
    plate = setup.scene.target.pose.matrix()[:3, 3]
    toward = plate[:2] - start[:2, 3]
    heading = start[:3, :3] @ np.asarray(setup.task.heading_axis)
    cosine = heading[:2] @ toward / (np.linalg.norm(heading[:2]) * np.linalg.norm(toward))
    assert cosine > 0.99  # the scoop points at the plate
    assert abs(start[2, 2]) > np.cos(0.08)  # and is held level
    # The DMP drags along the approach: its goal lies beyond the plate's centre, seen from the start.
    goal = result.transition.goal
    assert (goal[:2, 3] - plate[:2]) @ toward / np.linalg.norm(toward) > 0.05


def test_an_easy_scene_scoops_beans(easy):
    setup, result = easy
    simulated = simulate(setup, result.trajectory)
    assert simulated.beads.total == setup.task.content.count == 40
    assert simulated.tool_height >= setup.task.success.min_height
    assert simulated.delivered == simulated.beads.tool >= setup.task.success.min_beads
    assert not simulated.tool_dropped
    assert not set(simulated.contacts) & {o.name for o in setup.scene.obstacles}


def test_beans_start_spread_on_the_plate_and_a_scoop_that_misses_them_holds_none(easy):
    setup, result = easy
    with ActionSimulation(setup, SimulationSettings()) as sim:
        sim.prepare(np.asarray(result.trajectory.positions[0]))
        beads = sim.count_beads()
        assert beads.target == 40 and beads.tool == 0  # settled on the plate
        plate = sim.body_pose("target")
        local = (sim.bead_positions() - plate[:3, 3]) @ plate[:3, :3]
        assert np.hypot(local[:, 0], local[:, 1]).max() <= setup.task.content.patch_radius + 0.01
    # The same motion with the plate moved 25 cm aside (and the clutter taken away): the scoop dips
    # to the table beside the plate and holds no bean.
    moved = setup.scene.target.pose
    offset = np.array([0.0, 0.25, 0.0]) if moved.xyz[1] < 0.2 else np.array([0.0, -0.25, 0.0])
    aside = dataclasses.replace(
        setup.scene,
        obstacles=(),
        target=dataclasses.replace(
            setup.scene.target, pose=dataclasses.replace(moved, xyz=tuple(np.asarray(moved.xyz) + offset))
        ),
    )
    simulated = simulate(dataclasses.replace(setup, scene=aside), result.trajectory)
    assert simulated.beads.tool == 0 and simulated.delivered == 0, simulated.beads
    assert simulated.beads.target == 40  # the beans stayed on the plate


def test_success_needs_the_scoop_lifted(task):
    assert task.delivered(in_target=0, in_tool=9, tool_height=0.21) == 9
    assert task.delivered(in_target=0, in_tool=9, tool_height=0.19) == 0
    pour = load_task(task_path("pour"))
    assert pour.delivered(in_target=47, in_tool=3, tool_height=0.1) == 47
