"""Time parameterisation, retiming, concatenation and the trajectory validator from Python, with the
finite differences recomputed in NumPy."""

from __future__ import annotations

import cmaplan
import numpy as np
import pytest

HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def offset(*d: float) -> np.ndarray:
    q = HOME.copy()
    q[: len(d)] += d
    return q


@pytest.fixture(scope="module")
def panda() -> cmaplan.RobotModel:
    return cmaplan.RobotModel.builtin("panda")


@pytest.fixture(scope="module")
def empty_world(panda: cmaplan.RobotModel) -> cmaplan.CollisionWorld:
    return cmaplan.CollisionWorld(panda)


def finite_differences(times: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reference: interval velocities (n-1, dof) and sample accelerations (n, dof), rest at both ends."""
    h = np.diff(times)
    v = np.diff(q, axis=0) / h[:, None]
    padded = np.vstack([np.zeros(q.shape[1]), v, np.zeros(q.shape[1])])
    span = np.concatenate([[0.0], h, [0.0]])
    a = 2 * np.diff(padded, axis=0) / (span[:-1] + span[1:])[:, None]
    return v, a


def assert_within_limits(traj: cmaplan.JointTrajectory, vmax: np.ndarray, amax: np.ndarray) -> None:
    v, a = finite_differences(traj.times, traj.positions)
    assert np.all(np.diff(traj.times) > 0)
    assert np.all(np.abs(v) <= vmax * (1 + 1e-9))
    assert np.all(np.abs(a) <= amax * (1 + 1e-9))


def test_random_paths_respect_the_limits_and_pass_through_the_waypoints(panda: cmaplan.RobotModel) -> None:
    rng = np.random.default_rng(7)
    lo, hi = panda.lower_limits, panda.upper_limits
    for trial in range(20):
        path = lo + rng.uniform(0.15, 0.85, size=(2 + trial % 5, 7)) * (hi - lo)
        path = np.vstack(
            [path[:1], (path[0] + path[1]) / 2, path[1:], path[-2]]
        )  # collinear, then a reversal
        settings = cmaplan.TimingSettings(velocity_scale=0.3 + 0.7 * (trial % 2), acceleration_scale=0.5)
        traj = cmaplan.time_parameterize_path(panda, path, settings)
        vmax, amax = cmaplan.effective_limits(panda, settings.velocity_scale, settings.acceleration_scale)
        assert traj.times[0] == 0.0
        assert_within_limits(traj, vmax, amax)
        assert np.abs(np.diff(traj.positions, axis=0)).max() <= settings.resolution * (1 + 1e-12)
        # Every waypoint is a sample, in order.
        k = 0
        for w in path:
            while np.abs(traj.positions[k] - w).max() > 1e-12:
                k += 1
        # The C++ finite differences agree with the NumPy reference.
        v, a = finite_differences(traj.times, traj.positions)
        np.testing.assert_allclose(traj.velocities(), v, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(traj.accelerations(), a, rtol=1e-12, atol=1e-9)


def test_straight_motion_takes_about_the_bang_coast_bang_time(panda: cmaplan.RobotModel) -> None:
    vmax, amax = cmaplan.effective_limits(panda)
    traj = cmaplan.time_parameterize_path(
        panda, [HOME, offset(2.0)], cmaplan.TimingSettings(resolution=0.002)
    )
    optimum = 2.0 / vmax[0] + vmax[0] / amax[0]
    assert 0.97 * optimum < traj.duration < 1.03 * optimum
    v = traj.velocities()
    assert np.abs(v[0]).max() < 0.1 * vmax[0] and np.abs(v[-1]).max() < 0.1 * vmax[0]  # at rest at both ends


def test_a_reversal_is_passed_nearly_at_rest(panda: cmaplan.RobotModel) -> None:
    traj = cmaplan.time_parameterize_path(panda, [HOME, offset(1.5), HOME])
    turn = int(np.argmax(np.all(np.abs(traj.positions - offset(1.5)) < 1e-12, axis=1)))
    v = traj.velocities()
    vmax = cmaplan.effective_limits(panda)[0][0]
    assert 0 < v[turn - 1, 0] < 0.25 * vmax
    assert -0.25 * vmax < v[turn, 0] < 0


def test_sampling_interpolates_linearly(panda: cmaplan.RobotModel) -> None:
    traj = cmaplan.JointTrajectory([1.0, 2.0, 4.0], [[0.0, 0.0], [1.0, 2.0], [1.0, 0.0]])
    assert len(traj) == 3 and traj.dof == 2 and traj.duration == 3.0
    np.testing.assert_allclose(traj.sample(1.5), [0.5, 1.0])
    np.testing.assert_allclose(traj.sample(np.array([0.0, 3.0, 9.0])), [[0, 0], [1, 1], [1, 0]])
    np.testing.assert_allclose(traj.sample(np.float64(2.0)), [1.0, 2.0])
    with pytest.raises(ValueError, match="NaN"):
        traj.sample(float("nan"))


def test_retiming_keeps_a_slow_profile_and_stretches_a_fast_one(panda: cmaplan.RobotModel) -> None:
    u = np.linspace(0.0, 1.0, 150)
    s = 10 * u**3 - 15 * u**4 + 6 * u**5
    positions = (
        HOME + np.outer(s, [0.8, 0.0, -0.6, 0.3, 0.0, 0.4, 0.0]) + 0.3 * np.outer(np.sin(3 * s), np.eye(7)[1])
    )
    slow = cmaplan.retime_timed_path(panda, 6.0 * u, positions)
    np.testing.assert_array_equal(slow.times, 6.0 * u)
    np.testing.assert_array_equal(slow.positions, positions)

    fast = cmaplan.retime_timed_path(panda, 0.2 * u, positions)
    np.testing.assert_array_equal(fast.positions, positions)
    assert np.all(np.diff(fast.times) >= np.diff(0.2 * u) * (1 - 1e-12))
    assert fast.duration > 0.4
    assert_within_limits(fast, *cmaplan.effective_limits(panda))

    # A rollout that ends moving is braked on its last samples.
    cut = cmaplan.retime_timed_path(panda, 0.6 * u[:100], positions[:100])
    assert_within_limits(cut, *cmaplan.effective_limits(panda))


def test_concatenation(panda: cmaplan.RobotModel) -> None:
    a = cmaplan.time_parameterize_path(panda, [HOME, offset(0.5)])
    b = cmaplan.time_parameterize_path(panda, [offset(0.5), offset(0.5, 0.3)])
    ab = cmaplan.concatenate_trajectories(a, b)
    assert len(ab) == len(a) + len(b) - 1
    assert ab.duration == pytest.approx(a.duration + b.duration)
    assert_within_limits(ab, *cmaplan.effective_limits(panda))
    with pytest.raises(ValueError, match="expected b to start where a ends"):
        cmaplan.concatenate_trajectories(b, a)


def test_bad_input_is_explained(panda: cmaplan.RobotModel) -> None:
    with pytest.raises(ValueError, match=r"waypoints: expected shape \(m, 7\), got shape \(2, 6\)"):
        cmaplan.time_parameterize_path(panda, np.zeros((2, 6)))
    with pytest.raises(ValueError, match="waypoints: expected finite values"):
        cmaplan.time_parameterize_path(panda, [HOME, np.full(7, np.nan)])
    with pytest.raises(ValueError, match="at least one waypoint"):
        cmaplan.time_parameterize_path(panda, np.zeros((0, 7)))
    with pytest.raises(ValueError, match=r"velocity_scale: expected a value in \(0, 1\], got 2"):
        cmaplan.time_parameterize_path(panda, [HOME], cmaplan.TimingSettings(velocity_scale=2.0))
    with pytest.raises(ValueError, match="resolution: expected a finite joint step > 0"):
        cmaplan.time_parameterize_path(panda, [HOME], cmaplan.TimingSettings(resolution=-1.0))
    with pytest.raises(ValueError, match="unknown field 'speed'"):
        cmaplan.TimingSettings(speed=1.0)
    with pytest.raises(ValueError, match=r"positions: expected shape \(3, 7\), got shape \(2, 7\)"):
        cmaplan.retime_timed_path(panda, [0.0, 1.0, 2.0], [HOME, HOME])
    with pytest.raises(
        ValueError, match=r"strictly increasing times, got times\[2\] = 1 after times\[1\] = 1"
    ):
        cmaplan.retime_timed_path(panda, [0.0, 1.0, 1.0], [HOME, offset(0.1), offset(0.2)])
    with pytest.raises(ValueError, match=r"positions: expected shape \(n, dof\) with n = len\(times\) = 2"):
        cmaplan.JointTrajectory([0.0, 1.0], np.zeros((3, 7)))


def test_validator_accepts_a_clean_trajectory(
    empty_world: cmaplan.CollisionWorld, panda: cmaplan.RobotModel
) -> None:
    traj = cmaplan.time_parameterize_path(panda, [HOME, offset(0.5, 0.2, 0.0, 0.3), offset(-0.3, 0.1)])
    report = cmaplan.validate_trajectory(empty_world, traj)
    assert report and report.valid and report.problems == [] and str(report) == "valid"


def test_validator_names_collisions(panda: cmaplan.RobotModel) -> None:
    world = cmaplan.CollisionWorld(panda)
    hand = panda.tool_pose(offset(0.4))[:3, 3]
    pose = np.eye(4)
    pose[:3, 3] = hand
    world.add_box("cereal_box", [0.05, 0.05, 0.05], pose)
    report = cmaplan.validate_trajectory(world, cmaplan.time_parameterize_path(panda, [HOME, offset(0.8)]))
    assert not report
    assert any(
        p.startswith("sample ") and "in collision (" in p and "cereal_box)" in p for p in report.problems
    )

    # An edge between two free samples that passes through a small obstacle.
    world.remove_obstacle("cereal_box")
    pose[:3, 3] = panda.tool_pose(offset(0.8))[:3, 3]
    world.add_sphere("post", 0.02, pose)
    coarse = cmaplan.JointTrajectory([0.0, 8.0], [HOME, offset(1.6)])
    report = cmaplan.validate_trajectory(world, coarse, cmaplan.ValidationSettings(max_joint_step=2.0))
    assert report.problem_count == 1, report.summary()
    assert report.problems[0].startswith("edge 0-1: in collision (") and "post) at " in report.problems[0]


def test_validator_names_limits_jumps_speed_and_tilt(
    empty_world: cmaplan.CollisionWorld, panda: cmaplan.RobotModel
) -> None:
    beyond = cmaplan.time_parameterize_path(panda, [HOME, offset(0, 0, 0, 2.456)])
    assert any(
        "joint panda_joint4 at 0.1 rad beyond its limits [" in p
        for p in cmaplan.validate_trajectory(empty_world, beyond).problems
    )

    jump = cmaplan.JointTrajectory([0.0, 5.0], [HOME, offset(0.5)])
    assert cmaplan.validate_trajectory(empty_world, jump).problems == [
        "edge 0-1: joint panda_joint1 jumps 0.5 rad (max 0.3)"
    ]

    traj = cmaplan.time_parameterize_path(panda, [HOME, offset(1.0, 0.4)])
    rushed = cmaplan.JointTrajectory(0.5 * traj.times, traj.positions)
    problems = cmaplan.validate_trajectory(empty_world, rushed).problems
    assert any("joint panda_joint1 velocity" in p and "rad/s exceeds 2.175" in p for p in problems)
    assert any("rad/s^2 exceeds" in p for p in problems)

    tilt = cmaplan.time_parameterize_path(panda, [HOME, offset(0, 0, 0, 0, 0, 0.4)])
    settings = cmaplan.ValidationSettings(upright_axis=[0.0, 0.0, -1.0], upright_end=len(tilt))
    problems = cmaplan.validate_trajectory(empty_world, tilt, settings).problems
    assert problems and all("tool tilted" in p and "rad from vertical (tolerance 0.1)" in p for p in problems)
    assert problems[-1].startswith(f"sample {len(tilt) - 1}: tool tilted 0.4")


def test_validator_reports_malformed_trajectories_and_rejects_bad_settings(
    empty_world: cmaplan.CollisionWorld,
) -> None:
    nan = cmaplan.JointTrajectory([0.0, 1.0], [HOME, np.full(7, np.nan)])
    assert cmaplan.validate_trajectory(empty_world, nan).problems == [
        "sample 1: position is not finite (NaN or infinity)"
    ]
    backwards = cmaplan.JointTrajectory([1.0, 0.5], [HOME, offset(0.1)])
    assert cmaplan.validate_trajectory(empty_world, backwards).problems == [
        "sample 1: time 0.5 does not increase after 1"
    ]
    wrong_dof = cmaplan.JointTrajectory([0.0], [np.zeros(6)])
    assert cmaplan.validate_trajectory(empty_world, wrong_dof).problems == [
        "sample 0: expected 7 joint values, got 6"
    ]

    many = cmaplan.JointTrajectory(np.arange(41.0), [offset(0.4 * (k % 2)) for k in range(41)])
    report = cmaplan.validate_trajectory(empty_world, many, cmaplan.ValidationSettings(check_dynamics=False))
    assert report.problem_count == 40 and len(report.problems) == 20
    assert report.summary().endswith("... and 20 more")

    good = cmaplan.JointTrajectory([0.0], [HOME])
    with pytest.raises(
        ValueError, match="ValidationSettings.resolution: expected a finite joint step > 0, got 0"
    ):
        cmaplan.validate_trajectory(empty_world, good, cmaplan.ValidationSettings(resolution=0.0))
    with pytest.raises(ValueError, match="velocity_tolerance: expected a finite factor >= 1, got 0.5"):
        cmaplan.validate_trajectory(empty_world, good, cmaplan.ValidationSettings(velocity_tolerance=0.5))
    with pytest.raises(ValueError, match="upright_end: expected at most the trajectory's 1 samples, got 5"):
        cmaplan.validate_trajectory(empty_world, good, cmaplan.ValidationSettings(upright_end=5))
    with pytest.raises(ValueError, match="unknown field 'tolerance'"):
        cmaplan.ValidationSettings(tolerance=1.0)
