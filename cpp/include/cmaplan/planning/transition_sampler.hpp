#pragma once
// The transition sampler of Sobti et al. (IROS 2021, Algorithm 2): draws transition configurations
// from a task space region around the target and DMP goals from another, rolls the obstacle-aware
// DMP out from each transition, traces the rollout with IK, checks the traced motion and scores it;
// candidates above the threshold go to the transition heap.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "cmaplan/dmp/scoring.hpp"
#include "cmaplan/planning/motor_action_problem.hpp"
#include "cmaplan/robot/ik.hpp"

namespace cmaplan {

struct TransitionSamplerSettings {
  /// Region samples drawn per transition; of those whose held object and hand clear the obstacles,
  /// one that leaves them clear at its nominal DMP goal too (prefer_clear_goal), and of those the one
  /// whose arm tip pose has the best record so far is kept (see TransitionSampler::sample). Regions
  /// often leave the held object's spin free, and with a side grasp half the spins put the hand out
  /// of reach; which half depends on the arm, so the sampler learns it as it draws.
  int reach_candidates = 8;
  /// Prefer the region samples whose held object and hand clear the obstacles at their nominal DMP
  /// goal (the goal region's centre turned to the sample, as align_goal_yaw turns the goals): where
  /// the action happens, the approach and the held object's spin decide where the hand is.
  bool prefer_clear_goal = true;
  /// Rank the region samples by the record of their place relative to the goal too (actionCell):
  /// where a rollout from there, as rolled out, spilled, missed its goal or did not deliver, learned
  /// as the sampler draws, (passed + 1) / (rolled out + 2) per cell, times the reach's odds. How far
  /// the DMP must stretch the demonstration and how the tool is turned to the target decide most
  /// rollouts' fate before any obstacle does. The trace is not looked at: what the pretrace rejects
  /// teaches the same as when it is traced, so the draws do not depend on pretrace_stride.
  bool learn_action = true;
  int ik_restarts = 3;             ///< random IK restarts per transition pose (unreachable poses are common: fail fast)
  /// When the IK solution of a transition pose puts the arm in collision, up to this many more
  /// solutions from random seeds (elsewhere in the arm's null space) are tried before the draw is
  /// given up: in clutter the first solution's elbow is often the part that collides.
  int collision_retries = 2;
  /// When those collide too, the first solution's own self-motion (IkSolver::alongSelfMotion) is
  /// walked both ways, up to self_motion_steps steps of self_motion_step [rad] each way: the same hand
  /// pose with the elbow swung. Off by default: on the hard pouring families it solved one scene more
  /// of 200, on the scooping spread it lost ring scenes whose searches then settled near the bottles.
  int self_motion_steps = 0;
  double self_motion_step = 0.3;
  IkTraceSettings trace;           ///< continuity bound of the IK trace of a rollout
  double trace_resolution = 0.02;  ///< joint-space step for collision checks along the traced motion [rad]
  int trace_stride = 2;            ///< trace every k-th rollout pose (the last is always traced)
  /// Hold a transition's traced motion to the problem's trace_clearance_world, where it has one: the
  /// arm follows the trace only so closely, and the DMP's obstacle forces act on the tool alone, so
  /// that a trace checked for contact only can brush an obstacle with the arm. States within
  /// trace_clearance_release (max-norm [rad]) of the transition configuration need only clear the
  /// world (a transition beside the target sits closer to the obstacles than the clearance, like
  /// HybridPlannerSettings::clearance_release). The DMP baseline's motion (`complete` rollouts) is
  /// checked in the world only.
  bool trace_clearance = true;
  double trace_clearance_release = 0.3;
  /// Before a rollout is traced, it is traced coarsely: every pretrace_stride-th of its traced
  /// samples up to the one the trace must reach (where the rollout has delivered and
  /// score.min_completion of it is traced), the trace's steps checked at their ends only. Where that
  /// coarse trace is refused by a collision with an obstacle, the rollout is rejected untraced: in
  /// clutter most rollouts that deliver put the arm in an obstacle before they do, and tracing them
  /// is most of the sampler's time. A refusal by the arm against itself is left to the trace. 0:
  /// every rollout is traced.
  int pretrace_stride = 8;
  ScoreSettings score;
  int relax_after = 50;            ///< relax the transition region after this many failed draws
  double relax_position = 0.02;    ///< [m] widening of the position bounds per relaxation
  double relax_angle = 0.05;       ///< [rad] widening of the angle bounds per relaxation
  int max_relaxations = 5;
  /// Turn each sampled goal about the vertical so that the held object's axis leans away from the
  /// transition, as it leans away from the demonstration's start (a pour faces the way it came from).
  bool align_goal_yaw = true;
  /// A rollout must end this close to its goal: obstacle potentials can hold a DMP short of its goal,
  /// and the similarity features (normalised per dimension) do not see that.
  double goal_position_tolerance = 0.03;  ///< [m]
  double goal_angle_tolerance = 0.25;     ///< [rad]
  /// Measure a rollout's D in units of the demonstration's own reproductions (the median D of
  /// `reference_rollouts` obstacle-free DMP rollouts from transition-region draws to their goals):
  /// the score's similarity term then means the same for any demonstration, however it was
  /// recorded. false: D as it is (ScoreSettings::reference_distance as given).
  bool relative_similarity = true;
  int reference_rollouts = 16;
  /// Region draws chosen ahead of their outcomes (1 to kMaxDrawsAhead): the learned reach and the
  /// region's relaxation see each outcome this many draws late, and the sampler's threads evaluate up
  /// to this many draws at once. Every draw has its own random stream, so the draws and their
  /// outcomes, and so the plan, are the same on any number of threads.
  int draws_ahead = 8;
  /// A draw's IK starts from the collision-free solution of an earlier draw whose tool pose is within
  /// this distance of its own (position [m] + half the turn [rad]), the nearest of the last kIkSeeds;
  /// from the problem's start otherwise. 0: always from the start.
  double ik_seed_distance = 0.3;
  /// The obstacle potential's strengths, in turn: draw i rolls out its DMP with the problem's potential,
  /// its static and dynamic gains scaled by potential_scales[i % size()] (1 to kMaxPotentialScales
  /// entries, each 0 to kMaxPotentialScale; 0: the DMP as it is). Beside the target a full-strength
  /// field pushes the tool off the target while the demonstration tilts it on schedule, so that in
  /// clutter there most rollouts spill or do not deliver; a weaker one passes closer and
  /// pours, and the trace's collision checks judge either. The DMP baseline keeps the full field.
  std::vector<double> potential_scales{1.0, 0.25};
};

constexpr int kMaxPotentialScales = 16;
constexpr double kMaxPotentialScale = 100.0;

constexpr int kMaxDrawsAhead = 1024;
constexpr int kMaxPretraceStride = 1000;

/// Throws std::invalid_argument (naming the field, the range and the value) for settings out of range.
void checkSamplerSettings(const TransitionSamplerSettings& settings);
constexpr int kMaxSamplerThreads = 256;

enum class CandidateOutcome {
  Accepted, NoIk, StartInCollision, RolloutInvalid, Spills, GoalMissed, BelowThreshold, Undelivered,
  Stopped  ///< sample() was asked to stop before the draw's outcome was known (the draw stays next)
};

/// The multi-goal weight of a new transition, and of every transition after a reset (the authors' code).
constexpr double kFreshWeight = 0.5;

/// A scored transition: a configuration from which the DMP performs the action.
struct TransitionCandidate {
  Eigen::VectorXd q;                   ///< transition configuration (the DMP's start)
  Pose goal = Pose::Identity();        ///< the DMP's goal pose
  std::vector<double> times;           ///< rollout times of the traced samples [s]
  std::vector<Pose> poses;             ///< tool poses of the traced samples
  std::vector<Eigen::VectorXd> trace;  ///< joint path following the rollout, starting at q
  ScoreParts score;
  std::string undelivered;             ///< why the executed motion does not deliver; empty when it does
  double weight = kFreshWeight;        ///< multi-goal weight, adapted by the tree
  long id = 0;
};

/// The rule that turns a goal-region sample to the approach from `start` (MotorActionProblem's
/// heading_axis, goal_lean_angle and offsets say how): a goal the DMP reaches as the demonstration
/// did, from wherever it starts.
Pose alignedGoal(const MotorActionProblem& problem, const Pose& start, const Pose& goal);

/// The task's goal for a DMP from the problem's start (the baseline's): the goal region's centre,
/// aligned from the start's tool pose.
Pose nominalGoal(const MotorActionProblem& problem);

/// Counts per body pair in contact (CollisionWorld::contacts' names, in its order).
using ContactCounts = std::map<std::pair<std::string, std::string>, long>;
struct ContactCount {
  std::string first, second;
  long count = 0;
};
/// The counts, the largest first (ties by name).
std::vector<ContactCount> rankedContacts(const ContactCounts& counts);

/// Counts of the sampler's outcomes, named as the Python statistics name them: region draws, those
/// without IK or in collision, and what became of the rollouts tried from the rest.
/// `rollouts_invalid` counts the IK traces that a collision cut short (the candidate goes on with the
/// part before it; the DMP baseline fails), and the rollouts rejected before their trace because it
/// would be (rollouts_invalid_pretrace).
struct TransitionSamplerStats {
  long transition_draws = 0, transition_no_ik = 0, transition_in_collision = 0;
  /// Of transition_in_collision: draws whose held object or hand (the bodies the tool pose alone
  /// places, CollisionWorld::handClear) meets an obstacle, rejected before IK.
  long transition_tool_in_collision = 0;
  /// Of transition_no_ik: draws beyond the arm's reach sphere (RobotModel::reachSphere), not tried.
  long transition_out_of_reach = 0;
  /// Draws whose first IK solution collided and another one (collision_retries) did not.
  long transition_other_solutions = 0;
  /// Draws whose first IK solution collided and one along its self-motion (self_motion_steps) did not.
  long transition_self_motion = 0;
  long rollouts_invalid = 0, rollouts_spilling = 0, rollouts_goal_missed = 0, rollouts_below_threshold = 0,
       rollouts_undelivered = 0, rollouts_accepted = 0;
  /// Of rollouts_invalid: rollouts rejected before their trace, where a coarse trace of them met an
  /// obstacle (TransitionSamplerSettings::pretrace_stride).
  long rollouts_invalid_pretrace = 0;
  /// Of rollouts_undelivered: rollouts that deliver, whose executed motion (the IK trace, cut short by
  /// a collision or by IK) does not; the others do not deliver even where IK would follow all of them.
  long rollouts_undelivered_traced = 0;
  int region_relaxations = 0;
  double similarity_reference = 1.0;  ///< D of the demonstration's own reproductions (the similarity's unit)
  /// What the rejected draws met, per body pair in contact: `start_contacts` at the transition
  /// configurations in collision (the draw's first IK solution; or, for a draw rejected before IK, its
  /// held object and hand, CollisionWorld::handContacts), `trace_contacts` where a collision cut a
  /// trace short (the first configuration
  /// in contact on the last step refused). Each draw counts a pair once. What stops a scene, for its user.
  ContactCounts start_contacts, trace_contacts;
  /// Per entry of TransitionSamplerSettings::potential_scales: the draws rolled out at that scale,
  /// and of them those whose rollout passed the action's checks and the pretrace and was traced.
  std::vector<long> rollouts_per_scale, traced_per_scale;
  /// Draws that reached a rollout (with IK, collision-free).
  long rolloutsTried() const { return transition_draws - transition_no_ik - transition_in_collision; }
};

class HybridPlanner;
struct PlanResult;
struct TimingSettings;

class TransitionSampler {
 public:
  /// `problem` must outlive the sampler. Throws std::invalid_argument for settings out of range and
  /// for a problem that checkProblem() rejects.
  TransitionSampler(const MotorActionProblem& problem, const TransitionSamplerSettings& settings, std::uint64_t seed);
  ~TransitionSampler();
  TransitionSampler(const TransitionSampler&) = delete;
  TransitionSampler& operator=(const TransitionSampler&) = delete;

  /// Says that checkProblem() has passed on the problem. The planners check their problem when they
  /// start and build their sampler with one of these, so that a plan checks its problem once; only
  /// they can make one.
  class ProblemChecked {
    ProblemChecked() {}  // user-provided: a C++17 aggregate would let anyone write ProblemChecked{}
    friend class HybridPlanner;
    friend PlanResult planDmpBaseline(const MotorActionProblem& problem, const TransitionSamplerSettings& settings,
                                      std::uint64_t seed, const TimingSettings& timing,
                                      const std::function<bool()>& stop_requested);
  };
  /// The same sampler, without checking the problem again.
  TransitionSampler(ProblemChecked, const MotorActionProblem& problem, const TransitionSamplerSettings& settings,
                    std::uint64_t seed);

  /// Evaluates the draws ahead on `threads` threads, the caller's included (1, the default: on the
  /// caller's alone; at most kMaxSamplerThreads, and no more are started than settings.draws_ahead).
  /// Changes the speed, never the outcomes. Call before the first sample().
  void setThreads(int threads);

  /// One iteration of Algorithm 2, the next draw in order: returns its outcome and fills `out` when
  /// accepted. `stop_requested`, when given, is polled (on the caller's thread) while another
  /// thread finishes the draw; true returns Stopped and leaves the draw for the next call.
  CandidateOutcome sample(TransitionCandidate& out, const std::function<bool()>& stop_requested = {});

  /// Rolls out, traces, checks and scores the DMP from configuration `q` to `goal` (shared by the
  /// sampler and the DMP baseline). Returns the outcome; `out` holds whatever was computed. A
  /// spilling rollout is rejected before its IK trace unless `complete` (the baseline executes it).
  CandidateOutcome evaluate(const Eigen::VectorXd& q, const Pose& goal, TransitionCandidate& out,
                            bool complete = false);

  /// Moves every sampled transition configuration onto a constraint manifold before its DMP is
  /// rolled out (returns false when that fails). Used by constrained motion planning; called from
  /// the sampler's threads, so it must be safe to call concurrently. Set before the first sample().
  void setProjection(std::function<bool(Eigen::VectorXd&)> project) { project_ = std::move(project); }

  /// Counts over the draws sample() returned (not those still ahead) and the evaluate() calls.
  const TransitionSamplerStats& stats() const { return stats_; }
  /// Whether a rollout to `goal` tilts its container beyond the problem's spill limit away from the goal.
  bool spills(const std::vector<Pose>& rollout, const Pose& goal) const;

 private:
  struct Evaluator;  // one thread's IK solver, DMP and buffers
  struct Draw;       // a chosen region pose and its random stream
  struct Outcome;    // what a draw's evaluation gave
  struct Pipeline;   // the draws ahead and the threads that evaluate them

  TransitionSampler(const MotorActionProblem& problem, const TransitionSamplerSettings& settings, std::uint64_t seed,
                    bool check_problem);
  Pose drawTransitionPose(std::mt19937_64& rng) const;
  Pose goalFor(const Pose& start, std::mt19937_64& rng) const;
  /// `goal` (a goal-region pose) turned to a DMP starting at `start`, as align_goal_yaw says.
  Pose goalFor(const Pose& start, const Pose& goal) const;
  double reproductionDistance();
  /// The next draw: of reach_candidates region poses, the one the learned reach prefers.
  Draw choose();
  /// A draw's IK, collision checks, rollout, trace and score, on `evaluator`'s thread.
  Outcome attempt(Evaluator& evaluator, const Draw& draw) const;
  /// A collision-free IK solution of `pose` in place of `q`, whose arm collides: from random seeds
  /// (collision_retries tries), then along q's self-motion (self_motion_steps each way).
  bool otherSolution(Evaluator& evaluator, const Pose& pose, Eigen::VectorXd& q, TransitionSamplerStats& stats) const;
  /// The draw's outcome into the learned reach, the region's relaxation and the statistics.
  CandidateOutcome record(const Draw& draw, Outcome&& outcome, TransitionCandidate& out);
  void startPipeline();
  /// Evaluates a slot of the pipeline (a Pipeline::Slot) on `evaluator`, `lock` released meanwhile.
  void evaluateSlot(Evaluator& evaluator, void* slot, std::unique_lock<std::mutex>& lock);
  /// A worker thread's loop: evaluates the draws nobody has taken until the sampler closes.
  void work(Evaluator& evaluator);

  const MotorActionProblem& problem_;
  TransitionSamplerSettings settings_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;  // the region draws', in order
  TaskSpaceRegion region_;
  std::pair<Eigen::Vector3d, double> reach_;  // the robot's reach sphere (centre, radius)
  std::set<std::string> obstacle_names_;      // the world's obstacles (the rest of its bodies are the robot's)
  // The arm tip's poses in cells (reachCell); per cell, the draws tried and those that gave a
  // collision-free IK solution.
  static constexpr int kReachCells = 5 * 4 * 3;
  int reachCell(const Pose& tip) const;
  std::array<int, kReachCells> reach_tried_{}, reach_reached_{};
  // A transition pose about the goal region's centre in cells: its horizontal distance as a share of
  // the demonstration's own (6 cells over 0 to 2), the tool's heading against the direction to the
  // goal (8 cells), its height above the goal against the demonstration's (3 cells: 5 cm lower,
  // within 5 cm, higher); per cell, the draws rolled out and those whose rollout, before its trace,
  // neither spilled, missed its goal nor failed to deliver.
  static constexpr int kActionCells = 6 * 8 * 3;
  int actionCell(const Pose& pose, const Pose& goal_centre) const;  // goal_centre: goal_region.centre()
  std::array<int, kActionCells> action_tried_{}, action_passed_{};
  double demonstration_reach_ = 0;   // the demonstration's horizontal start-goal distance [m]
  double demonstration_height_ = 0;  // its start's height above its goal [m]
  /// The IK seed of a draw at `pose` (see TransitionSamplerSettings::ik_seed_distance).
  Eigen::VectorXd ikSeed(const Pose& pose) const;
  static constexpr int kIkSeeds = 32;
  std::vector<std::pair<Pose, Eigen::VectorXd>> solutions_;  // recent collision-free (pose, q), a ring
  int next_solution_ = 0;
  DmpRollout template_;
  /// The problem's potential under each of settings_.potential_scales (a draw's: draw.index % size()).
  std::vector<ObstaclePotential> potentials_;
  TransitionSamplerStats stats_;
  std::function<bool(Eigen::VectorXd&)> project_;
  int failures_since_success_ = 0;
  long next_draw_ = 0;
  long next_id_ = 0;
  int threads_ = 1;
  std::unique_ptr<Evaluator> own_;  // the caller's thread's
  std::unique_ptr<Pipeline> pipeline_;
};

}  // namespace cmaplan
