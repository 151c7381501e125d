#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cmaplan/dmp/cartesian_dmp.hpp"
#include "cmaplan/dmp/obstacle_potential.hpp"

namespace cmaplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

double minimumJerk(double u) { return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u); }

Pose makePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Pose pose = Pose::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = p;
  return pose;
}

struct Demo {
  std::vector<double> t;
  std::vector<Pose> poses;
};

// A smooth pouring-like demonstration: minimum-jerk transfer with a lift, the cup tilting by 100
// degrees about x along a slerp with the same timing.
Demo pouringDemo(int n = 201, double duration = 2.0, double lift = 0.12) {
  Demo d;
  const Eigen::Vector3d p0(0.4, -0.2, 0.25), p1(0.6, 0.2, 0.35);
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(100.0 * kPi / 180.0, Eigen::Vector3d::UnitX()));
  for (int j = 0; j < n; ++j) {
    const double u = static_cast<double>(j) / (n - 1), sigma = minimumJerk(u);
    const Eigen::Vector3d p = p0 + sigma * (p1 - p0) + Eigen::Vector3d(0, 0, lift * std::sin(kPi * sigma));
    d.t.push_back(u * duration);
    d.poses.push_back(makePose(p, q0.slerp(sigma, q1)));
  }
  return d;
}

CartesianDmp trained(const Demo& d, DmpSettings settings = {}) {
  CartesianDmp dmp(settings);
  dmp.imitate(d.t, d.poses);
  return dmp;
}

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// Largest position and orientation error between a rollout and reference poses at the same times.
std::pair<double, double> maxError(const DmpRollout& r, const std::vector<Pose>& reference) {
  EXPECT_EQ(r.size(), reference.size());
  double position = 0, orientation = 0;
  for (size_t i = 0; i < std::min(r.size(), reference.size()); ++i) {
    position = std::max(position, (r.poses[i].translation() - reference[i].translation()).norm());
    orientation = std::max(orientation, angleBetween(r.poses[i].linear(), reference[i].linear()));
  }
  return {position, orientation};
}

std::vector<Pose> transformed(const std::vector<Pose>& poses, const Pose& world_motion) {
  std::vector<Pose> out;
  for (const Pose& p : poses) out.push_back(world_motion * p);
  return out;
}

Pose aboutZ(double angle, const Eigen::Vector3d& pivot) {
  Pose t = Pose::Identity();
  t.translate(pivot);
  t.rotate(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
  t.translate(-pivot);
  return t;
}

TEST(CartesianDmp, TemplateRolloutReproducesTheDemonstration) {
  const Demo demo = pouringDemo();
  const CartesianDmp dmp = trained(demo);
  const DmpRollout r = dmp.templateRollout();
  ASSERT_EQ(r.size(), demo.poses.size());  // dt 0.01 s on a 2 s demonstration sampled at 0.01 s
  EXPECT_NEAR(r.times.back(), 2.0, 1e-12);
  const auto [position, orientation] = maxError(r, demo.poses);
  EXPECT_LT(position, 0.01);
  EXPECT_LT(orientation, 0.02);
  EXPECT_LT((r.poses.back().translation() - demo.poses.back().translation()).norm(), 1e-3);
  EXPECT_LT(angleBetween(r.poses.back().linear(), demo.poses.back().linear()), 1e-2);
}

TEST(CartesianDmp, QuaternionsStayUnitAndSignContinuous) {
  const Demo demo = pouringDemo();
  CartesianDmp dmp = trained(demo);
  dmp.configure(aboutZ(2.0, Eigen::Vector3d::Zero()) * demo.poses.front(), demo.poses.back());
  const DmpRollout r = dmp.rollout();
  for (size_t i = 0; i < r.size(); ++i) {
    EXPECT_LT(std::abs(r.orientations[i].norm() - 1.0), 1e-9);
    if (i > 0) EXPECT_GT(r.orientations[i].coeffs().dot(r.orientations[i - 1].coeffs()), 0.0);
    EXPECT_LT((r.orientations[i].toRotationMatrix() - r.poses[i].linear()).norm(), 1e-12);
  }
}

TEST(CartesianDmp, ZRotationReproducesARigidlyRotatedTask) {
  const Demo demo = pouringDemo();
  DmpSettings settings;
  settings.generalisation = Generalisation::ZRotationDilatation;
  CartesianDmp dmp = trained(demo, settings);
  const Pose motion = aboutZ(kPi / 2, Eigen::Vector3d(0.3, 0.1, 0));
  const std::vector<Pose> expected = transformed(demo.poses, motion);
  dmp.configure(expected.front(), expected.back());
  const DmpRollout r = dmp.rollout();
  const auto [position, orientation] = maxError(r, expected);
  EXPECT_LT(position, 0.01);
  EXPECT_LT(orientation, 0.02);
  EXPECT_LT((r.poses.back().translation() - expected.back().translation()).norm(), 1e-3);
}

TEST(CartesianDmp, RotationDilatationGeneralisesToARotatedGoal) {
  const Demo demo = pouringDemo();
  CartesianDmp dmp = trained(demo);
  const Pose motion = aboutZ(kPi / 2, demo.poses.front().translation());
  const std::vector<Pose> rotated = transformed(demo.poses, motion);
  dmp.configure(rotated.front(), rotated.back());
  const DmpRollout r = dmp.rollout();
  EXPECT_LT((r.poses.back().translation() - rotated.back().translation()).norm(), 1e-3);
  // R also turns the orientation forcing, but the minimal rotation is not the z turn that moved the
  // goal orientation: a residual of K s(tau) (R f/s - 2 log(g q0*)) ~ 1 degree remains at tau.
  EXPECT_LT(angleBetween(r.poses.back().linear(), rotated.back().linear()), 0.03);
  // The minimal rotation between the two start-goal vectors is not the z turn (the vectors rise), so
  // the path is a tilted copy of the demonstration: same length, close to the rigid rotation.
  const auto [position, orientation] = maxError(r, rotated);
  EXPECT_LT(position, 0.05);
  (void)orientation;
}

class CartesianDmpScaling : public ::testing::TestWithParam<double> {};

TEST_P(CartesianDmpScaling, DilatationScalesThePath) {
  const double scale = GetParam();
  const Demo demo = pouringDemo();
  CartesianDmp dmp = trained(demo);
  const Eigen::Vector3d x0 = demo.poses.front().translation();
  std::vector<Pose> expected = demo.poses;
  for (Pose& p : expected) p.translation() = x0 + scale * (p.translation() - x0);
  dmp.configure(expected.front(), expected.back());
  EXPECT_NEAR(dmp.forcingMap().determinant(), scale * scale * scale, 1e-9);
  const DmpRollout r = dmp.rollout();
  const auto [position, orientation] = maxError(r, expected);
  EXPECT_LT(position, 0.01 * scale);
  EXPECT_LT(orientation, 0.02);
  EXPECT_LT((r.poses.back().translation() - expected.back().translation()).norm(), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Scales, CartesianDmpScaling, ::testing::Values(0.5, 2.0));

TEST(CartesianDmp, GeneralisationNoneReplaysTheForcingTerm) {
  const Demo demo = pouringDemo();
  DmpSettings settings;
  settings.generalisation = Generalisation::None;
  // The start moves by 0.8 m, so g - x0 differs from the learned vector: the Hoffmann term leaves
  // K s (f/s - (g - x0)) ~ 2 cm at s(tau) = exp(-4), which the settling time lets decay.
  settings.settle_time = 2.0;
  CartesianDmp dmp = trained(demo, settings);
  dmp.configure(aboutZ(kPi, Eigen::Vector3d::Zero()) * demo.poses.front(), demo.poses.back());
  EXPECT_TRUE(dmp.forcingMap().isIdentity());
  const DmpRollout r = dmp.rollout();
  EXPECT_NEAR(r.times.back(), 4.0, 1e-9);
  EXPECT_LT((r.poses.back().translation() - demo.poses.back().translation()).norm(), 1e-3);
}

TEST(CartesianDmp, SameInputSameRollout) {
  const Demo demo = pouringDemo();
  const CartesianDmp a = trained(demo), b = trained(demo);
  ObstaclePotential potential;
  CollisionShape box;
  box.type = CollisionShape::Type::Box;
  box.size = Eigen::Vector3d(0.1, 0.1, 0.1);
  potential.add(box, makePose(Eigen::Vector3d(0.5, 0.0, 0.32), Eigen::Quaterniond::Identity()));
  const std::vector<Eigen::Vector3d> points{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.05)};
  const DmpRollout ra = a.rollout(&potential, points), rb = b.rollout(&potential, points),
                   rc = a.rollout(&potential, points);
  ASSERT_EQ(ra.size(), rb.size());
  for (size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra.poses[i].matrix(), rb.poses[i].matrix());
    EXPECT_EQ(ra.poses[i].matrix(), rc.poses[i].matrix());
  }
}

// A straight demonstration and a box on its path: every control point stays outside the box's
// superquadric and the tool still reaches the goal.
TEST(CartesianDmp, BoxOnThePathIsAvoidedByEveryControlPoint) {
  const Demo demo = pouringDemo(201, 2.0, 0.0);
  DmpSettings settings;
  settings.settle_time = 1.0;
  CartesianDmp dmp = trained(demo, settings);
  const Eigen::Vector3d middle = 0.5 * (demo.poses.front().translation() + demo.poses.back().translation());
  ObstaclePotential potential;
  CollisionShape box;
  box.type = CollisionShape::Type::Box;
  box.size = Eigen::Vector3d(0.06, 0.06, 0.06);
  potential.add(box, makePose(middle, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))));
  const Superquadric& sq = potential.superquadrics()[0];
  const std::vector<Eigen::Vector3d> points{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.04),
                                            Eigen::Vector3d(0.03, 0, 0.07)};
  // Without avoidance the tool passes through the box.
  const DmpRollout free = dmp.rollout();
  double free_min = 1e9;
  for (const Pose& p : free.poses) free_min = std::min(free_min, sq.value(p.translation()));
  EXPECT_LT(free_min, 0.0);

  const DmpRollout r = dmp.rollout(&potential, points);
  double min_c = 1e9;
  for (const Pose& p : r.poses) {
    for (const auto& offset : points) min_c = std::min(min_c, sq.value(p * offset));
  }
  EXPECT_GT(min_c, 0.0);
  EXPECT_LT((r.poses.back().translation() - demo.poses.back().translation()).norm(), 1e-3);
}

// The rollout against a plain re-implementation of the equations: basis functions evaluated at every
// sub-step, forces from the reference potentials (no cutoff; the cap and clamp are not reached).
TEST(CartesianDmp, RolloutMatchesAPlainReferenceIntegrator) {
  const Demo demo = pouringDemo();
  DmpSettings settings;
  settings.substeps = 2;
  settings.torque_gain = 0.5;
  CartesianDmp dmp = trained(demo, settings);
  const Pose motion = aboutZ(0.7, Eigen::Vector3d::Zero());
  const Pose start = motion * demo.poses.front(), goal = demo.poses.back();
  dmp.configure(start, goal);
  ObstaclePotential potential;  // no cutoff by default
  CollisionShape cylinder;
  cylinder.type = CollisionShape::Type::Cylinder;
  cylinder.size = Eigen::Vector3d(0.04, 0.3, 0);
  potential.add(cylinder, makePose(Eigen::Vector3d(0.52, 0.23, 0.3), Eigen::Quaterniond::Identity()));
  const std::vector<Eigen::Vector3d> points{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.03, 0, 0.06)};
  const DmpRollout r = dmp.rollout(&potential, points);
  // The obstacle does act on this rollout.
  EXPECT_GT((r.poses.back().translation() - dmp.rollout().poses.back().translation()).norm() +
                (r.poses[100].translation() - dmp.rollout().poses[100].translation()).norm(),
            1e-3);

  const double K = settings.stiffness, D = 2 * std::sqrt(K), tau = 2.0, h = 0.005, a = settings.alpha_s;
  const int n = settings.n_basis;
  Eigen::VectorXd c(n), w(n);
  for (int i = 0; i < n; ++i) c[i] = std::exp(-a * i / n);
  for (int i = 0; i + 1 < n; ++i) w[i] = 1.0 / std::pow(c[i + 1] - c[i], 2);
  w[n - 1] = w[n - 2];
  const Eigen::Matrix3d S = dmp.forcingMap();
  const Eigen::Matrix3d R = S / S.col(0).norm();
  Eigen::Vector3d x = start.translation(), v = Eigen::Vector3d::Zero(), eta = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q(start.linear()), qg(goal.linear()), q0 = q;
  const Eigen::Vector3d g = goal.translation(), x0 = x;
  double max_position = 0, max_turn = 0, min_c = 1e9;
  for (size_t step = 1; step < r.size(); ++step) {
    for (int sub = 0; sub < 2; ++sub) {
      const double t = ((step - 1) * 2 + sub) * h, s = std::exp(-a * t / tau);
      double total = 0;
      Eigen::Matrix<double, 6, 1> f = Eigen::Matrix<double, 6, 1>::Zero();
      for (int i = 0; i < n; ++i) {
        const double psi = std::exp(-w[i] * (s - c[i]) * (s - c[i]));
        total += psi;
        f += psi * dmp.weights().row(i).transpose();
      }
      f *= s / total;
      Eigen::Vector3d acc = K * (g - x) - D * v - K * (g - x0) * s + K * S * f.head<3>();
      Eigen::Vector3d turn = K * quaternionLog2(qg * q.conjugate()) - D * eta -
                             K * quaternionLog2(qg * q0.conjugate()) * s + K * R * f.tail<3>();
      for (const auto& offset : points) {
        const Eigen::Vector3d arm = q.toRotationMatrix() * offset;
        const Eigen::Vector3d pv = v / tau + (eta / tau).cross(arm);
        const Eigen::Vector3d phi = potential.staticForce(x + arm) + potential.dynamicForce(x + arm, pv);
        min_c = std::min(min_c, potential.minIsopotential(x + arm));
        acc += phi;
        turn += 0.5 * arm.cross(phi);
      }
      v += h / tau * acc;
      x += h / tau * v;
      eta += h / tau * turn;
      const Eigen::Vector3d rv = h / tau * eta;
      q = (Eigen::Quaterniond(Eigen::AngleAxisd(rv.norm(), rv.normalized())) * q).normalized();
    }
    max_position = std::max(max_position, (r.poses[step].translation() - x).norm());
    max_turn = std::max(max_turn, angleBetween(r.poses[step].linear(), q.toRotationMatrix()));
  }
  EXPECT_GT(min_c, 0.05);  // the clamp never acted, so the reference applies
  // The rollout's forces come from bodyForce()'s float32 kernel (relative error ~1e-6 against the
  // double reference), the obstacle moves the tool by > 1 mm: 1e-7 m is 1e-4 of its effect.
  EXPECT_LT(max_position, 1e-7);
  EXPECT_LT(max_turn, 1e-7);
}

TEST(CartesianDmp, ForcingMapHandlesDegenerateVectors) {
  Eigen::Matrix3d S, R;
  const Eigen::Vector3d u(0.3, 0.1, 0.05);
  ASSERT_TRUE(forcingMap(u, 2 * u, Generalisation::RotationDilatation, 1e-3, S, R));
  EXPECT_TRUE(R.isIdentity(1e-12));
  EXPECT_TRUE(S.isApprox(2 * Eigen::Matrix3d::Identity()));
  // Antiparallel horizontal vectors: a half turn about world z.
  ASSERT_TRUE(forcingMap(Eigen::Vector3d(0.4, 0, 0), Eigen::Vector3d(-0.2, 0, 0), Generalisation::RotationDilatation,
                         1e-3, S, R));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((S * Eigen::Vector3d(0.4, 0, 0)).isApprox(Eigen::Vector3d(-0.2, 0, 0)));
  // Antiparallel vertical vectors: a half turn about a horizontal axis.
  ASSERT_TRUE(forcingMap(Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(0, 0, -0.3), Generalisation::RotationDilatation,
                         1e-3, S, R));
  EXPECT_TRUE((S * Eigen::Vector3d(0, 0, 0.3)).isApprox(Eigen::Vector3d(0, 0, -0.3)));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  // A general pair: S maps learned onto target with a proper rotation.
  const Eigen::Vector3d target(-0.1, 0.5, -0.2);
  ASSERT_TRUE(forcingMap(u, target, Generalisation::RotationDilatation, 1e-3, S, R));
  EXPECT_TRUE((S * u).isApprox(target));
  EXPECT_TRUE((R * R.transpose()).isIdentity(1e-12));
  // About z only: "up" stays up, the horizontal parts are aligned.
  ASSERT_TRUE(forcingMap(u, target, Generalisation::ZRotationDilatation, 1e-3, S, R));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR((R * u).head<2>().normalized().dot(target.head<2>().normalized()), 1.0, 1e-12);
  EXPECT_TRUE((S * u).isApprox(target));  // horizontal extent and rise each scaled onto the new ones
  // A vertical learned vector has no horizontal direction: no turn, only the dilatation.
  ASSERT_TRUE(forcingMap(Eigen::Vector3d(0, 0, 0.2), target, Generalisation::ZRotationDilatation, 1e-3, S, R));
  EXPECT_TRUE(R.isIdentity());
  // A zero learned vector: identity; a zero target with a non-zero learned vector: no map.
  ASSERT_TRUE(forcingMap(Eigen::Vector3d::Zero(), target, Generalisation::RotationDilatation, 1e-3, S, R));
  EXPECT_TRUE(S.isIdentity());
  EXPECT_FALSE(forcingMap(u, Eigen::Vector3d(1e-4, 0, 0), Generalisation::RotationDilatation, 1e-3, S, R));
  EXPECT_TRUE(forcingMap(u, Eigen::Vector3d::Zero(), Generalisation::None, 1e-3, S, R));
}

TEST(CartesianDmp, QuaternionLogAndExpAreInverse) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d r = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized() * (3.0 * i / 200);
    const Eigen::Quaterniond q = quaternionExp2(r);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((quaternionLog2(q) - r).norm(), 1e-12);
    Eigen::Quaterniond minus = q;
    minus.coeffs() = -minus.coeffs();
    EXPECT_LT((quaternionLog2(minus) - r).norm(), 1e-12);
    EXPECT_LT((q.toRotationMatrix() - Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix()).norm(),
              r.norm() > 0 ? 1e-12 : 1e9);
  }
}

// The rollout's polynomial log against the arc tangent form, over every half angle from 0 to pi / 2
// (both signs of w), to a relative 2e-15.
TEST(CartesianDmp, UnitQuaternionLogMatchesTheArcTangentForm) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal;
  double worst = 0;
  for (int i = 0; i <= 20000; ++i) {
    const double angle = i < 100 ? 1e-10 * i : 3.14159265358979323846 * (i - 100) / 19900.0;
    const Eigen::Vector3d r = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized() * angle;
    Eigen::Quaterniond q = quaternionExp2(r);
    if (i % 2 == 1) q.coeffs() = -q.coeffs();
    const Eigen::Vector3d expected = quaternionLog2(q), fast = unitQuaternionLog2(q);
    const double error = (fast - expected).norm() / std::max(expected.norm(), 1e-300);
    EXPECT_LT(error, 2e-15) << "angle " << angle;
    worst = std::max(worst, error);
  }
  EXPECT_GT(worst, 0.0);  // not the same function
  EXPECT_EQ(unitQuaternionLog2(Eigen::Quaterniond::Identity()), Eigen::Vector3d::Zero());
}

TEST(CartesianDmp, ZeroMotionDemonstrationAllowsAnyGoal) {
  Demo demo = pouringDemo();
  for (Pose& p : demo.poses) p.translation() = Eigen::Vector3d(0.5, 0, 0.3);  // orientation only
  DmpSettings settings;
  settings.settle_time = 2.0;  // S = I cannot map the zero vector onto the new one: let it settle
  CartesianDmp dmp = trained(demo, settings);
  const Pose start = demo.poses.front();
  dmp.configure(start, start);  // learned g - x0 is zero: S = I, no direction needed
  Pose goal = demo.poses.back();
  goal.translation() += Eigen::Vector3d(0.1, 0.1, 0);
  dmp.configure(start, goal);
  EXPECT_TRUE(dmp.forcingMap().isIdentity());
  EXPECT_LT((dmp.rollout().poses.back().translation() - goal.translation()).norm(), 1e-3);
}

// ---- obstacle potentials --------------------------------------------------------------------

Pose randomPose(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return makePose(Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 0.2, q);
}

TEST(ObstaclePotential, RotatedBoxIsInsideItsSuperquadric) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  CollisionShape box;
  box.type = CollisionShape::Type::Box;
  box.size = Eigen::Vector3d(0.2, 0.1, 0.05);
  box.origin =
      makePose(Eigen::Vector3d(0.01, 0.02, 0.03), Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY())));
  ObstaclePotentialSettings settings;
  settings.margin = 0.01;
  for (int trial = 0; trial < 20; ++trial) {
    const Pose parent = randomPose(rng);
    const Pose frame = parent * box.origin;
    const Superquadric sq = Superquadric::fit(box, parent, settings);
    const Eigen::Vector3d half = box.size / 2;
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d local(unit(rng) * half.x(), unit(rng) * half.y(), unit(rng) * half.z());
      EXPECT_LT(sq.value(frame * local), 0.0);
    }
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1 ? 1 : -1) * half.x(), (corner & 2 ? 1 : -1) * half.y(),
                                  (corner & 4 ? 1 : -1) * half.z());
      EXPECT_LT(sq.value(frame * local), 0.0);
      // The same offset in world axes (not the box's) is usually not inside: the frame matters.
    }
    for (int i = 0; i < 50; ++i) {
      // Beyond the semi-axis along one of the box's own axes.
      Eigen::Vector3d local(unit(rng), unit(rng), unit(rng));
      const int axis = i % 3;
      local = local.cwiseProduct(sq.semiAxes()) * 0.3;
      local[axis] = (unit(rng) > 0 ? 1 : -1) * sq.semiAxes()[axis] * 1.05;
      EXPECT_GT(sq.value(frame * local), 0.0);
    }
    // Right on the semi-axis tip C = 0.
    EXPECT_NEAR(sq.value(frame * Eigen::Vector3d(sq.semiAxes().x(), 0, 0)), 0.0, 1e-12);
  }
  // A point inside the rotated box that an axis-aligned fit would miss.
  CollisionShape slab;
  slab.type = CollisionShape::Type::Box;
  slab.size = Eigen::Vector3d(0.4, 0.02, 0.02);
  const Pose turned =
      makePose(Eigen::Vector3d::Zero(), Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ())));
  settings.margin = 0;
  const Superquadric sq = Superquadric::fit(slab, turned, settings);
  EXPECT_LT(sq.value(Eigen::Vector3d(0.1, 0.1, 0)), 0.0);
  EXPECT_GT(sq.value(Eigen::Vector3d(0.1, -0.1, 0)), 0.0);
}

TEST(ObstaclePotential, CylinderAndSphereFits) {
  ObstaclePotentialSettings settings;
  settings.margin = 0.0;
  CollisionShape cylinder;
  cylinder.type = CollisionShape::Type::Cylinder;
  cylinder.size = Eigen::Vector3d(0.05, 0.2, 0);
  const Superquadric c = Superquadric::fit(cylinder, Pose::Identity(), settings);
  EXPECT_EQ(c.exponents(), Eigen::Vector3i(2, 2, 4));
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * kPi * i / 16;
    EXPECT_LT(c.value(Eigen::Vector3d(0.05 * std::cos(a), 0.05 * std::sin(a), 0.1)), 1e-12);  // rim
  }
  EXPECT_GT(c.value(Eigen::Vector3d(0.0, 0.0, 0.1 * 1.4)), 0.0);
  settings.enclose = false;
  const Superquadric tight = Superquadric::fit(cylinder, Pose::Identity(), settings);
  EXPECT_NEAR(tight.value(Eigen::Vector3d(0.05, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(tight.value(Eigen::Vector3d(0, 0, 0.1)), 0.0, 1e-12);
  CollisionShape sphere;
  sphere.type = CollisionShape::Type::Sphere;
  sphere.size = Eigen::Vector3d(0.1, 0, 0);
  const Superquadric s = Superquadric::fit(sphere, makePose(Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond::Identity()));
  EXPECT_NEAR(s.semiAxes().x(), 0.12, 1e-15);
  EXPECT_NEAR(s.value(Eigen::Vector3d(1, 2, 3.12)), 0.0, 1e-12);
}

// Central differences of U along each axis; returns -grad U.
template <typename Potential>
Eigen::Vector3d minusGradient(Potential potential, const Eigen::Vector3d& x, double h) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[i] = h;
    out[i] = -(potential(x + e) - potential(x - e)) / (2 * h);
  }
  return out;
}

class PotentialGradient : public ::testing::TestWithParam<double> {};

TEST_P(PotentialGradient, ForcesAreMinusTheGradientOfThePotentials) {
  ObstaclePotentialSettings settings;
  settings.dynamic_beta = GetParam();
  settings.dynamic_eta = GetParam() == 2.0 ? 0.5 : 0.8;
  ObstaclePotential potential(settings);  // no cutoff by default: force() is the exact sum
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  CollisionShape box;
  box.type = CollisionShape::Type::Box;
  box.size = Eigen::Vector3d(0.2, 0.1, 0.3);
  potential.add(box, randomPose(rng));
  CollisionShape cylinder;
  cylinder.type = CollisionShape::Type::Cylinder;
  cylinder.size = Eigen::Vector3d(0.05, 0.2, 0);
  potential.add(cylinder, randomPose(rng));
  int checked = 0, dynamic_checked = 0;
  for (int i = 0; i < 400 && checked < 60; ++i) {
    const Eigen::Vector3d x = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 0.25;
    if (potential.minIsopotential(x) < 0.2) continue;
    const Eigen::Vector3d v = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d fs = potential.staticForce(x);
    const Eigen::Vector3d fs_fd =
        minusGradient([&](const Eigen::Vector3d& p) { return potential.staticPotential(p); }, x, 1e-6);
    EXPECT_LT((fs - fs_fd).norm(), 1e-5 * (1.0 + fs.norm())) << "x = " << x.transpose();
    const Eigen::Vector3d fd = potential.dynamicForce(x, v);
    const Eigen::Vector3d fd_fd =
        minusGradient([&](const Eigen::Vector3d& p) { return potential.dynamicPotential(p, v); }, x, 1e-6);
    EXPECT_LT((fd - fd_fd).norm(), 1e-5 * (1.0 + fd.norm())) << "x = " << x.transpose() << " v = " << v.transpose();
    dynamic_checked += fd.norm() > 1e-3 ? 1 : 0;
    // The hot path gives the same sum (no clamp or cutoff here; the cap where it is not reached).
    const Eigen::Vector3d total = potential.force(x, v), scalar = potential.scalarForce(x, v);
    if ((fs + fd).norm() < settings.max_force) {
      EXPECT_LT((total - fs - fd).norm(), 1e-9 * (1.0 + total.norm()));
      EXPECT_LT((scalar - fs - fd).norm(), 1e-9 * (1.0 + total.norm()));
    }
    ++checked;
  }
  EXPECT_EQ(checked, 60);
  EXPECT_GT(dynamic_checked, 10);
}

INSTANTIATE_TEST_SUITE_P(Beta, PotentialGradient, ::testing::Values(1.0, 2.0, 2.5));

TEST(ObstaclePotential, DynamicTermActsOnlyTowardTheObstacle) {
  ObstaclePotential potential;
  CollisionShape sphere;
  sphere.type = CollisionShape::Type::Sphere;
  sphere.size = Eigen::Vector3d(0.1, 0, 0);
  potential.add(sphere);
  const Eigen::Vector3d x(0.15, 0, 0);
  EXPECT_GT(potential.dynamicPotential(x, Eigen::Vector3d(-1, 0, 0)), 0.0);
  EXPECT_EQ(potential.dynamicPotential(x, Eigen::Vector3d(1, 0, 0)), 0.0);
  EXPECT_EQ(potential.dynamicPotential(x, Eigen::Vector3d(0, 1, 0)), 0.0);
  EXPECT_EQ(potential.dynamicForce(x, Eigen::Vector3d(1, 0.2, 0)), Eigen::Vector3d::Zero());
  EXPECT_GT(potential.dynamicForce(x, Eigen::Vector3d(-1, 0, 0)).x(), 0.0);  // pushes outward
  EXPECT_GT(potential.staticForce(x).x(), 0.0);
}

TEST(ObstaclePotential, ForceIsClampedCappedAndCutOff) {
  ObstaclePotentialSettings settings;
  settings.max_force = 100;
  settings.cutoff_isopotential = 100;
  ObstaclePotential potential(settings);
  CollisionShape box;
  box.type = CollisionShape::Type::Box;
  box.size = Eigen::Vector3d(0.1, 0.1, 0.1);
  potential.add(box);
  const Eigen::Vector3d inside(0.02, 0.01, 0), zero = Eigen::Vector3d::Zero();
  const Eigen::Vector3d f = potential.force(inside, zero);
  EXPECT_TRUE(f.allFinite());
  EXPECT_NEAR(f.norm(), 100.0, 1e-9);
  EXPECT_GT(f.x(), 0.0);  // outward along grad C even inside
  EXPECT_EQ(potential.force(Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(-1, 0, 0)), zero);  // beyond the cutoff
  EXPECT_EQ(potential.scalarForce(Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(-1, 0, 0)), zero);
  EXPECT_NEAR(potential.scalarForce(inside, zero).norm(), 100.0, 1e-9);
}

// The four-lane kernel and the scalar path agree on many obstacles (several blocks, padding lanes),
// mixed exponents, and near, far and inside points.
TEST(ObstaclePotential, VectorisedAndScalarPathsAgree) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  ObstaclePotentialSettings settings;
  settings.box_exponents = Eigen::Vector3i(2, 4, 6);
  settings.max_force = 2000;
  settings.cutoff_isopotential = 50;  // both paths skip the same far obstacles
  ObstaclePotential potential(settings);
  for (int i = 0; i < 11; ++i) {
    CollisionShape shape;
    shape.type = i % 3 == 0   ? CollisionShape::Type::Box
                 : i % 3 == 1 ? CollisionShape::Type::Cylinder
                              : CollisionShape::Type::Sphere;
    shape.size = Eigen::Vector3d(0.05 + 0.02 * (i % 4), 0.1, 0.07);
    potential.add(shape, randomPose(rng));
  }
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d x = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 0.3;
    const Eigen::Vector3d v = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d a = potential.force(x, v), b = potential.scalarForce(x, v);
    EXPECT_LT((a - b).norm(), 1e-9 * (1.0 + b.norm())) << x.transpose();
  }
}

// ---- bad input ------------------------------------------------------------------------------

template <typename F>
std::string invalidArgument(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected std::invalid_argument";
  return {};
}

TEST(CartesianDmp, RejectsBadInput) {
  const Demo demo = pouringDemo(21);
  CartesianDmp dmp;
  EXPECT_THROW(dmp.rollout(), std::logic_error);
  EXPECT_THROW(dmp.templateRollout(), std::logic_error);
  EXPECT_THROW(dmp.configure(demo.poses.front(), demo.poses.back()), std::logic_error);

  std::vector<double> t = demo.t;
  EXPECT_NE(invalidArgument([&] { dmp.imitate({0.0, 1.0}, {demo.poses[0], demo.poses[1]}); }).find("at least 3"),
            std::string::npos);
  EXPECT_NE(invalidArgument([&] {
              dmp.imitate(std::vector<double>(t.begin(), t.end() - 1), demo.poses);
            }).find("as many poses as times"),
            std::string::npos);
  t[5] = t[4];
  EXPECT_NE(invalidArgument([&] { dmp.imitate(t, demo.poses); }).find("strictly increasing"), std::string::npos);
  t = demo.t;
  t[3] = std::nan("");
  EXPECT_NE(invalidArgument([&] { dmp.imitate(t, demo.poses); }).find("times[3]"), std::string::npos);
  std::vector<Pose> poses = demo.poses;
  poses[2].translation().x() = std::nan("");
  EXPECT_NE(invalidArgument([&] { dmp.imitate(demo.t, poses); }).find("poses[2]"), std::string::npos);
  poses = demo.poses;
  poses[4].linear() *= 1.1;  // not a rotation (a non-unit quaternion)
  EXPECT_NE(invalidArgument([&] { dmp.imitate(demo.t, poses); }).find("R R^T = I"), std::string::npos);
  EXPECT_FALSE(dmp.trained());

  dmp.imitate(demo.t, demo.poses);
  Pose bad = demo.poses.back();
  bad.linear().col(0) *= -1;  // a reflection
  EXPECT_NE(invalidArgument([&] { dmp.configure(demo.poses.front(), bad); }).find("goal"), std::string::npos);
  const std::string same = invalidArgument([&] { dmp.configure(demo.poses.front(), demo.poses.front()); });
  EXPECT_NE(same.find("goal position equals the start position"), std::string::npos);
  EXPECT_NE(same.find("Generalisation::None"), std::string::npos);
  EXPECT_NE(
      invalidArgument([&] { dmp.rollout(nullptr, {Eigen::Vector3d(0, std::nan(""), 0)}); }).find("control_points[0]"),
      std::string::npos);

  DmpSettings none;
  none.generalisation = Generalisation::None;
  CartesianDmp replay(none);
  replay.imitate(demo.t, demo.poses);
  replay.configure(demo.poses.front(), demo.poses.front());  // fine without a direction
}

TEST(CartesianDmp, RolloutLengthIsBoundedBeforeAnythingIsAllocated) {
  // A demonstration spanning a day at dt = 10 ms once ran out of memory (std::bad_alloc) in imitate().
  Demo day = pouringDemo(21);
  for (double& t : day.t) t *= 86400.0 / 2.0;
  CartesianDmp dmp;
  const std::string message = invalidArgument([&] { dmp.imitate(day.t, day.poses); });
  EXPECT_NE(message.find("expected a rollout of at most 1e+06 integration sub-steps"), std::string::npos) << message;
  EXPECT_NE(message.find("got 8.64e+06"), std::string::npos) << message;
  EXPECT_FALSE(dmp.trained());
  // Times up to 1e300 s: the step count is far beyond what a size_t holds.
  Demo huge = pouringDemo(21);
  for (double& t : huge.t) t *= 1e300;
  EXPECT_NE(invalidArgument([&] { dmp.imitate(huge.t, huge.poses); }).find("at most 1e+06"), std::string::npos);
  DmpSettings many_substeps;
  many_substeps.substeps = 2147483647;
  CartesianDmp stiff(many_substeps);
  EXPECT_NE(invalidArgument([&] { stiff.imitate(pouringDemo(21).t, pouringDemo(21).poses); }).find("at most 1e+06"),
            std::string::npos);
  // The bound itself is reachable: 10,000 s at dt = 10 ms.
  Demo long_demo = pouringDemo(21);
  for (double& t : long_demo.t) t *= 9999.0 / 2.0;
  CartesianDmp slow;
  slow.imitate(long_demo.t, long_demo.poses);
  EXPECT_TRUE(slow.trained());
}

TEST(CartesianDmp, SamplesCloserThanAMicrosecondAreRejected) {
  // A sample 1.8e-301 s after the first gave finite weights and a rollout of NaN.
  Demo demo = pouringDemo(21);
  demo.t[1] = 1.78e-301;
  CartesianDmp dmp;
  const std::string message = invalidArgument([&] { dmp.imitate(demo.t, demo.poses); });
  EXPECT_NE(message.find("expected samples at least 1e-06 s apart, got times[1] - times[0] = 1.78e-301 s"),
            std::string::npos)
      << message;
  demo.t[1] = 1e-6;  // the closest allowed
  dmp.imitate(demo.t, demo.poses);
  EXPECT_TRUE(dmp.trained());
}

TEST(CartesianDmp, RejectsBadSettings) {
  auto bad = [](auto edit) {
    DmpSettings s;
    edit(s);
    return invalidArgument([&] { CartesianDmp dmp(s); });
  };
  EXPECT_NE(bad([](DmpSettings& s) { s.stiffness = 0; }).find("stiffness"), std::string::npos);
  EXPECT_NE(bad([](DmpSettings& s) { s.alpha_s = -1; }).find("alpha_s"), std::string::npos);
  EXPECT_NE(bad([](DmpSettings& s) { s.n_basis = 1; }).find("n_basis"), std::string::npos);
  EXPECT_NE(bad([](DmpSettings& s) { s.regularisation = -1; }).find("regularisation"), std::string::npos);
  EXPECT_NE(bad([](DmpSettings& s) { s.smoothing_window = 4; }).find("odd"), std::string::npos);
  EXPECT_NE(bad([](DmpSettings& s) { s.substeps = 0; }).find("substeps"), std::string::npos);
  EXPECT_NE(bad([](DmpSettings& s) { s.dt = std::nan(""); }).find("dt"), std::string::npos);
  EXPECT_NE(bad([](DmpSettings& s) { s.settle_time = -1; }).find("settle_time"), std::string::npos);
  EXPECT_NE(bad([](DmpSettings& s) { s.min_extent = 0; }).find("min_extent"), std::string::npos);
}

TEST(ObstaclePotential, RejectsBadInput) {
  auto bad = [](auto edit) {
    ObstaclePotentialSettings s;
    edit(s);
    return invalidArgument([&] { ObstaclePotential p(s); });
  };
  EXPECT_NE(bad([](ObstaclePotentialSettings& s) { s.box_exponents = Eigen::Vector3i(2, 3, 4); }).find("even"),
            std::string::npos);
  EXPECT_NE(bad([](ObstaclePotentialSettings& s) { s.cylinder_axial_exponent = 0; }).find("cylinder_axial_exponent"),
            std::string::npos);
  EXPECT_NE(bad([](ObstaclePotentialSettings& s) { s.static_gain = -1; }).find("static_gain"), std::string::npos);
  EXPECT_NE(bad([](ObstaclePotentialSettings& s) { s.dynamic_beta = 0.5; }).find("dynamic_beta"), std::string::npos);
  EXPECT_NE(bad([](ObstaclePotentialSettings& s) { s.min_isopotential = 0; }).find("min_isopotential"),
            std::string::npos);
  EXPECT_NE(bad([](ObstaclePotentialSettings& s) { s.max_force = 0; }).find("max_force"), std::string::npos);

  ObstaclePotential potential;
  CollisionShape mesh;
  mesh.type = CollisionShape::Type::Mesh;
  mesh.mesh = "cup.obj";
  EXPECT_NE(invalidArgument([&] { potential.add(mesh); }).find("cup.obj"), std::string::npos);
  CollisionShape box;
  box.type = CollisionShape::Type::Box;
  box.size = Eigen::Vector3d(0.1, 0, 0.1);
  EXPECT_NE(invalidArgument([&] { potential.add(box); }).find("box extents > 0"), std::string::npos);
  box.size = Eigen::Vector3d(0.1, 0.1, 0.1);
  Pose scaled = Pose::Identity();
  scaled.linear() *= 2;
  EXPECT_NE(invalidArgument([&] { potential.add(box, scaled); }).find("rigid"), std::string::npos);
  EXPECT_TRUE(potential.empty());
}

}  // namespace
}  // namespace cmaplan
