// Similarity features and DTW cost between a rollout and the template motion.

#include "cmaplan/dmp/similarity.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cmaplan/dmp/demonstration.hpp"
#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

constexpr double kConstantRange = 1e-12;
constexpr double kMinApproach = 1e-3;  // [m] a shorter horizontal start-to-end move has no direction

void checkPoses(const std::vector<Pose>& poses, const Pose& goal, const char* what) {
  require(!poses.empty(), std::string(what) + ": expected at least one pose, got none");
  for (size_t i = 0; i < poses.size(); ++i) {
    require(poses[i].matrix().allFinite(),
            std::string(what) + ": expected finite poses, got NaN or infinity in pose " + std::to_string(i));
  }
  require(goal.matrix().allFinite(), std::string(what) + ": expected a finite goal pose, got NaN or infinity");
}

void normaliseColumns(Series& f) {
  for (Eigen::Index k = 0; k < f.cols(); ++k) {
    const double lo = f.col(k).minCoeff(), range = f.col(k).maxCoeff() - lo;
    if (range <= kConstantRange) {
      f.col(k).setZero();
    } else {
      f.col(k) = (f.col(k).array() - lo) / range;
    }
  }
}

/// The orientations of a trajectory turned about the vertical so that its horizontal start-to-end
/// direction is x: features that do not depend on the way the scene, or the frame a demonstration was
/// recorded in, faces.
std::vector<Pose> inApproachFrame(const std::vector<Pose>& poses) {
  const Eigen::Vector2d approach = (poses.back().translation() - poses.front().translation()).head<2>();
  const double heading = approach.norm() > kMinApproach ? std::atan2(approach.y(), approach.x()) : 0.0;
  const Eigen::Matrix3d unturn = Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Pose> turned(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    turned[i] = Pose::Identity();
    turned[i].linear() = unturn * poses[i].linear();
  }
  return turned;
}

Series shapeFeatures(const std::vector<Pose>& poses, const std::vector<int>& kept, const Eigen::Vector3d& symmetry_axis) {
  const bool symmetric = symmetry_axis.norm() > 1e-12;
  const std::vector<Pose> turned = inApproachFrame(poses);
  const Eigen::Vector3d last = poses.back().translation();
  double extent = 0.0;
  for (const int i : kept) extent = std::max(extent, (poses[i].translation() - last).norm());
  const double scale = extent > kMinApproach ? 1.0 / extent : 0.0;  // a motion that stays put has no shape
  Series f(static_cast<Eigen::Index>(kept.size()), symmetric ? 5 : 6);
  const Eigen::MatrixXd q = symmetric ? Eigen::MatrixXd() : continuousQuaternions(turned);
  const Eigen::Vector3d axis = symmetric ? symmetry_axis.normalized() : Eigen::Vector3d::Zero();
  for (size_t r = 0; r < kept.size(); ++r) {
    const Eigen::Vector3d d = poses[kept[r]].translation() - last;
    f(r, 0) = scale * d.head<2>().norm();
    f(r, 1) = scale * d.z();
    if (symmetric) {
      f.row(r).tail<3>() = (turned[kept[r]].linear() * axis).transpose();
    } else {
      f.row(r).tail<4>() = q.row(kept[r]);
    }
  }
  return f;
}

}  // namespace

int featureCount(FeatureSet features) { return features == FeatureSet::Translation2d ? 2 : 6; }

int defaultDownsample(FeatureSet features) { return features == FeatureSet::Translation2d ? 1 : 8; }

std::vector<int> downsampleIndices(int n, int stride) {
  require(stride >= 1, "downsampleIndices: expected a stride >= 1, got " + std::to_string(stride));
  std::vector<int> kept;
  for (int i = 0; i < n; i += stride) kept.push_back(i);
  if (n > 0 && kept.back() != n - 1) kept.push_back(n - 1);
  return kept;
}

Series similarityFeatures(const std::vector<Pose>& poses, const Pose& goal, FeatureSet features, int downsample) {
  SimilaritySettings settings;
  settings.features = features;
  settings.downsample = downsample;
  return similarityFeatures(poses, goal, settings);
}

Series similarityFeatures(const std::vector<Pose>& poses, const Pose& goal, const SimilaritySettings& settings) {
  const FeatureSet features = settings.features;
  const int downsample = settings.downsample;
  checkPoses(poses, goal, "similarityFeatures");
  require(settings.symmetry_axis.allFinite(), "similarityFeatures: expected a finite symmetry_axis, got NaN or infinity");
  require(downsample >= 0, "similarityFeatures: expected downsample >= 0 (0: the feature set's default), got " +
                               std::to_string(downsample));
  const int stride = downsample == 0 ? defaultDownsample(features) : downsample;
  const std::vector<int> kept = downsampleIndices(static_cast<int>(poses.size()), stride);
  if (features == FeatureSet::Shape) return shapeFeatures(poses, kept, settings.symmetry_axis);
  Series f(static_cast<Eigen::Index>(kept.size()), featureCount(features));
  if (features == FeatureSet::Translation2d) {
    const Eigen::Vector3d g = goal.translation();
    for (size_t r = 0; r < kept.size(); ++r) {
      const Eigen::Vector3d d = poses[kept[r]].translation() - g;
      f(r, 0) = d.head<2>().norm();
      f(r, 1) = d.z();
    }
  } else {
    // Orientations in the trajectory's own approach frame (turned about the vertical so that its
    // horizontal start-to-end direction is x): the features do not depend on the way the scene, or
    // the frame a demonstration was recorded in, faces.
    const Eigen::Vector3d last = poses.back().translation();
    const Eigen::MatrixXd q = continuousQuaternions(inApproachFrame(poses));
    for (size_t r = 0; r < kept.size(); ++r) {
      const Eigen::Vector3d d = poses[kept[r]].translation() - last;
      f(r, 0) = d.head<2>().squaredNorm();
      f(r, 1) = d.z();
      f.row(r).tail<4>() = q.row(kept[r]);
    }
  }
  normaliseColumns(f);
  return f;
}

double similarityCost(const std::vector<Pose>& rollout_poses, const Pose& rollout_goal,
                      const std::vector<Pose>& template_poses, const Pose& template_goal,
                      const SimilaritySettings& settings) {
  const Series a = similarityFeatures(rollout_poses, rollout_goal, settings);
  const Series b = similarityFeatures(template_poses, template_goal, settings);
  // Per sample of the two series: the DTW sum grows with their lengths (a demonstration's duration
  // and rate, a trace's completion), the mean cost along the warping path does not.
  const double length = static_cast<double>(a.rows() + b.rows());
  if (settings.method == DtwMethod::FastDtw) return fastDtw(a, b, settings.radius).distance / length;
  return dtwDistance(a, b, settings.window) / length;
}

}  // namespace cmaplan
