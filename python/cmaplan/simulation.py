"""Pouring in physics: a scene built in pybullet, steel beads in the cup, a plan executed by the motors.

The same scene file the planner used gives the table, the robot (the same URDF), the cup and the bowl
as containers (a base and a ring of wall segments), and the obstacles as free rigid bodies resting on
the table: a plan that hits one pushes it over. The cup is a dynamic body held in the hand by a fixed
constraint at the scene's grasp; the beads are settled in it before the motion starts. The robot then
follows the timed joint trajectory through its joint motors at 240 Hz, each joint within its URDF
effort limit, holds the last configuration while the beads run out, and everything settles before the
beads are counted: in the bowl's interior, in the cup's, or elsewhere.

``simulate(setup, trajectory)`` runs one execution headless (``gui=True`` opens a window) and returns
a ``SimulationResult``.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from . import _core
from .scene import Scene


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence what the pybullet C module prints on the process's stdout and stderr (banners, warnings)."""
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # nothing to silence
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
            yield
    finally:
        with contextlib.suppress(Exception):  # flush C stdio's buffers into /dev/null, not the terminal
            ctypes.CDLL(None).fflush(None)
        for fd, target in zip(saved, (1, 2)):
            os.dup2(fd, target)
            os.close(fd)


def _pybullet():
    with _quiet():
        import pybullet

    return pybullet


@dataclass
class SimulationSettings:
    """Physics and bead parameters (SI units). Defaults: 50 steel beads of 6 mm radius, 240 Hz."""

    beads: int = 50
    bead_radius: float = 0.006  # [m]
    bead_density: float = 7850.0  # [kg/m^3] steel
    bead_friction: float = 0.4
    bead_rolling_friction: float = 0.0005
    bead_restitution: float = 0.5
    time_step: float = 1.0 / 240.0  # [s]
    solver_iterations: int = 20
    settle_before: float = 1.0  # [s] beads settle in the cup before the motion
    hold_after: float = 2.0  # [s] the last configuration is held while the beads run out...
    settle_after: float = 1.0  # [s] ...and this much longer, for everything to come to rest
    cup_mass: float = 0.15  # [kg]
    bowl_mass: float = 0.4  # [kg]
    obstacle_density: float = 400.0  # [kg/m^3] household objects: between a cereal box and a full bottle
    obstacle_min_mass: float = 0.05  # [kg]
    table_friction: float = 0.6
    wall_segments: int = 15  # wall boxes around a container (the base and 15 walls: pybullet's maximum)
    position_gain: float = 0.3  # pybullet's motor position gain
    velocity_gain: float = 1.0
    contact_period: int = 1  # steps between contact checks (1: every step, no touch is missed)
    seed: int = 0  # bead placement jitter

    def check(self) -> None:
        """Raise ValueError naming the first field out of its range."""

        def number(value) -> bool:
            return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)

        positive = (
            "bead_radius",
            "bead_density",
            "time_step",
            "cup_mass",
            "bowl_mass",
            "obstacle_density",
            "position_gain",
        )
        for name in positive:
            value = getattr(self, name)
            if not (number(value) and np.isfinite(value) and value > 0):
                raise ValueError(f"SimulationSettings.{name}: expected > 0, got {value!r}")
        non_negative = (
            "bead_friction",
            "bead_rolling_friction",
            "bead_restitution",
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
            ("beads", 0),
            ("solver_iterations", 1),
            ("wall_segments", 8),
            ("contact_period", 1),
            ("seed", 0),
        )
        for name, least in integers:
            value = getattr(self, name)
            integer = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
            if not integer or value < least:
                raise ValueError(f"SimulationSettings.{name}: expected an integer >= {least}, got {value!r}")
        if self.wall_segments > MAX_PRIMITIVES - 1:
            raise ValueError(
                f"SimulationSettings.wall_segments: expected at most {MAX_PRIMITIVES - 1} "
                "(pybullet's compound limit), "
                f"got {self.wall_segments}"
            )
        if self.bead_restitution > 1:
            raise ValueError(
                f"SimulationSettings.bead_restitution: expected <= 1, got {self.bead_restitution!r}"
            )

    @property
    def bead_mass(self) -> float:
        return self.bead_density * 4.0 / 3.0 * np.pi * self.bead_radius**3


@dataclass
class BeadCount:
    """Where the beads ended up."""

    total: int
    bowl: int
    cup: int
    elsewhere: int

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class SimulationResult:
    """One simulated execution."""

    beads: BeadCount
    contacts: list[str]  # obstacles the robot or the cup touched (and the bowl, named "bowl")
    execution_seconds: float  # the trajectory's duration: the motion, not the hold and settle
    simulated_seconds: float  # everything simulated, settling included
    wall_seconds: float
    max_tracking_error: float  # [rad] largest joint deviation from the plan during the motion
    cup_dropped: bool  # the cup ended more than 2 cm from where the grasp holds it
    moved_obstacles: list[str] = field(default_factory=list)  # obstacles displaced by more than 1 cm

    def to_dict(self) -> dict:
        data = asdict(self)
        data["beads"] = self.beads.to_dict()
        return data


def _pose(matrix: np.ndarray) -> tuple[list[float], list[float]]:
    """Position and xyzw quaternion of a 4x4 pose, as pybullet takes them."""
    from .scene import _quaternion_from_rotation

    return list(map(float, matrix[:3, 3])), list(map(float, _quaternion_from_rotation(matrix[:3, :3])))


def _matrix(position, quaternion, p) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = np.reshape(p.getMatrixFromQuaternion(quaternion), (3, 3))
    m[:3, 3] = position
    return m


def container_shapes(radius: float, height: float, wall: float, segments: int) -> list[dict]:
    """A cup or bowl as primitives in its base frame: a base disc and a ring of wall boxes.

    The ring is the regular polygon inscribed in the outer radius (neighbouring boxes meet at their
    outer corners, so there is no gap), so the container never reaches beyond the cylinder the
    planner checked.
    """
    shapes = [dict(type="cylinder", radius=radius, length=wall, xyz=(0.0, 0.0, wall / 2))]
    mid = radius * np.cos(np.pi / segments) - wall / 2
    half_length = radius * np.sin(np.pi / segments)
    for k in range(segments):
        a = 2 * np.pi * k / segments
        shapes.append(
            dict(
                type="box",
                half_extents=(wall / 2, half_length, height / 2),
                xyz=(mid * np.cos(a), mid * np.sin(a), height / 2),
                yaw=a,
            )
        )
    return shapes


#: pybullet's compound shapes hold at most 16 primitives: createCollisionShapeArray drops the rest
#: silently and createVisualShapeArray crashes the process.
MAX_PRIMITIVES = 16


class PouringSimulation:
    """A scene built in a pybullet world of its own (several can exist side by side)."""

    def __init__(
        self,
        scene: Scene,
        robot: _core.RobotModel,
        settings: SimulationSettings | None = None,
        gui: bool = False,
    ) -> None:
        self.scene = scene
        self.settings = settings or SimulationSettings()
        self.settings.check()
        self.p = _pybullet()
        p = self.p
        with _quiet():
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

    def __enter__(self) -> PouringSimulation:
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
        self.bodies["table"] = self._body(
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
            self.bodies[obstacle.name] = self._body(
                [shape], obstacle.pose.matrix(), mass, (0.55, 0.62, 0.75, 1.0)
            )
        bowl = scene.bowl
        self.bodies["bowl"] = self._body(
            container_shapes(bowl.radius, bowl.height, bowl.wall, s.wall_segments),
            bowl.pose.matrix(),
            s.bowl_mass,
            (0.85, 0.85, 0.80, 1.0),
        )
        self._build_robot()
        cup = scene.cup
        self.bodies["cup"] = self._body(
            container_shapes(cup.radius, cup.height, cup.wall, s.wall_segments),
            cup.pose.matrix(),
            s.cup_mass,
            (0.80, 0.25, 0.20, 1.0),
        )
        self.obstacle_names = [o.name for o in scene.obstacles]
        self.beads: list[int] = []

    def _body(self, shapes: list[dict], pose: np.ndarray, mass: float, rgba) -> int:
        """A rigid body of at most MAX_PRIMITIVES primitives (positions and yaw in the body frame)."""
        p, c = self.p, self.client

        def arrays(items: list[dict]) -> dict:
            return (
                dict(
                    shapeTypes=[p.GEOM_BOX if shape["type"] == "box" else p.GEOM_CYLINDER for shape in items],
                    halfExtents=[list(map(float, shape.get("half_extents", (0, 0, 0)))) for shape in items],
                    radii=[float(shape.get("radius", 0.0)) for shape in items],
                    lengths=[float(shape.get("length", 0.0)) for shape in items],
                ),
                [list(map(float, shape["xyz"])) for shape in items],
                [list(p.getQuaternionFromEuler((0, 0, shape.get("yaw", 0.0)))) for shape in items],
            )

        if len(shapes) > MAX_PRIMITIVES:
            raise ValueError(f"a body is made of at most {MAX_PRIMITIVES} primitives, got {len(shapes)}")
        kinds, positions, orientations = arrays(shapes)
        collision = p.createCollisionShapeArray(
            **kinds,
            collisionFramePositions=positions,
            collisionFrameOrientations=orientations,
            physicsClientId=c,
        )
        visual = p.createVisualShapeArray(
            **kinds,
            rgbaColors=[list(rgba)] * len(shapes),
            meshScales=[[1.0, 1.0, 1.0]] * len(shapes),
            visualFramePositions=positions,
            visualFrameOrientations=orientations,
            physicsClientId=c,
        )
        position, quaternion = _pose(pose)
        return p.createMultiBody(
            baseMass=mass,
            baseCollisionShapeIndex=collision,
            baseVisualShapeIndex=visual,
            basePosition=position,
            baseOrientation=quaternion,
            physicsClientId=c,
        )

    def _build_robot(self) -> None:
        p, c, scene = self.p, self.client, self.scene
        urdf = scene.urdf_path()
        if urdf is None:
            from . import urdf_path

            urdf = Path(urdf_path(scene.robot.urdf))
        position, quaternion = _pose(scene.robot.base_pose.matrix())
        with _quiet():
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
        self.bodies["robot"] = robot
        joints = {}
        links = {p.getBodyInfo(robot, physicsClientId=c)[0].decode(): -1}
        self._fingers: list[tuple[int, float]] = []
        for j in range(p.getNumJoints(robot, physicsClientId=c)):
            info = p.getJointInfo(robot, j, physicsClientId=c)
            joints[info[1].decode()] = (j, info[10])  # index, effort limit
            links[info[12].decode()] = j
            if info[2] == p.JOINT_PRISMATIC and "finger" in info[1].decode():
                self._fingers.append((j, info[11]))
        names = self._model.joint_names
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
        tip = self._model.tip_link
        if tip not in links:
            raise ValueError(f"the simulated robot {urdf} has no link named {tip!r}")
        self.tip_index = links[tip]
        # The links that hold the cup: the tip link and every link below it (hand, fingers).
        below = {self.tip_index}
        for j in range(p.getNumJoints(robot, physicsClientId=c)):
            parent = p.getJointInfo(robot, j, physicsClientId=c)[16]
            if parent in below:
                below.add(j)
        self.hand_links = sorted(below)

    # -- state ------------------------------------------------------------------------------------

    def set_configuration(self, q: np.ndarray) -> None:
        """Place the arm at q (and the fingers at the cup's width), with the cup in the hand."""
        p, c = self.p, self.client
        robot = self.bodies["robot"]
        for index, value in zip(self.joint_indices, q):
            p.resetJointState(robot, index, float(value), physicsClientId=c)
        for index, upper in self._fingers:
            p.resetJointState(robot, index, self._finger_target(upper), physicsClientId=c)

    def hand_pose(self) -> np.ndarray:
        """World pose of the tip link's URDF frame."""
        state = self.p.getLinkState(self.bodies["robot"], self.tip_index, physicsClientId=self.client)
        return _matrix(state[4], state[5], self.p)

    def body_pose(self, name: str) -> np.ndarray:
        position, quaternion = self.p.getBasePositionAndOrientation(
            self.bodies[name], physicsClientId=self.client
        )
        return _matrix(position, quaternion, self.p)

    def grasp(self, q: np.ndarray) -> None:
        """Put the arm at q and fix the cup in the hand at the scene's grasp transform."""
        p, c = self.p, self.client
        self.set_configuration(q)
        hand = self.hand_pose()
        cup_pose = hand @ self.scene.cup.grasp.matrix()
        position, quaternion = _pose(cup_pose)
        p.resetBasePositionAndOrientation(self.bodies["cup"], position, quaternion, physicsClientId=c)
        robot = self.bodies["robot"]
        for link in self.hand_links:
            p.setCollisionFilterPair(robot, self.bodies["cup"], link, -1, 0, physicsClientId=c)
        # Constraint frames are relative to the links' centres of mass.
        info = p.getDynamicsInfo(robot, self.tip_index, physicsClientId=c)
        inertial = _matrix(info[3], info[4], p)
        parent = np.linalg.inv(inertial) @ self.scene.cup.grasp.matrix()
        parent_position, parent_quaternion = _pose(parent)
        self.constraint = p.createConstraint(
            robot,
            self.tip_index,
            self.bodies["cup"],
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
        self._hold(q)

    def fill_cup(self) -> None:
        """Drop the beads into the cup in a jittered column and let them settle."""
        p, c, s = self.p, self.client, self.settings
        if s.beads == 0:
            return
        cup = self.scene.cup
        rng = np.random.default_rng(s.seed)
        r = s.bead_radius
        inner = interior_radius(cup.radius, cup.wall, s.wall_segments) - r * 1.05
        if inner < 0:
            raise ValueError(
                f"beads of radius {r} m do not fit in a cup of radius {cup.radius} m with {cup.wall} m walls"
            )
        # Rings of beads from the wall inward, each bead at least `spacing` from its neighbours (the
        # chord between neighbours, not the arc), a bead in the middle when there is room for it.
        spacing = 2.05 * r
        ring = []
        radius = inner
        while radius >= spacing / 2:
            n = int(np.pi / np.arcsin(min(1.0, spacing / (2 * radius))))
            ring += [
                (radius * np.cos(2 * np.pi * k / n), radius * np.sin(2 * np.pi * k / n)) for k in range(n)
            ]
            radius -= spacing
        innermost = radius + spacing
        if not ring or innermost >= spacing:
            ring.append((0.0, 0.0))
        per_layer = len(ring)
        layers = -(-s.beads // per_layer)
        top = cup.wall + r + spacing * layers
        if top > cup.height:
            raise ValueError(
                f"{s.beads} beads of radius {r} m do not fit in the cup: {per_layer} a layer, they stack "
                f"{top:.3g} m high, above the rim at {cup.height} m"
            )
        collision = p.createCollisionShape(p.GEOM_SPHERE, radius=r, physicsClientId=c)
        visual = p.createVisualShape(
            p.GEOM_SPHERE, radius=r, rgbaColor=[0.75, 0.76, 0.8, 1], physicsClientId=c
        )
        cup_pose = self.body_pose("cup")
        for k in range(s.beads):
            layer, slot = divmod(k, per_layer)
            x, y = ring[slot]
            # Small enough that no two beads start inside each other (each moves less than half the gap).
            jitter = rng.uniform(-1.0, 1.0, 2) * 0.9 * (spacing - 2 * r) / (2 * np.sqrt(2))
            local = np.array([x + jitter[0], y + jitter[1], cup.wall + r * 1.02 + spacing * layer, 1.0])
            position = (cup_pose @ local)[:3]
            bead = p.createMultiBody(
                baseMass=s.bead_mass,
                baseCollisionShapeIndex=collision,
                baseVisualShapeIndex=visual,
                basePosition=list(map(float, position)),
                physicsClientId=c,
            )
            p.changeDynamics(
                bead,
                -1,
                lateralFriction=s.bead_friction,
                rollingFriction=s.bead_rolling_friction,
                spinningFriction=s.bead_rolling_friction,
                restitution=s.bead_restitution,
                physicsClientId=c,
            )
            self.beads.append(bead)
        for name in ("cup", "bowl"):
            p.changeDynamics(self.bodies[name], -1, restitution=s.bead_restitution, physicsClientId=c)

    # -- running ----------------------------------------------------------------------------------

    def _hold(self, q: np.ndarray, velocity: np.ndarray | None = None) -> None:
        p = self.p
        s = self.settings
        n = len(self.joint_indices)
        p.setJointMotorControlArray(
            self.bodies["robot"],
            self.joint_indices,
            p.POSITION_CONTROL,
            targetPositions=list(map(float, q)),
            targetVelocities=[0.0] * n if velocity is None else list(map(float, velocity)),
            forces=self.effort_limits,
            positionGains=[s.position_gain] * n,
            velocityGains=[s.velocity_gain] * n,
            physicsClientId=self.client,
        )
        for index, upper in self._fingers:
            p.setJointMotorControl2(
                self.bodies["robot"],
                index,
                p.POSITION_CONTROL,
                targetPosition=self._finger_target(upper),
                force=20.0,
                physicsClientId=self.client,
            )

    def _finger_target(self, upper: float) -> float:
        """Each finger open by the cup's radius (the fingers close across the cup), within its limit."""
        return min(upper, self.scene.cup.radius)

    def _settle_steps(self) -> int:
        return int(round(self.settings.settle_before / self.settings.time_step))

    def prepare(self, q0: np.ndarray) -> None:
        """The state before the motion: the arm at ``q0`` holding the cup, the beads settled in it."""
        if self._prepared:
            raise RuntimeError("this simulation has already been prepared: a PouringSimulation executes once")
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (self._model.dof,) or not np.all(np.isfinite(q0)):
            raise ValueError(f"expected {self._model.dof} finite joint values, got {q0!r}")
        if not self._model.within_limits(q0, 1e-6):
            raise ValueError("the trajectory's first configuration is outside the robot's joint limits")
        self._prepared = True
        self.grasp(q0)
        self.fill_cup()
        self.step(self._settle_steps())

    def joint_positions(self) -> np.ndarray:
        states = self.p.getJointStates(self.bodies["robot"], self.joint_indices, physicsClientId=self.client)
        return np.array([state[0] for state in states])

    def step(self, count: int = 1) -> None:
        for _ in range(count):
            self.p.stepSimulation(physicsClientId=self.client)

    def _touching(self) -> set[str]:
        p, c = self.p, self.client
        touched = set()
        for name in (*self.obstacle_names, "bowl"):
            body = self.bodies[name]
            for mover in ("robot", "cup"):
                # pybullet also reports pairs a little apart (within its contact margin): only
                # touching counts.
                points = p.getContactPoints(self.bodies[mover], body, physicsClientId=c)
                if any(point[8] <= 0.0 for point in points):
                    touched.add(name)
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
        steps_before = self._settle_steps()
        obstacles_before = {n: self.body_pose(n)[:3, 3] for n in self.obstacle_names}
        t0, duration = float(trajectory.times[0]), float(trajectory.duration)
        steps = int(np.ceil(duration / s.time_step))
        times = t0 + np.minimum(np.arange(1, steps + 1) * s.time_step, duration)
        targets = np.asarray(trajectory.sample(times)).reshape(steps, -1) if steps else np.empty((0, len(q0)))
        velocities = np.gradient(targets, times, axis=0) if steps > 1 else np.zeros_like(targets)
        contacts: set[str] = set()
        worst = 0.0
        for k in range(steps):
            self._hold(targets[k], velocities[k])
            self.step()
            worst = max(worst, float(np.max(np.abs(self.joint_positions() - targets[k]))))
            if k % s.contact_period == 0:
                contacts |= self._touching()
            if on_step is not None:
                on_step(times[k] - t0)
        final = targets[-1] if steps else q0
        self._hold(final)
        steps_after = int(round((s.hold_after + s.settle_after) / s.time_step))
        for k in range(steps_after):
            self.step()
            if k % s.contact_period == 0:
                contacts |= self._touching()
            if on_step is not None:
                on_step(duration + (k + 1) * s.time_step)
        moved = [
            n
            for n in self.obstacle_names
            if np.linalg.norm(self.body_pose(n)[:3, 3] - obstacles_before[n]) > 0.01
        ]
        simulated = (steps_before + steps + steps_after) * s.time_step
        return SimulationResult(
            beads=self.count_beads(),
            contacts=sorted(contacts),
            execution_seconds=duration,
            simulated_seconds=simulated,
            wall_seconds=time.perf_counter() - started,
            max_tracking_error=worst,
            cup_dropped=self._cup_dropped(),
            moved_obstacles=moved,
        )

    def _check_trajectory(self, trajectory: _core.JointTrajectory) -> None:
        dof = len(self.joint_indices)
        if len(trajectory) < 1:
            raise ValueError("the trajectory is empty: nothing to simulate")
        positions, times = np.asarray(trajectory.positions), np.asarray(trajectory.times)
        if positions.ndim != 2 or positions.shape[1] != dof or not np.all(np.isfinite(positions)):
            raise ValueError(f"expected a finite trajectory of {dof} joints, got shape {positions.shape}")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise ValueError("expected finite, increasing trajectory times")

    def _cup_dropped(self) -> bool:
        held = self.hand_pose() @ self.scene.cup.grasp.matrix()
        return bool(np.linalg.norm(held[:3, 3] - self.body_pose("cup")[:3, 3]) > 0.02)

    # -- counting ---------------------------------------------------------------------------------

    def bead_positions(self) -> np.ndarray:
        p, c = self.p, self.client
        return np.array(
            [p.getBasePositionAndOrientation(b, physicsClientId=c)[0] for b in self.beads]
        ).reshape(-1, 3)

    def count_beads(self) -> BeadCount:
        positions = self.bead_positions()
        scene = self.scene
        n = self.settings.wall_segments
        bowl, cup = scene.bowl, scene.cup
        in_bowl = inside_container(positions, self.body_pose("bowl"), bowl.radius, bowl.height, bowl.wall, n)
        in_cup = inside_container(positions, self.body_pose("cup"), cup.radius, cup.height, cup.wall, n)
        # A bead in the cup is not poured, even when the cup itself ended up in the bowl.
        in_bowl &= ~in_cup
        bowl, cup = int(in_bowl.sum()), int(in_cup.sum())
        return BeadCount(total=len(positions), bowl=bowl, cup=cup, elsewhere=len(positions) - bowl - cup)


def interior_radius(radius: float, wall: float, segments: int | None = None) -> float:
    """The radius of the circle inside a container's walls: those of a cylinder, or of the ring of
    ``segments`` wall boxes that container_shapes inscribes in it."""
    return (radius if segments is None else radius * np.cos(np.pi / segments)) - wall


def inside_container(
    points: np.ndarray,
    pose: np.ndarray,
    radius: float,
    height: float,
    wall: float,
    segments: int | None = None,
) -> np.ndarray:
    """Which points lie in a container's interior: inside its walls (see interior_radius), above its
    base, below its rim."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    local = (points - pose[:3, 3]) @ pose[:3, :3]
    radial = np.hypot(local[:, 0], local[:, 1])
    inner = interior_radius(radius, wall, segments)
    return (radial <= inner) & (local[:, 2] >= wall - 1e-3) & (local[:, 2] <= height)


def simulate(
    setup,
    trajectory: _core.JointTrajectory,
    settings: SimulationSettings | None = None,
    gui: bool = False,
) -> SimulationResult:
    """Execute a timed joint trajectory of a planning setup (planning.build_problem) in physics."""
    with PouringSimulation(setup.scene, setup.robot, settings, gui=gui) as simulation:
        return simulation.execute(trajectory)
