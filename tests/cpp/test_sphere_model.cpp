// The collision world's sphere model: every cover contains its shape, the sphere tests never call a
// touching pair apart (at random and at near-contact configurations), and every instruction set
// answers alike.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "cmaplan/collision/collision_world.hpp"
#include "cmaplan/instruction_set.hpp"
#include "collision/sphere_model.hpp"

namespace cmaplan {
namespace {

using detail::Sphere;

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : rng_(seed) {}
  double operator()(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  Pose pose(double reach) {
    Pose p = Pose::Identity();
    p.translation() << (*this)(-reach, reach), (*this)(-reach, reach), (*this)(-reach, reach);
    const Eigen::Vector4d q((*this)(-1, 1), (*this)(-1, 1), (*this)(-1, 1), (*this)(-1, 1));
    p.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    return p;
  }

 private:
  std::mt19937_64 rng_;
};

CollisionShape shapeOf(CollisionShape::Type type, double a, double b = 0, double c = 0) {
  CollisionShape s;
  s.type = type;
  s.size << a, b, c;
  return s;
}

/// Points of the shape (in its frame): its corners or rim, and `count` uniform points inside it.
std::vector<Eigen::Vector3d> pointsOf(const CollisionShape& s, int count, Rng& rng) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::Vector3d e = s.type == CollisionShape::Type::Box        ? Eigen::Vector3d(0.5 * s.size)
                            : s.type == CollisionShape::Type::Cylinder ? Eigen::Vector3d(s.size[0], s.size[0], 0.5 * s.size[1])
                                                                       : Eigen::Vector3d::Constant(s.size[0]);
  const auto inside = [&](const Eigen::Vector3d& p) {
    switch (s.type) {
      case CollisionShape::Type::Box:
        return true;
      case CollisionShape::Type::Cylinder:
        return p.head<2>().norm() <= s.size[0];
      default:
        return p.norm() <= s.size[0];
    }
  };
  if (s.type == CollisionShape::Type::Box) {
    for (int k = 0; k < 8; ++k) points.emplace_back(k & 1 ? e[0] : -e[0], k & 2 ? e[1] : -e[1], k & 4 ? e[2] : -e[2]);
  } else if (s.type == CollisionShape::Type::Cylinder) {
    for (int k = 0; k < 64; ++k) {
      const double a = 2 * M_PI * k / 64;
      for (double z : {-e[2], e[2]}) points.emplace_back(e[0] * std::cos(a), e[0] * std::sin(a), z);
    }
  }
  while (static_cast<int>(points.size()) < count) {
    const Eigen::Vector3d p(rng(-e[0], e[0]), rng(-e[1], e[1]), rng(-e[2], e[2]));
    if (inside(p)) points.push_back(p);
  }
  return points;
}

bool covered(const std::vector<Sphere>& cover, const Eigen::Vector3d& p) {
  for (const Sphere& s : cover) {
    if ((p - s.centre).norm() <= s.radius) return true;
  }
  return false;
}

void expectCovers(const CollisionShape& shape, const Pose& local, Rng& rng, const std::string& what) {
  const detail::ShapeGeometry g = detail::makeShapeGeometry(shape, what, "");
  const std::vector<Sphere> cover = detail::coverShape(g, local);
  ASSERT_FALSE(cover.empty()) << what;
  EXPECT_LE(static_cast<int>(cover.size()), detail::kSphereBudget) << what;
  int missed = 0;
  for (const Eigen::Vector3d& p : pointsOf(shape, 400, rng)) missed += covered(cover, local * p) ? 0 : 1;
  EXPECT_EQ(missed, 0) << what << ": points outside every sphere";
}

TEST(SphereModel, EveryShippedLinkIsCoveredByItsSpheres) {
  Rng rng(3);
  for (const std::string name : {"panda", "kuka_iiwa"}) {
    const RobotModel robot = RobotModel::builtin(name);
    int shapes = 0;
    for (const auto& link : robot.links()) {
      for (const auto& shape : link.shapes) {
        expectCovers(shape, link.offset * shape.origin, rng, name + " link " + link.name);
        ++shapes;
      }
    }
    EXPECT_GT(shapes, 20) << name;
  }
}

TEST(SphereModel, BoxesAndCylindersOfEveryProportionAreCovered) {
  Rng rng(5);
  for (int k = 0; k < 200; ++k) {
    const Pose local = rng.pose(0.5);
    // Sizes over two orders of magnitude: plates, rods, cubes, discs and needles.
    const double a = std::exp(rng(std::log(0.003), std::log(0.5))), b = std::exp(rng(std::log(0.003), std::log(0.5)));
    const double c = std::exp(rng(std::log(0.003), std::log(0.5)));
    expectCovers(shapeOf(CollisionShape::Type::Box, a, b, c), local, rng, "box " + std::to_string(k));
    expectCovers(shapeOf(CollisionShape::Type::Cylinder, a, b), local, rng, "cylinder " + std::to_string(k));
    expectCovers(shapeOf(CollisionShape::Type::Sphere, a), local, rng, "sphere " + std::to_string(k));
  }
}

TEST(SphereModel, ACoverIsTightEnoughToBeWorthIt) {
  // A cylinder link like the Panda's: eight spheres at most, none reaching past 1.2x its radius.
  const detail::ShapeGeometry g = detail::makeShapeGeometry(shapeOf(CollisionShape::Type::Cylinder, 0.06, 0.2), "", "");
  for (const Sphere& s : detail::coverShape(g, Pose::Identity())) EXPECT_LE(s.radius, 1.2 * 0.06);
  // A cup's thin wall: no sphere is as large as the wall's height.
  const detail::ShapeGeometry wall = detail::makeShapeGeometry(shapeOf(CollisionShape::Type::Box, 0.006, 0.07, 0.1), "", "");
  for (const Sphere& s : detail::coverShape(wall, Pose::Identity())) EXPECT_LT(s.radius, 0.03);
}

// --- the world's answers with and without the sphere model ---------------------------------------

CollisionWorld clutteredPanda(bool spheres, std::uint64_t seed) {
  CollisionSettings settings;
  settings.sphere_model = spheres;
  CollisionWorld world(RobotModel::builtin("panda"), settings);
  Rng rng(seed);
  for (int i = 0; i < 20; ++i) {
    const double r = rng(0.25, 0.8), angle = rng(-M_PI, M_PI);
    Pose pose = rng.pose(1.0);
    pose.translation() << r * std::cos(angle), r * std::sin(angle), rng(0.0, 0.9);
    const CollisionShape shape = i % 3 == 0   ? shapeOf(CollisionShape::Type::Box, rng(0.02, 0.3), rng(0.02, 0.3), rng(0.02, 0.3))
                                 : i % 3 == 1 ? shapeOf(CollisionShape::Type::Cylinder, rng(0.02, 0.1), rng(0.05, 0.3))
                                              : shapeOf(CollisionShape::Type::Sphere, rng(0.02, 0.1));
    world.addObstacle({"obstacle_" + std::to_string(i), shape, pose});
  }
  AttachedObject cup{"cup", {}, {"panda_hand", "panda_leftfinger", "panda_rightfinger"}};
  CollisionShape base = shapeOf(CollisionShape::Type::Cylinder, 0.04, 0.006);
  base.origin.translation() << 0, 0, 0.06;
  cup.shapes.push_back(base);
  for (int k = 0; k < 4; ++k) {
    CollisionShape wall = shapeOf(CollisionShape::Type::Box, 0.006, 0.07, 0.1);
    wall.origin = Pose(Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ())) * Pose(Eigen::Translation3d(0.037, 0, 0.11));
    cup.shapes.push_back(wall);
  }
  world.attach(cup);
  return world;
}

/// Random configurations, and configurations within a few millimetres of contact: the boundary
/// between a free and a colliding configuration found by bisection, and points just either side.
std::vector<Eigen::VectorXd> randomAndNearContact(const CollisionWorld& exact, int count, std::uint64_t seed) {
  const RobotModel& robot = exact.robot();
  Rng rng(seed);
  const auto random = [&] {
    Eigen::VectorXd q(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) q[j] = rng(robot.joints()[j].lower, robot.joints()[j].upper);
    return q;
  };
  std::vector<Eigen::VectorXd> out;
  while (static_cast<int>(out.size()) < count) {
    Eigen::VectorXd a = random(), b = random();
    out.push_back(a);
    if (exact.inCollision(a) == exact.inCollision(b)) continue;
    if (exact.inCollision(a)) std::swap(a, b);  // a free, b colliding
    for (int k = 0; k < 30; ++k) {
      const Eigen::VectorXd mid = 0.5 * (a + b);
      (exact.inCollision(mid) ? b : a) = mid;
    }
    for (double t : {-1e-3, -1e-5, 0.0, 1e-5, 1e-3}) out.push_back(a + t * (b - a).normalized());
  }
  return out;
}

std::vector<std::string> contactNames(const CollisionWorld& world, const Eigen::VectorXd& q) {
  std::vector<std::string> names;
  for (const Contact& c : world.contacts(q)) names.push_back(c.first + " - " + c.second);
  return names;
}

TEST(SphereModel, TheWorldAnswersAsWithoutItAtRandomAndNearContact) {
  for (std::uint64_t seed : {1u, 2u}) {
    const CollisionWorld exact = clutteredPanda(false, seed), fast = clutteredPanda(true, seed);
    const std::vector<Eigen::VectorXd> qs = randomAndNearContact(exact, 1500, seed + 10);
    int colliding = 0;
    for (size_t k = 0; k < qs.size(); ++k) {
      const bool hit = exact.inCollision(qs[k]);
      colliding += hit ? 1 : 0;
      ASSERT_EQ(fast.inCollision(qs[k]), hit) << "seed " << seed << ", sample " << k;
      ASSERT_EQ(fast.isValid(qs[k]), exact.isValid(qs[k])) << "seed " << seed << ", sample " << k;
      ASSERT_EQ(contactNames(fast, qs[k]), contactNames(exact, qs[k])) << "seed " << seed << ", sample " << k;
    }
    EXPECT_GT(colliding, 200);  // both kinds of state, many at the boundary
    EXPECT_GT(static_cast<int>(qs.size()) - colliding, 200);
    // The model decides pairs that the bounds alone leave to FCL, and FCL runs less often.
    EXPECT_GT(fast.stats().sphere_culled, 0u);
    EXPECT_EQ(exact.stats().sphere_culled, 0u);
    EXPECT_LT(fast.stats().narrow_phase, exact.stats().narrow_phase);
  }
}

TEST(SphereModel, EveryInstructionSetAnswersAlike) {
  const CollisionWorld exact = clutteredPanda(false, 7), fast = clutteredPanda(true, 7);
  const std::vector<Eigen::VectorXd> qs = randomAndNearContact(exact, 600, 8);
  const InstructionSet before = activeInstructionSet();
  for (InstructionSet set : {InstructionSet::Scalar, InstructionSet::Avx2, InstructionSet::Avx512}) {
    if (setInstructionSet(set) != set) continue;  // this CPU lacks it
    for (size_t k = 0; k < qs.size(); ++k) {
      ASSERT_EQ(fast.inCollision(qs[k]), exact.inCollision(qs[k])) << toString(set) << ", sample " << k;
    }
  }
  setInstructionSet(before);
}

TEST(SphereModel, AHeldObjectAloneAtAToolPoseIsCheckedAlike) {
  const CollisionWorld exact = clutteredPanda(false, 9), fast = clutteredPanda(true, 9);
  Rng rng(11);
  int blocked = 0;
  for (int k = 0; k < 3000; ++k) {
    Pose tool = rng.pose(1.0);
    tool.translation().z() = rng(0.0, 0.9);
    const bool clear = exact.attachedClear(tool);
    blocked += clear ? 0 : 1;
    ASSERT_EQ(fast.attachedClear(tool), clear) << "pose " << k;
  }
  EXPECT_GT(blocked, 20);
}

}  // namespace
}  // namespace cmaplan
