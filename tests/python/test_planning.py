"""The hybrid planner and the DMP baseline on the shipped pouring scene (seeded, count-bounded)."""

from __future__ import annotations

import dataclasses
import re

import cmaplan
import numpy as np
import pytest
from cmaplan import _core
from cmaplan.generate import generate_scenes
from cmaplan.grasp import GraspError
from cmaplan.planning import build_problem, default_planner_settings, obstacle_potential, plan
from cmaplan.scene import DEFAULT_CLEARANCE
from cmaplan.world import TRACE_CLEARANCE_SHARE


def bounded_settings(iterations: int = 3000) -> _core.HybridPlannerSettings:
    """No wall-clock limit: the same seed gives the same plan on any machine."""
    return _core.HybridPlannerSettings(time_limit=0.0, max_iterations=iterations)


@pytest.fixture(scope="module")
def setup():
    return build_problem(cmaplan.load_scene(cmaplan.scene_path("pour_default")))


def test_weight_rules_follow_the_authors_code():
    assert _core.promoted_weight(0.25) == pytest.approx(0.25 / 0.75)
    assert _core.promoted_weight(0.5) == 1.0
    assert _core.promoted_weight(0.9) == 1.0
    assert _core.penalised_weight(0.5) == pytest.approx(1 / 3)
    w = 0.5
    for _ in range(4):
        w = _core.penalised_weight(w)
    assert w < 0.2  # four failures in a row bring a fresh goal under the reset threshold


def test_hybrid_solves_where_the_dmp_baseline_fails(setup):
    baseline = plan(setup, "dmp", seed=0)
    assert baseline.status == _core.PlanStatus.DMP_FAILED, baseline.message
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=bounded_settings())
    assert result.status == _core.PlanStatus.SOLVED, result.message
    path = result.path
    np.testing.assert_allclose(path[0], setup.problem.start)
    np.testing.assert_allclose(path[result.handover], result.transition.q)
    assert result.transition.score.accepted
    world = setup.problem.world
    for a, b in zip(path[:-1], path[1:]):
        assert world.is_motion_valid(a, b, 0.01)
    # The planned part keeps the cup upright; the DMP part tilts it over the bowl.
    robot = setup.robot
    for q in path[: result.handover + 1]:
        assert robot.tool_pose(q)[2, 2] > np.cos(0.05)
    assert robot.tool_pose(path[-1])[2, 2] < 0.0
    # An independent check of the timed trajectory: collisions, edges, limits, dynamics, upright part.
    trajectory = result.trajectory
    assert trajectory.duration > 0
    report = _core.validate_trajectory(
        world,
        trajectory,
        _core.ValidationSettings(
            upright_begin=0, upright_end=result.trajectory_handover + 1, upright_tolerance=0.05
        ),
    )
    assert report.valid, report.summary()


def test_the_planned_motion_keeps_the_scene_clearance(setup):
    """Away from its start and its transition, the planned part clears the obstacles grown by the
    scene's robot.clearance (1 cm when the scene names none); 0 asks for none."""
    assert setup.scene.robot.clearance == DEFAULT_CLEARANCE == 0.01
    grown = setup.problem.clearance_world
    assert grown is not None
    settings = bounded_settings()
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=settings)
    assert result.solved, result.message
    release = settings.clearance_release
    start, transition = setup.problem.start, result.transition.q
    away = [
        q
        for q in result.path[: result.handover + 1]
        if np.abs(q - start).max() > release and np.abs(q - transition).max() > release
    ]
    assert len(away) > 10  # the plan has a stretch that the clearance governs
    assert all(grown.is_valid(q) for q in away)
    # Grown obstacles contain the scene's: what the grown world clears, the scene's world clears, and
    # some configurations the scene's world clears come too close.
    rng = np.random.default_rng(0)
    robot = setup.robot
    qs = rng.uniform(robot.lower_limits, robot.upper_limits, size=(3000, robot.dof))
    exact, near = setup.problem.world.are_valid(qs), grown.are_valid(qs)
    assert not np.any(near & ~exact)
    assert np.count_nonzero(exact & ~near) > 0

    bare = dataclasses.replace(setup.scene, robot=dataclasses.replace(setup.scene.robot, clearance=0.0))
    assert build_problem(bare).problem.clearance_world is None
    assert build_problem(bare).problem.trace_clearance_world is None


def test_near_its_start_and_transition_the_plan_nears_only_what_they_are_near():
    """Within clearance_release of the start or of the transition the planned part may be closer than
    the clearance only to the obstacles that configuration is itself that close to: in scooping scene
    16 of the hard level (scene seed 0) the tree once brought a finger within 5 mm of a bottle beside
    the transition, which the simulated arm, lagging its plan, then knocked over."""
    scene = generate_scenes("hard", 17, 0, task="scoop")[16]
    setup = build_problem(scene)
    grown = setup.problem.clearance_world
    settings = default_planner_settings(setup.task)  # as the benchmark plans it, bounded
    settings.time_limit, settings.max_iterations = 0.0, 3000
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=settings)
    assert result.solved, result.message
    allowed = set(grown.contacts(setup.problem.start)) | set(grown.contacts(result.transition.q))
    for q in result.path[: result.handover + 1]:
        assert set(grown.contacts(q)) <= allowed, set(grown.contacts(q)) - allowed


def test_a_transitions_traced_motion_keeps_the_scene_clearance():
    """The DMP's obstacle forces act on the tool alone: on this scene some of the Panda's traced pours
    brush an obstacle with the arm unless the trace clears the obstacles grown by half the scene's
    clearance away from the transition. Six planning seeds, so that the test does not hang on which
    transition one seed happens to find."""
    scene = generate_scenes("hard", 6, 0, task="pour")[5]
    setup = build_problem(scene)
    grown = setup.problem.trace_clearance_world
    assert grown is not None and TRACE_CLEARANCE_SHARE == 0.5
    brushes = {True: [], False: []}
    for hold in (True, False):
        for seed in range(6):
            settings = bounded_settings()
            settings.threads = 1
            settings.sampler.trace_clearance = hold
            result = plan(setup, "hybrid", seed=seed, time_limit=None, settings=settings)
            assert result.solved, result.message
            release = settings.sampler.trace_clearance_release
            traced = result.path[result.handover :]
            away = [q for q in traced if np.abs(q - result.transition.q).max() > release]
            assert len(away) > 10
            brushes[hold].append(sum(not grown.is_valid(q) for q in away))
    assert not any(brushes[True]), brushes
    assert any(brushes[False]), brushes


def test_validator_rejects_a_corrupted_plan(setup):
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=bounded_settings())
    assert result.solved
    trajectory = result.trajectory
    positions = trajectory.positions.copy()
    positions[len(positions) // 3, 1] += 0.8  # a jump in the shoulder joint
    corrupted = _core.JointTrajectory(trajectory.times, positions)
    report = _core.validate_trajectory(setup.problem.world, corrupted)
    assert not report.valid
    assert "jumps" in report.summary()


def test_same_seed_same_plan(setup):
    a = plan(setup, "hybrid", seed=3, time_limit=None, settings=bounded_settings())
    b = plan(setup, "hybrid", seed=3, time_limit=None, settings=bounded_settings())
    assert a.status == b.status == _core.PlanStatus.SOLVED
    np.testing.assert_array_equal(a.path, b.path)


def test_start_in_collision_is_an_invalid_start(setup):
    scene = setup.scene
    blocker = dataclasses.replace(
        scene.obstacles[0], name="on_the_cup", pose=scene.tool.pose, type="box", size=(0.2, 0.2, 0.3)
    )
    crowded = dataclasses.replace(scene, obstacles=(*scene.obstacles, blocker))
    # Grasping the tool: no grasp exists, and the error says what is in the way.
    with pytest.raises(GraspError, match="on_the_cup"):
        build_problem(crowded)
    # From a given start configuration: the planners report the start in collision.
    start = tuple(float(v) for v in setup.problem.start)
    crowded = dataclasses.replace(crowded, robot=dataclasses.replace(scene.robot, start=start))
    problem = build_problem(crowded)
    result = plan(problem, "hybrid", seed=0, time_limit=None, settings=bounded_settings(100))
    assert result.status == _core.PlanStatus.INVALID_START
    assert "in collision" in result.message
    assert plan(problem, "dmp").status == _core.PlanStatus.INVALID_START


def test_a_bowl_out_of_reach_ends_with_a_clear_status(setup):
    scene = setup.scene
    far = dataclasses.replace(scene.target, pose=dataclasses.replace(scene.target.pose, xyz=(2.5, 0.0, 0.0)))
    problem = build_problem(dataclasses.replace(scene, target=far))
    settings = bounded_settings(200)
    settings.max_initial_draws = 100
    result = plan(problem, "hybrid", seed=0, time_limit=None, settings=settings)
    assert result.status == _core.PlanStatus.NO_TRANSITION_FOUND
    assert "without IK" in result.message


def lidded(setup):
    """The scene with a lid over the bowl, 15 cm up: no pour can pass."""
    scene = setup.scene
    x, y, _ = scene.target.pose.xyz
    lid = dataclasses.replace(
        scene.obstacles[0],
        name="lid",
        type="box",
        size=(0.6, 0.6, 0.02),
        pose=dataclasses.replace(scene.target.pose, xyz=(x, y, 0.15)),
    )
    return build_problem(dataclasses.replace(scene, obstacles=(*scene.obstacles, lid)))


def test_an_unsolved_scene_names_what_its_draws_met(setup):
    """A lid over the bowl: the statistics and the message name the bodies that stopped the draws."""
    problem = lidded(setup)
    settings = bounded_settings(200)
    settings.max_initial_draws = 200
    result = plan(problem, "hybrid", seed=0, time_limit=None, settings=settings)
    assert result.status == _core.PlanStatus.NO_TRANSITION_FOUND
    stats = result.stats
    for key, rejected in (
        ("start_contacts", stats["transition_in_collision"]),
        ("trace_contacts", stats["rollouts_invalid"]),
    ):
        counts = stats[key]
        assert counts and any(pair[1] == "lid" for pair in counts), counts
        assert [n for *_, n in counts] == sorted((n for *_, n in counts), reverse=True)
        assert 0 < counts[0][2] <= rejected  # each rejected draw counts a pair once
    # The draws whose cup or hand meets the lid are mostly passed over before IK (of eight region
    # samples the sampler takes one that clears); the rollouts that reach the bowl meet it.
    assert stats["trace_contacts"][0][1] == "lid", stats["trace_contacts"]
    first, second, count = stats["trace_contacts"][0]
    assert f"traces cut most often by {first} against {second} ({count})" in result.message
    assert "transitions in collision most often by " in result.message
    # Most rollouts that reach the bowl put the cup in the lid: their coarse trace meets it, and they
    # are rejected before their trace.
    assert 0 < stats["rollouts_invalid_pretrace"] <= stats["rollouts_invalid"]
    assert f"({stats['rollouts_invalid_pretrace']} of them before tracing)" in result.message
    # The message says which limit ended the search.
    assert "passed the score threshold before the iteration limit (200 iterations" in result.message


def test_an_unsolved_scene_says_the_time_limit_stopped_it(setup):
    scene = setup.scene
    far = dataclasses.replace(scene.target, pose=dataclasses.replace(scene.target.pose, xyz=(2.5, 0.0, 0.0)))
    problem = build_problem(dataclasses.replace(scene, target=far))
    result = plan(problem, "hybrid", seed=0, time_limit=0.2, settings=bounded_settings(10**7))
    assert result.status == _core.PlanStatus.NO_TRANSITION_FOUND
    limit = re.compile(r"passed the score threshold before the time limit \(\d+\.\d s; \d+ draws: ")
    assert limit.search(result.message), result.message


def test_without_the_pretrace_every_rollout_is_traced(setup):
    """pretrace_stride = 0 traces every rollout; the draws, chosen before their outcomes, stay the same."""
    problem = lidded(setup)
    stats = {}
    for stride in (0, 8):
        settings = bounded_settings(200)
        settings.max_initial_draws = 200
        settings.sampler.pretrace_stride = stride
        stats[stride] = plan(problem, "hybrid", seed=0, time_limit=None, settings=settings).stats
    assert stats[0]["rollouts_invalid_pretrace"] == 0
    assert stats[8]["rollouts_invalid_pretrace"] > 0
    assert stats[0]["transition_draws"] == stats[8]["transition_draws"]
    assert stats[0]["rollouts_tried"] == stats[8]["rollouts_tried"]
    # Every rollout the pretrace rejects is one whose trace does not deliver (or whose rollout, the
    # trace done, turns out to miss its goal).
    rejected = stats[8]["rollouts_invalid_pretrace"]

    def failed(s):
        return s["rollouts_undelivered"] + s["rollouts_goal_missed"]

    assert failed(stats[0]) >= failed(stats[8]) + rejected
    assert stats[8]["rollouts_accepted"] == stats[0]["rollouts_accepted"] == 0


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("pretrace_stride", -1, "TransitionSamplerSettings.pretrace_stride: expected 0 to 1000, got -1"),
        ("pretrace_stride", 1001, "TransitionSamplerSettings.pretrace_stride: expected 0 to 1000, got 1001"),
    ],
)
def test_pretrace_settings_out_of_range_are_rejected(setup, field, value, message):
    settings = _core.HybridPlannerSettings()
    setattr(settings.sampler, field, value)
    with pytest.raises(ValueError, match=message):
        _core.HybridPlanner(setup.problem, settings)


def test_unknown_method_is_rejected(setup):
    with pytest.raises(ValueError, match="unknown method 'rrt'"):
        plan(setup, "rrt")
    with pytest.raises(ValueError, match="unknown planner 'rrt'; expected one of: dmp, hybrid"):
        _core.plan("rrt", setup.problem)


def test_the_methods_are_the_registered_planners(setup):
    from cmaplan.planning import EXECUTES_FAILURES, METHOD_LABELS, METHODS

    assert METHODS == tuple(name for name, *_ in _core.planners()) == ("dmp", "hybrid")
    assert EXECUTES_FAILURES == {"dmp"}  # the baseline runs whatever it scored; the hybrid's failures do not
    assert METHOD_LABELS == {"dmp": "obstacle-aware DMP", "hybrid": "hybrid planner"}
    # The registry runs the same planner as the class: the same plan for the same seed.
    settings = bounded_settings()
    settings.seed = 3
    by_name = _core.plan("hybrid", setup.problem, settings)
    by_class = _core.HybridPlanner(setup.problem, settings).solve()
    assert by_name.solved and by_class.solved
    np.testing.assert_array_equal(by_name.path, by_class.path)
    baseline = _core.plan("dmp", setup.problem, settings)
    direct = _core.plan_dmp_baseline(setup.problem, settings.sampler, 3, settings.timing)
    assert baseline.status == direct.status
    np.testing.assert_array_equal(baseline.path, direct.path)


@pytest.mark.parametrize("time_limit", [0.0, -1.0, float("nan"), float("inf"), "10", True])
def test_a_time_limit_that_is_no_positive_duration_is_rejected(setup, time_limit):
    with pytest.raises(ValueError, match="expected a finite time limit > 0 s, got"):
        plan(setup, "hybrid", time_limit=time_limit)


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, None])
def test_a_seed_outside_64_bits_is_rejected(setup, seed):
    with pytest.raises(ValueError, match=r"seed: expected an integer in \[0, 2\*\*64 - 1\]"):
        plan(setup, "dmp", seed=seed)


def test_bad_planner_settings_are_rejected():
    with pytest.raises(ValueError, match="never end"):
        _core.HybridPlanner(
            build_problem(cmaplan.load_scene(cmaplan.scene_path("pour_default"))).problem,
            _core.HybridPlannerSettings(time_limit=0.0, max_iterations=0),
        )
    with pytest.raises(ValueError, match="unknown field"):
        _core.HybridPlannerSettings(goal_bais=0.5)


def test_accepted_transitions_are_scored_continuous_and_collision_free(setup):
    settings = bounded_settings()
    result = plan(setup, "hybrid", seed=1, time_limit=None, settings=settings)
    assert result.solved, result.message
    transition = result.transition
    score = transition.score
    assert score.accepted and score.score > settings.sampler.score.gamma
    assert score.completion >= settings.sampler.score.min_completion
    trace = transition.trace
    jumps = np.abs(np.diff(trace, axis=0)).max()
    assert jumps <= settings.sampler.trace.max_joint_jump + 1e-12
    world = setup.problem.world
    assert all(world.is_motion_valid(a, b, 0.01) for a, b in zip(trace[:-1], trace[1:]))
    # The trace follows the rollout: the tool reaches each traced pose.
    for q, pose in zip(trace, transition.poses):
        np.testing.assert_allclose(setup.robot.tool_pose(q)[:3, 3], pose[:3, 3], atol=1e-4)


def test_accepted_rollouts_end_at_their_goal_and_keep_the_cup_upright_away_from_it(setup):
    result = plan(setup, "hybrid", seed=1, time_limit=None, settings=bounded_settings())
    assert result.solved, result.message
    transition, problem = result.transition, setup.problem
    poses, goal = np.asarray(transition.poses), transition.goal
    sampler = _core.TransitionSamplerSettings()
    assert np.linalg.norm(poses[-1][:3, 3] - goal[:3, 3]) <= sampler.goal_position_tolerance + 1e-3
    far = np.linalg.norm(poses[:, :2, 3] - goal[:2, 3], axis=1) > problem.spill_radius
    tilt = np.arccos(np.clip(poses[:, 2, 2], -1.0, 1.0))
    assert far.any() and np.all(tilt[far] <= problem.spill_tilt + 1e-9)
    # The goal keeps the demonstration's offset before the bowl's axis, toward the transition.
    bowl = setup.scene.target.pose.matrix()[:3, 3]
    offset = np.linalg.norm(goal[:2, 3] - bowl[:2])
    assert problem.goal_approach_offset > 0.04
    assert abs(offset - problem.goal_approach_offset) <= 0.03 * np.sqrt(2) + 1e-9
    toward_start = poses[0][:2, 3] - bowl[:2]
    assert np.dot(goal[:2, 3] - bowl[:2], toward_start) > 0


def test_the_baseline_reports_a_spilling_dmp_and_still_executes_it():
    scene = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    free = dataclasses.replace(scene, obstacles=())  # nothing in the way: the traced motion is free
    setup = build_problem(free)
    assert plan(setup, "dmp", seed=0).stats["rollouts_spilling"] == 0
    task = setup.task
    strict = dataclasses.replace(task, spill=dataclasses.replace(task.spill, tilt=0.02))  # any lean spills
    result = plan(build_problem(free, task=strict), "dmp", seed=0)
    assert result.status.label == "dmp_failed"
    assert "before it is over the target" in result.message
    assert result.stats["rollouts_spilling"] == 1
    assert len(result.trajectory) > 1  # traced all the same: the baseline executes what it has


def test_rollouts_short_of_their_goal_are_rejected(setup):
    settings = bounded_settings(200)
    settings.sampler.goal_position_tolerance = 1e-9  # no rollout ends exactly on its goal
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=settings)
    assert not result.solved
    assert result.stats["rollouts_accepted"] == 0 and result.stats["rollouts_goal_missed"] > 0
    with pytest.raises(ValueError, match="goal_position_tolerance"):
        bad = _core.HybridPlannerSettings()
        bad.sampler.goal_position_tolerance = 0.0
        plan(setup, "hybrid", seed=0, settings=bad)


def test_seeded_success_rate_on_the_shipped_scene(setup):
    solved = sum(
        plan(setup, "hybrid", seed=seed, time_limit=None, settings=bounded_settings()).solved
        for seed in range(10)
    )
    assert solved >= 9


def test_ctrl_c_stops_a_running_plan(tmp_path):
    """SIGINT during solve() ends the search and raises KeyboardInterrupt in the caller."""
    from interrupt import interrupted

    body = (
        "import dataclasses, sys, cmaplan\n"
        "from cmaplan import _core\n"
        "from cmaplan.planning import build_problem, plan\n"
        "scene = cmaplan.load_scene(cmaplan.scene_path('pour_default'))\n"
        "far = dataclasses.replace(\n"
        "    scene.target, pose=dataclasses.replace(scene.target.pose, xyz=(2.5, 0.0, 0.0))\n"
        ")\n"
        "setup = build_problem(dataclasses.replace(scene, target=far))\n"
        "settings = _core.HybridPlannerSettings(time_limit=0.0, max_iterations=10**9)\n"
        "try:\n"  # the signal may arrive as soon as 'planning' is out: inside the try
        "    print('planning', flush=True)\n"
        "    plan(setup, 'hybrid', time_limit=None, settings=settings)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(7)\n"
    )
    # An unbounded search: only the interrupt can end it.
    returncode, out = interrupted(tmp_path / "long_plan.py", body, "planning", timeout=120)
    assert returncode == 7
    assert "interrupted" in out


def test_trees_grown_from_the_transitions_connect_to_the_start(setup):
    # Without goal bias the start's tree reaches a transition only by connecting to a tree grown
    # from it: the plan must come through that bidirectional step, and hold up to the validator.
    settings = bounded_settings(4000)
    settings.goal_bias = 0.0
    result = plan(setup, "hybrid", seed=2, time_limit=None, settings=settings)
    assert result.solved, result.message
    assert result.stats["connected"] and result.stats["transition_tree_nodes"] > 0
    np.testing.assert_allclose(result.path[result.handover], result.transition.q, atol=1e-9)
    report = _core.validate_trajectory(
        setup.problem.world,
        result.trajectory,
        _core.ValidationSettings(
            upright_begin=0, upright_end=result.trajectory_handover + 1, upright_tolerance=0.05
        ),
    )
    assert report.valid, report.summary()
    again = plan(setup, "hybrid", seed=2, time_limit=None, settings=settings)
    np.testing.assert_array_equal(again.path, result.path)  # same seed, same plan
    settings.connect_transitions = False
    alone = plan(setup, "hybrid", seed=2, time_limit=None, settings=settings)
    assert not alone.solved and alone.stats["transition_tree_nodes"] == 0


def test_a_transition_whose_first_ik_solution_collides_tries_others():
    scene = generate_scenes("hard", 1, 9091, family="wall")[0]
    setup = build_problem(scene)
    counts = {}
    for steps, retries in ((0, 0), (0, 2), (2, 0)):
        settings = default_planner_settings(setup.task)
        settings.max_iterations = 300
        sampler = settings.sampler
        sampler.self_motion_steps = steps
        sampler.collision_retries = retries
        settings.sampler = sampler
        result = plan(setup, "hybrid", seed=3, time_limit=None, settings=settings)
        counts[steps, retries] = result.stats
    assert counts[0, 0]["transition_other_solutions"] == counts[0, 0]["transition_self_motion"] == 0
    assert counts[0, 2]["transition_other_solutions"] > 0  # from random seeds
    assert counts[2, 0]["transition_self_motion"] > 0  # the same hand pose, the elbow swung
    assert counts[2, 0]["transition_other_solutions"] == 0
    # Neither rescues more than the draws whose first solution collided.
    for stats in counts.values():
        rescued = stats["transition_other_solutions"] + stats["transition_self_motion"]
        assert rescued <= stats["transition_draws"] - stats["transition_no_ik"]
    with pytest.raises(ValueError, match="self_motion_step"):
        settings = default_planner_settings(setup.task)
        settings.sampler.self_motion_step = 0.0
        plan(setup, "hybrid", seed=3, time_limit=None, settings=settings)
    with pytest.raises(ValueError, match="collision_retries"):
        settings = default_planner_settings(setup.task)
        settings.sampler.collision_retries = -1
        plan(setup, "hybrid", seed=3, time_limit=1.0, settings=settings)


def test_the_sampler_learns_where_rollouts_fail_the_action():
    """Behind a wall most rollouts spill or do not deliver, and how often depends on where they start
    about the bowl: ranking the region draws by their place's record (learn_action) leaves fewer
    of them to fail so, on the same scene, seed and iterations."""
    scene = generate_scenes("hard", 9, 9091, family="wall")[8]
    setup = build_problem(scene)
    failed = {}
    for learn in (False, True):
        settings = default_planner_settings(setup.task)
        settings.max_iterations = 2000
        settings.threads = 1
        settings.sampler.learn_action = learn
        stats = plan(setup, "hybrid", seed=3, time_limit=None, settings=settings).stats
        failures = ("rollouts_spilling", "rollouts_goal_missed", "rollouts_undelivered")
        failed[learn] = sum(stats[k] for k in failures)
        assert stats["rollouts_tried"] > 500
    assert failed[True] <= 0.9 * failed[False], failed


def test_the_papers_configuration_differs_from_the_defaults_where_the_paper_does_and_plans():
    from cmaplan.planning import paper_planner_settings

    setup = build_problem(cmaplan.load_scene(cmaplan.scene_path("pour_default")))
    paper, ours = paper_planner_settings(setup.task), default_planner_settings(setup.task)
    assert (paper.goal_bias, paper.weighted_goal_bias, paper.connect_transitions) == (0.5, False, False)
    assert (ours.weighted_goal_bias, ours.connect_transitions) == (True, True)
    assert (paper.sampler.reach_candidates, paper.sampler.collision_retries) == (1, 0)
    assert (paper.sampler.self_motion_steps, paper.sampler.trace.null_space_steps) == (0, 0)
    assert ours.sampler.trace.null_space_steps > 0
    assert paper.sampler.potential_scales == [1.0] and len(ours.sampler.potential_scales) > 1
    assert not paper.sampler.relative_similarity and ours.sampler.relative_similarity
    assert paper.constrained == ours.constrained and paper.sampler.score.gamma == ours.sampler.score.gamma
    paper.max_iterations = 3000
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=paper)
    assert result.solved, result.message
    assert result.stats["transition_tree_nodes"] == 0  # no trees from the transitions


def test_the_plan_is_the_same_on_any_number_of_threads():
    """Each transition draw has its own random stream and the planner takes their outcomes in order,
    so threads change the speed only: the same path and the same counts on 1, 2 and 3 threads."""
    scene = generate_scenes("hard", 1, 9091, family="wall")[0]
    setup = build_problem(scene)
    results = []
    for threads in (1, 2, 3):
        settings = default_planner_settings(setup.task)
        settings.threads = threads
        settings.max_iterations = 3000
        results.append(plan(setup, "hybrid", seed=5, time_limit=None, settings=settings))
    first = results[0]
    assert first.solved, first.message
    counts = [k for k in first.stats if k.startswith(("transition", "rollouts")) or k == "iterations"]
    assert first.stats["transition_draws"] > 10  # the draws ran ahead on the other threads
    for other in results[1:]:
        assert other.solved, other.message
        np.testing.assert_array_equal(other.path, first.path)
        assert {k: other.stats[k] for k in counts} == {k: first.stats[k] for k in counts}


def test_planner_threads_default_to_the_machines_cores():
    import os

    assert _core.planner_threads(_core.HybridPlannerSettings()) == os.cpu_count()
    assert _core.planner_threads(_core.HybridPlannerSettings(threads=3)) == 3


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"threads": -1}, r"HybridPlannerSettings.threads: expected 0 \(one per core\) to 256, got -1"),
        ({"threads": 257}, r"HybridPlannerSettings.threads: expected 0 \(one per core\) to 256, got 257"),
    ],
)
def test_thread_counts_out_of_range_are_rejected(setup, change, message):
    with pytest.raises(ValueError, match=message):
        _core.HybridPlanner(setup.problem, _core.HybridPlannerSettings(**change))


def test_draws_ahead_out_of_range_is_rejected(setup):
    settings = _core.HybridPlannerSettings()
    sampler = settings.sampler
    sampler.draws_ahead = 0
    settings.sampler = sampler
    with pytest.raises(ValueError, match="TransitionSamplerSettings.draws_ahead: expected 1 to 1024, got 0"):
        _core.HybridPlanner(setup.problem, settings)


def test_ik_from_nearby_solutions_fails_less_often_than_from_the_start():
    """Region draws seeded with an earlier draw's collision-free solution near them find IK more often
    than from the start (over four hard canopy scenes; deterministic under the iteration limit)."""
    counts = {0.0: [0, 0], 0.3: [0, 0]}
    for scene in generate_scenes("hard", 4, 9091, family="canopy"):
        setup = build_problem(scene)
        for distance, count in counts.items():
            settings = default_planner_settings(setup.task)
            settings.threads = 1
            settings.max_iterations = 300
            sampler = settings.sampler
            sampler.ik_seed_distance = distance
            settings.sampler = sampler
            stats = plan(setup, "hybrid", seed=2, time_limit=None, settings=settings).stats
            count[0] += stats["transition_no_ik"]
            count[1] += stats["transition_draws"]
    rates = {distance: no_ik / draws for distance, (no_ik, draws) in counts.items()}
    assert rates[0.3] < 0.9 * rates[0.0], rates  # measured: 0.169 against 0.209


@pytest.mark.parametrize("scale", [1.0, 0.25, 0.0])
def test_a_draw_rolls_out_in_the_obstacle_field_scaled_by_its_potential_scale(scale):
    """An accepted transition's DMP motion is the rollout in the scene's obstacle field with its gains
    times the draw's potential scale (0: the DMP alone), not in the field of any other scale."""
    scene = generate_scenes("medium", 1, 9091)[0]
    setup = build_problem(scene)
    settings = default_planner_settings(setup.task)
    settings.threads = 1
    settings.max_iterations = 20000
    sampler = settings.sampler
    sampler.potential_scales = [scale]
    settings.sampler = sampler
    result = plan(setup, "hybrid", seed=3, time_limit=None, settings=settings)
    assert result.solved, result.message
    transition = result.transition
    problem = setup.problem
    dmp = problem.dmp
    dmp.configure(start=problem.robot.tool_pose(transition.q), goal=transition.goal)
    times = np.asarray(transition.times)

    def rollout(s: float) -> np.ndarray:
        field = _core.ObstaclePotentialSettings()
        field.static_gain *= s
        field.dynamic_gain *= s
        t, poses = dmp.rollout(obstacle_potential(scene, field), problem.control_points)
        index = np.searchsorted(t, times - 1e-9)
        assert np.allclose(t[index], times, atol=1e-12)
        return poses[index]

    def gap(s: float) -> float:  # the largest distance between the transition's poses and that rollout's [m]
        offsets = rollout(s)[:, :3, 3] - np.asarray(transition.poses)[:, :3, 3]
        return float(np.max(np.linalg.norm(offsets, axis=1)))

    assert gap(scale) < 1e-9, gap(scale)
    for other in {1.0, 0.25, 0.0} - {scale}:
        assert gap(other) > 1e-4, other


def test_the_draws_take_the_potential_scales_in_turn_and_count_each():
    """Draws alternate between the scales; each scale's rollouts and traced rollouts are counted. A
    field a hundred times too strong throws the tool off its course: its rollouts are rarely traced."""
    setup = build_problem(generate_scenes("medium", 1, 9091)[0])
    settings = default_planner_settings(setup.task)
    settings.threads = 1
    settings.max_iterations = 3000
    settings.initial_transitions = 10**6  # collect transitions for max_initial_draws draws first
    settings.max_initial_draws = 1500
    sampler = settings.sampler
    sampler.potential_scales = [1.0, 100.0]
    settings.sampler = sampler
    stats = plan(setup, "hybrid", seed=3, time_limit=None, settings=settings).stats
    rolled, traced = stats["rollouts_per_scale"], stats["traced_per_scale"]
    assert sum(rolled) == stats["rollouts_tried"]
    assert 0.8 < rolled[1] / rolled[0] < 1.25, rolled  # measured: 619 against 607
    assert all(0 <= t <= r for t, r in zip(traced, rolled))
    assert traced[1] < 0.2 * traced[0], traced  # 0 against 153


@pytest.mark.parametrize(
    "scales, message",
    [
        ([], "potential_scales: expected 1 to 16 scales, got 0"),
        ([1.0] * 17, "potential_scales: expected 1 to 16 scales, got 17"),
        ([1.0, -0.5], r"potential_scales\[1\]: expected a finite scale 0 to 100, got -0.5"),
        ([float("nan")], r"potential_scales\[0\]: expected a finite scale 0 to 100, got nan"),
        ([101.0], r"potential_scales\[0\]: expected a finite scale 0 to 100, got 101"),
    ],
)
def test_potential_scales_out_of_range_are_rejected(setup, scales, message):
    settings = _core.HybridPlannerSettings()
    sampler = settings.sampler
    sampler.potential_scales = scales
    settings.sampler = sampler
    with pytest.raises(ValueError, match="TransitionSamplerSettings." + message):
        _core.HybridPlanner(setup.problem, settings)


def test_a_negative_ik_seed_distance_is_rejected(setup):
    settings = _core.HybridPlannerSettings()
    sampler = settings.sampler
    sampler.ik_seed_distance = -0.1
    settings.sampler = sampler
    with pytest.raises(ValueError, match="ik_seed_distance: expected a finite distance >= 0, got -0.1"):
        _core.HybridPlanner(setup.problem, settings)


@pytest.mark.parametrize("release", [-0.1, float("nan")])
def test_a_trace_clearance_release_that_is_no_angle_is_rejected(setup, release):
    settings = _core.HybridPlannerSettings()
    settings.sampler.trace_clearance_release = release
    with pytest.raises(ValueError, match="trace_clearance_release: expected a finite angle >= 0 rad"):
        _core.HybridPlanner(setup.problem, settings)
