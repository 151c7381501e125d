#include "cmaplan/planning/validator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>

#include "cmaplan/collision/segment.hpp"
#include "cmaplan/errors.hpp"

namespace cmaplan {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string edgeName(size_t k) { return "edge " + std::to_string(k) + "-" + std::to_string(k + 1); }
std::string sampleName(size_t k) { return "sample " + std::to_string(k); }

class Problems {
 public:
  explicit Problems(int cap) : cap_(cap) {}
  void add(const std::string& where, const std::string& what) {
    ++report_.problem_count;
    report_.valid = false;
    if (static_cast<int>(report_.problems.size()) < cap_) report_.problems.push_back(where + ": " + what);
  }
  bool any() const { return report_.problem_count > 0; }
  ValidationReport take() { return std::move(report_); }

 private:
  int cap_;
  ValidationReport report_;
};

const char* unit(const ChainJoint& joint) { return joint.type == JointType::Prismatic ? "m" : "rad"; }

std::string contactList(const std::vector<Contact>& contacts) {
  std::string out;
  for (const Contact& c : contacts) out += (out.empty() ? "" : ", ") + c.first + " - " + c.second;
  return out;
}

// Shape checks: when these fail nothing else is meaningful.
void checkShape(const RobotModel& robot, const JointTrajectory& tr, Problems& problems) {
  if (tr.times.empty() || tr.positions.empty()) {
    problems.add("trajectory", "expected at least one sample, got " + std::to_string(tr.times.size()) + " times and " +
                                   std::to_string(tr.positions.size()) + " positions");
    return;
  }
  if (tr.times.size() != tr.positions.size()) {
    problems.add("trajectory", "expected as many times as positions, got " + std::to_string(tr.times.size()) +
                                   " times and " + std::to_string(tr.positions.size()) + " positions");
  }
  const size_t n = std::min(tr.times.size(), tr.positions.size());
  for (size_t k = 0; k < n; ++k) {
    const Eigen::VectorXd& q = tr.positions[k];
    if (q.size() != robot.dof()) {
      problems.add(sampleName(k), "expected " + std::to_string(robot.dof()) + " joint values, got " + std::to_string(q.size()));
    } else if (!q.allFinite()) {
      problems.add(sampleName(k), "position is not finite (NaN or infinity)");
    }
    if (!std::isfinite(tr.times[k])) {
      problems.add(sampleName(k), "time " + num(tr.times[k]) + " is not finite");
    } else if (k > 0 && std::isfinite(tr.times[k - 1]) && !(tr.times[k] > tr.times[k - 1])) {
      problems.add(sampleName(k), "time " + num(tr.times[k]) + " does not increase after " + num(tr.times[k - 1]));
    }
  }
}

// Why q is invalid, or nothing when it is valid.
std::optional<std::string> stateProblem(const CollisionWorld& world, const Eigen::VectorXd& q, bool check_limits) {
  const RobotModel& robot = world.robot();
  const bool ok = check_limits ? world.isValid(q) : !world.inCollision(q);
  if (ok) return std::nullopt;
  std::string what;
  if (check_limits) {
    const auto& joints = robot.joints();
    for (int i = 0; i < robot.dof(); ++i) {
      if (q[i] < joints[i].lower || q[i] > joints[i].upper) {
        what += (what.empty() ? "" : "; ") + std::string("joint ") + joints[i].name + " at " + num(q[i]) + " " +
                unit(joints[i]) + " beyond its limits [" + num(joints[i].lower) + ", " + num(joints[i].upper) + "]";
      }
    }
  }
  const std::vector<Contact> contacts = world.contacts(q);
  if (!contacts.empty()) what += (what.empty() ? "" : "; ") + std::string("in collision (") + contactList(contacts) + ")";
  return what.empty() ? std::string("invalid") : what;
}

void checkSamples(const CollisionWorld& world, const JointTrajectory& tr, const ValidationSettings& s,
                  std::vector<bool>& valid, Problems& problems) {
  valid.assign(tr.size(), true);
  for (size_t k = 0; k < tr.size(); ++k) {
    if (const auto what = stateProblem(world, tr.positions[k], s.check_limits)) {
      valid[k] = false;
      problems.add(sampleName(k), *what);
    }
  }
}

// The same discretisation as CollisionWorld::isMotionValid; the first blocked step is named.
void checkEdges(const CollisionWorld& world, const JointTrajectory& tr, const ValidationSettings& s,
                const std::vector<bool>& valid, Problems& problems) {
  for (size_t k = 0; k + 1 < tr.size(); ++k) {
    if (!valid[k] || !valid[k + 1]) continue;
    const Eigen::VectorXd& q0 = tr.positions[k];
    const Eigen::VectorXd& q1 = tr.positions[k + 1];
    if (segmentStepsNeeded(q0, q1, s.resolution) > kMaxSegmentSteps) {
      problems.add(edgeName(k), "too long to check at resolution " + num(s.resolution) + " (over 1e7 steps)");
      continue;
    }
    if (s.check_limits && world.isMotionValid(q0, q1, s.resolution)) continue;
    // The ends are states, checked (and named) on their own.
    const long steps = segmentSteps(q0, q1, s.resolution);
    std::optional<std::string> what;
    const auto blocked = [&](const Eigen::VectorXd& q) {
      what = stateProblem(world, q, s.check_limits);
      return what.has_value();
    };
    const long i = firstSegmentStep(q0, q1, steps, blocked, 1, steps - 1);
    if (i > 0) {
      const double f = static_cast<double>(i) / static_cast<double>(steps);
      problems.add(edgeName(k), *what + " at " + std::to_string(static_cast<int>(std::lround(100 * f))) + "%");
    }
  }
}

void checkJumps(const RobotModel& robot, const JointTrajectory& tr, const ValidationSettings& s, Problems& problems) {
  for (size_t k = 0; k + 1 < tr.size(); ++k) {
    Eigen::Index i = 0;
    const double jump = (tr.positions[k + 1] - tr.positions[k]).cwiseAbs().maxCoeff(&i);
    if (jump > s.max_joint_step) {
      const ChainJoint& joint = robot.joints()[i];
      problems.add(edgeName(k), "joint " + joint.name + " jumps " + num(jump) + " " + unit(joint) + " (max " +
                                    num(s.max_joint_step) + ")");
    }
  }
}

// The joint with the largest |value_i| / limit_i, when that ratio exceeds `tolerance`.
std::optional<Eigen::Index> worstOver(const Eigen::VectorXd& value, const Eigen::VectorXd& limit, double tolerance) {
  Eigen::Index i = 0;
  const double ratio = value.cwiseAbs().cwiseQuotient(limit).maxCoeff(&i);
  if (ratio > tolerance) return i;
  return std::nullopt;
}

void checkDynamics(const RobotModel& robot, const JointTrajectory& tr, const ValidationSettings& s, Problems& problems) {
  const JointLimits limits = effectiveLimits(robot);
  const auto& joints = robot.joints();
  const std::vector<Eigen::VectorXd> v = velocities(tr);
  for (size_t k = 0; k < v.size(); ++k) {
    if (const auto i = worstOver(v[k], limits.velocity, s.velocity_tolerance)) {
      problems.add(edgeName(k), "joint " + joints[*i].name + " velocity " + num(std::abs(v[k][*i])) + " " +
                                    unit(joints[*i]) + "/s exceeds " + num(limits.velocity[*i]));
    }
  }
  const std::vector<Eigen::VectorXd> a = accelerations(tr);
  for (size_t k = 0; k < a.size(); ++k) {
    if (const auto i = worstOver(a[k], limits.acceleration, s.acceleration_tolerance)) {
      const std::string note = k == 0 ? " (starting from rest)" : k + 1 == a.size() ? " (stopping at rest)" : "";
      problems.add(sampleName(k), "joint " + joints[*i].name + " acceleration " + num(std::abs(a[k][*i])) + " " +
                                      unit(joints[*i]) + "/s^2 exceeds " + num(limits.acceleration[*i]) + note);
    }
  }
}

void checkUpright(const RobotModel& robot, const JointTrajectory& tr, const ValidationSettings& s, Problems& problems) {
  const Eigen::Vector3d axis = s.upright_axis.normalized();
  for (int k = s.upright_begin; k < s.upright_end; ++k) {
    const Eigen::Vector3d world_axis = robot.toolPose(tr.positions[k]).linear() * axis;
    const double tilt = std::acos(std::clamp(world_axis.z(), -1.0, 1.0));
    if (tilt > s.upright_tolerance) {
      problems.add(sampleName(k), "tool tilted " + num(tilt) + " rad from vertical (tolerance " +
                                      num(s.upright_tolerance) + ")");
    }
  }
}

}  // namespace

std::string ValidationReport::summary() const {
  if (valid) return "valid";
  std::string out;
  for (const std::string& p : problems) out += (out.empty() ? "" : "\n") + p;
  const int more = problem_count - static_cast<int>(problems.size());
  if (more > 0) out += "\n... and " + std::to_string(more) + " more";
  return out;
}

void checkValidationSettings(const ValidationSettings& s) {
  require(std::isfinite(s.resolution) && s.resolution > 0,
          "ValidationSettings.resolution: expected a finite joint step > 0, got " + num(s.resolution));
  require(std::isfinite(s.max_joint_step) && s.max_joint_step > 0,
          "ValidationSettings.max_joint_step: expected a finite joint step > 0, got " + num(s.max_joint_step));
  require(s.velocity_tolerance >= 1 && std::isfinite(s.velocity_tolerance),
          "ValidationSettings.velocity_tolerance: expected a finite factor >= 1, got " + num(s.velocity_tolerance));
  require(s.acceleration_tolerance >= 1 && std::isfinite(s.acceleration_tolerance),
          "ValidationSettings.acceleration_tolerance: expected a finite factor >= 1, got " + num(s.acceleration_tolerance));
  require(s.upright_begin >= 0 && s.upright_begin <= s.upright_end,
          "ValidationSettings: expected 0 <= upright_begin <= upright_end, got [" + std::to_string(s.upright_begin) + ", " +
              std::to_string(s.upright_end) + ")");
  require(s.upright_axis.allFinite() && s.upright_axis.norm() > 1e-9,
          "ValidationSettings.upright_axis: expected a finite non-zero vector");
  require(s.upright_tolerance >= 0 && std::isfinite(s.upright_tolerance),
          "ValidationSettings.upright_tolerance: expected a finite angle >= 0 [rad], got " + num(s.upright_tolerance));
  require(s.max_problems >= 1, "ValidationSettings.max_problems: expected at least 1, got " + std::to_string(s.max_problems));
}

ValidationReport validateTrajectory(const CollisionWorld& world, const JointTrajectory& trajectory,
                                    const ValidationSettings& settings) {
  checkValidationSettings(settings);
  require(static_cast<size_t>(settings.upright_end) <= trajectory.positions.size(),
          "ValidationSettings.upright_end: expected at most the trajectory's " +
              std::to_string(trajectory.positions.size()) + " samples, got " + std::to_string(settings.upright_end));
  const RobotModel& robot = world.robot();
  Problems problems(settings.max_problems);
  checkShape(robot, trajectory, problems);
  if (problems.any()) return problems.take();

  std::vector<bool> valid;
  checkSamples(world, trajectory, settings, valid, problems);
  checkEdges(world, trajectory, settings, valid, problems);
  checkJumps(robot, trajectory, settings, problems);
  if (settings.check_dynamics) checkDynamics(robot, trajectory, settings, problems);
  checkUpright(robot, trajectory, settings, problems);
  return problems.take();
}

}  // namespace cmaplan
