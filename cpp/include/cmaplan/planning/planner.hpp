#pragma once
// The planners of complex motor actions by name: the list the Python driver, the benchmark and the
// reports take their methods from. A planner takes a problem and settings and returns a result with a
// status (see plan_result.hpp); `stop_requested` is polled as HybridPlanner::solve polls it.

#include <functional>
#include <string>
#include <vector>

#include "cmaplan/planning/hybrid_planner.hpp"

namespace cmaplan {

struct PlannerEntry {
  std::string name;         ///< what a user types: "hybrid", "dmp"
  std::string label;        ///< what a report prints
  std::string description;
  /// Its failed plans are executed as far as they go: the DMP alone has no notion of failure (the
  /// paper runs it whatever it scored), while the hybrid planner's failures have no motion to run.
  bool executes_failures = false;
  std::function<PlanResult(const MotorActionProblem&, const HybridPlannerSettings&, const std::function<bool()>&)>
      plan;
};

/// Every planner, in the order reports list them (the paper's baseline first).
const std::vector<PlannerEntry>& planners();

/// The planner called `name`; throws std::invalid_argument listing the names when there is none.
const PlannerEntry& findPlanner(const std::string& name);

}  // namespace cmaplan
