#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "panda_configurations.hpp"
#include "cmaplan/planning/validator.hpp"

namespace cmaplan {
namespace {

using test_support::home;
using test_support::offset;

// The Panda's default allowed-collision matrix takes a while to compute: build it once.
const CollisionWorld& emptyWorld() {
  static const CollisionWorld world(RobotModel::builtin("panda"));
  return world;
}

CollisionShape box(double side) {
  CollisionShape s;
  s.type = CollisionShape::Type::Box;
  s.size = Eigen::Vector3d::Constant(side);
  return s;
}

CollisionShape sphere(double radius) {
  CollisionShape s;
  s.type = CollisionShape::Type::Sphere;
  s.size = Eigen::Vector3d(radius, 0, 0);
  return s;
}

Pose at(const Eigen::Vector3d& p) {
  Pose pose = Pose::Identity();
  pose.translation() = p;
  return pose;
}

bool mentions(const ValidationReport& r, const std::string& a, const std::string& b = "") {
  for (const auto& p : r.problems) {
    if (p.find(a) != std::string::npos && p.find(b) != std::string::npos) return true;
  }
  return false;
}

void expectInvalidArgument(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument containing '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

JointTrajectory timed(const std::vector<Eigen::VectorXd>& waypoints) {
  return timeParameterizePath(emptyWorld().robot(), waypoints);
}

TEST(Validator, AcceptsACleanTrajectoryInAnEmptyWorld) {
  const JointTrajectory tr = timed({home(), offset({0.5, 0.2, 0, 0.3}), offset({-0.3, 0.1, 0.2})});
  const ValidationReport r = validateTrajectory(emptyWorld(), tr);
  EXPECT_TRUE(r.valid) << r.summary();
  EXPECT_EQ(r.problem_count, 0);
  EXPECT_EQ(r.summary(), "valid");
}

TEST(Validator, RejectsASampleInCollision) {
  CollisionWorld world = emptyWorld();
  const Eigen::Vector3d hand = world.robot().toolPose(offset({0.4})).translation();
  world.addObstacle({"cereal_box", box(0.05), at(hand)});
  const JointTrajectory tr = timed({home(), offset({0.8})});
  const ValidationReport r = validateTrajectory(world, tr);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(mentions(r, "in collision (", "cereal_box")) << r.summary();
  EXPECT_EQ(r.problems.front().rfind("sample ", 0), 0u) << r.summary();
  EXPECT_TRUE(validateTrajectory(emptyWorld(), tr).valid);
}

TEST(Validator, RejectsAnEdgeThatClipsAnObstacleBetweenFreeSamples) {
  CollisionWorld world = emptyWorld();
  const Eigen::Vector3d hand = world.robot().toolPose(offset({0.8})).translation();
  world.addObstacle({"post", sphere(0.02), at(hand)});
  const JointTrajectory tr{{0.0, 8.0}, {home(), offset({1.6})}};
  ASSERT_TRUE(world.isValid(tr.positions[0]) && world.isValid(tr.positions[1]));
  ValidationSettings s;
  s.max_joint_step = 2.0;
  const ValidationReport r = validateTrajectory(world, tr, s);
  EXPECT_FALSE(r.valid);
  ASSERT_EQ(r.problem_count, 1) << r.summary();
  EXPECT_EQ(r.problems[0].rfind("edge 0-1: in collision (", 0), 0u) << r.summary();
  // The first blocked step is named: the obstacle sits at the middle, the hand reaches it earlier.
  const std::string& p = r.problems[0];
  ASSERT_NE(p.find("post) at "), std::string::npos) << p;
  const int percent = std::stoi(p.substr(p.find("post) at ") + 9));
  EXPECT_GT(percent, 0);
  EXPECT_LE(percent, 50);
}

TEST(Validator, RejectsAJointBeyondItsLimit) {
  const JointTrajectory tr = timed({home(), offset({0, 0, 0, 2.456})});  // panda_joint4 up to +0.1
  const ValidationReport r = validateTrajectory(emptyWorld(), tr);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(mentions(r, "joint panda_joint4 at 0.1 rad beyond its limits [")) << r.summary();
  ValidationSettings s;
  s.check_limits = false;
  EXPECT_FALSE(mentions(validateTrajectory(emptyWorld(), tr, s), "beyond its limits"));
}

TEST(Validator, RejectsAJump) {
  const JointTrajectory tr{{0.0, 5.0}, {home(), offset({0.5})}};
  const ValidationReport r = validateTrajectory(emptyWorld(), tr);
  ASSERT_EQ(r.problem_count, 1) << r.summary();
  EXPECT_EQ(r.problems[0], "edge 0-1: joint panda_joint1 jumps 0.5 rad (max 0.3)");
}

TEST(Validator, RejectsATooFastTiming) {
  JointTrajectory tr = timed({home(), offset({1.0, 0.4})});
  ASSERT_TRUE(validateTrajectory(emptyWorld(), tr).valid);
  for (double& t : tr.times) t *= 0.5;
  const ValidationReport r = validateTrajectory(emptyWorld(), tr);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(mentions(r, "joint panda_joint1 velocity", "rad/s exceeds 2.175")) << r.summary();
  EXPECT_TRUE(mentions(r, "acceleration", "rad/s^2 exceeds")) << r.summary();
  EXPECT_TRUE(mentions(r, "sample 0: ", "(starting from rest)")) << r.summary();
  ValidationSettings s;
  s.check_dynamics = false;
  EXPECT_TRUE(validateTrajectory(emptyWorld(), tr, s).valid);
  s.check_dynamics = true;
  s.velocity_tolerance = s.acceleration_tolerance = 4.01;  // the timing is twice as fast: 2x and 4x over
  EXPECT_TRUE(validateTrajectory(emptyWorld(), tr, s).valid) << validateTrajectory(emptyWorld(), tr, s).summary();
}

TEST(Validator, RejectsATiltedToolOnTheUprightRange) {
  const RobotModel& robot = emptyWorld().robot();
  // At home the hand's z axis points down.
  const Eigen::Vector3d down = robot.toolPose(home()).linear() * Eigen::Vector3d::UnitZ();
  ASSERT_GT(-down.z(), std::cos(0.01));
  ValidationSettings s;
  s.upright_axis = -Eigen::Vector3d::UnitZ();
  const JointTrajectory turn = timed({home(), offset({0.8})});  // about the vertical base axis
  s.upright_end = static_cast<int>(turn.size());
  EXPECT_TRUE(validateTrajectory(emptyWorld(), turn, s).valid);

  const JointTrajectory tilt = timed({home(), offset({0, 0, 0, 0, 0, 0.4})});  // panda_joint6 tilts the hand
  s.upright_end = static_cast<int>(tilt.size());
  const ValidationReport r = validateTrajectory(emptyWorld(), tilt, s);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.problems.back(), "sample " + std::to_string(tilt.size() - 1) + ": tool tilted 0.4 rad from vertical (tolerance 0.1)");
  // Only the samples tilted more than the tolerance, and only inside the range.
  s.upright_begin = 0;
  s.upright_end = 2;
  EXPECT_TRUE(validateTrajectory(emptyWorld(), tilt, s).valid);
}

TEST(Validator, ReportsMalformedTrajectories) {
  const JointTrajectory good = timed({home(), offset({0.2})});
  JointTrajectory tr = good;
  tr.times.pop_back();
  ValidationReport r = validateTrajectory(emptyWorld(), tr);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(mentions(r, "trajectory: expected as many times as positions")) << r.summary();

  tr = good;
  tr.positions[2][3] = std::nan("");
  r = validateTrajectory(emptyWorld(), tr);
  ASSERT_EQ(r.problem_count, 1) << r.summary();
  EXPECT_EQ(r.problems[0], "sample 2: position is not finite (NaN or infinity)");

  tr = good;
  tr.times[3] = tr.times[2];
  r = validateTrajectory(emptyWorld(), tr);
  ASSERT_EQ(r.problem_count, 1) << r.summary();
  EXPECT_TRUE(mentions(r, "sample 3: time", "does not increase after")) << r.summary();

  tr = good;
  tr.positions[1] = Eigen::VectorXd::Zero(6);
  r = validateTrajectory(emptyWorld(), tr);
  EXPECT_TRUE(mentions(r, "sample 1: expected 7 joint values, got 6")) << r.summary();

  r = validateTrajectory(emptyWorld(), JointTrajectory{});
  EXPECT_TRUE(mentions(r, "expected at least one sample")) << r.summary();
  // A single sample is a valid (standing) trajectory.
  EXPECT_TRUE(validateTrajectory(emptyWorld(), JointTrajectory{{0.0}, {home()}}).valid);
}

TEST(Validator, CapsTheListAndCountsEveryProblem) {
  JointTrajectory tr;
  for (int k = 0; k <= 50; ++k) {
    tr.times.push_back(k);
    tr.positions.push_back(k % 2 ? offset({0.4}) : home());
  }
  ValidationSettings s;
  s.check_dynamics = false;
  const ValidationReport r = validateTrajectory(emptyWorld(), tr, s);
  EXPECT_EQ(r.problem_count, 50);
  EXPECT_EQ(r.problems.size(), 20u);
  EXPECT_NE(r.summary().find("\n... and 30 more"), std::string::npos);
}

TEST(Validator, RejectsBadSettings) {
  const JointTrajectory tr = timed({home(), offset({0.2})});
  auto with = [&](const std::function<void(ValidationSettings&)>& change) {
    ValidationSettings s;
    change(s);
    return [&tr, s] { validateTrajectory(emptyWorld(), tr, s); };
  };
  expectInvalidArgument(with([](auto& s) { s.resolution = 0; }), "resolution");
  expectInvalidArgument(with([](auto& s) { s.max_joint_step = std::nan(""); }), "max_joint_step");
  expectInvalidArgument(with([](auto& s) { s.velocity_tolerance = 0.9; }), "velocity_tolerance");
  expectInvalidArgument(with([](auto& s) { s.acceleration_tolerance = -1; }), "acceleration_tolerance");
  expectInvalidArgument(with([](auto& s) { s.upright_begin = 3, s.upright_end = 2; }), "upright_begin <= upright_end");
  expectInvalidArgument(with([](auto& s) { s.upright_end = 1000; }), "upright_end: expected at most");
  expectInvalidArgument(with([](auto& s) { s.upright_axis.setZero(); }), "upright_axis");
  expectInvalidArgument(with([](auto& s) { s.upright_tolerance = -0.1; }), "upright_tolerance");
  expectInvalidArgument(with([](auto& s) { s.max_problems = 0; }), "max_problems");
}

}  // namespace
}  // namespace cmaplan
