#pragma once
// Conversion of a RobotModel's chain to KDL, for the solvers cmaplan compares itself against.
// Internal header: KDL types stay out of cmaplan's public headers.

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan::detail {

inline KDL::Frame toKdl(const Pose& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  const Eigen::Vector3d& t = pose.translation();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    KDL::Vector(t.x(), t.y(), t.z()));
}

inline Pose fromKdl(const KDL::Frame& f) {
  Pose pose = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.linear()(r, c) = f.M(r, c);
    pose.translation()[r] = f.p[r];
  }
  return pose;
}

/// The chain from the base link to the tool frame (base pose not included).
inline KDL::Chain toKdlChain(const RobotModel& robot) {
  KDL::Chain chain;
  for (const ChainJoint& j : robot.joints()) {
    // KDL expresses the joint axis and origin in the segment's root frame; the segment's tip frame
    // at q = 0 is the joint origin.
    const Eigen::Vector3d axis = j.origin.linear() * j.axis;
    const Eigen::Vector3d origin = j.origin.translation();
    const auto type = j.type == JointType::Prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis;
    chain.addSegment(KDL::Segment(j.name, KDL::Joint(j.name, KDL::Vector(origin.x(), origin.y(), origin.z()),
                                                     KDL::Vector(axis.x(), axis.y(), axis.z()), type),
                                  toKdl(j.origin)));
  }
  chain.addSegment(KDL::Segment("tool", KDL::Joint(KDL::Joint::None), toKdl(robot.tipOffset() * robot.options().tool)));
  return chain;
}

}  // namespace cmaplan::detail
