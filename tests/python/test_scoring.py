"""Transition scoring (paper IV-B): similarity to the template, continuity, completion."""

from __future__ import annotations

import cmaplan
import numpy as np
import pytest
from cmaplan import _core


@pytest.fixture(scope="module")
def template():
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("pour"))
    dmp = _core.CartesianDmp()
    dmp.imitate(demo.t, demo.poses)
    _, poses = dmp.template_rollout()
    return poses, poses[-1]


def warped(poses: np.ndarray, amount: float) -> np.ndarray:
    """Tilts the cup early: the artefact the paper's Fig. 2 shows for an obstacle-aware DMP."""
    out = poses.copy()
    n = len(out)
    for i in range(n):
        angle = amount * np.sin(np.pi * i / (n - 1))
        c, s = np.cos(angle), np.sin(angle)
        out[i, :3, :3] = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]) @ out[i, :3, :3]
        out[i, 2, 3] -= 0.1 * np.sin(np.pi * i / (n - 1))
    return out


def test_the_template_scores_higher_than_warped_copies(template):
    poses, goal = template
    settings = _core.ScoreSettings()
    exact = _core.score_rollout(poses, goal, poses, goal, 1.0, 0.05, settings)
    mild = _core.score_rollout(warped(poses, 0.5), goal, poses, goal, 1.0, 0.05, settings)
    strong = _core.score_rollout(warped(poses, 1.2), goal, poses, goal, 1.0, 0.05, settings)
    assert exact.dtw == pytest.approx(0.0, abs=1e-12)
    assert exact.dtw < mild.dtw < strong.dtw
    assert exact.score > mild.score > strong.score
    assert exact.accepted


def test_completion_and_continuity_enter_the_score(template):
    poses, goal = template
    settings = _core.ScoreSettings()
    full = _core.score_rollout(poses, goal, poses, goal, 1.0, 0.05, settings)
    partial = _core.score_rollout(poses, goal, poses, goal, 0.5, 0.05, settings)
    jumpy = _core.score_rollout(poses, goal, poses, goal, 1.0, 0.5, settings)
    assert partial.score < full.score and not partial.accepted  # below min_completion
    assert jumpy.score < full.score


def test_the_weighted_sum_of_the_paper_and_the_authors_form():
    paper = _core.ScoreSettings(w1=1.0, w2=0.05, w3=1.0)
    assert _core.combine_score(2.0, 0.1, 0.9, paper) == pytest.approx(1 / 2.0 + 0.05 / 0.1 + 0.9)
    code = _core.ScoreSettings(form=_core.ScoreForm.AUTHORS_CODE)
    # The authors' constant weighs a DTW sum over about 150 samples; D is per sample.
    assert _core.combine_score(0.5, 0.1, 0.8, code) == pytest.approx(10 / (0.002 * 150 * 0.5 + 5 / 0.8))
    assert _core.combine_score(1.0, 0.1, 0.0, paper) == 0.0
    # D in units of a reference distance (the demonstration's own reproductions, set by the sampler).
    relative = _core.ScoreSettings(w1=0.5, w2=0.05, w3=1.0, reference_distance=0.08)
    assert _core.combine_score(0.04, 0.1, 1.0, relative) == pytest.approx(0.5 * 0.08 / 0.04 + 0.5 + 1.0)


def test_bad_score_settings_are_rejected(template):
    poses, goal = template
    with pytest.raises(ValueError, match="min_completion"):
        _core.score_rollout(poses, goal, poses, goal, 1.0, 0.1, _core.ScoreSettings(min_completion=1.5))
    with pytest.raises(ValueError, match="weights"):
        _core.score_rollout(poses, goal, poses, goal, 1.0, 0.1, _core.ScoreSettings(w1=-1.0))
    with pytest.raises(ValueError, match="reference_distance"):
        _core.score_rollout(poses, goal, poses, goal, 1.0, 0.1, _core.ScoreSettings(reference_distance=0.0))
    with pytest.raises(ValueError, match="unknown field"):
        _core.ScoreSettings(w4=1.0)
