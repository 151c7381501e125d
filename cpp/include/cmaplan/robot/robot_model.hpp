#pragma once
// A serial kinematic chain read from a URDF: forward kinematics for the tool and for every link that
// moves with the chain, the geometric Jacobian, limits, and the links' primitive collision geometry.
//
// The model is immutable once built and safe to share between threads.

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cmaplan {

using Pose = Eigen::Isometry3d;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;  ///< rows: linear (3), angular (3)

/// A collision primitive of a link, in the link's frame.
struct CollisionShape {
  enum class Type { Box, Cylinder, Sphere, Mesh };
  Type type = Type::Sphere;
  std::string mesh;  ///< mesh file name as the URDF gives it (Type::Mesh only)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: full extents; cylinder: (radius, length, 0); sphere: (radius, 0, 0)
  Pose origin = Pose::Identity();                 ///< shape frame in the link frame
};

/// A rigid body that moves with the chain: a URDF link, fixed to the frame after `chain_index`
/// chain joints (0 is the base frame) by `offset`.
struct RobotLink {
  std::string name;
  int chain_index = 0;
  Pose offset = Pose::Identity();
  std::string parent;  ///< name of the parent link in the URDF tree (empty for the base)
  std::vector<CollisionShape> shapes;
};

enum class JointType { Revolute, Continuous, Prismatic };

struct ChainJoint {
  std::string name;
  JointType type = JointType::Revolute;
  Pose origin = Pose::Identity();  ///< from the previous chain frame (fixed joints folded in)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = 0, upper = 0;     ///< position limits [rad or m]; continuous joints get [-pi, pi]
  double velocity = 0;             ///< [rad/s or m/s]; 0 when the URDF gives none
  double acceleration = 0;         ///< [rad/s^2 or m/s^2]; 0 when unknown (URDF has no field)
  double effort = 0;
};

struct RobotModelOptions {
  std::string base_link;                 ///< first link of the chain (fixed to the world)
  std::string tip_link;                  ///< last link of the chain
  Pose tool = Pose::Identity();          ///< fixed tool frame after the tip (e.g. a held cup)
  Pose base_pose = Pose::Identity();     ///< the base link's pose in the world
  /// Joint acceleration limits [rad/s^2 or m/s^2]; URDF has no such field. Empty: unknown (0).
  std::vector<double> acceleration_limits;
};

class RobotModel {
 public:
  /// Parses URDF text. Throws std::invalid_argument on malformed XML or unknown/unchained links.
  static RobotModel fromUrdfString(const std::string& urdf, const RobotModelOptions& options);
  /// Reads and parses a URDF file. Throws FileNotFound when the file cannot be read.
  static RobotModel fromUrdfFile(const std::string& path, const RobotModelOptions& options);
  /// One of the robots shipped in urdf/ ("panda", "kuka_iiwa") with its default base and tip.
  static RobotModel builtin(const std::string& name);
  /// Names of the shipped robots.
  static std::vector<std::string> builtinNames();
  /// The text of a shipped URDF.
  static const std::string& builtinUrdf(const std::string& name);

  int dof() const { return static_cast<int>(joints_.size()); }
  const std::string& name() const { return name_; }
  const std::string& urdf() const { return urdf_; }
  const RobotModelOptions& options() const { return options_; }
  const std::vector<ChainJoint>& joints() const { return joints_; }
  const std::vector<RobotLink>& links() const { return links_; }
  std::vector<std::string> jointNames() const;
  /// The tip link's frame relative to the frame after the last movable joint (folded fixed joints).
  const Pose& tipOffset() const { return tip_offset_; }
  int linkIndex(const std::string& link) const;  ///< throws std::invalid_argument when unknown

  Eigen::VectorXd lowerLimits() const;
  Eigen::VectorXd upperLimits() const;
  Eigen::VectorXd velocityLimits() const;
  Eigen::VectorXd accelerationLimits() const;
  bool withinLimits(const Eigen::VectorXd& q, double tolerance = 0.0) const;
  /// A copy with a different tool frame (the held object changes, the arm does not).
  RobotModel withTool(const Pose& tool) const;
  /// A copy with the base placed elsewhere in the world.
  RobotModel withBasePose(const Pose& base_pose) const;

  /// Checks size and finiteness of a configuration; throws std::invalid_argument naming `what`.
  void checkConfiguration(const Eigen::VectorXd& q, const char* what = "configuration") const;

  /// World poses of the chain frames: frames[0] is the base, frames[i] the frame after joint i.
  void chainFrames(const Eigen::VectorXd& q, std::vector<Pose>& frames) const;
  /// Tool pose in the world (tip pose times the tool transform).
  Pose toolPose(const Eigen::VectorXd& q) const;
  /// A sphere (world frame) that holds the tip link's origin at every configuration: centred on the
  /// first joint's origin, its radius the sum of the chain's link offsets after it (infinite with a
  /// prismatic joint). A pose whose tip lies outside has no IK solution.
  std::pair<Eigen::Vector3d, double> reachSphere() const;
  /// World pose of every link in links() order.
  void linkPoses(const Eigen::VectorXd& q, std::vector<Pose>& poses) const;
  Pose linkPose(const Eigen::VectorXd& q, const std::string& link) const;
  /// Geometric Jacobian of the tool frame in world coordinates: [v; omega] = J qdot.
  Jacobian jacobian(const Eigen::VectorXd& q) const;
  /// Tool pose and Jacobian in one pass (what the IK inner loop uses).
  void toolPoseAndJacobian(const Eigen::VectorXd& q, Pose& tool, Jacobian& jac) const;

 private:
  RobotModel() = default;

  std::string name_;
  std::string urdf_;
  RobotModelOptions options_;
  std::vector<ChainJoint> joints_;
  std::vector<RobotLink> links_;
  Pose tip_offset_ = Pose::Identity();  ///< tip link frame after the last joint frame
};

}  // namespace cmaplan
