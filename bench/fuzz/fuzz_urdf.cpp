// libFuzzer target: a robot model from URDF text, then what a model promises (finite forward
// kinematics, Jacobian and link poses within the joint limits) and its collision world.
//
// Input: a first line "base_link tip_link", then the URDF text. Every input must give a model or
// a std::invalid_argument; anything else (a crash, another exception, a sanitizer report, a
// non-finite pose from a model that was accepted) is a finding.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmaplan/collision/collision_world.hpp"
#include "cmaplan/robot/robot_model.hpp"

namespace {

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_urdf: %s\n", what);
  std::abort();
}

void checkModel(const cmaplan::RobotModel& robot) {
  const Eigen::VectorXd lo = robot.lowerLimits(), hi = robot.upperLimits();
  if (!lo.allFinite() || !hi.allFinite()) fail("accepted non-finite joint limits");
  std::vector<cmaplan::Pose> poses;
  for (const Eigen::VectorXd& q : {lo, hi, Eigen::VectorXd(0.5 * (lo + hi))}) {
    if (!robot.toolPose(q).matrix().allFinite()) fail("non-finite tool pose within the limits");
    if (!robot.jacobian(q).allFinite()) fail("non-finite Jacobian within the limits");
    robot.linkPoses(q, poses);
    for (const auto& p : poses) {
      if (!p.matrix().allFinite()) fail("non-finite link pose within the limits");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t eol = input.find('\n');
  if (eol == std::string::npos) return 0;
  const std::string names = input.substr(0, eol);
  const std::size_t space = names.find(' ');
  if (space == std::string::npos) return 0;
  cmaplan::RobotModelOptions options;
  options.base_link = names.substr(0, space);
  options.tip_link = names.substr(space + 1);
  try {
    const cmaplan::RobotModel robot = cmaplan::RobotModel::fromUrdfString(input.substr(eol + 1), options);
    checkModel(robot);
    // Primitives only: a mesh or a bad size is an std::invalid_argument.
    cmaplan::CollisionWorld world(robot, cmaplan::CollisionSettings{.self_collision_samples = 4});
    world.isValid(0.5 * (robot.lowerLimits() + robot.upperLimits()));
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
