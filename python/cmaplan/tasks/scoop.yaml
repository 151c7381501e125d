# cmaplan task, format version 2: SI units (metres, kilograms), radians.
#
# Scooping dried beans from a plate (Sobti et al., IROS 2021, section V-B). The demonstration is
# recorded in the plate's frame (origin at the centre of its base on the table top, z up, x the drag
# direction) with the tool frame at the centre of the scoop's floor (see cmaplan/data/README.md).
version: 2
name: scoop
demonstration: scoop
# Heights matter above the plate, not relative to where the scoop starts: the forcing term turns about
# the vertical and stretches horizontally, its vertical part as demonstrated.
generalisation: z_rotation_horizontal_dilatation

tool:
  name: scoop
  # A kitchen scoop: an 8 cm x 6.2 cm tray open at the tip (a lip curled up 15 degrees), 2 cm deep,
  # and a handle rising 35 degrees to a horizontal grip 8.5 cm above the floor. Body frame: the centre
  # of the floor's top surface, x along the handle toward the tip, z the floor's normal.
  shapes:
    - {type: box, size: [0.070, 0.056, 0.0025], pose: {xyz: [-0.005, 0.0, -0.00125], rpy: [0.0, 0.0, 0.0]}}
    - {type: box, size: [0.012, 0.056, 0.0025], pose: {xyz: [0.036119, 0.0, 0.000346], rpy: [0.0, -0.2617993877991494, 0.0]}}
    - {type: box, size: [0.003, 0.062, 0.0225], pose: {xyz: [-0.0415, 0.0, 0.00875], rpy: [0.0, 0.0, 0.0]}}
    - {type: box, size: [0.073, 0.003, 0.0225], pose: {xyz: [-0.0065, 0.0295, 0.00875], rpy: [0.0, 0.0, 0.0]}}
    - {type: box, size: [0.073, 0.003, 0.0225], pose: {xyz: [-0.0065, -0.0295, 0.00875], rpy: [0.0, 0.0, 0.0]}}
    - {type: box, size: [0.119324, 0.016, 0.006], pose: {xyz: [-0.089415, 0.0, 0.0525], rpy: [0.0, 0.6108652381980153, 0.0]}}
    - {type: box, size: [0.070, 0.020, 0.010], pose: {xyz: [-0.17083, 0.0, 0.085], rpy: [0.0, 0.0, 0.0]}}
  holds: {type: box, size: [0.0816, 0.056, 0.031], pose: {xyz: [0.0008, 0.0, 0.0155], rpy: [0.0, 0.0, 0.0]}}
  # The scoop in the robot's grasp frame (the tool centre point between the fingertips, z the
  # approach axis, y the closing axis): the hand above the grip, its approach axis down, the fingers
  # closing across the grip.
  grasp: {xyz: [-0.17083, 0.0, 0.0816], rpy: [0.0, 3.141592653589793, 0.0]}
  grip: 0.020
  spin: [-0.35, 0.35]                                    # the scene's heading, give or take 20 degrees
  mass: 0.12
  start_height: 0.16                                     # held level, as the demonstration starts
  control_points:                                        # repelled by obstacles; the hand is added
    - [0.042, 0.0, 0.0]                                  # the tip
    - [-0.04, 0.03, 0.02]                                # the back corners
    - [-0.04, -0.03, 0.02]
    - [-0.17, 0.0, 0.085]                                # the grip

target:
  name: plate
  vessel: {radius: 0.12, height: 0.03, wall: 0.005, base: 0.015}
  mass: 0.6
  tool_contact: true                                     # the scoop drags through the plate
  clearance: 0.0                                         # the hand passes low over the rim as the scoop curls up

upright_axis: [0.0, 0.0, 1.0]      # the floor's normal: the scoop is level when it is vertical
heading_axis: [1.0, 0.0, 0.0]      # the scoop points toward the plate and drags along its approach

# Transition poses: level beside the plate at the demonstration's starting height, pointing at it.
transition:
  coordinates: cylindrical
  # Heights about the demonstration's start (0.16 m for the shipped one): the scoop's dip is replayed at
  # the demonstrated heights, and a start at another height would carry its offset into the dip.
  height_from_demonstration: true
  bounds:
    radius: [0.18, 0.30]
    azimuth: [-3.141592653589793, 3.141592653589793]
    z: [-0.005, 0.005]
    roll: [-0.05, 0.05]
    pitch: [-0.05, 0.05]
    yaw: [-3.141592653589793, 3.141592653589793]

# DMP goals: lifted level past the plate's centre, in any direction about its axis.
goal:
  position_tolerance: [0.01, 0.01, 0.005]
  angle_tolerance: [0.05, 0.05]

constraint: {type: upright, tolerance: 0.04}

# Solved means scooped: the executed motion drags the scoop's floor under the beans' top over their
# patch (a third of as far as the demonstration does, unless `drag` says how far), then carries the
# scoop, level, to the height success counts at.
delivery: {lift: true, dip: true}

content:
  count: 40
  radius: 0.0055
  density: 1300.0                  # dried beans
  friction: 0.6
  rolling_friction: 0.0017
  restitution: 0.2
  start: on_target
  patch_radius: 0.045

success: {measure: in_tool, min_beads: 5, min_height: 0.20}
