#pragma once
// Shape similarity between a DMP rollout and the template motion (Sobti et al., IROS 2021,
// section IV-B "Scoring"): both tool-pose trajectories are projected to a few features, each
// feature min-max normalised to [0, 1], and compared by DTW. The distance D enters the transition
// score (the score itself is built with the IK continuity and completion, elsewhere).
//
// Two feature sets:
//  - Translation2d (the paper's text): per sample, the radial horizontal distance from the goal
//    and the height relative to the goal. Invariant to rotations of the scene about the vertical.
//  - OrientationAware (the authors' public code): the squared planar distance to the trajectory's
//    final point, the height relative to that point, and the orientation quaternion (x, y, z, w,
//    sign-continuous along the trajectory, first sample with w >= 0), the orientation expressed in
//    the trajectory's approach frame (turned about the vertical so that its horizontal start-to-end
//    direction is x), so that the features do not depend on the way a scene or a demonstration's
//    frame faces. The goal is not used: the final point takes its place. The trajectory is
//    downsampled 1/8 first.
//
// Min-max normalisation maps each feature column to [0, 1] over the (downsampled) trajectory; a
// column that is constant (range <= 1e-12) maps to 0, so that a feature that does not vary adds no
// cost and no division blows up.

#include <Eigen/Core>
#include <vector>

#include "cmaplan/dmp/dtw.hpp"
#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

enum class FeatureSet {
  Translation2d,     ///< (radial distance from goal, height above goal); k = 2
  OrientationAware,  ///< (squared planar distance to final, height above final, qx, qy, qz, qw); k = 6
};

enum class DtwMethod {
  Exact,    ///< exact DTW, optionally in a Sakoe-Chiba band (what the authors' code ran)
  FastDtw,  ///< FastDTW (Salvador & Chan 2007), the method the paper's text names
};

struct SimilaritySettings {
  FeatureSet features = FeatureSet::OrientationAware;
  /// Keep every k-th pose (the last pose is always kept). 0: the feature set's default, 1 for
  /// Translation2d and 8 for OrientationAware (the authors' code).
  int downsample = 0;
  DtwMethod method = DtwMethod::Exact;
  long window = -1;  ///< Exact: Sakoe-Chiba half-width in downsampled samples; < 0: no band
  long radius = 1;   ///< FastDtw: search radius
};

/// Number of feature columns of a feature set.
int featureCount(FeatureSet features);
/// The stride a feature set uses when SimilaritySettings::downsample is 0.
int defaultDownsample(FeatureSet features);

/// Indices kept by downsampling n samples with `stride`: 0, stride, 2 stride, ..., and n - 1.
std::vector<int> downsampleIndices(int n, int stride);

/// Normalised features of a tool-pose trajectory, one row per kept sample: (ceil(n / stride) or
/// one more, k). `goal` is the goal pose of the trajectory (used by Translation2d only).
/// `downsample` as in SimilaritySettings. Throws std::invalid_argument for an empty trajectory,
/// non-finite poses or a negative stride.
Series similarityFeatures(const std::vector<Pose>& poses, const Pose& goal, FeatureSet features, int downsample = 0);

/// DTW distance D between the features of a rollout and those of the template motion, divided by the
/// two series' combined length (n + m samples, an upper bound of the warping path's length): a mean
/// cost per aligned sample that does not grow with a demonstration's duration or sampling rate. 0 for
/// identical trajectories, growing with differences in shape.
double similarityCost(const std::vector<Pose>& rollout_poses, const Pose& rollout_goal,
                      const std::vector<Pose>& template_poses, const Pose& template_goal,
                      const SimilaritySettings& settings = {});

}  // namespace cmaplan
