# cmaplan robot description, format version 1: what the planner and the simulator need to know about
# kuka_iiwa.urdf beyond its kinematics (SI units, radians).
version: 1
base_link: lbr_iiwa_link_0
tip_link: lbr_iiwa_link_7
# A natural posture: the elbow bent forward, the flange pointing down in front of the robot.
home: [0.0, 0.6, 0.0, -1.6, 0.0, 0.9, 0.0]
# The links that touch a held tool: the parallel gripper on the flange and its two fingers.
hand_links: [iiwa_gripper, iiwa_leftfinger, iiwa_rightfinger]
# Prismatic joints closed on a held tool, each by half the tool's grip width.
finger_joints: [iiwa_finger_joint1, iiwa_finger_joint2]
# The tool centre point between the fingertips: 10.5 cm from the flange face along the gripper, which
# is mounted at 45 degrees about its closing axis (y); z the gripper's approach axis.
grasp_frame: {xyz: [-0.0742462, 0.0, 0.1242462], rpy: [0.0, -0.7853981633974483, 0.0]}
# The meshes pictures show on the arm's links (the gripper keeps its primitives): those of the model
# the collision primitives were fitted to.
visual_urdf: pybullet_data/kuka_iiwa/model.urdf
