#include "cmaplan/planning/hybrid_planner.hpp"

#include <ompl/base/ConstrainedSpaceInformation.h>
#include <ompl/base/Constraint.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/constraint/ProjectedStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cmaplan/collision/segment.hpp"
#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace ob = ompl::base;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The held object's axis stays vertical: f(q) = (a_x, a_y) of the axis a(q) in the world, with the
/// analytic Jacobian -S_xy [a]x J_omega(q) (co-dimension 2; 1 - a_z would have a zero gradient on
/// the manifold).
class UprightConstraint : public ob::Constraint {
 public:
  UprightConstraint(const RobotModel& robot, const Eigen::Vector3d& axis, double tolerance)
      : ob::Constraint(robot.dof(), 2, tolerance), robot_(robot), axis_(axis.normalized()) {}

  void function(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const override {
    const Eigen::Vector3d a = robot_.toolPose(x).linear() * axis_;
    out << a.x(), a.y();
  }

  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> out) const override {
    Pose tool;
    Jacobian jac;
    robot_.toolPoseAndJacobian(x, tool, jac);
    const Eigen::Vector3d a = tool.linear() * axis_;
    Eigen::Matrix3d skew;
    skew << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
    out = (-skew * jac.bottomRows<3>()).topRows<2>();
  }

 private:
  const RobotModel& robot_;
  Eigen::Vector3d axis_;
};

/// OMPL's discrete motion check made many states at a time: the states DiscreteMotionValidator
/// checks (the space's validSegmentCount steps, the first state taken as valid), on the collision
/// world's batched checks through `first_invalid(a, b, steps, first)`, the first invalid step or -1.
class BatchedMotionValidator : public ob::MotionValidator {
 public:
  using FirstInvalid = std::function<long(const Eigen::VectorXd&, const Eigen::VectorXd&, long, long)>;

  BatchedMotionValidator(const ob::SpaceInformationPtr& si, FirstInvalid first_invalid)
      : ob::MotionValidator(si), first_invalid_(std::move(first_invalid)) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = firstInvalid(s1, s2, steps(s1, s2)) < 0;
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const long steps = this->steps(s1, s2);
    const long k = firstInvalid(s1, s2, steps);
    if (k < 0) {
      ++valid_;
      return true;
    }
    last_valid.second = static_cast<double>(k - 1) / static_cast<double>(steps);
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
    ++invalid_;
    return false;
  }

 private:
  long steps(const ob::State* s1, const ob::State* s2) const {
    return std::max(1u, si_->getStateSpace()->validSegmentCount(s1, s2));
  }

  long firstInvalid(const ob::State* s1, const ob::State* s2, long steps) const {
    const unsigned dim = si_->getStateDimension();
    const auto* a = s1->as<ob::RealVectorStateSpace::StateType>()->values;
    const auto* b = s2->as<ob::RealVectorStateSpace::StateType>()->values;
    return first_invalid_(Eigen::Map<const Eigen::VectorXd>(a, dim), Eigen::Map<const Eigen::VectorXd>(b, dim), steps,
                          1);
  }

  FirstInvalid first_invalid_;
};

void checkSettings(const HybridPlannerSettings& s) {
  require(std::isfinite(s.time_limit), "HybridPlannerSettings.time_limit: expected a finite number of seconds");
  require(s.time_limit > 0 || s.max_iterations > 0,
          "HybridPlannerSettings: expected time_limit > 0 or max_iterations > 0 (the search would never end)");
  require(s.goal_bias >= 0 && s.goal_bias <= 1, "HybridPlannerSettings.goal_bias: expected a value in [0, 1]");
  require(s.range > 0 && s.resolution > 0, "HybridPlannerSettings: expected range > 0 and resolution > 0");
  require(s.initial_transitions >= 1, "HybridPlannerSettings.initial_transitions: expected >= 1");
  require(s.sampler_period >= 1 && s.sampler_draws_per_iteration >= 0,
          "HybridPlannerSettings: expected sampler_period >= 1 and sampler_draws_per_iteration >= 0");
  require(s.max_heap >= 1, "HybridPlannerSettings.max_heap: expected >= 1");
  require(std::isfinite(s.clearance_release) && s.clearance_release >= 0,
          "HybridPlannerSettings.clearance_release: expected >= 0 rad, got " + std::to_string(s.clearance_release));
  checkSamplerSettings(s.sampler);
  require(s.threads >= 0 && s.threads <= kMaxSamplerThreads,
          "HybridPlannerSettings.threads: expected 0 (one per core) to " + std::to_string(kMaxSamplerThreads) +
              ", got " + std::to_string(s.threads));
}

/// `what` and the pairs met most often (at most three) with their counts; empty when none.
std::string mostFrequent(const ContactCounts& counts, const std::string& what) {
  const std::vector<ContactCount> ranked = rankedContacts(counts);
  if (ranked.empty()) return "";
  std::string text = what + " most often by ";
  for (std::size_t k = 0; k < std::min<std::size_t>(3, ranked.size()); ++k) {
    if (k > 0) text += ", ";
    text += ranked[k].first + " against " + ranked[k].second + " (" + std::to_string(ranked[k].count) + ")";
  }
  return text;
}

}  // namespace

/// One solve: the OMPL space, the tree, the transition heap.
struct HybridPlanner::Impl {
  struct Motion {
    ob::State* state = nullptr;
    Motion* parent = nullptr;
    long transition = -1;  ///< in a transition's tree: that transition's id
  };

  const MotorActionProblem& problem;
  const HybridPlannerSettings& settings;
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> unit{0.0, 1.0};
  std::shared_ptr<UprightConstraint> constraint;
  /// The same constraint at a tight tolerance, for the final path: samples that wander within the
  /// search's tolerance zig-zag, and the time parameterisation slows at every corner.
  std::shared_ptr<UprightConstraint> tight;
  ob::SpaceInformationPtr si;
  Termination* stop_ = nullptr;  // the run's, for the loops within an iteration
  ompl::NearestNeighborsLinear<Motion*> tree;
  ompl::NearestNeighborsLinear<Motion*> goal_trees;  ///< the transitions' trees, one forest
  std::vector<Motion*> motions;
  std::vector<Motion*> goal_motions;
  std::vector<TransitionCandidate> heap;
  /// A configuration the tree may stay closer to the obstacles near (clearance_release): the start, and
  /// every transition accepted, dropped or not; with the obstacles it is itself within the clearance of.
  struct Anchor {
    Eigen::VectorXd q;
    std::vector<std::pair<std::string, std::string>> close;  ///< sorted body pairs
  };
  std::vector<Anchor> anchors;
  TransitionSampler sampler;
  PlanStats stats;
  Clock::time_point started = Clock::now();

  Impl(const MotorActionProblem& p, const HybridPlannerSettings& s, TransitionSampler::ProblemChecked checked)
      : problem(p), settings(s), rng(s.seed), sampler(checked, p, s.sampler, s.seed + 1) {
    const int n = p.robot.dof();
    auto space = std::make_shared<ob::RealVectorStateSpace>(n);
    ob::RealVectorBounds bounds(n);
    for (int i = 0; i < n; ++i) {
      bounds.setLow(i, p.robot.joints()[i].lower);
      bounds.setHigh(i, p.robot.joints()[i].upper);
    }
    space->setBounds(bounds);
    if (s.constrained) {
      constraint = std::make_shared<UprightConstraint>(p.robot, p.upright_axis, s.constraint_tolerance);
      tight = std::make_shared<UprightConstraint>(p.robot, p.upright_axis, std::min(s.constraint_tolerance, 1e-4));
      auto css = std::make_shared<ob::ProjectedStateSpace>(space, constraint);
      css->setDelta(s.resolution);
      si = std::make_shared<ob::ConstrainedSpaceInformation>(css);
      sampler.setProjection([this](Eigen::VectorXd& q) { return project(q); });  // thread-safe
    } else {
      si = std::make_shared<ob::SpaceInformation>(space);
      si->setStateValidityCheckingResolution(s.resolution / space->getMaximumExtent());
      si->setMotionValidator(std::make_shared<BatchedMotionValidator>(
          si, [this](const Eigen::VectorXd& a, const Eigen::VectorXd& b, long steps, long first) {
            return firstInvalidStep(a, b, steps, first);
          }));
    }
    si->setStateValidityChecker([this](const ob::State* st) { return stateValid(toVector(st)); });
    si->setup();
    sampler.setThreads(plannerThreads(s));
    tree.setDistanceFunction([this](const Motion* a, const Motion* b) { return si->distance(a->state, b->state); });
    goal_trees.setDistanceFunction(
        [this](const Motion* a, const Motion* b) { return si->distance(a->state, b->state); });
  }

  ~Impl() {
    for (auto* list : {&motions, &goal_motions}) {
      for (Motion* m : *list) {
        si->freeState(m->state);
        delete m;
      }
    }
  }

  // Direct views of the state's values: these run for every state the validity checker sees.
  Eigen::VectorXd toVector(const ob::State* st) const {
    if (constraint) return *st->as<ob::ConstrainedStateSpace::StateType>();
    return Eigen::Map<const Eigen::VectorXd>(st->as<ob::RealVectorStateSpace::StateType>()->values,
                                             problem.robot.dof());
  }

  void fromVector(const Eigen::VectorXd& q, ob::State* st) const {
    if (constraint) {
      static_cast<Eigen::Map<Eigen::VectorXd>&>(*st->as<ob::ConstrainedStateSpace::StateType>()) = q;
    } else {
      Eigen::Map<Eigen::VectorXd>(st->as<ob::RealVectorStateSpace::StateType>()->values, problem.robot.dof()) = q;
    }
  }

  /// Onto the upright manifold and inside the joint limits.
  bool project(Eigen::VectorXd& q) const {
    if (!constraint) return true;
    if (!constraint->project(q)) return false;
    return problem.robot.withinLimits(q);
  }

  Motion* addMotion(const Eigen::VectorXd& q, Motion* parent) {
    auto* m = new Motion{si->allocState(), parent};
    fromVector(q, m->state);
    motions.push_back(m);
    tree.add(m);
    return m;
  }

  /// A node of a transition's tree (the root when `parent` is null).
  Motion* addGoalMotion(const Eigen::VectorXd& q, Motion* parent, long transition) {
    auto* m = new Motion{si->allocState(), parent, transition};
    fromVector(q, m->state);
    goal_motions.push_back(m);
    goal_trees.add(m);
    return m;
  }

  /// The heap's transition of that id, or null when it has been dropped.
  TransitionCandidate* transitionById(long id) {
    for (auto& h : heap) {
      if (h.id == id) return &h;
    }
    return nullptr;
  }

  /// A uniform configuration (on the manifold when constrained), drawn from the planner's own seed.
  bool randomConfiguration(Eigen::VectorXd& q) {
    const auto& joints = problem.robot.joints();
    q.resize(problem.robot.dof());
    for (int i = 0; i < q.size(); ++i) q[i] = joints[i].lower + unit(rng) * (joints[i].upper - joints[i].lower);
    return project(q);
  }

  // --- transition heap --------------------------------------------------------------------------

  void drawTransitions(int draws) {
    const auto t0 = Clock::now();
    for (int i = 0; i < draws; ++i) {
      TransitionCandidate candidate;
      const CandidateOutcome outcome = sampler.sample(candidate, [this] { return (*stop_)(); });
      if (outcome == CandidateOutcome::Accepted) insert(std::move(candidate));
      if (outcome == CandidateOutcome::Stopped) break;
    }
    stats.sampling_seconds += secondsSince(t0);
  }

  void insert(TransitionCandidate&& candidate) {
    if (settings.connect_transitions) addGoalMotion(candidate.q, nullptr, candidate.id);
    if (problem.clearance_world) anchors.push_back({candidate.q, closePairs(candidate.q)});
    heap.push_back(std::move(candidate));
    if (static_cast<int>(heap.size()) > settings.max_heap) {
      const auto worst = std::min_element(heap.begin(), heap.end(), [](const auto& a, const auto& b) {
        return a.score.score < b.score.score;
      });
      heap.erase(worst);
    }
  }

  /// GetTop of Algorithm 1: the highest weight, ties broken by the score.
  TransitionCandidate* top() {
    if (heap.empty()) return nullptr;
    return &*std::max_element(heap.begin(), heap.end(), [](const auto& a, const auto& b) {
      return a.weight != b.weight ? a.weight < b.weight : a.score.score < b.score.score;
    });
  }

  void promote(TransitionCandidate& c) {
    c.weight = promotedWeight(c.weight);
    ++stats.promotions;
  }

  void penalise(TransitionCandidate& c) {
    c.weight = penalisedWeight(c.weight);
    ++stats.penalties;
    const TransitionCandidate* best = top();
    if (best && best->weight < settings.reset_weight) {
      // Every goal looks unreachable: reset the weights and allow more transition samples.
      for (auto& h : heap) h.weight = kFreshWeight;
      ++stats.weight_resets;
      drawTransitions(settings.initial_transitions);
    }
  }

  // --- tree -------------------------------------------------------------------------------------

  /// Extends the tree from its nearest node toward `target` by at most `range`. Returns the new
  /// node, or nullptr when the edge is invalid (the tree is trapped in that direction).
  Motion* extend(const ob::State* target, bool& reached) { return extendTree(tree, target, reached); }

  /// After `added`, extends `nodes` on toward `target` until it is reached, trapped, or no longer
  /// closing in: each step must bring the tree at least a quarter of a step nearer (a step that the
  /// constraint's projection turns aside would otherwise circle the target without end). Stops too
  /// when the planner must. The last node added; `reached` as extendTree sets it.
  Motion* advance(ompl::NearestNeighborsLinear<Motion*>& nodes, const ob::State* target, Motion* added,
                  bool& reached) {
    const Eigen::VectorXd to = toVector(target);
    double left = (toVector(added->state) - to).norm();
    while (!reached && !(*stop_)()) {
      Motion* next = extendTree(nodes, target, reached);
      if (!next) break;
      added = next;
      const double d = (toVector(next->state) - to).norm();
      if (d > left - 0.25 * settings.range) break;
      left = d;
    }
    return added;
  }

  /// extend() on the start's tree or on the transitions' trees (`goal_trees`: from the nearest node
  /// of any of them, the new node in that node's transition's tree).
  Motion* extendTree(ompl::NearestNeighborsLinear<Motion*>& nodes, const ob::State* target, bool& reached) {
    Motion probe{const_cast<ob::State*>(target), nullptr};
    Motion* near = nodes.nearest(&probe);
    const Eigen::VectorXd from = toVector(near->state), to = toVector(target);
    const double d = (to - from).norm();
    reached = d <= settings.range;
    // Step in the ambient space, then project: interpolating along the manifold first would trace
    // the whole geodesic to a possibly distant target.
    Eigen::VectorXd q = reached ? to : Eigen::VectorXd(from + (to - from) * (settings.range / d));
    if (!reached && !project(q)) return nullptr;
    if ((q - from).norm() < 1e-9) return nullptr;
    ob::State* next = si->allocState();
    fromVector(q, next);
    Motion* added = nullptr;
    if (si->isValid(next) && si->checkMotion(near->state, next)) {
      added = &nodes == &tree ? addMotion(q, near) : addGoalMotion(q, near, near->transition);
      if (reached) reached = (q - to).norm() <= settings.goal_threshold;
    } else {
      reached = false;
    }
    si->freeState(next);
    return added;
  }

  std::vector<Eigen::VectorXd> treePath(const Motion* end) const {
    std::vector<Eigen::VectorXd> path;
    for (const Motion* m = end; m; m = m->parent) path.push_back(toVector(m->state));
    std::reverse(path.begin(), path.end());
    return path;
  }

  /// Collision-free, and clear of the grown obstacles (MotorActionProblem::clearance_world) unless
  /// near the start or a transition.
  bool stateValid(const Eigen::VectorXd& q) const {
    if (!problem.clearance_world) return problem.world.isValid(q);
    return problem.clearance_world->isValid(q) || rescued(q);
  }

  /// Valid, though not clear of the grown obstacles: within clearance_release of the start or of a
  /// transition, collision-free in the scene itself, and within the clearance only of obstacles that
  /// configuration is itself within it of (a grasp beside a jar may leave the jar, but the arm may not
  /// come close to a bottle on its way).
  bool rescued(const Eigen::VectorXd& q) const {
    const double r = settings.clearance_release;
    const auto near = [&](const Anchor& a) { return (q - a.q).cwiseAbs().maxCoeff() <= r; };
    if (std::none_of(anchors.begin(), anchors.end(), near) || !problem.world.isValid(q)) return false;
    const std::vector<std::pair<std::string, std::string>> close = closePairs(q);
    return std::any_of(anchors.begin(), anchors.end(), [&](const Anchor& a) {
      return near(a) && std::includes(a.close.begin(), a.close.end(), close.begin(), close.end());
    });
  }

  /// The body pairs within the clearance at q (in contact in the grown world), sorted.
  std::vector<std::pair<std::string, std::string>> closePairs(const Eigen::VectorXd& q) const {
    std::vector<std::pair<std::string, std::string>> pairs;
    for (const Contact& c : problem.clearance_world->contacts(q)) pairs.emplace_back(c.first, c.second);
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    return pairs;
  }

  /// The first of steps [first, steps] of the segment from a to b (segmentPoint) where stateValid
  /// fails, -1 when none does; many states at a time.
  long firstInvalidStep(const Eigen::VectorXd& a, const Eigen::VectorXd& b, long steps, long first) const {
    if (!problem.clearance_world) return problem.world.firstInvalidStep(a, b, steps, first);
    Eigen::VectorXd q;
    return firstUnexcusedStep(
        *problem.clearance_world, a, b, steps, first, [&](const Eigen::VectorXd& s) { return rescued(s); }, q);
  }

  /// stateValid at steps of at most the resolution from a to b, both ends included.
  bool motionValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    if (!problem.clearance_world) return problem.world.isMotionValid(a, b, settings.resolution);
    return firstInvalidStep(a, b, segmentSteps(a, b, settings.resolution), 0) < 0;
  }

  bool edgeValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    ob::State* sa = si->allocState();
    ob::State* sb = si->allocState();
    fromVector(a, sa);
    fromVector(b, sb);
    const bool ok = si->checkMotion(sa, sb);
    si->freeState(sa);
    si->freeState(sb);
    return ok;
  }

  /// Random shortcuts between path vertices (seeded: OMPL's own simplifier draws from a global RNG).
  void shortcut(std::vector<Eigen::VectorXd>& path) {
    for (int attempt = 0; attempt < settings.shortcut_attempts && path.size() > 2; ++attempt) {
      std::uniform_int_distribution<size_t> pick(0, path.size() - 1);
      size_t i = pick(rng), j = pick(rng);
      if (i > j) std::swap(i, j);
      if (j - i < 2) continue;
      if (edgeValid(path[i], path[j])) path.erase(path.begin() + static_cast<long>(i) + 1, path.begin() + static_cast<long>(j));
    }
  }

  /// Vertices joined by their edges sampled at the resolution (geodesics on the manifold).
  std::vector<Eigen::VectorXd> densify(const std::vector<Eigen::VectorXd>& path) const {
    std::vector<Eigen::VectorXd> out{path.front()};
    ob::State* from = si->allocState();
    ob::State* to = si->allocState();
    ob::State* mid = si->allocState();
    for (size_t k = 1; k < path.size(); ++k) {
      fromVector(path[k - 1], from);
      fromVector(path[k], to);
      const double d = (path[k] - path[k - 1]).cwiseAbs().maxCoeff();
      const int steps = std::max(1, static_cast<int>(std::ceil(d / settings.resolution)));
      for (int s = 1; s < steps; ++s) {
        si->getStateSpace()->interpolate(from, to, static_cast<double>(s) / steps, mid);
        out.push_back(toVector(mid));
      }
      out.push_back(path[k]);
    }
    si->freeState(from);
    si->freeState(to);
    si->freeState(mid);
    return out;
  }

  /// The planned path sampled at the resolution, the samples between two vertices projected at the
  /// tight tolerance (joint-space interpolation, then projection): a smooth curve on the manifold
  /// with corners only at the vertices. A segment whose samples fail (projection, limits, a step
  /// longer than twice the resolution, a collision) keeps the manifold geodesic of densify().
  std::vector<Eigen::VectorXd> smoothed(const std::vector<Eigen::VectorXd>& path) const {
    if (!tight) return densify(path);
    std::vector<Eigen::VectorXd> out{path.front()};
    std::vector<Eigen::VectorXd> segment;
    for (size_t k = 1; k < path.size(); ++k) {
      const Eigen::VectorXd &a = path[k - 1], &b = path[k];
      const int steps = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / settings.resolution)));
      segment.clear();
      bool ok = true;
      for (int s = 1; s <= steps && ok; ++s) {
        Eigen::VectorXd q = b;
        if (s < steps) {
          q = a + (b - a) * (static_cast<double>(s) / steps);
          ok = tight->project(q) && problem.robot.withinLimits(q);
        }
        const Eigen::VectorXd& previous = segment.empty() ? a : segment.back();
        ok = ok && (q - previous).cwiseAbs().maxCoeff() <= 2 * settings.resolution &&
             motionValid(previous, q);
        segment.push_back(std::move(q));
      }
      if (!ok) {
        const std::vector<Eigen::VectorXd> geodesic = densify({a, b});
        segment.assign(geodesic.begin() + 1, geodesic.end());
      }
      out.insert(out.end(), segment.begin(), segment.end());
    }
    return out;
  }

  PlanResult finish(PlanResult result) {
    stats.tree_nodes = static_cast<long>(motions.size());
    stats.transition_tree_nodes = std::count_if(goal_motions.begin(), goal_motions.end(),
                                                [](const Motion* m) { return m->parent != nullptr; });
    stats.sampler = sampler.stats();
    stats.total_seconds = secondsSince(started);
    stats.tree_seconds = stats.total_seconds - stats.sampling_seconds;
    result.stats = stats;
    result.seed = settings.seed;
    return result;
  }

  PlanResult fail(PlanStatus status, const std::string& message) {
    PlanResult r;
    r.status = status;
    r.message = message;
    return finish(std::move(r));
  }

  PlanResult solved(Motion* end, const TransitionCandidate& goal) { return solved(treePath(end), goal); }

  PlanResult solved(std::vector<Eigen::VectorXd> planned, const TransitionCandidate& goal) {
    shortcut(planned);
    planned = smoothed(planned);
    PlanResult r;
    r.status = PlanStatus::Solved;
    r.path = planned;
    r.handover = static_cast<int>(planned.size()) - 1;
    // The DMP part starts at the transition configuration, which ends the planned part.
    r.path.insert(r.path.end(), goal.trace.begin() + 1, goal.trace.end());
    r.dmp_times = goal.times;
    // Time: the planned part as fast as the limits allow, the DMP part with its own profile,
    // slowed only where the limits need it.
    const JointTrajectory planned_part = timeParameterizePath(problem.robot, planned, settings.timing);
    r.trajectory = concatenate(planned_part, retimeTimedPath(problem.robot, goal.times, goal.trace, settings.timing));
    r.trajectory_handover = static_cast<int>(planned_part.size()) - 1;
    r.transition = goal;
    r.message = "reached transition " + std::to_string(goal.id) + " (score " + std::to_string(goal.score.score) +
                ") with a tree of " + std::to_string(motions.size()) + " nodes";
    return finish(std::move(r));
  }

  /// The bidirectional step: the transitions' trees grow toward `sample`; the start's tree then
  /// extends toward their new node until it reaches it or is trapped. On success `result` holds the
  /// plan through that node to its transition.
  bool connect(const ob::State* sample, PlanResult& result) {
    bool reached = false;
    Motion* grown = extendTree(goal_trees, sample, reached);
    if (!grown) return false;
    reached = false;
    Motion* added = extend(grown->state, reached);
    if (!added) return false;
    added = advance(tree, grown->state, added, reached);
    if (!reached) return false;
    TransitionCandidate* goal = transitionById(grown->transition);
    if (!goal) return false;  // dropped from the heap since its tree was grown
    std::vector<Eigen::VectorXd> path = treePath(added);
    for (const Motion* m = grown->parent; m; m = m->parent) path.push_back(toVector(m->state));
    stats.connected = true;
    result = solved(std::move(path), *goal);
    return true;
  }

  PlanResult run(Termination& stop) {
    stop_ = &stop;
    const std::string invalid = startProblem();
    if (!invalid.empty()) return fail(PlanStatus::InvalidStart, invalid);
    if (problem.clearance_world) anchors.push_back({problem.start, closePairs(problem.start)});
    addMotion(problem.start, nullptr);
    collectInitialTransitions(stop);
    PlanResult result;
    ob::State* target = si->allocState();
    bool done = false;
    while (!done && !stop(stats.iterations)) {
      ++stats.iterations;
      done = iterate(target, result);
    }
    si->freeState(target);
    return done ? result : unsolved(stop.reason());
  }

  /// Why the start cannot be planned from (empty when it can).
  std::string startProblem() const {
    const Eigen::VectorXd& start = problem.start;
    if (!problem.robot.withinLimits(start)) return "the start configuration is outside the joint limits";
    if (!problem.world.isValid(start)) {
      std::string pairs;
      for (const auto& c : problem.world.contacts(start)) pairs += (pairs.empty() ? "" : ", ") + c.first + " - " + c.second;
      return "the start configuration is in collision (" + pairs + ")";
    }
    if (constraint) {
      Eigen::VectorXd f(2);
      constraint->function(start, f);
      if (f.norm() > std::max(settings.constraint_tolerance, 1e-2)) {
        return "the held object is not upright at the start (axis off vertical by " +
               std::to_string(std::asin(std::min(1.0, f.norm()))) + " rad)";
      }
    }
    return {};
  }

  /// Algorithm 2 first: a few transitions to aim at before the tree grows.
  void collectInitialTransitions(Termination& stop) {
    for (int draws = 0; static_cast<int>(heap.size()) < settings.initial_transitions && draws < settings.max_initial_draws;
         ++draws) {
      if (stop()) return;
      drawTransitions(1);
    }
  }

  /// One iteration of Algorithm 1; true when it reached a transition (then `result` holds the plan).
  bool iterate(ob::State* target, PlanResult& result) {
    // Transitions keep coming while the tree grows; with none to aim at, sampling is all there is.
    if (heap.empty()) {
      drawTransitions(1);
      return false;
    }
    if (stats.iterations % settings.sampler_period == 0) drawTransitions(settings.sampler_draws_per_iteration);
    TransitionCandidate* goal = biasedGoal();
    return goal ? extendToward(*goal, target, result) : explore(target, result);
  }

  /// The top transition with probability goal_bias, else none (explore). With weighted_goal_bias the
  /// bias scales with its weight: a fresh transition (kFreshWeight) or a promoted one gets all of it,
  /// one the tree keeps failing to reach less, which leaves those iterations to exploring.
  TransitionCandidate* biasedGoal() {
    TransitionCandidate* best = top();
    const double scale = settings.weighted_goal_bias ? std::min(1.0, best->weight / kFreshWeight) : 1.0;
    return unit(rng) < settings.goal_bias * scale ? best : nullptr;
  }

  /// Extends repeatedly toward the goal while the tree advances (promote); penalises when trapped.
  bool extendToward(TransitionCandidate& goal, ob::State* target, PlanResult& result) {
    ++stats.goal_biased;
    fromVector(goal.q, target);
    bool reached = false;
    Motion* added = extend(target, reached);
    if (!added) {
      penalise(goal);
      return false;
    }
    promote(goal);
    added = advance(tree, target, added, reached);
    if (reached) result = solved(added, goal);
    return reached;
  }

  /// Toward a random configuration; the transitions' trees then try to join the start's.
  bool explore(ob::State* target, PlanResult& result) {
    Eigen::VectorXd q;
    if (!randomConfiguration(q)) return false;
    fromVector(q, target);
    bool reached = false;
    extend(target, reached);
    return settings.connect_transitions && goal_trees.size() > 0 && connect(target, result);
  }

  /// Which limit ended the search, and when: "before the time limit (10.0 s; ", "before the iteration
  /// limit (200000 iterations, HybridPlannerSettings.max_iterations; 22.3 s; ".
  std::string stoppedBy(StopReason reason) const {
    std::ostringstream out;
    switch (reason) {
      case StopReason::TimeLimit:
        out << "before the time limit (";
        break;
      case StopReason::IterationLimit:
        out << "before the iteration limit (" << settings.max_iterations
            << " iterations, HybridPlannerSettings.max_iterations; ";
        break;
      default:
        out << "(";
    }
    out << std::fixed << std::setprecision(1) << secondsSince(started) << " s; ";
    return out.str();
  }

  PlanResult unsolved(StopReason reason) {
    if (reason == StopReason::Requested) return fail(PlanStatus::Interrupted, "interrupted");
    if (heap.empty()) {
      const TransitionSamplerStats& s = sampler.stats();
      return fail(PlanStatus::NoTransitionFound,
                  "no DMP rollout from the transition region passed the score threshold " + stoppedBy(reason) +
                      std::to_string(s.transition_draws) + " draws: " + std::to_string(s.transition_no_ik) +
                      " without IK, " + std::to_string(s.transition_in_collision) + " in collision, " +
                      std::to_string(s.rollouts_invalid) + " traces cut short by a collision (" +
                      std::to_string(s.rollouts_invalid_pretrace) + " of them before tracing), " +
                      std::to_string(s.rollouts_spilling) + " spilling, " + std::to_string(s.rollouts_goal_missed) +
                      " short of the goal, " + std::to_string(s.rollouts_undelivered) + " not delivering the action (" +
                      std::to_string(s.rollouts_undelivered_traced) + " of them only where the trace stopped), " +
                      std::to_string(s.rollouts_below_threshold) + " below threshold)" +
                      mostFrequent(s.start_contacts, "; transitions in collision") +
                      mostFrequent(s.trace_contacts, "; traces cut"));
    }
    return fail(PlanStatus::Timeout, "no transition reached " + stoppedBy(reason) + std::to_string(stats.iterations) +
                                         " iterations, " + std::to_string(heap.size()) + " transitions in the heap)");
  }
};

int plannerThreads(const HybridPlannerSettings& settings) {
  if (settings.threads > 0) return settings.threads;
  return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, static_cast<unsigned>(kMaxSamplerThreads)));
}

double promotedWeight(double w) { return w >= 0.5 ? 1.0 : std::min(1.0, w / (1.0 - w)); }

double penalisedWeight(double w) { return w / (w + 1.0); }

HybridPlanner::HybridPlanner(const MotorActionProblem& problem, const HybridPlannerSettings& settings)
    : problem_(problem), settings_(settings) {
  checkSettings(settings);
  checkProblem(problem);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}

HybridPlanner::~HybridPlanner() = default;

PlanResult HybridPlanner::solve(const std::function<bool()>& stop_requested) {
  Termination stop(settings_.time_limit, settings_.max_iterations, stop_requested);
  Impl impl(problem_, settings_, TransitionSampler::ProblemChecked());  // the constructor checked the problem
  return impl.run(stop);
}

}  // namespace cmaplan
