#pragma once
// A complex motor action as a planning problem (Sobti et al., IROS 2021, section III): the robot
// holding its tool, the scene as a collision world and as DMP obstacle potentials, the DMP trained on
// the demonstration, the task space regions where DMPs start and end, and what the executed motion
// must do for the action to count (the delivery rule). Every planner takes one.

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cmaplan/collision/collision_world.hpp"
#include "cmaplan/dmp/cartesian_dmp.hpp"
#include "cmaplan/dmp/obstacle_potential.hpp"
#include "cmaplan/planning/task_space_region.hpp"
#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

/// What the executed part of a DMP motion (the poses of its IK trace, not the rollout) must do for
/// the action to be delivered: a motion that IK follows only part of the way, or that tilts the tool
/// where its content misses the target, is not a solution. Task data; every part is off by default.
struct DeliveryRule {
  /// The executed motion tilts the upright axis at least this far from the world's vertical [rad]
  /// (a pour that stops before it pours is rejected). 0: no requirement.
  double min_tilt = 0.0;
  /// The executed motion lifts `lift_point` (tool frame) to at least this world height [m] with the
  /// upright axis within `lift_max_tilt` of the vertical (a scoop carries its content up).
  /// -infinity: no requirement.
  double lift_height = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d lift_point = Eigen::Vector3d::Zero();
  double lift_max_tilt = 3.141592653589793;  ///< [rad]
  /// Before it lifts, the executed motion brings `dip_point` (tool frame) down to `dip_height` (world z)
  /// or below within `dip_radius` horizontally of `dip_centre` (world): a scoop goes under the content
  /// it carries up. -infinity: no requirement.
  double dip_height = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d dip_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d dip_centre = Eigen::Vector3d::Zero();
  double dip_radius = 0.0;  ///< [m]
  /// The dip counts once `dip_point` has moved this far horizontally while down there (a scoop drags
  /// under its content to gather it) [m]. 0: one pose down there is enough.
  double dip_length = 0.0;
  /// While the upright axis is tilted past the problem's spill_tilt, the content leaves over the
  /// target's opening: up to a quarter turn the lowest point of the rim (the lip), beyond it the rim's
  /// centre, lies within `opening_radius` of the vertical axis through `opening_centre` and above it.
  bool over_opening = false;
  Eigen::Vector3d rim_centre = Eigen::Vector3d::Zero();  ///< the centre of the tool's rim, tool frame
  double rim_radius = 0.0;                               ///< [m]
  Eigen::Vector3d opening_centre = Eigen::Vector3d::Zero();  ///< world: the centre of the target's rim
  double opening_radius = 0.0;                               ///< [m]
  /// Beyond a quarter turn the content rolls out along the upright axis and is thrown ahead of where
  /// it leaves: it leaves at the speed a rolling ball gains over `roll_length` down the tilted axis
  /// (v^2 = 10/7 g roll_length sin(tilt - pi/2)) and falls to the opening's height, landing within
  /// `landing_radius` of the target's axis (see contentLanding). Up to a quarter turn nothing is
  /// thrown and the landing point is the lip itself, so the lip must lie within both radii. 0: not
  /// checked.
  double roll_length = 0.0;     ///< [m]
  double landing_radius = 0.0;  ///< [m]
};

/// Where content leaving a tool at `pose` meets the horizontal plane of the rule's opening: the exit
/// point (the lip up to a quarter turn, then the rim's centre), thrown along the upright axis's
/// horizontal direction beyond a quarter turn when the rule has a roll_length, then falling freely.
Eigen::Vector3d contentLanding(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, const Pose& pose);

/// How far `dip_point` moves horizontally while at or below `dip_height` within `dip_radius` of
/// `dip_centre`, before the motion lifts (the lift counts once the dip is done) [m]: a scoop's drag
/// under its content. 0 for a rule without a dip.
double dipTravel(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, const std::vector<Pose>& poses);

/// Why an executed motion does not deliver: empty when it does.
std::string deliveryFailure(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, double spill_tilt,
                            const std::vector<Pose>& executed);

/// How many of `poses` a motion must execute, from the first, to meet the rule's requirements that
/// stay met once met (min_tilt, the dip, the lift); 0 when all of them never do. With nothing
/// required, 1. The over_opening and landing checks, which a later pose can fail, are deliveryFailure's.
size_t deliveryPrefix(const DeliveryRule& rule, const Eigen::Vector3d& upright_axis, const std::vector<Pose>& poses);

/// Throws std::invalid_argument naming the field when a rule's value is out of range.
void checkDeliveryRule(const DeliveryRule& rule);

/// Everything a complex motor action needs, in one place: the robot holding its tool, the scene,
/// the trained DMP and the task's regions.
struct MotorActionProblem {
  RobotModel robot;                              ///< the arm; its tool frame is the held object's frame
  CollisionWorld world;                          ///< obstacles and the held object attached
  ObstaclePotential potential;                   ///< the same obstacles as DMP isopotentials
  std::vector<Eigen::Vector3d> control_points;   ///< points of the held object, tool frame, repelled by obstacles
  CartesianDmp dmp;                              ///< trained on the demonstration
  TaskSpaceRegion transition_region;             ///< where DMPs start (the tool frame's pose)
  TaskSpaceRegion goal_region;                   ///< where DMPs end
  Eigen::VectorXd start;                         ///< the robot's start configuration
  Eigen::Vector3d upright_axis = Eigen::Vector3d::UnitZ();  ///< tool axis kept vertical while motion planning
  /// Content kept in a held container until it nears where it is poured: wherever a rollout's tool
  /// origin is farther than `spill_radius` horizontally from the rollout's goal, the tool's
  /// `upright_axis` may lean at most `spill_tilt` from the world's vertical. pi (the default) leaves
  /// rollouts free.
  double spill_radius = 0.0;      ///< [m]
  double spill_tilt = 3.141592653589793;  ///< [rad]
  /// Where the demonstration ends short of its target, horizontally along its approach [m]: each
  /// sampled goal (drawn around the target's axis) moves this far back toward the transition, as a
  /// pour ends with the cup's mouth over the near side of the bowl and the stream reaching its middle.
  double goal_approach_offset = 0.0;
  /// The tool axis that points along the action (a scoop's handle-to-tip axis), or zero. When set,
  /// each sampled transition pose is turned about the vertical through its origin so that this axis
  /// points horizontally toward the goal region's frame origin (the target), and each sampled goal so
  /// that it points along the approach from the transition, its orientation otherwise the region's
  /// sample. When zero, goals turn by the horizontal lean of `upright_axis` and keep the transition's
  /// spin about that axis (a cup is symmetric about it).
  Eigen::Vector3d heading_axis = Eigen::Vector3d::Zero();
  /// Where the demonstration ends to the left of its approach, horizontally [m]: each sampled goal
  /// moves this far across the approach too (a sideways pour ends beside the target).
  double goal_lateral_offset = 0.0;
  /// The demonstration's final lean relative to its approach (the angle about the vertical from the
  /// approach direction to the horizontal part of upright_axis) [rad]: 0 for a tool that leans
  /// along its approach (a forward pour), pi / 2 for one that leans to the left of it.
  double goal_lean_angle = 0.0;
  DeliveryRule delivery;  ///< what the executed motion must do (see DeliveryRule)
  /// The same world with the obstacles grown by the clearance that the planned motion keeps from
  /// them (an executing arm follows its plan only so closely), or none: the tree, its shortcuts and
  /// its smoothing check their states in it, except near the start and the transitions (see
  /// HybridPlannerSettings::clearance_release), which only `world` must clear. A state it clears
  /// must be one that `world` clears (its obstacles contain `world`'s). The DMP part is not held to it.
  std::optional<CollisionWorld> clearance_world;
  /// The same world with the obstacles grown by the clearance that a transition's traced DMP motion
  /// keeps from them, away from its transition (TransitionSamplerSettings::trace_clearance), or none:
  /// the trace then need only clear `world`. A state it clears must be one that `world` clears.
  std::optional<CollisionWorld> trace_clearance_world;
};

/// Throws std::invalid_argument naming the field when a problem is inconsistent: an untrained DMP, a
/// start of the wrong size, a zero upright or heading axis, spill or offset values out of range, a bad
/// delivery rule. Every planner calls it before it starts.
void checkProblem(const MotorActionProblem& problem);

}  // namespace cmaplan
