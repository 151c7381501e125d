#pragma once
// What every planner returns (OMPL's PlannerStatus and solution path, with the timed trajectory and
// the statistics of this framework): a status and a result, never an exception for an outcome.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "cmaplan/planning/trajectory.hpp"
#include "cmaplan/planning/transition_sampler.hpp"

namespace cmaplan {

enum class PlanStatus {
  Solved,             ///< a plan was found
  Timeout,            ///< the time or iteration limit ended the search
  InvalidStart,       ///< the start configuration is in collision, out of limits or off the constraint
  NoTransitionFound,  ///< no DMP candidate passed the threshold within the limits
  DmpFailed,          ///< baseline: the DMP from the start is invalid (collision, IK) or below threshold
  Interrupted,        ///< stopped from outside (Ctrl-C)
};

const char* toString(PlanStatus status);

struct PlanStats {
  long iterations = 0;
  long tree_nodes = 0;
  long goal_biased = 0;
  long promotions = 0, penalties = 0, weight_resets = 0;
  long transition_tree_nodes = 0;  ///< nodes grown in the transitions' trees (their roots not counted)
  bool connected = false;          ///< the solution joined the start's tree to a transition's tree
  TransitionSamplerStats sampler;
  double sampling_seconds = 0;   ///< in the transition sampler
  double tree_seconds = 0;       ///< growing the tree
  double total_seconds = 0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::Timeout;
  std::string message;                 ///< what happened, in words
  std::vector<Eigen::VectorXd> path;   ///< joint waypoints: planned part, then the DMP's IK trace
  std::vector<double> dmp_times;       ///< the DMP part's own timing (one per waypoint from handover on) [s]
  int handover = 0;                    ///< index in `path` where the DMP part starts (the transition)
  JointTrajectory trajectory;          ///< the timed plan under the robot's limits: what the robot executes
  int trajectory_handover = 0;         ///< index in `trajectory` where the DMP part starts
  TransitionCandidate transition;      ///< the chosen transition (score, goal, rollout)
  PlanStats stats;
  std::uint64_t seed = 0;
  bool solved() const { return status == PlanStatus::Solved; }
};

}  // namespace cmaplan
