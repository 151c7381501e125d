#pragma once
// Joint trajectories: timed samples of a joint path, the planner's output.
//
// Finite-difference conventions (shared by the time parameterisation, the retiming and the
// validator, so that what one produces the other checks exactly):
// - The trajectory moves linearly between samples (sample() interpolates linearly), so the joint
//   velocity on interval k, [t_k, t_{k+1}], is v_k = (q_{k+1} - q_k) / (t_{k+1} - t_k).
// - The acceleration at an interior sample k is the non-uniform second difference
//   a_k = 2 (v_k - v_{k-1}) / (t_{k+1} - t_{k-1}).
// - The trajectory starts and ends at rest: before t_0 and after t_{n-1} the velocity is zero, held
//   by a virtual interval of zero duration, so a_0 = 2 v_0 / (t_1 - t_0) and
//   a_{n-1} = -2 v_{n-2} / (t_{n-1} - t_{n-2}). Two trajectories that respect a bound A with these
//   end terms still respect it after concatenate(): the difference at the junction is at most the
//   sum of both end terms, each at most A times half its interval.

#include <Eigen/Core>
#include <vector>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

/// Timed joint-space samples; the motion between samples is linear. A plain aggregate: the free
/// functions below check it (checkTrajectory) before they rely on it.
struct JointTrajectory {
  std::vector<double> times;              ///< [s], strictly increasing
  std::vector<Eigen::VectorXd> positions; ///< one configuration per time

  size_t size() const { return times.size(); }
  bool empty() const { return times.empty(); }
  /// Last time minus first time [s]; 0 for fewer than two samples.
  double duration() const { return times.size() < 2 ? 0.0 : times.back() - times.front(); }
};

/// Throws std::invalid_argument unless the trajectory has at least one sample, as many times as
/// positions, `dof` finite values per position (any size when dof < 0) and strictly increasing
/// finite times. `what` names the trajectory in the message.
void checkTrajectory(const JointTrajectory& trajectory, int dof, const char* what = "trajectory");

/// Velocity on every interval (size() - 1 vectors), see the conventions above.
std::vector<Eigen::VectorXd> velocities(const JointTrajectory& trajectory);
/// Acceleration at every sample (size() vectors, rest before the first and after the last sample);
/// zero vectors for a single sample.
std::vector<Eigen::VectorXd> accelerations(const JointTrajectory& trajectory);
/// Position at time t by linear interpolation; held at the first (last) sample before (after) the
/// trajectory. Throws std::invalid_argument for a NaN time or an empty trajectory.
Eigen::VectorXd sample(const JointTrajectory& trajectory, double t);

/// How fast a time parameterisation may move. The robot's limits are multiplied by the scales.
struct TimingSettings {
  double velocity_scale = 1.0;      ///< fraction of the joint velocity limits, in (0, 1]
  double acceleration_scale = 1.0;  ///< fraction of the joint acceleration limits, in (0, 1]
  double resolution = 0.05;         ///< largest joint step [rad or m] between samples when densifying
};

/// Velocity used for a joint whose URDF gives none (0) [rad/s or m/s]: slow enough for any arm.
constexpr double kDefaultVelocityLimit = 1.0;
/// Acceleration used for a joint whose limit is unknown (0; URDF has no such field)
/// [rad/s^2 or m/s^2]: below the published limits of the common 7-DOF arms (Panda 7.5-20, iiwa).
constexpr double kDefaultAccelerationLimit = 5.0;

/// The limits a time parameterisation respects: the robot's limits with the defaults above where a
/// limit is unknown, times the settings' scales.
struct JointLimits {
  Eigen::VectorXd velocity;
  Eigen::VectorXd acceleration;
};
JointLimits effectiveLimits(const RobotModel& robot, double velocity_scale = 1.0, double acceleration_scale = 1.0);

/// Throws std::invalid_argument unless both scales are in (0, 1] and resolution > 0.
void checkTimingSettings(const TimingSettings& settings);

/// Rest-to-rest timing, time-optimal on the densified samples, of a piecewise-linear joint path through `waypoints` under the joint velocity and acceleration
/// limits (effectiveLimits). The path is densified so that no joint moves more than
/// settings.resolution between samples; consecutive duplicate waypoints are dropped; the result
/// passes through every waypoint. A single distinct waypoint gives a one-sample trajectory.
///
/// Method: the phase-plane idea of Bobrow, Dubowsky and Gibson (1985) and Kunz and Stilman,
/// "Time-optimal trajectory generation for path following with bounded acceleration and velocity"
/// (RSS 2012): the squared path speed is bounded by velocity limits and raised (lowered) as fast as
/// the acceleration limits allow in a forward (backward) pass; the minimum of both is the optimum.
/// Kunz and Stilman blend corners with circular arcs; here the corners of the piecewise-linear path
/// are kept and the speed through each vertex is capped so that the change of direction fits the
/// acceleration limits within one sample step (at a 180-degree reversal the robot nearly stops).
/// Everything is done on the discrete samples: the speeds are the greatest that satisfy sufficient
/// conditions (derived in trajectory.cpp) for the finite-difference conventions above, so the
/// output respects |v_ki| <= V_i and |a_ki| <= A_i, with a 1e-9 relative margin against rounding.
///
/// Throws std::invalid_argument for no waypoints, a wrong size, non-finite values or bad settings.
JointTrajectory timeParameterizePath(const RobotModel& robot, const std::vector<Eigen::VectorXd>& waypoints,
                                     const TimingSettings& settings = {});

/// Retimes a path that already has a timing (a DMP rollout traced by IK, whose timing carries the
/// motion's character): every interval keeps its duration where the limits allow and is stretched,
/// never shortened, where a velocity or acceleration limit would be exceeded; the slow-down reaches
/// only as far as the acceleration limits need to brake into it and speed up after it. The result
/// has the same positions in the same order, times strictly increasing from times[0], and respects
/// the limits with the finite-difference conventions above (the same discrete conditions as
/// timeParameterizePath).
///
/// Ends: the result starts and ends at rest. A DMP starts at rest, so its first intervals usually
/// stay as they are; a rollout cut before it has converged ends moving, and then its last intervals
/// are stretched so that the robot brakes to a stop on the last samples (the path is unchanged,
/// it only arrives later). Repeated positions (a robot standing still) keep their durations.
///
/// Throws std::invalid_argument for fewer than one sample, mismatched sizes, non-finite values,
/// times not strictly increasing, or bad settings (settings.resolution is not used).
JointTrajectory retimeTimedPath(const RobotModel& robot, const std::vector<double>& times,
                                const std::vector<Eigen::VectorXd>& positions, const TimingSettings& settings = {});

/// `a` followed by `b`: b's first position must equal a's last within 1e-9 (max-norm) and is
/// dropped; b's times are shifted so that it starts when a ends. Throws std::invalid_argument for
/// a mismatch, different dimensions or malformed trajectories. An empty side returns the other.
JointTrajectory concatenate(const JointTrajectory& a, const JointTrajectory& b);

}  // namespace cmaplan
