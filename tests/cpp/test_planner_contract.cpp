// The planner contract: one termination condition, the planner registry.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "cmaplan/planning/planner.hpp"
#include "cmaplan/planning/termination.hpp"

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
  EXPECT_EQ(&findPlanner("hybrid"), &planners()[1]);
  try {
    findPlanner("rrt");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "unknown planner 'rrt'; expected one of: dmp, hybrid");
  }
}

}  // namespace
}  // namespace cmaplan
