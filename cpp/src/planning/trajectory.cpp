#include "cmaplan/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "cmaplan/errors.hpp"

namespace cmaplan {

namespace {

// The discrete speed profile. A path of m straight pieces with lengths L_k > 0 and unit directions
// e_k is traversed at a constant path speed w_k per piece (duration h_k = L_k / w_k). Working with
// x_k = w_k^2, the conditions below imply the finite-difference bounds of trajectory.hpp:
// - velocity: w_k <= V_i / |e_ki| for every joint i;
// - vertex j between pieces j-1 and j, with d = e_j - e_{j-1}, Lmin = min(L_{j-1}, L_j) and
//   T = (h_{j-1} + h_j) / 2: the velocity change e_j w_j - e_{j-1} w_{j-1} splits into a change of
//   direction d * min(w) and a change of speed along the faster piece's direction. Capping both
//   speeds at C_j makes the first at most rho_i A_i T with rho_i = |d_i| C_j^2 / (A_i Lmin), since
//   T >= Lmin / max(w). The second is at most the remaining (1 - rho_i) A_i T when
//   |x_j - x_{j-1}| <= 2 a_j Lmin with a_j = min_i (1 - rho_i) A_i / max(|e_ji|, |e_{j-1,i}|),
//   because T >= Lmin (w_{j-1} + w_j) / (2 w_{j-1} w_j) and 4 w w' <= (w + w')^2.
//   C_j gives the direction change kCornerShare of the budget at most: at a reversal the robot
//   passes the vertex at about sqrt(A L / 4), nearly at rest.
// - ends at rest (a virtual interval of zero duration): x_0 <= a L_0 / 2 with a = min_i A_i / |e_0i|,
//   likewise for the last piece.
// These constraints are all of the form x_k <= f(x_l) with f increasing, so the feasible set has a
// greatest element: the forward-backward pass of the phase-plane method computes it.
constexpr double kCornerShare = 0.5;
// Limits shrink by this factor so that rounding in h = L / sqrt(x) cannot push a bound over.
constexpr double kRoundingMargin = 1.0 - 1e-9;

struct Piece {
  Eigen::VectorXd direction;  // unit, Euclidean norm
  double length = 0;
};

// Largest path acceleration along `direction` (or along either of two directions) that keeps every
// joint within `budget_i` A_i.
double pathAcceleration(const Eigen::VectorXd& e_max_abs, const Eigen::VectorXd& A, const Eigen::VectorXd& budget) {
  double a = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < A.size(); ++i) {
    if (e_max_abs[i] > 0) a = std::min(a, budget[i] * A[i] / e_max_abs[i]);
  }
  return a;
}

// Squared path speeds of the pieces, the greatest that satisfies the conditions above and x_k <= cap_k.
std::vector<double> speedProfile(const std::vector<Piece>& pieces, std::vector<double> cap, const JointLimits& limits) {
  const size_t m = pieces.size();
  const Eigen::VectorXd& V = limits.velocity;
  const Eigen::VectorXd& A = limits.acceleration;
  const Eigen::VectorXd full = Eigen::VectorXd::Ones(A.size());
  for (size_t k = 0; k < m; ++k) {
    for (Eigen::Index i = 0; i < V.size(); ++i) {
      const double e = std::abs(pieces[k].direction[i]);
      if (e > 0) cap[k] = std::min(cap[k], (V[i] / e) * (V[i] / e));
    }
  }
  // Corner caps C_j (squared) bound both neighbours' final speeds.
  std::vector<double> corner_cap(m + 1, std::numeric_limits<double>::infinity());
  std::vector<double> accel(m + 1), run(m + 1);  // a_j and the length 2 a_j is taken over, per vertex
  for (size_t j = 1; j < m; ++j) {
    const Piece& p = pieces[j - 1];
    const Piece& q = pieces[j];
    const Eigen::VectorXd turn = (q.direction - p.direction).cwiseAbs();
    const double lmin = std::min(p.length, q.length);
    // Neither neighbour can exceed max(cap); a smaller C_j leaves more of the budget to the speed change.
    double c2 = std::max(cap[j - 1], cap[j]);
    for (Eigen::Index i = 0; i < A.size(); ++i) {
      if (turn[i] > 0) c2 = std::min(c2, kCornerShare * A[i] * lmin / turn[i]);
    }
    corner_cap[j] = c2;
    Eigen::VectorXd budget(A.size());
    for (Eigen::Index i = 0; i < A.size(); ++i) budget[i] = 1.0 - turn[i] * c2 / (A[i] * lmin);
    accel[j] = pathAcceleration(p.direction.cwiseAbs().cwiseMax(q.direction.cwiseAbs()), A, budget);
    run[j] = 2.0 * lmin;
  }
  for (size_t k = 0; k < m; ++k) cap[k] = std::min({cap[k], corner_cap[k], corner_cap[k + 1]});
  const double start = pathAcceleration(pieces.front().direction.cwiseAbs(), A, full) * pieces.front().length / 2;
  const double stop = pathAcceleration(pieces.back().direction.cwiseAbs(), A, full) * pieces.back().length / 2;

  std::vector<double> x(m);
  x[0] = std::min(cap[0], start);
  for (size_t k = 1; k < m; ++k) x[k] = std::min(cap[k], x[k - 1] + accel[k] * run[k]);
  x[m - 1] = std::min(x[m - 1], stop);
  for (size_t k = m - 1; k-- > 0;) x[k] = std::min(x[k], x[k + 1] + accel[k + 1] * run[k + 1]);
  return x;
}

Piece pieceBetween(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Piece p;
  const Eigen::VectorXd d = b - a;
  p.length = d.norm();
  p.direction = d / p.length;
  return p;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

void checkTrajectory(const JointTrajectory& trajectory, int dof, const char* what) {
  const std::string name(what);
  require(!trajectory.times.empty(), name + ": expected at least one sample, got none");
  require(trajectory.times.size() == trajectory.positions.size(),
          name + ": expected as many times as positions, got " + std::to_string(trajectory.times.size()) +
              " times and " + std::to_string(trajectory.positions.size()) + " positions");
  for (size_t k = 0; k < trajectory.size(); ++k) {
    const Eigen::VectorXd& q = trajectory.positions[k];
    const std::string at = name + ": positions[" + std::to_string(k) + "]";
    require(dof < 0 || q.size() == dof,
            at + ": expected " + std::to_string(dof) + " joint values, got " + std::to_string(q.size()));
    require(q.allFinite(), at + ": expected finite values, got NaN or infinity");
    require(std::isfinite(trajectory.times[k]),
            name + ": times[" + std::to_string(k) + "]: expected a finite time, got " + num(trajectory.times[k]));
    if (k > 0) {
      require(q.size() == trajectory.positions[0].size(),
              at + ": expected " + std::to_string(trajectory.positions[0].size()) + " joint values like positions[0], got " +
                  std::to_string(q.size()));
      require(trajectory.times[k] > trajectory.times[k - 1],
              name + ": expected strictly increasing times, got times[" + std::to_string(k) + "] = " +
                  num(trajectory.times[k]) + " after times[" + std::to_string(k - 1) + "] = " +
                  num(trajectory.times[k - 1]));
    }
  }
}

std::vector<Eigen::VectorXd> velocities(const JointTrajectory& trajectory) {
  std::vector<Eigen::VectorXd> v;
  for (size_t k = 0; k + 1 < trajectory.size(); ++k) {
    v.push_back((trajectory.positions[k + 1] - trajectory.positions[k]) / (trajectory.times[k + 1] - trajectory.times[k]));
  }
  return v;
}

std::vector<Eigen::VectorXd> accelerations(const JointTrajectory& trajectory) {
  const size_t n = trajectory.size();
  if (n == 0) return {};
  const long dof = trajectory.positions[0].size();
  if (n == 1) return {Eigen::VectorXd::Zero(dof)};
  const std::vector<Eigen::VectorXd> v = velocities(trajectory);
  const auto& t = trajectory.times;
  std::vector<Eigen::VectorXd> a(n);
  a[0] = 2.0 * v[0] / (t[1] - t[0]);
  for (size_t k = 1; k + 1 < n; ++k) a[k] = 2.0 * (v[k] - v[k - 1]) / (t[k + 1] - t[k - 1]);
  a[n - 1] = -2.0 * v[n - 2] / (t[n - 1] - t[n - 2]);
  return a;
}

Eigen::VectorXd sample(const JointTrajectory& trajectory, double t) {
  require(!trajectory.empty(), "sample: expected a trajectory with at least one sample, got none");
  require(!std::isnan(t), "sample: expected a time, got NaN");
  const auto& times = trajectory.times;
  if (t <= times.front()) return trajectory.positions.front();
  if (t >= times.back()) return trajectory.positions.back();
  const size_t k = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());  // times[k-1] <= t < times[k]
  const double s = (t - times[k - 1]) / (times[k] - times[k - 1]);
  return trajectory.positions[k - 1] + s * (trajectory.positions[k] - trajectory.positions[k - 1]);
}

JointLimits effectiveLimits(const RobotModel& robot, double velocity_scale, double acceleration_scale) {
  JointLimits limits{robot.velocityLimits(), robot.accelerationLimits()};
  for (Eigen::Index i = 0; i < limits.velocity.size(); ++i) {
    if (!(limits.velocity[i] > 0)) limits.velocity[i] = kDefaultVelocityLimit;
    if (!(limits.acceleration[i] > 0)) limits.acceleration[i] = kDefaultAccelerationLimit;
  }
  limits.velocity *= velocity_scale;
  limits.acceleration *= acceleration_scale;
  return limits;
}

void checkTimingSettings(const TimingSettings& s) {
  require(s.velocity_scale > 0 && s.velocity_scale <= 1,
          "TimingSettings.velocity_scale: expected a value in (0, 1], got " + num(s.velocity_scale));
  require(s.acceleration_scale > 0 && s.acceleration_scale <= 1,
          "TimingSettings.acceleration_scale: expected a value in (0, 1], got " + num(s.acceleration_scale));
  require(std::isfinite(s.resolution) && s.resolution > 0,
          "TimingSettings.resolution: expected a finite joint step > 0 [rad], got " + num(s.resolution));
}

namespace {

JointLimits marginLimits(const RobotModel& robot, const TimingSettings& s) {
  return effectiveLimits(robot, s.velocity_scale * kRoundingMargin, s.acceleration_scale * kRoundingMargin);
}

// Waypoints densified to the resolution, consecutive duplicates dropped.
std::vector<Eigen::VectorXd> densify(const std::vector<Eigen::VectorXd>& waypoints, double resolution) {
  std::vector<Eigen::VectorXd> out{waypoints.front()};
  for (size_t j = 1; j < waypoints.size(); ++j) {
    const Eigen::VectorXd& from = out.back();
    const Eigen::VectorXd& to = waypoints[j];
    const double span = (to - from).cwiseAbs().maxCoeff();
    if (span == 0) continue;
    const double steps_needed = std::ceil(span / resolution);
    require(steps_needed <= 1e7, "timeParameterizePath: resolution " + num(resolution) +
                                     " needs more than 1e7 samples for waypoint " + std::to_string(j) +
                                     "; expected a coarser resolution");
    const long steps = std::max(1L, static_cast<long>(steps_needed));
    const Eigen::VectorXd start = from;  // `from` refers into `out`, which grows below
    for (long i = 1; i < steps; ++i) out.push_back(start + (to - start) * (static_cast<double>(i) / steps));
    out.push_back(to);
  }
  return out;
}

}  // namespace

JointTrajectory timeParameterizePath(const RobotModel& robot, const std::vector<Eigen::VectorXd>& waypoints,
                                     const TimingSettings& settings) {
  checkTimingSettings(settings);
  require(!waypoints.empty(), "timeParameterizePath: expected at least one waypoint, got none");
  for (size_t j = 0; j < waypoints.size(); ++j) {
    robot.checkConfiguration(waypoints[j], ("timeParameterizePath: waypoints[" + std::to_string(j) + "]").c_str());
  }
  JointTrajectory out;
  out.positions = densify(waypoints, settings.resolution);
  out.times.assign(1, 0.0);
  if (out.positions.size() == 1) return out;

  std::vector<Piece> pieces;
  for (size_t k = 0; k + 1 < out.positions.size(); ++k) pieces.push_back(pieceBetween(out.positions[k], out.positions[k + 1]));
  const std::vector<double> x = speedProfile(pieces, std::vector<double>(pieces.size(), std::numeric_limits<double>::infinity()),
                                             marginLimits(robot, settings));
  for (size_t k = 0; k < pieces.size(); ++k) out.times.push_back(out.times.back() + pieces[k].length / std::sqrt(x[k]));
  return out;
}

JointTrajectory retimeTimedPath(const RobotModel& robot, const std::vector<double>& times,
                                const std::vector<Eigen::VectorXd>& positions, const TimingSettings& settings) {
  checkTimingSettings(settings);
  JointTrajectory in{times, positions};
  checkTrajectory(in, robot.dof(), "retimeTimedPath");
  const JointLimits limits = marginLimits(robot, settings);
  const size_t n = in.size();
  std::vector<double> h(n > 0 ? n - 1 : 0);
  for (size_t k = 0; k + 1 < n; ++k) h[k] = times[k + 1] - times[k];

  // Each run of moving intervals between standing-still intervals (or the ends) is rest to rest.
  size_t k = 0;
  while (k + 1 < n) {
    if ((positions[k + 1] - positions[k]).cwiseAbs().maxCoeff() == 0) {
      ++k;
      continue;
    }
    const size_t first = k;
    std::vector<Piece> pieces;
    std::vector<double> original;  // squared path speed of the given timing
    for (; k + 1 < n && (positions[k + 1] - positions[k]).cwiseAbs().maxCoeff() > 0; ++k) {
      pieces.push_back(pieceBetween(positions[k], positions[k + 1]));
      const double w = pieces.back().length / h[k];
      original.push_back(w * w);
    }
    const std::vector<double> x = speedProfile(pieces, original, limits);
    for (size_t p = 0; p < pieces.size(); ++p) {
      // Untouched intervals keep their exact duration.
      if (x[p] < original[p]) h[first + p] = pieces[p].length / std::sqrt(x[p]);
    }
  }

  JointTrajectory out{{times[0]}, positions};
  double shift = 0;  // accumulated stretching, so that untouched prefixes keep their exact times
  for (size_t j = 0; j + 1 < n; ++j) {
    shift += h[j] - (times[j + 1] - times[j]);
    out.times.push_back(shift == 0 ? times[j + 1] : out.times.back() + h[j]);
  }
  return out;
}

JointTrajectory concatenate(const JointTrajectory& a, const JointTrajectory& b) {
  if (a.empty() && b.empty()) return {};
  if (!a.empty()) checkTrajectory(a, -1, "concatenate: a");
  if (!b.empty()) checkTrajectory(b, -1, "concatenate: b");
  if (a.empty()) return b;
  if (b.empty()) return a;
  const Eigen::VectorXd& last = a.positions.back();
  const Eigen::VectorXd& first = b.positions.front();
  require(last.size() == first.size(), "concatenate: expected trajectories of the same dimension, got " +
                                           std::to_string(last.size()) + " and " + std::to_string(first.size()));
  const double gap = (last - first).cwiseAbs().maxCoeff();
  require(gap <= 1e-9, "concatenate: expected b to start where a ends (within 1e-9), got a gap of " + num(gap) +
                           " (max-norm)");
  JointTrajectory out = a;
  const double shift = a.times.back() - b.times.front();
  for (size_t k = 1; k < b.size(); ++k) {
    out.times.push_back(b.times[k] + shift);
    out.positions.push_back(b.positions[k]);
  }
  return out;
}

}  // namespace cmaplan
