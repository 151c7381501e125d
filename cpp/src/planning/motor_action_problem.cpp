// The problem's checks and its delivery rule.

#include "cmaplan/planning/motor_action_problem.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

double tiltOf(const Pose& pose, const Eigen::Vector3d& axis) {
  return std::acos(std::clamp((pose.linear() * axis).z(), -1.0, 1.0));
}

std::string degrees(double radians) { return std::to_string(static_cast<int>(std::lround(radians * 180.0 / M_PI))); }
std::string millimetres(double metres) {
  return std::to_string(static_cast<int>(std::lround(metres * 1000.0)));
}
std::string centimetres(double metres) {
  return std::to_string(static_cast<int>(std::lround(metres * 100.0)));
}

}  // namespace

void checkDeliveryRule(const DeliveryRule& r) {
  require(std::isfinite(r.min_tilt) && r.min_tilt >= 0 && r.min_tilt <= M_PI,
          "DeliveryRule.min_tilt: expected an angle in [0, pi] rad, got " + std::to_string(r.min_tilt));
  require(!std::isnan(r.lift_height) && r.lift_height < std::numeric_limits<double>::infinity(),
          "DeliveryRule.lift_height: expected a finite height or -infinity, got " + std::to_string(r.lift_height));
  require(r.lift_max_tilt > 0 && r.lift_max_tilt <= M_PI,
          "DeliveryRule.lift_max_tilt: expected an angle in (0, pi] rad, got " + std::to_string(r.lift_max_tilt));
  require(r.lift_point.allFinite() && r.rim_centre.allFinite() && r.opening_centre.allFinite(),
          "DeliveryRule: expected finite points");
  require(std::isfinite(r.rim_radius) && r.rim_radius >= 0,
          "DeliveryRule.rim_radius: expected >= 0 m, got " + std::to_string(r.rim_radius));
  require(!r.over_opening || (std::isfinite(r.opening_radius) && r.opening_radius > 0),
          "DeliveryRule.opening_radius: expected > 0 m, got " + std::to_string(r.opening_radius));
  require(!std::isnan(r.dip_height) && r.dip_height < std::numeric_limits<double>::infinity(),
          "DeliveryRule.dip_height: expected a finite height or -infinity, got " + std::to_string(r.dip_height));
  require(r.dip_point.allFinite() && r.dip_centre.allFinite(), "DeliveryRule: expected finite dip points");
  require(std::isfinite(r.dip_length) && r.dip_length >= 0,
          "DeliveryRule.dip_length: expected >= 0 m, got " + std::to_string(r.dip_length));
  require(!std::isfinite(r.dip_height) || (std::isfinite(r.dip_radius) && r.dip_radius > 0),
          "DeliveryRule.dip_radius: expected > 0 m with a dip_height, got " + std::to_string(r.dip_radius));
  require(std::isfinite(r.roll_length) && r.roll_length >= 0,
          "DeliveryRule.roll_length: expected >= 0 m, got " + std::to_string(r.roll_length));
  require(r.roll_length == 0 || (std::isfinite(r.landing_radius) && r.landing_radius > 0),
          "DeliveryRule.landing_radius: expected > 0 m with a roll_length, got " + std::to_string(r.landing_radius));
}

namespace {

// Where the content leaves the tool: up to a quarter turn the rim's lowest point; inverted, the mouth.
Eigen::Vector3d exitPoint(const DeliveryRule& rule, const Eigen::Vector3d& a, double tilt, const Pose& pose) {
  Eigen::Vector3d exit = pose * rule.rim_centre;
  if (tilt < M_PI / 2) {
    const Eigen::Vector3d down = -(Eigen::Vector3d::UnitZ() - a.z() * a);
    if (down.norm() > 1e-9) exit += rule.rim_radius * down.normalized();
  }
  return exit;
}

constexpr double kGravity = 9.81;  // [m/s^2]

// Where content leaving at `exit` (the upright axis `a` in the world, tilted `tilt`) lands.
Eigen::Vector3d landingFrom(const DeliveryRule& rule, const Eigen::Vector3d& a, double tilt, Eigen::Vector3d landing) {
  const double drop = landing.z() - rule.opening_centre.z();
  const double incline = tilt - M_PI / 2;  // how far the axis points below the horizontal
  if (rule.roll_length <= 0 || incline <= 0 || drop <= 0) return landing;
  // Rolling without slipping down the axis: v^2 = 2 g L sin(incline) / (1 + 2/5).
  const double speed = std::sqrt(10.0 / 7.0 * kGravity * rule.roll_length * std::sin(incline));
  const double ahead = speed * std::cos(incline);  // horizontal, along the axis's lean
  const double down = speed * std::sin(incline);   // vertical, downward
  const double fall = (-down + std::sqrt(down * down + 2 * kGravity * drop)) / kGravity;
  const Eigen::Vector2d lean = a.head<2>().norm() > 1e-9 ? Eigen::Vector2d(a.head<2>().normalized()) : Eigen::Vector2d::Zero();
  landing.head<2>() += ahead * fall * lean;
  landing.z() = rule.opening_centre.z();
  return landing;
}

}  // namespace

Eigen::Vector3d contentLanding(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, const Pose& pose) {
  const Eigen::Vector3d a = pose.linear() * upright_axis.normalized();
  const double tilt = std::acos(std::clamp(a.z(), -1.0, 1.0));
  return landingFrom(rule, a, tilt, exitPoint(rule, a, tilt, pose));
}

namespace {

/// What a motion has done toward the rule's requirements that stay met once met, pose by pose.
struct DeliveryProgress {
  DeliveryProgress(const DeliveryRule& r, const Eigen::Vector3d& upright_axis)
      : rule(r),
        axis(upright_axis.normalized()),
        lifted(!std::isfinite(r.lift_height)),
        dipped(!std::isfinite(r.dip_height)) {}

  /// Takes in the next pose; returns its tilt.
  double observe(const Pose& pose) {
    const double tilt = tiltOf(pose, axis);
    max_tilt = std::max(max_tilt, tilt);
    if (!dipped) {
      const Eigen::Vector3d p = pose * rule.dip_point;
      const bool over = (p - rule.dip_centre).head<2>().norm() <= rule.dip_radius;
      if (over) lowest_dip = std::min(lowest_dip, p.z());
      const bool under = over && p.z() <= rule.dip_height;
      if (under && last_under) dip_travel += (p - *last_under).head<2>().norm();
      last_under = under ? std::optional<Eigen::Vector3d>(p) : std::nullopt;
      ever_under = ever_under || under;
      dipped = under && dip_travel >= rule.dip_length;
    }
    // A lift counts once the dip is done (a scoop raised before it went under its content carries none).
    if (!lifted && dipped && lifts(pose, tilt)) lifted = true;
    return tilt;
  }
  bool lifts(const Pose& pose, double tilt) const {
    return (pose * rule.lift_point).z() >= rule.lift_height && tilt <= rule.lift_max_tilt;
  }
  bool done() const { return max_tilt >= rule.min_tilt && dipped && lifted; }

  const DeliveryRule& rule;
  Eigen::Vector3d axis;
  double max_tilt = 0.0;
  bool lifted, dipped;
  double lowest_dip = std::numeric_limits<double>::infinity();  // of dip_point, over the dip's disc
  double dip_travel = 0.0;  // of dip_point while under the dip's height over its disc, until dipped
  bool ever_under = false;
  std::optional<Eigen::Vector3d> last_under;  // dip_point at the previous pose, if it was down there
};

}  // namespace

size_t deliveryPrefix(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, const std::vector<Pose>& poses) {
  DeliveryProgress progress(rule, upright_axis);
  for (size_t i = 0; i < poses.size(); ++i) {
    progress.observe(poses[i]);
    if (progress.done()) return i + 1;
  }
  return 0;
}

double dipTravel(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, const std::vector<Pose>& poses) {
  if (!std::isfinite(rule.dip_height)) return 0.0;
  DeliveryRule unbounded = rule;  // the whole drag, not only the length that makes it count
  unbounded.dip_length = std::numeric_limits<double>::infinity();
  DeliveryProgress progress(unbounded, upright_axis);
  for (const Pose& pose : poses) {
    const double tilt = progress.observe(pose);
    if (progress.ever_under && progress.lifts(pose, tilt)) break;  // the drag ends where the motion lifts
  }
  return progress.dip_travel;
}

std::string deliveryFailure(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, double spill_tilt,
                            const std::vector<Pose>& executed) {
  DeliveryProgress progress(rule, upright_axis);
  const Eigen::Vector3d& axis = progress.axis;
  for (size_t i = 0; i < executed.size(); ++i) {
    const Pose& pose = executed[i];
    const double tilt = progress.observe(pose);
    if (!rule.over_opening || tilt <= spill_tilt) continue;
    const Eigen::Vector3d a = pose.linear() * axis;
    const Eigen::Vector3d exit = exitPoint(rule, a, tilt, pose);
    const double off_axis = (exit - rule.opening_centre).head<2>().norm();
    const std::string where = " at traced sample " + std::to_string(i) + " of " + std::to_string(executed.size());
    if (off_axis > rule.opening_radius || exit.z() < rule.opening_centre.z()) {
      return "the executed motion tilts the tool " + degrees(tilt) + " degrees with its content leaving " +
             centimetres(off_axis) + " cm from the target's axis (its opening: " + centimetres(rule.opening_radius) +
             " cm)," + where;
    }
    if (rule.roll_length > 0) {
      const double landing = (landingFrom(rule, a, tilt, exit) - rule.opening_centre).head<2>().norm();
      if (landing > rule.landing_radius) {
        return "the executed motion tilts the tool " + degrees(tilt) + " degrees with its content landing " +
               centimetres(landing) + " cm from the target's axis (thrown beyond its rim at " +
               centimetres(rule.landing_radius) + " cm)," + where;
      }
    }
  }
  const double max_tilt = progress.max_tilt;
  const bool dipped = progress.dipped, lifted = progress.lifted;
  const double lowest_dip = progress.lowest_dip;
  if (max_tilt < rule.min_tilt) {
    return "the executed motion tilts the tool at most " + degrees(max_tilt) + " degrees; the action needs " +
           degrees(rule.min_tilt) + " (IK followed the rollout only " + std::to_string(executed.size()) +
           " samples)";
  }
  if (!dipped && progress.ever_under) {
    return "the executed motion drags the tool " + millimetres(progress.dip_travel) +
           " mm under its content (at most " + millimetres(rule.dip_height) + " mm high within " +
           millimetres(rule.dip_radius) + " mm of its centre) before it lifts; the action needs " +
           millimetres(rule.dip_length) + " mm";
  }
  if (!dipped) {
    return "the executed motion never brings the tool down to " + millimetres(rule.dip_height) + " mm within " +
           millimetres(rule.dip_radius) + " mm of its content (" +
           (std::isfinite(lowest_dip) ? "lowest there: " + millimetres(lowest_dip) + " mm" : "it never passes over it") +
           ")";
  }
  if (!lifted) {
    return "the executed motion never lifts the tool to " + centimetres(rule.lift_height) +
           " cm within " + degrees(rule.lift_max_tilt) + " degrees of level";
  }
  return {};
}

void checkProblem(const MotorActionProblem& p) {
  require(p.dmp.trained(), "MotorActionProblem: the DMP is not trained (call imitate first)");
  p.robot.checkConfiguration(p.start, "MotorActionProblem.start");
  require(p.upright_axis.allFinite() && p.upright_axis.norm() > 1e-9,
          "MotorActionProblem.upright_axis: expected a finite non-zero vector");
  require(p.heading_axis.allFinite(), "MotorActionProblem.heading_axis: expected a finite vector (zero: none)");
  require(std::isfinite(p.spill_radius) && p.spill_radius >= 0,
          "MotorActionProblem.spill_radius: expected >= 0 m, got " + std::to_string(p.spill_radius));
  require(p.spill_tilt > 0 && p.spill_tilt <= M_PI,
          "MotorActionProblem.spill_tilt: expected an angle in (0, pi] rad, got " + std::to_string(p.spill_tilt));
  require(std::isfinite(p.goal_approach_offset),
          "MotorActionProblem.goal_approach_offset: expected a finite distance, got " +
              std::to_string(p.goal_approach_offset));
  require(std::isfinite(p.goal_lateral_offset) && std::isfinite(p.goal_lean_angle),
          "MotorActionProblem.goal_lateral_offset, goal_lean_angle: expected finite values");
  for (const Eigen::Vector3d& c : p.control_points) {
    require(c.allFinite(), "MotorActionProblem.control_points: expected finite points, got NaN or infinity");
  }
  checkDeliveryRule(p.delivery);
  for (const auto& [grown, name] : {std::pair{&p.clearance_world, "clearance_world"},
                                    std::pair{&p.trace_clearance_world, "trace_clearance_world"}}) {
    if (!*grown) continue;
    const RobotModel& other = (*grown)->robot();
    require(other.name() == p.robot.name() && other.dof() == p.robot.dof(),
            std::string("MotorActionProblem.") + name + ": expected a world of the problem's robot '" + p.robot.name() +
                "', got one of '" + other.name() + "'");
  }
}

}  // namespace cmaplan
