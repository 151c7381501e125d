#include "cmaplan/robot/ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

using Clock = std::chrono::steady_clock;
using Vector6 = Eigen::Matrix<double, 6, 1>;

std::string number(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

void checkSettings(const IkSettings& s) {
  require(std::isfinite(s.timeout) && s.timeout >= 0 && s.timeout <= kMaxIkTimeout,
          "IkSettings.timeout: expected 0 to " + number(kMaxIkTimeout) +
              " s (0: no time limit, max_restarts ends the solve), got " + number(s.timeout));
  require(s.timeout > 0 || s.max_restarts >= 0,
          "IkSettings: expected a timeout > 0 or max_restarts >= 0, got neither (the solve would never end)");
  require(s.max_restarts <= kMaxIkRestarts, "IkSettings.max_restarts: expected at most " +
                                                std::to_string(kMaxIkRestarts) + " (< 0: until the timeout), got " +
                                                std::to_string(s.max_restarts));
  require(s.max_iterations > 0 && s.max_iterations <= kMaxIkIterations,
          "IkSettings.max_iterations: expected 1 to " + std::to_string(kMaxIkIterations) + ", got " +
              std::to_string(s.max_iterations));
  require(s.position_tolerance > 0 && s.orientation_tolerance > 0,
          "IkSettings: expected positive position and orientation tolerances, got " + number(s.position_tolerance) +
              " m and " + number(s.orientation_tolerance) + " rad");
  require(s.distance_solutions >= 0,
          "IkSettings.distance_solutions: expected >= 0, got " + std::to_string(s.distance_solutions));
}

void checkTraceSettings(const IkTraceSettings& ts) {
  require(std::isfinite(ts.max_joint_jump) && ts.max_joint_jump > 0,
          "IkTraceSettings.max_joint_jump: expected a finite value > 0, got " + number(ts.max_joint_jump));
  require(ts.local_restarts >= 0 && ts.local_restarts <= kMaxIkTraceRestarts,
          "IkTraceSettings.local_restarts: expected 0 to " + std::to_string(kMaxIkTraceRestarts) + ", got " +
              std::to_string(ts.local_restarts));
  require(std::isfinite(ts.restart_spread) && ts.restart_spread > 0,
          "IkTraceSettings.restart_spread: expected a finite value > 0, got " + number(ts.restart_spread));
  require(ts.null_space_steps >= 0 && ts.null_space_steps <= kMaxIkTraceRestarts,
          "IkTraceSettings.null_space_steps: expected 0 to " + std::to_string(kMaxIkTraceRestarts) + ", got " +
              std::to_string(ts.null_space_steps));
}

}  // namespace

Vector6 poseError(const Pose& target, const Pose& current) {
  Vector6 e;
  e.head<3>() = target.translation() - current.translation();
  const Eigen::AngleAxisd aa(target.linear() * current.linear().transpose());
  e.tail<3>() = aa.axis() * aa.angle();
  return e;
}

IkSolver::IkSolver(const RobotModel& robot, const IkSettings& settings)
    : robot_(robot), rng_(settings.seed), lower_(robot.lowerLimits()), upper_(robot.upperLimits()) {
  setSettings(settings);
}

void IkSolver::setSettings(const IkSettings& settings) {
  checkSettings(settings);
  settings_ = settings;
  rng_.seed(settings.seed);
}

void IkSolver::reseed(std::uint64_t seed) {
  settings_.seed = seed;
  rng_.seed(seed);
}

Eigen::VectorXd IkSolver::randomConfiguration() {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd q(robot_.dof());
  for (int i = 0; i < robot_.dof(); ++i) q[i] = lower_[i] + unit(rng_) * (upper_[i] - lower_[i]);
  return q;
}

bool IkSolver::descend(const Pose& target, Eigen::VectorXd& q, int max_iterations, double& pos_err,
                       double& rot_err, int& iterations) {
  // Levenberg-Marquardt on the pose error with joint limits handled by clamping. The damping adapts
  // (smaller after a successful step, larger after a rejected one); joints pinned at a limit and pushed
  // outward are frozen for the step so that the remaining joints still make progress. The step
  // (J^T J + lambda I)^-1 J^T e is computed as J^T (J J^T + lambda I)^-1 e, the same step with a 6 x 6
  // system whatever the number of joints; a frozen joint takes no part in J J^T and no step.
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  const int n = robot_.dof();
  Pose current;
  robot_.toolPoseAndJacobian(q, current, jac_);
  Vector6 e = poseError(target, current);
  double cost = e.squaredNorm();
  double lambda = 1e-2;
  double cost_window_start = cost;
  Pose trial_pose;
  const auto converged = [&](const Vector6& err) {
    return err.head<3>().norm() < settings_.position_tolerance && err.tail<3>().norm() < settings_.orientation_tolerance;
  };
  for (int it = 0; it < max_iterations && !converged(e); ++it) {
    ++iterations;
    frozen_.resize(n);
    Matrix6 jjt = Matrix6::Zero();
    for (int i = 0; i < n; ++i) {
      const double gradient = jac_.col(i).dot(e);
      frozen_[i] = (q[i] <= lower_[i] && gradient < 0) || (q[i] >= upper_[i] && gradient > 0);
      if (!frozen_[i]) jjt.noalias() += jac_.col(i) * jac_.col(i).transpose();
    }
    bool improved = false;
    for (int attempt = 0; attempt < 6; ++attempt) {
      Matrix6 damped = jjt;
      damped.diagonal().array() += lambda;
      const Vector6 y = damped.llt().solve(e);
      step_.noalias() = jac_.transpose() * y;
      step_ = frozen_.select(0.0, step_);
      candidate_ = (q + step_).cwiseMax(lower_).cwiseMin(upper_);
      robot_.toolPoseAndJacobian(candidate_, trial_pose, trial_jac_);
      const Vector6 trial_e = poseError(target, trial_pose);
      const double trial_cost = trial_e.squaredNorm();
      if (trial_cost < cost) {
        improved = true;
        q = candidate_;
        e = trial_e;
        cost = trial_cost;
        jac_.swap(trial_jac_);
        lambda = std::max(lambda * 0.2, 1e-10);
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) break;
    // Restart attempts that stop converging far from the target (local minimum, limits).
    if (it % 10 == 9) {
      if (cost > 1e-8 && cost > 0.25 * cost_window_start) break;
      cost_window_start = cost;
    }
  }
  pos_err = e.head<3>().norm();
  rot_err = e.tail<3>().norm();
  return converged(e);
}

IkResult IkSolver::solve(const Pose& target, const Eigen::VectorXd& seed, const std::function<bool()>& stop_requested) {
  robot_.checkConfiguration(seed, "IK seed");
  require(target.matrix().allFinite(), "IK target: expected a finite pose, got NaN or infinity");

  const auto start = Clock::now();
  const bool timed = settings_.timeout > 0;
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(settings_.timeout));

  IkResult result;
  result.q = seed.cwiseMax(lower_).cwiseMin(upper_);
  double best_distance = std::numeric_limits<double>::infinity();
  double best_error = std::numeric_limits<double>::infinity();
  Eigen::VectorXd q = result.q;
  int solutions = 0;
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0) {
      if (settings_.max_restarts >= 0 && attempt > settings_.max_restarts) break;
      if (timed && Clock::now() >= deadline) break;
      if (stop_requested && stop_requested()) break;
      q = randomConfiguration();
    }
    ++result.attempts;
    double pos_err = 0, rot_err = 0;
    const bool ok = descend(target, q, settings_.max_iterations, pos_err, rot_err, result.iterations);
    if (ok) {
      ++solutions;
      const double distance = (q - seed).norm();
      if (!result.success || distance < best_distance) {
        result.success = true;
        best_distance = distance;
        result.q = q;
        result.position_error = pos_err;
        result.orientation_error = rot_err;
      }
      if (settings_.mode == IkMode::Speed) break;
      if (settings_.distance_solutions > 0 && solutions >= settings_.distance_solutions) break;
    } else if (!result.success && pos_err + rot_err < best_error) {
      best_error = pos_err + rot_err;
      result.q = q;
      result.position_error = pos_err;
      result.orientation_error = rot_err;
    }
  }
  return result;
}

Eigen::VectorXd IkSolver::selfMotion(const Eigen::VectorXd& q) {
  const int n = robot_.dof();
  if (n <= 6) return {};
  Pose pose;
  robot_.toolPoseAndJacobian(q, pose, jac_);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac_, Eigen::ComputeFullV);
  const int rank = static_cast<int>(svd.rank());
  if (rank >= n) return {};
  // One direction of the null space: its only one for a 7-joint arm, a random mix beyond.
  Eigen::VectorXd direction = svd.matrixV().col(n - 1);
  if (n - rank > 1) {
    std::normal_distribution<double> unit(0.0, 1.0);
    direction.setZero();
    for (int k = rank; k < n; ++k) direction += unit(rng_) * svd.matrixV().col(k);
  }
  const double largest = direction.cwiseAbs().maxCoeff();
  if (!(largest > 0)) return {};
  return direction / largest;  // a unit step in the max-norm, the joint-jump bound's norm
}

std::optional<Eigen::VectorXd> IkSolver::alongSelfMotion(const Pose& target, const Eigen::VectorXd& q, double step,
                                                         int steps,
                                                         const std::function<bool(Eigen::VectorXd&)>& accept) {
  require(std::isfinite(step) && step > 0, "IkSolver.alongSelfMotion: expected a step > 0, got " + number(step));
  robot_.checkConfiguration(q, "IK self-motion start");
  struct Way {
    Eigen::VectorXd q, direction;
    bool open = true;
  };
  const Eigen::VectorXd first = selfMotion(q);
  if (first.size() == 0) return std::nullopt;
  Way ways[2] = {{q, first}, {q, -first}};
  for (int k = 0; k < steps; ++k) {
    for (Way& way : ways) {
      if (!way.open) continue;
      Eigen::VectorXd direction = selfMotion(way.q);
      if (direction.size() == 0) {
        way.open = false;
        continue;
      }
      if (direction.dot(way.direction) < 0) direction = -direction;  // the same way along the curve
      Eigen::VectorXd next = way.q + step * direction;
      if ((next.array() < lower_.array()).any() || (next.array() > upper_.array()).any()) {
        way.open = false;
        continue;
      }
      double pos_err = 0, rot_err = 0;
      int iterations = 0;
      if (!descend(target, next, settings_.max_iterations, pos_err, rot_err, iterations) ||
          (next - way.q).cwiseAbs().maxCoeff() > 2 * step) {  // fell onto another branch
        way.open = false;
        continue;
      }
      way.direction = direction;
      way.q = next;
      Eigen::VectorXd candidate = next;
      if (accept(candidate)) return candidate;
    }
  }
  return std::nullopt;
}

IkTrace IkSolver::trace(const std::vector<Pose>& poses, const Eigen::VectorXd& seed, const IkTraceSettings& ts,
                        const TraceStepCheck& step_allowed, const std::function<bool()>& stop_requested) {
  robot_.checkConfiguration(seed, "IK trace seed");
  checkTraceSettings(ts);
  IkTrace out;
  if (poses.empty()) return out;
  std::normal_distribution<double> noise(0.0, ts.restart_spread);
  const int null_attempts = std::min(2 * ts.null_space_steps, ts.local_restarts);
  Eigen::VectorXd previous = seed, self_motion;
  for (const Pose& pose : poses) {
    require(pose.matrix().allFinite(), "IK trace: expected finite poses, got NaN or infinity");
    if (stop_requested && stop_requested()) break;
    bool reached = false, refused = false;
    Eigen::VectorXd q = previous;
    bool self_motion_known = false;
    for (int attempt = 0; attempt <= ts.local_restarts && !reached; ++attempt) {
      const bool along_self_motion = attempt > 0 && attempt <= null_attempts;
      if (along_self_motion && !self_motion_known) {
        self_motion = selfMotion(previous);  // only where the first try failed: most waypoints need none
        self_motion_known = true;
      }
      if (along_self_motion && self_motion.size() > 0) {
        const double step = ts.restart_spread * ((attempt + 1) / 2) * (attempt % 2 == 1 ? 1.0 : -1.0);
        q = (previous + step * self_motion).cwiseMax(lower_).cwiseMin(upper_);
      } else if (attempt > 0) {  // the later retries at random, and all of them where the arm has no self-motion
        for (int i = 0; i < q.size(); ++i) q[i] = previous[i] + noise(rng_);
        q = q.cwiseMax(lower_).cwiseMin(upper_);
      }
      double pos_err = 0, rot_err = 0;
      int iterations = 0;
      if (!descend(pose, q, settings_.max_iterations, pos_err, rot_err, iterations)) continue;
      reached = (q - previous).cwiseAbs().maxCoeff() <= ts.max_joint_jump;
      if (reached && step_allowed && !step_allowed(previous, q)) {
        reached = false;
        refused = true;
      }
    }
    if (!reached) {
      out.blocked = refused;
      break;
    }
    out.max_jump = std::max(out.max_jump, (q - previous).cwiseAbs().maxCoeff());
    out.path.push_back(q);
    previous = q;
  }
  out.traced = static_cast<int>(out.path.size());
  out.completion = static_cast<double>(out.traced) / static_cast<double>(poses.size());
  return out;
}

}  // namespace cmaplan
