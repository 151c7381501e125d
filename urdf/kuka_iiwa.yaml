# cmaplan robot description, format version 1: what the planner and the simulator need to know about
# kuka_iiwa.urdf beyond its kinematics (SI units, radians).
version: 1
base_link: lbr_iiwa_link_0
tip_link: lbr_iiwa_link_7
# A natural posture: the elbow bent forward, the flange pointing down in front of the robot.
home: [0.0, 0.6, 0.0, -1.6, 0.0, 0.9, 0.0]
# The links that touch a held tool (the flange link; the iiwa carries no hand).
hand_links: [lbr_iiwa_link_7]
finger_joints: []
