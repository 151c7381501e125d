#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <thread>

#include "cmaplan/collision/collision_world.hpp"
#include "cmaplan/collision/segment.hpp"

namespace cmaplan {
namespace {

// A planar two-joint arm with one primitive per link, so that distances can be worked out by hand:
// at q = 0 the upper arm is a cylinder (radius 0.05) along x from 0 to 0.5 at height 0.1, the
// forearm a box 0.4 x 0.06 x 0.06 from x = 0.5 to 0.9 at the same height.
const char* kTwoLinkUrdf = R"(<robot name="two_link">
  <link name="base">
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/>
  </joint>
  <link name="upper">
    <collision><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.05" length="0.5"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" velocity="1" effort="1"/>
  </joint>
  <link name="fore">
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.06 0.06"/></geometry></collision>
  </link>
</robot>)";

RobotModel twoLink() {
  RobotModelOptions options;
  options.base_link = "base";
  options.tip_link = "fore";
  return RobotModel::fromUrdfString(kTwoLinkUrdf, options);
}

CollisionWorld twoLinkWorld() { return CollisionWorld(twoLink(), CollisionSettings{.self_collision_samples = 0}); }

Pose at(double x, double y, double z) {
  Pose p = Pose::Identity();
  p.translation() << x, y, z;
  return p;
}

CollisionShape sphere(double radius, const Pose& origin = Pose::Identity()) {
  CollisionShape s;
  s.type = CollisionShape::Type::Sphere;
  s.size << radius, 0, 0;
  s.origin = origin;
  return s;
}

CollisionShape box(double x, double y, double z, const Pose& origin = Pose::Identity()) {
  CollisionShape s;
  s.type = CollisionShape::Type::Box;
  s.size << x, y, z;
  s.origin = origin;
  return s;
}

CollisionShape cylinder(double radius, double length, const Pose& origin = Pose::Identity()) {
  CollisionShape s;
  s.type = CollisionShape::Type::Cylinder;
  s.size << radius, length, 0;
  s.origin = origin;
  return s;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

bool hasContact(const std::vector<Contact>& contacts, const std::string& a, const std::string& b) {
  for (const Contact& c : contacts) {
    if ((c.first == a && c.second == b) || (c.first == b && c.second == a)) return true;
  }
  return false;
}

template <typename Fn>
void expectInvalidArgument(Fn&& fn, const std::string& fragment) {
  try {
    fn();
    ADD_FAILURE() << "expected std::invalid_argument mentioning '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// --- constructed cases on the two-link arm ----------------------------------------------------

TEST(CollisionTwoLink, SphereAtTheShapeTouchesAndOneCentimetreAwayDoesNot) {
  CollisionWorld world = twoLinkWorld();
  const Eigen::VectorXd q = vec({0, 0});
  world.addObstacle({"ball", sphere(0.02), at(0.25, 0, 0.1)});
  EXPECT_TRUE(world.inCollision(q));
  EXPECT_FALSE(world.isValid(q));
  const auto contacts = world.contacts(q);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0], (Contact{"upper", "ball"}));
  EXPECT_LE(world.clearance(q), 0.0);

  world.removeObstacle("ball");
  world.addObstacle({"ball", sphere(0.02), at(0.25, 0, 0.1 + 0.05 + 0.02 + 0.01)});  // 1 cm above the cylinder
  EXPECT_FALSE(world.inCollision(q));
  EXPECT_TRUE(world.isValid(q));
  EXPECT_TRUE(world.contacts(q).empty());
  EXPECT_NEAR(world.clearance(q), 0.01, 1e-5);
}

TEST(CollisionTwoLink, BoxAndCylinderObstaclesAtKnownDistances) {
  CollisionWorld world = twoLinkWorld();
  const Eigen::VectorXd q = vec({0, 0});
  // 2 cm beyond the forearm's end (x = 0.9), tilted so that FCL's GJK path is taken.
  Pose tilted = at(0.9 + 0.02 + 0.05, 0, 0.1);
  tilted.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  world.addObstacle({"crate", box(0.1, 0.5, 0.5), tilted});
  EXPECT_NEAR(world.clearance(q), 0.02, 1e-5);
  EXPECT_FALSE(world.inCollision(q));
  // An upright can whose wall is 5 mm from the forearm's side (y = 0.03).
  world.addObstacle({"can", cylinder(0.04, 0.3), at(0.7, 0.03 + 0.005 + 0.04, 0.1)});
  EXPECT_NEAR(world.clearance(q), 0.005, 1e-5);
  EXPECT_FALSE(world.inCollision(q));
  // Rotating the forearm towards the can by a few degrees makes them touch.
  EXPECT_TRUE(hasContact(world.contacts(vec({0, 0.2})), "fore", "can"));
}

TEST(CollisionTwoLink, ClearanceDecreasesAsAnObstacleApproaches) {
  const Eigen::VectorXd q = vec({0, 0});
  double previous = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 12; ++i) {
    CollisionWorld world = twoLinkWorld();
    const double z = 0.4 - 0.025 * i;  // from 0.4 down into the upper arm
    world.addObstacle({"ball", sphere(0.03), at(0.3, 0, z)});
    const double clearance = world.clearance(q);
    EXPECT_LT(clearance, previous) << "at z = " << z;
    previous = clearance;
    const double expected = z - 0.1 - 0.05 - 0.03;
    if (expected > 0) EXPECT_NEAR(clearance, expected, 1e-5);
    EXPECT_EQ(world.inCollision(q), expected < 0);
    if (world.inCollision(q)) EXPECT_LE(clearance, 0.0);
  }
  EXPECT_LT(previous, 0.0);
}

TEST(CollisionTwoLink, AllowedCollisionMatrixChangesTheAnswer) {
  CollisionWorld world = twoLinkWorld();
  const Eigen::VectorXd q = vec({0, 0});
  world.addObstacle({"ball", sphere(0.02), at(0.25, 0, 0.1)});
  ASSERT_TRUE(world.inCollision(q));
  EXPECT_FALSE(world.isCollisionAllowed("upper", "ball"));
  world.allowCollision("ball", "upper");
  EXPECT_TRUE(world.isCollisionAllowed("upper", "ball"));
  EXPECT_FALSE(world.inCollision(q));
  EXPECT_TRUE(world.contacts(q).empty());
  EXPECT_NEAR(world.clearance(q), 0.13, 1e-5);  // now the base box (x <= 0.1) is the ball's nearest body
  world.disallowCollision("upper", "ball");
  EXPECT_TRUE(world.inCollision(q));
  // Removing an obstacle forgets its entries: a new obstacle of the same name starts disallowed.
  world.allowCollision("ball", "upper");
  world.removeObstacle("ball");
  world.addObstacle({"ball", sphere(0.02), at(0.25, 0, 0.1)});
  EXPECT_FALSE(world.isCollisionAllowed("upper", "ball"));
  EXPECT_TRUE(world.inCollision(q));
}

TEST(CollisionTwoLink, DefaultMatrixAllowsAdjacentLinksAndFindsNeverCollidingPairs) {
  CollisionWorld bare = twoLinkWorld();
  EXPECT_TRUE(bare.isCollisionAllowed("base", "upper"));
  EXPECT_TRUE(bare.isCollisionAllowed("upper", "fore"));
  EXPECT_FALSE(bare.isCollisionAllowed("base", "fore"));
  // The forearm cannot fold back onto the base: at |j2| = 2.8 its nearest corner stays 0.155 m from
  // the base's axis, beyond the base box's half-diagonal of 0.141 m.
  CollisionWorld sampled(twoLink(), CollisionSettings{.self_collision_samples = 500, .seed = 3});
  EXPECT_TRUE(sampled.isCollisionAllowed("base", "fore"));
  CollisionWorld again(twoLink(), CollisionSettings{.self_collision_samples = 0});
  const SelfCollisionReport report = again.computeNeverCollidingPairs(500, 3);
  EXPECT_EQ(report.samples, 500);
  ASSERT_EQ(report.never_colliding.size(), 1u);
  EXPECT_TRUE(report.always_colliding.empty());
  EXPECT_TRUE(again.isCollisionAllowed("fore", "base"));
}

TEST(CollisionTwoLink, JointLimitsMakeAStateInvalidButNotInCollision) {
  CollisionWorld world = twoLinkWorld();
  EXPECT_TRUE(world.isValid(vec({2.9, 0})));
  EXPECT_FALSE(world.isValid(vec({3.1, 0})));
  EXPECT_FALSE(world.inCollision(vec({3.1, 0})));
  EXPECT_FALSE(world.isValid(vec({0, -2.81})));
}

TEST(CollisionTwoLink, MotionValidityCatchesAnObstacleBetweenFreeEnds) {
  CollisionWorld world = twoLinkWorld();
  // A post on the y axis, 0.3 m out: the upper arm sweeps through it when j1 turns from -1 to 2.5.
  world.addObstacle({"post", cylinder(0.02, 0.5), at(0, 0.3, 0.25)});
  const Eigen::VectorXd q0 = vec({-1, 0}), q1 = vec({2.5, 0});
  ASSERT_TRUE(world.isValid(q0));
  ASSERT_TRUE(world.isValid(q1));
  EXPECT_FALSE(world.isMotionValid(q0, q1, 0.02));
  EXPECT_FALSE(world.isMotionValid(q1, q0, 0.02));
  // Steps longer than the whole segment only look at the two ends.
  EXPECT_TRUE(world.isMotionValid(q0, q1, 10.0));
  // Turning the other way round misses the post.
  EXPECT_TRUE(world.isMotionValid(q0, vec({-2.5, 0}), 0.02));
  // A zero-length motion is its end state.
  EXPECT_TRUE(world.isMotionValid(q0, q0, 0.02));
  world.resetStats();
  EXPECT_TRUE(world.isMotionValid(vec({-1, 0}), vec({-1.5, 0}), 0.1));
  EXPECT_EQ(world.stats().states, 6u);  // 0.5 rad in steps of 0.1: 5 steps, 6 states
}

TEST(Segment, StepsKeepEveryJointWithinTheResolutionAndEndExactlyAtTheEnd) {
  const Eigen::VectorXd q0 = vec({0.125, -0.25, 0.5}), q1 = vec({0.5, -0.25, 0.5 + 1e-12});
  EXPECT_EQ(segmentSteps(q0, q1, 0.125), 3);  // 0.375 rad at 0.125: three steps
  EXPECT_EQ(segmentSteps(q0, q1, 0.1), 4);    // and at 0.1, four (ceil, not floor)
  EXPECT_EQ(segmentSteps(q0, q0, 0.1), 1);  // a zero-length segment is one step, its two equal ends
  EXPECT_EQ(segmentStepsNeeded(q0, q0, 0.1), 0.0);
  Eigen::VectorXd q;
  segmentPoint(q0, q1, 3, 3, q);
  EXPECT_TRUE(q == q1);  // exactly, not q0 + (q1 - q0) * 1
  segmentPoint(q0, q1, 1, 3, q);
  EXPECT_EQ(q[0], 0.25);
  // The first step where the predicate holds, searched in order and within the range asked for.
  std::vector<long> seen;
  const auto past = [&](const Eigen::VectorXd& x) {
    seen.push_back(std::lround((x[0] - 0.125) / 0.075));  // steps of 0.075 rad
    return x[0] > 0.3;
  };
  EXPECT_EQ(firstSegmentStep(q0, q1, 5, past), 3);
  EXPECT_EQ(seen, (std::vector<long>{0, 1, 2, 3}));
  EXPECT_EQ(firstSegmentStep(q0, q1, 5, past, 4), 4);
  EXPECT_EQ(firstSegmentStep(q0, q1, 5, past, 1, 2), -1);
  EXPECT_EQ(firstSegmentStep(q0, q1, 1, past, 1, 0), -1);  // an empty range: nothing is looked at
}

TEST(CollisionTwoLink, AttachedObjectCollidesWhereTheBareRobotMisses) {
  CollisionWorld world = twoLinkWorld();
  const Eigen::VectorXd q = vec({0, 0});
  // The tool frame is the forearm's frame at x = 0.5; a rod held along its x from x = 0.52 to 1.12.
  world.addObstacle({"wall", box(0.05, 1.0, 1.0), at(1.05, 0, 0.1)});
  EXPECT_FALSE(world.inCollision(q));
  world.attach({"rod",
                {cylinder(0.02, 0.6, at(0.32, 0, 0) * Pose(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())))},
                {"fore"}});
  EXPECT_TRUE(world.inCollision(q));
  const auto contacts = world.contacts(q);
  ASSERT_EQ(contacts.size(), 1u);  // the rod overlaps its touch link "fore" too, which is allowed
  EXPECT_EQ(contacts[0], (Contact{"rod", "wall"}));
  world.detach("rod");
  EXPECT_FALSE(world.inCollision(q));
}

TEST(CollisionTwoLink, TheHeldObjectAloneIsCheckedAtAToolPose) {
  CollisionWorld world = twoLinkWorld();
  const Eigen::VectorXd q = vec({0, 0});
  world.addObstacle({"wall", box(0.05, 1.0, 1.0), at(1.05, 0, 0.1)});
  world.addObstacle({"post", box(0.05, 0.05, 1.0), at(0.25, 0, 0.1)});  // through the upper arm only
  world.attach({"rod",
                {cylinder(0.02, 0.6, at(0.32, 0, 0) * Pose(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())))},
                {"fore"}});
  const Pose tool = world.robot().toolPose(q);
  EXPECT_FALSE(world.attachedClear(tool));  // the rod reaches the wall
  // Turned to point along y the rod clears the wall; the arm through the post is not looked at.
  const Pose turned = tool * Pose(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(world.attachedClear(turned));
  EXPECT_TRUE(world.inCollision(q));
  world.allowCollision("rod", "wall");
  EXPECT_TRUE(world.attachedClear(tool));
  Pose bad = tool;
  bad(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(world.attachedClear(bad), std::invalid_argument);
}

TEST(CollisionTwoLink, AttachedObjectTouchesOnlyItsTouchLinks) {
  CollisionWorld world = twoLinkWorld();
  const Eigen::VectorXd q = vec({0, 0});
  const CollisionShape held = sphere(0.04, at(0.05, 0, 0));  // inside the forearm's box
  world.attach({"held", {held}, {"fore"}});
  EXPECT_FALSE(world.inCollision(q));
  EXPECT_TRUE(world.isCollisionAllowed("held", "fore"));
  world.detach("held");
  world.attach({"held", {held}, {}});
  EXPECT_TRUE(hasContact(world.contacts(q), "fore", "held"));
  ASSERT_EQ(world.contacts(q).size(), 1u);
  EXPECT_EQ(world.contacts(q)[0], (Contact{"fore", "held"}));
}

TEST(CollisionTwoLink, ContactsListEveryPairOnce) {
  CollisionWorld world = twoLinkWorld();
  const Eigen::VectorXd q = vec({0, 0});
  world.addObstacle({"slab", box(2.0, 0.02, 0.5), at(0.5, 0, 0.1)});  // through the whole arm
  const auto contacts = world.contacts(q);
  EXPECT_EQ(contacts.size(), 3u);
  EXPECT_TRUE(hasContact(contacts, "base", "slab"));
  EXPECT_TRUE(hasContact(contacts, "upper", "slab"));
  EXPECT_TRUE(hasContact(contacts, "fore", "slab"));
}

TEST(CollisionTwoLink, SceneBookkeeping) {
  CollisionWorld world = twoLinkWorld();
  world.addObstacle({"a", sphere(0.1), at(2, 0, 0)});
  world.addObstacle({"b", box(0.1, 0.1, 0.1), at(0, 2, 0)});
  ASSERT_EQ(world.obstacles().size(), 2u);
  EXPECT_EQ(world.obstacles()[1].name, "b");
  const std::vector<std::string> names{"base", "upper", "fore", "a", "b"};
  EXPECT_EQ(world.bodyNames(), names);
  world.removeObstacle("a");
  EXPECT_EQ(world.obstacles().size(), 1u);
  world.clearObstacles();
  EXPECT_TRUE(world.obstacles().empty());
  world.attach({"x", {sphere(0.01)}, {}});
  world.attach({"y", {sphere(0.01, at(0.5, 0, 0))}, {}});
  EXPECT_EQ(world.attachedObjects().size(), 2u);
  world.detachAll();
  EXPECT_TRUE(world.attachedObjects().empty());
  EXPECT_NEAR(world.clearance(vec({0, 0})), 0.4, 1e-5);  // base-fore is the only pair left
  world.allowCollision("base", "fore");
  EXPECT_EQ(world.clearance(vec({0, 0})), std::numeric_limits<double>::infinity());
}

TEST(CollisionTwoLink, BadInputIsRejectedWithAClearMessage) {
  CollisionWorld world = twoLinkWorld();
  world.addObstacle({"ball", sphere(0.02), at(2, 0, 0)});
  expectInvalidArgument([&] { world.addObstacle({"ball", sphere(0.02), at(3, 0, 0)}); },
                        "already taken by an obstacle");
  expectInvalidArgument([&] { world.addObstacle({"upper", sphere(0.02), at(3, 0, 0)}); },
                        "already taken by a robot link");
  expectInvalidArgument([&] { world.addObstacle({"", sphere(0.02), at(3, 0, 0)}); }, "non-empty name");
  expectInvalidArgument([&] { world.removeObstacle("nope"); }, "unknown obstacle 'nope'");
  expectInvalidArgument([&] { world.detach("nope"); }, "unknown attached object 'nope'");
  expectInvalidArgument([&] { world.allowCollision("upper", "nope"); }, "unknown name 'nope'");
  expectInvalidArgument([&] { world.isCollisionAllowed("nope", "upper"); }, "unknown name 'nope'");
  expectInvalidArgument([&] { world.allowCollision("upper", "upper"); }, "two different names");
  CollisionShape mesh;
  mesh.type = CollisionShape::Type::Mesh;
  mesh.mesh = "cup.obj";
  expectInvalidArgument([&] { world.addObstacle({"m", mesh, at(3, 0, 0)}); },
                        "obstacle 'm': has mesh collision geometry ('cup.obj')");
  expectInvalidArgument([&] { world.attach({"cup", {mesh}, {}}); }, "attached object 'cup' shape 0: has mesh");
  expectInvalidArgument([&] { world.addObstacle({"neg", sphere(-0.1), at(3, 0, 0)}); }, "finite positive radius");
  expectInvalidArgument([&] { world.addObstacle({"flat", box(0.1, 0, 0.1), at(3, 0, 0)}); },
                        "finite positive full extents");
  expectInvalidArgument([&] { world.addObstacle({"nan", cylinder(NAN, 0.1), at(3, 0, 0)}); },
                        "finite positive (radius, length)");
  expectInvalidArgument([&] { world.addObstacle({"nanpose", sphere(0.1), at(NAN, 0, 0)}); },
                        "obstacle 'nanpose' pose: expected a finite pose");
  Pose skew = at(3, 0, 0);
  skew.linear()(0, 1) = 0.5;
  expectInvalidArgument([&] { world.addObstacle({"skew", sphere(0.1), skew}); }, "R R^T = I");
  expectInvalidArgument([&] { world.attach({"empty", {}, {}}); }, "at least one shape");
  expectInvalidArgument([&] { world.attach({"cup", {sphere(0.01)}, {"panda_hand"}}); },
                        "touch link 'panda_hand' is not a link");
  expectInvalidArgument([&] { world.isValid(vec({0})); }, "expected 2 joint values, got 1");
  expectInvalidArgument([&] { world.inCollision(vec({0, NAN})); }, "finite");
  expectInvalidArgument([&] { world.contacts(vec({0, 0, 0})); }, "expected 2 joint values, got 3");
  expectInvalidArgument([&] { world.clearance(vec({NAN, 0})); }, "finite");
  expectInvalidArgument([&] { world.isMotionValid(vec({0, 0}), vec({1}), 0.1); }, "isMotionValid: q1");
  expectInvalidArgument([&] { world.isMotionValid(vec({0, 0}), vec({1, 0}), 0.0); }, "resolution > 0");
  expectInvalidArgument([&] { world.isMotionValid(vec({0, 0}), vec({1, 0}), -0.1); }, "resolution > 0");
  expectInvalidArgument([&] { world.isMotionValid(vec({0, 0}), vec({1, 0}), NAN); }, "resolution > 0");
  expectInvalidArgument([&] { world.computeNeverCollidingPairs(-1, 0); }, "expected samples 0 to 100000, got -1");
  expectInvalidArgument([&] { CollisionWorld(twoLink(), CollisionSettings{.self_collision_samples = -5}); },
                        "expected 0 to 100000, got -5");
  expectInvalidArgument(  // would sample for hours
      [&] { CollisionWorld(twoLink(), CollisionSettings{.self_collision_samples = 2147483647}); },
      "expected 0 to 100000, got 2147483647");
  expectInvalidArgument([&] { world.computeNeverCollidingPairs(100001, 0); }, "expected samples 0 to 100000");
  // Nothing half-added after the failures.
  EXPECT_EQ(world.obstacles().size(), 1u);
  EXPECT_TRUE(world.attachedObjects().empty());
}

TEST(CollisionTwoLink, RobotLinkWithMeshGeometryIsRejected) {
  std::string urdf = kTwoLinkUrdf;
  const std::string cylinder_tag = R"(<cylinder radius="0.05" length="0.5"/>)";
  urdf.replace(urdf.find(cylinder_tag), cylinder_tag.size(), R"(<mesh filename="package://arm/upper.obj"/>)");
  RobotModelOptions options;
  options.base_link = "base";
  options.tip_link = "fore";
  const RobotModel robot = RobotModel::fromUrdfString(urdf, options);
  expectInvalidArgument([&] { CollisionWorld world(robot); },
                        "link 'upper' of robot 'two_link': has mesh collision geometry");
  expectInvalidArgument([&] { CollisionWorld world(robot); }, "needs primitive collision geometry");
}

// --- the Panda ----------------------------------------------------------------------------------

const Eigen::VectorXd kHome = vec({0, -0.785, 0, -2.356, 0, 1.571, 0.785});
const Eigen::VectorXd kFolded = vec({0, 0.6, 0, -2.8, 0, 1.7, 0.785});  // the hand down on the base

const std::vector<std::string> kGripper = {"panda_hand", "panda_leftfinger", "panda_rightfinger"};

/// A cup 8 cm across held 10 cm along the hand's z, between the fingers.
AttachedObject cup(std::vector<std::string> touch_links = kGripper) {
  return {"cup", {cylinder(0.04, 0.1, at(0, 0, 0.1)), sphere(0.03, at(0, 0, 0.1))}, std::move(touch_links)};
}

TEST(CollisionPanda, HomeIsFreeAndAFoldedArmHitsItsBase) {
  CollisionWorld world(RobotModel::builtin("panda"));
  EXPECT_TRUE(world.isValid(kHome));
  EXPECT_TRUE(world.contacts(kHome).empty());
  EXPECT_GT(world.clearance(kHome), 0.0);
  EXPECT_TRUE(world.inCollision(kFolded));
  EXPECT_TRUE(hasContact(world.contacts(kFolded), "panda_link0", "panda_hand"));
  EXPECT_LE(world.clearance(kFolded), 0.0);
}

TEST(CollisionPanda, DefaultMatrixIsDeterministicAndKeepsTheArmAgainstItsBase) {
  const RobotModel robot = RobotModel::builtin("panda");
  CollisionWorld a(robot), b(robot);
  for (const auto& x : robot.links()) {
    for (const auto& y : robot.links()) {
      if (x.name != y.name) EXPECT_EQ(a.isCollisionAllowed(x.name, y.name), b.isCollisionAllowed(x.name, y.name));
    }
  }
  EXPECT_TRUE(a.isCollisionAllowed("panda_link0", "panda_link1"));        // adjacent
  EXPECT_TRUE(a.isCollisionAllowed("panda_hand", "panda_leftfinger"));    // adjacent, one chain frame
  EXPECT_TRUE(a.isCollisionAllowed("panda_link7", "panda_rightfinger"));  // one chain frame
  EXPECT_TRUE(a.isCollisionAllowed("panda_link0", "panda_link3"));        // never in contact
  EXPECT_TRUE(a.isCollisionAllowed("panda_link5", "panda_link7"));        // in contact mid-range
  EXPECT_FALSE(a.isCollisionAllowed("panda_link0", "panda_hand"));
  EXPECT_FALSE(a.isCollisionAllowed("panda_link1", "panda_link6"));
  // Without samples only the adjacent, same-frame and mid-range pairs are allowed.
  CollisionWorld bare(robot, CollisionSettings{.self_collision_samples = 0});
  EXPECT_TRUE(bare.isCollisionAllowed("panda_link5", "panda_link7"));
  EXPECT_FALSE(bare.isCollisionAllowed("panda_link0", "panda_link3"));
  // Pairs touching at the default configuration are allowed, so that configuration is always free.
  const std::vector<double> home(kHome.data(), kHome.data() + kHome.size());
  CollisionWorld at_home(robot, CollisionSettings{.self_collision_samples = 0, .default_configuration = home});
  EXPECT_TRUE(at_home.isValid(kHome));
  EXPECT_TRUE(at_home.contacts(kHome).empty());
}

TEST(CollisionPanda, AttachedCupHitsWhatTheBareArmMissesButNotItsGripper) {
  CollisionWorld world(RobotModel::builtin("panda"));
  const Pose cup_in_world = world.robot().toolPose(kHome) * at(0, 0, 0.1);
  // A ball just beyond the far rim of the cup, along the hand's z.
  world.addObstacle({"ball", sphere(0.02), cup_in_world * at(0, 0, 0.05 + 0.015)});
  EXPECT_TRUE(world.isValid(kHome));
  world.attach(cup());
  EXPECT_FALSE(world.isValid(kHome));
  const auto contacts = world.contacts(kHome);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0], (Contact{"cup", "ball"}));
  world.removeObstacle("ball");
  EXPECT_TRUE(world.isValid(kHome));  // the cup overlaps the fingers, which may touch it
  world.detach("cup");
  world.attach(cup({}));
  const auto gripper = world.contacts(kHome);
  EXPECT_FALSE(gripper.empty());
  for (const Contact& c : gripper) {
    EXPECT_EQ(c.second, "cup");
    EXPECT_NE(std::find(kGripper.begin(), kGripper.end(), c.first), kGripper.end()) << c.first;
  }
}

TEST(CollisionPanda, MotionThroughABoxIsCaughtAndItsEndsAreFree) {
  CollisionWorld world(RobotModel::builtin("panda"));
  // Turning the base joint from -1 to 1 sweeps the hand through x > 0, y = 0.
  const Eigen::VectorXd q0 = vec({-1, -0.785, 0, -2.356, 0, 1.571, 0.785}),
                        q1 = vec({1, -0.785, 0, -2.356, 0, 1.571, 0.785});
  const Eigen::Vector3d hand = world.robot().linkPose(kHome, "panda_hand").translation();
  world.addObstacle({"box", box(0.1, 0.1, 0.1), at(hand.x(), 0, hand.z())});
  ASSERT_TRUE(world.isValid(q0));
  ASSERT_TRUE(world.isValid(q1));
  EXPECT_FALSE(world.isMotionValid(q0, q1, 0.05));
  EXPECT_TRUE(world.isMotionValid(q0, q1, 5.0));
}

TEST(CollisionPanda, JointLimitsAreChecked) {
  CollisionWorld world(RobotModel::builtin("panda"));
  Eigen::VectorXd q = kHome;
  q[3] = 0.1;  // joint 4 must stay <= 0
  EXPECT_FALSE(world.isValid(q));
  EXPECT_FALSE(world.isMotionValid(kHome, q, 0.05));
}

TEST(CollisionPanda, CopiesAreIndependent) {
  CollisionWorld world(RobotModel::builtin("panda"));
  CollisionWorld copy = world;
  const Eigen::Vector3d hand = world.robot().linkPose(kHome, "panda_hand").translation();
  copy.addObstacle({"ball", sphere(0.05), at(hand.x(), hand.y(), hand.z())});
  EXPECT_FALSE(copy.isValid(kHome));
  EXPECT_TRUE(world.isValid(kHome));
  EXPECT_TRUE(world.obstacles().empty());
}

// --- large scenes ---------------------------------------------------------------------------

TEST(CollisionScale, ObstacleCountIsBoundedAndAFullWorldStillAnswers) {
  // Building a full world must take one pass over its obstacles: compiling the checks on every
  // addition made this loop take hours.
  CollisionWorld world(RobotModel::builtin("panda"), CollisionSettings{.self_collision_samples = 0});
  for (int i = 0; i < kMaxObstacles; ++i) {
    // A row of small spheres far behind the robot, and a ball on its hand.
    const Pose where = i == 0 ? world.robot().linkPose(kHome, "panda_hand") : at(-5.0 - 0.01 * i, 0, 0);
    world.addObstacle({"o" + std::to_string(i), sphere(i == 0 ? 0.05 : 0.004), where});
  }
  EXPECT_EQ(world.obstacles().size(), static_cast<size_t>(kMaxObstacles));
  expectInvalidArgument([&] { world.addObstacle({"one_more", sphere(0.004), at(-2, 0, 0)}); },
                        "expected at most 100000 obstacles");
  EXPECT_FALSE(world.isValid(kHome));
  const auto contacts = world.contacts(kHome);
  ASSERT_FALSE(contacts.empty());
  for (const Contact& c : contacts) EXPECT_EQ(c.second, "o0");
  world.removeObstacle("o0");
  EXPECT_TRUE(world.isValid(kHome));
  world.addObstacle({"one_more", sphere(0.004), at(-2, 0, 0)});  // room again
}

TEST(CollisionScale, ChangesAfterAQueryAreSeenByTheNextQuery) {
  CollisionWorld world = twoLinkWorld();
  const Eigen::VectorXd q = vec({0, 0});
  EXPECT_TRUE(world.isValid(q));
  world.addObstacle({"ball", sphere(0.02), at(0.7, 0, 0.1)});  // on the forearm
  EXPECT_FALSE(world.isValid(q));
  world.allowCollision("fore", "ball");
  EXPECT_TRUE(world.isValid(q));
  world.disallowCollision("fore", "ball");
  EXPECT_FALSE(world.isValid(q));
  const CollisionWorld copy = world;  // copied before its first query after the change
  world.removeObstacle("ball");
  EXPECT_TRUE(world.isValid(q));
  EXPECT_FALSE(copy.isValid(q));
  world.addObstacle({"far", sphere(0.02), at(3, 0, 0)});
  world.addObstacle({"farther", sphere(0.02), at(4, 0, 0)});
  world.allowCollision("far", "farther");  // two obstacles: recorded, never tested
  EXPECT_TRUE(world.isCollisionAllowed("far", "farther"));
  EXPECT_FALSE(world.isCollisionAllowed("fore", "far"));
  EXPECT_TRUE(world.isValid(q));
}

TEST(CollisionScale, ConcurrentFirstQueriesAfterAChangeAgree) {
  CollisionWorld world(RobotModel::builtin("panda"));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::VectorXd lo = world.robot().lowerLimits(), hi = world.robot().upperLimits();
  std::vector<Eigen::VectorXd> qs(300, Eigen::VectorXd(7));
  for (auto& q : qs) {
    for (int j = 0; j < 7; ++j) q[j] = lo[j] + (hi[j] - lo[j]) * unit(rng);
  }
  for (int i = 0; i < 200; ++i) {
    world.addObstacle({"b" + std::to_string(i), box(0.1, 0.1, 0.1), at(-1 + 0.01 * i, 0.4, 0.1 + 0.004 * i)});
  }
  CollisionWorld reference_world = world;
  std::vector<char> expected;
  for (const auto& q : qs) expected.push_back(reference_world.isValid(q));
  std::vector<std::vector<char>> got(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (const auto& q : qs) got[t].push_back(world.isValid(q));
    });
  }
  for (auto& t : threads) t.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(got[t], expected);
  EXPECT_GT(std::count(expected.begin(), expected.end(), 0), 10);  // the boxes are in the way somewhere
}

// --- the fast checks against a slow reference ------------------------------------------------

std::pair<std::string, std::string> canonical(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

std::shared_ptr<fcl::CollisionGeometryd> referenceGeometry(const CollisionShape& s) {
  switch (s.type) {
    case CollisionShape::Type::Box:
      return std::make_shared<fcl::Boxd>(s.size[0], s.size[1], s.size[2]);
    case CollisionShape::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(s.size[0], s.size[1]);
    default:
      return std::make_shared<fcl::Sphered>(s.size[0]);
  }
}

struct ReferenceBody {
  std::string name;
  std::vector<std::pair<std::shared_ptr<fcl::CollisionGeometryd>, Pose>> shapes;
  bool moving = true;
};

/// Every body's shapes in the world at q, straight from RobotModel's link poses.
std::vector<ReferenceBody> referenceBodies(const CollisionWorld& world, const Eigen::VectorXd& q) {
  const RobotModel& robot = world.robot();
  std::vector<Pose> poses;
  robot.linkPoses(q, poses);
  std::vector<ReferenceBody> bodies;
  for (size_t i = 0; i < robot.links().size(); ++i) {
    ReferenceBody b{robot.links()[i].name, {}, true};
    for (const auto& s : robot.links()[i].shapes) b.shapes.emplace_back(referenceGeometry(s), poses[i] * s.origin);
    bodies.push_back(b);
  }
  for (const auto& a : world.attachedObjects()) {
    ReferenceBody b{a.name, {}, true};
    for (const auto& s : a.shapes) b.shapes.emplace_back(referenceGeometry(s), robot.toolPose(q) * s.origin);
    bodies.push_back(b);
  }
  for (const auto& o : world.obstacles()) {
    bodies.push_back({o.name, {{referenceGeometry(o.shape), o.pose * o.shape.origin}}, false});
  }
  return bodies;
}

/// All disallowed body pairs, every shape pair through FCL: (contacts as name pairs, min distance).
std::pair<std::set<std::pair<std::string, std::string>>, double> reference(const CollisionWorld& world,
                                                                           const Eigen::VectorXd& q) {
  const auto bodies = referenceBodies(world, q);
  std::set<std::pair<std::string, std::string>> contacts;
  double clearance = std::numeric_limits<double>::infinity();
  fcl::DistanceRequestd distance_request;
  distance_request.distance_tolerance = 1e-8;
  for (size_t i = 0; i < bodies.size(); ++i) {
    for (size_t j = i + 1; j < bodies.size(); ++j) {
      if (!bodies[i].moving && !bodies[j].moving) continue;
      if (world.isCollisionAllowed(bodies[i].name, bodies[j].name)) continue;
      for (const auto& [ga, pa] : bodies[i].shapes) {
        for (const auto& [gb, pb] : bodies[j].shapes) {
          fcl::CollisionResultd result;
          fcl::collide(ga.get(), pa, gb.get(), pb, fcl::CollisionRequestd(), result);
          if (result.isCollision()) contacts.insert(canonical(bodies[i].name, bodies[j].name));
          fcl::DistanceResultd distance;
          fcl::distance(ga.get(), pa, gb.get(), pb, distance_request, distance);
          clearance = std::min(clearance, result.isCollision() ? 0.0 : distance.min_distance);
        }
      }
    }
  }
  return {contacts, clearance};
}

std::pair<std::string, std::string> canonicalPair(const Contact& c) { return canonical(c.first, c.second); }

TEST(CollisionReference, CulledChecksAgreeWithEveryPairThroughFcl) {
  CollisionWorld world(RobotModel::builtin("panda"));
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  for (int i = 0; i < 15; ++i) {
    const double r = uniform(0.25, 0.8), angle = uniform(-M_PI, M_PI);
    Pose pose = at(r * std::cos(angle), r * std::sin(angle), uniform(0.0, 0.9));
    pose.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const CollisionShape shape = i % 3 == 0   ? box(uniform(0.05, 0.3), uniform(0.05, 0.3), uniform(0.05, 0.3))
                                 : i % 3 == 1 ? cylinder(uniform(0.03, 0.1), uniform(0.1, 0.3))
                                              : sphere(uniform(0.03, 0.1));
    world.addObstacle({"obstacle_" + std::to_string(i), shape, pose});
  }
  world.attach(cup());
  const Eigen::VectorXd lo = world.robot().lowerLimits(), hi = world.robot().upperLimits();
  int in_collision = 0, clear = 0;
  for (int k = 0; k < 400; ++k) {
    Eigen::VectorXd q(7);
    for (int j = 0; j < 7; ++j) q[j] = uniform(lo[j], hi[j]);
    const auto [expected, expected_clearance] = reference(world, q);
    std::set<std::pair<std::string, std::string>> got;
    for (const Contact& c : world.contacts(q)) EXPECT_TRUE(got.insert(canonicalPair(c)).second) << "listed twice";
    EXPECT_EQ(got, expected) << "at sample " << k;
    EXPECT_EQ(world.inCollision(q), !expected.empty());
    EXPECT_EQ(world.isValid(q), expected.empty());
    const double clearance = world.clearance(q);
    if (expected.empty()) {
      EXPECT_NEAR(clearance, expected_clearance, 1e-7) << "at sample " << k;
      ++clear;
    } else {
      EXPECT_LE(clearance, 0.0);
      ++in_collision;
    }
  }
  EXPECT_GT(in_collision, 40);  // both kinds of state were exercised
  EXPECT_GT(clear, 40);
}

TEST(CollisionReference, ConcurrentQueriesGiveTheSingleThreadedAnswers) {
  CollisionWorld world(RobotModel::builtin("panda"));
  world.attach(cup());
  world.addObstacle({"table", box(1.0, 1.0, 0.05), at(0.6, 0, 0.2)});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::VectorXd lo = world.robot().lowerLimits(), hi = world.robot().upperLimits();
  std::vector<Eigen::VectorXd> qs(2000, Eigen::VectorXd(7));
  for (auto& q : qs) {
    for (int j = 0; j < 7; ++j) q[j] = lo[j] + (hi[j] - lo[j]) * unit(rng);
  }
  std::vector<char> expected;
  std::vector<double> expected_clearance;
  for (const auto& q : qs) {
    expected.push_back(world.isValid(q));
    expected_clearance.push_back(world.clearance(q));
  }
  world.resetStats();
  std::vector<std::vector<char>> got(4);
  std::vector<std::vector<double>> got_clearance(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (const auto& q : qs) {
        got[t].push_back(world.isValid(q));
        got_clearance[t].push_back(world.clearance(q));
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int t = 0; t < 4; ++t) {
    EXPECT_EQ(got[t], expected);
    EXPECT_EQ(got_clearance[t], expected_clearance);
  }
  EXPECT_EQ(world.stats().states, 4u * 2u * qs.size());  // every state within the limits: checked and measured
}

}  // namespace
}  // namespace cmaplan
