"""Solved means delivered, scoring that does not depend on a demonstration's rate or duration, and
demonstrations recorded in any frame."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import cmaplan
import numpy as np
import pytest
from cmaplan import _core
from cmaplan.planning import approach_frame, build_problem, plan
from cmaplan.task import DRAG_FRACTION


def bounded(iterations: int = 3000) -> _core.HybridPlannerSettings:
    return _core.HybridPlannerSettings(time_limit=0.0, max_iterations=iterations)


@pytest.fixture(scope="module")
def pour():
    return build_problem(cmaplan.load_scene(cmaplan.scene_path("pour_default")))


@pytest.fixture(scope="module")
def scoop():
    return build_problem(cmaplan.load_scene(cmaplan.scene_path("scoop_default")))


def _at_target(setup, poses: np.ndarray) -> np.ndarray:
    """Demonstration poses (in the target's frame) placed at the scene's target."""
    return setup.scene.target.pose.matrix() @ np.asarray(poses)


def _failure(setup, poses) -> str:
    problem = setup.problem
    return _core.delivery_failure(problem.delivery, problem.upright_axis, problem.spill_tilt, poses)


def _turn(poses: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    turn = np.eye(4)
    turn[:2, :2] = [[c, -s], [s, c]]
    return turn @ np.asarray(poses)


# -- solved means delivered ---------------------------------------------------------------------------


def test_the_pouring_demonstration_delivers_and_its_early_stop_does_not(pour):
    poses = _at_target(pour, pour.demonstration.poses)
    assert _failure(pour, poses) == ""
    # IK followed it only until the cup had tilted 60 degrees: no pour.
    tilt = np.degrees(np.arccos(np.clip(poses[:, 2, 2], -1, 1)))
    stop = int(np.argmax(tilt > 60))
    assert "tilts the tool at most" in _failure(pour, poses[:stop])
    # The same motion 6 cm farther from the bowl tilts where the beads miss it.
    away = poses.copy()
    approach = pour.demonstration.poses[0][:3, 3] - pour.demonstration.poses[-1][:3, 3]
    away[:, :2, 3] += 0.06 * approach[:2] / np.linalg.norm(approach[:2])
    assert "content leaving" in _failure(pour, away)


def test_the_scooping_demonstration_lifts_and_its_early_stop_does_not(scoop):
    poses = _at_target(scoop, scoop.demonstration.poses)
    assert _failure(scoop, poses) == ""
    assert "never lifts" in _failure(scoop, poses[: int(0.75 * len(poses))])


def test_a_scoop_that_skims_above_its_beans_is_rejected(scoop):
    poses = _at_target(scoop, scoop.demonstration.poses)
    skimming = poses.copy()
    skimming[:, 2, 3] += 0.03  # the same drag 3 cm higher, the floor above the beans' top
    assert "never brings the tool down" in _failure(scoop, skimming)
    rule, task = scoop.problem.delivery, scoop.task
    floor = scoop.scene.target.pose.matrix()[2, 3] + task.target.vessel.floor
    assert rule.dip_height == pytest.approx(floor + 2 * task.content.radius)
    assert rule.dip_radius == pytest.approx(task.content.patch_radius)


def test_a_scoop_must_drag_a_share_of_the_demonstrations_drag(scoop):
    task, demo, rule = scoop.task, scoop.demonstration, scoop.problem.delivery
    drag = task.demonstration_drag(demo.poses)
    assert 0.05 < drag < 0.2  # the shipped scoop drags 9 cm under its beans
    assert rule.dip_length == pytest.approx(DRAG_FRACTION * drag)
    poses = _at_target(scoop, demo.poses)
    assert _core.dip_travel(rule, scoop.problem.upright_axis, poses) == pytest.approx(drag)
    # The same motion 10 cm further along its drag passes over only the patch's far edge.
    along = scoop.scene.target.pose.matrix()[:3, 0]
    late = poses.copy()
    late[:, :3, 3] += 0.10 * along
    assert 0 < _core.dip_travel(rule, scoop.problem.upright_axis, late) < rule.dip_length
    assert "before it lifts; the action needs" in _failure(scoop, late)
    # A drag is a length: the demonstration at a third of its rate drags as far, to within the samples
    # where it goes under and comes up (each 2 mm apart at this rate).
    slow = _core.Demonstration.from_arrays(demo.t[::3], demo.positions[::3], demo.quaternions[::3])
    assert task.demonstration_drag(slow.poses) == pytest.approx(drag, rel=0.05)


def test_a_drag_set_in_the_task_file_overrides_the_demonstrations():
    path = Path(cmaplan.task_path("scoop"))
    text = path.read_text().replace("delivery: {", "delivery: {drag: 0.05, ")
    task = cmaplan.parse_task(text, str(path), base_dir=path.parent)
    rule = task.delivery_rule(np.eye(4), 0.0, 0.0, demonstration_drag=0.09)
    assert rule.dip_length == pytest.approx(0.05)
    pour = Path(cmaplan.task_path("pour"))
    text = pour.read_text().replace("delivery: {", "delivery: {drag: 0.05, ")
    with pytest.raises(cmaplan.TaskError, match="expected dip: true"):
        cmaplan.parse_task(text, str(pour), base_dir=pour.parent)


def test_a_dip_needs_content_on_the_target():
    path = Path(cmaplan.task_path("pour"))
    text = path.read_text().replace("delivery: {", "delivery: {dip: true, ")
    assert "dip: true" in text
    with pytest.raises(cmaplan.TaskError, match="on_target"):
        cmaplan.parse_task(text, str(path), base_dir=path.parent)


def test_a_plan_whose_trace_stops_before_the_pour_is_rejected(pour):
    result = plan(pour, "hybrid", seed=0, time_limit=None, settings=bounded())
    assert result.solved, result.message
    assert result.transition.undelivered == ""
    executed = pour.robot.tool_poses(result.transition.trace)
    assert _failure(pour, executed) == ""
    # Rollouts whose executed part does not pour are counted and never returned.
    assert 0 <= result.stats["rollouts_undelivered_traced"] <= result.stats["rollouts_undelivered"]
    # A rule that asks for more tilt than any rollout reaches: nothing is solved, and the message says why.
    task = pour.task
    strict_task = dataclasses.replace(task, delivery=dataclasses.replace(task.delivery, tilt=math.pi))
    strict = build_problem(cmaplan.load_scene(cmaplan.scene_path("pour_default")), task=strict_task)
    assert strict.problem.delivery.min_tilt == math.pi
    failed = plan(strict, "hybrid", seed=0, time_limit=None, settings=bounded(300))
    assert not failed.solved
    assert failed.stats["rollouts_undelivered"] > 0
    # No rollout tilts that far, so none is rejected only for where its trace stopped.
    assert failed.stats["rollouts_undelivered_traced"] == 0
    assert "not delivering the action (0 of them only where the trace stopped)" in failed.message
    assert failed.stats["rollouts_accepted"] == 0


def _trained(setup) -> _core.CartesianDmp:
    dmp = _core.CartesianDmp(setup.task.dmp_settings())
    dmp.imitate(setup.demonstration.t, setup.demonstration.poses)
    return dmp


def test_delivery_rules_come_from_the_task(pour, scoop):
    rule = pour.problem.delivery
    margin = pour.task.delivery.margin
    assert rule.over_opening and rule.opening_radius == pytest.approx(pour.task.target.vessel.radius + margin)
    # The stream thrown out of a cup tilted past a quarter turn must land inside the bowl's rim.
    assert rule.roll_length == pytest.approx(pour.task.tool.vessel.height)
    assert rule.landing_radius == pytest.approx(pour.task.target.vessel.radius)
    assert not scoop.problem.delivery.roll_length
    spill = pour.task.spill.tilt
    assert spill < rule.min_tilt < math.radians(150)
    lift = scoop.problem.delivery
    assert not lift.over_opening and lift.min_tilt == 0.0
    assert lift.lift_height == pytest.approx(scoop.task.success.min_height)


def test_a_stream_thrown_beyond_the_rim_is_refused(pour):
    """The cup tilted about y (its axis leaning along +x) and placed so that its content leaves or lands
    a given distance from the bowl's axis. Tilted 120 degrees, the content is thrown: landing 2 mm
    inside the rim it delivers, 2 mm beyond it it does not, even with the rim's centre within the
    bowl's radius plus the task's margin. Tilted 60 degrees, nothing is thrown: the lip is where the
    content lands, and it must be inside the rim too."""
    task, up = pour.task, np.asarray(pour.task.upright_axis, dtype=float)
    bowl = task.target.vessel
    rule = task.delivery_rule(pour.scene.target.pose.matrix(), 0.0, 0.0)  # no tilt asked: landing only
    assert rule.min_tilt == 0.0
    centre = np.asarray(rule.opening_centre)

    def tilted(degrees: float, distance: float) -> np.ndarray:
        a = math.radians(degrees)
        pose = np.eye(4)
        pose[:3, :3] = [[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]]
        pose[:3, 3] = centre + [0.0, 0.0, 0.15]
        reached = np.asarray(_core.content_landing(rule, up, pose)) - centre
        assert abs(reached[1]) < 1e-9
        pose[0, 3] += distance - reached[0]  # along the lean
        landed = np.asarray(_core.content_landing(rule, up, pose)) - centre
        assert np.linalg.norm(landed[:2]) == pytest.approx(distance)
        return pose

    spill = task.spill.tilt
    assert _core.delivery_failure(rule, up, spill, [tilted(120, bowl.radius - 0.002)]) == ""
    failure = _core.delivery_failure(rule, up, spill, [tilted(120, bowl.radius + 0.002)])
    assert "thrown beyond" in failure, failure
    assert task.delivery.margin > 0 and rule.opening_radius == pytest.approx(
        bowl.radius + task.delivery.margin
    )
    assert _core.delivery_failure(rule, up, spill, [tilted(60, bowl.radius - 0.002)]) == ""
    failure = _core.delivery_failure(rule, up, spill, [tilted(60, bowl.radius + 0.002)])
    assert "beyond its rim" in failure, failure


# -- scoring independent of the demonstration's rate and duration -------------------------------------


def _stretched(demo: _core.Demonstration, stretch: float) -> _core.Demonstration:
    """The same motion performed ``stretch`` times as slowly."""
    return _core.Demonstration(np.asarray(demo.t) * stretch, demo.poses)


def _rollout_and_template(demo: _core.Demonstration):
    """A rollout of a DMP trained on ``demo`` from a moved start to a moved goal, and its template."""
    dmp = _core.CartesianDmp(_core.DmpSettings(generalisation=_core.Generalisation.Z_ROTATION_DILATATION))
    dmp.imitate(demo.t, demo.poses)
    _, template = dmp.template_rollout()
    template = np.asarray(template)
    start, goal = _turn(template[:1], 0.7)[0], template[-1].copy()
    start[:3, 3] += [0.05, -0.1, 0.08]
    goal[:3, 3] += [0.03, 0.0, 0.0]
    dmp.configure(start=start, goal=goal)
    _, poses = dmp.rollout()
    return np.asarray(poses), goal, template


def test_scoring_is_invariant_to_the_demonstration_rate_and_duration(pour):
    rollout, goal, template = _rollout_and_template(pour.demonstration)
    base = _core.similarity_cost(rollout, goal, template, template[-1])
    assert base > 0.01
    # Both series at half the rate: D per sample stays (a DTW sum would halve).
    half = _core.similarity_cost(rollout[::2], goal, template[::2], template[-1])
    assert half == pytest.approx(base, rel=0.15)
    # A demonstration performed 1.8 times as slowly: rollouts 1.8 times as long, the same D.
    for stretch in (1.8, 0.6):
        slow_rollout, slow_goal, slow_template = _rollout_and_template(
            _stretched(pour.demonstration, stretch)
        )
        assert len(slow_template) == pytest.approx(stretch * len(template), rel=0.02)
        slow = _core.similarity_cost(slow_rollout, slow_goal, slow_template, slow_template[-1])
        assert slow == pytest.approx(base, rel=0.15), stretch


def test_the_similarity_of_a_turned_motion_is_the_same(pour):
    _, template = _trained(pour).template_rollout()
    template = np.asarray(template)
    goal = template[-1]
    for angle in (0.6, math.pi / 2, 2.5, -2.0):
        turned = _turn(template, angle)
        cost = _core.similarity_cost(turned, turned[-1], template, goal)
        assert cost == pytest.approx(0.0, abs=1e-6), angle


def test_the_similarity_is_measured_in_units_of_the_demonstrations_own_reproductions(pour):
    settings = bounded(200)
    base = plan(pour, "hybrid", seed=0, time_limit=None, settings=settings).stats["similarity_reference"]
    assert 0.01 < base < 1.0
    # A property of the problem, not of the plan's seed; the same for the demonstration at another pace
    # or in a turned frame.
    again = plan(pour, "hybrid", seed=7, time_limit=None, settings=bounded(200)).stats["similarity_reference"]
    assert again == base
    turned = _core.Demonstration(pour.demonstration.t, _turn(pour.demonstration.poses, 2.2))
    for demo in (_stretched(pour.demonstration, 1.8), turned):
        setup = build_problem(pour.scene, demonstration=demo, task=pour.task)
        other = plan(setup, "hybrid", seed=0, time_limit=None, settings=bounded(200))
        assert other.stats["similarity_reference"] == pytest.approx(base, rel=0.15)
    absolute = bounded(200)
    sampler = absolute.sampler
    sampler.relative_similarity = False
    absolute.sampler = sampler
    unit = plan(pour, "hybrid", seed=0, time_limit=None, settings=absolute).stats["similarity_reference"]
    assert unit == 1.0


def test_a_cups_spin_is_no_part_of_its_motion_and_a_scoops_is(pour, scoop):
    from cmaplan.planning import default_planner_settings

    cup = default_planner_settings(pour.task).sampler.score.similarity.symmetry_axis
    np.testing.assert_allclose(cup, pour.task.upright_axis)  # grasped from any side: symmetric
    scoop_axis = default_planner_settings(scoop.task).sampler.score.similarity.symmetry_axis
    np.testing.assert_allclose(scoop_axis, 0.0)


# -- a demonstration recorded in any frame -------------------------------------------------------------


def test_a_demonstration_in_a_turned_frame_plans_like_the_original(pour):
    demo = pour.demonstration  # already in its approach frame
    turned = _core.Demonstration(demo.t, _turn(demo.poses, 2.2))
    canonical = approach_frame(turned)
    np.testing.assert_allclose(np.asarray(canonical.poses), np.asarray(demo.poses), atol=1e-9)
    setup = build_problem(pour.scene, demonstration=turned, task=pour.task)
    p, q = pour.problem, setup.problem
    assert q.goal_approach_offset == pytest.approx(p.goal_approach_offset, abs=1e-9)
    assert q.goal_lateral_offset == pytest.approx(p.goal_lateral_offset, abs=1e-9)
    assert q.goal_lean_angle == pytest.approx(p.goal_lean_angle, abs=1e-9)
    np.testing.assert_allclose(q.nominal_goal, p.nominal_goal, atol=1e-6)
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=bounded())
    assert result.solved, result.message
    assert result.transition.undelivered == ""


def test_the_baselines_goal_is_the_samplers_rule_at_the_goal_regions_centre(pour):
    problem, demo = pour.problem, pour.demonstration
    start = pour.robot.tool_pose(problem.start)
    target = pour.scene.target.pose.matrix()
    final = np.asarray(demo.poses[-1])
    goal = problem.nominal_goal
    approach = target[:2, 3] - start[:2, 3]
    approach /= np.linalg.norm(approach)
    left = np.array([-approach[1], approach[0]])
    # Where the demonstration ends relative to its approach, at its final height above the target.
    np.testing.assert_allclose(
        goal[:2, 3], target[:2, 3] + final[0, 3] * approach + final[1, 3] * left, atol=1e-9
    )
    assert goal[2, 3] == pytest.approx(target[2, 3] + final[2, 3], abs=1e-9)
    upright = np.asarray(pour.task.upright_axis)
    assert np.arccos((goal[:3, :3] @ upright)[2]) == pytest.approx(
        np.arccos((final[:3, :3] @ upright)[2]), abs=1e-6
    )
    centre = _core.TaskSpaceRegion(target, np.eye(4), np.zeros((6, 2))).centre
    np.testing.assert_allclose(centre, target, atol=1e-12)
    region = pour.task.goal_region(target, final)
    np.testing.assert_allclose(_core.aligned_goal(problem, start, region.centre), goal, atol=1e-12)


def test_a_sideways_pour_keeps_its_lean_and_offset_relative_to_the_approach(pour):
    # Tilt about the approach axis (the cup's mouth to its left) and end to the left of the approach.
    demo = pour.demonstration
    poses = np.asarray(demo.poses).copy()
    swap = np.eye(4)
    swap[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]  # +90 deg about z
    poses[:, :3, :3] = swap[:3, :3] @ poses[:, :3, :3] @ swap[:3, :3].T
    sideways = _core.Demonstration(demo.t, poses)
    setup = build_problem(pour.scene, demonstration=sideways, task=pour.task)
    assert setup.problem.goal_lean_angle == pytest.approx(math.pi / 2, abs=0.05)


def test_scoop_transitions_start_at_the_demonstrations_height():
    from pathlib import Path

    variants = Path(__file__).resolve().parents[2] / "bench" / "variants"
    shipped = cmaplan.load_task(cmaplan.task_path("scoop"))
    low = cmaplan.load_task(variants / "scoop_low_start.yaml")
    assert shipped.transition.height_from_demonstration
    start = float(low.load_demonstration().poses[0][2, 3])
    assert start == pytest.approx(0.10, abs=0.005)
    assert low.transition.lowest(start) == pytest.approx(start - 0.005)
    shipped_start = float(shipped.load_demonstration().poses[0][2, 3])
    assert shipped.transition.lowest(shipped_start) == pytest.approx(0.155, abs=0.002)  # as before
