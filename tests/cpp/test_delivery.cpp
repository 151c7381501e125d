#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "cmaplan/planning/transition_sampler.hpp"

namespace cmaplan {
namespace {

// A cup whose tool frame is its rim centre (rim radius 3.5 cm), poured over a bowl of radius 8 cm
// standing at the origin (its rim 7 cm high).
DeliveryRule pourRule() {
  DeliveryRule rule;
  rule.min_tilt = 2.0;
  rule.over_opening = true;
  rule.rim_radius = 0.035;
  rule.opening_centre = Eigen::Vector3d(0, 0, 0.07);
  rule.opening_radius = 0.08;
  return rule;
}

// The rim centre at (x, 0, 0.23), the cup's axis tilted by `tilt` about +y (toward the bowl at +x).
Pose cupAt(double x, double tilt) {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x, 0, 0.23);
  return pose;
}

std::vector<Pose> pour(double x, double last_tilt) {
  std::vector<Pose> poses;
  for (double tilt = 0; tilt <= last_tilt + 1e-9; tilt += 0.05) poses.push_back(cupAt(x, tilt));
  return poses;
}

const double kSpill = M_PI / 4;

TEST(Delivery, APourOverTheBowlDelivers) {
  EXPECT_EQ(deliveryFailure(pourRule(), Eigen::Vector3d::UnitZ(), kSpill, pour(-0.06, 2.6)), "");
}

TEST(Delivery, APourThatStopsEarlyDoesNot) {
  const std::string why = deliveryFailure(pourRule(), Eigen::Vector3d::UnitZ(), kSpill, pour(-0.06, 1.5));
  EXPECT_NE(why.find("tilts the tool at most 86 degrees"), std::string::npos) << why;
}

TEST(Delivery, APourBesideTheBowlDoesNot) {
  const std::string why = deliveryFailure(pourRule(), Eigen::Vector3d::UnitZ(), kSpill, pour(-0.16, 2.6));
  EXPECT_NE(why.find("content leaving"), std::string::npos) << why;
}

TEST(Delivery, TheLipIsTheLowestRimPointUpToAQuarterTurnThenTheMouth) {
  DeliveryRule rule = pourRule();
  rule.min_tilt = 0;
  // At 60 degrees the lip is 3.5 cm cos(60) = 1.75 cm ahead of the rim centre: a centre 9 cm out has
  // its lip 7.25 cm out, inside the bowl.
  EXPECT_EQ(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), kSpill, {cupAt(-0.09, M_PI / 3)}), "");
  // Inverted, the content falls from the mouth: a centre 9 cm out misses.
  EXPECT_NE(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), kSpill, {cupAt(-0.09, 2.2)}), "");
  // Upright it never pours, wherever it is.
  EXPECT_EQ(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), kSpill, {cupAt(-0.50, 0.2)}), "");
}

TEST(Delivery, ContentPouredPastAQuarterTurnIsThrownAhead) {
  DeliveryRule rule = pourRule();
  rule.roll_length = 0.1;
  rule.landing_radius = 0.08;
  // At 120 degrees the axis points 30 degrees below the horizontal: rolled 10 cm the content leaves at
  // sqrt(10/7 g 0.1 sin 30) = 0.837 m/s and falls the 16 cm from the rim centre to the bowl's rim in
  // 0.143 s, landing 10.4 cm ahead along the lean (+x).
  const Eigen::Vector3d landing = contentLanding(rule, Eigen::Vector3d::UnitZ(), cupAt(-0.06, 2 * M_PI / 3));
  EXPECT_NEAR(landing.x(), -0.06 + 0.1036, 5e-4);
  EXPECT_NEAR(landing.y(), 0.0, 1e-12);
  EXPECT_NEAR(landing.z(), 0.07, 1e-12);
  // Up to a quarter turn nothing is thrown: the landing is the lip.
  const Pose upright_pour = cupAt(-0.06, M_PI / 3);
  EXPECT_NEAR(contentLanding(rule, Eigen::Vector3d::UnitZ(), upright_pour).x(), -0.06 + 0.035 * 0.5, 1e-9);
  // Over the bowl's centre the stream lands beyond its rim; without a roll length the same pour passes.
  rule.min_tilt = 0;
  const std::string why = deliveryFailure(rule, Eigen::Vector3d::UnitZ(), kSpill, {cupAt(0.0, 2 * M_PI / 3)});
  EXPECT_NE(why.find("content landing 10 cm"), std::string::npos) << why;
  EXPECT_EQ(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), kSpill, {cupAt(-0.06, 2 * M_PI / 3)}), "");
  rule.roll_length = 0;
  EXPECT_EQ(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), kSpill, {cupAt(0.0, 2 * M_PI / 3)}), "");
}

TEST(Delivery, ALiftMustReachItsHeightLevel) {
  DeliveryRule rule;
  rule.lift_height = 0.2;
  rule.lift_max_tilt = 0.35;
  Pose low = Pose::Identity(), high_tilted = Pose::Identity(), high = Pose::Identity();
  low.translation().z() = 0.1;
  high_tilted.translation().z() = 0.25;
  high_tilted.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()).toRotationMatrix();
  high.translation().z() = 0.25;
  EXPECT_NE(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), M_PI, {low, high_tilted}).find("never lifts"),
            std::string::npos);
  EXPECT_EQ(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), M_PI, {low, high}), "");
}

// Beans in a 4.5 cm patch on a plate at x = 0.5 m, their top at 2.6 cm; lifted at 20 cm.
DeliveryRule scoopRule() {
  DeliveryRule rule;
  rule.lift_height = 0.2;
  rule.dip_height = 0.026;  // the beans' top over a plate floor at 1.5 cm
  rule.dip_centre = Eigen::Vector3d(0.5, 0, 0.015);
  rule.dip_radius = 0.045;
  return rule;
}

Pose scoopAt(double x, double z) {
  Pose pose = Pose::Identity();
  pose.translation() = Eigen::Vector3d(x, 0, z);
  return pose;
}

TEST(Delivery, AScoopMustGoUnderItsContentBeforeItLifts) {
  DeliveryRule rule = scoopRule();
  rule.lift_max_tilt = 0.35;
  const auto at = scoopAt;
  const Pose over_beans = at(0.52, 0.022), above_beans = at(0.52, 0.045), beside = at(0.60, 0.01), up = at(0.5, 0.25);
  EXPECT_EQ(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), M_PI, {above_beans, over_beans, up}), "");
  // Skimming above the beans, or dipping beside them, carries none up.
  const std::string skim = deliveryFailure(rule, Eigen::Vector3d::UnitZ(), M_PI, {above_beans, up});
  EXPECT_NE(skim.find("never brings the tool down to 26 mm within 45 mm of its content (lowest there: 45 mm)"),
            std::string::npos)
      << skim;
  const std::string aside = deliveryFailure(rule, Eigen::Vector3d::UnitZ(), M_PI, {beside, at(0.7, 0.25)});
  EXPECT_NE(aside.find("it never passes over it"), std::string::npos) << aside;
  // A lift before the dip does not count: the motion must lift again after it.
  const std::string early = deliveryFailure(rule, Eigen::Vector3d::UnitZ(), M_PI, {up, over_beans});
  EXPECT_NE(early.find("never lifts"), std::string::npos) << early;
}

TEST(Delivery, AScoopMustDragItsLengthUnderItsContent) {
  DeliveryRule rule = scoopRule();
  const auto at = scoopAt;
  // Down at 0.47, 0.48, ..., 0.53 (6 cm under the beans' top), one sample above them, then up.
  std::vector<Pose> drag{at(0.40, 0.05)};
  for (int i = 0; i <= 6; ++i) drag.push_back(at(0.47 + 0.01 * i, 0.02));
  drag.push_back(at(0.54, 0.04));
  drag.push_back(at(0.55, 0.25));
  drag.push_back(at(0.30, 0.02));  // after the lift: not part of the drag
  EXPECT_NEAR(dipTravel(rule, Eigen::Vector3d::UnitZ(), drag), 0.06, 1e-12);
  rule.dip_length = 0.05;
  EXPECT_EQ(deliveryFailure(rule, Eigen::Vector3d::UnitZ(), M_PI, drag), "");
  EXPECT_EQ(deliveryPrefix(rule, Eigen::Vector3d::UnitZ(), drag), 10u);
  // Two short drags add up; a skim between them is not part of either.
  const std::vector<Pose> twice{at(0.47, 0.02), at(0.49, 0.02), at(0.50, 0.04),
                                at(0.51, 0.02), at(0.53, 0.02), at(0.55, 0.25)};
  EXPECT_NEAR(dipTravel(rule, Eigen::Vector3d::UnitZ(), twice), 0.04, 1e-12);
  const std::string short_drag = deliveryFailure(rule, Eigen::Vector3d::UnitZ(), M_PI, twice);
  EXPECT_NE(short_drag.find("drags the tool 40 mm under its content (at most 26 mm high within 45 mm of its "
                            "centre) before it lifts; the action needs 50 mm"),
            std::string::npos)
      << short_drag;
  EXPECT_EQ(deliveryPrefix(rule, Eigen::Vector3d::UnitZ(), twice), 0u);
  EXPECT_DOUBLE_EQ(dipTravel(DeliveryRule{}, Eigen::Vector3d::UnitZ(), drag), 0.0);  // no dip
}

TEST(Delivery, ThePrefixThatDeliversEndsWhereTheTiltIsReached) {
  const std::vector<Pose> poses = pour(-0.06, 2.6);  // tilts 0, 0.05, ...: 2.0 is reached at sample 40
  EXPECT_EQ(deliveryPrefix(pourRule(), Eigen::Vector3d::UnitZ(), poses), 41u);
  const std::vector<Pose> prefix(poses.begin(), poses.begin() + 41);
  EXPECT_EQ(deliveryFailure(pourRule(), Eigen::Vector3d::UnitZ(), kSpill, prefix), "");
  const std::vector<Pose> shorter(poses.begin(), poses.begin() + 40);
  EXPECT_NE(deliveryFailure(pourRule(), Eigen::Vector3d::UnitZ(), kSpill, shorter), "");
  EXPECT_EQ(deliveryPrefix(pourRule(), Eigen::Vector3d::UnitZ(), pour(-0.06, 1.5)), 0u);  // never tilts far enough
  EXPECT_EQ(deliveryPrefix(DeliveryRule{}, Eigen::Vector3d::UnitZ(), poses), 1u);         // nothing required
}

TEST(Delivery, TheScoopsPrefixEndsWithItsLiftAfterTheDip) {
  const DeliveryRule rule = scoopRule();
  const auto at = [](double z) { return scoopAt(0.5, z); };
  EXPECT_EQ(deliveryPrefix(rule, Eigen::Vector3d::UnitZ(), {at(0.25), at(0.02), at(0.1), at(0.25), at(0.3)}), 4u);
  EXPECT_EQ(deliveryPrefix(rule, Eigen::Vector3d::UnitZ(), {at(0.25), at(0.1)}), 0u);
}

TEST(Delivery, RulesOutOfRangeAreRefused) {
  DeliveryRule rule = pourRule();
  rule.opening_radius = 0;
  EXPECT_THROW(checkDeliveryRule(rule), std::invalid_argument);
  rule = pourRule();
  rule.min_tilt = 4.0;
  EXPECT_THROW(checkDeliveryRule(rule), std::invalid_argument);
  rule = pourRule();
  rule.roll_length = 0.1;  // and no landing radius
  EXPECT_THROW(checkDeliveryRule(rule), std::invalid_argument);
  rule.roll_length = -0.1;
  EXPECT_THROW(checkDeliveryRule(rule), std::invalid_argument);
  rule = pourRule();
  rule.dip_height = 0.02;  // and no dip radius
  EXPECT_THROW(checkDeliveryRule(rule), std::invalid_argument);
  rule = pourRule();
  rule.dip_length = -0.01;
  EXPECT_THROW(checkDeliveryRule(rule), std::invalid_argument);
  rule.dip_length = std::numeric_limits<double>::infinity();
  EXPECT_THROW(checkDeliveryRule(rule), std::invalid_argument);
  EXPECT_NO_THROW(checkDeliveryRule(DeliveryRule{}));
}

}  // namespace
}  // namespace cmaplan
