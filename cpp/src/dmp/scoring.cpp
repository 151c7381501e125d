#include "cmaplan/dmp/scoring.hpp"

#include <algorithm>
#include <cmath>

#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {
constexpr double kAuthorsSeriesLength = 150.0;
}  // namespace

void checkScoreSettings(const ScoreSettings& s) {
  require(std::isfinite(s.w1) && std::isfinite(s.w2) && std::isfinite(s.w3) && s.w1 >= 0 && s.w2 >= 0 && s.w3 >= 0,
          "ScoreSettings: expected finite non-negative weights w1, w2, w3");
  require(std::isfinite(s.gamma), "ScoreSettings.gamma: expected a finite threshold");
  require(s.min_completion >= 0 && s.min_completion <= 1,
          "ScoreSettings.min_completion: expected a value in [0, 1], got " + std::to_string(s.min_completion));
  require(s.min_distance > 0 && s.min_jump > 0, "ScoreSettings: expected positive min_distance and min_jump");
  require(std::isfinite(s.reference_distance) && s.reference_distance > 0,
          "ScoreSettings.reference_distance: expected a finite value > 0, got " + std::to_string(s.reference_distance));
}

double combineScore(double dtw, double discontinuity, double completion, const ScoreSettings& s) {
  if (completion <= 0) return 0.0;
  const double d = std::max(dtw, s.min_distance);
  // The authors' constant weighs a raw DTW sum over two series of about 75 samples each (D is per sample).
  if (s.form == ScoreForm::AuthorsCode) return 10.0 / (0.002 * kAuthorsSeriesLength * d + 5.0 / completion);
  return s.w1 * s.reference_distance / d + s.w2 / std::max(discontinuity, s.min_jump) + s.w3 * completion;
}

ScoreParts scoreRollout(const std::vector<Pose>& rollout, const Pose& goal, const std::vector<Pose>& template_poses,
                        const Pose& template_goal, const IkTrace& trace, const ScoreSettings& settings) {
  checkScoreSettings(settings);
  require(!rollout.empty(), "scoreRollout: expected a non-empty rollout");
  require(!template_poses.empty(), "scoreRollout: expected a non-empty template motion");
  ScoreParts parts;
  parts.completion = trace.completion;
  parts.discontinuity = trace.max_jump;
  parts.dtw = similarityCost(rollout, goal, template_poses, template_goal, settings.similarity);
  parts.score = combineScore(parts.dtw, parts.discontinuity, parts.completion, settings);
  parts.accepted = parts.completion >= settings.min_completion && parts.score > settings.gamma;
  return parts;
}

}  // namespace cmaplan
