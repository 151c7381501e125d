// ObstaclePotential::bodyForce(), the float32 pair kernel of DMP rollouts, against the double scalar
// reference, on both vector widths this CPU has.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "cmaplan/dmp/obstacle_potential.hpp"
#include "cmaplan/instruction_set.hpp"

namespace cmaplan {
namespace {

Pose randomRigidPose(std::mt19937_64& rng, double spread) {
  std::normal_distribution<double> normal;
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.5, 0.0, 0.3) + spread * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  return pose;
}

// Boxes, cylinders and spheres with the default exponents (or `box_exponents`).
ObstaclePotential randomScene(int count, const ObstaclePotentialSettings& settings, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ObstaclePotential potential(settings);
  for (int i = 0; i < count; ++i) {
    CollisionShape shape;
    shape.type = i % 3 == 0 ? CollisionShape::Type::Box
                 : i % 3 == 1 ? CollisionShape::Type::Cylinder
                              : CollisionShape::Type::Sphere;
    shape.size = Eigen::Vector3d(0.02 + 0.06 * unit(rng), 0.05 + 0.15 * unit(rng), 0.02 + 0.06 * unit(rng));
    potential.add(shape, randomRigidPose(rng, 0.15));
  }
  return potential;
}

// A point at isopotential about `c` of obstacle `sq`: along a random local direction, scaled so that
// C = c (C is monotone along a ray from the centre).
Eigen::Vector3d pointAt(const Superquadric& sq, double c, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  const Eigen::Vector3d direction = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  double lo = 0, hi = 1;
  auto value = [&](double s) { return sq.value(sq.pose() * (s * direction)); };
  while (value(hi) < c) hi *= 2;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (value(mid) < c ? lo : hi) = mid;
  }
  return sq.pose() * (hi * direction);
}

struct Body {
  Eigen::Vector3d origin;
  std::vector<Eigen::Vector3d> arms, velocities;
};

// Random bodies whose points sit at isopotentials from inside (-0.5) to far (1e4) of random obstacles,
// some at rest.
Body randomBody(const ObstaclePotential& potential, int points, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  static const double levels[] = {-0.5, 1e-3, 0.01, 0.05, 0.3, 1.0, 3.0, 10.0, 40.0, 70.0, 300.0, 1e4};
  Body body;
  body.origin = Eigen::Vector3d(0.5, 0.0, 0.3) + 0.1 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  for (int i = 0; i < points; ++i) {
    const Superquadric& sq = potential.superquadrics()[static_cast<size_t>(unit(rng) * potential.size())];
    const double c = levels[static_cast<size_t>(unit(rng) * std::size(levels))];
    const Eigen::Vector3d x = c < 0 ? sq.pose() * Eigen::Vector3d(0.3 * sq.semiAxes().cwiseProduct(
                                                                      Eigen::Vector3d(normal(rng), normal(rng), 0.1)))
                                    : pointAt(sq, c, rng);
    body.arms.push_back(x - body.origin);
    body.velocities.push_back(i % 4 == 3 ? Eigen::Vector3d::Zero()
                                         : Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
  }
  return body;
}

// The double reference of a body's force and torque, with the sums of the pairs' |force| (and
// |arm| |force|) the errors are measured against.
struct Reference {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  double scale = 0, torque_scale = 0;
};

Reference referenceFor(const ObstaclePotential& potential, const Body& body) {
  Reference r;
  for (size_t i = 0; i < body.arms.size(); ++i) {
    const Eigen::Vector3d x = body.origin + body.arms[i];
    const Eigen::Vector3d f = potential.scalarForce(x, body.velocities[i]);
    r.force += f;
    r.torque += body.arms[i].cross(f);
    for (const Superquadric& sq : potential.superquadrics()) {  // one pair at a time for the scale
      ObstaclePotential single(potential.settings());
      single.add(sq);
      const double norm = single.scalarForce(x, body.velocities[i]).norm();
      r.scale += norm;
      r.torque_scale += body.arms[i].norm() * norm;
    }
  }
  return r;
}

// |bodyForce - reference| <= 1e-4 of the sum of the pairs' |force| (per pair: the published
// potential's accuracy, whatever the cancellations between obstacles), for force and torque.
void expectMatchesReference(const ObstaclePotential& potential, const Body& body, double* worst) {
  const Reference reference = referenceFor(potential, body);
  Eigen::Vector3d f, t;
  potential.bodyForce(body.origin, body.arms.data(), body.velocities.data(), body.arms.size(), f, &t);
  Eigen::Vector3d f_only;
  potential.bodyForce(body.origin, body.arms.data(), body.velocities.data(), body.arms.size(), f_only);
  EXPECT_EQ(f, f_only);  // the torque costs nothing in the force
  ASSERT_TRUE(f.allFinite() && t.allFinite());
  const double error = (f - reference.force).norm() / (reference.scale + 1e-12),
               torque_error = (t - reference.torque).norm() / (reference.torque_scale + 1e-12);
  EXPECT_LT(error, 1e-4) << "force " << f.transpose() << " reference " << reference.force.transpose();
  EXPECT_LT(torque_error, 1e-4) << "torque " << t.transpose() << " reference " << reference.torque.transpose();
  *worst = std::max({*worst, error, torque_error});
}

// Each kernel path the CPU has, against the double reference (scalar: the reference path itself).
class BodyForce : public ::testing::TestWithParam<InstructionSet> {
 protected:
  void SetUp() override {
    if (setInstructionSet(GetParam()) != GetParam()) {
      GTEST_SKIP() << "no " << toString(GetParam()) << " on this CPU";
    }
  }
  void TearDown() override { setInstructionSet(InstructionSet::Avx512); }
};

// Near (down to the clamp, and inside), far (past the float32 range of exp(-C)) and at rest; 1 to 11
// points (more than one kernel call, pairs wrapping from the last obstacle to the first), 1 to 13
// obstacles (padding lanes).
TEST_P(BodyForce, MatchesTheDoubleReference) {
  std::mt19937_64 rng(17);
  double worst = 0;
  for (int obstacles : {1, 3, 10, 13}) {
    const ObstaclePotential potential = randomScene(obstacles, {}, rng);
    for (int points : {1, 3, 8, 11}) {
      for (int trial = 0; trial < 15; ++trial) expectMatchesReference(potential, randomBody(potential, points, rng), &worst);
    }
  }
  if (ObstaclePotential::bodyLanes() > 0) EXPECT_GT(worst, 0.0);  // the float32 kernel did run
}

// Without the cap the near-surface field is 1 / C^2 steep: the relative error grows as 1e-6 / C.
TEST_P(BodyForce, MatchesTheReferenceUncappedAndWithACutoff) {
  std::mt19937_64 rng(23);
  ObstaclePotentialSettings settings;
  settings.max_force = 1e12;
  settings.dynamic_eta = 1.0;
  settings.box_exponents = Eigen::Vector3i(2, 4, 6);
  double worst = 0;
  int checked = 0;
  for (double cutoff : {std::numeric_limits<double>::infinity(), 30.0}) {
    settings.cutoff_isopotential = cutoff;
    const ObstaclePotential potential = randomScene(10, settings, rng);
    for (int trial = 0; trial < 60; ++trial) {
      Body body = randomBody(potential, 3, rng);
      // Off the clamp (C >= 0.01) and off the cutoff's boundary, where the two paths may round to
      // opposite sides of it.
      bool keep = true;
      for (const auto& arm : body.arms) {
        const Eigen::Vector3d x = body.origin + arm;
        for (const Superquadric& sq : potential.superquadrics()) {
          const double c = sq.value(x);
          keep = keep && c >= 0.01 && std::abs(c / cutoff - 1.0) > 1e-3;
        }
      }
      if (keep) {
        expectMatchesReference(potential, body, &worst);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 20);
}

// rigidBodyForce() computes the arms and point velocities in the kernel's lanes: it matches the double
// reference as bodyForce() does, and bodyForce() on the same arms to float32 rounding. Bodies of 1 to
// 8 points turning about random axes, some at rest.
TEST_P(BodyForce, RigidBodyMatchesTheReferenceAndBodyForce) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> normal;
  double worst = 0;
  for (int obstacles : {1, 10, 13}) {
    const ObstaclePotential potential = randomScene(obstacles, {}, rng);
    for (int points : {1, 3, 8}) {
      for (int trial = 0; trial < 15; ++trial) {
        Body body = randomBody(potential, points, rng);
        const Eigen::Matrix3d rotation =
            Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized().toRotationMatrix();
        const bool rest = trial % 5 == 4;
        Eigen::Vector3d velocity = Eigen::Vector3d::Zero(), omega = Eigen::Vector3d::Zero();
        if (!rest) {
          velocity = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
          omega = 3.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
        }
        std::vector<Eigen::Vector3d> offsets;
        for (size_t i = 0; i < body.arms.size(); ++i) {
          offsets.push_back(rotation.transpose() * body.arms[i]);
          body.arms[i] = rotation * offsets.back();
          body.velocities[i] = velocity + omega.cross(body.arms[i]);
        }
        const RigidBodyPoints rigid(offsets.data(), offsets.size());
        ASSERT_EQ(rigid.size(), offsets.size());
        EXPECT_EQ(rigid[0], offsets[0]);
        Eigen::Vector3d f, t, f_only, f_body, t_body;
        potential.rigidBodyForce(body.origin, rotation, velocity, omega, rigid, f, &t);
        potential.rigidBodyForce(body.origin, rotation, velocity, omega, rigid, f_only);
        EXPECT_EQ(f, f_only);
        potential.bodyForce(body.origin, body.arms.data(), body.velocities.data(), body.arms.size(), f_body, &t_body);
        const Reference reference = referenceFor(potential, body);
        const double error = (f - reference.force).norm() / (reference.scale + 1e-12);
        const double torque_error = (t - reference.torque).norm() / (reference.torque_scale + 1e-12);
        EXPECT_LT(error, 1e-4) << "force " << f.transpose() << " reference " << reference.force.transpose();
        EXPECT_LT(torque_error, 1e-4) << "torque " << t.transpose() << " reference " << reference.torque.transpose();
        EXPECT_LT((f - f_body).norm(), 1e-5 * (reference.scale + 1e-12)) << f.transpose() << " " << f_body.transpose();
        EXPECT_LT((t - t_body).norm(), 1e-5 * (reference.torque_scale + 1e-12));
        worst = std::max({worst, error, torque_error});
      }
    }
  }
  if (ObstaclePotential::bodyLanes() > 0) EXPECT_GT(worst, 0.0);  // the float32 kernel did run
}

// Obstacles added as a list lay out the same lanes as obstacles added one at a time, whatever the count
// (the lanes hold every pair of up to eight points, in blocks of 16 pairs).
TEST_P(BodyForce, ObstaclesAddedAtOnceGiveTheForcesOfObstaclesAddedOneByOne) {
  std::mt19937_64 rng(37);
  for (int obstacles : {1, 2, 7, 16, 17}) {
    const ObstaclePotential one_by_one = randomScene(obstacles, {}, rng);
    ObstaclePotential at_once;
    at_once.add(one_by_one.superquadrics());
    ASSERT_EQ(at_once.size(), one_by_one.size());
    for (int points : {1, 5, 8}) {
      const Body body = randomBody(one_by_one, points, rng);
      Eigen::Vector3d f1, t1, f2, t2;
      one_by_one.bodyForce(body.origin, body.arms.data(), body.velocities.data(), body.arms.size(), f1, &t1);
      at_once.bodyForce(body.origin, body.arms.data(), body.velocities.data(), body.arms.size(), f2, &t2);
      EXPECT_EQ(f1, f2);
      EXPECT_EQ(t1, t2);
      EXPECT_GT(f1.norm(), 0.0);
    }
  }
}

TEST_P(BodyForce, OtherDynamicPowersUseTheDoublePath) {
  std::mt19937_64 rng(29);
  ObstaclePotentialSettings settings;
  settings.dynamic_beta = 1.0;
  const ObstaclePotential potential = randomScene(5, settings, rng);
  const Body body = randomBody(potential, 4, rng);
  Eigen::Vector3d f, expected = Eigen::Vector3d::Zero();
  potential.bodyForce(body.origin, body.arms.data(), body.velocities.data(), body.arms.size(), f);
  for (size_t i = 0; i < body.arms.size(); ++i) expected += potential.force(body.origin + body.arms[i], body.velocities[i]);
  EXPECT_LT((f - expected).norm(), 1e-12 * (1.0 + expected.norm()));
}

TEST(BodyForceEdges, EmptyFieldAndNoPoints) {
  ObstaclePotential empty;
  const std::vector<Eigen::Vector3d> arms{Eigen::Vector3d(0.1, 0, 0)}, velocities{Eigen::Vector3d(1, 0, 0)};
  Eigen::Vector3d f(1, 1, 1), t(1, 1, 1);
  empty.bodyForce(Eigen::Vector3d::Zero(), arms.data(), velocities.data(), 1, f, &t);
  EXPECT_EQ(f, Eigen::Vector3d::Zero());
  EXPECT_EQ(t, Eigen::Vector3d::Zero());
  std::mt19937_64 rng(3);
  const ObstaclePotential potential = randomScene(4, {}, rng);
  f.setOnes();
  potential.bodyForce(Eigen::Vector3d::Zero(), arms.data(), velocities.data(), 0, f);
  EXPECT_EQ(f, Eigen::Vector3d::Zero());
}

TEST(BodyForceEdges, RigidBodyPointsCheckTheirInput) {
  const std::vector<Eigen::Vector3d> nine(9, Eigen::Vector3d::Zero());
  EXPECT_THROW(RigidBodyPoints(nine.data(), nine.size()), std::invalid_argument);
  std::vector<Eigen::Vector3d> bad(2, Eigen::Vector3d::Zero());
  bad[1].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(RigidBodyPoints(bad.data(), bad.size()), std::invalid_argument);
  std::mt19937_64 rng(5);
  const ObstaclePotential potential = randomScene(4, {}, rng);
  Eigen::Vector3d f(1, 1, 1);
  potential.rigidBodyForce(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::UnitX(),
                           Eigen::Vector3d::Zero(), RigidBodyPoints(), f);
  EXPECT_EQ(f, Eigen::Vector3d::Zero());
}

// Inside the scope bodyForce() skips its own switch of the mode: the same forces; the previous mode
// is back afterwards.
TEST(BodyForceEdges, SubnormalFlushScopeKeepsForcesAndRestoresTheMode) {
  std::mt19937_64 rng(7);
  const ObstaclePotential potential = randomScene(10, {}, rng);
  const Body body = randomBody(potential, 5, rng);
  Eigen::Vector3d outside, inside;
  potential.bodyForce(body.origin, body.arms.data(), body.velocities.data(), body.arms.size(), outside);
  volatile double tiny = 1e-310;  // subnormal
  {
    const SubnormalsFlushedToZero scope;
    potential.bodyForce(body.origin, body.arms.data(), body.velocities.data(), body.arms.size(), inside);
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
    EXPECT_EQ(tiny * 0.5, 0.0);
#endif
  }
  EXPECT_EQ(inside, outside);
  EXPECT_GT(tiny * 0.5, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Paths, BodyForce,
                         ::testing::Values(InstructionSet::Avx512, InstructionSet::Avx2, InstructionSet::Scalar),
                         [](const ::testing::TestParamInfo<InstructionSet>& info) {
                           return std::string(toString(info.param));
                         });

TEST(InstructionSet, NamesRoundTripAndAskingForMoreThanTheCpuHasGivesWhatItHas) {
  for (InstructionSet set : {InstructionSet::Scalar, InstructionSet::Avx2, InstructionSet::Avx512}) {
    EXPECT_EQ(parseInstructionSet(toString(set)), set);
  }
  EXPECT_THROW(parseInstructionSet("sse"), std::invalid_argument);
  const InstructionSet supported = supportedInstructionSet();
  EXPECT_EQ(setInstructionSet(InstructionSet::Scalar), InstructionSet::Scalar);
  EXPECT_FALSE(ObstaclePotential::vectorised());
  EXPECT_EQ(ObstaclePotential::bodyLanes(), 0);
  EXPECT_EQ(setInstructionSet(InstructionSet::Avx512), supported);
  EXPECT_EQ(activeInstructionSet(), supported);
}

}  // namespace
}  // namespace cmaplan
