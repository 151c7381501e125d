#pragma once
// Task Space Regions (Berenson, Srinivasa, Kuffner, "Task Space Regions: A framework for
// pose-constrained manipulation planning", IJRR 2011): a set of end-effector poses given by a frame
// w (T0_w), an offset of the end effector in w (Tw_e) and bounds Bw on the displacement of w's
// content, (x, y, z, roll, pitch, yaw). The hybrid planner samples transition states and DMP goals
// from them and relaxes the bounds step by step when valid sampling keeps failing.
//
// Conventions (shared with the scene files):
// - RPY: R = Rz(yaw) * Ry(pitch) * Rx(roll) (fixed axes x, then y, then z; the URDF convention).
//   Angles in radians, lengths in metres.
// - A pose e belongs to the region when T0_w^-1 * e * Tw_e^-1 = D with D's coordinates within Bw.
// - Angles are compared on the circle: a bound range may span up to 2 pi, and a coordinate is inside
//   when it is inside modulo 2 pi (yaw = pi + 0.1 is inside [-pi, pi]).
// - RPY is not unique: (r, p, y) and (r + pi, pi - p, y + pi) are the same rotation, and at pitch =
//   +-pi/2 only roll - yaw (pitch = +pi/2) or roll + yaw (pitch = -pi/2) is defined. distance()
//   therefore takes the smallest excess over every RPY triple of the rotation: both branches, and at
//   the singularity (|cos pitch| < 1e-9) the whole one-parameter family, minimised in closed form.
//
// Two coordinate systems for the translation part:
// - Cartesian (the paper's): rows 0 and 1 of Bw bound x and y.
// - Cylindrical: rows 0 and 1 bound the radius sqrt(x^2 + y^2) and the azimuth atan2(y, x) about w's
//   z axis; z and the orientation stay as in the Cartesian case (orientation relative to w, not to
//   the azimuth). It describes a band around an axis, such as "near the bowl, not inside it", which
//   a box cannot. It is the two-link TSR chain of Berenson et al. (a rotation about w's z, then a box
//   in radius) with a closed-form distance. Sampling is uniform in area over the annular sector.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

using TsrBounds = Eigen::Matrix<double, 6, 2>;  ///< rows: x y z roll pitch yaw; columns: lower, upper
using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class TsrCoordinates { Cartesian, Cylindrical };

/// xyz + RPY (R = Rz(yaw) Ry(pitch) Rx(roll)) to a pose.
Pose poseFromXyzRpy(const Vector6d& xyz_rpy);
/// A pose to xyz + RPY with pitch in [-pi/2, pi/2] and roll, yaw in (-pi, pi]; at the singularity
/// (|cos pitch| < 1e-9) roll is set to 0 and yaw carries the free angle.
Vector6d xyzRpyFromPose(const Pose& pose);

/// A Task Space Region (Berenson et al., IJRR 2011). Immutable and cheap to copy; sampling takes
/// the caller's generator so that every random choice follows a seed.
class TaskSpaceRegion {
 public:
  /// Throws std::invalid_argument for non-finite input, a rotation block that is not a rotation,
  /// lower > upper, an angular range wider than 2 pi, or (cylindrical) a negative radius.
  TaskSpaceRegion(const Pose& T0_w, const Pose& Tw_e, const TsrBounds& Bw,
                  TsrCoordinates coordinates = TsrCoordinates::Cartesian);

  const Pose& T0_w() const { return T0_w_; }
  const Pose& Tw_e() const { return Tw_e_; }
  const TsrBounds& Bw() const { return Bw_; }
  TsrCoordinates coordinates() const { return coordinates_; }
  /// Name of a row of Bw ("x" ... "yaw", or "radius", "azimuth" for the first two cylindrical rows).
  const char* coordinateName(int row) const;

  /// An end-effector pose T0_w * D * Tw_e with D's coordinates drawn uniformly within Bw.
  Pose sample(std::mt19937_64& rng) const;
  std::vector<Pose> sample(int count, std::mt19937_64& rng) const;
  /// The pose at the middle of every bound (cylindrical: the middle radius and azimuth).
  Pose centre() const;

  /// Euclidean norm of the excess of the pose's displacement in w beyond the bounds (metres and
  /// radians mixed, as in the paper); 0 inside. `excess`, when given, receives the 6-vector
  /// (dx, dy, dz, droll, dpitch, dyaw): for translations the displacement from the nearest point of
  /// the region in w's axes, for angles the signed distance on the circle to the nearest bound.
  double distance(const Pose& pose, Vector6d* excess = nullptr) const;
  bool contains(const Pose& pose, double tolerance = 1e-9) const { return distance(pose) <= tolerance; }

  /// A copy with every lower bound decreased and every upper bound increased by `step` (>= 0).
  /// Angular ranges stop growing at 2 pi; a cylindrical radius stops at 0.
  TaskSpaceRegion relaxed(const Vector6d& step) const;

 private:
  Eigen::Vector3d sampleTranslation(std::mt19937_64& rng) const;
  /// Displacement of `p` (in w) from the nearest point of the translational part of the region.
  Eigen::Vector3d translationExcess(const Eigen::Vector3d& p) const;
  /// Smallest (roll, pitch, yaw) excess over every RPY triple of `rotation`.
  Eigen::Vector3d rotationExcess(const Eigen::Matrix3d& rotation) const;

  Pose T0_w_;
  Pose Tw_e_;
  TsrBounds Bw_;
  TsrCoordinates coordinates_;
};


}  // namespace cmaplan
