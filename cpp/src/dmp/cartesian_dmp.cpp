// Cartesian DMP: learning from one demonstration, spatial generalisation and obstacle-aware rollout.

#include "cmaplan/dmp/cartesian_dmp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string str(double v) { return std::to_string(v); }
/// Six significant digits in the shortest notation (1e+08, 0.01, 2.5e-09).
std::string shortNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void checkSettings(const DmpSettings& s) {
  auto finite = [](double v) { return std::isfinite(v); };
  require(finite(s.stiffness) && s.stiffness > 0, "DmpSettings.stiffness: expected K > 0, got " + str(s.stiffness));
  require(finite(s.damping), "DmpSettings.damping: expected a finite D (< 0 for 2 sqrt(K)), got " + str(s.damping));
  require(finite(s.alpha_s) && s.alpha_s > 0, "DmpSettings.alpha_s: expected > 0, got " + str(s.alpha_s));
  require(s.n_basis >= 2, "DmpSettings.n_basis: expected >= 2, got " + std::to_string(s.n_basis));
  require(finite(s.regularisation) && s.regularisation >= 0,
          "DmpSettings.regularisation: expected >= 0, got " + str(s.regularisation));
  require(s.smoothing_window <= 1 || s.smoothing_window % 2 == 1,
          "DmpSettings.smoothing_window: expected an odd number of samples (or <= 1 for none), got " +
              std::to_string(s.smoothing_window));
  require(finite(s.tau),
          "DmpSettings.tau: expected a finite time (<= 0 for the demonstration's duration), got " + str(s.tau));
  require(finite(s.dt), "DmpSettings.dt: expected a finite step (<= 0 for the demonstration's step), got " + str(s.dt));
  require(s.substeps >= 1, "DmpSettings.substeps: expected >= 1, got " + std::to_string(s.substeps));
  require(finite(s.settle_time) && s.settle_time >= 0,
          "DmpSettings.settle_time: expected >= 0 s, got " + str(s.settle_time));
  require(finite(s.min_extent) && s.min_extent > 0, "DmpSettings.min_extent: expected > 0 m, got " + str(s.min_extent));
  require(finite(s.torque_gain) && s.torque_gain >= 0,
          "DmpSettings.torque_gain: expected >= 0, got " + str(s.torque_gain));
}

// Returns an empty string for a rigid transform, else what is wrong with it.
std::string rigidityError(const Pose& pose) {
  if (!pose.matrix().allFinite()) return "expected finite values, got NaN or infinity";
  const Eigen::Matrix3d r = pose.linear();
  const double error = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > 1e-6 || r.determinant() < 0) {
    return "expected a rotation block with R R^T = I and det R = +1 (a unit quaternion), got an error of " +
           str(error) + " and det " + str(r.determinant());
  }
  if ((pose.matrix().row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    return "expected a last row of [0, 0, 0, 1]";
  }
  return {};
}

void requireRigid(const Pose& pose, const std::string& what) {
  const std::string error = rigidityError(pose);
  if (!error.empty()) throw std::invalid_argument(what + ": " + error);
}

Eigen::Quaterniond unitQuaternion(const Pose& pose) { return Eigen::Quaterniond(pose.linear()).normalized(); }

// Derivatives at the samples from the rates on the intervals (the second-order formula of
// numpy.gradient for uneven spacing; one-sided at the ends).
std::vector<Eigen::Vector3d> nodeDerivatives(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& rates) {
  const size_t n = t.size();
  std::vector<Eigen::Vector3d> out(n);
  out[0] = rates[0];
  out[n - 1] = rates[n - 2];
  for (size_t j = 1; j + 1 < n; ++j) {
    const double before = t[j] - t[j - 1], after = t[j + 1] - t[j];
    out[j] = (before * rates[j] + after * rates[j - 1]) / (before + after);
  }
  return out;
}

std::vector<Eigen::Vector3d> differentiate(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& x) {
  std::vector<Eigen::Vector3d> rates(t.size() - 1);
  for (size_t j = 0; j + 1 < t.size(); ++j) rates[j] = (x[j + 1] - x[j]) / (t[j + 1] - t[j]);
  return nodeDerivatives(t, rates);
}

// Centred moving average, shortened at the ends.
void smooth(std::vector<Eigen::Vector3d>& x, int window) {
  if (window <= 1) return;
  const long half = window / 2, n = static_cast<long>(x.size());
  std::vector<Eigen::Vector3d> out(x.size());
  for (long j = 0; j < n; ++j) {
    const long lo = std::max(0L, j - half), hi = std::min(n - 1, j + half);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (long k = lo; k <= hi; ++k) sum += x[k];
    out[j] = sum / static_cast<double>(hi - lo + 1);
  }
  x.swap(out);
}

// Minimal rotation taking unit u onto unit w; a half turn about the perpendicular axis nearest world
// z when they are antiparallel.
Eigen::Matrix3d minimalRotation(const Eigen::Vector3d& u, const Eigen::Vector3d& w) {
  const Eigen::Vector3d axis = u.cross(w);
  const double sine = axis.norm(), cosine = u.dot(w);
  if (sine < 1e-9) {
    if (cosine > 0) return Eigen::Matrix3d::Identity();
    Eigen::Vector3d a = Eigen::Vector3d::UnitZ() - u.z() * u;
    if (a.norm() < 1e-6) a = Eigen::Vector3d::UnitX() - u.x() * u;
    a.normalize();
    return 2.0 * a * a.transpose() - Eigen::Matrix3d::Identity();
  }
  return Eigen::AngleAxisd(std::atan2(sine, cosine), axis / sine).toRotationMatrix();
}

// quaternionExp2() by series below this squared angle [rad^2].
constexpr double kSeriesAngle2 = 0.01;

// exp(r / 2) for |r|^2 = angle2 < kSeriesAngle2: cos(h) and sin(h) / (2 h) by their Taylor series in
// h = angle / 2 (a rollout step turns by far less than 0.1 rad) to h^10, by Estrin's scheme in h^2:
// exact to rounding (the next terms are below 1e-24), and neither a square root nor a sincos call.
inline Eigen::Quaterniond smallQuaternionExp2(const Eigen::Vector3d& r, double angle2) {
  const double h2 = 0.25 * angle2, h4 = h2 * h2, h8 = h4 * h4;
  const double c =
      ((1 - 0.5 * h2) + h4 * ((1.0 / 24) - (1.0 / 720) * h2)) + h8 * ((1.0 / 40320) - (1.0 / 3628800) * h2);
  const double k = 0.5 * (((1 - (1.0 / 6) * h2) + h4 * ((1.0 / 120) - (1.0 / 5040) * h2)) +
                          h8 * ((1.0 / 362880) - (1.0 / 39916800) * h2));
  return Eigen::Quaterniond(c, k * r.x(), k * r.y(), k * r.z());
}

// 2 log(q) of a quaternion that is unit to rounding, for the shorter of q and -q: with cos(h) = |w| and
// sin(h) = |u|, the rotation vector is 2 (h / sin h) u, and h / sin h = acos(|w|) / sqrt(1 - w^2) is
// analytic in |w| on [0, 1] (its nearest singularity is at -1). A degree-20 polynomial in
// z = 1 - 2 |w| (the truncated Chebyshev series, converted to powers of z) gives it to a relative error
// below 1e-15 (checked against quaternionLog2 in the tests): no square root, division or arc tangent
// on the rollout's critical path. Off the unit sphere by a relative d, the result is off by about d.
inline Eigen::Vector3d unitLog2(const Eigen::Quaterniond& q) {
  static constexpr double a[21] = {
      1.2091995761561452,     0.2636001412812842,     0.0697331920520466,     0.019837146922535395,
      0.005861628974968727,   0.00177292845988117,    0.0005447739879775449,  0.00016930995961019217,
      5.3073704288684066e-05, 1.6749076473628142e-05, 5.314282985085204e-06,  1.693858421768224e-06,
      5.418683406699376e-07,  1.734340909220755e-07,  5.574227407434407e-08,  1.8551459340931942e-08,
      6.046741440890457e-09,  1.4991854424550866e-09, 4.6135961717652663e-10, 3.5450620217147844e-10,
      1.2032064233835627e-10};
  const double w = q.w(), z = 1.0 - 2.0 * std::abs(w);
  const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4, z16 = z8 * z8;
  auto pair = [&](int i) { return a[i] + a[i + 1] * z; };
  const double p0 = pair(0) + z2 * pair(2), p4 = pair(4) + z2 * pair(6), p8 = pair(8) + z2 * pair(10);
  const double p12 = pair(12) + z2 * pair(14), p16 = pair(16) + z2 * pair(18);
  const double ratio = ((p0 + z4 * p4) + z8 * (p8 + z4 * p12)) + z16 * (p16 + z4 * a[20]);  // h / sin h
  return std::copysign(2.0 * ratio, w) * q.vec();
}

const std::vector<Eigen::Vector3d>& toolOrigin() {
  static const std::vector<Eigen::Vector3d> origin{Eigen::Vector3d::Zero()};
  return origin;
}

}  // namespace

Eigen::Vector3d quaternionLog2(const Eigen::Quaterniond& q) {
  double w = q.w();
  Eigen::Vector3d u = q.vec();
  if (w < 0) {
    w = -w;
    u = -u;
  }
  const double n = u.norm();
  if (n < 1e-12) return (2.0 / w) * u;  // first order: atan2(n, w) ~ n / w
  // atan2(n, w) for w >= 0; atan of the smaller ratio is cheaper than atan2 and as accurate.
  const double half_angle = n <= w ? std::atan(n / w) : 0.5 * kPi - std::atan(w / n);
  return (2.0 * half_angle / n) * u;
}

Eigen::Vector3d unitQuaternionLog2(const Eigen::Quaterniond& q) { return unitLog2(q); }

Eigen::Quaterniond quaternionExp2(const Eigen::Vector3d& r) {
  const double angle2 = r.squaredNorm();
  if (angle2 < kSeriesAngle2) return smallQuaternionExp2(r, angle2);
  const double angle = std::sqrt(angle2), half = 0.5 * angle, k = std::sin(half) / angle;
  return Eigen::Quaterniond(std::cos(half), k * r.x(), k * r.y(), k * r.z());
}

bool forcingMap(const Eigen::Vector3d& learned, const Eigen::Vector3d& target, Generalisation mode, double min_extent,
                Eigen::Matrix3d& map, Eigen::Matrix3d& rotation) {
  map.setIdentity();
  rotation.setIdentity();
  const double ln = learned.norm(), tn = target.norm();
  if (mode == Generalisation::None || ln < min_extent) return true;  // nothing to map from: replay as learned
  if (tn < min_extent) return false;
  if (mode == Generalisation::RotationDilatation) {
    rotation = minimalRotation(learned / ln, target / tn);
  } else {
    // Rotation about the vertical, the horizontal extent and the rise scaled each on its own, so that
    // S maps the learned start-goal vector exactly onto the new one (as DMP++'s S does) while "up"
    // stays up: a uniform scale would stretch the demonstrated rise with the horizontal distance and
    // leave a residual vertical force (a dip before a lift).
    const Eigen::Vector2d lh = learned.head<2>(), th = target.head<2>();
    double horizontal = tn / ln;
    if (lh.norm() >= min_extent && th.norm() >= min_extent) {
      const double angle = std::atan2(lh.x() * th.y() - lh.y() * th.x(), lh.dot(th));
      rotation = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      horizontal = th.norm() / lh.norm();
    }
    double vertical = std::abs(learned.z()) >= min_extent ? target.z() / learned.z() : horizontal;
    if (mode == Generalisation::ZRotationHorizontalDilatation) vertical = 1.0;
    map = rotation * Eigen::Vector3d(horizontal, horizontal, vertical).asDiagonal();
    return true;
  }
  map = (tn / ln) * rotation;
  return true;
}

CartesianDmp::CartesianDmp(const DmpSettings& settings) : settings_(settings) {
  checkSettings(settings);
  damping_ = settings.damping < 0 ? 2.0 * std::sqrt(settings.stiffness) : settings.damping;
  const int n = settings.n_basis;
  centres_.resize(n);
  widths_.resize(n);
  for (int i = 0; i < n; ++i) centres_[i] = std::exp(-settings.alpha_s * i / n);
  for (int i = 0; i + 1 < n; ++i)
    widths_[i] = 1.0 / ((centres_[i + 1] - centres_[i]) * (centres_[i + 1] - centres_[i]));
  widths_[n - 1] = widths_[n - 2];
  weights_ = Eigen::MatrixXd::Zero(n, 6);
}

double CartesianDmp::tau() const { return settings_.tau > 0 ? settings_.tau : demo_duration_; }
double CartesianDmp::dt() const { return settings_.dt > 0 ? settings_.dt : demo_step_; }
size_t CartesianDmp::steps() const {
  if (!trained_) return 0;
  return static_cast<size_t>(std::max(1.0, std::ceil((tau() + settings_.settle_time) / dt() - 1e-9)));
}

Eigen::VectorXd CartesianDmp::activations(double s) const {
  // The nearest centre is never further than exp(-160) away in activation, so the normalisation is
  // safe; entries below 1e-100 are dropped so products never reach subnormal numbers (which make the
  // regression's matrix products many times slower).
  const Eigen::ArrayXd exponent = widths_.array() * (s - centres_.array()).square();
  const Eigen::ArrayXd psi = (exponent < 700.0).select((-exponent).exp(), 0.0);
  Eigen::VectorXd out = (s / std::max(psi.sum(), 1e-300)) * psi.matrix();
  out = (out.array() < 1e-100).select(0.0, out);
  return out;
}

Eigen::Matrix<double, 6, 1> CartesianDmp::forcing(double s) const { return weights_.transpose() * activations(s); }

void CartesianDmp::imitate(const std::vector<double>& times, const std::vector<Pose>& poses) {
  const size_t n = times.size();
  require(poses.size() == n, "CartesianDmp::imitate: expected as many poses as times, got " +
                                 std::to_string(poses.size()) + " poses and " + std::to_string(n) + " times");
  require(n >= 3,
          "CartesianDmp::imitate: expected at least 3 samples (accelerations need them), got " + std::to_string(n));
  for (size_t j = 0; j < n; ++j) {
    const std::string index = "[" + std::to_string(j) + "]";
    if (!std::isfinite(times[j]))
      throw std::invalid_argument("CartesianDmp::imitate: times" + index + " is not finite");
    if (j > 0 && !(times[j] > times[j - 1])) {
      throw std::invalid_argument("CartesianDmp::imitate: expected strictly increasing times, got times" + index +
                                  " = " + str(times[j]) + " after " + str(times[j - 1]));
    }
    if (j > 0 && !(times[j] - times[j - 1] >= kMinDmpSampleStep)) {
      throw std::invalid_argument("CartesianDmp::imitate: expected samples at least " +
                                  shortNumber(kMinDmpSampleStep) + " s apart, got times" + index + " - times[" +
                                  std::to_string(j - 1) + "] = " + shortNumber(times[j] - times[j - 1]) + " s");
    }
    const std::string error = rigidityError(poses[j]);
    if (!error.empty()) throw std::invalid_argument("CartesianDmp::imitate: poses" + index + ": " + error);
  }

  // The rollout's length follows from the demonstration (its duration, or its sampling step when dt
  // <= 0): bound it before anything is allocated by it.
  const double demo_duration = times[n - 1] - times[0];
  const double tau = settings_.tau > 0 ? settings_.tau : demo_duration;
  const double dt = settings_.dt > 0 ? settings_.dt : demo_duration / static_cast<double>(n - 1);
  const double substeps = std::ceil((tau + settings_.settle_time) / dt - 1e-9) * settings_.substeps;
  require(substeps <= kMaxDmpSubsteps,
          "CartesianDmp::imitate: expected a rollout of at most " + shortNumber(kMaxDmpSubsteps) +
              " integration sub-steps ((tau + settle_time) / dt * substeps), got " + shortNumber(substeps) +
              " (tau " + shortNumber(tau) + " s, dt " + shortNumber(dt) + " s, the demonstration spanning " +
              shortNumber(demo_duration) + " s); shorten the demonstration or raise DmpSettings.dt");

  // Time from the first sample; quaternions sign-continuous so finite differences are short turns.
  std::vector<double> t(n);
  std::vector<Eigen::Vector3d> x(n);
  std::vector<Eigen::Quaterniond> q(n);
  for (size_t j = 0; j < n; ++j) {
    t[j] = times[j] - times[0];
    x[j] = poses[j].translation();
    q[j] = unitQuaternion(poses[j]);
    if (j > 0 && q[j].coeffs().dot(q[j - 1].coeffs()) < 0) q[j].coeffs() = -q[j].coeffs();
  }
  const double duration = t[n - 1];

  std::vector<Eigen::Vector3d> xd = differentiate(t, x);
  smooth(xd, settings_.smoothing_window);
  std::vector<Eigen::Vector3d> xdd = differentiate(t, xd);
  smooth(xdd, settings_.smoothing_window);
  std::vector<Eigen::Vector3d> turn_rates(n - 1);
  for (size_t j = 0; j + 1 < n; ++j) turn_rates[j] = quaternionLog2(q[j + 1] * q[j].conjugate()) / (t[j + 1] - t[j]);
  std::vector<Eigen::Vector3d> omega = nodeDerivatives(t, turn_rates);
  smooth(omega, settings_.smoothing_window);
  std::vector<Eigen::Vector3d> omega_d = differentiate(t, omega);
  smooth(omega_d, settings_.smoothing_window);

  // Target forcing terms: f = (T^2 a - K (g - x) + D T v + K (g - x0) s) / K, the same form for the
  // rotation vectors 2 log(g conj(q)).
  const double K = settings_.stiffness, D = damping_, T = duration;
  const Eigen::Vector3d g = x[n - 1], dg = g - x[0];
  const Eigen::Quaterniond qg = q[n - 1];
  const Eigen::Vector3d dr = quaternionLog2(qg * q[0].conjugate());
  const int nb = settings_.n_basis;
  Eigen::MatrixXd phi(n, nb), target(n, 6);
  for (size_t j = 0; j < n; ++j) {
    const double s = std::exp(-settings_.alpha_s * t[j] / T);
    phi.row(j) = activations(s).transpose();
    const Eigen::Vector3d r = quaternionLog2(qg * q[j].conjugate());
    target.row(j).head<3>() = ((T * T * xdd[j] - K * (g - x[j]) + D * T * xd[j] + K * s * dg) / K).transpose();
    target.row(j).tail<3>() = ((T * T * omega_d[j] - K * r + D * T * omega[j] + K * s * dr) / K).transpose();
  }
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(nb, nb);
  normal.selfadjointView<Eigen::Lower>().rankUpdate(phi.transpose());
  normal.diagonal().array() += settings_.regularisation;
  weights_ = normal.selfadjointView<Eigen::Lower>().ldlt().solve(phi.transpose() * target);
  require(weights_.allFinite(),
          "CartesianDmp::imitate: the regression failed (non-finite weights); raise "
          "DmpSettings.regularisation");

  demo_duration_ = duration;
  demo_step_ = duration / static_cast<double>(n - 1);
  demo_start_ = Pose::Identity();
  demo_start_.linear() = q[0].toRotationMatrix();
  demo_start_.translation() = x[0];
  demo_goal_ = Pose::Identity();
  demo_goal_.linear() = qg.toRotationMatrix();
  demo_goal_.translation() = g;
  trained_ = true;
  tabulate();
  configure(demo_start_, demo_goal_);
}

void CartesianDmp::tabulate() {
  const size_t m = steps() * static_cast<size_t>(settings_.substeps);
  const double h = dt() / settings_.substeps;
  table_.resize(m);
  for (size_t j = 0; j < m; ++j) {
    const double s = std::exp(-settings_.alpha_s * (static_cast<double>(j) * h) / tau());
    const Eigen::Matrix<double, 6, 1> f = forcing(s);
    table_[j] = {s, f.head<3>(), f.tail<3>()};
  }
}

void CartesianDmp::requireTrained(const char* what) const {
  if (!trained_)
    throw std::logic_error(std::string("CartesianDmp::") + what + ": no demonstration yet; call imitate() first");
}

CartesianDmp::Boundary CartesianDmp::boundaryFor(const Pose& start, const Pose& goal, const char* what) const {
  requireRigid(start, std::string("CartesianDmp::") + what + ": start");
  requireRigid(goal, std::string("CartesianDmp::") + what + ": goal");
  Boundary b;
  b.x0 = start.translation();
  b.g = goal.translation();
  b.q0 = unitQuaternion(start);
  b.qg = unitQuaternion(goal);
  Eigen::Matrix3d rotation;
  const Eigen::Vector3d learned = demo_goal_.translation() - demo_start_.translation();
  if (!cmaplan::forcingMap(learned, b.g - b.x0, settings_.generalisation, settings_.min_extent, b.position_map,
                           rotation)) {
    throw std::invalid_argument(
        std::string("CartesianDmp::") + what +
        ": the goal position equals the start position (|g - x0| = " + str((b.g - b.x0).norm()) + " m < min_extent " +
        str(settings_.min_extent) + " m) but the demonstration moved " + str(learned.norm()) +
        " m and the rotation-dilatation needs a direction to map it onto; move the goal or use "
        "Generalisation::None");
  }
  b.orientation_map = settings_.rotate_orientation_forcing ? rotation : Eigen::Matrix3d::Identity();
  return b;
}

void CartesianDmp::configure(const Pose& start, const Pose& goal) {
  requireTrained("configure");
  boundary_ = boundaryFor(start, goal, "configure");
  start_ = start;
  goal_ = goal;
  position_map_ = boundary_.position_map;
}

DmpRollout CartesianDmp::rollout(const ObstaclePotential* potential,
                                 const std::vector<Eigen::Vector3d>& control_points) const {
  DmpRollout out;
  rollout(potential, control_points, out);
  return out;
}

void CartesianDmp::rollout(const ObstaclePotential* potential, const std::vector<Eigen::Vector3d>& control_points,
                           DmpRollout& out) const {
  requireTrained("rollout");
  for (size_t i = 0; i < control_points.size(); ++i) {
    if (!control_points[i].allFinite()) {
      throw std::invalid_argument("CartesianDmp::rollout: control_points[" + std::to_string(i) +
                                  "]: expected finite values, got NaN or infinity");
    }
  }
  integrate(boundary_, potential, control_points, out);
}

DmpRollout CartesianDmp::templateRollout() const {
  requireTrained("templateRollout");
  DmpRollout out;
  integrate(boundaryFor(demo_start_, demo_goal_, "templateRollout"), nullptr, {}, out);
  return out;
}

void CartesianDmp::integrate(const Boundary& b, const ObstaclePotential* potential,
                             const std::vector<Eigen::Vector3d>& control_points, DmpRollout& out) const {
  const size_t steps = this->steps(), sub = static_cast<size_t>(settings_.substeps);
  const double K = settings_.stiffness, D = damping_, tau = this->tau(), step = dt();
  const double k = step / static_cast<double>(sub) / tau;  // h / tau: both equations are scaled by tau
  const double inverse_tau = 1.0 / tau;
  const bool avoid = potential != nullptr && !potential->empty();
  const std::vector<Eigen::Vector3d>& points = control_points.empty() ? toolOrigin() : control_points;
  const double torque_gain = settings_.torque_gain;

  out.times.resize(steps + 1);
  out.poses.resize(steps + 1);
  out.orientations.resize(steps + 1);
  out.linear_velocities.resize(steps + 1);
  out.angular_velocities.resize(steps + 1);

  Eigen::Vector3d x = b.x0, v = Eigen::Vector3d::Zero(), eta = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = b.q0;
  const Eigen::Vector3d dg = b.g - b.x0, dr = quaternionLog2(b.qg * b.q0.conjugate());
  Eigen::Matrix3d rotation = q.toRotationMatrix();
  auto record = [&](size_t i) {
    out.times[i] = static_cast<double>(i) * step;
    Pose& pose = out.poses[i];
    pose.linear() = rotation;  // every entry written once (no setIdentity() first)
    pose.translation() = x;
    pose.matrix().row(3) = Eigen::RowVector4d(0, 0, 0, 1);
    out.orientations[i] = q;
    out.linear_velocities[i] = v * inverse_tau;
    out.angular_velocities[i] = eta * inverse_tau;
  };
  record(0);

  // The control points in chunks of RigidBodyPoints::kMaxPoints, laid out once for the whole rollout
  // (the first kPreparedChunks chunks; any further ones at every step).
  constexpr size_t kChunk = RigidBodyPoints::kMaxPoints, kPreparedChunks = 4;
  const size_t chunks = avoid ? (points.size() + kChunk - 1) / kChunk : 0;
  std::array<RigidBodyPoints, kPreparedChunks> prepared;
  auto chunk = [&](size_t c) {
    return RigidBodyPoints(points.data() + c * kChunk, std::min(kChunk, points.size() - c * kChunk));
  };
  for (size_t c = 0; c < std::min(chunks, kPreparedChunks); ++c) prepared[c] = chunk(c);
  // The float32 force kernel runs with subnormals flushed to zero: set once here, not at every call.
  std::optional<SubnormalsFlushedToZero> flushed;
  if (avoid) flushed.emplace();

  const bool apply_torque = avoid && torque_gain > 0;
  const PhaseSample* phase = table_.data();
  for (size_t i = 1; i <= steps; ++i) {
    for (size_t j = 0; j < sub; ++j, ++phase) {
      // In the order of the equations, the orientation's logarithm before the obstacle forces: its chain
      // of operations then runs alongside theirs (the forces first, or the whole orientation update
      // before them, measured slower).
      Eigen::Vector3d acc = K * (b.g - x - phase->s * dg + b.position_map * phase->f_position) - D * v;
      Eigen::Vector3d acc_turn =
          K * (unitLog2(b.qg * q.conjugate()) - phase->s * dr + b.orientation_map * phase->f_orientation) -
          D * eta;
      if (avoid) {
        const Eigen::Vector3d velocity = v * inverse_tau, omega = eta * inverse_tau;
        for (size_t c = 0; c < chunks; ++c) {
          Eigen::Vector3d f, torque;
          potential->rigidBodyForce(x, rotation, velocity, omega, c < kPreparedChunks ? prepared[c] : chunk(c), f,
                                    apply_torque ? &torque : nullptr);
          acc += f;
          if (apply_torque) acc_turn += torque_gain * torque;
        }
      }
      v += k * acc;
      x += k * v;
      eta += k * acc_turn;
      const Eigen::Vector3d r = k * eta;
      const double angle2 = r.squaredNorm();
      q = (angle2 < kSeriesAngle2 ? smallQuaternionExp2(r, angle2) : quaternionExp2(r)) * q;
      // q stays unit to rounding: one Newton step of 1 / sqrt(|q|^2) from 1 renormalises it (its error
      // is 3/8 of the squared deviation) without a square root or a division.
      q.coeffs() *= 1.5 - 0.5 * q.squaredNorm();
      rotation = q.toRotationMatrix();
    }
    record(i);
  }
}

}  // namespace cmaplan
