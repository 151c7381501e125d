#pragma once
// The hybrid planner of Sobti, Shome, Chaudhuri and Kavraki, "A Sampling-based Motion Planning
// Framework for Complex Motor Actions" (IROS 2021), Algorithm 1: a tree grows from the start
// configuration toward a heap of transition configurations produced by the transition sampler,
// goal-biased toward the highest-weighted one; goals the tree advances toward are promoted, goals
// it is trapped against are penalised (the multi-goal weighting of Vega-Brown and Roy / the
// authors' code: bias 0.5, w <- min(1, w / (1 - w)), w <- w / (w + 1), reset below 0.2). The plan
// is the tree path to the reached transition followed by that transition's DMP motion.

#include <cstdint>
#include <functional>

#include "cmaplan/planning/motor_action_problem.hpp"
#include "cmaplan/planning/plan_result.hpp"
#include "cmaplan/planning/termination.hpp"
#include "cmaplan/planning/trajectory.hpp"
#include "cmaplan/planning/transition_sampler.hpp"

namespace cmaplan {

struct HybridPlannerSettings {
  double time_limit = 10.0;          ///< [s] wall clock; <= 0: none (then max_iterations bounds it)
  long max_iterations = 200000;      ///< tree iterations; <= 0: none
  double goal_bias = 0.5;            ///< probability of extending toward the top transition
  bool weighted_goal_bias = true;    ///< scale the bias by the top transition's weight / 0.5 (at most 1)
  double range = 0.5;                ///< tree extension step in joint space [rad]
  double goal_threshold = 1e-6;      ///< the tree reaches a transition when this close [rad]
  double resolution = 0.02;          ///< joint-space step of edge collision checks [rad]
  int initial_transitions = 3;       ///< accepted transitions to collect before the tree starts
  int max_initial_draws = 400;       ///< draws allowed for that before the tree starts anyway
  int sampler_draws_per_iteration = 1;  ///< transition draws interleaved with each tree iteration...
  int sampler_period = 3;            ///< ...every this many iterations (every one while the heap is empty)
  int max_heap = 50;                 ///< transitions kept (the lowest-scored are dropped)
  double reset_weight = 0.2;         ///< below this best weight, reset all weights to 0.5
  bool constrained = true;           ///< keep the tool's upright axis vertical while motion planning
  /// |(a_x, a_y)| of the upright axis on the manifold: 0.04 is a tilt of 2.3 degrees, far from spilling,
  /// and loose enough for the projection to find its way through clutter.
  double constraint_tolerance = 0.04;
  int shortcut_attempts = 100;       ///< random shortcuts of the planned part
  /// Where the problem has a clearance_world, states this close to the start or to a transition
  /// (max-norm [rad]) need only clear the problem's world: a grasp among clutter, or a transition
  /// beside the target, sits closer to the obstacles than the clearance.
  double clearance_release = 0.3;
  /// Grow trees from the transitions too, and connect the start's tree to them (RRT-Connect's
  /// bidirectional step): exploration iterations extend the transitions' trees toward the random
  /// sample and try to join the start's tree to the new node. Helps where the transitions sit in a
  /// narrow free pocket that the start's tree rarely enters.
  bool connect_transitions = true;
  TimingSettings timing;             ///< time parameterisation of the plan
  TransitionSamplerSettings sampler;
  /// Threads that evaluate transition draws while the tree grows (the paper's anytime sampler):
  /// 0, the default, one per core of the machine; 1: the planner's thread alone. The plan is the same
  /// on any number (each draw has its own random stream; see TransitionSamplerSettings.draws_ahead).
  int threads = 0;
  std::uint64_t seed = 0;
};

/// The threads a plan with these settings uses: `threads`, or the machine's cores when it is 0.
int plannerThreads(const HybridPlannerSettings& settings);

class HybridPlanner {
 public:
  HybridPlanner(const MotorActionProblem& problem, const HybridPlannerSettings& settings = {});
  ~HybridPlanner();

  /// Algorithm 1, until a plan, the settings' time or iteration limit, or `stop_requested` (polled
  /// every few iterations: the Python binding checks for Ctrl-C there). Thread-compatible: one solve
  /// at a time per planner.
  PlanResult solve(const std::function<bool()>& stop_requested = {});

  const HybridPlannerSettings& settings() const { return settings_; }

 private:
  struct Impl;
  const MotorActionProblem& problem_;
  HybridPlannerSettings settings_;
};

/// The multi-goal weight rules of the authors' code: a goal the tree advanced toward is promoted,
/// w <- min(1, w / (1 - w)); one it was trapped against is penalised, w <- w / (w + 1).
double promotedWeight(double w);
double penalisedWeight(double w);

}  // namespace cmaplan
