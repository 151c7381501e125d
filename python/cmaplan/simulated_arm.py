"""The robot in a pybullet simulation: its URDF loaded, the planner's joints and the hand found, its
motors driven."""

from __future__ import annotations

import numpy as np

from . import _core
from .geometry import pose_matrix
from .physics import pose_arguments, quiet
from .robot import robot_description
from .visuals import robot_urdf, visual_urdf

__all__ = ["SimulatedArm"]


class SimulatedArm:
    """The robot in a simulation: its URDF loaded at the scene's base pose, the planner's joints found
    among pybullet's, its fingers, and the links that hold the tool; its joints driven by motors."""

    def __init__(
        self, p, client: int, scene, model: _core.RobotModel, grip_width: float, meshes: bool = False
    ) -> None:
        """``meshes``: draw the links with their visual meshes (:func:`cmaplan.visuals.visual_urdf`: the
        same links, joints and collision primitives), not with the primitives."""
        self.p, self.client, self.model, self.grip_width = p, client, model, grip_width
        c = client
        urdf = visual_urdf(scene) if meshes else robot_urdf(scene)
        position, quaternion = pose_arguments(scene.robot.base_pose.matrix())
        with quiet():
            robot = p.loadURDF(
                str(urdf),
                position,
                quaternion,
                useFixedBase=True,
                flags=p.URDF_USE_INERTIA_FROM_FILE,
                physicsClientId=c,
            )
        if robot < 0:
            raise ValueError(f"pybullet could not load the robot URDF {urdf}")
        self.body = robot
        joints = {}
        links = {p.getBodyInfo(robot, physicsClientId=c)[0].decode(): -1}
        upper_limits = {}
        for j in range(p.getNumJoints(robot, physicsClientId=c)):
            info = p.getJointInfo(robot, j, physicsClientId=c)
            joints[info[1].decode()] = (j, info[10])  # index, effort limit
            upper_limits[info[1].decode()] = info[11]
            links[info[12].decode()] = j
        # The fingers the robot's description names, closed on the tool.
        fingers = robot_description(scene).finger_joints
        absent = [name for name in fingers if name not in joints]
        if absent:
            raise ValueError(f"the simulated robot {urdf} has no finger joints named {', '.join(absent)}")
        self.fingers: list[tuple[int, float]] = [(joints[n][0], upper_limits[n]) for n in fingers]
        names = self.model.joint_names
        missing = [n for n in names if n not in joints]
        if missing:
            raise ValueError(f"the simulated robot {urdf} has no joints named {', '.join(missing)}")
        self.joint_indices = [joints[n][0] for n in names]
        self.effort_limits = [float(joints[n][1]) for n in names]
        weak = [n for n, effort in zip(names, self.effort_limits) if not effort > 0]
        if weak:
            raise ValueError(
                f"the simulated robot {urdf} gives no effort limit for {', '.join(weak)} "
                "(expected <limit effort=...> > 0: the joint motors would have no force)"
            )
        tip = self.model.tip_link
        if tip not in links:
            raise ValueError(f"the simulated robot {urdf} has no link named {tip!r}")
        self.tip_index = links[tip]
        # The links that hold the tool: the tip link and every link below it (hand, fingers).
        below = {self.tip_index}
        for j in range(p.getNumJoints(robot, physicsClientId=c)):
            parent = p.getJointInfo(robot, j, physicsClientId=c)[16]
            if parent in below:
                below.add(j)
        self.hand_links = sorted(below)
        # Every joint that moves (the arm's and the fingers'), for recording and restoring states.
        self.movable = [
            (j, p.getJointInfo(robot, j, physicsClientId=c)[1].decode())
            for j in range(p.getNumJoints(robot, physicsClientId=c))
            if p.getJointInfo(robot, j, physicsClientId=c)[2] != p.JOINT_FIXED
        ]

    def set_configuration(self, q: np.ndarray) -> None:
        """Place the arm at q (and the fingers at the tool's grip width)."""
        p, c = self.p, self.client
        robot = self.body
        for index, value in zip(self.joint_indices, q):
            p.resetJointState(robot, index, float(value), physicsClientId=c)
        for index, upper in self.fingers:
            p.resetJointState(robot, index, self.finger_target(upper), physicsClientId=c)

    def hand_pose(self) -> np.ndarray:
        """World pose of the tip link's URDF frame."""
        state = self.p.getLinkState(self.body, self.tip_index, physicsClientId=self.client)
        return pose_matrix(state[4], state[5])

    def hold(
        self, q: np.ndarray, position_gain: float, velocity_gain: float, velocity: np.ndarray | None = None
    ) -> None:
        """Drive the joints to ``q`` (at ``velocity``) with the motors' effort limits and pybullet's
        position and velocity gains, the fingers closed on the tool."""
        p = self.p
        n = len(self.joint_indices)
        p.setJointMotorControlArray(
            self.body,
            self.joint_indices,
            p.POSITION_CONTROL,
            targetPositions=list(map(float, q)),
            targetVelocities=[0.0] * n if velocity is None else list(map(float, velocity)),
            forces=self.effort_limits,
            positionGains=[position_gain] * n,
            velocityGains=[velocity_gain] * n,
            physicsClientId=self.client,
        )
        for index, upper in self.fingers:
            p.setJointMotorControl2(
                self.body,
                index,
                p.POSITION_CONTROL,
                targetPosition=self.finger_target(upper),
                force=20.0,
                physicsClientId=self.client,
            )

    def finger_target(self, upper: float) -> float:
        """Each finger open by half the tool's grip width (the fingers close across it), within its limit."""
        return min(upper, self.grip_width / 2)

    def joint_positions(self) -> np.ndarray:
        states = self.p.getJointStates(self.body, self.joint_indices, physicsClientId=self.client)
        return np.array([state[0] for state in states])
