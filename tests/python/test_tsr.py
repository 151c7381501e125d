"""Task Space Regions from Python: sampling, distance against a NumPy reference, bad input."""

from __future__ import annotations

import math

import cmaplan
import numpy as np
import pytest

BOUNDS = np.array([[-0.1, 0.2], [-0.05, 0.05], [0.0, 0.3], [-0.2, 0.1], [-0.3, 0.4], [0.5, 1.5]])


def rotation_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    return rz(yaw) @ ry(pitch) @ rx(roll)


def pose(x=0.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation_rpy(roll, pitch, yaw)
    out[:3, 3] = (x, y, z)
    return out


def region() -> cmaplan.TaskSpaceRegion:
    return cmaplan.TaskSpaceRegion(pose(0.5, -0.2, 0.8, 0.1, -0.2, 0.7), pose(0, 0, 0.05, 0, 0, 0.3), BOUNDS)


def arc_excess(theta: float, lo: float, hi: float) -> float:
    """Signed distance on the circle to [lo, hi], by trying nearby turns (slow, obviously right)."""
    if hi - lo >= 2 * math.pi - 1e-9:
        return 0.0
    best = None
    for k in range(-4, 5):
        t = theta + 2 * math.pi * k
        e = t - min(max(t, lo), hi)
        if best is None or abs(e) < abs(best):
            best = e
    return best


def reference_distance(tsr: cmaplan.TaskSpaceRegion, world_pose: np.ndarray) -> float:
    """NumPy reference for Cartesian regions away from gimbal lock: both RPY branches, nearer one."""
    d = np.linalg.inv(tsr.T0_w) @ world_pose @ np.linalg.inv(tsr.Tw_e)
    b = tsr.Bw
    trans = d[:3, 3] - np.clip(d[:3, 3], b[:3, 0], b[:3, 1])
    r = d[:3, :3]
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    roll, yaw = math.atan2(r[2, 1], r[2, 2]), math.atan2(r[1, 0], r[0, 0])
    best = math.inf
    for rpy in ((roll, pitch, yaw), (roll + math.pi, math.pi - pitch, yaw + math.pi)):
        rot = [arc_excess(a, b[3 + i, 0], b[3 + i, 1]) for i, a in enumerate(rpy)]
        best = min(best, math.sqrt(float(trans @ trans) + sum(e * e for e in rot)))
    return best


def displacement(tsr: cmaplan.TaskSpaceRegion, world_pose: np.ndarray) -> np.ndarray:
    d = np.linalg.inv(tsr.T0_w) @ world_pose @ np.linalg.inv(tsr.Tw_e)
    r = d[:3, :3]
    return np.array(
        [*d[:3, 3], math.atan2(r[2, 1], r[2, 2]), math.asin(-r[2, 0]), math.atan2(r[1, 0], r[0, 0])]
    )


def test_samples_are_rigid_poses_within_the_bounds():
    tsr = region()
    samples = tsr.sample(500, seed=3)
    assert samples.shape == (500, 4, 4)
    for s in samples:
        np.testing.assert_allclose(s[:3, :3] @ s[:3, :3].T, np.eye(3), atol=1e-12)
        assert tsr.distance(s) < 1e-9
        d = displacement(tsr, s)
        assert np.all(d >= BOUNDS[:, 0] - 1e-9) and np.all(d <= BOUNDS[:, 1] + 1e-9)
    np.testing.assert_array_less(tsr.distances(samples), 1e-9)


def test_same_seed_same_samples():
    tsr = region()
    np.testing.assert_array_equal(tsr.sample(10, seed=5), tsr.sample(10, seed=5))
    assert not np.allclose(tsr.sample(10, seed=5), tsr.sample(10, seed=6))


def test_distance_matches_the_numpy_reference():
    tsr = region()
    rng = np.random.default_rng(0)
    for _ in range(300):
        x, y, z = rng.uniform(-1, 1, 3)
        roll, yaw = rng.uniform(-math.pi, math.pi, 2)
        pitch = rng.uniform(-1.4, 1.4)
        p = pose(x, y, z, roll, pitch, yaw)
        assert tsr.distance(p) == pytest.approx(reference_distance(tsr, p), abs=1e-9)
        assert np.linalg.norm(tsr.excess(p)) == pytest.approx(tsr.distance(p), abs=1e-12)


@pytest.mark.parametrize("row", range(6))
@pytest.mark.parametrize("side", [0, 1])
def test_a_shift_beyond_a_bound_by_d_is_at_distance_d(row, side):
    tsr = region()
    d = BOUNDS.mean(axis=1)
    d[row] = BOUNDS[row, 1] + 0.07 if side else BOUNDS[row, 0] - 0.07
    p = tsr.T0_w @ pose(*d) @ tsr.Tw_e
    assert tsr.distance(p) == pytest.approx(0.07, abs=1e-9)
    assert tsr.excess(p)[row] == pytest.approx(0.07 if side else -0.07, abs=1e-9)
    assert not tsr.contains(p)


def test_yaw_wraps_around():
    bounds = np.zeros((6, 2))
    bounds[5] = [-math.pi, math.pi]
    tsr = cmaplan.TaskSpaceRegion(np.eye(4), np.eye(4), bounds)
    assert tsr.contains(pose(yaw=math.pi + 0.1))
    bounds[5] = [3.0, 3.4]
    across = cmaplan.TaskSpaceRegion(np.eye(4), np.eye(4), bounds)
    assert across.contains(pose(yaw=-3.0))
    assert across.distance(pose(yaw=3.5)) == pytest.approx(0.1, abs=1e-9)


def test_relaxed_region_contains_more():
    tsr = region()
    wider = tsr.relaxed(np.full(6, 0.05))
    np.testing.assert_allclose(wider.Bw, BOUNDS + [-0.05, 0.05])
    outside = tsr.T0_w @ pose(*(BOUNDS[:, 1] + 0.04)) @ tsr.Tw_e
    assert not tsr.contains(outside)
    assert wider.contains(outside)
    assert all(wider.contains(s) for s in tsr.sample(50, seed=1))


def test_cylindrical_region_holds_an_annulus():
    bounds = np.array([[0.2, 0.5], [-math.pi, math.pi], [0.0, 0.1], [0, 0], [0, 0], [-math.pi, math.pi]])
    tsr = cmaplan.TaskSpaceRegion(np.eye(4), np.eye(4), bounds, cmaplan.TsrCoordinates.CYLINDRICAL)
    radii = np.linalg.norm(tsr.sample(1000, seed=2)[:, :2, 3], axis=1)
    assert radii.min() >= 0.2 - 1e-12 and radii.max() <= 0.5 + 1e-12
    assert tsr.distance(pose(0.1, 0, 0.05)) == pytest.approx(0.1, abs=1e-12)
    assert tsr.distance(pose(0, 0.6, 0.05)) == pytest.approx(0.1, abs=1e-12)
    assert tsr.contains(pose(-0.3, 0, 0.05, yaw=2.0))


@pytest.mark.parametrize(
    ("bounds", "message"),
    [
        (np.zeros((5, 2)), r"Bw: expected shape \(6, 2\), got shape \(5, 2\)"),
        (
            np.array([[0, 0]] * 3 + [[0.5, 0.2]] + [[0, 0]] * 2),
            r"Bw row 3 \(roll\): expected lower <= upper, got lower 0.5 > upper 0.2",
        ),
        (
            np.array([[0, 0]] * 5 + [[-4, 4]]),
            r"Bw row 5 \(yaw\): expected a range of at most 2 pi rad, got 8 rad",
        ),
        (np.array([[0, np.nan]] + [[0, 0]] * 5), r"Bw: expected finite values"),
    ],
)
def test_bad_bounds_are_rejected(bounds, message):
    with pytest.raises(ValueError, match=message):
        cmaplan.TaskSpaceRegion(np.eye(4), np.eye(4), bounds)


def test_other_bad_input_is_rejected():
    skewed = np.eye(4)
    skewed[0, 1] = 0.3
    with pytest.raises(ValueError, match="T0_w: expected a rotation block"):
        cmaplan.TaskSpaceRegion(skewed, np.eye(4), BOUNDS)
    with pytest.raises(ValueError, match=r"pose: expected a 4x4 homogeneous matrix, got shape \(3, 3\)"):
        region().distance(np.eye(3))
    with pytest.raises(ValueError, match="expected count >= 0, got -1"):
        region().sample(-1, seed=0)
    with pytest.raises(ValueError, match=r"step: expected shape \(6,\)"):
        region().relaxed(np.zeros(5))
