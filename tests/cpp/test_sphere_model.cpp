// The collision world's sphere model: every cover contains its shape, the sphere tests never call a
// touching pair apart (at random and at near-contact configurations), every instruction set answers
// alike, and the batched checks (many configurations per vector) answer as one at a time does.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "cmaplan/collision/collision_world.hpp"
#include "cmaplan/collision/segment.hpp"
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

void expectCovers(const CollisionShape& shape, const Pose& local, Rng& rng, const std::string& what,
                  bool capped = false) {
  const detail::ShapeGeometry g = detail::makeShapeGeometry(shape, what, "");
  const std::vector<Sphere> cover = detail::coverShape(g, local, detail::kSphereBudget, capped);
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
        expectCovers(shape, link.offset * shape.origin, rng, name + " link " + link.name + " (capped)", true);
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
    expectCovers(shapeOf(CollisionShape::Type::Cylinder, a, b), local, rng, "capped cylinder " + std::to_string(k),
                 true);
    expectCovers(shapeOf(CollisionShape::Type::Sphere, a), local, rng, "sphere " + std::to_string(k));
  }
}

/// How far the cover of a cylinder (radius, half length) reaches beyond it: across its axis, and past
/// its ends.
std::pair<double, double> cylinderReach(const std::vector<Sphere>& cover, double radius, double half) {
  double across = 0, past = 0;
  for (const Sphere& s : cover) {
    across = std::max(across, s.centre.head<2>().norm() + s.radius - radius);
    past = std::max(past, std::abs(s.centre.z()) + s.radius - half);
  }
  return {across, past};
}

TEST(SphereModel, ACoverIsTightEnoughToBeWorthIt) {
  // A cylinder link: eight spheres at most, reaching no more than half its radius beyond it.
  const detail::ShapeGeometry g = detail::makeShapeGeometry(shapeOf(CollisionShape::Type::Cylinder, 0.06, 0.2), "", "");
  const auto [across, past] = cylinderReach(detail::coverShape(g, Pose::Identity()), 0.06, 0.1);
  EXPECT_LE(across, 0.03);
  EXPECT_LE(past, 0.03);
  // A capsule's cylinder: spheres on its axis, within 1.5 mm of it across (what they reach past an
  // end lies inside the sphere that caps it).
  const std::vector<Sphere> capped = detail::coverShape(g, Pose::Identity(), detail::kSphereBudget, true);
  EXPECT_LE(static_cast<int>(capped.size()), detail::kSphereBudget);
  EXPECT_LE(cylinderReach(capped, 0.06, 0.1).first, 1.5e-3 + detail::kSphereMargin);
  for (const Sphere& s : capped) EXPECT_LT(s.centre.head<2>().norm(), 1e-12);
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

TEST(SphereModel, TheHandAtAToolPoseIsCheckedAlikeAndNeverRefusesACollisionFreeConfiguration) {
  // handClear looks at the bodies that the tool pose alone places (the held cup, the hand and its
  // fingers): a necessary condition of a collision-free configuration, checked before IK.
  const CollisionWorld exact = clutteredPanda(false, 9), fast = clutteredPanda(true, 9);
  const std::vector<Eigen::VectorXd> qs = randomAndNearContact(exact, 1500, 12);
  int hand_only = 0, free = 0;
  for (size_t k = 0; k < qs.size(); ++k) {
    const Pose tool = exact.robot().toolPose(qs[k]);
    const bool hand = exact.handClear(tool);
    ASSERT_EQ(fast.handClear(tool), hand) << "sample " << k;
    const std::vector<Contact> met = exact.handContacts(tool);
    ASSERT_EQ(met.empty(), hand) << "sample " << k;  // what it met, where it met any, each pair once
    std::set<std::pair<std::string, std::string>> pairs;
    for (const Contact& c : met) pairs.insert({c.first, c.second});
    ASSERT_EQ(pairs.size(), met.size()) << "sample " << k;
    if (!exact.inCollision(qs[k])) {
      ++free;
      ASSERT_TRUE(hand) << "sample " << k;
    }
    if (!exact.attachedClear(tool)) ASSERT_FALSE(hand) << "sample " << k;
    if (exact.attachedClear(tool) && !hand) ++hand_only;  // the hand meets what the cup clears
  }
  EXPECT_GT(free, 100);
  EXPECT_GT(hand_only, 20);
  Pose bad = Pose::Identity();
  bad(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(exact.handClear(bad), std::invalid_argument);
}

// --- batched checks --------------------------------------------------------------------------------

Eigen::MatrixXd columns(const std::vector<Eigen::VectorXd>& qs) {
  Eigen::MatrixXd m(qs.front().size(), static_cast<Eigen::Index>(qs.size()));
  for (size_t k = 0; k < qs.size(); ++k) m.col(static_cast<Eigen::Index>(k)) = qs[k];
  return m;
}

/// areValid against isValid of a world without the sphere model (FCL wherever the bounds leave a
/// pair open), on every instruction set; most states must be decided by the spheres alone, so that
/// a wrong sphere verdict (free where FCL finds contact, or the reverse) shows.
void expectBatchesAnswerAsOneAtATime(const CollisionWorld& exact, const CollisionWorld& fast,
                                     const std::vector<Eigen::VectorXd>& qs, const std::string& what) {
  const Eigen::MatrixXd m = columns(qs);
  const InstructionSet before = activeInstructionSet();
  for (InstructionSet set : {InstructionSet::Scalar, InstructionSet::Avx2, InstructionSet::Avx512}) {
    if (setInstructionSet(set) != set) continue;  // this CPU lacks it
    CollisionWorld world = fast;
    world.resetStats();
    const Eigen::Matrix<bool, Eigen::Dynamic, 1> valid = world.areValid(m);
    ASSERT_EQ(valid.size(), m.cols());
    int invalid = 0;
    for (size_t k = 0; k < qs.size(); ++k) {
      const bool expected = exact.isValid(qs[k]);
      invalid += expected ? 0 : 1;
      ASSERT_EQ(valid[static_cast<Eigen::Index>(k)], expected) << what << ", " << toString(set) << ", sample " << k;
    }
    EXPECT_GT(invalid, static_cast<int>(qs.size()) / 10) << what;
    EXPECT_LT(invalid, static_cast<int>(qs.size()) * 9 / 10) << what;
    const CheckStats stats = world.stats();
    EXPECT_EQ(stats.states, qs.size()) << what;
    // Near-contact samples are left to the exact test by design; random ones mostly are not. The
    // scalar path has no batched check.
    if (set == InstructionSet::Scalar) {
      EXPECT_EQ(stats.batch_decided, 0u) << what;
    } else {
      EXPECT_GT(stats.batch_decided, stats.states / 4) << what << ", " << toString(set);
    }
  }
  setInstructionSet(before);
}

TEST(BatchCheck, ThePandaWithAHeldCupAnswersAsOneAtATimeAtRandomAndNearContact) {
  for (std::uint64_t seed : {3u, 4u}) {
    const CollisionWorld exact = clutteredPanda(false, seed), fast = clutteredPanda(true, seed);
    expectBatchesAnswerAsOneAtATime(exact, fast, randomAndNearContact(exact, 1500, seed + 20),
                                    "seed " + std::to_string(seed));
  }
}

// Joints of every kind the batched kinematics composes: about z, about x, about a tilted axis, and
// prismatic, with box, cylinder and sphere links.
const char* kMixedChainUrdf = R"(<robot name="mixed">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/>
  </joint>
  <link name="l1"><collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision></link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3" rpy="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" velocity="1" effort="1"/>
  </joint>
  <link name="l2"><collision><origin xyz="0 0 0.15"/><geometry><box size="0.06 0.05 0.3"/></geometry></collision></link>
  <joint name="j3" type="prismatic">
    <parent link="l2"/><child link="l3"/><origin xyz="0 0 0.3"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-0.1" upper="0.2" velocity="1" effort="1"/>
  </joint>
  <link name="l3"><collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision></link>
  <joint name="j4" type="continuous">
    <parent link="l3"/><child link="l4"/><origin xyz="0 0 0.2" rpy="0 0.5 0.2"/><axis xyz="0.3 0.5 0.81"/>
  </joint>
  <link name="l4">
    <collision><origin xyz="0.1 0 0"/><geometry><box size="0.2 0.04 0.04"/></geometry></collision>
    <collision><origin xyz="0.22 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
</robot>)";

TEST(BatchCheck, AChainOfEveryJointKindAnswersAsOneAtATime) {
  RobotModelOptions options;
  options.base_link = "base";
  options.tip_link = "l4";
  options.base_pose.translation() << 0.05, -0.02, 0.0;
  const RobotModel robot = RobotModel::fromUrdfString(kMixedChainUrdf, options);
  Rng rng(5);
  auto world = [&](bool spheres) {
    CollisionSettings settings;
    settings.sphere_model = spheres;
    settings.self_collision_samples = 0;
    CollisionWorld w(robot, settings);
    Rng obstacles(6);
    for (int i = 0; i < 12; ++i) {
      Pose pose = obstacles.pose(0.7);
      pose.translation().z() = obstacles(0.1, 0.9);
      const CollisionShape shape =
          i % 3 == 0
              ? shapeOf(CollisionShape::Type::Box, obstacles(0.02, 0.2), obstacles(0.02, 0.2), obstacles(0.02, 0.2))
          : i % 3 == 1 ? shapeOf(CollisionShape::Type::Cylinder, obstacles(0.02, 0.08), obstacles(0.05, 0.3))
                       : shapeOf(CollisionShape::Type::Sphere, obstacles(0.02, 0.08));
      w.addObstacle({"obstacle_" + std::to_string(i), shape, pose});
    }
    return w;
  };
  const CollisionWorld exact = world(false), fast = world(true);
  expectBatchesAnswerAsOneAtATime(exact, fast, randomAndNearContact(exact, 1500, 7), "mixed chain");
}

TEST(BatchCheck, SegmentsAreCheckedAsStepByStep) {
  const CollisionWorld exact = clutteredPanda(false, 12), fast = clutteredPanda(true, 12);
  const std::vector<Eigen::VectorXd> qs = randomAndNearContact(exact, 400, 13);
  int blocked = 0;
  for (size_t k = 0; k + 1 < qs.size(); ++k) {
    // Short segments from each sample, as the planner's edges and the IK trace's steps are.
    const Eigen::VectorXd& q0 = qs[k];
    const Eigen::VectorXd q1 = q0 + 0.3 * (qs[k + 1] - q0).normalized();
    if (!exact.robot().withinLimits(q1)) continue;
    const long steps = segmentSteps(q0, q1, 0.02);
    const long expected = firstSegmentStep(q0, q1, steps, [&](const Eigen::VectorXd& q) { return !exact.isValid(q); });
    blocked += expected >= 0 ? 1 : 0;
    ASSERT_EQ(fast.firstInvalidStep(q0, q1, steps), expected) << "segment " << k;
    ASSERT_EQ(fast.firstInvalidStep(q0, q1, steps, 3, steps - 2),
              firstSegmentStep(
                  q0, q1, steps, [&](const Eigen::VectorXd& q) { return !exact.isValid(q); }, 3, steps - 2))
        << "segment " << k;
    ASSERT_EQ(fast.isMotionValid(q0, q1, 0.02), expected < 0) << "segment " << k;
  }
  EXPECT_GT(blocked, 20);
}

TEST(BatchCheck, BadInputIsRefusedWithAClearMessage) {
  const CollisionWorld world = clutteredPanda(true, 1);
  const auto refuses = [](auto&& fn, const std::string& fragment) {
    try {
      fn();
      ADD_FAILURE() << "expected std::invalid_argument mentioning '" << fragment << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  refuses([&] { world.areValid(Eigen::MatrixXd::Zero(6, 3)); }, "7 joint values per column, got 6 rows");
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(7, 2);
  nan(3, 1) = std::nan("");
  refuses([&] { world.areValid(nan); }, "finite");
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  refuses([&] { world.firstInvalidStep(q, q, 0); }, "steps >= 1");
  EXPECT_EQ(world.areValid(Eigen::MatrixXd::Zero(7, 0)).size(), 0);
}

}  // namespace
}  // namespace cmaplan
