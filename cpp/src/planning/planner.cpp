#include "cmaplan/planning/planner.hpp"

#include <stdexcept>

#include "cmaplan/planning/dmp_baseline.hpp"

namespace cmaplan {

const std::vector<PlannerEntry>& planners() {
  static const std::vector<PlannerEntry> list = {
      {"dmp", "obstacle-aware DMP", "the obstacle-aware DMP alone from the start (the paper's baseline)", true,
       [](const MotorActionProblem& problem, const HybridPlannerSettings& settings,
          const std::function<bool()>& stop_requested) {
         return planDmpBaseline(problem, settings.sampler, settings.seed, settings.timing, stop_requested);
       }},
      {"hybrid", "hybrid planner", "the hybrid planner (Sobti et al., IROS 2021, Algorithm 1)", false,
       [](const MotorActionProblem& problem, const HybridPlannerSettings& settings,
          const std::function<bool()>& stop_requested) { return HybridPlanner(problem, settings).solve(stop_requested); }},
  };
  return list;
}

const PlannerEntry& findPlanner(const std::string& name) {
  std::string names;
  for (const PlannerEntry& entry : planners()) {
    if (entry.name == name) return entry;
    names += (names.empty() ? "" : ", ") + entry.name;
  }
  throw std::invalid_argument("unknown planner '" + name + "'; expected one of: " + names);
}

}  // namespace cmaplan
