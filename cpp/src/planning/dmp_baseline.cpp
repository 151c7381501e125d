#include "cmaplan/planning/dmp_baseline.hpp"

#include <chrono>

namespace cmaplan {

PlanResult planDmpBaseline(const MotorActionProblem& problem, const TransitionSamplerSettings& settings,
                           std::uint64_t seed, const TimingSettings& timing,
                           const std::function<bool()>& stop_requested) {
  const auto started = std::chrono::steady_clock::now();
  PlanResult r;
  r.seed = seed;
  checkProblem(problem);
  if (stop_requested && stop_requested()) {
    r.status = PlanStatus::Interrupted;
    r.message = "stopped before the DMP was rolled out";
  } else if (!problem.world.isValid(problem.start)) {
    r.status = PlanStatus::InvalidStart;
    r.message = "the start configuration is in collision or outside the joint limits";
  } else {
    TransitionSampler sampler(TransitionSampler::ProblemChecked(), problem, settings, seed);
    TransitionCandidate c;
    const CandidateOutcome outcome = sampler.evaluate(problem.start, nominalGoal(problem), c, true);
    r.transition = c;
    r.path = c.trace;
    r.dmp_times = c.times;
    r.handover = 0;
    if (c.trace.size() > 1) r.trajectory = retimeTimedPath(problem.robot, c.times, c.trace, timing);
    r.stats.sampler = sampler.stats();
    switch (outcome) {
      case CandidateOutcome::Accepted:
        if (!c.undelivered.empty()) {  // executed all the same (complete), but not a solution
          r.status = PlanStatus::DmpFailed;
          r.message = c.undelivered;
          break;
        }
        r.status = PlanStatus::Solved;
        r.message = "the DMP from the start passed (score " + std::to_string(c.score.score) + ")";
        break;
      case CandidateOutcome::RolloutInvalid:
        r.status = PlanStatus::DmpFailed;
        r.message = "the DMP's traced motion collides";
        break;
      case CandidateOutcome::Spills:
        r.status = PlanStatus::DmpFailed;
        r.message = "the DMP tilts the held container before it is over the target";
        break;
      case CandidateOutcome::GoalMissed:
        r.status = PlanStatus::DmpFailed;
        r.message = "the obstacles hold the DMP short of its goal";
        break;
      default:
        r.status = PlanStatus::DmpFailed;
        r.message = "the DMP scored " + std::to_string(c.score.score) + " (completion " +
                    std::to_string(c.score.completion) + "), below the threshold";
    }
  }
  r.stats.total_seconds = r.stats.sampling_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace cmaplan
