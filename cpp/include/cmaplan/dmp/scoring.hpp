#pragma once
// The quality of a DMP rollout as a complex motor action (Sobti et al., IROS 2021, section IV-B
// "Scoring"): similarity to the template motion (DTW distance D), continuity of its IK trace (the
// largest joint jump c_dis) and the fraction of it that IK could follow (c_comp).
//
// Two score forms:
//  - Paper:  W = w1 / D + w2 / c_dis + w3 * c_comp (the paper's equation; D in units of
//    reference_distance);
//  - AuthorsCode: W = 10 / (0.002 D + 5 / c_comp) (what the authors' public code computed, with its
//    ORIENTATION_AWARE features and D as it is; it ignores c_dis and rejects candidates with
//    c_comp < 0.7).
// A candidate is accepted when W > gamma and c_comp >= min_completion.

#include <limits>
#include <vector>

#include "cmaplan/dmp/similarity.hpp"
#include "cmaplan/robot/ik.hpp"

namespace cmaplan {

enum class ScoreForm { Paper, AuthorsCode };

struct ScoreSettings {
  ScoreForm form = ScoreForm::Paper;
  double w1 = 0.5;               ///< weight of the similarity reference_distance / D (D per sample, see similarityCost)
  double w2 = 0.05;              ///< weight of the continuity 1 / c_dis [rad]
  double w3 = 1.0;               ///< weight of the completion c_comp
  double gamma = 2.0;            ///< acceptance threshold on W (a rollout as similar as the demonstration's
                                 ///< reproductions, with joint jumps of 0.05 rad, traced 70 % of the way: 2.2)
  double min_completion = 0.7;   ///< candidates traced less than this are rejected (authors' code)
  double min_distance = 1e-3;    ///< floor on D so that W stays finite for a perfect match
  double min_jump = 1e-3;        ///< floor on c_dis [rad], for the same reason
  /// D's unit: W takes w1 * reference_distance / D (1: the paper's w1 / D). The transition sampler
  /// sets it to the D of the demonstration's own reproductions (relative_similarity).
  double reference_distance = 1.0;
  SimilaritySettings similarity;
};

struct ScoreParts {
  double dtw = 0;            ///< D
  double discontinuity = 0;  ///< c_dis: largest joint jump along the trace [rad]
  double completion = 0;     ///< c_comp in [0, 1]
  double score = 0;          ///< W
  bool accepted = false;     ///< W > gamma and c_comp >= min_completion
};

/// W from its parts under `settings` (D and c_dis floored as documented).
double combineScore(double dtw, double discontinuity, double completion, const ScoreSettings& settings);

/// Scores a rollout against the template motion and an IK trace of it. `rollout` holds the tool
/// poses the robot would execute (the part IK could follow), so that D does not reward motion the
/// robot cannot make; `goal` is the rollout's goal pose. Throws std::invalid_argument for empty inputs or bad settings.
ScoreParts scoreRollout(const std::vector<Pose>& rollout, const Pose& goal, const std::vector<Pose>& template_poses,
                        const Pose& template_goal, const IkTrace& trace, const ScoreSettings& settings = {});

/// Throws std::invalid_argument naming the field when a setting is out of range.
void checkScoreSettings(const ScoreSettings& settings);

}  // namespace cmaplan
