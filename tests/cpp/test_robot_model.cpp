#include <gtest/gtest.h>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "cmaplan/errors.hpp"
#include "cmaplan/robot/ik.hpp"
#include "cmaplan/robot/robot_model.hpp"
#include "robot/kdl_chain.hpp"
#include "robot/sin_cos.hpp"

namespace cmaplan {
namespace {

class BuiltinRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinRobot, LoadsASevenJointChainWithLimits) {
  const RobotModel robot = RobotModel::builtin(GetParam());
  EXPECT_EQ(robot.dof(), 7);
  EXPECT_TRUE((robot.lowerLimits().array() < robot.upperLimits().array()).all());
  EXPECT_TRUE((robot.velocityLimits().array() > 0).all());
}

TEST_P(BuiltinRobot, ForwardKinematicsMatchesKdl) {
  const RobotModel robot = RobotModel::builtin(GetParam());
  const KDL::Chain chain = detail::toKdlChain(robot);
  KDL::ChainFkSolverPos_recursive fk(chain);
  IkSolver sampler(robot, IkSettings{.seed = 7});
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = sampler.randomConfiguration();
    KDL::JntArray jq(robot.dof());
    for (int i = 0; i < robot.dof(); ++i) jq(i) = q[i];
    KDL::Frame frame;
    ASSERT_GE(fk.JntToCart(jq, frame), 0);
    const Pose kdl = detail::fromKdl(frame);
    const Pose ours = robot.toolPose(q);
    EXPECT_LT((kdl.matrix() - ours.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST_P(BuiltinRobot, JacobianMatchesFiniteDifferences) {
  const RobotModel robot = RobotModel::builtin(GetParam());
  IkSolver sampler(robot, IkSettings{.seed = 11});
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = sampler.randomConfiguration();
    const Jacobian jac = robot.jacobian(q);
    const Pose p0 = robot.toolPose(q);
    for (int i = 0; i < robot.dof(); ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Pose pp = robot.toolPose(qp), pm = robot.toolPose(qm);
      const Eigen::Vector3d v = (pp.translation() - pm.translation()) / (2 * h);
      const Eigen::AngleAxisd rot(pp.linear() * pm.linear().transpose());
      const Eigen::Vector3d w = rot.axis() * rot.angle() / (2 * h);
      EXPECT_LT((jac.col(i).head<3>() - v).norm(), 1e-6) << "joint " << i;
      EXPECT_LT((jac.col(i).tail<3>() - w).norm(), 1e-6) << "joint " << i;
    }
    (void)p0;
  }
}

TEST_P(BuiltinRobot, LinkPosesEndAtTheTipAndStartAtTheBase) {
  const RobotModel robot = RobotModel::builtin(GetParam());
  IkSolver sampler(robot, IkSettings{.seed = 5});
  const Eigen::VectorXd q = sampler.randomConfiguration();
  std::vector<Pose> poses;
  robot.linkPoses(q, poses);
  ASSERT_EQ(poses.size(), robot.links().size());
  const Pose tip = robot.linkPose(q, robot.options().tip_link);
  EXPECT_LT((tip.matrix() - robot.toolPose(q).matrix()).cwiseAbs().maxCoeff(), 1e-12);  // tool is identity
  const Pose base = robot.linkPose(q, robot.options().base_link);
  EXPECT_LT((base.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Robots, BuiltinRobot, ::testing::Values("panda", "kuka_iiwa"));

TEST(RobotModel, ToolAndBasePoseCompose) {
  const RobotModel robot = RobotModel::builtin("panda");
  Pose tool = Pose::Identity();
  tool.translation() << 0.0, 0.0, 0.1;
  tool.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Pose base = Pose::Identity();
  base.translation() << 0.5, -0.2, 0.7;
  base.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const RobotModel moved = robot.withTool(tool).withBasePose(base);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.2);
  const Pose expected = base * robot.toolPose(q) * tool;
  EXPECT_LT((moved.toolPose(q).matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RobotModel, EveryConfigurationKeepsTheTipInsideTheReachSphere) {
  for (const std::string name : {"panda", "kuka_iiwa"}) {
    const RobotModel robot = RobotModel::builtin(name).withBasePose(Pose(Eigen::Translation3d(0.3, -0.2, 0.1)));
    const auto [centre, radius] = robot.reachSphere();
    EXPECT_NEAR(centre.x(), 0.3, 1e-12);
    std::mt19937_64 rng(7);
    double farthest = 0;
    for (int i = 0; i < 2000; ++i) {
      Eigen::VectorXd q(robot.dof());
      for (int j = 0; j < robot.dof(); ++j) {
        q[j] = std::uniform_real_distribution<double>(robot.lowerLimits()[j], robot.upperLimits()[j])(rng);
      }
      std::vector<Pose> frames;
      robot.chainFrames(q, frames);
      const double d = ((frames.back() * robot.tipOffset()).translation() - centre).norm();
      farthest = std::max(farthest, d);
    }
    EXPECT_LE(farthest, radius + 1e-9) << name;
    EXPECT_GT(farthest, 0.8 * radius) << name;  // a bound, but not a loose one
  }
}

TEST(RobotModel, PandaHasPublishedAccelerationLimits) {
  const RobotModel robot = RobotModel::builtin("panda");
  EXPECT_DOUBLE_EQ(robot.accelerationLimits()[0], 15.0);
  EXPECT_DOUBLE_EQ(robot.accelerationLimits()[1], 7.5);
}

TEST(RobotModel, RejectsMalformedUrdf) {
  RobotModelOptions options{.base_link = "a", .tip_link = "b"};
  EXPECT_THROW(RobotModel::fromUrdfString("<robot name='x'><link name='a'>", options), std::invalid_argument);
  EXPECT_THROW(RobotModel::fromUrdfString("not xml at all", options), std::invalid_argument);
}

TEST(RobotModel, RejectsUnknownLinksWithTheirNames) {
  const std::string& urdf = RobotModel::builtinUrdf("panda");
  try {
    RobotModel::fromUrdfString(urdf, {.base_link = "panda_link0", .tip_link = "panda_link99"});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("panda_link99"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("panda_link7"), std::string::npos);  // lists what exists
  }
  EXPECT_THROW(RobotModel::fromUrdfString(urdf, {.base_link = "nope", .tip_link = "panda_hand"}),
               std::invalid_argument);
  // The tip must be below the base.
  EXPECT_THROW(RobotModel::fromUrdfString(urdf, {.base_link = "panda_link5", .tip_link = "panda_link2"}),
               std::invalid_argument);
}

// A one-joint arm with a finger off the chain, held at the point of its range nearest zero.
std::string armWithFinger(const std::string& finger_axis, const std::string& finger_limits) {
  return R"(<robot name="r">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <link name="arm"/>
  <joint name="finger_joint" type="revolute">
    <parent link="arm"/><child link="finger"/><axis xyz=")" +
         finger_axis + R"("/>
    <limit )" + finger_limits +
         R"( velocity="1" effort="1"/>
  </joint>
  <link name="finger"/>
</robot>)";
}

TEST(RobotModel, JointsOffTheChainNeedOrderedLimitsAndAnAxis) {
  const RobotModelOptions options{.base_link = "base", .tip_link = "arm"};
  const RobotModel fine = RobotModel::fromUrdfString(armWithFinger("1 0 0", R"(lower="0.5" upper="1")"), options);
  const Pose finger = fine.linkPose(Eigen::VectorXd::Zero(1), "finger");
  EXPECT_NEAR(Eigen::AngleAxisd(finger.linear()).angle(), 0.5, 1e-12);  // held at its lower limit
  // An inverted range was handed to std::clamp (undefined); a zero axis scaled the finger's frame.
  try {
    RobotModel::fromUrdfString(armWithFinger("1 0 0", R"(lower="1" upper="-1")"), options);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'finger_joint' has lower limit 1.000000 above upper limit -1.000000"),
              std::string::npos)
        << e.what();
  }
  try {
    RobotModel::fromUrdfString(armWithFinger("0 0 0", R"(lower="0.5" upper="1")"), options);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'finger_joint' has a zero axis"), std::string::npos) << e.what();
  }
}

std::string cyclicUrdf(const std::string& j2_parent, const std::string& j2_child) {
  return R"(<robot name="r">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="arm"/>
  <joint name="j2" type="revolute"><parent link=")" +
         j2_parent + R"("/><child link=")" + j2_child + R"("/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="loose"/>
</robot>)";
}

TEST(RobotModel, RejectsJointsThatFormACycle) {
  // urdfdom takes "loose" (no parent) as the root and accepts base -> arm -> base; walking the
  // links below the base never ended.
  try {
    RobotModel::fromUrdfString(cyclicUrdf("arm", "base"), {.base_link = "base", .tip_link = "arm"});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the joints form a cycle through link 'base'"), std::string::npos)
        << e.what();
  }
  // The cycle between the tip and the base: the walk up from the tip never reached the base.
  try {
    RobotModel::fromUrdfString(cyclicUrdf("arm", "base"), {.base_link = "loose", .tip_link = "arm"});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the joints form a cycle through link"), std::string::npos) << e.what();
  }
}

TEST(RobotModel, MissingFileIsFileNotFound) {
  EXPECT_THROW(RobotModel::fromUrdfFile("/nonexistent/robot.urdf", {.base_link = "a", .tip_link = "b"}),
               FileNotFound);
}

TEST(RobotModel, RejectsBadConfigurations) {
  const RobotModel robot = RobotModel::builtin("panda");
  EXPECT_THROW(robot.checkConfiguration(Eigen::VectorXd::Zero(6)), std::invalid_argument);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[3] = std::nan("");
  EXPECT_THROW(robot.checkConfiguration(q), std::invalid_argument);
  EXPECT_THROW(robot.linkIndex("no_such_link"), std::invalid_argument);
}

TEST(RobotModel, RejectsWrongAccelerationLimitCount) {
  const std::string& urdf = RobotModel::builtinUrdf("panda");
  EXPECT_THROW(RobotModel::fromUrdfString(
                   urdf, {.base_link = "panda_link0", .tip_link = "panda_hand", .acceleration_limits = {1.0, 2.0}}),
               std::invalid_argument);
}

TEST(SinCos, AgreesWithTheCLibraryToTheLastBits) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> joint(-20.0, 20.0), wide(-detail::kSinCosRange,
                                                                   detail::kSinCosRange);
  std::vector<double> angles = {0.0, -0.0, M_PI / 4, -M_PI / 4, M_PI / 2, M_PI, -M_PI, 1.5 * M_PI, 2 * M_PI, 1e-300};
  for (int i = 0; i < 200000; ++i) angles.push_back(joint(rng));
  for (int i = 0; i < 20000; ++i) angles.push_back(wide(rng));
  double worst = 0.0;
  for (const double x : angles) {
    double s, c;
    detail::sinCos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LE(worst, 2.3e-16);  // one unit in the last place of 1
  double s, c;
  detail::sinCos(std::nan(""), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  detail::sinCos(1e300, s, c);  // beyond the range: the C library's
  EXPECT_EQ(s, std::sin(1e300));
  EXPECT_EQ(c, std::cos(1e300));
}

}  // namespace
}  // namespace cmaplan
