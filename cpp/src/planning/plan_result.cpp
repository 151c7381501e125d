#include "cmaplan/planning/plan_result.hpp"

namespace cmaplan {

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::Solved: return "solved";
    case PlanStatus::Timeout: return "timeout";
    case PlanStatus::InvalidStart: return "invalid_start";
    case PlanStatus::NoTransitionFound: return "no_transition_found";
    case PlanStatus::DmpFailed: return "dmp_failed";
    case PlanStatus::Interrupted: return "interrupted";
  }
  return "unknown";
}

}  // namespace cmaplan
