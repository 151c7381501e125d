#pragma once
// The paper's baseline (Sobti et al., IROS 2021, section V): the obstacle-aware DMP alone, rolled
// out from the robot's start to the task's nominal goal.

#include <cstdint>
#include <functional>

#include "cmaplan/planning/motor_action_problem.hpp"
#include "cmaplan/planning/plan_result.hpp"
#include "cmaplan/planning/trajectory.hpp"
#include "cmaplan/planning/transition_sampler.hpp"

namespace cmaplan {

/// The obstacle-aware DMP alone (the paper's baseline): roll out from FK(start) to nominalGoal(problem)
/// with obstacle avoidance, trace with IK from the start, check and score it. One rollout, a few
/// milliseconds: `stop_requested` (the planner contract's stop, see planner.hpp) is asked once, before
/// it starts, and true returns PlanStatus::Interrupted.
PlanResult planDmpBaseline(const MotorActionProblem& problem, const TransitionSamplerSettings& settings,
                           std::uint64_t seed, const TimingSettings& timing = {},
                           const std::function<bool()>& stop_requested = {});

}  // namespace cmaplan
