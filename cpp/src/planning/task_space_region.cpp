#include "cmaplan/planning/task_space_region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

constexpr double kPi = 3.141592653589793238462643383279502884;
constexpr double kTwoPi = 2 * kPi;
/// Slack on "a range spans at most 2 pi" so that [-pi, pi] written with rounded constants passes.
constexpr double kFullCircleSlack = 1e-9;
/// Below this |cos pitch| only roll -+ yaw is defined (gimbal lock).
constexpr double kGimbalLock = 1e-9;

std::string num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

bool isAngleRow(TsrCoordinates c, int row) { return row >= 3 || (c == TsrCoordinates::Cylindrical && row == 1); }

/// A uniform double in [0, 1) from 53 random bits: the same sequence on every platform, unlike
/// std::uniform_real_distribution whose algorithm the standard leaves open.
double unitUniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * unitUniform(rng); }

bool coversCircle(double lo, double hi) { return hi - lo >= kTwoPi - kFullCircleSlack; }

/// Signed distance on the circle from `theta` to the arc [lo, hi]: 0 inside, positive past `hi`,
/// negative before `lo`, whichever bound is nearer.
double angleExcess(double theta, double lo, double hi) {
  if (coversCircle(lo, hi)) return 0;
  const double width = hi - lo;
  double d = std::fmod(theta - lo, kTwoPi);
  if (d < 0) d += kTwoPi;
  if (d <= width) return 0;
  const double past_upper = d - width;
  const double before_lower = kTwoPi - d;
  return past_upper <= before_lower ? past_upper : -before_lower;
}

void checkPose(const Pose& pose, const char* what) {
  const Eigen::Matrix4d& m = pose.matrix();
  require(m.allFinite(), std::string(what) + ": expected finite values, got NaN or infinity");
  const Eigen::Matrix3d r = pose.linear();
  const double error = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  require(error <= 1e-6 && r.determinant() > 0,
          std::string(what) + ": expected a rotation block with R R^T = I and det R = +1, got an error of " +
              num(error) + " and det " + num(r.determinant()));
}

/// Rows the pitch-singular minimisation needs: excess of roll = c + sigma * t and of yaw = t.
struct GimbalFamily {
  double c, sigma;
  double roll_lo, roll_hi, yaw_lo, yaw_hi;
  double rollExcess(double t) const { return angleExcess(c + sigma * t, roll_lo, roll_hi); }
  double yawExcess(double t) const { return angleExcess(t, yaw_lo, yaw_hi); }
  double cost(double t) const { return std::pow(rollExcess(t), 2) + std::pow(yawExcess(t), 2); }
};

/// Parameter values t in [0, 2 pi) where the arc excess of `a + s * t` changes formula: at the two
/// bounds and at the middle of the complementary arc (where the nearer bound switches).
void addBreakpoints(double a, double s, double lo, double hi, std::vector<double>& out) {
  if (coversCircle(lo, hi)) return;
  for (double v : {lo, hi, hi + (kTwoPi - (hi - lo)) / 2}) {
    double t = std::fmod(s * (v - a), kTwoPi);
    if (t < 0) t += kTwoPi;
    out.push_back(t);
  }
}

/// argmin over t of (roll excess)^2 + (yaw excess)^2 along the family: both excesses are affine
/// between breakpoints, so each piece is a convex quadratic with a closed-form minimiser.
double minimiseFamily(const GimbalFamily& f) {
  std::vector<double> cuts;
  addBreakpoints(f.c, f.sigma, f.roll_lo, f.roll_hi, cuts);
  addBreakpoints(0.0, 1.0, f.yaw_lo, f.yaw_hi, cuts);
  if (cuts.empty()) return 0.0;
  std::sort(cuts.begin(), cuts.end());
  cuts.push_back(cuts.front() + kTwoPi);
  double best_t = cuts.front(), best = f.cost(best_t);
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = cuts[i], b = cuts[i + 1];
    if (b - a < 1e-15) continue;
    const double t1 = a + (b - a) / 3, t2 = a + 2 * (b - a) / 3;
    const double r1 = f.rollExcess(t1), y1 = f.yawExcess(t1);
    const double sr = (f.rollExcess(t2) - r1) / (t2 - t1), sy = (f.yawExcess(t2) - y1) / (t2 - t1);
    const double curvature = sr * sr + sy * sy;
    const double t = curvature > 0 ? std::clamp(t1 - (r1 * sr + y1 * sy) / curvature, a, b) : t1;
    for (double candidate : {t, a, b}) {
      const double cost = f.cost(candidate);
      if (cost < best) best = cost, best_t = candidate;
    }
  }
  return best_t;
}

}  // namespace

Pose poseFromXyzRpy(const Vector6d& v) {
  Pose pose = Pose::Identity();
  pose.translation() = v.head<3>();
  pose.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  return pose;
}

Vector6d xyzRpyFromPose(const Pose& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  Vector6d v;
  v.head<3>() = pose.translation();
  const double cp = std::hypot(r(0, 0), r(1, 0));
  v[4] = std::atan2(-r(2, 0), cp);
  if (cp > kGimbalLock) {
    v[3] = std::atan2(r(2, 1), r(2, 2));
    v[5] = std::atan2(r(1, 0), r(0, 0));
  } else {
    // Only roll - yaw (pitch +pi/2) or roll + yaw (pitch -pi/2) is defined; put it all in yaw.
    v[3] = 0;
    v[5] = r(2, 0) < 0 ? -std::atan2(r(0, 1), r(1, 1)) : std::atan2(-r(0, 1), r(1, 1));
  }
  return v;
}

TaskSpaceRegion::TaskSpaceRegion(const Pose& T0_w, const Pose& Tw_e, const TsrBounds& Bw,
                                 TsrCoordinates coordinates)
    : T0_w_(T0_w), Tw_e_(Tw_e), Bw_(Bw), coordinates_(coordinates) {
  checkPose(T0_w, "TaskSpaceRegion: T0_w");
  checkPose(Tw_e, "TaskSpaceRegion: Tw_e");
  for (int row = 0; row < 6; ++row) {
    const std::string where = "TaskSpaceRegion: Bw row " + std::to_string(row) + " (" + coordinateName(row) + ")";
    const double lo = Bw(row, 0), hi = Bw(row, 1);
    require(std::isfinite(lo) && std::isfinite(hi),
            where + ": expected finite bounds, got [" + num(lo) + ", " + num(hi) + "]");
    require(lo <= hi, where + ": expected lower <= upper, got lower " + num(lo) + " > upper " + num(hi));
    if (isAngleRow(coordinates, row)) {
      require(hi - lo <= kTwoPi + kFullCircleSlack,
              where + ": expected a range of at most 2 pi rad, got " + num(hi - lo) + " rad");
    }
  }
  if (coordinates == TsrCoordinates::Cylindrical) {
    require(Bw(0, 0) >= 0, "TaskSpaceRegion: Bw row 0 (radius): expected a lower bound >= 0 m, got " + num(Bw(0, 0)));
  }
}

const char* TaskSpaceRegion::coordinateName(int row) const {
  static const char* cartesian[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  static const char* cylindrical[] = {"radius", "azimuth", "z", "roll", "pitch", "yaw"};
  require(row >= 0 && row < 6, "TaskSpaceRegion: expected a row in [0, 5], got " + std::to_string(row));
  return coordinates_ == TsrCoordinates::Cylindrical ? cylindrical[row] : cartesian[row];
}

Eigen::Vector3d TaskSpaceRegion::sampleTranslation(std::mt19937_64& rng) const {
  if (coordinates_ == TsrCoordinates::Cartesian) {
    return {uniform(rng, Bw_(0, 0), Bw_(0, 1)), uniform(rng, Bw_(1, 0), Bw_(1, 1)), uniform(rng, Bw_(2, 0), Bw_(2, 1))};
  }
  // Uniform in area over the annular sector: the radius has density proportional to r.
  const double r = std::sqrt(uniform(rng, Bw_(0, 0) * Bw_(0, 0), Bw_(0, 1) * Bw_(0, 1)));
  const double phi = uniform(rng, Bw_(1, 0), Bw_(1, 1));
  return {r * std::cos(phi), r * std::sin(phi), uniform(rng, Bw_(2, 0), Bw_(2, 1))};
}

Pose TaskSpaceRegion::sample(std::mt19937_64& rng) const {
  Vector6d d;
  d.head<3>() = sampleTranslation(rng);
  for (int row = 3; row < 6; ++row) d[row] = uniform(rng, Bw_(row, 0), Bw_(row, 1));
  return T0_w_ * poseFromXyzRpy(d) * Tw_e_;
}

Pose TaskSpaceRegion::centre() const {
  Vector6d d = Bw_.rowwise().mean();
  if (coordinates_ == TsrCoordinates::Cylindrical) {
    const double radius = d[0], azimuth = d[1];
    d[0] = radius * std::cos(azimuth);
    d[1] = radius * std::sin(azimuth);
  }
  return T0_w_ * poseFromXyzRpy(d) * Tw_e_;
}

std::vector<Pose> TaskSpaceRegion::sample(int count, std::mt19937_64& rng) const {
  require(count >= 0, "TaskSpaceRegion::sample: expected count >= 0, got " + std::to_string(count));
  std::vector<Pose> poses;
  poses.reserve(count);
  for (int i = 0; i < count; ++i) poses.push_back(sample(rng));
  return poses;
}

Eigen::Vector3d TaskSpaceRegion::translationExcess(const Eigen::Vector3d& p) const {
  Eigen::Vector3d excess;
  excess[2] = p[2] - std::clamp(p[2], Bw_(2, 0), Bw_(2, 1));
  if (coordinates_ == TsrCoordinates::Cartesian) {
    for (int i = 0; i < 2; ++i) excess[i] = p[i] - std::clamp(p[i], Bw_(i, 0), Bw_(i, 1));
    return excess;
  }
  const Eigen::Vector2d xy = p.head<2>();
  const double r_lo = Bw_(0, 0), r_hi = Bw_(0, 1), phi_lo = Bw_(1, 0), phi_hi = Bw_(1, 1);
  const double r = xy.norm();
  Eigen::Vector2d nearest;
  if (r == 0) {
    nearest = r_lo * Eigen::Vector2d(std::cos(phi_lo), std::sin(phi_lo));
  } else if (angleExcess(std::atan2(xy[1], xy[0]), phi_lo, phi_hi) == 0) {
    nearest = xy * (std::clamp(r, r_lo, r_hi) / r);
  } else {
    // Outside the angular range the nearest point lies on one of the two radial edges.
    double best = std::numeric_limits<double>::infinity();
    for (double phi : {phi_lo, phi_hi}) {
      const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
      const Eigen::Vector2d q = std::clamp(xy.dot(u), r_lo, r_hi) * u;
      if ((xy - q).squaredNorm() < best) best = (xy - q).squaredNorm(), nearest = q;
    }
  }
  excess.head<2>() = xy - nearest;
  return excess;
}

Eigen::Vector3d TaskSpaceRegion::rotationExcess(const Eigen::Matrix3d& rotation) const {
  auto excessOf = [this](double roll, double pitch, double yaw) {
    return Eigen::Vector3d(angleExcess(roll, Bw_(3, 0), Bw_(3, 1)), angleExcess(pitch, Bw_(4, 0), Bw_(4, 1)),
                           angleExcess(yaw, Bw_(5, 0), Bw_(5, 1)));
  };
  Pose pose = Pose::Identity();
  pose.linear() = rotation;
  const Vector6d rpy = xyzRpyFromPose(pose);
  if (std::hypot(rotation(0, 0), rotation(1, 0)) > kGimbalLock) {
    // (r, p, y) and (r + pi, pi - p, y + pi) are the same rotation; keep the nearer.
    const Eigen::Vector3d a = excessOf(rpy[3], rpy[4], rpy[5]);
    const Eigen::Vector3d b = excessOf(rpy[3] + kPi, kPi - rpy[4], rpy[5] + kPi);
    return a.squaredNorm() <= b.squaredNorm() ? a : b;
  }
  // Gimbal lock: every (roll, yaw) with roll - sigma * yaw = c gives this rotation (sigma = +1 at
  // pitch +pi/2, -1 at -pi/2); xyzRpyFromPose put c into yaw with roll 0.
  const double sigma = rpy[4] > 0 ? 1.0 : -1.0;
  const double c = -sigma * rpy[5];
  const GimbalFamily family{c, sigma, Bw_(3, 0), Bw_(3, 1), Bw_(5, 0), Bw_(5, 1)};
  const double t = minimiseFamily(family);
  return excessOf(c + sigma * t, rpy[4], t);
}

double TaskSpaceRegion::distance(const Pose& pose, Vector6d* excess) const {
  const Pose in_w = T0_w_.inverse(Eigen::Isometry) * pose * Tw_e_.inverse(Eigen::Isometry);
  Vector6d e;
  e.head<3>() = translationExcess(in_w.translation());
  e.tail<3>() = rotationExcess(in_w.linear());
  if (excess) *excess = e;
  return e.norm();
}

TaskSpaceRegion TaskSpaceRegion::relaxed(const Vector6d& step) const {
  for (int row = 0; row < 6; ++row) {
    require(std::isfinite(step[row]) && step[row] >= 0,
            std::string("TaskSpaceRegion::relaxed: expected finite steps >= 0, got ") + num(step[row]) + " for " +
                coordinateName(row));
  }
  TsrBounds b = Bw_;
  b.col(0) -= step;
  b.col(1) += step;
  for (int row = 0; row < 6; ++row) {
    if (isAngleRow(coordinates_, row) && b(row, 1) - b(row, 0) > kTwoPi) {
      const double centre = (b(row, 0) + b(row, 1)) / 2;
      b(row, 0) = centre - kPi;
      b(row, 1) = centre + kPi;
    }
  }
  if (coordinates_ == TsrCoordinates::Cylindrical) b(0, 0) = std::max(0.0, b(0, 0));
  return TaskSpaceRegion(T0_w_, Tw_e_, b, coordinates_);
}

}  // namespace cmaplan
