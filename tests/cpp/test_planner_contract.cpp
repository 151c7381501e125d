// The planner contract: one termination condition, the planner registry, problems checked at every
// entry point.

#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmaplan/planning/dmp_baseline.hpp"
#include "cmaplan/planning/planner.hpp"
#include "cmaplan/planning/termination.hpp"
#include "cmaplan/planning/transition_sampler.hpp"
#include "panda_configurations.hpp"

namespace cmaplan {
namespace {

TEST(Termination, StopsAtTheIterationLimitAndRemembersWhy) {
  Termination stop(0.0, 5);
  EXPECT_FALSE(stop(0));
  EXPECT_FALSE(stop(4));
  EXPECT_TRUE(stop(5));
  EXPECT_EQ(stop.reason(), StopReason::IterationLimit);
  EXPECT_TRUE(stop(0));  // once stopped, stopped
}

TEST(Termination, StopsAtTheTimeLimit) {
  Termination stop(1e-9, 0);
  while (stop.elapsed() < 1e-6) {
  }
  EXPECT_TRUE(stop(0));
  EXPECT_EQ(stop.reason(), StopReason::TimeLimit);
}

TEST(Termination, PollsTheStopRequestEveryFewChecks) {
  int polls = 0;
  Termination stop(0.0, 0, [&] { return ++polls == 2; }, 4);
  for (int i = 0; i < 7; ++i) EXPECT_FALSE(stop(i)) << i;  // polled at the 4th check: no
  EXPECT_EQ(polls, 1);
  EXPECT_TRUE(stop(7));  // the 8th check polls again: yes
  EXPECT_EQ(stop.reason(), StopReason::Requested);
  EXPECT_EQ(polls, 2);
}

TEST(Planners, ListTheBaselineThenTheHybridPlanner) {
  ASSERT_EQ(planners().size(), 2u);
  EXPECT_EQ(planners()[0].name, "dmp");
  EXPECT_EQ(planners()[1].name, "hybrid");
  EXPECT_TRUE(planners()[0].executes_failures);  // the paper runs the DMP whatever it scored
  EXPECT_FALSE(planners()[1].executes_failures);
  EXPECT_EQ(&findPlanner("hybrid"), &planners()[1]);
  try {
    findPlanner("rrt");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "unknown planner 'rrt'; expected one of: dmp, hybrid");
  }
}

// A Panda problem whose one fault is its DMP, never trained.
MotorActionProblem untrainedProblem() {
  const RobotModel robot = RobotModel::builtin("panda");
  const TaskSpaceRegion region(Pose::Identity(), Pose::Identity(), TsrBounds::Zero());
  return MotorActionProblem{robot, CollisionWorld(robot), ObstaclePotential(), {}, CartesianDmp(), region, region,
                            test_support::home()};
}

void expectUntrainedDmpError(const std::function<void()>& start) {
  try {
    start();
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "MotorActionProblem: the DMP is not trained (call imitate first)");
  }
}

// The planners check their problem once and build their sampler without a second check; a sampler
// built directly still checks its own.
TEST(Planners, EveryEntryPointChecksTheProblem) {
  const MotorActionProblem problem = untrainedProblem();
  expectUntrainedDmpError([&] { HybridPlanner planner(problem); });
  expectUntrainedDmpError([&] { planDmpBaseline(problem, TransitionSamplerSettings{}, 0); });
  expectUntrainedDmpError([&] { TransitionSampler sampler(problem, TransitionSamplerSettings{}, 0); });
}

// A trained problem: a short straight motion of the hand in free space, from the home configuration.
MotorActionProblem trainedProblem() {
  const RobotModel robot = RobotModel::builtin("panda");
  const Pose start = robot.toolPose(test_support::home());
  std::vector<double> t;
  std::vector<Pose> poses;
  for (int j = 0; j < 20; ++j) {
    t.push_back(0.05 * j);
    poses.push_back(Pose(Eigen::Translation3d(0.01 * j, 0.0, 0.0)) * start);
  }
  CartesianDmp dmp;
  dmp.imitate(t, poses);
  const TaskSpaceRegion transitions(start, Pose::Identity(), TsrBounds::Zero());
  const TaskSpaceRegion goals(poses.back(), Pose::Identity(), TsrBounds::Zero());
  return MotorActionProblem{robot, CollisionWorld(robot), ObstaclePotential(), {}, dmp, transitions, goals,
                            test_support::home()};
}

// The baseline takes the contract's stop too: asked to stop, it returns Interrupted without a rollout;
// not asked, it rolls its DMP out.
TEST(Planners, TheBaselineStopsWhenAskedTo) {
  const MotorActionProblem problem = trainedProblem();
  const PlannerEntry& baseline = findPlanner("dmp");
  int asked = 0;
  const PlanResult stopped = baseline.plan(problem, HybridPlannerSettings{}, [&] { return ++asked > 0; });
  EXPECT_EQ(stopped.status, PlanStatus::Interrupted) << stopped.message;
  EXPECT_EQ(asked, 1);
  EXPECT_TRUE(stopped.dmp_times.empty());
  const PlanResult rolled = baseline.plan(problem, HybridPlannerSettings{}, [] { return false; });
  EXPECT_NE(rolled.status, PlanStatus::Interrupted) << rolled.message;
  EXPECT_FALSE(rolled.dmp_times.empty());  // the rollout's traced times
}

}  // namespace
}  // namespace cmaplan
