#pragma once
// An independent check of a planned joint trajectory against the collision world and the robot's
// limits, whatever planner produced it: the last line of defence before a trajectory is executed.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmaplan/collision/collision_world.hpp"
#include "cmaplan/planning/trajectory.hpp"

namespace cmaplan {

struct ValidationSettings {
  double resolution = 0.01;       ///< joint-space step [rad or m] of the edge checks (max-norm)
  double max_joint_step = 0.3;    ///< largest allowed |q_{k+1,i} - q_{k,i}| between consecutive samples
  bool check_limits = true;       ///< joint position limits on every sample and edge
  double velocity_tolerance = 1.05;      ///< allowed overshoot factor over the velocity limits (>= 1)
  double acceleration_tolerance = 1.05;  ///< allowed overshoot factor over the acceleration limits (>= 1)
  /// Finite-difference velocity and acceleration (trajectory.hpp conventions, rest at both ends)
  /// against effectiveLimits(robot) times the tolerances.
  bool check_dynamics = true;
  /// Samples [upright_begin, upright_end) where the tool's upright_axis must stay vertical (within
  /// upright_tolerance of the world's +z); an empty range checks nothing.
  int upright_begin = 0, upright_end = 0;
  Eigen::Vector3d upright_axis = Eigen::Vector3d::UnitZ();  ///< in the tool frame; normalised
  double upright_tolerance = 0.1;                           ///< [rad]
  int max_problems = 20;  ///< problems listed in the report (all are counted)
};

struct ValidationReport {
  bool valid = true;
  /// The first max_problems problems, each naming where and what, e.g.
  /// "sample 41: in collision (panda_hand - cereal_box)", "edge 12-13: in collision at 40%
  /// (panda_link5 - shelf)", "edge 7-8: joint panda_joint2 velocity 2.9 rad/s exceeds 2.175",
  /// "sample 30: tool tilted 0.21 rad from vertical (tolerance 0.1)".
  std::vector<std::string> problems;
  int problem_count = 0;  ///< all problems found, listed or not

  /// "valid" or the problems, one a line, with "... and N more" when the list was capped.
  std::string summary() const;
};

/// Throws std::invalid_argument for a resolution or max_joint_step that is not finite and > 0,
/// tolerances below 1, a negative or reversed upright range, a zero or non-finite upright axis, a
/// negative upright tolerance or max_problems < 1.
void checkValidationSettings(const ValidationSettings& settings);

/// Checks, in this order, and collects every problem:
/// 1. the trajectory's shape: at least one sample, as many times as positions, robot.dof() finite
///    values per sample, finite strictly increasing times (when these fail, nothing else is checked,
///    since the other checks would not mean anything);
/// 2. every sample: within the joint limits (when check_limits) and collision-free (the world's
///    contacts are named);
/// 3. every edge between two valid samples: CollisionWorld::isMotionValid at the resolution (the
///    first blocked step is located and named);
/// 4. every edge: no joint moves more than max_joint_step;
/// 5. dynamics (when check_dynamics): interval velocities and sample accelerations;
/// 6. the upright constraint on its sample range.
/// Bad trajectories are reported, never thrown; bad settings (checkValidationSettings, or an upright
/// range past the trajectory's end) throw std::invalid_argument.
ValidationReport validateTrajectory(const CollisionWorld& world, const JointTrajectory& trajectory,
                                    const ValidationSettings& settings = {});

}  // namespace cmaplan
