#include "cmaplan/planning/transition_sampler.hpp"

#include <algorithm>
#include <cmath>

#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

IkSettings transitionIkSettings(const TransitionSamplerSettings& s, std::uint64_t seed) {
  IkSettings ik;
  ik.timeout = 0;  // count-bounded: the same seed gives the same candidates on any machine
  ik.max_restarts = s.ik_restarts;
  ik.seed = seed;
  return ik;
}

void checkSettings(const TransitionSamplerSettings& s) {
  require(s.ik_restarts >= 0 && s.ik_restarts <= kMaxIkRestarts,
          "TransitionSamplerSettings.ik_restarts: expected 0 to " + std::to_string(kMaxIkRestarts) + ", got " +
              std::to_string(s.ik_restarts));
  require(s.reach_candidates >= 1, "TransitionSamplerSettings.reach_candidates: expected >= 1");
  require(s.trace_resolution > 0, "TransitionSamplerSettings.trace_resolution: expected > 0");
  require(s.trace_stride >= 1, "TransitionSamplerSettings.trace_stride: expected >= 1");
  require(s.relax_after >= 1, "TransitionSamplerSettings.relax_after: expected >= 1");
  require(s.relax_position >= 0 && s.relax_angle >= 0, "TransitionSamplerSettings: expected non-negative relax steps");
  require(s.goal_position_tolerance > 0, "TransitionSamplerSettings.goal_position_tolerance: expected > 0 m");
  require(s.goal_angle_tolerance > 0, "TransitionSamplerSettings.goal_angle_tolerance: expected > 0 rad");
  checkScoreSettings(s.score);
}

/// The angle about the vertical that turns the horizontal part of `axis` (world frame) onto the
/// horizontal direction `toward`; 0 when either is (nearly) vertical or zero.
double turnToward(const Eigen::Vector3d& axis, const Eigen::Vector2d& toward) {
  if (axis.head<2>().norm() <= 1e-6 || toward.norm() <= 1e-6) return 0.0;
  return std::atan2(toward.y(), toward.x()) - std::atan2(axis.y(), axis.x());
}

/// `pose` turned about the vertical through its origin by `angle`.
Pose turnedAboutVertical(const Pose& pose, double angle) {
  Pose out = pose;
  out.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose.linear();
  return out;
}

/// `pose` moved `offset` back along the horizontal direction `approach` and `lateral` to its left
/// (unmoved when it has none).
void moveBack(Pose& pose, const Eigen::Vector2d& approach, double offset, double lateral) {
  if (approach.norm() <= 1e-6) return;
  const Eigen::Vector2d along = approach.normalized();
  pose.translation().head<2>() += -offset * along + lateral * Eigen::Vector2d(-along.y(), along.x());
}

/// `direction` turned by `angle` about the vertical.
Eigen::Vector2d turned(const Eigen::Vector2d& direction, double angle) {
  return Eigen::Rotation2Dd(angle) * direction;
}

/// `goal` turned about the world's vertical through its origin so that the horizontal part of the
/// held object's axis points along the horizontal direction from `start` to `goal` turned by the
/// problem's goal_lean_angle; its spin about that axis is then taken from `start` (the minimal
/// rotation tilting the start's axis onto the goal's), because a spin the demonstration never made
/// would make the DMP tilt the object early. Then moved back and across that direction as the
/// demonstration ends.
Pose alignedGoal(const Pose& start, const Pose& goal, const MotorActionProblem& problem) {
  const Eigen::Vector3d& axis = problem.upright_axis;
  const Eigen::Vector2d approach = (goal.translation() - start.translation()).head<2>();
  Eigen::Vector3d a = goal.linear() * axis;
  a = Eigen::AngleAxisd(turnToward(a, turned(approach, problem.goal_lean_angle)), Eigen::Vector3d::UnitZ()) * a;
  Pose out = goal;
  moveBack(out, approach, problem.goal_approach_offset, problem.goal_lateral_offset);
  const Eigen::Vector3d a_start = start.linear() * axis;
  out.linear() = (Eigen::Quaterniond::FromTwoVectors(a_start, a) * Eigen::Quaterniond(start.linear()))
                     .normalized()
                     .toRotationMatrix();
  return out;
}

/// `goal` turned about the vertical so that the tool's heading axis points along the horizontal
/// direction from `start` to `goal`, then moved back and across that direction as the
/// demonstration ends.
Pose headedGoal(const Pose& start, const Pose& goal, const MotorActionProblem& problem) {
  const Eigen::Vector2d approach = (goal.translation() - start.translation()).head<2>();
  Pose out = turnedAboutVertical(goal, turnToward(goal.linear() * problem.heading_axis, approach));
  moveBack(out, approach, problem.goal_approach_offset, problem.goal_lateral_offset);
  return out;
}

double tiltOf(const Pose& pose, const Eigen::Vector3d& axis) {
  return std::acos(std::clamp((pose.linear() * axis).z(), -1.0, 1.0));
}

std::string degrees(double radians) { return std::to_string(static_cast<int>(std::lround(radians * 180.0 / M_PI))); }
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
}

std::string deliveryFailure(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, double spill_tilt,
                            const std::vector<Pose>& executed) {
  const Eigen::Vector3d axis = upright_axis.normalized();
  double max_tilt = 0.0;
  bool lifted = !std::isfinite(rule.lift_height);
  for (size_t i = 0; i < executed.size(); ++i) {
    const Pose& pose = executed[i];
    const double tilt = tiltOf(pose, axis);
    max_tilt = std::max(max_tilt, tilt);
    if (!lifted && (pose * rule.lift_point).z() >= rule.lift_height && tilt <= rule.lift_max_tilt) lifted = true;
    if (!rule.over_opening || tilt <= spill_tilt) continue;
    // Up to a quarter turn the content leaves over the rim's lowest point; inverted, through the mouth.
    Eigen::Vector3d exit = pose * rule.rim_centre;
    if (tilt < M_PI / 2) {
      const Eigen::Vector3d a = pose.linear() * axis;
      const Eigen::Vector3d down = -(Eigen::Vector3d::UnitZ() - a.z() * a);
      if (down.norm() > 1e-9) exit += rule.rim_radius * down.normalized();
    }
    const double off_axis = (exit - rule.opening_centre).head<2>().norm();
    if (off_axis > rule.opening_radius || exit.z() < rule.opening_centre.z()) {
      return "the executed motion tilts the tool " + degrees(tilt) + " degrees with its content leaving " +
             centimetres(off_axis) + " cm from the target's axis (its opening: " + centimetres(rule.opening_radius) +
             " cm), at traced sample " + std::to_string(i) + " of " + std::to_string(executed.size());
    }
  }
  if (max_tilt < rule.min_tilt) {
    return "the executed motion tilts the tool at most " + degrees(max_tilt) + " degrees; the action needs " +
           degrees(rule.min_tilt) + " (IK followed the rollout only " + std::to_string(executed.size()) +
           " samples)";
  }
  if (!lifted) {
    return "the executed motion never lifts the tool to " + centimetres(rule.lift_height) +
           " cm within " + degrees(rule.lift_max_tilt) + " degrees of level";
  }
  return {};
}

TransitionSampler::TransitionSampler(const MotorActionProblem& problem, const TransitionSamplerSettings& settings,
                                     std::uint64_t seed)
    : problem_(problem),
      settings_(settings),
      rng_(seed),
      ik_(problem.robot, transitionIkSettings(settings, seed ^ 0x9e3779b97f4a7c15ULL)),
      region_(problem.transition_region),
      dmp_(problem.dmp) {
  checkSettings(settings);
  checkDeliveryRule(problem.delivery);
  require(problem.dmp.trained(), "TransitionSampler: the problem's DMP is not trained (call imitate first)");
  template_ = problem.dmp.templateRollout();
}

CandidateOutcome TransitionSampler::sample(TransitionCandidate& out) {
  ++stats_.draws;
  const Pose tip_from_tool = problem_.robot.options().tool.inverse();
  const Eigen::Vector3d base = problem_.robot.options().base_pose.translation();
  const bool headed = !problem_.heading_axis.isZero();
  const Eigen::Vector3d target = problem_.goal_region.T0_w().translation();
  // A headed tool faces the target from wherever it starts.
  const auto draw = [&] {
    const Pose pose = region_.sample(rng_);
    if (!headed) return pose;
    const Eigen::Vector2d toward = (target - pose.translation()).head<2>();
    return turnedAboutVertical(pose, turnToward(pose.linear() * problem_.heading_axis, toward));
  };
  Pose pose = draw();
  double nearest = ((pose * tip_from_tool).translation() - base).norm();
  for (int k = 1; k < settings_.reach_candidates; ++k) {
    const Pose candidate = draw();
    const double d = ((candidate * tip_from_tool).translation() - base).norm();
    if (d < nearest) {
      nearest = d;
      pose = candidate;
    }
  }
  IkResult ik = ik_.solve(pose, problem_.start);
  if (ik.success && project_ && !project_(ik.q)) ik.success = false;
  CandidateOutcome outcome;
  if (!ik.success) {
    ++stats_.no_ik;
    outcome = CandidateOutcome::NoIk;
  } else if (!problem_.world.isValid(ik.q)) {
    ++stats_.start_invalid;
    outcome = CandidateOutcome::StartInCollision;
  } else {
    Pose goal = problem_.goal_region.sample(rng_);
    if (settings_.align_goal_yaw) {
      const Pose start = problem_.robot.toolPose(ik.q);
      goal = headed ? headedGoal(start, goal, problem_) : alignedGoal(start, goal, problem_);
    }
    outcome = evaluate(ik.q, goal, out);
  }
  // The paper relaxes the region when valid sampling keeps failing, so that exploration goes on.
  if (outcome == CandidateOutcome::NoIk || outcome == CandidateOutcome::StartInCollision) {
    if (++failures_since_success_ >= settings_.relax_after && stats_.relaxations < settings_.max_relaxations) {
      Vector6d step;
      step << Eigen::Vector3d::Constant(settings_.relax_position), Eigen::Vector3d::Constant(settings_.relax_angle);
      region_ = region_.relaxed(step);
      ++stats_.relaxations;
      failures_since_success_ = 0;
    }
  } else {
    failures_since_success_ = 0;
  }
  return outcome;
}

bool TransitionSampler::spills(const std::vector<Pose>& rollout, const Pose& goal) const {
  if (problem_.spill_tilt >= M_PI) return false;
  const Eigen::Vector3d axis = problem_.upright_axis.normalized();  // in the tool frame
  const double min_cos = std::cos(problem_.spill_tilt);
  for (const Pose& pose : rollout) {
    const double horizontal = (pose.translation() - goal.translation()).head<2>().norm();
    if (horizontal > problem_.spill_radius && (pose.linear() * axis).z() < min_cos) return true;
  }
  return false;
}

CandidateOutcome TransitionSampler::evaluate(const Eigen::VectorXd& q, const Pose& goal, TransitionCandidate& out,
                                            bool complete) {
  const Pose start = problem_.robot.toolPose(q);
  dmp_.configure(start, goal);
  dmp_.rollout(&problem_.potential, problem_.control_points, rollout_);

  std::vector<Pose> poses;
  std::vector<double> times;
  const size_t n = rollout_.size();
  for (size_t i = 1; i < n; i += settings_.trace_stride) {
    poses.push_back(rollout_.poses[i]);
    times.push_back(rollout_.times[i]);
  }
  // The loop took samples 1, 1 + stride, ...: the last one unless n - 2 is a multiple of the stride.
  if (n > 1 && (n - 2) % settings_.trace_stride != 0) {
    poses.push_back(rollout_.poses[n - 1]);
    times.push_back(rollout_.times[n - 1]);
  }
  out = TransitionCandidate{};
  out.q = q;
  out.goal = goal;
  const bool spilling = spills(rollout_.poses, goal);
  if (spilling && !complete) {
    ++stats_.spills;
    return CandidateOutcome::Spills;
  }
  // A rollout that does not deliver even where IK would follow all of it is rejected before its
  // trace (the executed motion is a part of it, checked again below).
  if (!complete) {
    const std::string failure = deliveryFailure(problem_.delivery, problem_.upright_axis, problem_.spill_tilt, poses);
    if (!failure.empty()) {
      out.undelivered = failure;
      ++stats_.undelivered;
      return CandidateOutcome::Undelivered;
    }
  }
  const IkTrace trace = ik_.trace(poses, q, settings_.trace);

  out.times.push_back(0.0);
  out.poses.push_back(start);
  out.trace.push_back(q);
  for (int i = 0; i < trace.traced; ++i) {
    out.times.push_back(times[i]);
    out.poses.push_back(poses[i]);
    out.trace.push_back(trace.path[i]);
  }
  out.score = scoreRollout(out.poses, goal, template_.poses, dmp_.demonstrationGoal(), trace, settings_.score);
  // IsValid of Algorithm 2: the motion the robot would execute, with the held object, collision-free.
  for (size_t i = 1; i < out.trace.size(); ++i) {
    if (!problem_.world.isMotionValid(out.trace[i - 1], out.trace[i], settings_.trace_resolution)) {
      out.score.accepted = false;
      ++stats_.rollout_invalid;
      return CandidateOutcome::RolloutInvalid;
    }
  }
  if (spilling) {
    out.score.accepted = false;
    ++stats_.spills;
    return CandidateOutcome::Spills;
  }
  const Pose& end = rollout_.poses.back();
  const double position_error = (end.translation() - goal.translation()).norm();
  const double angle_error = Eigen::AngleAxisd(end.linear().transpose() * goal.linear()).angle();
  if (position_error > settings_.goal_position_tolerance || angle_error > settings_.goal_angle_tolerance) {
    out.score.accepted = false;
    ++stats_.goal_missed;
    return CandidateOutcome::GoalMissed;
  }
  // Solved means delivered: judge the motion that will be executed, the IK trace, not the rollout.
  std::vector<Pose> executed;
  executed.reserve(out.trace.size());
  for (const Eigen::VectorXd& qi : out.trace) executed.push_back(problem_.robot.toolPose(qi));
  out.undelivered = deliveryFailure(problem_.delivery, problem_.upright_axis, problem_.spill_tilt, executed);
  if (!out.undelivered.empty() && !complete) {
    out.score.accepted = false;
    ++stats_.undelivered;
    return CandidateOutcome::Undelivered;
  }
  if (!out.score.accepted) {
    ++stats_.below_threshold;
    return CandidateOutcome::BelowThreshold;
  }
  out.id = next_id_++;
  ++stats_.accepted;
  return CandidateOutcome::Accepted;
}

}  // namespace cmaplan
