#include "cmaplan/planning/transition_sampler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <numeric>
#include <thread>

#include "cmaplan/collision/segment.hpp"
#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

IkSettings transitionIkSettings(const TransitionSamplerSettings& s, std::uint64_t seed) {
  IkSettings ik;
  ik.timeout = 0;  // count-bounded: the same seed gives the same candidates on any machine
  ik.max_restarts = s.ik_restarts;
  ik.seed = seed;
  return ik;
}

}  // namespace

void checkSamplerSettings(const TransitionSamplerSettings& s) {
  require(s.collision_retries >= 0 && s.collision_retries <= kMaxIkRestarts,
          "TransitionSamplerSettings.collision_retries: expected 0 to " + std::to_string(kMaxIkRestarts) + ", got " +
              std::to_string(s.collision_retries));
  require(s.self_motion_steps >= 0 && s.self_motion_steps <= kMaxIkRestarts,
          "TransitionSamplerSettings.self_motion_steps: expected 0 to " + std::to_string(kMaxIkRestarts) + ", got " +
              std::to_string(s.self_motion_steps));
  require(std::isfinite(s.self_motion_step) && s.self_motion_step > 0,
          "TransitionSamplerSettings.self_motion_step: expected a finite step > 0 rad, got " +
              std::to_string(s.self_motion_step));
  require(s.ik_restarts >= 0 && s.ik_restarts <= kMaxIkRestarts,
          "TransitionSamplerSettings.ik_restarts: expected 0 to " + std::to_string(kMaxIkRestarts) + ", got " +
              std::to_string(s.ik_restarts));
  require(s.reach_candidates >= 1, "TransitionSamplerSettings.reach_candidates: expected >= 1");
  require(s.trace_resolution > 0, "TransitionSamplerSettings.trace_resolution: expected > 0");
  require(s.trace_stride >= 1, "TransitionSamplerSettings.trace_stride: expected >= 1");
  require(std::isfinite(s.trace_clearance_release) && s.trace_clearance_release >= 0,
          "TransitionSamplerSettings.trace_clearance_release: expected a finite angle >= 0 rad, got " +
              std::to_string(s.trace_clearance_release));
  require(s.pretrace_stride >= 0 && s.pretrace_stride <= kMaxPretraceStride,
          "TransitionSamplerSettings.pretrace_stride: expected 0 to " + std::to_string(kMaxPretraceStride) + ", got " +
              std::to_string(s.pretrace_stride));
  require(s.relax_after >= 1, "TransitionSamplerSettings.relax_after: expected >= 1");
  require(s.relax_position >= 0 && s.relax_angle >= 0, "TransitionSamplerSettings: expected non-negative relax steps");
  require(s.goal_position_tolerance > 0, "TransitionSamplerSettings.goal_position_tolerance: expected > 0 m");
  require(s.goal_angle_tolerance > 0, "TransitionSamplerSettings.goal_angle_tolerance: expected > 0 rad");
  require(!s.potential_scales.empty() && s.potential_scales.size() <= kMaxPotentialScales,
          "TransitionSamplerSettings.potential_scales: expected 1 to " + std::to_string(kMaxPotentialScales) +
              " scales, got " + std::to_string(s.potential_scales.size()));
  for (size_t i = 0; i < s.potential_scales.size(); ++i) {
    const double scale = s.potential_scales[i];
    require(std::isfinite(scale) && scale >= 0 && scale <= kMaxPotentialScale,
            "TransitionSamplerSettings.potential_scales[" + std::to_string(i) + "]: expected a finite scale 0 to " +
                std::to_string(static_cast<int>(kMaxPotentialScale)) + ", got " + std::to_string(scale));
  }
  require(std::isfinite(s.ik_seed_distance) && s.ik_seed_distance >= 0,
          "TransitionSamplerSettings.ik_seed_distance: expected a finite distance >= 0, got " +
              std::to_string(s.ik_seed_distance));
  require(s.draws_ahead >= 1 && s.draws_ahead <= kMaxDrawsAhead,
          "TransitionSamplerSettings.draws_ahead: expected 1 to " + std::to_string(kMaxDrawsAhead) + ", got " +
              std::to_string(s.draws_ahead));
  checkScoreSettings(s.score);
}

namespace {

/// Which of `n` equal cells over [lo, hi] holds x; values outside go to the end cells.
int cellOf(double x, double lo, double hi, int n) {
  return std::clamp(static_cast<int>(std::floor((x - lo) / (hi - lo) * n)), 0, n - 1);
}

/// The angle about the vertical that turns the horizontal part of `axis` (world frame) onto the
/// horizontal direction `toward`; 0 when either is (nearly) vertical or zero.
double turnToward(const Eigen::Vector3d& axis, const Eigen::Vector2d& toward) {
  if (axis.head<2>().norm() <= 1e-6 || toward.norm() <= 1e-6) return 0.0;
  return std::atan2(toward.y(), toward.x()) - std::atan2(axis.y(), axis.x());
}

/// `pose` turned about the vertical through its origin by `angle`.
Pose turnedAboutVertical(const Pose& pose, double angle) {
  Pose out = pose;
  out.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose.linear();
  return out;
}

/// `pose` moved `offset` back along the horizontal direction `approach` and `lateral` to its left
/// (unmoved when it has none).
void moveBack(Pose& pose, const Eigen::Vector2d& approach, double offset, double lateral) {
  if (approach.norm() <= 1e-6) return;
  const Eigen::Vector2d along = approach.normalized();
  pose.translation().head<2>() += -offset * along + lateral * Eigen::Vector2d(-along.y(), along.x());
}

/// `direction` turned by `angle` about the vertical.
Eigen::Vector2d turned(const Eigen::Vector2d& direction, double angle) {
  return Eigen::Rotation2Dd(angle) * direction;
}

/// `goal` turned about the world's vertical through its origin so that the horizontal part of the
/// held object's axis points along the horizontal direction from `start` to `goal` turned by the
/// problem's goal_lean_angle; its spin about that axis is then taken from `start` (the minimal
/// rotation tilting the start's axis onto the goal's), because a spin the demonstration never made
/// would make the DMP tilt the object early. Then moved back and across that direction as the
/// demonstration ends.
Pose uprightGoal(const Pose& start, const Pose& goal, const MotorActionProblem& problem) {
  const Eigen::Vector3d& axis = problem.upright_axis;
  const Eigen::Vector2d approach = (goal.translation() - start.translation()).head<2>();
  Eigen::Vector3d a = goal.linear() * axis;
  a = Eigen::AngleAxisd(turnToward(a, turned(approach, problem.goal_lean_angle)), Eigen::Vector3d::UnitZ()) * a;
  Pose out = goal;
  moveBack(out, approach, problem.goal_approach_offset, problem.goal_lateral_offset);
  const Eigen::Vector3d a_start = start.linear() * axis;
  out.linear() = (Eigen::Quaterniond::FromTwoVectors(a_start, a) * Eigen::Quaterniond(start.linear()))
                     .normalized()
                     .toRotationMatrix();
  return out;
}

/// `goal` turned about the vertical so that the tool's heading axis points along the horizontal
/// direction from `start` to `goal`, then moved back and across that direction as the
/// demonstration ends.
Pose headedGoal(const Pose& start, const Pose& goal, const MotorActionProblem& problem) {
  const Eigen::Vector2d approach = (goal.translation() - start.translation()).head<2>();
  Pose out = turnedAboutVertical(goal, turnToward(goal.linear() * problem.heading_axis, approach));
  moveBack(out, approach, problem.goal_approach_offset, problem.goal_lateral_offset);
  return out;
}

}  // namespace

std::vector<ContactCount> rankedContacts(const ContactCounts& counts) {
  std::vector<ContactCount> ranked;
  for (const auto& [pair, count] : counts) ranked.push_back({pair.first, pair.second, count});
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const ContactCount& a, const ContactCount& b) { return a.count > b.count; });
  return ranked;
}

Pose alignedGoal(const MotorActionProblem& problem, const Pose& start, const Pose& goal) {
  return problem.heading_axis.isZero() ? uprightGoal(start, goal, problem) : headedGoal(start, goal, problem);
}

Pose nominalGoal(const MotorActionProblem& problem) {
  return alignedGoal(problem, problem.robot.toolPose(problem.start), problem.goal_region.centre());
}

// --- one thread's evaluation ---------------------------------------------------------------------

/// What evaluating a draw needs of its own: an IK solver (its random generator reseeded per draw),
/// a DMP (configure() changes it) and the rollout's buffer. One per thread.
struct TransitionSampler::Evaluator {
  Evaluator(const MotorActionProblem& problem, const TransitionSamplerSettings& settings)
      : ik(problem.robot, transitionIkSettings(settings, 0)), dmp(problem.dmp) {}

  IkSolver ik;
  CartesianDmp dmp;
  DmpRollout rollout;
  /// Whether evaluate()'s last rollout, as rolled out (before any trace), spilled, did not deliver
  /// or missed its goal: what learn_action learns of the draw's place.
  bool action_failed = false;
  /// Whether evaluate()'s last rollout passed the action's checks and the pretrace, and was traced.
  bool traced = false;

  /// The rollout's samples that the IK trace follows (every trace_stride-th, and the last).
  std::vector<Pose> tracedSamples(int stride, std::vector<double>* times) const {
    std::vector<Pose> poses;
    const size_t n = rollout.size();
    const auto keep = [&](size_t i) {
      poses.push_back(rollout.poses[i]);
      if (times) times->push_back(rollout.times[i]);
    };
    for (size_t i = 1; i < n; i += stride) keep(i);
    // The loop took samples 1, 1 + stride, ...: the last one unless n - 2 is a multiple of the stride.
    if (n > 1 && (n - 2) % stride != 0) keep(n - 1);
    return poses;
  }

  /// `potential`: the field the DMP is rolled out in (the problem's, or one of the sampler's scaled ones).
  CandidateOutcome evaluate(const TransitionSampler& sampler, const ObstaclePotential& potential,
                            const Eigen::VectorXd& q, const Pose& goal, TransitionCandidate& out, bool complete,
                            TransitionSamplerStats& stats);

  /// Whether a coarse trace of `poses` from `q` (TransitionSamplerSettings::pretrace_stride), its
  /// states clear as `clear` says, is not refused; when it is, counts what the refused state met.
  bool pretrace(const TransitionSampler& sampler, const Eigen::VectorXd& q, const std::vector<Pose>& poses,
                const std::function<bool(const Eigen::VectorXd&)>& clear, const CollisionWorld& world,
                ContactCounts& contacts);
};

/// A region draw, chosen in order by the caller's thread.
struct TransitionSampler::Draw {
  long index = 0;
  Pose pose = Pose::Identity();
  int cell = 0;          ///< reachCell of its arm tip pose
  int action_cell = 0;   ///< actionCell of its pose
  int scale = 0;         ///< the potential it rolls out in: an index into potential_scales
  bool clear = false;    ///< the held object and the hand clear the obstacles (CollisionWorld::handClear)
  Eigen::VectorXd seed;  ///< where its IK starts: an earlier draw's solution near it, or the start
};

/// A draw's evaluation: its outcome, the candidate, and the counts it adds.
struct TransitionSampler::Outcome {
  CandidateOutcome outcome = CandidateOutcome::NoIk;
  bool action_failed = false;  ///< Evaluator::action_failed of its rollout, where it reached one
  bool traced = false;         ///< Evaluator::traced of its rollout
  TransitionCandidate candidate;
  TransitionSamplerStats stats;
};

/// The draws ahead, oldest first, and the threads that evaluate them. A slot's draw is chosen by the
/// caller's thread; any thread may evaluate it; the caller takes the outcomes in order.
struct TransitionSampler::Pipeline {
  struct Slot {
    explicit Slot(const Draw& d) : draw(d) {}
    Draw draw;
    bool taken = false;  ///< a thread is evaluating it (or has)
    bool done = false;
    Outcome outcome;
    std::exception_ptr error;
  };
  std::deque<Slot> slots;  // push_back and pop_front keep references to the other slots valid
  std::mutex mutex;
  std::condition_variable work, finished;
  bool closing = false;
  std::vector<std::unique_ptr<Evaluator>> evaluators;
  std::vector<std::thread> threads;

  Slot* untaken() {
    for (Slot& slot : slots) {
      if (!slot.taken) return &slot;
    }
    return nullptr;
  }
};

namespace {

void add(TransitionSamplerStats& to, const TransitionSamplerStats& from) {
  to.transition_draws += from.transition_draws;
  to.transition_no_ik += from.transition_no_ik;
  to.transition_in_collision += from.transition_in_collision;
  to.transition_tool_in_collision += from.transition_tool_in_collision;
  to.transition_out_of_reach += from.transition_out_of_reach;
  to.transition_other_solutions += from.transition_other_solutions;
  to.transition_self_motion += from.transition_self_motion;
  to.rollouts_invalid += from.rollouts_invalid;
  to.rollouts_spilling += from.rollouts_spilling;
  to.rollouts_goal_missed += from.rollouts_goal_missed;
  to.rollouts_below_threshold += from.rollouts_below_threshold;
  to.rollouts_undelivered += from.rollouts_undelivered;
  to.rollouts_undelivered_traced += from.rollouts_undelivered_traced;
  to.rollouts_invalid_pretrace += from.rollouts_invalid_pretrace;
  to.rollouts_accepted += from.rollouts_accepted;
  for (const auto& [pair, count] : from.start_contacts) to.start_contacts[pair] += count;
  for (const auto& [pair, count] : from.trace_contacts) to.trace_contacts[pair] += count;
  // rollouts_per_scale and traced_per_scale are the sampler's own: record() counts them, a draw's
  // stats never hold them.
}

/// Counts each body pair in contact at `q` once into `counts`.
void countContacts(const CollisionWorld& world, const Eigen::VectorXd& q, ContactCounts& counts) {
  for (const Contact& c : world.contacts(q)) ++counts[{c.first, c.second}];
}

/// A trace's state excused from the grown obstacles: within `release` (max-norm) of `near`, and clear
/// of `world` itself.
bool released(const CollisionWorld& world, const Eigen::VectorXd& near, double release, const Eigen::VectorXd& q) {
  return (q - near).cwiseAbs().maxCoeff() <= release && world.isValid(q);
}

/// The segment from q0 to q1, at steps of at most `resolution`, clears `grown`, except at states
/// `released` near `near`. When it does not, `scratch` holds the first state that refuses it.
bool clearMotion(const CollisionWorld& grown, const CollisionWorld& world, const Eigen::VectorXd& near, double release,
                 const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double resolution, Eigen::VectorXd& scratch) {
  const auto excused = [&](const Eigen::VectorXd& q) { return released(world, near, release, q); };
  return firstUnexcusedStep(grown, q0, q1, segmentSteps(q0, q1, resolution), 0, excused, scratch) < 0;
}

/// The first configuration in collision on the segment from q0 to q1 at steps of at most
/// `resolution` (max-norm), q1 when none is found between (its check refused the step).
Eigen::VectorXd firstInCollision(const CollisionWorld& world, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                 double resolution) {
  const long steps = segmentSteps(q0, q1, resolution);
  const long k = firstSegmentStep(q0, q1, steps, [&](const Eigen::VectorXd& q) { return world.inCollision(q); });
  Eigen::VectorXd q;
  segmentPoint(q0, q1, k < 0 ? steps : k, steps, q);
  return q;
}

/// SplitMix64 (Steele, Lea and Flood 2014): the seed of draw `index`'s own random stream.
std::uint64_t drawSeed(std::uint64_t seed, long index) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (static_cast<std::uint64_t>(index) + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

// --- the sampler ------------------------------------------------------------------------------------

TransitionSampler::TransitionSampler(const MotorActionProblem& problem, const TransitionSamplerSettings& settings,
                                     std::uint64_t seed)
    : TransitionSampler(problem, settings, seed, true) {}

TransitionSampler::TransitionSampler(ProblemChecked, const MotorActionProblem& problem,
                                     const TransitionSamplerSettings& settings, std::uint64_t seed)
    : TransitionSampler(problem, settings, seed, false) {}

TransitionSampler::TransitionSampler(const MotorActionProblem& problem, const TransitionSamplerSettings& settings,
                                     std::uint64_t seed, bool check_problem)
    : problem_(problem),
      settings_(settings),
      seed_(seed),
      rng_(seed),
      region_(problem.transition_region),
      reach_(problem.robot.reachSphere()) {
  for (const Obstacle& o : problem.world.obstacles()) obstacle_names_.insert(o.name);
  checkSamplerSettings(settings);
  if (check_problem) checkProblem(problem);
  own_ = std::make_unique<Evaluator>(problem, settings_);
  own_->ik.reseed(seed ^ 0x9e3779b97f4a7c15ULL);
  template_ = problem.dmp.templateRollout();
  for (const double scale : settings_.potential_scales) {
    ObstaclePotentialSettings scaled = problem.potential.settings();
    scaled.static_gain *= scale;
    scaled.dynamic_gain *= scale;
    potentials_.emplace_back(scaled);
    potentials_.back().add(problem.potential.superquadrics());
  }
  stats_.rollouts_per_scale.assign(potentials_.size(), 0);
  stats_.traced_per_scale.assign(potentials_.size(), 0);
  const Eigen::Vector3d demonstrated =
      problem.dmp.demonstrationStart().translation() - problem.dmp.demonstrationGoal().translation();
  demonstration_reach_ = demonstrated.head<2>().norm();
  demonstration_height_ = demonstrated.z();
  if (settings_.relative_similarity) settings_.score.reference_distance = reproductionDistance();
  stats_.similarity_reference = settings_.score.reference_distance;
}

TransitionSampler::~TransitionSampler() {
  if (!pipeline_) return;
  {
    std::lock_guard<std::mutex> lock(pipeline_->mutex);
    pipeline_->closing = true;
  }
  pipeline_->work.notify_all();
  for (std::thread& thread : pipeline_->threads) thread.join();
}

void TransitionSampler::setThreads(int threads) {
  require(threads >= 1 && threads <= kMaxSamplerThreads,
          "TransitionSampler: expected 1 to " + std::to_string(kMaxSamplerThreads) + " threads, got " +
              std::to_string(threads));
  require(!pipeline_, "TransitionSampler::setThreads: the sampler has already begun drawing");
  threads_ = threads;
}

Pose TransitionSampler::drawTransitionPose(std::mt19937_64& rng) const {
  const Pose pose = region_.sample(rng);
  if (problem_.heading_axis.isZero()) return pose;
  // A headed tool faces the target from wherever it starts.
  const Eigen::Vector3d target = problem_.goal_region.T0_w().translation();
  const Eigen::Vector2d toward = (target - pose.translation()).head<2>();
  return turnedAboutVertical(pose, turnToward(pose.linear() * problem_.heading_axis, toward));
}

Pose TransitionSampler::goalFor(const Pose& start, std::mt19937_64& rng) const {
  return goalFor(start, problem_.goal_region.sample(rng));
}

Pose TransitionSampler::goalFor(const Pose& start, const Pose& goal) const {
  return settings_.align_goal_yaw ? alignedGoal(problem_, start, goal) : goal;
}

double TransitionSampler::reproductionDistance() {
  // Its own seed: the unit is a property of the problem (demonstration, regions), not of a plan.
  std::mt19937_64 rng(0x5eed5eedULL);
  std::vector<double> distances;
  for (int k = 0; k < settings_.reference_rollouts; ++k) {
    const Pose start = drawTransitionPose(rng);
    const Pose goal = goalFor(start, rng);
    own_->dmp.configure(start, goal);
    own_->dmp.rollout(nullptr, {}, own_->rollout);
    std::vector<Pose> poses = own_->tracedSamples(settings_.trace_stride, nullptr);
    poses.insert(poses.begin(), start);  // as a fully traced candidate is scored
    distances.push_back(
        similarityCost(poses, goal, template_.poses, own_->dmp.demonstrationGoal(), settings_.score.similarity));
  }
  if (distances.empty()) return settings_.score.reference_distance;
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  return std::max(distances[distances.size() / 2], settings_.score.min_distance);
}

TransitionSampler::Draw TransitionSampler::choose() {
  const Pose tip_from_tool = problem_.robot.options().tool.inverse();
  // Of reach_candidates draws, those whose held object and hand clear the obstacles (the bodies the
  // tool pose alone places: a test far cheaper than the IK it saves, which would only find the arm in
  // collision); of those, the ones that leave them clear at the draw's nominal goal too (the goal
  // region's centre turned to the draw: in a ring of obstacles around the target only a narrow range
  // of approaches and spins puts the hand in the gap where the action happens); and of those the one
  // whose arm tip pose lies in the cell with the best record so far: (reached + 1) / (tried + 2), so
  // untried cells count as even odds and are explored before cells that keep failing. Ties go to the
  // earlier draw. The draws are taken in the order of their odds and checked only until one passes
  // both tests: this runs on the planner's thread, ahead of the threads that evaluate the draws.
  struct Candidate {
    Pose pose;
    int cell, action_cell;
    double odds;
  };
  const int n = settings_.reach_candidates;
  const Pose goal_centre = problem_.goal_region.centre();
  std::vector<Candidate> candidates(static_cast<size_t>(n));
  std::vector<int> order(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    Candidate& c = candidates[k];
    c.pose = drawTransitionPose(rng_);
    c.cell = reachCell(c.pose * tip_from_tool);
    c.odds = (reach_reached_[c.cell] + 1.0) / (reach_tried_[c.cell] + 2.0);
    c.action_cell = actionCell(c.pose, goal_centre);
    if (settings_.learn_action) {
      c.odds *= (action_passed_[c.action_cell] + 1.0) / (action_tried_[c.action_cell] + 2.0);
    }
  }
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return candidates[a].odds > candidates[b].odds; });
  const auto acts = [&](const Pose& pose) { return problem_.world.handClear(goalFor(pose, goal_centre)); };
  int chosen = -1, first_clear = -1;
  for (int k = 0; k < n && chosen < 0; ++k) {
    const Candidate& c = candidates[order[k]];
    if (!problem_.world.handClear(c.pose)) continue;
    if (first_clear < 0) first_clear = order[k];
    if (!settings_.prefer_clear_goal || acts(c.pose)) chosen = order[k];
  }
  if (chosen < 0) chosen = first_clear;
  Draw draw;
  draw.index = next_draw_++;
  draw.scale = static_cast<int>(draw.index % static_cast<long>(potentials_.size()));
  draw.clear = chosen >= 0;
  if (chosen < 0) chosen = order[0];
  draw.pose = candidates[chosen].pose;
  draw.cell = candidates[chosen].cell;
  draw.action_cell = candidates[chosen].action_cell;
  draw.seed = ikSeed(draw.pose);
  return draw;
}

Eigen::VectorXd TransitionSampler::ikSeed(const Pose& pose) const {
  // The nearest of the recent collision-free solutions, when its tool pose is near (a metre of
  // position weighs as 2 rad of turn): IK from there converges in fewer steps and more often than from
  // the start, which is far from the target. Otherwise the start.
  const Eigen::VectorXd* best = &problem_.start;
  double nearest = settings_.ik_seed_distance;
  for (const auto& [solved_pose, q] : solutions_) {
    const double position = (solved_pose.translation() - pose.translation()).norm();
    if (position >= nearest) continue;  // no turn can bring it nearer
    const double d = position + 0.5 * Eigen::AngleAxisd(solved_pose.linear().transpose() * pose.linear()).angle();
    if (d < nearest) {
      nearest = d;
      best = &q;
    }
  }
  return *best;
}

TransitionSampler::Outcome TransitionSampler::attempt(Evaluator& evaluator, const Draw& draw) const {
  Outcome result;
  TransitionSamplerStats& stats = result.stats;
  stats.transition_draws = 1;
  const Pose tip_from_tool = problem_.robot.options().tool.inverse();
  if (!draw.clear) {
    ++stats.transition_in_collision;
    ++stats.transition_tool_in_collision;
    for (const Contact& c : problem_.world.handContacts(draw.pose)) ++stats.start_contacts[{c.first, c.second}];
    result.outcome = CandidateOutcome::StartInCollision;
    return result;
  }
  if (((draw.pose * tip_from_tool).translation() - reach_.first).norm() > reach_.second) {
    ++stats.transition_no_ik;
    ++stats.transition_out_of_reach;
    result.outcome = CandidateOutcome::NoIk;
    return result;
  }
  // The draw's own random stream: its outcome does not depend on which thread evaluates it, or when.
  const std::uint64_t seed = drawSeed(seed_, draw.index);
  evaluator.ik.reseed(seed);
  IkResult ik = evaluator.ik.solve(draw.pose, draw.seed);
  if (ik.success && project_ && !project_(ik.q)) ik.success = false;
  if (!ik.success) {
    ++stats.transition_no_ik;
    result.outcome = CandidateOutcome::NoIk;
  } else if (!problem_.world.isValid(ik.q) && !otherSolution(evaluator, draw.pose, ik.q, stats)) {
    ++stats.transition_in_collision;
    countContacts(problem_.world, ik.q, stats.start_contacts);
    result.outcome = CandidateOutcome::StartInCollision;
  } else {
    std::mt19937_64 rng(seed ^ 0x5851f42d4c957f2dULL);
    const Pose goal = goalFor(problem_.robot.toolPose(ik.q), rng);
    result.outcome = evaluator.evaluate(*this, potentials_[draw.scale], ik.q, goal, result.candidate, false, stats);
    result.action_failed = evaluator.action_failed;
    result.traced = evaluator.traced;
  }
  return result;
}

CandidateOutcome TransitionSampler::record(const Draw& draw, Outcome&& result, TransitionCandidate& out) {
  const CandidateOutcome outcome = result.outcome;
  add(stats_, result.stats);
  // Every outcome but these two comes from a rollout: the draw had a collision-free IK solution.
  const bool rolled_out = outcome != CandidateOutcome::NoIk && outcome != CandidateOutcome::StartInCollision;
  if (draw.clear) {  // out of reach counts against its cell too
    ++reach_tried_[draw.cell];
    if (rolled_out) ++reach_reached_[draw.cell];
  }
  if (rolled_out) {  // the rollout's own fate, whatever the trace (or the pretrace) made of it
    ++action_tried_[draw.action_cell];
    if (!result.action_failed) ++action_passed_[draw.action_cell];
    ++stats_.rollouts_per_scale[draw.scale];
    if (result.traced) ++stats_.traced_per_scale[draw.scale];
  }
  // The paper relaxes the region when valid sampling keeps failing, so that exploration goes on.
  if (outcome == CandidateOutcome::NoIk || outcome == CandidateOutcome::StartInCollision) {
    if (++failures_since_success_ >= settings_.relax_after && stats_.region_relaxations < settings_.max_relaxations) {
      Vector6d step;
      step << Eigen::Vector3d::Constant(settings_.relax_position), Eigen::Vector3d::Constant(settings_.relax_angle);
      region_ = region_.relaxed(step);
      ++stats_.region_relaxations;
      failures_since_success_ = 0;
    }
  } else {
    failures_since_success_ = 0;
  }
  // A collision-free solution (one that reached a rollout) seeds later draws near it.
  if (settings_.ik_seed_distance > 0 && result.candidate.q.size() > 0) {
    const std::pair<Pose, Eigen::VectorXd> solved(draw.pose, result.candidate.q);
    if (static_cast<int>(solutions_.size()) < kIkSeeds) {
      solutions_.push_back(solved);
    } else {
      solutions_[next_solution_] = solved;
    }
    next_solution_ = (next_solution_ + 1) % kIkSeeds;
  }
  if (outcome == CandidateOutcome::Accepted) {
    out = std::move(result.candidate);
    out.id = next_id_++;
  }
  return outcome;
}

void TransitionSampler::startPipeline() {
  pipeline_ = std::make_unique<Pipeline>();
  for (int k = 0; k < settings_.draws_ahead; ++k) pipeline_->slots.emplace_back(choose());
  // No more threads than draws ahead: the others would find nothing to evaluate.
  for (int t = 1; t < std::min(threads_, settings_.draws_ahead); ++t) {
    pipeline_->evaluators.push_back(std::make_unique<Evaluator>(problem_, settings_));
    Evaluator& evaluator = *pipeline_->evaluators.back();
    pipeline_->threads.emplace_back([this, &evaluator] { work(evaluator); });
  }
}

void TransitionSampler::evaluateSlot(Evaluator& evaluator, void* slot_pointer, std::unique_lock<std::mutex>& lock) {
  auto& slot = *static_cast<Pipeline::Slot*>(slot_pointer);
  slot.taken = true;
  lock.unlock();
  Outcome result;
  std::exception_ptr error;
  try {
    result = attempt(evaluator, slot.draw);
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  slot.outcome = std::move(result);
  slot.error = error;
  slot.done = true;
  pipeline_->finished.notify_all();
}

void TransitionSampler::work(Evaluator& evaluator) {
  Pipeline& p = *pipeline_;
  std::unique_lock<std::mutex> lock(p.mutex);
  for (;;) {
    p.work.wait(lock, [&] { return p.closing || p.untaken(); });
    if (p.closing) return;
    evaluateSlot(evaluator, p.untaken(), lock);
  }
}

CandidateOutcome TransitionSampler::sample(TransitionCandidate& out, const std::function<bool()>& stop_requested) {
  if (!pipeline_) startPipeline();
  Pipeline& p = *pipeline_;
  std::unique_lock<std::mutex> lock(p.mutex);
  Pipeline::Slot& front = p.slots.front();
  // Until the next draw's outcome is known, this thread evaluates the draws nobody has taken, the
  // next one first, then waits.
  while (!front.done) {
    if (Pipeline::Slot* slot = p.untaken()) {
      evaluateSlot(*own_, slot, lock);
      continue;
    }
    p.finished.wait_for(lock, std::chrono::milliseconds(2));
    if (front.done || !stop_requested) continue;
    lock.unlock();  // the callback may wait for Python's lock
    const bool stop = stop_requested();
    lock.lock();
    if (stop && !front.done) return CandidateOutcome::Stopped;
  }
  const Draw draw = front.draw;
  Outcome result = std::move(front.outcome);
  const std::exception_ptr error = front.error;
  p.slots.pop_front();
  lock.unlock();
  if (error) std::rethrow_exception(error);
  const CandidateOutcome outcome = record(draw, std::move(result), out);
  Draw next = choose();  // with what this outcome taught
  lock.lock();
  p.slots.emplace_back(next);
  lock.unlock();
  p.work.notify_one();
  return outcome;
}

int TransitionSampler::reachCell(const Pose& tip) const {
  // Robot-neutral features of an arm tip pose, about the arm's reach sphere: the distance from its
  // centre (5 cells over the radius), and the tip frame's z axis against the horizontal direction
  // out from the centre (4 cells of the cosine) and against the vertical (3 cells).
  const Eigen::Vector3d offset = tip.translation() - reach_.first;
  Eigen::Vector3d outward(offset.x(), offset.y(), 0.0);
  outward = outward.norm() > 1e-9 ? outward.normalized() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d axis = tip.linear().col(2);
  const int distance = cellOf(offset.norm() / reach_.second, 0.0, 1.0, 5);
  const int heading = cellOf(axis.dot(outward), -1.0, 1.0, 4);
  const int vertical = cellOf(axis.z(), -1.0, 1.0, 3);
  return (distance * 4 + heading) * 3 + vertical;
}

int TransitionSampler::actionCell(const Pose& pose, const Pose& goal_centre) const {
  // Robot-neutral features of a transition pose about the goal region's centre, in the
  // demonstration's own units: how far the DMP stretches the demonstrated approach, and from which
  // side of the tool it comes.
  const Eigen::Vector3d offset = goal_centre.translation() - pose.translation();
  const Eigen::Vector2d toward = offset.head<2>();
  const Eigen::Vector3d heading =
      pose.linear() * (problem_.heading_axis.isZero() ? Eigen::Vector3d::UnitX() : problem_.heading_axis);
  const double scale = std::max(demonstration_reach_, 0.05);
  const int distance = cellOf(toward.norm() / scale, 0.0, 2.0, 6);
  const double turn = std::atan2(heading.x() * toward.y() - heading.y() * toward.x(), heading.head<2>().dot(toward));
  const int side = cellOf(turn, -M_PI, M_PI, 8);
  const int height = cellOf(-offset.z() - demonstration_height_, -0.15, 0.15, 3);
  return (distance * 8 + side) * 3 + height;
}

bool TransitionSampler::otherSolution(Evaluator& evaluator, const Pose& pose, Eigen::VectorXd& q,
                                      TransitionSamplerStats& stats) const {
  // Other branches first (from random seeds: elbow up or down, the wrist flipped), then the colliding
  // solution's own branch swung clear: a repair near an obstacle, which IK seeds from nearby then
  // follow, is the last resort.
  for (int k = 0; k < settings_.collision_retries; ++k) {
    IkResult other = evaluator.ik.solve(pose, evaluator.ik.randomConfiguration());
    if (!other.success || (project_ && !project_(other.q)) || !problem_.world.isValid(other.q)) continue;
    ++stats.transition_other_solutions;
    q = std::move(other.q);
    return true;
  }
  if (settings_.self_motion_steps > 0) {
    const auto clear = [&](Eigen::VectorXd& c) { return (!project_ || project_(c)) && problem_.world.isValid(c); };
    if (auto swung =
            evaluator.ik.alongSelfMotion(pose, q, settings_.self_motion_step, settings_.self_motion_steps, clear)) {
      ++stats.transition_self_motion;
      q = std::move(*swung);
      return true;
    }
  }
  return false;
}

bool TransitionSampler::spills(const std::vector<Pose>& rollout, const Pose& goal) const {
  if (problem_.spill_tilt >= M_PI) return false;
  const Eigen::Vector3d axis = problem_.upright_axis.normalized();  // in the tool frame
  const double min_cos = std::cos(problem_.spill_tilt);
  for (const Pose& pose : rollout) {
    const double horizontal = (pose.translation() - goal.translation()).head<2>().norm();
    if (horizontal > problem_.spill_radius && (pose.linear() * axis).z() < min_cos) return true;
  }
  return false;
}

CandidateOutcome TransitionSampler::evaluate(const Eigen::VectorXd& q, const Pose& goal, TransitionCandidate& out,
                                            bool complete) {
  TransitionSamplerStats stats;
  const CandidateOutcome outcome = own_->evaluate(*this, problem_.potential, q, goal, out, complete, stats);
  add(stats_, stats);
  if (outcome == CandidateOutcome::Accepted) out.id = next_id_++;
  return outcome;
}

bool TransitionSampler::Evaluator::pretrace(const TransitionSampler& sampler, const Eigen::VectorXd& q,
                                            const std::vector<Pose>& poses,
                                            const std::function<bool(const Eigen::VectorXd&)>& clear,
                                            const CollisionWorld& world, ContactCounts& contacts) {
  const MotorActionProblem& problem = sampler.problem_;
  const TransitionSamplerSettings& settings = sampler.settings_;
  const long n = static_cast<long>(poses.size());
  if (settings.pretrace_stride == 0 || n == 0) return true;
  // The trace must reach the pose by which the rollout delivers, and min_completion of the samples.
  const long completes = static_cast<long>(std::ceil(settings.score.min_completion * n - 1e-9));
  const long delivers = static_cast<long>(deliveryPrefix(problem.delivery, problem.upright_axis, poses));
  const long reach = std::clamp(std::max(completes, delivers), 1L, n);
  std::vector<Pose> coarse;
  for (long i = settings.pretrace_stride; i < reach; i += settings.pretrace_stride) coarse.push_back(poses[i - 1]);
  coarse.push_back(poses[reach - 1]);
  // The trace's own steps, each checked at its end only: a step the trace would take in one
  // direction or another whatever the states between, the trace's rule refusing it where it would.
  IkTraceSettings coarse_settings = settings.trace;
  coarse_settings.max_joint_jump = settings.trace.max_joint_jump * settings.pretrace_stride;
  Eigen::VectorXd refused;
  const IkTrace trace = ik.trace(coarse, q, coarse_settings, [&](const Eigen::VectorXd&, const Eigen::VectorXd& to) {
    if (clear(to)) return true;
    refused = to;
    return false;
  });
  if (!trace.blocked) return true;  // it reached the pose, or IK alone stopped it: the trace decides
  // The arm against itself depends on where in its null space the trace runs, which the coarse trace
  // follows only roughly (a folded arm's links pass each other by millimetres): only a state that
  // meets an obstacle rejects the rollout.
  const std::vector<Contact> met = world.contacts(refused);
  const auto obstacle = [&](const Contact& c) {
    return sampler.obstacle_names_.count(c.first) > 0 || sampler.obstacle_names_.count(c.second) > 0;
  };
  if (std::none_of(met.begin(), met.end(), obstacle)) return true;
  for (const Contact& c : met) ++contacts[{c.first, c.second}];
  return false;
}

CandidateOutcome TransitionSampler::Evaluator::evaluate(const TransitionSampler& sampler,
                                                        const ObstaclePotential& potential, const Eigen::VectorXd& q,
                                                        const Pose& goal, TransitionCandidate& out, bool complete,
                                                        TransitionSamplerStats& stats) {
  const MotorActionProblem& problem = sampler.problem_;
  const TransitionSamplerSettings& settings = sampler.settings_;
  const Pose start = problem.robot.toolPose(q);
  traced = false;
  dmp.configure(start, goal);
  dmp.rollout(&potential, problem.control_points, rollout);

  std::vector<double> times;
  const std::vector<Pose> poses = tracedSamples(settings.trace_stride, &times);
  out = TransitionCandidate{};
  out.q = q;
  out.goal = goal;
  const bool spilling = sampler.spills(rollout.poses, goal);
  const Pose& end = rollout.poses.back();
  const double position_error = (end.translation() - goal.translation()).norm();
  const double angle_error = Eigen::AngleAxisd(end.linear().transpose() * goal.linear()).angle();
  const bool goal_missed =
      position_error > settings.goal_position_tolerance || angle_error > settings.goal_angle_tolerance;
  action_failed = spilling || goal_missed;
  if (spilling && !complete) {
    ++stats.rollouts_spilling;
    return CandidateOutcome::Spills;
  }
  // A rollout that does not deliver even where IK would follow all of it is rejected before its
  // trace (the executed motion is a part of it, checked again below).
  if (!complete) {
    const std::string failure = deliveryFailure(problem.delivery, problem.upright_axis, problem.spill_tilt, poses);
    if (!failure.empty()) {
      action_failed = true;
      out.undelivered = failure;
      ++stats.rollouts_undelivered;
      return CandidateOutcome::Undelivered;
    }
  }
  // IsValid of Algorithm 2, checked as the trace goes: the motion the robot would execute, with the
  // held object, collision-free, and clear of the grown obstacles away from the transition. A collision
  // ends the executed motion where it would begin.
  const CollisionWorld* grown = !complete && settings.trace_clearance && problem.trace_clearance_world
                                    ? &*problem.trace_clearance_world
                                    : nullptr;
  // The trace's rule for a state (clearMotion's): clear of the grown obstacles, or released near q.
  const auto clear = [&](const Eigen::VectorXd& c) {
    if (grown == nullptr) return problem.world.isValid(c);
    return released(problem.world, q, settings.trace_clearance_release, c) || grown->isValid(c);
  };
  if (!complete &&
      !pretrace(sampler, q, poses, clear, grown != nullptr ? *grown : problem.world, stats.trace_contacts)) {
    ++stats.rollouts_invalid;
    ++stats.rollouts_invalid_pretrace;
    return CandidateOutcome::RolloutInvalid;
  }
  Eigen::VectorXd refused_from, refused_to, refused_at, scratch;  // the last step the trace was refused
  const auto collision_free = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    if (grown != nullptr ? clearMotion(*grown, problem.world, q, settings.trace_clearance_release, from, to,
                                       settings.trace_resolution, scratch)
                         : problem.world.isMotionValid(from, to, settings.trace_resolution)) {
      return true;
    }
    refused_from = from;
    refused_to = to;
    if (grown != nullptr) refused_at = scratch;  // the state that refused it, past any excused near q
    return false;
  };
  traced = true;
  const IkTrace trace = ik.trace(poses, q, settings.trace, collision_free);
  if (trace.blocked) {
    if (grown != nullptr) {
      countContacts(*grown, refused_at, stats.trace_contacts);  // contacts with the grown obstacles
    } else {
      countContacts(problem.world, firstInCollision(problem.world, refused_from, refused_to, settings.trace_resolution),
                    stats.trace_contacts);
    }
  }

  out.times.push_back(0.0);
  out.poses.push_back(start);
  out.trace.push_back(q);
  for (int i = 0; i < trace.traced; ++i) {
    out.times.push_back(times[i]);
    out.poses.push_back(poses[i]);
    out.trace.push_back(trace.path[i]);
  }
  out.score = scoreRollout(out.poses, goal, sampler.template_.poses, dmp.demonstrationGoal(), trace, settings.score);
  if (trace.blocked) {
    ++stats.rollouts_invalid;
    // The DMP alone has no other motion: its collision is its failure. A transition's executed motion
    // is the part before the collision, judged below (completion, delivery) like any other trace.
    if (complete) {
      out.score.accepted = false;
      return CandidateOutcome::RolloutInvalid;
    }
  }
  if (spilling) {
    out.score.accepted = false;
    ++stats.rollouts_spilling;
    return CandidateOutcome::Spills;
  }
  if (goal_missed) {
    out.score.accepted = false;
    ++stats.rollouts_goal_missed;
    return CandidateOutcome::GoalMissed;
  }
  // Solved means delivered: judge the motion that will be executed, the IK trace, not the rollout.
  std::vector<Pose> executed;
  executed.reserve(out.trace.size());
  for (const Eigen::VectorXd& qi : out.trace) executed.push_back(problem.robot.toolPose(qi));
  out.undelivered = deliveryFailure(problem.delivery, problem.upright_axis, problem.spill_tilt, executed);
  if (!out.undelivered.empty() && !complete) {
    out.score.accepted = false;
    ++stats.rollouts_undelivered;
    ++stats.rollouts_undelivered_traced;
    return CandidateOutcome::Undelivered;
  }
  if (!out.score.accepted) {
    ++stats.rollouts_below_threshold;
    return CandidateOutcome::BelowThreshold;
  }
  ++stats.rollouts_accepted;
  return CandidateOutcome::Accepted;
}

}  // namespace cmaplan
