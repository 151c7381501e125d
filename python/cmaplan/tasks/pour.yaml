# cmaplan task, format version 2: SI units (metres, kilograms), radians.
#
# Pouring 50 steel beads from a cup into a bowl (Sobti et al., IROS 2021, section V-A). The
# demonstration is recorded in the bowl's frame (origin at the centre of its base, z up) with the
# tool frame at the centre of the cup's opening (see cmaplan/data/README.md).
version: 2
name: pour
demonstration: pour

tool:
  name: cup
  vessel: {radius: 0.035, height: 0.10, wall: 0.004}   # body frame: centre of the base, z out of the mouth
  frame: {xyz: [0.0, 0.0, 0.10], rpy: [0.0, 0.0, 0.0]}  # the demonstration's tool frame: the rim centre
  # The cup in the robot's grasp frame (the tool centre point between the fingertips, z the approach
  # axis, y the closing axis): a side grasp with the hand horizontal, the fingers closing across the
  # cup 0.07 m above its base (the frame's x axis points down the cup's axis).
  grasp: {xyz: [0.07, 0.0, 0.0016], rpy: [0.0, -1.5707963267948966, 0.0]}
  mass: 0.15
  spin: [-3.141592653589793, 3.141592653589793]          # symmetric about its axis: grasped from any side
  start_height: 0.0                                      # standing on the table
  control_points:                                        # repelled by obstacles (rim frame); the hand is added
    - [0.0, 0.0, -0.05]                                  # the cup's body
    - [0.035, 0.0, 0.0]                                  # its rim, both sides
    - [-0.035, 0.0, 0.0]

target:
  name: bowl
  vessel: {radius: 0.08, height: 0.07, wall: 0.005}
  mass: 0.4
  clearance: 0.005                 # kept between the robot (and the cup) and the bowl while planning

upright_axis: [0.0, 0.0, 1.0]      # the cup's axis

# Transition poses of the rim centre: upright near the bowl, not over it.
transition:
  coordinates: cylindrical
  bounds:
    radius: [0.15, 0.40]
    azimuth: [-3.141592653589793, 3.141592653589793]
    z: [0.15, 0.40]
    roll: [-0.10, 0.10]
    pitch: [-0.10, 0.10]
    yaw: [-3.141592653589793, 3.141592653589793]

# DMP goals: the demonstration's final pose over the bowl, in any direction about its axis.
goal:
  position_tolerance: [0.03, 0.03, 0.03]
  angle_tolerance: [0.15, 0.15]

constraint: {type: upright, tolerance: 0.04}

# Beads stay in the cup until it nears the bowl: farther than the bowl's radius + 2 cm from the
# goal, the cup leans at most 45 degrees.
spill: {tilt: 0.7853981633974483, radius: 0.10}

# Solved means poured: the executed motion tilts the cup nine tenths of the way from the spill tilt to
# the demonstration's largest tilt, and the beads leave over the bowl's opening. They leave the lip
# moving toward the bowl: plans whose lip came 0.9 cm beyond the bowl's rim poured 50 of 50 beads.
delivery: {over_opening: true, margin: 0.02}

content:
  count: 50
  radius: 0.006
  density: 7850.0                  # steel
  friction: 0.4
  rolling_friction: 0.0005
  restitution: 0.5
  start: in_tool

success: {measure: in_target, min_beads: 45}
