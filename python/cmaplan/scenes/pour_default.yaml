# cmaplan scene, format version 2: SI units (metres), radians.
#
# World frame: origin at the robot's base on the table top, x forward (away from the robot), y to the
# robot's left, z up; the table top is the plane z = 0. Poses are {xyz, rpy} with
# R = Rz(yaw) Ry(pitch) Rx(roll), or {xyz, quat_xyzw}.
#
# Pouring from a cup 0.5 m in front of the robot, a little to its right, into a bowl 0.5 m to the
# cup's left, with household clutter; a water bottle and a jam jar stand between the cup and the bowl.
version: 2
seed: 0
task: pour                 # a shipped task (cmaplan/tasks/pour.yaml) or a task file relative to this one

robot:
  urdf: panda              # a shipped robot (panda_link0 .. panda_hand), or a path to a .urdf file
  base_pose: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  start: grasp_tool        # begin holding the tool (the cup) at its start pose (or a list of 7 joint angles)

table:                     # a slab; the pose is the box's centre, so the top is at z = 0
  size: [1.2, 1.4, 0.05]
  pose: {xyz: [0.45, 0.0, -0.025], rpy: [0.0, 0.0, 0.0]}

tool:                      # the cup, standing on the table (body frame: centre of its base, z up)
  pose: {xyz: [0.50, -0.20, 0.0], rpy: [0.0, 0.0, 0.0]}

target:                    # the bowl (frame: centre of its base, z up)
  pose: {xyz: [0.45, 0.30, 0.0], rpy: [0.0, 0.0, 0.0]}

obstacles:                 # boxes (size: full extents) and cylinders (radius, length along z), posed at their centres
  - name: cereal_box
    type: box
    size: [0.07, 0.19, 0.28]
    pose: {xyz: [0.66, -0.02, 0.14], rpy: [0.0, 0.0, 0.2]}
  - name: water_bottle
    type: cylinder
    radius: 0.035
    length: 0.25
    pose: {xyz: [0.47, 0.05, 0.125], rpy: [0.0, 0.0, 0.0]}
  - name: jam_jar
    type: cylinder
    radius: 0.04
    length: 0.12
    pose: {xyz: [0.39, 0.12, 0.06], rpy: [0.0, 0.0, 0.0]}
  - name: book_stack
    type: box
    size: [0.22, 0.15, 0.10]
    pose: {xyz: [0.72, -0.36, 0.05], rpy: [0.0, 0.0, 0.3]}
  - name: olive_oil
    type: cylinder
    radius: 0.03
    length: 0.30
    pose: {xyz: [0.62, 0.20, 0.15], rpy: [0.0, 0.0, 0.0]}
