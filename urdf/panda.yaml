# cmaplan robot description, format version 1: what the planner and the simulator need to know about
# panda.urdf beyond its kinematics (SI units, radians).
version: 1
base_link: panda_link0
tip_link: panda_hand
# Joint acceleration limits [rad/s^2], one per chain joint: Franka's data sheet (URDF carries none).
acceleration_limits: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
# A natural posture: the elbow up and out, the hand below the wrist. IK for a grasp starts from it.
home: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
# The links that touch a held tool: the hand and its two fingers.
hand_links: [panda_hand, panda_leftfinger, panda_rightfinger]
# Prismatic joints closed on a held tool, each by half the tool's grip width.
finger_joints: [panda_finger_joint1, panda_finger_joint2]
# The tool centre point between the fingertips, in the panda_hand frame: z the approach axis, the
# fingers closing along y.
grasp_frame: {xyz: [0.0, 0.0, 0.1034], rpy: [0.0, 0.0, 0.0]}
# The meshes pictures show on these links: those of the model the collision primitives were fitted to.
visual_urdf: pybullet_data/franka_panda/panda.urdf
