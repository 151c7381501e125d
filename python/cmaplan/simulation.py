"""A task executed in physics: a scene built in pybullet, its beads, a plan executed by the motors.

The same scene file the planner used gives the table, the robot (the same URDF), the task's tool and
target (a vessel as a base and a ring of wall segments, or the task's compound of boxes and
cylinders), and the obstacles as free rigid bodies resting on the table: a plan that hits one pushes
it over. The tool is a dynamic body held in the hand by a fixed constraint at the task's grasp. The
task's beads start in the tool (pouring) or on the target (scooping) and settle before the motion
starts. The robot then follows the timed joint trajectory through its joint motors at 240 Hz, each
joint within its URDF effort limit, holds the last configuration, and everything settles before the
beads are counted: in the target's interior, in the tool, or elsewhere. The task's success measure
says which count a run delivers.

``simulate(setup, trajectory)`` runs one execution headless (``gui=True`` opens a window) and returns
a ``SimulationResult``. Its parts live in modules of their own: :mod:`cmaplan.physics` builds the
world's bodies from primitives, :class:`cmaplan.simulated_arm.SimulatedArm` loads the robot and
drives its motors, and :mod:`cmaplan.content` says where the content starts and what holds it.
:class:`ActionSimulation` puts them together in four steps: the world, the grasp, the content and the
execution. ``ActionSimulation(..., meshes=True)`` draws the robot with its visual meshes
(:mod:`cmaplan.visuals`, for pictures; the physics is the same); :meth:`ActionSimulation.state` and
:meth:`ActionSimulation.restore` take and put back what a picture of a moment needs
(:mod:`cmaplan.recording`).
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from typing import Callable

import numpy as np

from . import _core
from .content import BeadCount, bead_slots, inside_object
from .geometry import pose_matrix
from .limits import (
    MAX_BEADS,
    MAX_PLAN_SECONDS,
    MAX_SOLVER_ITERATIONS,
    SIMULATION_TIME_STEP_RANGE,
    real_array,
)
from .physics import object_shapes, pose_arguments, pybullet, quiet, rigid_body
from .simulated_arm import SimulatedArm
from .task import MAX_PRIMITIVES

#: The files ``cmaplan simulate --out`` writes (see :meth:`SimulationResult.to_document`).
SIMULATION_FORMAT = "cmaplan-simulation"
SIMULATION_VERSION = 1
#: The most physics steps a time step is split into (for a bead flung at up to 8 radii per time step).
MAX_SUBSTEPS = 8


@dataclass
class SimulationSettings:
    """Physics parameters (SI units). The beads' number, size and material come from the task."""

    beads: int | None = None  # None: the task's content.count
    time_step: float = 1.0 / 240.0  # [s]
    # [bead radii] the farthest a bead moves in one physics step: a time step in which a bead flies faster
    # is split into as many physics steps as keep it within (see ActionSimulation.step)
    max_bead_travel: float = 1.0
    solver_iterations: int = 20
    settle_before: float = 1.0  # [s] beads settle before the motion
    hold_after: float = 2.0  # [s] the last configuration is held while the beads run out...
    settle_after: float = 1.0  # [s] ...and this much longer, for everything to come to rest
    obstacle_density: float = 400.0  # [kg/m^3] household objects: between a cereal box and a full bottle
    obstacle_min_mass: float = 0.05  # [kg]
    table_friction: float = 0.6
    wall_segments: int = 15  # wall boxes around a vessel (the base and 15 walls: pybullet's maximum)
    position_gain: float = 0.3  # pybullet's motor position gain
    velocity_gain: float = 1.0
    contact_period: int = 1  # steps between contact checks (1: every step, no touch is missed)
    seed: int = 0  # bead placement jitter

    def check(self) -> None:
        """Raise ValueError naming the first field out of its range."""

        def number(value) -> bool:
            return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)

        for name in ("time_step", "max_bead_travel", "obstacle_density", "position_gain"):
            value = getattr(self, name)
            if not (number(value) and np.isfinite(value) and value > 0):
                raise ValueError(f"SimulationSettings.{name}: expected > 0, got {value!r}")
        non_negative = (
            "settle_before",
            "hold_after",
            "settle_after",
            "obstacle_min_mass",
            "table_friction",
            "velocity_gain",
        )
        for name in non_negative:
            value = getattr(self, name)
            if not (number(value) and np.isfinite(value) and value >= 0):
                raise ValueError(f"SimulationSettings.{name}: expected >= 0, got {value!r}")
        integers = (
            ("solver_iterations", 1),
            ("wall_segments", 8),
            ("contact_period", 1),
            ("seed", 0),
        )
        if self.beads is not None:
            integers = (("beads", 0), *integers)
        for name, least in integers:
            value = getattr(self, name)
            integer = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
            if not integer or value < least:
                raise ValueError(f"SimulationSettings.{name}: expected an integer >= {least}, got {value!r}")
        self._check_bounds()
        if self.wall_segments > MAX_PRIMITIVES - 1:
            raise ValueError(
                f"SimulationSettings.wall_segments: expected at most {MAX_PRIMITIVES - 1} "
                "(pybullet's compound limit), "
                f"got {self.wall_segments}"
            )

    def _check_bounds(self) -> None:
        """The limits that keep a simulation's length and cost bounded (cmaplan.limits)."""
        low, high = SIMULATION_TIME_STEP_RANGE
        if not low <= self.time_step <= high:
            raise ValueError(
                f"SimulationSettings.time_step: expected {low:g} s to {high:g} s, got {self.time_step!r}"
            )
        for name in ("settle_before", "hold_after", "settle_after"):
            value = getattr(self, name)
            if value > MAX_PLAN_SECONDS:
                raise ValueError(
                    f"SimulationSettings.{name}: expected at most {MAX_PLAN_SECONDS:g} s, got {value!r}"
                )
        for name, most in (("solver_iterations", MAX_SOLVER_ITERATIONS), ("beads", MAX_BEADS)):
            value = getattr(self, name)
            if value is not None and value > most:
                raise ValueError(f"SimulationSettings.{name}: expected at most {most}, got {value!r}")


@dataclass
class SimulationResult:
    """One simulated execution."""

    beads: BeadCount
    delivered: int  # the beads the task's success measure counts (see TaskDefinition.delivered)
    contacts: list[
        str
    ]  # obstacles the robot or the tool touched (and the target, by its name, when forbidden)
    execution_seconds: float  # the trajectory's duration: the motion, not the hold and settle
    simulated_seconds: float  # everything simulated, settling included
    wall_seconds: float
    max_tracking_error: float  # [rad] largest joint deviation from the plan during the motion
    tool_dropped: bool  # the tool ended more than 2 cm from where the grasp holds it
    tool_height: float  # [m] of the tool's body frame above the table at the end
    moved_obstacles: list[str] = field(default_factory=list)  # obstacles displaced by more than 1 cm

    def to_dict(self) -> dict:
        data = asdict(self)
        data["beads"] = self.beads.to_dict()
        return data

    def to_document(self, plan: str) -> dict:
        """The result as a file of its own (``cmaplan simulate --out``): the format, its version, the
        plan file ``plan`` that was executed, and the fields above."""
        return {"format": SIMULATION_FORMAT, "version": SIMULATION_VERSION, "plan": plan, **self.to_dict()}


class ActionSimulation:
    """A scene built in a pybullet world of its own (several can exist side by side)."""

    def __init__(
        self,
        setup,
        settings: SimulationSettings | None = None,
        gui: bool = False,
        meshes: bool | None = None,
    ) -> None:
        """``setup`` gives the scene, its task and the robot: a resolved scene
        (:class:`cmaplan.problem.Problem`) or a planning setup (:func:`cmaplan.planning.build_problem`,
        whose scene has the tool where the start grasp holds it). ``meshes`` draws the robot with its
        visual meshes (default: in the ``gui`` window), for pictures; the physics is the same either way."""
        self.meshes = gui if meshes is None else meshes
        self.scene, self.task, robot = setup.scene, setup.task, setup.robot
        # The tool's body frame on the tip link, as the robot holds it (the task's grasp in its grasp frame).
        self.tool_in_tip = np.asarray(robot.tool) @ setup.tool_from_body
        self.settings = settings or SimulationSettings()
        self.settings.check()
        self.p = pybullet()
        p = self.p
        with quiet():
            self.client = p.connect(p.GUI if gui else p.DIRECT)
        if self.client < 0:
            raise RuntimeError(
                "pybullet could not start a physics server" + (" with a window" if gui else "")
            )
        self._model = robot
        self._closed = False
        self._prepared = False
        try:
            self._build()
        except BaseException:
            self.close()
            raise

    # -- lifetime ---------------------------------------------------------------------------------

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.p.disconnect(physicsClientId=self.client)

    def __enter__(self) -> ActionSimulation:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()

    # -- building ---------------------------------------------------------------------------------

    def _build(self) -> None:
        p, c, s, scene = self.p, self.client, self.settings, self.scene
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(
            fixedTimeStep=s.time_step, numSolverIterations=s.solver_iterations, physicsClientId=c
        )
        self.bodies: dict[str, int] = {}
        table = scene.table
        self.bodies["table"] = rigid_body(
            p,
            c,
            [dict(type="box", half_extents=tuple(np.asarray(table.size) / 2), xyz=(0, 0, 0))],
            table.pose.matrix(),
            mass=0.0,
            rgba=(0.72, 0.58, 0.42, 1.0),
        )
        p.changeDynamics(self.bodies["table"], -1, lateralFriction=s.table_friction, physicsClientId=c)
        for obstacle in scene.obstacles:
            if obstacle.type == "box":
                half = np.asarray(obstacle.size) / 2
                shape = dict(type="box", half_extents=tuple(half), xyz=(0, 0, 0))
                volume = float(np.prod(obstacle.size))
            else:
                shape = dict(type="cylinder", radius=obstacle.radius, length=obstacle.length, xyz=(0, 0, 0))
                volume = float(np.pi * obstacle.radius**2 * obstacle.length)
            mass = max(s.obstacle_min_mass, s.obstacle_density * volume)
            self.bodies[obstacle.name] = rigid_body(
                p, c, [shape], obstacle.pose.matrix(), mass, (0.55, 0.62, 0.75, 1.0)
            )
        task = self.task
        self.bodies["target"] = rigid_body(
            p,
            c,
            object_shapes(task.target, s.wall_segments),
            scene.target.pose.matrix(),
            task.target.mass,
            (0.85, 0.85, 0.80, 1.0),
        )
        self.arm = SimulatedArm(p, c, scene, self._model, task.tool.grip_width(), self.meshes)
        self.bodies["robot"] = self.arm.body
        self.bodies["tool"] = rigid_body(
            p,
            c,
            object_shapes(task.tool, s.wall_segments),
            scene.tool.pose.matrix(),
            task.tool.mass,
            (0.80, 0.25, 0.20, 1.0),
        )
        self.obstacle_names = [o.name for o in scene.obstacles]
        self.beads: list[int] = []
        self._physics_substeps = 1  # physics steps per time step, as pybullet was last told

    # -- state ------------------------------------------------------------------------------------

    def set_configuration(self, q: np.ndarray) -> None:
        """Place the arm at q (and the fingers at the tool's grip width)."""
        self.arm.set_configuration(q)

    def hand_pose(self) -> np.ndarray:
        """World pose of the tip link's URDF frame."""
        return self.arm.hand_pose()

    def joint_positions(self) -> np.ndarray:
        return self.arm.joint_positions()

    def _drive(self, q: np.ndarray, velocity: np.ndarray | None = None) -> None:
        self.arm.hold(q, self.settings.position_gain, self.settings.velocity_gain, velocity)

    def moving_bodies(self) -> list[str]:
        """The bodies a state holds the pose of: the tool, the target and the obstacles."""
        return ["tool", "target", *self.obstacle_names]

    def state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What a picture of this moment needs: the positions of the robot's moving joints (in the order
        of ``arm.movable``), the poses of :meth:`moving_bodies` ((b, 7): position and xyzw quaternion)
        and the beads' positions (n, 3)."""
        p, c, robot = self.p, self.client, self.arm.body
        joints = np.array([p.getJointState(robot, j, physicsClientId=c)[0] for j, _ in self.arm.movable])
        poses = np.array(
            [
                np.concatenate(p.getBasePositionAndOrientation(self.bodies[name], physicsClientId=c))
                for name in self.moving_bodies()
            ]
        ).reshape(-1, 7)
        return joints, poses, self.bead_positions()

    def restore(self, joints: np.ndarray, poses: np.ndarray, beads: np.ndarray) -> None:
        """Put everything where a :meth:`state` had it (for pictures: velocities and motors are not
        restored, so the physics does not go on from there)."""
        p, c, robot = self.p, self.client, self.arm.body
        for (j, _), value in zip(self.arm.movable, joints):
            p.resetJointState(robot, j, float(value), physicsClientId=c)
        for name, pose in zip(self.moving_bodies(), poses):
            p.resetBasePositionAndOrientation(self.bodies[name], pose[:3], pose[3:], physicsClientId=c)
        for bead, position in zip(self.beads, beads):
            p.resetBasePositionAndOrientation(bead, position, (0, 0, 0, 1), physicsClientId=c)

    def body_pose(self, name: str) -> np.ndarray:
        position, quaternion = self.p.getBasePositionAndOrientation(
            self.bodies[name], physicsClientId=self.client
        )
        return pose_matrix(position, quaternion)

    def grasp(self, q: np.ndarray) -> None:
        """Put the arm at q and fix the tool in the hand at the task's grasp transform."""
        p, c = self.p, self.client
        self.set_configuration(q)
        position, quaternion = pose_arguments(self.hand_pose() @ self.tool_in_tip)
        tool = self.bodies["tool"]
        p.resetBasePositionAndOrientation(tool, position, quaternion, physicsClientId=c)
        robot = self.bodies["robot"]
        for link in self.arm.hand_links:
            p.setCollisionFilterPair(robot, tool, link, -1, 0, physicsClientId=c)
        # Constraint frames are relative to the links' centres of mass.
        info = p.getDynamicsInfo(robot, self.arm.tip_index, physicsClientId=c)
        inertial = pose_matrix(info[3], info[4])
        parent_position, parent_quaternion = pose_arguments(np.linalg.inv(inertial) @ self.tool_in_tip)
        self.constraint = p.createConstraint(
            robot,
            self.arm.tip_index,
            tool,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            parent_position,
            [0, 0, 0],
            parent_quaternion,
            [0, 0, 0, 1],
            physicsClientId=c,
        )
        p.changeConstraint(self.constraint, maxForce=2000, physicsClientId=c)
        self._drive(q)

    def bead_count(self) -> int:
        """The beads of this simulation: the settings' override, or the task's."""
        return self.task.content.count if self.settings.beads is None else self.settings.beads

    def place_beads(self) -> None:
        """Put the task's beads where they start (in the tool, or on the target) and let them settle."""
        content = self.task.content
        if self.bead_count() == 0:
            return
        if content.start == "in_tool":
            vessel, body, name = self.task.tool.vessel, self.bodies["tool"], self.task.tool.name
            patch, centre = vessel.radius - vessel.wall, (0.0, 0.0)
        else:
            vessel, body, name = self.task.target.vessel, self.bodies["target"], self.task.target.name
            patch = content.patch_radius or vessel.radius - vessel.wall
            centre = content.patch_centre
        count, segments, seed = self.bead_count(), self.settings.wall_segments, self.settings.seed
        slots = bead_slots(vessel, patch, centre, content, count, segments, seed, name)
        self._spawn(self._base_pose(body), slots)

    def _base_pose(self, body: int) -> np.ndarray:
        position, quaternion = self.p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return pose_matrix(position, quaternion)

    def _spawn(self, frame: np.ndarray, slots) -> None:
        p, c, content = self.p, self.client, self.task.content
        collision = p.createCollisionShape(p.GEOM_SPHERE, radius=content.radius, physicsClientId=c)
        visual = p.createVisualShape(
            p.GEOM_SPHERE, radius=content.radius, rgbaColor=[0.75, 0.76, 0.8, 1], physicsClientId=c
        )
        for local in slots:
            position = (frame @ np.array([*local, 1.0]))[:3]
            bead = p.createMultiBody(
                baseMass=content.mass,
                baseCollisionShapeIndex=collision,
                baseVisualShapeIndex=visual,
                basePosition=list(map(float, position)),
                physicsClientId=c,
            )
            p.changeDynamics(
                bead,
                -1,
                lateralFriction=content.friction,
                rollingFriction=content.rolling_friction,
                spinningFriction=content.rolling_friction,
                restitution=content.restitution,
                physicsClientId=c,
            )
            self.beads.append(bead)
        for name in ("tool", "target"):
            p.changeDynamics(self.bodies[name], -1, restitution=content.restitution, physicsClientId=c)

    # -- running ----------------------------------------------------------------------------------

    def _settle_steps(self) -> int:
        return int(round(self.settings.settle_before / self.settings.time_step))

    def prepare(self, q0: np.ndarray) -> None:
        """The state before the motion: the arm at ``q0`` holding the tool, the beads settled."""
        if self._prepared:
            raise RuntimeError("this simulation has already been prepared: an ActionSimulation executes once")
        q0 = real_array(q0, "the trajectory's first configuration")
        if q0.shape != (self._model.dof,) or not np.all(np.isfinite(q0)):
            raise ValueError(f"expected {self._model.dof} finite joint values, got {q0!r}")
        if not self._model.within_limits(q0, 1e-6):
            raise ValueError("the trajectory's first configuration is outside the robot's joint limits")
        self._prepared = True
        self.grasp(q0)
        self.place_beads()
        self.step(self._settle_steps())

    def step(self, count: int = 1) -> None:
        """Advance ``count`` time steps. A step in which the fastest bead would move farther than
        ``max_bead_travel`` of its radius is split into as many equal physics steps as keep it within
        (at most MAX_SUBSTEPS): a steel bead poured from 20 cm lands at 2 m/s, 8 mm in a 1/240 s
        step, and can pass the middle of a 5 mm vessel floor within one step, to be pushed out below
        it; the vessel then rides on it across the table."""
        p, c, dt = self.p, self.client, self.settings.time_step
        for _ in range(count):
            substeps = self._substeps()
            if substeps != self._physics_substeps:
                p.setPhysicsEngineParameter(fixedTimeStep=dt / substeps, physicsClientId=c)
                self._physics_substeps = substeps
            for _ in range(substeps):
                p.stepSimulation(physicsClientId=c)

    def _substeps(self) -> int:
        """Physics steps for the next time step: the fastest bead's travel over a time step in units
        of ``max_bead_travel`` radii, rounded up."""
        if not self.beads:
            return 1
        p, c = self.p, self.client
        speed = max(
            float(np.dot(v, v)) for v in (p.getBaseVelocity(b, physicsClientId=c)[0] for b in self.beads)
        )
        reach = self.settings.max_bead_travel * self.task.content.radius
        return int(min(MAX_SUBSTEPS, max(1, np.ceil(np.sqrt(speed) * self.settings.time_step / reach))))

    def _touching(self) -> set[str]:
        """Obstacles the robot or the tool touch, and the target (by its name) when the robot touches
        it or the tool may not."""
        p, c = self.p, self.client
        touched = set()
        both = ("robot", "tool")
        for name in (*self.obstacle_names, "target"):
            body = self.bodies[name]
            movers = ("robot",) if name == "target" and self.task.target.tool_contact else both
            for mover in movers:
                # pybullet also reports pairs a little apart (within its contact margin): only
                # touching counts.
                points = p.getContactPoints(self.bodies[mover], body, physicsClientId=c)
                if any(point[8] <= 0.0 for point in points):
                    touched.add(self.task.target.name if name == "target" else name)
                    break
        return touched

    def execute(
        self,
        trajectory: _core.JointTrajectory,
        on_step: Callable[[float], None] | None = None,
    ) -> SimulationResult:
        """Run the whole execution: settle the beads, follow the trajectory, hold, settle, count."""
        s = self.settings
        started = time.perf_counter()
        self._check_trajectory(trajectory)
        q0 = np.asarray(trajectory.positions[0])
        self.prepare(q0)
        obstacles_before = {n: self.body_pose(n)[:3, 3] for n in self.obstacle_names}
        duration = float(trajectory.duration)
        contacts: set[str] = set()
        worst, final = self._follow(trajectory, contacts, on_step)
        steps_after = self._hold_and_settle(final, contacts, duration, on_step)
        moved = [
            n
            for n in self.obstacle_names
            if np.linalg.norm(self.body_pose(n)[:3, 3] - obstacles_before[n]) > 0.01
        ]
        steps = int(np.ceil(duration / s.time_step))
        simulated = (self._settle_steps() + steps + steps_after) * s.time_step
        beads = self.count_beads()
        height = self.tool_height()
        return SimulationResult(
            beads=beads,
            delivered=self.task.delivered(beads.target, beads.tool, height),
            contacts=sorted(contacts),
            execution_seconds=duration,
            simulated_seconds=simulated,
            wall_seconds=time.perf_counter() - started,
            max_tracking_error=worst,
            tool_dropped=self._tool_dropped(),
            tool_height=height,
            moved_obstacles=moved,
        )

    def _follow(
        self, trajectory: _core.JointTrajectory, contacts: set[str], on_step: Callable[[float], None] | None
    ) -> tuple[float, np.ndarray]:
        """Drive the joints along the trajectory, a physics step at a time, adding what is touched to
        ``contacts``: the largest tracking error [rad] and the last target."""
        s = self.settings
        worst, final = 0.0, np.asarray(trajectory.positions[0])
        for k, (elapsed, target, velocity) in enumerate(motion_targets(trajectory, s.time_step)):
            self._drive(target, velocity)
            self.step()
            worst = max(worst, float(np.max(np.abs(self.joint_positions() - target))))
            if k % s.contact_period == 0:
                contacts |= self._touching()
            if on_step is not None:
                on_step(elapsed)
            final = target
        return worst, final

    def _hold_and_settle(
        self, final: np.ndarray, contacts: set[str], duration: float, on_step: Callable[[float], None] | None
    ) -> int:
        """Hold the last configuration while the beads run out and everything comes to rest; the
        steps taken."""
        s = self.settings
        self._drive(final)
        steps_after = int(round((s.hold_after + s.settle_after) / s.time_step))
        for k in range(steps_after):
            self.step()
            if k % s.contact_period == 0:
                contacts |= self._touching()
            if on_step is not None:
                on_step(duration + (k + 1) * s.time_step)
        return steps_after

    def _check_trajectory(self, trajectory: _core.JointTrajectory) -> None:
        dof = len(self.arm.joint_indices)
        if len(trajectory) < 1:
            raise ValueError("the trajectory is empty: nothing to simulate")
        positions, times = np.asarray(trajectory.positions), np.asarray(trajectory.times)
        if positions.ndim != 2 or positions.shape[1] != dof or not np.all(np.isfinite(positions)):
            raise ValueError(f"expected a finite trajectory of {dof} joints, got shape {positions.shape}")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise ValueError("expected finite, increasing trajectory times")
        if times[-1] - times[0] > MAX_PLAN_SECONDS:
            raise ValueError(
                f"expected a trajectory of at most {MAX_PLAN_SECONDS:g} s, got {times[-1] - times[0]:.6g} s"
            )

    def _tool_dropped(self) -> bool:
        held = self.hand_pose() @ self.tool_in_tip
        return bool(np.linalg.norm(held[:3, 3] - self.body_pose("tool")[:3, 3]) > 0.02)

    def tool_height(self) -> float:
        """Height of the tool's body frame above the table top [m]."""
        table = self.scene.table
        top = table.pose.matrix()[2, 3] + table.size[2] / 2
        return float(self.body_pose("tool")[2, 3] - top)

    # -- counting ---------------------------------------------------------------------------------

    def bead_positions(self) -> np.ndarray:
        p, c = self.p, self.client
        return np.array(
            [p.getBasePositionAndOrientation(b, physicsClientId=c)[0] for b in self.beads]
        ).reshape(-1, 3)

    def count_beads(self) -> BeadCount:
        positions = self.bead_positions()
        n = self.settings.wall_segments
        in_tool = inside_object(positions, self.body_pose("tool"), self.task.tool, n)
        in_target = inside_object(positions, self.body_pose("target"), self.task.target, n)
        # A bead in the tool is not delivered to the target, even when the tool itself ended up in it.
        in_target &= ~in_tool
        target, tool = int(in_target.sum()), int(in_tool.sum())
        return BeadCount(
            total=len(positions), target=target, tool=tool, elsewhere=len(positions) - target - tool
        )


#: Physics steps whose joint targets are sampled at once: what execute holds in memory at a time.
TARGET_CHUNK = 240


def motion_targets(
    trajectory: _core.JointTrajectory, time_step: float, chunk: int = TARGET_CHUNK
) -> Iterator[tuple[float, np.ndarray, np.ndarray]]:
    """The motion's joint targets at each physics step after the start: (time since the start [s],
    positions, velocities), sampled ``chunk`` steps at a time (with one step of overlap, the
    velocities are those np.gradient gives over the whole motion)."""
    t0, duration = float(trajectory.times[0]), float(trajectory.duration)
    steps = int(np.ceil(duration / time_step))
    for begin in range(0, steps, chunk):
        end = min(begin + chunk, steps)
        low, high = max(begin - 1, 0), min(end + 1, steps)
        times = t0 + np.minimum(np.arange(low + 1, high + 1) * time_step, duration)
        targets = np.asarray(trajectory.sample(times)).reshape(len(times), -1)
        velocities = np.gradient(targets, times, axis=0) if len(times) > 1 else np.zeros_like(targets)
        for k in range(begin - low, end - low):
            yield float(times[k] - t0), targets[k], velocities[k]


def simulate(
    setup,
    trajectory: _core.JointTrajectory,
    settings: SimulationSettings | None = None,
    gui: bool = False,
) -> SimulationResult:
    """Execute a timed joint trajectory in physics; ``setup`` is a planning setup
    (:func:`cmaplan.planning.build_problem`) or a resolved scene (:class:`cmaplan.problem.Problem`)."""
    with ActionSimulation(setup, settings, gui=gui) as simulation:
        return simulation.execute(trajectory)
