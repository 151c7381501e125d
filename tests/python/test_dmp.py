"""Bindings of the obstacle-aware Cartesian DMP, checked against NumPy references of the equations."""

from __future__ import annotations

import cmaplan
import numpy as np
import pytest


def minimum_jerk(u: np.ndarray) -> np.ndarray:
    return u**3 * (10 - 15 * u + 6 * u**2)


def rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def pose(rotation: np.ndarray, translation) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = translation
    return out


def pouring_demo(n: int = 201, duration: float = 2.0, lift: float = 0.12):
    """Minimum-jerk transfer with a lift; the cup tilts 100 degrees about x with the same timing."""
    u = np.linspace(0, 1, n)
    sigma = minimum_jerk(u)
    p0, p1 = np.array([0.4, -0.2, 0.25]), np.array([0.6, 0.2, 0.35])
    positions = p0 + sigma[:, None] * (p1 - p0)
    positions[:, 2] += lift * np.sin(np.pi * sigma)
    poses = np.array([pose(rot_x(np.radians(100) * s), p) for s, p in zip(sigma, positions)])
    return u * duration, poses


@pytest.fixture
def dmp():
    t, poses = pouring_demo()
    d = cmaplan.CartesianDmp()
    d.imitate(t, poses)
    return d


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1)))


def test_template_rollout_reproduces_the_demonstration(dmp):
    t_demo, demo = pouring_demo()
    t, poses = dmp.template_rollout()
    assert t.shape == (201,) and poses.shape == (201, 4, 4)
    np.testing.assert_allclose(t, t_demo, atol=1e-12)
    assert np.max(np.linalg.norm(poses[:, :3, 3] - demo[:, :3, 3], axis=1)) < 0.01
    assert max(rotation_angle(a[:3, :3], b[:3, :3]) for a, b in zip(poses, demo)) < 0.02
    assert np.linalg.norm(poses[-1, :3, 3] - demo[-1, :3, 3]) < 1e-3
    # The template ignores configure().
    dmp.configure(start=demo[0], goal=pose(np.eye(3), [0.9, 0.0, 0.3]))
    np.testing.assert_array_equal(dmp.template_rollout()[1], poses)


def test_z_rotation_reproduces_a_rotated_task():
    t, demo = pouring_demo()
    d = cmaplan.CartesianDmp(cmaplan.DmpSettings(generalisation=cmaplan.Generalisation.Z_ROTATION_DILATATION))
    d.imitate(t, demo)
    motion = pose(rot_z(np.pi / 2), [0.2, 0.1, 0.0])
    expected = motion @ demo
    d.configure(start=expected[0], goal=expected[-1])
    _, poses = d.rollout()
    assert np.max(np.linalg.norm(poses[:, :3, 3] - expected[:, :3, 3], axis=1)) < 0.01
    np.testing.assert_allclose(d.forcing_map, rot_z(np.pi / 2), atol=1e-12)


@pytest.mark.parametrize("scale", [0.5, 2.0])
def test_dilatation_scales_the_path(dmp, scale):
    _, demo = pouring_demo()
    x0 = demo[0, :3, 3]
    goal = demo[-1].copy()
    goal[:3, 3] = x0 + scale * (goal[:3, 3] - x0)
    dmp.configure(start=demo[0], goal=goal)
    _, poses = dmp.rollout()
    expected = x0 + scale * (demo[:, :3, 3] - x0)
    assert np.max(np.linalg.norm(poses[:, :3, 3] - expected, axis=1)) < 0.01 * scale
    assert np.linalg.norm(poses[-1, :3, 3] - goal[:3, 3]) < 1e-3


def straight_dmp(settle_time: float = 1.0):
    t, demo = pouring_demo(lift=0.0)
    d = cmaplan.CartesianDmp(cmaplan.DmpSettings(settle_time=settle_time))
    d.imitate(t, demo)
    return d, demo


CONTROL_POINTS = np.array([[0, 0, 0], [0, 0, 0.04], [0.03, 0, 0.07]])


def test_box_on_the_path_is_avoided_by_every_control_point():
    d, demo = straight_dmp()
    middle = 0.5 * (demo[0, :3, 3] + demo[-1, :3, 3])
    obstacles = [("box", (0.06, 0.06, 0.06), pose(rot_z(0.3), middle))]
    potential = cmaplan.ObstaclePotential(obstacles)
    _, free = d.rollout()
    assert potential.min_isopotential(free[:, :3, 3]).min() < 0  # the free path goes through the box
    for given in (obstacles, potential):
        _, poses = d.rollout(given, CONTROL_POINTS)
        points = np.einsum("mij,kj->mki", poses[:, :3, :3], CONTROL_POINTS) + poses[:, None, :3, 3]
        assert potential.min_isopotential(points.reshape(-1, 3)).min() > 0
        assert np.linalg.norm(poses[-1, :3, 3] - demo[-1, :3, 3]) < 1e-3


def test_scene_types_feed_the_potential():
    d, demo = straight_dmp()
    middle = 0.5 * (demo[0, :3, 3] + demo[-1, :3, 3])
    by_tuple = d.rollout([("cylinder", (0.03, 0.2), pose(np.eye(3), middle))], CONTROL_POINTS)[1]
    shape = cmaplan.CollisionShape.cylinder(0.03, 0.2)
    by_shape = d.rollout([(shape, pose(np.eye(3), middle))], CONTROL_POINTS)[1]
    np.testing.assert_array_equal(by_tuple, by_shape)
    world = cmaplan.CollisionWorld(
        cmaplan.RobotModel.builtin("panda"), cmaplan.CollisionSettings(self_collision_samples=0)
    )
    world.add_obstacle("post", shape, pose(np.eye(3), middle))
    np.testing.assert_array_equal(d.rollout(world, CONTROL_POINTS)[1], by_tuple)
    assert len(cmaplan.ObstaclePotential(world)) == 1


def test_rollout_detailed_keeps_unit_sign_continuous_quaternions(dmp):
    _, demo = pouring_demo()
    dmp.configure(start=pose(rot_z(2.0), [0.3, 0.3, 0.2]), goal=demo[-1])
    r = dmp.rollout_detailed([("sphere", 0.05, pose(np.eye(3), [0.45, 0.25, 0.35]))])
    q = r.quaternions
    assert q.shape == (len(r), 4)
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1)) < 1e-9
    assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0)
    assert r.linear_velocities.shape == (len(r), 3) and r.angular_velocities.shape == (len(r), 3)
    # Velocities are the derivatives of the poses (semi-implicit Euler: x_{k+1} = x_k + dt v_{k+1}).
    dt = r.times[1] - r.times[0]
    np.testing.assert_allclose(np.diff(r.poses[:, :3, 3], axis=0) / dt, r.linear_velocities[1:], atol=1e-9)


def test_same_input_same_rollout(dmp):
    obstacles = [("box", (0.1, 0.1, 0.1), pose(np.eye(3), [0.5, 0.0, 0.32]))]
    a = dmp.rollout(obstacles, CONTROL_POINTS)[1]
    b = dmp.rollout(obstacles, CONTROL_POINTS)[1]
    np.testing.assert_array_equal(a, b)


# ---- NumPy references of the potentials -------------------------------------------------------


def reference_isopotential(x, frame, semi_axes, exponents):
    y = frame[:3, :3].T @ (x - frame[:3, 3])
    return float(np.sum((y / semi_axes) ** exponents) - 1)


def reference_gradient(x, frame, semi_axes, exponents):
    y = frame[:3, :3].T @ (x - frame[:3, 3])
    return frame[:3, :3] @ (exponents * y ** (exponents - 1) / semi_axes**exponents)


def test_rotated_box_superquadric_matches_the_formula():
    frame = pose(rot_z(0.7) @ rot_x(0.3), [0.1, -0.2, 0.3])
    settings = cmaplan.ObstaclePotentialSettings(margin=0.01, box_exponents=[4, 4, 6])
    potential = cmaplan.ObstaclePotential([("box", (0.2, 0.1, 0.06), frame)], settings)
    sq = potential.superquadrics[0]
    np.testing.assert_array_equal(sq.exponents, [4, 4, 6])
    h = np.array([0.11, 0.06, 0.04])  # half extents + margin
    u = (1 / np.array([4, 4, 6])) / np.sum(1 / np.array([4, 4, 6]))
    np.testing.assert_allclose(sq.semi_axes, h * u ** (-1 / np.array([4, 4, 6])), rtol=1e-12)
    rng = np.random.default_rng(2)
    points = frame[:3, 3] + rng.normal(scale=0.1, size=(50, 3))
    expected = [reference_isopotential(p, frame, sq.semi_axes, sq.exponents) for p in points]
    np.testing.assert_allclose(sq.value(points), expected, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(
        sq.gradient(points[0]), reference_gradient(points[0], frame, sq.semi_axes, sq.exponents), rtol=1e-10
    )
    # Inside the rotated box (corners included) C < 0; beyond a semi-axis along the box's own axes C > 0.
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * [
        0.1,
        0.05,
        0.03,
    ]
    world_corners = corners @ frame[:3, :3].T + frame[:3, 3]
    assert np.all(sq.value(world_corners) < 0)
    outside = frame[:3, :3] @ np.array([1.02 * sq.semi_axes[0], 0, 0]) + frame[:3, 3]
    assert sq.value(outside[None])[0] > 0


def numeric_minus_gradient(f, x, h=1e-6):
    return -np.array([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(3)])


def test_forces_are_minus_the_gradient_of_the_potentials():
    frame = pose(rot_z(0.4) @ rot_x(-0.5), [0.0, 0.0, 0.0])
    potential = cmaplan.ObstaclePotential(
        [("box", (0.2, 0.1, 0.3), frame), ("cylinder", (0.05, 0.2), np.eye(4))]
    )
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 20:
        x = rng.normal(scale=0.3, size=3)
        if potential.min_isopotential(x[None])[0] < 0.2:
            continue
        v = rng.normal(size=3)
        np.testing.assert_allclose(
            potential.static_force(x),
            numeric_minus_gradient(potential.static_potential, x),
            rtol=1e-5,
            atol=1e-6,
        )
        np.testing.assert_allclose(
            potential.dynamic_force(x, v),
            numeric_minus_gradient(lambda p, v=v: potential.dynamic_potential(p, v), x),
            rtol=1e-5,
            atol=1e-6,
        )
        checked += 1


def test_static_force_matches_the_published_formula():
    frame = pose(rot_z(0.2), [0.3, 0.0, 0.1])
    potential = cmaplan.ObstaclePotential([("box", (0.1, 0.1, 0.1), frame)])
    sq = potential.superquadrics[0]
    x = np.array([0.42, 0.05, 0.12])
    c = reference_isopotential(x, frame, sq.semi_axes, sq.exponents)
    grad = reference_gradient(x, frame, sq.semi_axes, sq.exponents)
    a, eta = 10.0, 1.0
    np.testing.assert_allclose(
        potential.static_force(x), a * np.exp(-eta * c) * (eta / c + 1 / c**2) * grad, rtol=1e-10
    )
    assert potential.static_potential(x) == pytest.approx(a * np.exp(-eta * c) / c, rel=1e-12)
    # The dynamic term acts only when moving toward the obstacle.
    assert potential.dynamic_potential(x, -grad) > 0
    assert potential.dynamic_potential(x, grad) == 0
    np.testing.assert_allclose(potential.force(x, np.zeros(3)), potential.static_force(x), rtol=1e-12)


def test_forcing_map():
    learned, target = np.array([0.3, 0.1, 0.05]), np.array([-0.1, 0.5, -0.2])
    s, r = cmaplan.forcing_map(learned, target)
    np.testing.assert_allclose(s @ learned, target, atol=1e-12)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    s, r = cmaplan.forcing_map(learned, target, cmaplan.Generalisation.Z_ROTATION_DILATATION)
    np.testing.assert_allclose(r[:, 2], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(s @ learned, target, atol=1e-12)
    s, _ = cmaplan.forcing_map(np.zeros(3), target)
    np.testing.assert_array_equal(s, np.eye(3))
    with pytest.raises(ValueError, match="needs a direction"):
        cmaplan.forcing_map(learned, np.zeros(3))


def test_settings_are_strict_and_printable():
    s = cmaplan.DmpSettings(stiffness=500.0, n_basis=30)
    assert s.stiffness == 500.0 and s.n_basis == 30 and s.dt == 0.01
    assert "stiffness=500.0" in repr(s)
    with pytest.raises(ValueError, match="unknown field 'stifness'"):
        cmaplan.DmpSettings(stifness=1.0)
    with pytest.raises(ValueError, match="unknown field"):
        cmaplan.ObstaclePotentialSettings(gain=1.0)
    p = cmaplan.ObstaclePotentialSettings()
    assert (p.static_gain, p.static_eta, p.dynamic_gain, p.dynamic_beta, p.dynamic_eta) == (10, 1, 10, 2, 0.5)


# ---- bad input ---------------------------------------------------------------------------------


def test_rollout_before_imitate_is_an_error():
    d = cmaplan.CartesianDmp()
    assert not d.trained
    with pytest.raises(RuntimeError, match="call imitate"):
        d.rollout()
    with pytest.raises(RuntimeError, match="call imitate"):
        d.template_rollout()
    with pytest.raises(RuntimeError, match="call imitate"):
        d.configure(start=np.eye(4), goal=np.eye(4))


def test_imitate_rejects_bad_demonstrations():
    t, poses = pouring_demo(21)
    d = cmaplan.CartesianDmp()
    with pytest.raises(ValueError, match=r"shape \(m, 4, 4\)"):
        d.imitate(t, poses[:, :3, :])
    with pytest.raises(ValueError, match="as many poses as times"):
        d.imitate(t[:-1], poses)
    with pytest.raises(ValueError, match="at least 3"):
        d.imitate(t[:2], poses[:2])
    bad_t = t.copy()
    bad_t[4] = np.nan
    with pytest.raises(ValueError, match="finite"):
        d.imitate(bad_t, poses)
    bad_t = t.copy()
    bad_t[4] = bad_t[3]
    with pytest.raises(ValueError, match="strictly increasing"):
        d.imitate(bad_t, poses)
    bad = poses.copy()
    bad[3, :3, :3] *= 1.2  # not a rotation: a non-unit quaternion
    with pytest.raises(ValueError, match=r"poses\[3\].*R R\^T = I"):
        d.imitate(t, bad)
    bad = poses.copy()
    bad[5, 0, 3] = np.nan
    with pytest.raises(ValueError, match=r"poses\[5\].*finite"):
        d.imitate(t, bad)
    assert not d.trained


def test_configure_and_rollout_reject_bad_input(dmp):
    _, demo = pouring_demo()
    with pytest.raises(ValueError, match="goal position equals the start position.*Generalisation::None"):
        dmp.configure(start=demo[0], goal=demo[0])
    with pytest.raises(ValueError, match="start: expected a 4x4"):
        dmp.configure(start=np.eye(3), goal=demo[-1])
    reflection = demo[-1].copy()
    reflection[:3, 0] *= -1
    with pytest.raises(ValueError, match="goal: expected a rotation block"):
        dmp.configure(start=demo[0], goal=reflection)
    with pytest.raises(ValueError, match=r"control_points: expected shape \(m, 3\)"):
        dmp.rollout(None, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="type 'box', 'cylinder' or 'sphere', got 'cone'"):
        dmp.rollout([("cone", (0.1, 0.1, 0.1), np.eye(4))])
    with pytest.raises(ValueError, match=r"a cylinder expects size \(radius, length\), got 3"):
        dmp.rollout([("cylinder", (0.1, 0.1, 0.1), np.eye(4))])
    with pytest.raises(ValueError, match=r"obstacles\[0\]: expected a \(type, size, pose\)"):
        dmp.rollout([("box", (0.1, 0.1, 0.1))])
    with pytest.raises(ValueError, match="box extents > 0"):
        dmp.rollout([("box", (0.1, 0.0, 0.1), np.eye(4))])
    with pytest.raises(ValueError, match="obstacles: expected a list"):
        dmp.rollout("box")
    with pytest.raises(ValueError, match="only applies to a list"):
        dmp.rollout(cmaplan.ObstaclePotential(), potential_settings=cmaplan.ObstaclePotentialSettings())
    with pytest.raises(ValueError, match="even power"):
        cmaplan.ObstaclePotential(settings=cmaplan.ObstaclePotentialSettings(box_exponents=[4, 3, 4]))
    with pytest.raises(ValueError, match="n_basis"):
        cmaplan.CartesianDmp(cmaplan.DmpSettings(n_basis=1))
    # Without a generalisation that needs a direction, a zero start-goal vector is fine.
    replay = cmaplan.CartesianDmp(cmaplan.DmpSettings(generalisation=cmaplan.Generalisation.NONE))
    replay.imitate(*pouring_demo())
    replay.configure(start=demo[0], goal=demo[0])


def test_horizontal_dilatation_keeps_the_demonstrated_heights():
    learned, target = np.array([0.3, 0.0, 0.09]), np.array([0.0, 0.45, 0.02])
    keep = cmaplan.Generalisation.Z_ROTATION_HORIZONTAL_DILATATION
    s, r = cmaplan.forcing_map(learned, target, keep)
    # A quarter turn about z, the horizontal extent stretched 1.5 times, the vertical part as learned.
    expected = np.array([[0.0, -1.5, 0.0], [1.5, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(s, expected, atol=1e-12)
    np.testing.assert_allclose(r @ np.array([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-12)
    # Where the rise is scaled by the other vertical mode, it maps the learned vector onto the target.
    scaled, _ = cmaplan.forcing_map(learned, target, cmaplan.Generalisation.Z_ROTATION_DILATATION)
    np.testing.assert_allclose(scaled @ learned, target, atol=1e-12)
    assert (s @ learned)[2] == pytest.approx(learned[2])
