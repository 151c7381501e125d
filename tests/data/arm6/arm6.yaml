# cmaplan robot description, format version 1, of the test arm arm6.urdf.
version: 1
base_link: arm6_base
tip_link: arm6_flange
# The elbow up, the wrist over the table, the gripper pointing forward.
home: [0.0, -1.2, 1.6, -0.4, 1.5708, 0.0]
hand_links: [arm6_gripper, arm6_leftfinger, arm6_rightfinger]
finger_joints: [arm6_finger_joint_left, arm6_finger_joint_right]
# The tool centre point between the fingertips, 9.45 cm out of the flange; z the approach axis, the
# fingers closing along y.
grasp_frame: {xyz: [0.0, 0.0, 0.0945], rpy: [0.0, 0.0, 0.0]}
