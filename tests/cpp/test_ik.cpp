#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmaplan/robot/ik.hpp"

namespace cmaplan {
namespace {

// Count-bounded settings: tests must not depend on how busy the machine is.
IkSettings countBounded(std::uint64_t seed) {
  IkSettings s;
  s.timeout = 0;
  s.max_restarts = 500;
  s.seed = seed;
  return s;
}

class IkRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(IkRoundTrip, SolvesRandomReachablePosesWithinTolerance) {
  const RobotModel robot = RobotModel::builtin(GetParam());
  IkSolver solver(robot, countBounded(3));
  IkSolver sampler(robot, IkSettings{.seed = 4});
  int solved = 0;
  const int trials = 300;
  for (int i = 0; i < trials; ++i) {
    const Pose target = robot.toolPose(sampler.randomConfiguration());
    const IkResult r = solver.solve(target, sampler.randomConfiguration());
    if (!r.success) continue;
    ++solved;
    EXPECT_TRUE(robot.withinLimits(r.q));
    const auto e = poseError(target, robot.toolPose(r.q));
    EXPECT_LT(e.head<3>().norm(), 1e-5);
    EXPECT_LT(e.tail<3>().norm(), 1e-5);
  }
  EXPECT_EQ(solved, trials);
}

INSTANTIATE_TEST_SUITE_P(Robots, IkRoundTrip, ::testing::Values("panda", "kuka_iiwa"));

TEST(Ik, SameSeedSameSolution) {
  const RobotModel robot = RobotModel::builtin("panda");
  IkSolver sampler(robot, IkSettings{.seed = 9});
  const Pose target = robot.toolPose(sampler.randomConfiguration());
  const Eigen::VectorXd seed = sampler.randomConfiguration();
  IkSolver a(robot, countBounded(21)), b(robot, countBounded(21));
  const IkResult ra = a.solve(target, seed), rb = b.solve(target, seed);
  ASSERT_TRUE(ra.success);
  EXPECT_EQ(ra.q, rb.q);
}

TEST(Ik, DistanceModeIsNearerTheSeedThanSpeedMode) {
  const RobotModel robot = RobotModel::builtin("panda");
  IkSolver sampler(robot, IkSettings{.seed = 12});
  double speed_total = 0, distance_total = 0;
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd q_true = sampler.randomConfiguration();
    const Pose target = robot.toolPose(q_true);
    const Eigen::VectorXd seed = sampler.randomConfiguration();
    IkSettings s = countBounded(30 + i);
    s.max_restarts = 40;
    IkSolver speed(robot, s);
    s.mode = IkMode::Distance;
    IkSolver distance(robot, s);
    const IkResult rs = speed.solve(target, seed), rd = distance.solve(target, seed);
    ASSERT_TRUE(rs.success && rd.success);
    EXPECT_LE((rd.q - seed).norm(), (rs.q - seed).norm() + 1e-12);
    speed_total += (rs.q - seed).norm();
    distance_total += (rd.q - seed).norm();
  }
  EXPECT_LT(distance_total, speed_total);
}

std::vector<Pose> straightLine(const Pose& from, const Eigen::Vector3d& delta, int steps) {
  std::vector<Pose> poses;
  for (int i = 1; i <= steps; ++i) {
    Pose p = from;
    p.translation() += delta * (static_cast<double>(i) / steps);
    poses.push_back(p);
  }
  return poses;
}

TEST(IkTrace, FollowsAReachableLineContinuously) {
  const RobotModel robot = RobotModel::builtin("panda");
  Eigen::VectorXd q0(7);
  q0 << 0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8;
  IkSolver solver(robot, countBounded(1));
  const auto poses = straightLine(robot.toolPose(q0), Eigen::Vector3d(0.0, 0.2, 0.05), 50);
  const IkTrace t = solver.trace(poses, q0, IkTraceSettings{.max_joint_jump = 0.2});
  EXPECT_EQ(t.traced, 50);
  EXPECT_DOUBLE_EQ(t.completion, 1.0);
  EXPECT_LE(t.max_jump, 0.2);
  EXPECT_GT(t.max_jump, 0.0);
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_LT((robot.toolPose(t.path[i]).translation() - poses[i].translation()).norm(), 1e-5);
  }
}

TEST(IkTrace, StopsAtTheFirstUnreachableWaypoint) {
  const RobotModel robot = RobotModel::builtin("panda");
  Eigen::VectorXd q0(7);
  q0 << 0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8;
  IkSolver solver(robot, countBounded(1));
  auto poses = straightLine(robot.toolPose(q0), Eigen::Vector3d(0.0, 0.1, 0.0), 10);
  Pose far = poses.back();
  far.translation() << 3.0, 0.0, 0.5;  // 3 m away: beyond the Panda's reach
  poses.push_back(far);
  poses.push_back(poses[9]);
  const IkTrace t = solver.trace(poses, q0);
  EXPECT_EQ(t.traced, 10);
  EXPECT_NEAR(t.completion, 10.0 / 12.0, 1e-12);
}

TEST(IkTrace, StopsWhereTheStepCheckRefusesEverySolution) {
  const RobotModel robot = RobotModel::builtin("panda");
  Eigen::VectorXd q0(7);
  q0 << 0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8;
  IkSolver solver(robot, countBounded(1));
  const auto poses = straightLine(robot.toolPose(q0), Eigen::Vector3d(0.0, 0.2, 0.0), 20);
  // A wall at y = y0 + 0.095 that the tool may not pass (as a collision check would refuse it).
  const double wall = robot.toolPose(q0).translation().y() + 0.095;
  int calls = 0;
  const TraceStepCheck before_wall = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    ++calls;
    EXPECT_EQ(from.size(), 7);
    return robot.toolPose(to).translation().y() < wall;
  };
  const IkTrace t = solver.trace(poses, q0, IkTraceSettings{.max_joint_jump = 0.2}, before_wall);
  EXPECT_EQ(t.traced, 9);  // waypoint 10 lies beyond the wall, every retry of it refused
  EXPECT_TRUE(t.blocked);
  EXPECT_GE(calls, 10);
  const IkTrace free = solver.trace(poses, q0, IkTraceSettings{.max_joint_jump = 0.2});
  EXPECT_EQ(free.traced, 20);
  EXPECT_FALSE(free.blocked);
}

TEST(IkTrace, ReportsTheJumpBoundAsADiscontinuity) {
  const RobotModel robot = RobotModel::builtin("panda");
  Eigen::VectorXd q0(7), q1(7);
  q0 << 0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8;
  q1 << 1.2, 0.3, -0.5, -1.5, 0.4, 2.4, -0.3;  // far away in joint space
  IkSolver solver(robot, countBounded(1));
  const std::vector<Pose> poses = {robot.toolPose(q1)};
  const IkTrace t = solver.trace(poses, q0, IkTraceSettings{.max_joint_jump = 0.1, .local_restarts = 2});
  EXPECT_EQ(t.traced, 0);  // reaching it needs a jump above 0.1 rad
  EXPECT_DOUBLE_EQ(t.completion, 0.0);
}

Eigen::VectorXd bentElbow() {
  Eigen::VectorXd q(7);
  q << 0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8;
  return q;
}

double poseDistance(const Pose& a, const Pose& b) {
  const auto e = poseError(a, b);
  return e.head<3>().norm() + e.tail<3>().norm();
}

TEST(IkSelfMotion, WalksOneToolPoseBothWays) {
  const RobotModel robot = RobotModel::builtin("panda");
  const Eigen::VectorXd q0 = bentElbow();
  const Pose target = robot.toolPose(q0);
  IkSolver solver(robot, countBounded(1));
  std::vector<Eigen::VectorXd> visited;
  const auto none = solver.alongSelfMotion(target, q0, 0.1, 5, [&](Eigen::VectorXd& q) {
    visited.push_back(q);
    return false;
  });
  EXPECT_FALSE(none.has_value());
  ASSERT_EQ(visited.size(), 10u);  // one step each way, then two, ...
  for (size_t i = 0; i < visited.size(); ++i) {
    EXPECT_TRUE(robot.withinLimits(visited[i]));
    EXPECT_LT(poseDistance(target, robot.toolPose(visited[i])), 2e-5) << "step " << i;
    if (i >= 2) {  // each way goes on from where it was, further from q0
      EXPECT_LE((visited[i] - visited[i - 2]).cwiseAbs().maxCoeff(), 0.2 + 1e-9);
      EXPECT_GT((visited[i] - q0).norm(), (visited[i - 2] - q0).norm());
    }
  }
  EXPECT_LT((visited[0] - q0).dot(visited[1] - q0), 0.0);  // the two ways are opposite
  // Swinging the arm moves its elbow while the hand stays.
  const Eigen::Vector3d elbow = robot.linkPose(q0, "panda_link4").translation();
  EXPECT_GT((robot.linkPose(visited[8], "panda_link4").translation() - elbow).norm(), 0.05);
}

TEST(IkSelfMotion, ReturnsTheNearestConfigurationItAccepts) {
  const RobotModel robot = RobotModel::builtin("panda");
  const Eigen::VectorXd q0 = bentElbow();
  const Pose target = robot.toolPose(q0);
  const Eigen::Vector3d elbow = robot.linkPose(q0, "panda_link4").translation();
  IkSolver solver(robot, countBounded(1));
  int asked = 0;
  const auto elbow_away = [&](Eigen::VectorXd& q) {
    ++asked;
    return (robot.linkPose(q, "panda_link4").translation() - elbow).norm() > 0.04;
  };
  const auto swung = solver.alongSelfMotion(target, q0, 0.1, 10, elbow_away);
  ASSERT_TRUE(swung.has_value());
  EXPECT_LT(poseDistance(target, robot.toolPose(*swung)), 2e-5);
  EXPECT_GT((robot.linkPose(*swung, "panda_link4").translation() - elbow).norm(), 0.04);
  EXPECT_LT(asked, 20);  // found before the walk ended
  EXPECT_THROW(solver.alongSelfMotion(target, q0, 0.0, 3, elbow_away), std::invalid_argument);
}

TEST(IkTrace, SwingsTheArmWhereAStepIsRefused) {
  // An obstacle the arm's elbow would meet on the way, the hand's path itself clear: the trace's
  // retries along the self-motion swing the elbow past it, where the plain continuation stops.
  const RobotModel robot = RobotModel::builtin("panda");
  const Eigen::VectorXd q0 = bentElbow();
  const auto poses = straightLine(robot.toolPose(q0), Eigen::Vector3d(0.0, 0.2, 0.05), 40);
  IkSolver solver(robot, countBounded(1));
  const IkTrace free = solver.trace(poses, q0, IkTraceSettings{.max_joint_jump = 0.3});
  ASSERT_EQ(free.traced, 40);
  const Eigen::Vector3d obstacle = robot.linkPose(free.path[20], "panda_link4").translation();
  const auto elbow_clear = [&](const Eigen::VectorXd&, const Eigen::VectorXd& to) {
    return (robot.linkPose(to, "panda_link4").translation() - obstacle).norm() > 0.03;
  };
  const IkTrace stopped =
      solver.trace(poses, q0, IkTraceSettings{.max_joint_jump = 0.3, .local_restarts = 0}, elbow_clear);
  EXPECT_TRUE(stopped.blocked);
  EXPECT_LT(stopped.traced, 21);
  const IkTrace swung = solver.trace(
      poses, q0, IkTraceSettings{.max_joint_jump = 0.3, .local_restarts = 6, .null_space_steps = 3}, elbow_clear);
  EXPECT_EQ(swung.traced, 40);
  EXPECT_FALSE(swung.blocked);
  for (size_t i = 0; i < swung.path.size(); ++i) {
    EXPECT_LT(poseDistance(poses[i], robot.toolPose(swung.path[i])), 2e-5);
    EXPECT_GT((robot.linkPose(swung.path[i], "panda_link4").translation() - obstacle).norm(), 0.03);
  }
}

TEST(IkTrace, RetriesARefusedStepLocalRestartsTimesOnAnyArm) {
  // The self-motion retries take the place of random ones; an arm without redundancy (the Panda's
  // first six joints) gets every retry at random, as many as a redundant one gets in all.
  RobotModelOptions six_joints;
  six_joints.base_link = "panda_link0";
  six_joints.tip_link = "panda_link6";
  const RobotModel arms[] = {RobotModel::builtin("panda"),
                             RobotModel::fromUrdfString(RobotModel::builtinUrdf("panda"), six_joints)};
  for (const RobotModel& robot : arms) {
    const Eigen::VectorXd q0 = bentElbow().head(robot.dof());
    Eigen::VectorXd q1 = q0;
    q1[0] += 0.05;
    IkSolver solver(robot, countBounded(1));
    int calls = 0;
    const auto refuse = [&](const Eigen::VectorXd&, const Eigen::VectorXd&) {
      ++calls;
      return false;
    };
    const IkTrace t =
        solver.trace({robot.toolPose(q1)}, q0,
                     IkTraceSettings{.max_joint_jump = 3.0, .local_restarts = 8, .null_space_steps = 3}, refuse);
    EXPECT_TRUE(t.blocked) << robot.dof() << " joints";
    EXPECT_EQ(calls, 9) << robot.dof() << " joints";  // the first try and 8 retries, each refused
  }
}

TEST(Ik, RejectsBadInput) {
  const RobotModel robot = RobotModel::builtin("panda");
  IkSolver solver(robot, countBounded(1));
  Pose bad = Pose::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_THROW(solver.solve(bad, Eigen::VectorXd::Zero(7)), std::invalid_argument);
  EXPECT_THROW(solver.solve(Pose::Identity(), Eigen::VectorXd::Zero(3)), std::invalid_argument);
  IkSettings never_ends;
  never_ends.timeout = 0;
  never_ends.max_restarts = -1;
  EXPECT_THROW(IkSolver(robot, never_ends), std::invalid_argument);
}

template <typename Fn>
void expectInvalidArgument(Fn&& fn, const std::string& fragment) {
  try {
    fn();
    ADD_FAILURE() << "expected std::invalid_argument mentioning '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Ik, BudgetsThatWouldRunForHoursAreRejected) {
  const RobotModel robot = RobotModel::builtin("panda");
  // Two billion restarts of an unreachable pose never ended.
  expectInvalidArgument([&] { IkSolver(robot, IkSettings{.timeout = 0, .max_restarts = 2147483647}); },
                        "IkSettings.max_restarts: expected at most 100000 (< 0: until the timeout), got 2147483647");
  expectInvalidArgument([&] { IkSolver(robot, IkSettings{.timeout = -1, .max_restarts = 10}); },
                        "IkSettings.timeout: expected 0 to 60 s");
  expectInvalidArgument([&] { IkSolver(robot, IkSettings{.timeout = 1e9}); }, "got 1e+09");
  expectInvalidArgument([&] { IkSolver(robot, IkSettings{.max_iterations = 2147483647}); },
                        "IkSettings.max_iterations: expected 1 to 10000, got 2147483647");
  IkSolver solver(robot, countBounded(1));
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(7);
  const std::vector<Pose> poses(3, robot.toolPose(q0));
  expectInvalidArgument([&] { solver.trace(poses, q0, IkTraceSettings{.local_restarts = 2147483647}); },
                        "IkTraceSettings.local_restarts: expected 0 to 10000, got 2147483647");
  expectInvalidArgument([&] { solver.trace(poses, q0, IkTraceSettings{.restart_spread = -0.1}); },
                        "IkTraceSettings.restart_spread: expected a finite value > 0, got -0.1");
  expectInvalidArgument([&] { solver.trace(poses, q0, IkTraceSettings{.max_joint_jump = std::nan("")}); },
                        "IkTraceSettings.max_joint_jump");
  expectInvalidArgument([&] { solver.trace(poses, q0, IkTraceSettings{.null_space_steps = -1}); },
                        "IkTraceSettings.null_space_steps: expected 0 to 10000, got -1");
  // The largest budgets are accepted.
  IkSolver(robot,
           IkSettings{.timeout = kMaxIkTimeout, .max_restarts = kMaxIkRestarts, .max_iterations = kMaxIkIterations});
}

TEST(Ik, StopRequestEndsASolveAndATrace) {
  const RobotModel robot = RobotModel::builtin("panda");
  IkSolver solver(robot, IkSettings{.timeout = 0, .max_restarts = kMaxIkRestarts});
  Pose unreachable = Pose::Identity();
  unreachable.translation() << 5, 0, 0;
  int polls = 0;
  const IkResult r = solver.solve(unreachable, Eigen::VectorXd::Zero(7), [&] { return ++polls >= 3; });
  EXPECT_FALSE(r.success);
  EXPECT_EQ(polls, 3);
  EXPECT_EQ(r.attempts, 3);  // the seed, then one restart per poll that said go on
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(7);
  const std::vector<Pose> poses(10, robot.toolPose(q0));
  polls = 0;
  const IkTrace t = solver.trace(poses, q0, {}, {}, [&] { return ++polls > 4; });
  EXPECT_EQ(t.traced, 4);
}

}  // namespace
}  // namespace cmaplan
