"""The pouring simulation: bead counting, filling the cup, executing planned and hand-made trajectories.

Hand-made trajectories are rest-to-rest cosine segments between joint configurations, well within the
robot's velocity limits; what they do to the cup (lifted, inverted far from the bowl, swept through
the clutter) is checked with the robot model's forward kinematics and the planner's collision world,
independently of the simulator. Every run is seeded and the physics is stepped at a fixed rate, so
the counts are the same on every run.
"""

from __future__ import annotations

import dataclasses
import math
import os
import threading
from types import SimpleNamespace

import cmaplan
import numpy as np
import pytest
from cmaplan import _core
from cmaplan.content import BeadCount, bead_slots, inside_container
from cmaplan.physics import container_shapes, quiet
from cmaplan.planning import PlanningSetup, build_problem, default_planner_settings, plan
from cmaplan.problem import scene_task
from cmaplan.simulation import ActionSimulation, SimulationSettings, motion_targets, simulate
from cmaplan.task import MAX_PRIMITIVES

STEEL_DENSITY = 7850.0  # [kg/m^3]


@pytest.fixture(scope="module")
def default_setup() -> PlanningSetup:
    return build_problem(cmaplan.load_scene(cmaplan.scene_path("pour_default")))


@pytest.fixture(scope="module")
def waypoints(default_setup) -> dict[str, np.ndarray]:
    """The start (cup on the table), the cup lifted 0.2 m upright, and the cup inverted up there."""
    robot = default_setup.robot
    start = np.asarray(default_setup.problem.start)
    target = robot.tool_pose(start)
    target[2, 3] += 0.20
    target[1, 3] -= 0.05  # a little further from the bowl
    settings = _core.IkSettings(mode=_core.IkMode.DISTANCE, timeout=0.0, max_restarts=200, seed=0)
    result = _core.IkSolver(robot, settings).solve(target, start)
    assert result.success
    lifted = np.asarray(result.q)
    # The hand holds the cup from the side with its approach axis horizontal: turning the last joint
    # by half a turn turns the cup upside down in place.
    inverted = lifted.copy()
    inverted[6] -= np.pi
    assert robot.within_limits(inverted)
    return {"start": start, "lifted": lifted, "inverted": inverted}


def smooth_trajectory(robot: _core.RobotModel, configurations, speed: float = 0.4, samples: int = 40):
    """Rest-to-rest cosine segments through ``configurations``, each joint at most ``speed`` times its
    velocity limit (a cosine segment's peak velocity is pi / 2 times its mean)."""
    limits = np.asarray(robot.velocity_limits)
    times, positions = [0.0], [np.asarray(configurations[0], dtype=float)]
    for a, b in zip(configurations[:-1], configurations[1:]):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        duration = max(float(np.max(np.pi / 2 * np.abs(b - a) / (speed * limits))), 0.1)
        for k in range(1, samples + 1):
            u = (1 - math.cos(math.pi * k / samples)) / 2
            positions.append(a + u * (b - a))
            times.append(times[-1] + duration / samples)
    trajectory = _core.JointTrajectory(np.array(times), np.array(positions))
    assert np.all(np.abs(trajectory.velocities()) <= speed * limits * 1.01)
    return trajectory


def placed(scene, which: str) -> SimpleNamespace:
    """The scene's tool or target vessel with its pose: radius, height, wall and pose."""
    vessel = getattr(scene_task(scene), which).vessel
    return SimpleNamespace(
        radius=vessel.radius, height=vessel.height, wall=vessel.wall, pose=getattr(scene, which).pose
    )


def pose_from(xyz, rpy) -> np.ndarray:
    roll, pitch, yaw = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
    ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0], [-math.sin(pitch), 0, math.cos(pitch)]])
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    pose = np.eye(4)
    pose[:3, :3] = rz @ ry @ rx
    pose[:3, 3] = xyz
    return pose


def transform(pose: np.ndarray, local) -> np.ndarray:
    local = np.asarray(local, dtype=float).reshape(-1, 3)
    return local @ pose[:3, :3].T + pose[:3, 3]


# --------------------------------------------------------------------------------------------------
# Geometry and bead counting.


def test_inside_container_in_a_rotated_and_translated_pose():
    radius, height, wall = 0.05, 0.08, 0.005
    pose = pose_from((0.3, -0.2, 0.1), (0.4, -0.3, 1.1))
    cases = {  # container-frame point: inside?
        (0.0, 0.0, 0.04): True,  # the middle
        (0.044, 0.0, 0.04): True,  # just inside the wall
        (0.0, -0.031, 0.031): True,  # off-axis, diagonally
        (0.0, 0.0, 0.006): True,  # resting on the base
        (0.0, 0.0, 0.079): True,  # just below the rim
        (0.0475, 0.0, 0.04): False,  # in the wall
        (0.0, -0.06, 0.04): False,  # outside the wall
        (0.0, 0.0, 0.09): False,  # above the rim
        (0.03, 0.0, 0.085): False,  # above the rim, off-axis
        (0.0, 0.0, 0.002): False,  # in the base
        (0.0, 0.0, -0.01): False,  # below the base
    }
    local = np.array(list(cases))
    expected = np.array(list(cases.values()))
    inside = inside_container(transform(pose, local), pose, radius, height, wall)
    np.testing.assert_array_equal(inside, expected)
    # The pose matters: the same container-frame coordinates taken as world points are all outside.
    assert not inside_container(local, pose, radius, height, wall).any()
    # A single point gives a one-element answer.
    assert inside_container(pose[:3, 3] + pose[:3, 2] * 0.04, pose, radius, height, wall).tolist() == [True]


def test_container_walls_close_the_ring_within_the_compound_limit():
    radius, height, wall, segments = 0.035, 0.10, 0.004, 15
    shapes = container_shapes(radius, height, wall, segments)
    assert len(shapes) == segments + 1 == MAX_PRIMITIVES
    base, walls = shapes[0], shapes[1:]
    assert base["type"] == "cylinder" and base["radius"] == radius and base["length"] == wall
    # The flat boxes make the polygon inscribed in the outer radius: no corner reaches beyond it (the
    # planner checked that cylinder), and every circle between the inner faces' corners (at
    # apothem / cos(pi / n)) and the outer faces lies in the walls all the way round, so nothing inside
    # the cup can get out but over the rim.
    for box in walls:
        hx, hy, _ = box["half_extents"]
        centre = np.hypot(*box["xyz"][:2])
        assert np.hypot(centre + hx, hy) <= radius + 1e-12
    apothem = radius * np.cos(np.pi / segments)
    angles = np.linspace(0, 2 * np.pi, 721)
    for r in np.linspace((apothem - wall) / np.cos(np.pi / segments) + 1e-4, apothem - 1e-4, 5):
        points = np.stack([r * np.cos(angles), r * np.sin(angles)], axis=1)
        covered = np.zeros(len(points), dtype=bool)
        for box in walls:
            c, s = math.cos(box["yaw"]), math.sin(box["yaw"])
            offset = points - np.asarray(box["xyz"][:2])
            along_x = offset @ np.array([c, s])
            along_y = offset @ np.array([-s, c])
            half = box["half_extents"]
            covered |= (np.abs(along_x) <= half[0]) & (np.abs(along_y) <= half[1])
        assert covered.all(), f"gap in the wall at radius {r}"
    assert all(box["half_extents"][2] * 2 == pytest.approx(height) for box in walls)


def test_count_beads_on_hand_placed_beads(default_setup):
    scene = default_setup.scene
    bowl, cup = placed(scene, "target"), placed(scene, "tool")
    settings = SimulationSettings(beads=10)
    r = default_setup.task.content.radius
    with ActionSimulation(default_setup, settings) as sim:
        sim.place_beads()
        assert len(sim.beads) == 10
        p, c = sim.p, sim.client
        # Move and tilt the bowl: the count follows the body, not the scene's pose.
        moved_bowl = pose_from(bowl.pose.xyz + np.array([0.05, 0.10, 0.0]), (0.1, 0.0, 0.5))
        quaternion = p.getQuaternionFromEuler((0.1, 0.0, 0.5))
        p.resetBasePositionAndOrientation(
            sim.bodies["target"], moved_bowl[:3, 3].tolist(), quaternion, physicsClientId=c
        )
        np.testing.assert_allclose(sim.body_pose("target"), moved_bowl, atol=1e-9)
        cup_pose = sim.body_pose("tool")
        inner_bowl, inner_cup = bowl.radius - bowl.wall - r, cup.radius - cup.wall - r
        places = [
            *transform(
                moved_bowl,
                [
                    (0, 0, bowl.wall + r),
                    (inner_bowl, 0, bowl.wall + r),
                    (0, -inner_bowl, 3 * r + bowl.wall),
                    (0.02, 0.02, bowl.height - r),
                ],
            ),
            *transform(
                cup_pose, [(0, 0, cup.wall + r), (inner_cup, 0, cup.wall + r), (0, 0, cup.height - r)]
            ),
            (0.2, -0.5, r),  # on the table
            *transform(moved_bowl, [(0, 0, bowl.height + 2 * r)]),  # above the bowl's rim
            *transform(bowl.pose.matrix(), [(0, 0, bowl.wall + r)]),  # where the bowl was
        ]
        for bead, position in zip(sim.beads, places):
            p.resetBasePositionAndOrientation(
                bead, list(map(float, position)), (0, 0, 0, 1), physicsClientId=c
            )
        np.testing.assert_allclose(sim.bead_positions(), np.array(places), atol=1e-9)
        assert sim.count_beads() == BeadCount(total=10, target=4, tool=3, elsewhere=3)


def _thrown_into_the_bowl(setup: PlanningSetup, speed: float, settings: SimulationSettings):
    """Ten beads thrown down at ``speed`` [m/s] from 1 mm above the bowl's floor, spread over it: the
    beads in the bowl after half a second, and how far the bowl moved [m]."""
    bowl = placed(setup.scene, "target")
    r = setup.task.content.radius
    with ActionSimulation(setup, settings) as sim:
        sim.place_beads()
        p, c = sim.p, sim.client
        start = sim.body_pose("target")
        for k, bead in enumerate(sim.beads):
            angle = 2 * np.pi * k / len(sim.beads)
            where = (
                0.5 * bowl.radius * np.cos(angle),
                0.5 * bowl.radius * np.sin(angle),
                bowl.wall + r + 0.001,
            )
            position = transform(start, [where])[0]
            p.resetBasePositionAndOrientation(
                bead, list(map(float, position)), (0, 0, 0, 1), physicsClientId=c
            )
            p.resetBaseVelocity(bead, [0.0, 0.0, -speed], [0.0, 0.0, 0.0], physicsClientId=c)
        sim.step(int(0.5 / settings.time_step))
        moved = float(np.linalg.norm(sim.body_pose("target")[:3, 3] - start[:3, 3]))
        return sim.count_beads().target, moved


def test_beads_landing_fast_stay_in_the_bowl_and_the_bowl_stays_put(default_setup):
    """At 3 m/s (a pour from 45 cm) a bead moves 12.5 mm in a 1/240 s step, past the middle of the
    bowl's 5 mm floor from 1 mm above it: in single steps the floor pushes the beads out below it and
    the bowl sits on them (raised a bead's diameter; on a table it then slides away on them, as planned
    pours did); split steps keep every bead within its radius of travel."""
    settings = SimulationSettings(beads=10)
    assert _thrown_into_the_bowl(default_setup, 0.5, settings)[0] == 10  # slow: no step is split
    inside, moved = _thrown_into_the_bowl(default_setup, 3.0, settings)
    assert inside == 10 and moved < 1e-3
    unsplit = dataclasses.replace(settings, max_bead_travel=1e6)
    inside, moved = _thrown_into_the_bowl(default_setup, 3.0, unsplit)
    assert inside < 10 and moved > 0.01  # what the split steps prevent


def test_beads_in_a_cup_dropped_into_the_bowl_are_not_poured(default_setup):
    scene = default_setup.scene
    bowl, cup = placed(scene, "target"), placed(scene, "tool")
    settings = SimulationSettings(beads=2)
    r = default_setup.task.content.radius
    with ActionSimulation(default_setup, settings) as sim:
        sim.place_beads()
        p, c = sim.p, sim.client
        # The cup stands in the middle of the bowl, one bead in it, one in the bowl beside it.
        cup_pose = bowl.pose.matrix() @ pose_from((0.0, 0.0, bowl.wall), (0.0, 0.0, 0.0))
        p.resetBasePositionAndOrientation(
            sim.bodies["tool"], cup_pose[:3, 3].tolist(), (0, 0, 0, 1), physicsClientId=c
        )
        places = [
            *transform(cup_pose, [(0, 0, cup.wall + r)]),
            *transform(bowl.pose.matrix(), [(cup.radius + 2 * r, 0, bowl.wall + r)]),
        ]
        for bead, position in zip(sim.beads, places):
            p.resetBasePositionAndOrientation(
                bead, list(map(float, position)), (0, 0, 0, 1), physicsClientId=c
            )
        assert sim.count_beads() == BeadCount(total=2, target=1, tool=1, elsewhere=0)


# --------------------------------------------------------------------------------------------------
# Filling the cup.


def assert_beads_stay_in_the_cup(sim: ActionSimulation, seconds: float = 2.0) -> None:
    settings = sim.settings
    radius = sim.task.content.radius
    count = sim.bead_count()
    assert len(sim.beads) == count
    expected_mass = STEEL_DENSITY * 4.0 / 3.0 * math.pi * radius**3
    for bead in sim.beads:
        assert sim.p.getDynamicsInfo(bead, -1, physicsClientId=sim.client)[0] == pytest.approx(expected_mass)
    positions = sim.bead_positions()
    gaps = np.linalg.norm(positions[:, None] - positions[None], axis=2) + np.eye(len(positions))
    # The column's jitter (up to 0.1 r per axis against a 0.05 r gap) lets neighbours start slightly
    # inside each other, never deeply.
    assert gaps.min() >= 0.9 * 2 * radius, "beads start deep inside each other"
    assert sim.count_beads().tool == count  # placed inside
    sim.step(round(settings.settle_before / settings.time_step))
    cup_before = sim.body_pose("tool")
    for _ in range(8):
        sim.step(round(seconds / 8 / settings.time_step))
        assert sim.count_beads() == BeadCount(total=count, target=0, tool=count, elsewhere=0)
    # The cup stays put and upright (a cup free on the table may turn a little about its axis).
    cup_after = sim.body_pose("tool")
    np.testing.assert_allclose(cup_after[:3, 3], cup_before[:3, 3], atol=2e-3)
    np.testing.assert_allclose(cup_after[:3, 2], cup_before[:3, 2], atol=2e-3)
    speeds = [np.linalg.norm(sim.p.getBaseVelocity(b, physicsClientId=sim.client)[0]) for b in sim.beads]
    assert max(speeds) < 0.05, "the beads have not settled"
    # At rest on the base: no bead is left above the cup's rim or sunk into its base.
    cup_frame = np.linalg.inv(sim.body_pose("tool"))
    heights = (sim.bead_positions() @ cup_frame[:3, :3].T + cup_frame[:3, 3])[:, 2]
    cup = sim.task.tool.vessel
    assert heights.min() >= cup.wall + radius * 0.9
    assert heights.max() <= cup.height


def test_fill_cup_on_the_table(default_setup):
    scene = default_setup.scene
    with ActionSimulation(default_setup) as sim:
        np.testing.assert_allclose(sim.body_pose("tool"), scene.tool.pose.matrix(), atol=1e-9)
        sim.place_beads()
        assert_beads_stay_in_the_cup(sim)
        np.testing.assert_allclose(sim.body_pose("tool")[:3, 3], scene.tool.pose.xyz, atol=2e-3)


def test_fill_cup_held_in_the_hand(default_setup, waypoints):
    robot = default_setup.robot
    with ActionSimulation(default_setup) as sim:
        sim.grasp(waypoints["lifted"])
        # The cup hangs in the air 0.2 m above the table, where the grasp puts it.
        held = robot.tool_pose(waypoints["lifted"]) @ default_setup.tool_from_body
        np.testing.assert_allclose(sim.body_pose("tool"), held, atol=1e-3)
        assert held[2, 3] == pytest.approx(0.20, abs=1e-3)
        sim.place_beads()
        assert_beads_stay_in_the_cup(sim)
        np.testing.assert_allclose(sim.body_pose("tool"), held, atol=3e-3)
        np.testing.assert_allclose(sim.joint_positions(), waypoints["lifted"], atol=0.02)


# --------------------------------------------------------------------------------------------------
# Executing trajectories.


@pytest.fixture(scope="module")
def easy_plan():
    """An easy generated scene and its hybrid plan (iteration-bounded, so the same on any machine)."""
    setup = build_problem(cmaplan.generate_scenes("easy", 3, 0)[2])
    settings = default_planner_settings(setup.task)
    settings.max_iterations = 1000
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=settings)
    assert result.status == _core.PlanStatus.SOLVED, result.message
    return setup, result.trajectory


@pytest.fixture(scope="module")
def easy_result(easy_plan):
    setup, trajectory = easy_plan
    return simulate(setup, trajectory)


def test_a_planned_pour_fills_the_bowl(easy_plan, easy_result):
    setup, trajectory = easy_plan
    result, settings = easy_result, SimulationSettings()
    assert result.beads.total == easy_plan[0].task.content.count
    assert result.beads.target >= 45, result.beads
    assert result.beads.tool <= 2, result.beads  # a bead may stay caught in the inverted cup
    assert not result.tool_dropped
    assert 0 < result.max_tracking_error < 0.05
    # The plan is collision-free: nothing in the clutter is touched or moved.
    assert result.moved_obstacles == []
    assert not set(result.contacts) & {o.name for o in setup.scene.obstacles}
    assert result.execution_seconds == pytest.approx(trajectory.duration)
    motion = math.ceil(trajectory.duration / settings.time_step) * settings.time_step
    expected = settings.settle_before + motion + settings.hold_after + settings.settle_after
    assert result.simulated_seconds == pytest.approx(expected, abs=settings.time_step)


def test_simulation_is_deterministic(easy_plan, easy_result):
    setup, trajectory = easy_plan
    again = simulate(setup, trajectory)
    assert again.beads == easy_result.beads
    assert again.max_tracking_error == easy_result.max_tracking_error
    assert again.contacts == easy_result.contacts


def test_dumping_the_cup_before_the_bowl_puts_no_bead_in(default_setup, waypoints):
    robot, scene = default_setup.robot, default_setup.scene
    path = [waypoints["start"], waypoints["lifted"], waypoints["inverted"]]
    start, lifted, inverted = robot.tool_poses(np.array(path))
    bowl = scene.target.pose.matrix()[:3, 3]
    assert start[2, 2] > 0.99 and lifted[2, 2] > 0.99  # upright until the turn
    assert inverted[2, 2] < -0.95  # then upside down
    assert inverted[2, 3] > 0.2  # in the air
    for pose in (lifted, inverted):  # far from the bowl (its radius is 0.08 m)
        assert np.linalg.norm(pose[:2, 3] - bowl[:2]) > 0.45
    world = default_setup.problem.world
    assert all(world.is_motion_valid(a, b, 0.01) for a, b in zip(path[:-1], path[1:]))

    result = simulate(default_setup, smooth_trajectory(robot, path))
    assert result.beads.target == 0, result.beads
    assert result.beads.elsewhere >= 45, result.beads
    assert not result.tool_dropped
    assert result.max_tracking_error < 0.05


def test_obstacles_are_pushed_by_the_arm(default_setup):
    robot = default_setup.robot
    start = np.asarray(default_setup.problem.start)
    swept = start.copy()
    swept[0] += 0.7  # swing the arm toward the bowl, low over the table, through the bottle and the jar
    assert not default_setup.problem.world.is_motion_valid(start, swept, 0.01)
    trajectory = smooth_trajectory(robot, [start, swept], speed=0.2)
    result = simulate(default_setup, trajectory, SimulationSettings(beads=0))
    assert result.beads == BeadCount(total=0, target=0, tool=0, elsewhere=0)
    for name in ("water_bottle", "jam_jar"):
        assert name in result.moved_obstacles, result.moved_obstacles
        assert name in result.contacts, result.contacts
    # Obstacles away from the sweep stay where they were.
    assert not {"cereal_box", "book_stack", "olive_oil"} & set(result.moved_obstacles)


# --------------------------------------------------------------------------------------------------
# Bad input.


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("time_step", 0.0),
        ("time_step", math.nan),
        ("table_friction", -0.1),
        ("wall_segments", MAX_PRIMITIVES),
        ("wall_segments", 4),
        ("beads", 2.5),
        ("beads", True),
        ("beads", -1),
        ("seed", -1),
        ("position_gain", 0.0),
        ("max_bead_travel", 0.0),
        ("max_bead_travel", math.inf),
        # Bounded, so that a simulation's length and cost are (cmaplan.limits).
        ("time_step", 1e-9),
        ("time_step", 1.0),
        ("hold_after", 1e9),
        ("settle_before", 301.0),
        ("solver_iterations", 2**31 - 1),
        ("beads", 10**6),
    ],
)
def test_settings_out_of_range_are_refused(default_setup, field, value):
    settings = SimulationSettings(**{field: value})
    with pytest.raises(ValueError, match=rf"SimulationSettings\.{field}\b"):
        settings.check()
    with pytest.raises(ValueError, match=rf"SimulationSettings\.{field}\b"):
        ActionSimulation(default_setup, settings)


def test_bad_trajectories_are_refused(default_setup):
    start = np.asarray(default_setup.problem.start)
    times = np.array([0.0, 1.0])
    with pytest.raises(ValueError, match="7 joints"):
        simulate(default_setup, _core.JointTrajectory(times, np.stack([start[:6], start[:6]])))
    with pytest.raises(ValueError, match="finite"):
        simulate(default_setup, _core.JointTrajectory(times, np.stack([start, np.full(7, np.nan)])))
    with pytest.raises(ValueError, match="increasing"):
        simulate(default_setup, _core.JointTrajectory(np.array([0.0, 0.0]), np.stack([start, start])))
    outside = start.copy()
    outside[3] = 0.5  # the panda's elbow (joint 4) bends one way only: its upper limit is 0
    with pytest.raises(ValueError, match="outside the robot's joint limits"):
        simulate(default_setup, _core.JointTrajectory(times, np.stack([outside, start])))
    # The same checks guard a simulation driven directly.
    with ActionSimulation(default_setup) as sim:
        with pytest.raises(ValueError, match="7 joints"):
            sim.execute(_core.JointTrajectory(times, np.stack([start[:6], start[:6]])))
    with ActionSimulation(default_setup) as sim:
        with pytest.raises(
            ValueError, match="first configuration: expected real numbers, found dtype complex"
        ):
            sim.prepare(start + 0j)


def test_a_trajectory_longer_than_the_limit_is_refused_before_anything_is_built(default_setup):
    start = np.asarray(default_setup.problem.start)
    long = _core.JointTrajectory(np.array([0.0, 1e6]), np.stack([start, start]))
    with pytest.raises(ValueError, match="expected a trajectory of at most 300 s, got 1e\\+06 s"):
        simulate(default_setup, long)


@pytest.mark.parametrize("chunk", [1, 7, 240, 10_000])
def test_joint_targets_streamed_in_chunks_are_those_of_the_whole_motion(chunk):
    rng = np.random.default_rng(4)
    times = np.cumsum(rng.uniform(0.05, 0.2, 12)) - 0.3
    trajectory = _core.JointTrajectory(times, rng.uniform(-1, 1, (12, 7)))
    step = 1.0 / 240.0
    streamed = list(motion_targets(trajectory, step, chunk))
    duration = float(trajectory.duration)
    steps = int(np.ceil(duration / step))
    at = times[0] + np.minimum(np.arange(1, steps + 1) * step, duration)
    targets = np.asarray(trajectory.sample(at)).reshape(steps, -1)
    assert len(streamed) == steps
    np.testing.assert_allclose([t for t, _, _ in streamed], at - times[0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(np.array([q for _, q, _ in streamed]), targets)
    np.testing.assert_allclose(
        np.array([v for _, _, v in streamed]), np.gradient(targets, at, axis=0), atol=1e-9
    )


def big_beads(setup, radius: float):
    task = setup.task
    return dataclasses.replace(task, content=dataclasses.replace(task.content, radius=radius))


@pytest.mark.parametrize(
    ("radius", "settings", "message"),
    [
        (0.03, SimulationSettings(), "do not fit in the cup"),
        (0.006, SimulationSettings(beads=500), "500 beads .* do not fit in the cup"),
    ],
)
def test_beads_that_do_not_fit_in_the_cup_are_refused(default_setup, radius, settings, message):
    start = np.asarray(default_setup.problem.start)
    trajectory = _core.JointTrajectory(np.array([0.0, 1.0]), np.stack([start, start]))
    setup = dataclasses.replace(default_setup, task=big_beads(default_setup, radius))
    with pytest.raises(ValueError, match=message):
        simulate(setup, trajectory, settings)


def test_quieting_from_two_threads_restores_stdout_and_stderr():
    # Thread a silences, b silences, a ends, b ends: the descriptors must be the process's own again
    # (not the /dev/null that b saw when it began).
    def identity(fd: int) -> tuple[int, int]:
        stat = os.fstat(fd)
        return stat.st_dev, stat.st_ino

    before = identity(1), identity(2)
    a_in, b_in, a_out = threading.Event(), threading.Event(), threading.Event()

    def a() -> None:
        with quiet():
            a_in.set()
            b_in.wait(10)
        a_out.set()

    def b() -> None:
        a_in.wait(10)
        with quiet():
            b_in.set()
            a_out.wait(10)

    threads = [threading.Thread(target=a), threading.Thread(target=b)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(20)
    assert (identity(1), identity(2)) == before


def test_simulations_in_four_threads_leave_stdout_and_stderr_as_they_were(default_setup):
    start = np.asarray(default_setup.problem.start)
    still = _core.JointTrajectory(np.array([0.0, 0.2]), np.stack([start, start]))
    settings = dict(beads=0, settle_before=0.0, hold_after=0.0, settle_after=0.05)
    before = [os.fstat(fd).st_ino for fd in (1, 2)]
    results = []

    def run() -> None:
        results.append(simulate(default_setup, still, SimulationSettings(**settings)))

    threads = [threading.Thread(target=run) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(60)
    assert len(results) == 4
    assert [os.fstat(fd).st_ino for fd in (1, 2)] == before


def test_bead_slots_fit_the_vessel_without_overlap(default_setup):

    cup, content = default_setup.task.tool.vessel, default_setup.task.content
    slots = np.array(bead_slots(cup, cup.radius - cup.wall, (0.0, 0.0), content, content.count, 15, 3, "cup"))
    assert slots.shape == (content.count, 3)
    assert inside_container(slots, np.eye(4), cup.radius, cup.height, cup.wall, 15, cup.floor).all()
    gaps = np.linalg.norm(slots[:, None] - slots[None, :], axis=-1) + np.eye(len(slots))
    assert gaps.min() >= 2 * content.radius
    with pytest.raises(ValueError, match="do not fit in the cup"):
        bead_slots(cup, cup.radius - cup.wall, (0.0, 0.0), content, 10**4, 15, 3, "cup")
