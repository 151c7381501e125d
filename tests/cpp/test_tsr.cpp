#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "cmaplan/planning/task_space_region.hpp"

namespace cmaplan {
namespace {

constexpr double kPi = 3.141592653589793;

Vector6d v6(double a, double b, double c, double d, double e, double f) {
  Vector6d v;
  v << a, b, c, d, e, f;
  return v;
}

Pose somePose(double x, double y, double z, double roll, double pitch, double yaw) {
  return poseFromXyzRpy(v6(x, y, z, roll, pitch, yaw));
}

TsrBounds bounds(std::initializer_list<std::pair<double, double>> rows) {
  TsrBounds b;
  int i = 0;
  for (const auto& [lo, hi] : rows) b.row(i++) << lo, hi;
  return b;
}

// A region with every bound active, placed off the origin with a tool offset.
TaskSpaceRegion boxRegion() {
  return TaskSpaceRegion(somePose(0.5, -0.2, 0.8, 0.1, -0.2, 0.7), somePose(0, 0, 0.05, 0, 0, 0.3),
                         bounds({{-0.1, 0.2}, {-0.05, 0.05}, {0.0, 0.3}, {-0.2, 0.1}, {-0.3, 0.4}, {0.5, 1.5}}));
}

/// The pose whose displacement in w is `d` (what sample() builds from a drawn d).
Pose poseAt(const TaskSpaceRegion& tsr, const Vector6d& d) { return tsr.T0_w() * poseFromXyzRpy(d) * tsr.Tw_e(); }

Vector6d centre(const TaskSpaceRegion& tsr) { return (tsr.Bw().col(0) + tsr.Bw().col(1)) / 2; }

std::string thrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(Rpy, RoundTripsAwayFromGimbalLock) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> angle(-3.1, 3.1), pitch(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const Vector6d v = v6(0.1, 0.2, 0.3, angle(rng), pitch(rng), angle(rng));
    EXPECT_LT((xyzRpyFromPose(poseFromXyzRpy(v)) - v).norm(), 1e-9);
  }
}

TEST(Rpy, ConventionIsRzRyRx) {
  const Pose p = somePose(0, 0, 0, 0.3, -0.4, 1.2);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_LT((p.linear() - expected).norm(), 1e-12);
}

TEST(Rpy, GimbalLockKeepsTheRotation) {
  for (double pitch : {kPi / 2, -kPi / 2}) {
    const Pose p = somePose(0, 0, 0, 0.7, pitch, -0.4);
    EXPECT_LT((poseFromXyzRpy(xyzRpyFromPose(p)).linear() - p.linear()).norm(), 1e-9);
  }
}

TEST(Tsr, SamplesStayWithinBounds) {
  const TaskSpaceRegion tsr = boxRegion();
  std::mt19937_64 rng(7);
  for (const Pose& s : tsr.sample(2000, rng)) {
    EXPECT_LT(tsr.distance(s), 1e-9);
    const Vector6d d = xyzRpyFromPose(tsr.T0_w().inverse() * s * tsr.Tw_e().inverse());
    for (int row = 0; row < 6; ++row) {
      EXPECT_GE(d[row], tsr.Bw()(row, 0) - 1e-9) << tsr.coordinateName(row);
      EXPECT_LE(d[row], tsr.Bw()(row, 1) + 1e-9) << tsr.coordinateName(row);
    }
  }
}

TEST(Tsr, SamplesCoverTheBounds) {
  // A sampler that squeezes into part of the box would still pass the test above.
  const TaskSpaceRegion tsr = boxRegion();
  std::mt19937_64 rng(8);
  Vector6d lo = Vector6d::Constant(1e9), hi = Vector6d::Constant(-1e9);
  for (const Pose& s : tsr.sample(4000, rng)) {
    const Vector6d d = xyzRpyFromPose(tsr.T0_w().inverse() * s * tsr.Tw_e().inverse());
    lo = lo.cwiseMin(d);
    hi = hi.cwiseMax(d);
  }
  const Vector6d width = tsr.Bw().col(1) - tsr.Bw().col(0);
  EXPECT_LT(((lo - tsr.Bw().col(0)).array() / width.array()).maxCoeff(), 0.01);
  EXPECT_LT(((tsr.Bw().col(1) - hi).array() / width.array()).maxCoeff(), 0.01);
}

TEST(Tsr, SamplesWithPitchBeyondHalfPiAreInside) {
  // The pose's RPY comes back on the other branch (r + pi, pi - p, y + pi); both must be tried.
  const TaskSpaceRegion tsr(Pose::Identity(), Pose::Identity(),
                            bounds({{0, 0}, {0, 0}, {0, 0}, {-0.1, 0.1}, {2.0, 2.4}, {-0.2, 0.2}}));
  std::mt19937_64 rng(3);
  for (const Pose& s : tsr.sample(500, rng)) EXPECT_LT(tsr.distance(s), 1e-9);
}

TEST(Tsr, DistanceIsZeroInsideAndPositiveOutside) {
  const TaskSpaceRegion tsr = boxRegion();
  EXPECT_LT(tsr.distance(poseAt(tsr, centre(tsr))), 1e-12);
  EXPECT_TRUE(tsr.contains(poseAt(tsr, centre(tsr))));
  Vector6d d = centre(tsr);
  d[2] = tsr.Bw()(2, 1) + 0.01;
  EXPECT_GT(tsr.distance(poseAt(tsr, d)), 0.009);
  EXPECT_FALSE(tsr.contains(poseAt(tsr, d)));
}

TEST(Tsr, ShiftBeyondABoundByDGivesDistanceD) {
  const TaskSpaceRegion tsr = boxRegion();
  for (int row = 0; row < 6; ++row) {
    for (int side = 0; side < 2; ++side) {
      for (double shift : {0.01, 0.05, 0.2}) {
        Vector6d d = centre(tsr);
        d[row] = side ? tsr.Bw()(row, 1) + shift : tsr.Bw()(row, 0) - shift;
        Vector6d excess;
        EXPECT_NEAR(tsr.distance(poseAt(tsr, d), &excess), shift, 1e-9) << tsr.coordinateName(row);
        EXPECT_NEAR(excess[row], side ? shift : -shift, 1e-9) << tsr.coordinateName(row);
        EXPECT_NEAR(excess.norm(), shift, 1e-9);
      }
    }
  }
}

TEST(Tsr, ExcessCombinesCoordinatesAsANorm) {
  const TaskSpaceRegion tsr = boxRegion();
  Vector6d d = centre(tsr);
  d[0] = tsr.Bw()(0, 1) + 0.03;
  d[5] = tsr.Bw()(5, 0) - 0.04;
  EXPECT_NEAR(tsr.distance(poseAt(tsr, d)), 0.05, 1e-9);
}

TEST(Tsr, YawWrapsAround) {
  const TaskSpaceRegion free_yaw(Pose::Identity(), Pose::Identity(),
                                 bounds({{0, 0}, {0, 0}, {0, 0}, {0, 0}, {0, 0}, {-kPi, kPi}}));
  EXPECT_TRUE(free_yaw.contains(somePose(0, 0, 0, 0, 0, kPi + 0.1)));
  EXPECT_TRUE(free_yaw.contains(somePose(0, 0, 0, 0, 0, -kPi - 2.0)));

  // A range that crosses +-pi: yaw = -3.0 is 3.283 modulo 2 pi, inside [3.0, 3.4].
  const TaskSpaceRegion across(Pose::Identity(), Pose::Identity(),
                               bounds({{0, 0}, {0, 0}, {0, 0}, {0, 0}, {0, 0}, {3.0, 3.4}}));
  EXPECT_TRUE(across.contains(somePose(0, 0, 0, 0, 0, -3.0)));
  EXPECT_NEAR(across.distance(somePose(0, 0, 0, 0, 0, 3.5)), 0.1, 1e-9);
  // 0.2 is 2.8 away from 3.0 going down but 2 pi - 3.4 + 0.2 = 3.083 from 3.4 going up.
  EXPECT_NEAR(across.distance(somePose(0, 0, 0, 0, 0, 0.2)), 2.8, 1e-9);
  EXPECT_NEAR(across.distance(somePose(0, 0, 0, 0, 0, -0.2)), 2 * kPi - 3.4 - 0.2, 1e-9);
}

TEST(Tsr, GimbalLockTakesTheNearestRollYawPair) {
  // At pitch = pi/2 only roll - yaw = 0.2 is defined: (0.5, 0.3), (0.2, 0) and (0.85, 0.65) are the
  // same rotation.
  const Pose p = somePose(0, 0, 0, 0.5, kPi / 2, 0.3);
  const TaskSpaceRegion inside(Pose::Identity(), Pose::Identity(),
                               bounds({{0, 0}, {0, 0}, {0, 0}, {0.8, 0.9}, {1.5, 1.6}, {0.6, 0.7}}));
  EXPECT_LT(inside.distance(p), 1e-9);
  // Roll in [0.8, 0.9] needs t in [0.6, 0.7], yaw in [-0.1, 0] needs t in [-0.1, 0]: the best
  // compromise is t = 0.3 with excesses -0.3 (roll) and 0.3 (yaw).
  const TaskSpaceRegion apart(Pose::Identity(), Pose::Identity(),
                              bounds({{0, 0}, {0, 0}, {0, 0}, {0.8, 0.9}, {1.5, 1.6}, {-0.1, 0.0}}));
  Vector6d excess;
  EXPECT_NEAR(apart.distance(p, &excess), std::sqrt(0.18), 1e-9);
  EXPECT_NEAR(excess[3], -0.3, 1e-9);
  EXPECT_NEAR(excess[5], 0.3, 1e-9);
}

/// Reference distance from an angle to an arc: try the angle's nearby turns, clamp each into the arc.
double arcExcessReference(double theta, double lo, double hi) {
  double best = 1e9;
  for (int k = -4; k <= 4; ++k) {
    const double t = theta + 2 * kPi * k;
    best = std::min(best, std::abs(t - std::clamp(t, lo, hi)));
  }
  return best;
}

TEST(Tsr, GimbalLockMatchesABruteForceScan) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3, 3), w(0.05, 1.5);
  for (int trial = 0; trial < 50; ++trial) {
    const double roll_lo = u(rng), yaw_lo = u(rng), rw = w(rng), yw = w(rng);
    const double sign = trial % 2 ? 1 : -1;
    const TaskSpaceRegion tsr(Pose::Identity(), Pose::Identity(),
                              bounds({{0, 0}, {0, 0}, {0, 0}, {roll_lo, roll_lo + rw}, {-2, 2}, {yaw_lo, yaw_lo + yw}}));
    const double r = u(rng), y = u(rng);
    const Pose p = somePose(0, 0, 0, r, sign * kPi / 2, y);
    double best = 1e9;
    for (int k = 0; k < 20000; ++k) {
      const double t = 2 * kPi * k / 20000;
      // Every t gives the same rotation: roll - sign * yaw stays fixed.
      ASSERT_LT((somePose(0, 0, 0, r + sign * t, sign * kPi / 2, y + t).linear() - p.linear()).norm(), 1e-9);
      best = std::min(best, std::hypot(arcExcessReference(r + sign * t, roll_lo, roll_lo + rw),
                                       arcExcessReference(y + t, yaw_lo, yaw_lo + yw)));
    }
    EXPECT_NEAR(tsr.distance(p), best, 1e-3) << "trial " << trial;
  }
}

TEST(Tsr, RelaxedBoundsContainMore) {
  const TaskSpaceRegion tsr = boxRegion();
  const TaskSpaceRegion wider = tsr.relaxed(Vector6d::Constant(0.05));
  EXPECT_LT((wider.Bw().col(0) - (tsr.Bw().col(0).array() - 0.05).matrix()).norm(), 1e-12);
  std::mt19937_64 rng(5);
  for (const Pose& s : tsr.sample(200, rng)) EXPECT_TRUE(wider.contains(s));
  int newly_inside = 0;
  for (int row = 0; row < 6; ++row) {
    Vector6d d = centre(tsr);
    d[row] = tsr.Bw()(row, 1) + 0.04;
    EXPECT_FALSE(tsr.contains(poseAt(tsr, d)));
    newly_inside += wider.contains(poseAt(tsr, d));
  }
  EXPECT_EQ(newly_inside, 6);
}

TEST(Tsr, RelaxingStopsAngularRangesAtAFullCircle) {
  const TaskSpaceRegion tsr = boxRegion().relaxed(Vector6d::Constant(10.0));
  for (int row = 3; row < 6; ++row) EXPECT_NEAR(tsr.Bw()(row, 1) - tsr.Bw()(row, 0), 2 * kPi, 1e-12);
  EXPECT_NEAR(tsr.Bw()(0, 1) - tsr.Bw()(0, 0), 20.3, 1e-12);
}

TEST(Tsr, SameSeedSameSamples) {
  const TaskSpaceRegion tsr = boxRegion();
  std::mt19937_64 a(42), b(42), c(43);
  const auto sa = tsr.sample(20, a), sb = tsr.sample(20, b), sc = tsr.sample(20, c);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(sa[i].matrix(), sb[i].matrix());
    EXPECT_GT((sa[i].matrix() - sc[i].matrix()).norm(), 0);
  }
}

TEST(Tsr, BadInputIsRejectedWithClearMessages) {
  const Pose I = Pose::Identity();
  TsrBounds b = TsrBounds::Zero();
  b.row(3) << 0.5, 0.2;
  EXPECT_EQ(thrownMessage([&] { TaskSpaceRegion(I, I, b); }),
            "TaskSpaceRegion: Bw row 3 (roll): expected lower <= upper, got lower 0.5 > upper 0.2");
  b = TsrBounds::Zero();
  b.row(5) << -4, 4;
  EXPECT_EQ(thrownMessage([&] { TaskSpaceRegion(I, I, b); }),
            "TaskSpaceRegion: Bw row 5 (yaw): expected a range of at most 2 pi rad, got 8 rad");
  b = TsrBounds::Zero();
  b(0, 1) = std::nan("");
  EXPECT_NE(thrownMessage([&] { TaskSpaceRegion(I, I, b); }).find("Bw row 0 (x): expected finite bounds"),
            std::string::npos);
  b = TsrBounds::Zero();
  b.row(0) << -0.1, 0.2;
  EXPECT_EQ(thrownMessage([&] { TaskSpaceRegion(I, I, b, TsrCoordinates::Cylindrical); }),
            "TaskSpaceRegion: Bw row 0 (radius): expected a lower bound >= 0 m, got -0.1");
  Pose skewed = I;
  skewed.linear()(0, 1) = 0.3;
  EXPECT_NE(thrownMessage([&] { TaskSpaceRegion(skewed, I, TsrBounds::Zero()); }).find("T0_w: expected a rotation"),
            std::string::npos);
  EXPECT_NE(thrownMessage([&] { boxRegion().relaxed(Vector6d::Constant(-0.1)); }).find("expected finite steps >= 0"),
            std::string::npos);
  std::mt19937_64 rng(1);
  EXPECT_THROW(boxRegion().sample(-1, rng), std::invalid_argument);
}

TaskSpaceRegion annularSector() {
  return TaskSpaceRegion(somePose(0.3, 0.1, 0, 0, 0, 0.4), Pose::Identity(),
                         bounds({{0.2, 0.5}, {-0.5, 1.0}, {0.1, 0.2}, {0, 0}, {0, 0}, {-kPi, kPi}}),
                         TsrCoordinates::Cylindrical);
}

TEST(CylindricalTsr, SamplesLieInTheAnnularSectorUniformlyInArea) {
  const TaskSpaceRegion tsr = annularSector();
  std::mt19937_64 rng(2);
  int inner_half = 0;
  const int n = 4000;
  for (const Pose& s : tsr.sample(n, rng)) {
    EXPECT_LT(tsr.distance(s), 1e-9);
    const Eigen::Vector3d p = (tsr.T0_w().inverse() * s).translation();
    const double r = p.head<2>().norm(), phi = std::atan2(p[1], p[0]);
    EXPECT_GE(r, 0.2 - 1e-12);
    EXPECT_LE(r, 0.5 + 1e-12);
    EXPECT_GE(phi, -0.5 - 1e-12);
    EXPECT_LE(phi, 1.0 + 1e-12);
    inner_half += r < 0.35;
  }
  // Area fraction of r in [0.2, 0.35] is (0.35^2 - 0.2^2) / (0.5^2 - 0.2^2) = 0.3929.
  EXPECT_NEAR(static_cast<double>(inner_half) / n, 0.3929, 0.03);
}

TEST(CylindricalTsr, RadialShiftByDGivesDistanceD) {
  const TaskSpaceRegion tsr = annularSector();
  for (double shift : {0.01, 0.1}) {
    for (double r : {0.5 + shift, 0.2 - shift}) {
      const Pose p = tsr.T0_w() * somePose(r * std::cos(0.3), r * std::sin(0.3), 0.15, 0, 0, 0);
      EXPECT_NEAR(tsr.distance(p), shift, 1e-9);
    }
  }
  // On the axis with an inner radius: the inner radius away, whatever the azimuth.
  EXPECT_NEAR(tsr.distance(tsr.T0_w() * somePose(0, 0, 0.15, 0, 0, 0)), 0.2, 1e-9);
}

TEST(CylindricalTsr, DistanceOutsideTheSectorMatchesABruteForceSearch) {
  const TaskSpaceRegion tsr = annularSector();
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Vector2d xy(u(rng), u(rng));
    double best = 1e9;
    for (int i = 0; i <= 300; ++i) {
      for (int j = 0; j <= 300; ++j) {
        const double r = 0.2 + 0.3 * i / 300, phi = -0.5 + 1.5 * j / 300;
        best = std::min(best, (xy - r * Eigen::Vector2d(std::cos(phi), std::sin(phi))).norm());
      }
    }
    const Pose p = tsr.T0_w() * somePose(xy[0], xy[1], 0.15, 0, 0, 1.0);
    EXPECT_NEAR(tsr.distance(p), best, 2e-3) << xy.transpose();
  }
}

TEST(Cylindrical, SamplesHoldTheToolUprightAroundTheAxis) {
  const Pose bowl = somePose(0.6, 0.3, 0.0, 0, 0, 0.5);
  const double inner = 0.15, outer = 0.40, low = 0.15, high = 0.40, tilt = 0.10;
  TsrBounds b;
  b << inner, outer, -M_PI, M_PI, low, high, -tilt, tilt, -tilt, tilt, -M_PI, M_PI;
  const TaskSpaceRegion tsr(bowl, Pose::Identity(), b, TsrCoordinates::Cylindrical);
  std::mt19937_64 rng(4);
  for (const Pose& cup : tsr.sample(1000, rng)) {
    const Eigen::Vector3d p = cup.translation() - bowl.translation();
    EXPECT_GE(p.head<2>().norm(), inner - 1e-9);
    EXPECT_LE(p.head<2>().norm(), outer + 1e-9);
    EXPECT_GE(p.z(), low - 1e-9);
    EXPECT_LE(p.z(), high + 1e-9);
    // |roll|, |pitch| <= tol bounds the axis tilt by about sqrt(2) tol.
    EXPECT_GT(cup.linear().col(2).z(), std::cos(std::sqrt(2.0) * tilt + 1e-6));
  }
  // Yaw is free: a yawed upright cup over the band is inside, a tilted one is not.
  EXPECT_TRUE(tsr.contains(bowl * somePose(0.3, 0, 0.2, 0, 0, 2.5)));
  EXPECT_NEAR(tsr.distance(bowl * somePose(0.3, 0, 0.2, 0.3, 0, 2.5)), 0.3 - tilt, 1e-9);
  EXPECT_NEAR(tsr.distance(bowl * somePose(0.05, 0, 0.2, 0, 0, 0)), inner - 0.05, 1e-9);
  // The centre: the middle radius at the middle azimuth, the middle height, level.
  EXPECT_TRUE(tsr.centre().isApprox(bowl * somePose(0.275, 0, 0.275, 0, 0, 0), 1e-12));
}

TEST(Cartesian, TheCentreIsTheMiddleOfEveryBound) {
  const Pose frame = somePose(0.6, 0.3, 0.1, 0, 0, 0.5);
  const Pose offset = somePose(0, 0, 0.1, 0, 0, 0);
  TsrBounds b;
  b << -0.1, 0.3, 0.0, 0.2, 0.3, 0.3, 0.2, 0.4, -0.1, 0.1, -M_PI, M_PI;
  const TaskSpaceRegion tsr(frame, offset, b);
  EXPECT_TRUE(tsr.centre().isApprox(frame * somePose(0.1, 0.1, 0.3, 0.3, 0, 0) * offset, 1e-12));
  EXPECT_TRUE(tsr.contains(tsr.centre()));
}

}  // namespace
}  // namespace cmaplan
