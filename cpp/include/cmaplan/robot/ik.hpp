#pragma once
// Inverse kinematics in the class of TRAC-IK (Beeson & Ames, Humanoids 2015): a damped
// least-squares (Levenberg-Marquardt) Newton solver on the analytic Jacobian that respects joint
// limits, restarted from random configurations until a time or restart budget runs out.
//
// Solve modes follow TRAC-IK: Speed returns the first solution; Distance keeps solving until the
// budget ends and returns the solution nearest the seed.
//
// An IkSolver holds scratch memory and a random generator: use one per thread.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

enum class IkMode { Speed, Distance };

/// Bounds of the IK budgets, so that every solve ends: a timed solve within kMaxIkTimeout, a
/// count-bounded one after at most (kMaxIkRestarts + 1) * kMaxIkIterations Newton iterations.
constexpr double kMaxIkTimeout = 60.0;  ///< [s]
constexpr int kMaxIkRestarts = 100000;
constexpr int kMaxIkIterations = 10000;
constexpr int kMaxIkTraceRestarts = 10000;  ///< IkTraceSettings.local_restarts

struct IkSettings {
  /// Wall-clock budget per solve [s], in [0, kMaxIkTimeout]; 0: no time limit, max_restarts
  /// alone ends the solve (then the same seed gives the same answer on any machine).
  double timeout = 0.005;
  /// Random restarts per solve, at most kMaxIkRestarts; < 0: until the timeout (which must be > 0).
  int max_restarts = -1;
  int max_iterations = 60;               ///< Newton iterations per attempt before restarting (1 to kMaxIkIterations)
  double position_tolerance = 1e-5;      ///< [m]
  double orientation_tolerance = 1e-5;   ///< [rad]
  IkMode mode = IkMode::Speed;
  int distance_solutions = 0;            ///< Distance mode: stop after this many solutions (0: budget)
  std::uint64_t seed = 0;                ///< random restarts draw from this seed
};

struct IkResult {
  bool success = false;
  Eigen::VectorXd q;             ///< solution (or the best attempt when success is false)
  double position_error = 0;     ///< [m]
  double orientation_error = 0;  ///< [rad]
  int attempts = 0;              ///< starts tried (the seed counts as one)
  int iterations = 0;            ///< Newton iterations over all attempts
};

struct IkTraceSettings {
  double max_joint_jump = 0.3;   ///< largest allowed |dq_i| between consecutive waypoints [rad or m]
  int local_restarts = 8;        ///< perturbed retries per waypoint (0 to kMaxIkTraceRestarts)
  double restart_spread = 0.1;   ///< std-dev of those perturbations (> 0) [rad or m]
  /// The first 2 x null_space_steps of those retries move the previous solution along the arm's
  /// self-motion (the null space of its tool Jacobian; a redundant arm only) by +-1, +-2, ...
  /// restart_spread before the descent, so that a step refused where one link meets an obstacle is
  /// tried with the elbow swung either way; the others perturb every joint at random. 0: all at random.
  int null_space_steps = 3;
};

struct IkTrace {
  std::vector<Eigen::VectorXd> path;  ///< traced joint path, one entry per traced waypoint
  int traced = 0;                     ///< waypoints traced before the first failure
  double completion = 0;              ///< traced / waypoints, in [0, 1]
  double max_jump = 0;                ///< largest joint jump between consecutive traced entries (incl. seed)
  bool blocked = false;               ///< the trace stopped where every solution's step was refused
};

/// Whether a trace may step from one configuration to the next (for instance: the motion is
/// collision-free). The trace tries its other solutions for a waypoint when a step is refused.
using TraceStepCheck = std::function<bool(const Eigen::VectorXd& from, const Eigen::VectorXd& to)>;

class IkSolver {
 public:
  explicit IkSolver(const RobotModel& robot, const IkSettings& settings = {});

  const RobotModel& robot() const { return robot_; }
  const IkSettings& settings() const { return settings_; }
  void setSettings(const IkSettings& settings);
  /// Restarts the random generator (same seed, same sequence of restarts).
  void reseed(std::uint64_t seed);

  /// Solves for the tool pose `target`, starting from `seed` (random restarts after that).
  /// `stop_requested`, when given, is polled before every restart; true ends the solve with the
  /// best attempt so far (as when the budget runs out).
  IkResult solve(const Pose& target, const Eigen::VectorXd& seed, const std::function<bool()>& stop_requested = {});

  /// Follows `poses` in order, each waypoint seeded with the previous solution, stopping at the
  /// first waypoint that cannot be reached within the joint-jump bound (or, when `step_allowed` is
  /// given, by a step it allows), or when `stop_requested` (polled before every waypoint) returns true.
  IkTrace trace(const std::vector<Pose>& poses, const Eigen::VectorXd& seed, const IkTraceSettings& trace = {},
                const TraceStepCheck& step_allowed = {}, const std::function<bool()>& stop_requested = {});

  /// Walks the arm's self-motion from `q`, a solution of `target`, both ways at once: up to `steps`
  /// steps of `step` (max-norm [rad or m]) each way, every step solved onto `target` again. Returns
  /// the first configuration `accept` takes, nearest q first (one step each way, then two, ...);
  /// nothing when none does, when a way leaves the solutions or the limits, or when the arm has no
  /// redundancy. A solution whose elbow meets an obstacle has others that swing it clear.
  std::optional<Eigen::VectorXd> alongSelfMotion(const Pose& target, const Eigen::VectorXd& q, double step, int steps,
                                                 const std::function<bool(Eigen::VectorXd&)>& accept);

  /// A configuration drawn uniformly within the joint limits.
  Eigen::VectorXd randomConfiguration();

 private:
  /// A unit direction (max-norm) of the arm's self-motion at q, empty when the arm has no redundancy.
  Eigen::VectorXd selfMotion(const Eigen::VectorXd& q);
  /// One damped Newton descent from q (modified in place); true when within tolerance.
  bool descend(const Pose& target, Eigen::VectorXd& q, int max_iterations, double& pos_err, double& rot_err,
               int& iterations);

  RobotModel robot_;
  IkSettings settings_;
  std::mt19937_64 rng_;
  Eigen::VectorXd lower_, upper_;
  // descend()'s buffers, sized once: a descent allocates nothing.
  Jacobian jac_, trial_jac_;
  Eigen::VectorXd candidate_, step_;
  Eigen::Array<bool, Eigen::Dynamic, 1> frozen_;
};

/// Pose error as a 6-vector [dp; dtheta] in world coordinates (target minus current).
Eigen::Matrix<double, 6, 1> poseError(const Pose& target, const Pose& current);

}  // namespace cmaplan
