"""DTW, FastDTW and the similarity cost against a slow NumPy reference."""

from __future__ import annotations

import cmaplan
import numpy as np
import pytest


def reference_dtw(x: np.ndarray, y: np.ndarray, window: int | None = None) -> tuple[float, np.ndarray]:
    """Textbook DTW over the whole (n+1, m+1) matrix; cells with |i - j| > band are infinite.

    The band is widened to |n - m| as cmaplan documents. Returns the distance and the
    accumulated-cost matrix (to check paths against).
    """
    x = np.atleast_2d(np.asarray(x, dtype=float).T).T
    y = np.atleast_2d(np.asarray(y, dtype=float).T).T
    n, m = len(x), len(y)
    band = None if window is None else max(window, abs(n - m))
    cost = np.linalg.norm(x[:, None, :] - y[None, :, :], axis=2)
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            if band is not None and abs(i - j) > band:
                continue
            acc[i, j] = cost[i - 1, j - 1] + min(acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1])
    return float(acc[n, m]), acc


def path_cost(x: np.ndarray, y: np.ndarray, path: np.ndarray) -> float:
    return float(np.linalg.norm(x[path[:, 0]] - y[path[:, 1]], axis=1).sum())


def check_path(path: np.ndarray, n: int, m: int) -> None:
    assert path.dtype.kind == "i"
    assert path.shape[1] == 2
    assert tuple(path[0]) == (0, 0)
    assert tuple(path[-1]) == (n - 1, m - 1)
    steps = np.diff(path, axis=0)
    assert np.all((steps >= 0) & (steps <= 1))
    assert np.all(steps.sum(axis=1) >= 1)


def random_shapes(rng: np.random.Generator, count: int, max_len: int = 35):
    for _ in range(count):
        n, m, d = int(rng.integers(1, max_len)), int(rng.integers(1, max_len)), int(rng.integers(1, 8))
        yield rng.normal(size=(n, d)), rng.normal(size=(m, d))


def test_full_dtw_matches_numpy_reference():
    rng = np.random.default_rng(1)
    for x, y in random_shapes(rng, 60):
        ref, _ = reference_dtw(x, y)
        assert cmaplan.dtw(x, y) == pytest.approx(ref, rel=1e-9, abs=1e-9)
        d, path = cmaplan.dtw(x, y, return_path=True)
        assert d == pytest.approx(ref, rel=1e-9, abs=1e-9)
        check_path(path, len(x), len(y))
        assert path_cost(x, y, path) == pytest.approx(ref, rel=1e-9, abs=1e-9)


def test_banded_dtw_matches_numpy_reference_including_unequal_lengths():
    rng = np.random.default_rng(2)
    for x, y in random_shapes(rng, 60, max_len=45):
        window = int(rng.integers(0, 10))
        ref, _ = reference_dtw(x, y, window)
        assert np.isfinite(ref)
        assert cmaplan.dtw(x, y, window=window) == pytest.approx(ref, rel=1e-9, abs=1e-9)
        d, path = cmaplan.dtw(x, y, window=window, return_path=True)
        assert d == pytest.approx(ref, rel=1e-9, abs=1e-9)
        band = max(window, abs(len(x) - len(y)))
        assert np.all(np.abs(path[:, 0] - path[:, 1]) <= band)


def test_wide_band_equals_full_and_narrow_band_costs_more():
    rng = np.random.default_rng(3)
    x, y = rng.normal(size=(50, 4)), rng.normal(size=(64, 4))
    full = cmaplan.dtw(x, y)
    assert cmaplan.dtw(x, y, window=64) == full
    assert cmaplan.dtw(x, y, window=14) >= full  # 14 = |n - m|: the narrowest admissible band
    assert cmaplan.dtw(x, y, window=0) == cmaplan.dtw(x, y, window=14)  # widened to |n - m|


def test_one_dimensional_input_is_one_feature():
    x, y = np.sin(np.linspace(0, 3, 40)), np.sin(np.linspace(0.2, 3, 50))
    ref, _ = reference_dtw(x[:, None], y[:, None])
    assert cmaplan.dtw(x, y) == pytest.approx(ref, rel=1e-9)
    assert cmaplan.dtw(x.tolist(), y.tolist()) == pytest.approx(ref, rel=1e-9)


def test_fastdtw_is_an_upper_bound_close_on_smooth_series():
    rng = np.random.default_rng(4)
    for x, y in random_shapes(rng, 40, max_len=90):
        exact = cmaplan.dtw(x, y)
        d, path = cmaplan.fastdtw(x, y, radius=1, return_path=True)
        assert d >= exact - 1e-9 * (1 + exact)
        check_path(path, len(x), len(y))
        assert path_cost(x, y, path) == pytest.approx(d, rel=1e-9)
        assert cmaplan.fastdtw(x, y, radius=100) == pytest.approx(exact, rel=1e-12)
    u = np.linspace(0, 1, 240)
    x = np.stack([np.sin(2 * np.pi * u), np.cos(3 * u), u**2], axis=1)
    w = np.linspace(0, 1, 300) ** 1.4
    y = np.stack([np.sin(2 * np.pi * w), np.cos(3 * w), w**2], axis=1)
    assert cmaplan.fastdtw(x, y, 1) <= 1.1 * cmaplan.dtw(x, y)


def test_bad_inputs_raise_value_errors():
    x, y = np.ones((5, 3)), np.ones((6, 3))
    with pytest.raises(ValueError, match="non-empty"):
        cmaplan.dtw(np.ones((0, 3)), y)
    with pytest.raises(ValueError, match="same number of features"):
        cmaplan.dtw(x, np.ones((6, 2)))
    bad = y.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="row 2 of the second series"):
        cmaplan.dtw(x, bad)
    with pytest.raises(ValueError, match="row 2 of the second series"):
        cmaplan.fastdtw(x, bad)
    with pytest.raises(ValueError, match="window"):
        cmaplan.dtw(x, y, window=-3)
    with pytest.raises(ValueError, match="radius"):
        cmaplan.fastdtw(x, y, radius=-1)
    with pytest.raises(ValueError, match="shape"):
        cmaplan.dtw(np.ones((2, 2, 2)), y)


# --- Similarity features and cost -----------------------------------------------------------------


def rot_y(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def pour_like(n: int, timing: float = 1.0, bump: float = 0.0) -> np.ndarray:
    """(n, 4, 4) poses approaching the origin while rising and tilting at the end."""
    u = np.linspace(0.0, 1.0, n) ** timing
    s = u * u * (3 - 2 * u)
    poses = np.tile(np.eye(4), (n, 1, 1))
    poses[:, 0, 3] = -0.4 + 0.4 * s
    poses[:, 1, 3] = 0.02 * np.sin(np.pi * s)
    poses[:, 2, 3] = 0.1 + 0.2 * s + bump * np.sin(np.pi * u)
    for k in range(n):
        poses[k, :3, :3] = rot_y(2.2 * max(0.0, (s[k] - 0.6) / 0.4))
    return poses


@pytest.mark.parametrize(
    "features", [cmaplan.FeatureSet.TRANSLATION_2D, cmaplan.FeatureSet.ORIENTATION_AWARE]
)
def test_features_are_in_unit_range_with_the_documented_shape(features):
    poses = pour_like(161)
    f = cmaplan.similarity_features(poses, poses[-1], features)
    k = 2 if features == cmaplan.FeatureSet.TRANSLATION_2D else 6
    rows = 161 if features == cmaplan.FeatureSet.TRANSLATION_2D else 21
    assert f.shape == (rows, k)
    assert f.min() >= 0.0 and f.max() <= 1.0
    for col in f.T:  # each column spans [0, 1] or is constant 0
        assert (col.min(), col.max()) in ((0.0, 1.0), (0.0, 0.0))


def test_translation_features_match_a_numpy_computation():
    poses = pour_like(50)
    goal = np.eye(4)
    goal[:3, 3] = [0.05, -0.02, 0.25]
    d = poses[:, :3, 3] - goal[:3, 3]
    expected = np.stack([np.linalg.norm(d[:, :2], axis=1), d[:, 2]], axis=1)
    expected = (expected - expected.min(axis=0)) / np.ptp(expected, axis=0)
    f = cmaplan.similarity_features(poses, goal, cmaplan.FeatureSet.TRANSLATION_2D)
    np.testing.assert_allclose(f, expected, atol=1e-12)


def test_orientation_features_match_a_numpy_computation():
    poses = pour_like(100)
    kept = np.append(np.arange(0, 100, 8), 99)
    d = poses[kept, :3, 3] - poses[-1, :3, 3]
    tilt = np.array([np.arctan2(p[0, 2], p[0, 0]) for p in poses[kept]])
    quat = np.stack([np.zeros_like(tilt), np.sin(tilt / 2), np.zeros_like(tilt), np.cos(tilt / 2)], axis=1)
    raw = np.column_stack([np.sum(d[:, :2] ** 2, axis=1), d[:, 2], quat])
    span = np.ptp(raw, axis=0)
    expected = np.where(span > 1e-12, (raw - raw.min(axis=0)) / np.where(span > 1e-12, span, 1), 0.0)
    f = cmaplan.similarity_features(poses, np.eye(4), cmaplan.FeatureSet.ORIENTATION_AWARE)
    np.testing.assert_allclose(f, expected, atol=1e-12)


@pytest.mark.parametrize("method", [cmaplan.DtwMethod.EXACT, cmaplan.DtwMethod.FASTDTW])
@pytest.mark.parametrize(
    "features", [cmaplan.FeatureSet.TRANSLATION_2D, cmaplan.FeatureSet.ORIENTATION_AWARE]
)
def test_cost_is_zero_to_itself_and_smaller_for_time_warps_than_distortions(features, method):
    settings = cmaplan.SimilaritySettings(features=features, method=method)
    reference = pour_like(200)
    stretched = pour_like(260, timing=1.3)
    distorted = pour_like(200, bump=0.08)
    goal = reference[-1]
    assert cmaplan.similarity_cost(reference, goal, reference, goal, settings) == 0.0
    warp = cmaplan.similarity_cost(stretched, stretched[-1], reference, goal, settings)
    bent = cmaplan.similarity_cost(distorted, distorted[-1], reference, goal, settings)
    assert 0.0 < warp < bent


def test_cost_is_the_dtw_of_the_features():
    a, b = pour_like(120, timing=1.2), pour_like(150)
    settings = cmaplan.SimilaritySettings(window=5)
    fa = cmaplan.similarity_features(a, a[-1])
    fb = cmaplan.similarity_features(b, b[-1])
    ref, _ = reference_dtw(fa, fb, 5)
    # Per sample of the two series: the DTW sum over their combined length.
    expected = ref / (len(fa) + len(fb))
    assert cmaplan.similarity_cost(a, a[-1], b, b[-1], settings) == pytest.approx(expected, rel=1e-9)


def test_shipped_demonstration_scores_itself_zero_and_a_resampled_copy_low():
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("pour"))
    poses = demo.poses
    goal = poses[-1]
    assert cmaplan.similarity_cost(poses, goal, poses, goal) == 0.0
    other = cmaplan.load_demonstration(cmaplan.demonstration_path("scoop")).poses
    assert cmaplan.similarity_cost(poses[::2], goal, poses, goal) < cmaplan.similarity_cost(
        other, other[-1], poses, goal
    )


def test_similarity_rejects_bad_input():
    poses = pour_like(30)
    with pytest.raises(ValueError):
        cmaplan.similarity_features(poses[:, :3, :3], poses[-1])
    with pytest.raises(ValueError, match="downsample"):
        cmaplan.similarity_features(poses, poses[-1], cmaplan.FeatureSet.TRANSLATION_2D, -1)
    with pytest.raises(ValueError, match="unknown field"):
        cmaplan.SimilaritySettings(windw=3)
    bad = poses.copy()
    bad[4, 0, 3] = np.nan
    with pytest.raises(ValueError):
        cmaplan.similarity_cost(bad, poses[-1], poses, poses[-1])
