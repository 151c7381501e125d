# cmaplan scene, format version 2: SI units (metres), radians.
#
# World frame: origin at the robot's base on the table top, x forward (away from the robot), y to the
# robot's left, z up; the table top is the plane z = 0. Poses are {xyz, rpy} with
# R = Rz(yaw) Ry(pitch) Rx(roll), or {xyz, quat_xyzw}.
#
# Scooping beans from a plate 0.5 m in front of the robot, the scoop held level 0.3 m to the plate's
# right, with household clutter around; a jam jar and a can stand beside the way to the plate.
version: 2
seed: 0
task: scoop                # a shipped task (cmaplan/tasks/scoop.yaml) or a task file relative to this one

robot:
  urdf: panda
  base_pose: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  start: grasp_tool        # begin holding the scoop at its start pose

table:
  size: [1.2, 1.4, 0.05]
  pose: {xyz: [0.45, 0.0, -0.025], rpy: [0.0, 0.0, 0.0]}

tool:                      # the scoop, held level (body frame: the centre of its floor), pointing forward
  pose: {xyz: [0.45, -0.28, 0.16], rpy: [0.0, 0.0, 0.0]}

target:                    # the plate (frame: centre of its base on the table)
  pose: {xyz: [0.50, 0.08, 0.0], rpy: [0.0, 0.0, 0.0]}

obstacles:
  - name: cereal_box
    type: box
    size: [0.07, 0.19, 0.28]
    pose: {xyz: [0.78, -0.05, 0.14], rpy: [0.0, 0.0, 0.2]}
  - name: jam_jar
    type: cylinder
    radius: 0.04
    length: 0.12
    pose: {xyz: [0.62, -0.16, 0.06], rpy: [0.0, 0.0, 0.0]}
  - name: can
    type: cylinder
    radius: 0.033
    length: 0.12
    pose: {xyz: [0.34, -0.10, 0.06], rpy: [0.0, 0.0, 0.0]}
  - name: olive_oil
    type: cylinder
    radius: 0.03
    length: 0.30
    pose: {xyz: [0.52, 0.32, 0.15], rpy: [0.0, 0.0, 0.0]}
