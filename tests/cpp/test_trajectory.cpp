#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "panda_configurations.hpp"
#include "cmaplan/planning/trajectory.hpp"

namespace cmaplan {
namespace {

using Path = std::vector<Eigen::VectorXd>;

using test_support::home;
using test_support::offset;

void expectInvalidArgument(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument containing '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// The finite-difference bounds every output must meet, with a relative rounding tolerance.
void expectWithinLimits(const JointTrajectory& tr, const JointLimits& limits) {
  const double tol = 1 + 1e-9;
  const auto v = velocities(tr);
  const auto a = accelerations(tr);
  ASSERT_EQ(v.size() + 1, tr.size());
  ASSERT_EQ(a.size(), tr.size());
  for (size_t k = 0; k < v.size(); ++k) {
    EXPECT_GT(tr.times[k + 1], tr.times[k]) << "interval " << k;
    for (int i = 0; i < v[k].size(); ++i) {
      EXPECT_LE(std::abs(v[k][i]), limits.velocity[i] * tol) << "interval " << k << " joint " << i;
    }
  }
  for (size_t k = 0; k < a.size(); ++k) {
    for (int i = 0; i < a[k].size(); ++i) {
      EXPECT_LE(std::abs(a[k][i]), limits.acceleration[i] * tol) << "sample " << k << " joint " << i;
    }
  }
}

// Every waypoint appears among the positions, in order.
void expectPassesThrough(const JointTrajectory& tr, const Path& waypoints) {
  size_t k = 0;
  for (size_t j = 0; j < waypoints.size(); ++j) {
    while (k < tr.size() && (tr.positions[k] - waypoints[j]).cwiseAbs().maxCoeff() > 1e-12) ++k;
    ASSERT_LT(k, tr.size()) << "waypoint " << j << " missing";
  }
}

double maxStep(const JointTrajectory& tr) {
  double step = 0;
  for (size_t k = 0; k + 1 < tr.size(); ++k) step = std::max(step, (tr.positions[k + 1] - tr.positions[k]).cwiseAbs().maxCoeff());
  return step;
}

Path randomPath(const RobotModel& robot, std::mt19937_64& rng, int count) {
  std::uniform_real_distribution<double> u(0.15, 0.85);
  const Eigen::VectorXd lo = robot.lowerLimits(), hi = robot.upperLimits();
  Path path;
  for (int j = 0; j < count; ++j) {
    Eigen::VectorXd q(robot.dof());
    for (int i = 0; i < robot.dof(); ++i) q[i] = lo[i] + u(rng) * (hi[i] - lo[i]);
    path.push_back(q);
  }
  return path;
}

TEST(TimeParameterization, RandomPathsRespectTheLimitsAndPassThroughEveryWaypoint) {
  const RobotModel robot = RobotModel::builtin("panda");
  std::mt19937_64 rng(11);
  const TimingSettings settings_list[] = {{}, {0.5, 0.3, 0.05}, {1.0, 1.0, 0.2}, {0.2, 1.0, 0.01}};
  for (const TimingSettings& settings : settings_list) {
    for (int trial = 0; trial < 10; ++trial) {
      Path path = randomPath(robot, rng, 2 + trial % 5);
      // A 180-degree reversal (back to the previous waypoint) and a collinear midpoint.
      path.push_back(path[path.size() - 2]);
      path.insert(path.begin() + 1, 0.5 * (path[0] + path[1]));
      const JointTrajectory tr = timeParameterizePath(robot, path, settings);
      ASSERT_NO_THROW(checkTrajectory(tr, robot.dof()));
      EXPECT_EQ(tr.times.front(), 0.0);
      EXPECT_LE(maxStep(tr), settings.resolution * (1 + 1e-12));
      expectPassesThrough(tr, path);
      expectWithinLimits(tr, effectiveLimits(robot, settings.velocity_scale, settings.acceleration_scale));
    }
  }
}

TEST(TimeParameterization, StartsAndEndsAtRest) {
  const RobotModel robot = RobotModel::builtin("panda");
  const JointLimits limits = effectiveLimits(robot);
  const JointTrajectory tr = timeParameterizePath(robot, {home(), offset({1.5, 0.5, -1.0})}, {1, 1, 0.01});
  const auto v = velocities(tr);
  const double h0 = tr.times[1] - tr.times[0], hn = tr.times.back() - tr.times[tr.size() - 2];
  double peak = 0;
  for (const auto& vk : v) peak = std::max(peak, vk.cwiseAbs().maxCoeff());
  for (int i = 0; i < robot.dof(); ++i) {
    // Reaching v_0 from rest within half the first interval is within the acceleration limit.
    EXPECT_LE(std::abs(v.front()[i]), limits.acceleration[i] * h0 / 2 * (1 + 1e-9));
    EXPECT_LE(std::abs(v.back()[i]), limits.acceleration[i] * hn / 2 * (1 + 1e-9));
  }
  EXPECT_LT(v.front().cwiseAbs().maxCoeff(), 0.2 * peak);
  EXPECT_LT(v.back().cwiseAbs().maxCoeff(), 0.2 * peak);
}

// One joint moving D from rest to rest: bang-coast-bang takes D / V + V / A when D >= V^2 / A.
TEST(TimeParameterization, StraightMotionIsCloseToTheContinuousOptimum) {
  const RobotModel robot = RobotModel::builtin("panda");
  const JointLimits limits = effectiveLimits(robot);
  for (int joint : {0, 1, 3}) {
    const double D = 2.0;
    Eigen::VectorXd goal = home();
    goal[joint] += joint == 3 ? D * 0.5 : D;  // joint 4's range is [-3.07, -0.07]
    const double d = std::abs(goal[joint] - home()[joint]);
    const double V = limits.velocity[joint], A = limits.acceleration[joint];
    ASSERT_GE(d, V * V / A);
    const double optimum = d / V + V / A;
    const JointTrajectory tr = timeParameterizePath(robot, {home(), goal}, {1, 1, 0.002});
    EXPECT_GT(tr.duration(), 0.97 * optimum) << "joint " << joint;
    EXPECT_LT(tr.duration(), 1.03 * optimum) << "joint " << joint;
  }
}

TEST(TimeParameterization, SlowsAlmostToRestAtAReversal) {
  const RobotModel robot = RobotModel::builtin("panda");
  const Eigen::VectorXd far = offset({1.5});
  const JointTrajectory tr = timeParameterizePath(robot, {home(), far, home()});
  const auto v = velocities(tr);
  size_t turn = 0;
  while ((tr.positions[turn] - far).cwiseAbs().maxCoeff() > 1e-12) ++turn;
  const double vmax = effectiveLimits(robot).velocity[0];
  EXPECT_LT(std::abs(v[turn - 1][0]), 0.25 * vmax);
  EXPECT_LT(std::abs(v[turn][0]), 0.25 * vmax);
  EXPECT_GT(v[turn - 1][0], 0);
  EXPECT_LT(v[turn][0], 0);
  // The way out and the way back mirror each other.
  EXPECT_NEAR(tr.times[turn], tr.duration() / 2, 1e-9);
}

TEST(TimeParameterization, CollinearWaypointsDoNotSlowTheMotion) {
  const RobotModel robot = RobotModel::builtin("panda");
  const Eigen::VectorXd goal = offset({1.0, -0.5, 0.25});
  const TimingSettings settings{1, 1, 0.0625};  // a power of two, so both paths densify alike
  const JointTrajectory direct = timeParameterizePath(robot, {home(), goal}, settings);
  const JointTrajectory split = timeParameterizePath(robot, {home(), 0.5 * (home() + goal), goal, goal}, settings);
  ASSERT_EQ(direct.size(), split.size());
  EXPECT_NEAR(direct.duration(), split.duration(), 1e-9);
}

TEST(TimeParameterization, ScalesSlowTheMotionDown) {
  const RobotModel robot = RobotModel::builtin("panda");
  const Path path{home(), offset({1.0, 0.4, 0, -0.5}), offset({-0.5, 0.2})};
  const double full = timeParameterizePath(robot, path).duration();
  const double half = timeParameterizePath(robot, path, {0.5, 0.25, 0.05}).duration();
  // Both limits halved in speed terms (V / 2 and A / 4 take exactly twice the time).
  EXPECT_NEAR(half, 2 * full, 1e-6 * full);
}

TEST(TimeParameterization, SingleDistinctWaypointGivesOneSample) {
  const RobotModel robot = RobotModel::builtin("panda");
  const JointTrajectory tr = timeParameterizePath(robot, {home(), home()});
  ASSERT_EQ(tr.size(), 1u);
  EXPECT_EQ(tr.duration(), 0.0);
  EXPECT_EQ(accelerations(tr).size(), 1u);
  EXPECT_TRUE(velocities(tr).empty());
}

TEST(TimeParameterization, UnknownAccelerationLimitsUseTheDefault) {
  const RobotModel iiwa = RobotModel::builtin("kuka_iiwa");
  const JointLimits limits = effectiveLimits(iiwa);
  for (int i = 0; i < iiwa.dof(); ++i) {
    const double a = iiwa.accelerationLimits()[i];
    EXPECT_EQ(limits.acceleration[i], a > 0 ? a : kDefaultAccelerationLimit);
  }
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(iiwa.dof()), q1 = q0;
  q1[0] = 1.0;
  q1[3] = -1.0;
  expectWithinLimits(timeParameterizePath(iiwa, {q0, q1}), limits);
}

TEST(TimeParameterization, RejectsBadInput) {
  const RobotModel robot = RobotModel::builtin("panda");
  expectInvalidArgument([&] { timeParameterizePath(robot, {}); }, "at least one waypoint");
  expectInvalidArgument([&] { timeParameterizePath(robot, {home(), Eigen::VectorXd::Zero(6)}); }, "waypoints[1]");
  Eigen::VectorXd nan = home();
  nan[2] = std::nan("");
  expectInvalidArgument([&] { timeParameterizePath(robot, {home(), nan}); }, "waypoints[1]");
  expectInvalidArgument([&] { timeParameterizePath(robot, {home()}, {0, 1, 0.05}); }, "velocity_scale");
  expectInvalidArgument([&] { timeParameterizePath(robot, {home()}, {1, 1.5, 0.05}); }, "acceleration_scale");
  expectInvalidArgument([&] { timeParameterizePath(robot, {home()}, {1, 1, 0}); }, "resolution");
  expectInvalidArgument([&] { timeParameterizePath(robot, {home()}, {1, 1, std::nan("")}); }, "resolution");
}

JointTrajectory threeSamples() {
  return {{1.0, 2.0, 4.0},
          {(Eigen::VectorXd(2) << 0, 0).finished(), (Eigen::VectorXd(2) << 1, 2).finished(),
           (Eigen::VectorXd(2) << 1, 0).finished()}};
}

TEST(Trajectory, FiniteDifferencesAndSampling) {
  const JointTrajectory tr = threeSamples();
  EXPECT_EQ(tr.duration(), 3.0);
  const auto v = velocities(tr);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_TRUE(v[0].isApprox((Eigen::VectorXd(2) << 1, 2).finished()));
  EXPECT_TRUE(v[1].isApprox((Eigen::VectorXd(2) << 0, -1).finished()));
  const auto a = accelerations(tr);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_TRUE(a[0].isApprox((Eigen::VectorXd(2) << 2, 4).finished()));             // 2 v_0 / h_0
  EXPECT_TRUE(a[1].isApprox((Eigen::VectorXd(2) << -2.0 / 3, -2).finished()));     // 2 (v_1 - v_0) / 3
  EXPECT_TRUE(a[2].isApprox((Eigen::VectorXd(2) << 0, 1).finished()));             // -2 v_1 / h_1
  EXPECT_TRUE(sample(tr, 1.5).isApprox((Eigen::VectorXd(2) << 0.5, 1).finished()));
  EXPECT_TRUE(sample(tr, 3.0).isApprox((Eigen::VectorXd(2) << 1, 1).finished()));
  EXPECT_EQ(sample(tr, 2.0), tr.positions[1]);
  EXPECT_EQ(sample(tr, -5.0), tr.positions[0]);
  EXPECT_EQ(sample(tr, 9.0), tr.positions[2]);
  expectInvalidArgument([&] { sample(tr, std::nan("")); }, "NaN");
  expectInvalidArgument([&] { sample(JointTrajectory{}, 0.0); }, "at least one sample");
}

TEST(Trajectory, CheckNamesWhatIsWrong) {
  JointTrajectory tr = threeSamples();
  EXPECT_NO_THROW(checkTrajectory(tr, 2));
  expectInvalidArgument([&] { checkTrajectory(tr, 3); }, "positions[0]: expected 3 joint values, got 2");
  JointTrajectory bad = tr;
  bad.times.pop_back();
  expectInvalidArgument([&] { checkTrajectory(bad, 2); }, "2 times and 3 positions");
  bad = tr;
  bad.times[2] = 2.0;
  expectInvalidArgument([&] { checkTrajectory(bad, 2); }, "strictly increasing times, got times[2] = 2 after times[1] = 2");
  bad = tr;
  bad.positions[1][0] = std::nan("");
  expectInvalidArgument([&] { checkTrajectory(bad, 2); }, "positions[1]: expected finite values");
  expectInvalidArgument([&] { checkTrajectory(JointTrajectory{}, 2); }, "at least one sample");
}

// A smooth curve through joint space with a minimum-jerk timing of the given duration.
JointTrajectory smoothMotion(double duration, int samples, double end_fraction = 1.0) {
  JointTrajectory tr;
  for (int k = 0; k < samples; ++k) {
    const double t = duration * k / (samples - 1);
    const double u = end_fraction * t / duration;
    const double s = 10 * std::pow(u, 3) - 15 * std::pow(u, 4) + 6 * std::pow(u, 5);
    tr.times.push_back(t);
    tr.positions.push_back(offset({0.8 * s, 0.3 * std::sin(3 * s), -0.6 * s, 0.4 * s * s, 0, 0.5 * std::sin(2 * s)}));
  }
  return tr;
}

TEST(Retiming, KeepsASlowProfileUnchanged) {
  const RobotModel robot = RobotModel::builtin("panda");
  const JointTrajectory slow = smoothMotion(8.0, 200);
  const JointTrajectory out = retimeTimedPath(robot, slow.times, slow.positions);
  ASSERT_EQ(out.size(), slow.size());
  EXPECT_EQ(out.times, slow.times);
  EXPECT_EQ(out.positions, slow.positions);
}

TEST(Retiming, StretchesATooFastProfileWithinTheLimits) {
  const RobotModel robot = RobotModel::builtin("panda");
  const JointTrajectory fast = smoothMotion(0.3, 200);
  const JointTrajectory out = retimeTimedPath(robot, fast.times, fast.positions);
  ASSERT_EQ(out.size(), fast.size());
  EXPECT_EQ(out.positions, fast.positions);
  EXPECT_EQ(out.times.front(), fast.times.front());
  EXPECT_GT(out.duration(), 2 * fast.duration());
  for (size_t k = 0; k + 1 < out.size(); ++k) {
    EXPECT_GE(out.times[k + 1] - out.times[k], (fast.times[k + 1] - fast.times[k]) * (1 - 1e-12)) << k;
  }
  expectWithinLimits(out, effectiveLimits(robot));
  const TimingSettings gentle{0.5, 0.5, 0.05};
  const JointTrajectory slower = retimeTimedPath(robot, fast.times, fast.positions, gentle);
  expectWithinLimits(slower, effectiveLimits(robot, 0.5, 0.5));
  EXPECT_GT(slower.duration(), out.duration());
}

TEST(Retiming, SlowsDownOnlyWhereNeeded) {
  const RobotModel robot = RobotModel::builtin("panda");
  // Slow everywhere except a fast burst in the middle of a 6 s motion.
  JointTrajectory tr = smoothMotion(6.0, 300);
  for (size_t k = 150; k < 160; ++k) tr.positions[k][6] += 0.05 * static_cast<double>(k - 149);
  for (size_t k = 160; k < tr.size(); ++k) tr.positions[k][6] += 0.5;
  const JointTrajectory out = retimeTimedPath(robot, tr.times, tr.positions);
  expectWithinLimits(out, effectiveLimits(robot));
  EXPECT_GT(out.duration(), tr.duration());
  for (size_t k = 0; k <= 100; ++k) EXPECT_EQ(out.times[k], tr.times[k]) << k;
  for (size_t k = 220; k + 1 < tr.size(); ++k) {
    EXPECT_NEAR(out.times[k + 1] - out.times[k], tr.times[k + 1] - tr.times[k], 1e-12) << k;
  }
}

TEST(Retiming, BringsAMovingEndToRest) {
  const RobotModel robot = RobotModel::builtin("panda");
  // A rollout cut at 60 % of its way: it still moves fast at the last sample.
  const JointTrajectory cut = smoothMotion(1.0, 120, 0.6);
  const JointLimits limits = effectiveLimits(robot);
  const auto a_in = accelerations(cut);
  EXPECT_GT((a_in.back().cwiseAbs().array() / limits.acceleration.array()).maxCoeff(), 1.0);
  const JointTrajectory out = retimeTimedPath(robot, cut.times, cut.positions);
  expectWithinLimits(out, limits);
  EXPECT_EQ(out.times[10], cut.times[10]);  // the start, already gentle, is kept
  EXPECT_GT(out.times.back() - out.times[out.size() - 2], cut.times.back() - cut.times[cut.size() - 2]);
}

TEST(Retiming, StandingStillKeepsItsDuration) {
  const RobotModel robot = RobotModel::builtin("panda");
  JointTrajectory tr = smoothMotion(0.5, 60);
  // Stand still for 1 s in the middle (samples 30 and 31 equal), then go on.
  tr.positions.insert(tr.positions.begin() + 31, tr.positions[30]);
  tr.times.insert(tr.times.begin() + 31, tr.times[30] + 1.0);
  for (size_t k = 32; k < tr.times.size(); ++k) tr.times[k] += 1.0;
  const JointTrajectory out = retimeTimedPath(robot, tr.times, tr.positions);
  expectWithinLimits(out, effectiveLimits(robot));
  EXPECT_DOUBLE_EQ(out.times[31] - out.times[30], 1.0);
}

TEST(Retiming, RejectsBadInput) {
  const RobotModel robot = RobotModel::builtin("panda");
  const JointTrajectory tr = smoothMotion(1.0, 10);
  std::vector<double> times = tr.times;
  times.pop_back();
  expectInvalidArgument([&] { retimeTimedPath(robot, times, tr.positions); }, "9 times and 10 positions");
  times = tr.times;
  times[4] = times[3];
  expectInvalidArgument([&] { retimeTimedPath(robot, times, tr.positions); }, "strictly increasing");
  std::vector<Eigen::VectorXd> positions = tr.positions;
  positions[2][1] = std::nan("");
  expectInvalidArgument([&] { retimeTimedPath(robot, tr.times, positions); }, "positions[2]");
  positions = tr.positions;
  positions[5] = Eigen::VectorXd::Zero(3);
  expectInvalidArgument([&] { retimeTimedPath(robot, tr.times, positions); }, "expected 7 joint values, got 3");
  expectInvalidArgument([&] { retimeTimedPath(robot, tr.times, tr.positions, {1, 0, 0.05}); }, "acceleration_scale");
  expectInvalidArgument([&] { retimeTimedPath(robot, {}, {}); }, "at least one sample");
}

TEST(Concatenate, DropsTheSharedSampleAndShiftsTimes) {
  const RobotModel robot = RobotModel::builtin("panda");
  const Eigen::VectorXd mid = offset({0.8, 0.3});
  const JointTrajectory a = timeParameterizePath(robot, {home(), mid});
  const JointTrajectory b = retimeTimedPath(robot, {2.0, 3.0, 4.5}, {mid, offset({0.9, 0.3}), offset({1.0, 0.2})});
  const JointTrajectory ab = concatenate(a, b);
  ASSERT_EQ(ab.size(), a.size() + b.size() - 1);
  EXPECT_NEAR(ab.duration(), a.duration() + b.duration(), 1e-12);
  EXPECT_EQ(ab.positions[a.size() - 1], a.positions.back());
  EXPECT_EQ(ab.positions.back(), b.positions.back());
  EXPECT_NEAR(ab.times[a.size()], a.times.back() + (b.times[1] - b.times[0]), 1e-12);
  ASSERT_NO_THROW(checkTrajectory(ab, robot.dof()));
  // Both pieces are rest to rest, so the junction stays within the acceleration limits.
  expectWithinLimits(ab, effectiveLimits(robot));
  EXPECT_EQ(concatenate(a, JointTrajectory{}).times, a.times);
  EXPECT_EQ(concatenate(JointTrajectory{}, b).times, b.times);
}

TEST(Concatenate, RejectsAGapOrADimensionMismatch) {
  const RobotModel robot = RobotModel::builtin("panda");
  const JointTrajectory a = timeParameterizePath(robot, {home(), offset({0.5})});
  const JointTrajectory b = timeParameterizePath(robot, {offset({0.5 + 1e-6}), offset({0.7})});
  expectInvalidArgument([&] { concatenate(a, b); }, "start where a ends");
  const JointTrajectory c = timeParameterizePath(robot, {offset({0.5 + 1e-10}), offset({0.7})});
  EXPECT_NO_THROW(concatenate(a, c));
  expectInvalidArgument([&] { concatenate(a, threeSamples()); }, "same dimension");
  JointTrajectory bad = a;
  bad.times[1] = bad.times[0];
  expectInvalidArgument([&] { concatenate(bad, a); }, "concatenate: a");
}

}  // namespace
}  // namespace cmaplan
