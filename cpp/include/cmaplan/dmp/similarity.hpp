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
//  - Shape (the default): the planar distance to the final point and the height above it, both
//    divided by the trajectory's largest distance from that point (one scale for both, so that a
//    motion's proportions count and its size does not), and the orientation in the approach frame:
//    the quaternion, or for a tool symmetric about an axis (a cup) that axis's direction, since the
//    tool's spin about it is not part of the motion. Downsampled 1/8.
//
// Translation2d and OrientationAware min-max normalise each feature column to [0, 1] over the
// (downsampled) trajectory; a column that is constant (range <= 1e-12) maps to 0, so that a feature
// that does not vary adds no cost and no division blows up. That stretches a column that barely varies
// (a quaternion component wobbling by 1e-3) to the full range: Shape leaves orientations as they are,
// in [-1, 1], and scales positions by the motion's extent only.

#include <Eigen/Core>
#include <vector>

#include "cmaplan/dmp/dtw.hpp"
#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

enum class FeatureSet {
  Translation2d,     ///< (radial distance from goal, height above goal); k = 2
  OrientationAware,  ///< (squared planar distance to final, height above final, qx, qy, qz, qw); k = 6
  Shape,             ///< (planar distance, height) / extent, then the quaternion (k = 6) or the symmetry axis (k = 5)
};

enum class DtwMethod {
  Exact,    ///< exact DTW, optionally in a Sakoe-Chiba band (what the authors' code ran)
  FastDtw,  ///< FastDTW (Salvador & Chan 2007), the method the paper's text names
};

struct SimilaritySettings {
  FeatureSet features = FeatureSet::Shape;
  /// Keep every k-th pose (the last pose is always kept). 0: the feature set's default, 1 for
  /// Translation2d and 8 for OrientationAware (the authors' code) and Shape.
  int downsample = 0;
  /// Shape: a tool-frame axis the tool is symmetric about (a cup's), or zero for none.
  Eigen::Vector3d symmetry_axis = Eigen::Vector3d::Zero();
  DtwMethod method = DtwMethod::Exact;
  long window = -1;  ///< Exact: Sakoe-Chiba half-width in downsampled samples; < 0: no band
  long radius = 1;   ///< FastDtw: search radius
};

/// Number of feature columns of a feature set (Shape: with no symmetry axis).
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
/// The same under all of `settings` (features, downsample and the symmetry axis). Throws
/// std::invalid_argument for a non-finite symmetry axis too.
Series similarityFeatures(const std::vector<Pose>& poses, const Pose& goal, const SimilaritySettings& settings);

/// DTW distance D between the features of a rollout and those of the template motion, divided by the
/// two series' combined length (n + m samples, an upper bound of the warping path's length): a mean
/// cost per aligned sample that does not grow with a demonstration's duration or sampling rate. 0 for
/// identical trajectories, growing with differences in shape.
double similarityCost(const std::vector<Pose>& rollout_poses, const Pose& rollout_goal,
                      const std::vector<Pose>& template_poses, const Pose& template_goal,
                      const SimilaritySettings& settings = {});

}  // namespace cmaplan
