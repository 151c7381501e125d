"""
cmaplan's C++ core: robot model, IK, collision, movement primitives, planning.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['CartesianDmp', 'CheckStats', 'CollisionSettings', 'CollisionShape', 'CollisionWorld', 'DEFAULT_ACCELERATION_LIMIT', 'DEFAULT_VELOCITY_LIMIT', 'DeliveryRule', 'Demonstration', 'DmpRollout', 'DmpSettings', 'DtwMethod', 'FeatureSet', 'Generalisation', 'HybridPlanner', 'HybridPlannerSettings', 'IkMode', 'IkResult', 'IkSettings', 'IkSolver', 'IkTrace', 'IkTraceSettings', 'JointTrajectory', 'MAX_SAMPLER_THREADS', 'MIN_DEMONSTRATION_SAMPLES', 'MotorActionProblem', 'ObstaclePotential', 'ObstaclePotentialSettings', 'PlanResult', 'PlanStatus', 'RobotModel', 'ScoreForm', 'ScoreParts', 'ScoreSettings', 'SimilaritySettings', 'Superquadric', 'TaskSpaceRegion', 'TimingSettings', 'TransitionCandidate', 'TransitionSamplerSettings', 'TsrCoordinates', 'ValidationReport', 'ValidationSettings', 'aligned_goal', 'combine_score', 'concatenate_trajectories', 'content_landing', 'delivery_failure', 'dip_travel', 'dtw', 'effective_limits', 'fastdtw', 'forcing_map', 'instruction_set', 'load_demonstration_csv', 'parse_demonstration_csv', 'penalised_weight', 'plan', 'plan_dmp_baseline', 'planner_threads', 'planners', 'promoted_weight', 'retime_timed_path', 'save_demonstration_csv', 'score_rollout', 'set_instruction_set', 'similarity_cost', 'similarity_features', 'supported_instruction_set', 'time_parameterize_path', 'validate_trajectory', 'warping_path_cost']
class RobotModel:
    """
    A serial chain read from a URDF: forward kinematics, Jacobian, limits.
    
    Poses are 4x4 homogeneous matrices in the world frame; configurations are
    arrays of shape (dof,).
    """
    @staticmethod
    def builtin(name: str) -> RobotModel:
        """
        A shipped robot ('panda': panda_link0 to panda_hand; 'kuka_iiwa').
        """
    @staticmethod
    def builtin_names() -> list[str]:
        ...
    @staticmethod
    def builtin_urdf(name: str) -> str:
        """
        The URDF text of a shipped robot.
        """
    @staticmethod
    def from_urdf_file(path: str, base_link: str, tip_link: str, *, tool: typing.Any = None, base_pose: typing.Any = None, acceleration_limits: typing.Any = None) -> RobotModel:
        """
        Load the chain from base_link to tip_link of a URDF file. Raises FileNotFoundError or ValueError.
        """
    @staticmethod
    def from_urdf_string(urdf: str, base_link: str, tip_link: str, *, tool: typing.Any = None, base_pose: typing.Any = None, acceleration_limits: typing.Any = None) -> RobotModel:
        """
        Parse URDF text. Raises ValueError for malformed XML or unknown links.
        """
    def __repr__(self) -> str:
        ...
    def jacobian(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, n]"]:
        """
        Geometric Jacobian (6, dof) of the tool frame in the world: rows [v; omega].
        """
    def link_pose(self, q: typing.Any, link: str) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    def link_poses(self, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        World pose of every link, in link_names order: shape (links, 4, 4).
        """
    def tool_pose(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        Tool pose (4x4) in the world.
        """
    def tool_poses(self, qs: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Tool poses for a batch of configurations (m, dof) -> (m, 4, 4).
        """
    def with_base_pose(self, base_pose: typing.Any) -> RobotModel:
        """
        A copy with the base placed elsewhere in the world.
        """
    def with_tool(self, tool: typing.Any) -> RobotModel:
        """
        A copy with another fixed tool frame after the tip.
        """
    def within_limits(self, q: typing.Any, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> bool:
        ...
    @property
    def acceleration_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Acceleration limits; 0 where unknown (URDF has no such field).
        """
    @property
    def base_link(self) -> str:
        ...
    @property
    def base_pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def joint_names(self) -> list[str]:
        ...
    @property
    def link_names(self) -> list[str]:
        ...
    @property
    def lower_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def tip_link(self) -> str:
        ...
    @property
    def tool(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def upper_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def velocity_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class IkMode:
    """
    TRAC-IK's solve types: first solution, or nearest the seed within the budget.
    
    Members:
    
      SPEED
    
      DISTANCE
    """
    DISTANCE: typing.ClassVar[IkMode]
    SPEED: typing.ClassVar[IkMode]
    __members__: typing.ClassVar[dict[str, IkMode]]
    @typing.overload
    def __eq__(self, other: IkMode) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: IkMode) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class IkSettings:
    """
    Budget, tolerances and mode of an IkSolver.
    """
    mode: IkMode
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def distance_solutions(self) -> int:
        """
        DISTANCE mode: stop after this many solutions (0: use the whole budget)
        """
    @distance_solutions.setter
    def distance_solutions(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        Newton iterations per attempt, 1 to 10000
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_restarts(self) -> int:
        """
        random restarts per solve, at most 100000; < 0: until timeout
        """
    @max_restarts.setter
    def max_restarts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def orientation_tolerance(self) -> float:
        """
        [rad]
        """
    @orientation_tolerance.setter
    def orientation_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_tolerance(self) -> float:
        """
        [m]
        """
    @position_tolerance.setter
    def position_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def timeout(self) -> float:
        """
        wall-clock budget per solve [s], 0 to 60; 0: none (max_restarts ends the solve)
        """
    @timeout.setter
    def timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class IkTraceSettings:
    """
    Continuity bound and retries of IkSolver.trace.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def local_restarts(self) -> int:
        """
        perturbed retries per waypoint, 0 to 10000
        """
    @local_restarts.setter
    def local_restarts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_joint_jump(self) -> float:
        """
        largest |dq_i| between waypoints
        """
    @max_joint_jump.setter
    def max_joint_jump(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def null_space_steps(self) -> int:
        """
        the first 2 x this many retries swing the arm along its self-motion by +-1, +-2, ... restart_spread; 0: all at random
        """
    @null_space_steps.setter
    def null_space_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def restart_spread(self) -> float:
        """
        std-dev of the perturbations
        """
    @restart_spread.setter
    def restart_spread(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class IkResult:
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def attempts(self) -> int:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def orientation_error(self) -> float:
        ...
    @property
    def position_error(self) -> float:
        ...
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def success(self) -> bool:
        ...
class IkTrace:
    def __repr__(self) -> str:
        ...
    @property
    def completion(self) -> float:
        ...
    @property
    def max_jump(self) -> float:
        ...
    @property
    def path(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def traced(self) -> int:
        ...
class IkSolver:
    """
    Damped least-squares IK with random restarts (one per thread).
    """
    settings: IkSettings
    def __init__(self, robot: RobotModel, settings: typing.Any = None) -> None:
        ...
    def random_configuration(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def reseed(self, seed: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def solve(self, target: typing.Any, seed: typing.Any) -> IkResult:
        """
        Solve for a 4x4 tool pose from a seed configuration; Ctrl-C raises KeyboardInterrupt.
        """
    def trace(self, poses: typing.Any, seed: typing.Any, settings: typing.Any = None) -> IkTrace:
        """
        Follow poses (m, 4, 4) from a seed, bounded joint jumps; returns path, completion, max_jump.
        Ctrl-C raises KeyboardInterrupt.
        """
    @property
    def robot(self) -> RobotModel:
        ...
class CollisionShape:
    """
    A collision primitive: box (full extents), cylinder (radius, length along its z)
    or sphere (radius), placed by a 4x4 `origin` in the frame that carries it.
    
    Build one with CollisionShape.box / .cylinder / .sphere.
    """
    @staticmethod
    def box(size: typing.Any, origin: typing.Any = None) -> CollisionShape:
        """
        A box with full extents size (3,) [m], centred on origin (4x4, default identity).
        """
    @staticmethod
    def cylinder(radius: typing.SupportsFloat | typing.SupportsIndex, length: typing.SupportsFloat | typing.SupportsIndex, origin: typing.Any = None) -> CollisionShape:
        """
        A cylinder of radius and length [m] along origin's z axis, centred on origin.
        """
    @staticmethod
    def sphere(radius: typing.SupportsFloat | typing.SupportsIndex, origin: typing.Any = None) -> CollisionShape:
        """
        A sphere of radius [m] centred on origin.
        """
    def __repr__(self) -> str:
        ...
    @property
    def mesh(self) -> str:
        ...
    @property
    def origin(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        box: (x, y, z); cylinder: (radius, length, 0); sphere: (radius, 0, 0).
        """
    @property
    def type(self) -> str:
        """
        'box', 'cylinder', 'sphere' or 'mesh'.
        """
class CollisionSettings:
    """
    How CollisionWorld builds its default allowed-collision matrix.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def default_configuration(self) -> list[float]:
        """
        link pairs in contact here are allowed; empty: mid-range
        """
    @default_configuration.setter
    def default_configuration(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def self_collision_samples(self) -> int:
        """
        random configurations that find never/always colliding link pairs, 0 to 100000
        """
    @self_collision_samples.setter
    def self_collision_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sphere_model(self) -> bool:
        """
        test bodies and shape pairs on covering spheres before FCL, FCL only where they touch (same answers)
        """
    @sphere_model.setter
    def sphere_model(self, arg0: bool) -> None:
        ...
class CheckStats:
    """
    Query counters of a CollisionWorld (summed over threads).
    """
    def __repr__(self) -> str:
        ...
    @property
    def batch_decided(self) -> int:
        """
        states of batched checks (are_valid, is_motion_valid) that the spheres alone decided
        """
    @property
    def bound_culled(self) -> int:
        """
        shape pairs decided by bounds alone
        """
    @property
    def narrow_phase(self) -> int:
        """
        FCL collide/distance calls
        """
    @property
    def sphere_culled(self) -> int:
        """
        body-obstacle and shape pairs the sphere model found apart
        """
    @property
    def states(self) -> int:
        """
        configurations checked
        """
class CollisionWorld:
    """
    A robot's primitive collision geometry, objects attached to its tool frame and static obstacles,
    checked with FCL after bounding-box culling.
    
    Names are shared by robot links, attached objects and obstacles and must be unique. The default
    allowed-collision matrix allows adjacent links, links on one chain frame, and link pairs that never
    or always collide over random samples (MoveIt Setup Assistant style). Queries are thread-safe;
    are_valid and is_motion_valid release the GIL.
    """
    def __init__(self, robot: RobotModel, settings: typing.Any = None) -> None:
        """
        Raises ValueError when a link has mesh collision geometry (primitives are needed).
        """
    def __repr__(self) -> str:
        ...
    def add_box(self, name: str, size: typing.Any, pose: typing.Any = None) -> None:
        """
        Add a box obstacle.
        
        Parameters
        ----------
        name : str
            Unique among links, attached objects and obstacles.
        size : array_like, shape (3,)
            Full extents [m].
        pose : array_like, shape (4, 4), optional
            The box's centre and axes in the world; identity by default.
        """
    def add_cylinder(self, name: str, radius: typing.SupportsFloat | typing.SupportsIndex, length: typing.SupportsFloat | typing.SupportsIndex, pose: typing.Any = None) -> None:
        """
        Add a cylinder obstacle, axis along pose's z, centred on pose (4x4).
        """
    def add_obstacle(self, name: str, shape: CollisionShape, pose: typing.Any = None) -> None:
        """
        Add a static obstacle: a CollisionShape placed by pose (4x4, default identity).
        """
    def add_sphere(self, name: str, radius: typing.SupportsFloat | typing.SupportsIndex, pose: typing.Any = None) -> None:
        """
        Add a sphere obstacle centred on pose.
        """
    def allow_collision(self, a: str, b: str) -> None:
        """
        Allow contact between two named bodies (links, attached objects, obstacles).
        """
    def allow_default_collisions(self, q: typing.Any) -> list[tuple[str, str]]:
        """
        Allow every link pair in contact at q; returns those pairs.
        """
    def are_valid(self, qs: typing.Any) -> numpy.typing.NDArray[numpy.bool]:
        """
        is_valid for a batch, the same answers, without the GIL: 8 (AVX2) or 16 (AVX-512) configurations
        at a time, one per vector lane, decided on the sphere model where it can be and exactly elsewhere.
        
        Parameters
        ----------
        qs : array_like, shape (m, dof)
        
        Returns
        -------
        numpy.ndarray of bool, shape (m,)
        """
    def attach(self, name: str, shapes: collections.abc.Iterable, touch_links: collections.abc.Sequence[str] = []) -> None:
        """
        Fix an object to the robot's tool frame.
        
        Parameters
        ----------
        name : str
        shapes : list of CollisionShape or dict
            Primitives with origins in the tool frame; a dict reads {'type': 'box', 'size': (3,)},
            {'type': 'cylinder', 'radius': r, 'length': l} or {'type': 'sphere', 'radius': r}, each
            with an optional 'origin' (4, 4).
        touch_links : list of str
            Robot links allowed to touch the object (the hand and fingers holding it).
        """
    def attached_clear(self, tool_pose: typing.Any) -> bool:
        """
        Whether the attached objects, with the robot's tool frame at tool_pose (4x4, world), touch no
        obstacle; the arm is not looked at (a cheap test before IK).
        """
    def clear_obstacles(self) -> None:
        ...
    def clearance(self, q: typing.Any) -> float:
        """
        Smallest distance [m] over the disallowed pairs; <= 0 when in contact (minus the penetration
        estimate), inf when nothing is checked.
        """
    def compute_never_colliding_pairs(self, samples: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
        """
        Allow the link pairs that collide in none or all of `samples` random configurations;
        returns {'samples', 'never_colliding', 'always_colliding'} with lists of name pairs.
        """
    def contacts(self, q: typing.Any) -> list[tuple[str, str]]:
        """
        Disallowed body pairs in contact at q, each once.
        
        Parameters
        ----------
        q : array_like, shape (dof,)
        
        Returns
        -------
        list of (str, str)
            (moving body, other body): a link or attached object, then an obstacle, link or attached object.
        """
    def copy(self) -> CollisionWorld:
        """
        An independent copy (obstacles, attached objects, allowed-collision matrix), without rebuilding it.
        """
    def detach(self, name: str) -> None:
        ...
    def detach_all(self) -> None:
        ...
    def disallow_collision(self, a: str, b: str) -> None:
        ...
    def hand_clear(self, tool_pose: typing.Any) -> bool:
        """
        attached_clear, and the links on the chain's last frame with them (the hand and its fingers): the
        bodies that the tool pose alone places.
        """
    def in_collision(self, q: typing.Any) -> bool:
        """
        Any disallowed pair in contact (joint limits not looked at).
        """
    def is_collision_allowed(self, a: str, b: str) -> bool:
        ...
    def is_motion_valid(self, q0: typing.Any, q1: typing.Any, resolution: typing.SupportsFloat | typing.SupportsIndex = 0.02) -> bool:
        """
        Checks the straight joint-space segment at steps of at most resolution [rad] (max-norm), ends included.
        """
    def is_valid(self, q: typing.Any) -> bool:
        """
        Whether q is within the joint limits and collision-free.
        
        Parameters
        ----------
        q : array_like, shape (dof,)
        
        Returns
        -------
        bool
        """
    def remove_obstacle(self, name: str) -> None:
        ...
    def reset_stats(self) -> None:
        ...
    @property
    def attached_names(self) -> list[str]:
        ...
    @property
    def body_names(self) -> list[str]:
        """
        Links, attached objects, obstacles.
        """
    @property
    def obstacle_names(self) -> list[str]:
        ...
    @property
    def robot(self) -> RobotModel:
        ...
    @property
    def stats(self) -> CheckStats:
        ...
class Demonstration:
    """
    A time-stamped sequence of tool poses (what a movement primitive imitates).
    
    Attributes: t (n,) [s], poses (n, 4, 4), positions (n, 3), quaternions (n, 4)
    in x, y, z, w order, sign-continuous with the first w >= 0.
    """
    @staticmethod
    def from_arrays(t: typing.Any, positions: typing.Any, quaternions: typing.Any, *, source: str = 'arrays') -> Demonstration:
        """
        From t (n,), positions (n, 3) and quaternions (n, 4) in x, y, z, w order, with the CSV loader's
        checks; errors name `source` and the sample index.
        """
    @staticmethod
    def load_csv(path: str) -> Demonstration:
        """
        Read a CSV demonstration (header t,x,y,z,qx,qy,qz,qw). Raises FileNotFoundError, ValueError.
        """
    @staticmethod
    def parse_csv(text: str, source_name: str = '<string>') -> Demonstration:
        ...
    def __init__(self, t: typing.Any, poses: typing.Any) -> None:
        """
        From times (n,) and poses (n, 4, 4): strictly increasing finite times, n >= 10.
        """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def save_csv(self, path: str) -> None:
        ...
    def to_csv(self) -> str:
        """
        The CSV text (full precision).
        """
    @property
    def duration(self) -> float:
        """
        t[-1] - t[0] [s].
        """
    @property
    def poses(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Tool poses (n, 4, 4).
        """
    @property
    def positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Positions (n, 3) [m].
        """
    @property
    def quaternions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Orientations (n, 4), x, y, z, w, sign-continuous, first w >= 0.
        """
    @property
    def t(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Sample times (n,) [s].
        """
class FeatureSet:
    """
    Features that similarity_cost compares.
    
    Members:
    
      TRANSLATION_2D : radial horizontal distance from the goal, height relative to the goal (the paper's text)
    
      ORIENTATION_AWARE : squared planar distance and height relative to the final point, quaternion (the authors' code)
    
      SHAPE : planar distance and height relative to the final point over the motion's extent, quaternion or symmetry axis (the default)
    """
    ORIENTATION_AWARE: typing.ClassVar[FeatureSet]
    SHAPE: typing.ClassVar[FeatureSet]
    TRANSLATION_2D: typing.ClassVar[FeatureSet]
    __members__: typing.ClassVar[dict[str, FeatureSet]]
    @typing.overload
    def __eq__(self, other: FeatureSet) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: FeatureSet) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class DtwMethod:
    """
    Exact (optionally banded) DTW or FastDTW.
    
    Members:
    
      EXACT
    
      FASTDTW
    """
    EXACT: typing.ClassVar[DtwMethod]
    FASTDTW: typing.ClassVar[DtwMethod]
    __members__: typing.ClassVar[dict[str, DtwMethod]]
    @typing.overload
    def __eq__(self, other: DtwMethod) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: DtwMethod) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SimilaritySettings:
    """
    Features and DTW variant of similarity_cost.
    """
    features: FeatureSet
    method: DtwMethod
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def downsample(self) -> int:
        """
        keep every k-th pose; 0: 1 for TRANSLATION_2D, 8 for ORIENTATION_AWARE and SHAPE
        """
    @downsample.setter
    def downsample(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def radius(self) -> int:
        """
        FASTDTW radius
        """
    @radius.setter
    def radius(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def symmetry_axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        SHAPE: a tool-frame axis the tool is symmetric about, or zero
        """
    @symmetry_axis.setter
    def symmetry_axis(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def window(self) -> int:
        """
        EXACT: Sakoe-Chiba half-width in samples; < 0: none
        """
    @window.setter
    def window(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class Generalisation:
    """
    How a CartesianDmp's forcing term follows a new start and goal (DMP++ rotation-dilatation).
    
    Members:
    
      ROTATION_DILATATION : S = s R, R the minimal rotation between the learned and the new g - x0
    
      Z_ROTATION_DILATATION : S = R_z diag(s_h, s_h, s_v): rotation about world z, horizontal and vertical extents scaled apart
    
      Z_ROTATION_HORIZONTAL_DILATATION : S = R_z diag(s_h, s_h, 1): as Z_ROTATION_DILATATION, the vertical part as learned
    
      NONE : S = I: the forcing term as learned
    """
    NONE: typing.ClassVar[Generalisation]
    ROTATION_DILATATION: typing.ClassVar[Generalisation]
    Z_ROTATION_DILATATION: typing.ClassVar[Generalisation]
    Z_ROTATION_HORIZONTAL_DILATATION: typing.ClassVar[Generalisation]
    __members__: typing.ClassVar[dict[str, Generalisation]]
    @typing.overload
    def __eq__(self, other: Generalisation) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Generalisation) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class DmpSettings:
    """
    Parameters of a CartesianDmp (times in s, lengths in m).
    """
    generalisation: Generalisation
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def alpha_s(self) -> float:
        """
        canonical decay (4)
        """
    @alpha_s.setter
    def alpha_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def damping(self) -> float:
        """
        D; < 0: 2 sqrt(K)
        """
    @damping.setter
    def damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dt(self) -> float:
        """
        rollout step (0.01); <= 0: the demonstration's mean step
        """
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_extent(self) -> float:
        """
        start-goal vectors shorter than this are zero [m]
        """
    @min_extent.setter
    def min_extent(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def n_basis(self) -> int:
        """
        Gaussian basis functions per dimension (50)
        """
    @n_basis.setter
    def n_basis(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def regularisation(self) -> float:
        """
        ridge coefficient (1e-8)
        """
    @regularisation.setter
    def regularisation(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rotate_orientation_forcing(self) -> bool:
        """
        rotate the orientation forcing term by R too (True)
        """
    @rotate_orientation_forcing.setter
    def rotate_orientation_forcing(self, arg0: bool) -> None:
        ...
    @property
    def settle_time(self) -> float:
        """
        extra time after tau to settle on the goal (0)
        """
    @settle_time.setter
    def settle_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def smoothing_window(self) -> int:
        """
        odd moving-average window on the demonstration's derivatives; <= 1: none
        """
    @smoothing_window.setter
    def smoothing_window(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stiffness(self) -> float:
        """
        K (1050)
        """
    @stiffness.setter
    def stiffness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def substeps(self) -> int:
        """
        integration sub-steps per rollout step (1)
        """
    @substeps.setter
    def substeps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def tau(self) -> float:
        """
        execution time; <= 0: the demonstration's duration
        """
    @tau.setter
    def tau(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torque_gain(self) -> float:
        """
        gain on the control points' obstacle torque (0: position only)
        """
    @torque_gain.setter
    def torque_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ObstaclePotentialSettings:
    """
    Gains, superquadric fitting and guards of the volumetric obstacle potentials (Ginesi et al. 2019, 2021).
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def box_exponents(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[3, 1]"]:
        """
        powers 2 n_i of a box's superquadric (even, >= 2)
        """
    @box_exponents.setter
    def box_exponents(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.int32, "[3, 1]"]) -> None:
        ...
    @property
    def cutoff_isopotential(self) -> float:
        """
        obstacles with C >= this are skipped
        """
    @cutoff_isopotential.setter
    def cutoff_isopotential(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cylinder_axial_exponent(self) -> int:
        """
        power along a cylinder's axis (even, >= 2)
        """
    @cylinder_axial_exponent.setter
    def cylinder_axial_exponent(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def dynamic_beta(self) -> float:
        """
        beta (2)
        """
    @dynamic_beta.setter
    def dynamic_beta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dynamic_eta(self) -> float:
        """
        eta of the dynamic term (0.5)
        """
    @dynamic_eta.setter
    def dynamic_eta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dynamic_gain(self) -> float:
        """
        lambda (10)
        """
    @dynamic_gain.setter
    def dynamic_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def enclose(self) -> bool:
        """
        inflate the superquadric to contain corners and rims
        """
    @enclose.setter
    def enclose(self, arg0: bool) -> None:
        ...
    @property
    def margin(self) -> float:
        """
        added to half extents and radii [m]
        """
    @margin.setter
    def margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_force(self) -> float:
        """
        cap on |phi| per obstacle
        """
    @max_force.setter
    def max_force(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_isopotential(self) -> float:
        """
        clamp of C from below
        """
    @min_isopotential.setter
    def min_isopotential(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def static_eta(self) -> float:
        """
        eta of the static term (1)
        """
    @static_eta.setter
    def static_eta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def static_gain(self) -> float:
        """
        A (10)
        """
    @static_gain.setter
    def static_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Superquadric:
    """
    Superquadric isopotential C(x) = sum_i (y_i / a_i)^(e_i) - 1 in an obstacle's own frame.
    """
    def __init__(self, pose: typing.Any, semi_axes: typing.Any, exponents: typing.Any) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def gradient(self, point: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        grad C (3,) at a world point (3,).
        """
    def value(self, points: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        C at world points (m, 3) -> (m,): < 0 inside, 0 on the surface, > 0 outside.
        """
    @property
    def exponents(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[3, 1]"]:
        ...
    @property
    def pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def semi_axes(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class ObstaclePotential:
    """
    The potential field of a scene's boxes, cylinders and spheres: static and dynamic superquadric potentials
    (Ginesi et al., ICAR 2019 and JIRS 2021), evaluated in each obstacle's own frame.
    
    Parameters
    ----------
    obstacles : CollisionWorld or list, optional
        a CollisionWorld's obstacles, or items (type, size, pose) with type 'box' (size: full extents (3,)),
        'cylinder' (size: (radius, length), axis local z) or 'sphere' (size: radius), or (CollisionShape,
        pose); pose (4, 4) in the world, the shape's origin applied after it.
    settings : ObstaclePotentialSettings, optional
    """
    def __init__(self, obstacles: typing.Any = None, settings: typing.Any = None) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def add(self, type: typing.Any, size: typing.Any, pose: typing.Any) -> None:
        """
        Fit and add one obstacle.
        """
    def dynamic_force(self, x: typing.Any, v: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        -grad_x U_D (3,) at fixed velocity, unclamped.
        """
    def dynamic_potential(self, x: typing.Any, v: typing.Any) -> float:
        """
        U_D = sum lambda (-cos theta)^beta |v| / C^eta (only toward an obstacle).
        """
    def force(self, x: typing.Any, v: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        What a rollout applies: static + dynamic with cutoff, clamp and cap (3,).
        """
    def isopotential(self, points: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        C of every obstacle at world points (m, 3) -> (m, obstacles).
        """
    def min_isopotential(self, points: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Smallest C over the obstacles at points (m, 3) -> (m,).
        """
    def static_force(self, x: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        -grad U_S (3,), unclamped.
        """
    def static_potential(self, x: typing.Any) -> float:
        """
        U_S = sum A exp(-eta C) / C at a point (3,) outside every obstacle.
        """
    @property
    def settings(self) -> ObstaclePotentialSettings:
        ...
    @property
    def superquadrics(self) -> list[Superquadric]:
        ...
class DmpRollout:
    """
    One rollout: times, poses, quaternions and velocities at every step.
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def angular_velocities(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, 3) in the world [rad/s]
        """
    @property
    def linear_velocities(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, 3) [m/s]
        """
    @property
    def poses(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, 4, 4)
        """
    @property
    def quaternions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, 4) unit, sign-continuous, ordered (qx, qy, qz, qw)
        """
    @property
    def times(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) [s]
        """
class CartesianDmp:
    """
    Obstacle-aware Cartesian DMP learned from one demonstration.
    
    Position: tau dv/dt = K (g - x) - D v - K (g - x0) s + K S f(s) + phi (Park 2008, Hoffmann 2009), with the
    DMP++ rotation-dilatation S (Ginesi 2021) and volumetric obstacle forces phi; orientation: unit
    quaternions in angular-velocity form (Ude et al. 2014). Usage: imitate(t, poses); configure(start, goal);
    t, poses = rollout(obstacles, control_points).
    
    Parameters
    ----------
    settings : DmpSettings, optional
    """
    def __init__(self, settings: typing.Any = None) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def configure(self, *, start: typing.Any, goal: typing.Any) -> None:
        """
        Set the boundary poses (4, 4) of later rollouts. Raises ValueError when the goal position equals the
        start position while the demonstration moved and the generalisation needs a direction.
        """
    def forcing(self, s: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Forcing term f(s) (6,): position then orientation.
        """
    def imitate(self, t: typing.Any, poses: typing.Any) -> None:
        """
        Learn from a demonstration.
        
        Parameters
        ----------
        t : array, shape (n,)
            strictly increasing times [s], n >= 3
        poses : array, shape (n, 4, 4)
            tool poses
        """
    def rollout(self, obstacles: typing.Any = None, control_points: typing.Any = None, *, potential_settings: typing.Any = None) -> tuple:
        """
        Roll out from the configured start to the goal.
        
        Parameters
        ----------
        obstacles : ObstaclePotential, CollisionWorld or list of (type, size, pose) / (CollisionShape, pose)
        control_points : array, shape (k, 3), optional
            offsets in the tool frame pushed away from the obstacles (default: the tool origin)
        potential_settings : ObstaclePotentialSettings, optional
            for a list of obstacles
        
        Returns
        -------
        t : array, shape (m,)
        poses : array, shape (m, 4, 4)
        """
    def rollout_detailed(self, obstacles: typing.Any = None, control_points: typing.Any = None, *, potential_settings: typing.Any = None) -> DmpRollout:
        """
        As rollout(), returning a DmpRollout with velocities.
        """
    def template_rollout(self) -> tuple:
        """
        The template motion used for scoring: the demonstration's own boundary poses, no obstacles -> (t, poses).
        """
    @property
    def demonstration_goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def demonstration_start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def dt(self) -> float:
        """
        rollout step [s]
        """
    @property
    def forcing_map(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        S (3, 3) for the configured start and goal
        """
    @property
    def goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def settings(self) -> DmpSettings:
        ...
    @property
    def start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def steps(self) -> int:
        """
        rollout steps (a rollout has steps + 1 points)
        """
    @property
    def tau(self) -> float:
        """
        execution time [s]
        """
    @property
    def trained(self) -> bool:
        ...
    @property
    def weights(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (n_basis, 6)
        """
class TsrCoordinates:
    """
    How rows 0 and 1 of Bw read: CARTESIAN (x, y) or CYLINDRICAL (radius, azimuth about
    w's z axis).
    
    Members:
    
      CARTESIAN
    
      CYLINDRICAL
    """
    CARTESIAN: typing.ClassVar[TsrCoordinates]
    CYLINDRICAL: typing.ClassVar[TsrCoordinates]
    __members__: typing.ClassVar[dict[str, TsrCoordinates]]
    @typing.overload
    def __eq__(self, other: TsrCoordinates) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TsrCoordinates) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class TaskSpaceRegion:
    """
    A Task Space Region (Berenson, Srinivasa, Kuffner, IJRR 2011).
    
    Poses e with T0_w^-1 e Tw_e^-1 = D and D's (x, y, z, roll, pitch, yaw) within Bw, where
    R = Rz(yaw) Ry(pitch) Rx(roll). Angles compare modulo 2 pi; a range spans at most 2 pi.
    
    Parameters
    ----------
    T0_w : (4, 4) array
        The region's frame w in the world.
    Tw_e : (4, 4) array
        The end-effector frame in w's displaced frame.
    Bw : (6, 2) array
        Lower and upper bounds [m, rad] per coordinate.
    coordinates : TsrCoordinates
        CYLINDRICAL reads rows 0 and 1 as radius and azimuth.
    """
    def __init__(self, T0_w: typing.Any, Tw_e: typing.Any, Bw: typing.Any, coordinates: TsrCoordinates = ...) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def contains(self, pose: typing.Any, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> bool:
        """
        True when distance(pose) <= tolerance.
        """
    def distance(self, pose: typing.Any) -> float:
        """
        Norm of the excess of a (4, 4) pose beyond the bounds [m and rad mixed]; 0 inside.
        """
    def distances(self, poses: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        distance() of each pose of an (m, 4, 4) array; returns (m,).
        """
    def excess(self, pose: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The (6,) excess (dx, dy, dz, droll, dpitch, dyaw) beyond the bounds in w; its norm is distance().
        """
    def relaxed(self, step: typing.Any) -> TaskSpaceRegion:
        """
        A copy with the bounds widened by step (6,) >= 0 on each side; angular ranges stop at 2 pi.
        """
    def sample(self, n: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        Draw n poses, each coordinate uniform within Bw (area-uniform for CYLINDRICAL).
        
        Returns
        -------
        (n, 4, 4) array
            End-effector poses in the world; the same seed gives the same poses.
        """
    @property
    def Bw(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def T0_w(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def Tw_e(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def centre(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        the pose at the middle of every bound
        """
    @property
    def coordinates(self) -> TsrCoordinates:
        ...
class JointTrajectory:
    """
    Timed joint-space samples, linear between samples.
    
    Finite differences: velocity on interval k is (q[k+1] - q[k]) / (t[k+1] - t[k]);
    acceleration at an interior sample 2 (v[k] - v[k-1]) / (t[k+1] - t[k-1]); the
    trajectory rests before its first and after its last sample.
    """
    def __init__(self, times: typing.Any, positions: typing.Any) -> None:
        """
        Build from times (n,) [s] and positions (n, dof). Only the shapes are checked here;
        validate_trajectory reports NaN or times that do not increase.
        """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def accelerations(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Acceleration at every sample (rest at both ends), shape (n, dof).
        """
    def sample(self, t: typing.Any) -> typing.Any:
        """
        Position at time t (dof,), or at times t (m,) -> (m, dof), by linear interpolation; held at
        the ends outside [times[0], times[-1]].
        """
    def velocities(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Velocity on every interval, shape (n - 1, dof).
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def duration(self) -> float:
        """
        Last time minus first time [s].
        """
    @property
    def positions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Configurations, shape (n, dof).
        """
    @property
    def times(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Sample times, shape (n,) [s].
        """
class TimingSettings:
    """
    How fast a time parameterisation may move.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def acceleration_scale(self) -> float:
        """
        fraction of the acceleration limits, (0, 1]
        """
    @acceleration_scale.setter
    def acceleration_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def resolution(self) -> float:
        """
        largest joint step between samples when densifying a path [rad]
        """
    @resolution.setter
    def resolution(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def velocity_scale(self) -> float:
        """
        fraction of the velocity limits, (0, 1]
        """
    @velocity_scale.setter
    def velocity_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ValidationSettings:
    """
    What validate_trajectory checks, and how strictly.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def acceleration_tolerance(self) -> float:
        """
        allowed overshoot factor, >= 1
        """
    @acceleration_tolerance.setter
    def acceleration_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def check_dynamics(self) -> bool:
        """
        check finite-difference velocities and accelerations
        """
    @check_dynamics.setter
    def check_dynamics(self, arg0: bool) -> None:
        ...
    @property
    def check_limits(self) -> bool:
        """
        check joint position limits
        """
    @check_limits.setter
    def check_limits(self, arg0: bool) -> None:
        ...
    @property
    def max_joint_step(self) -> float:
        """
        largest allowed joint change between consecutive samples [rad]
        """
    @max_joint_step.setter
    def max_joint_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_problems(self) -> int:
        """
        problems listed (all are counted)
        """
    @max_problems.setter
    def max_problems(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def resolution(self) -> float:
        """
        joint step of the edge checks [rad]
        """
    @resolution.setter
    def resolution(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def upright_axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        axis (3,) in the tool frame that must stay along the world's +z
        """
    @upright_axis.setter
    def upright_axis(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def upright_begin(self) -> int:
        """
        first sample of the upright range
        """
    @upright_begin.setter
    def upright_begin(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def upright_end(self) -> int:
        """
        end (exclusive) of the upright range
        """
    @upright_end.setter
    def upright_end(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def upright_tolerance(self) -> float:
        """
        [rad]
        """
    @upright_tolerance.setter
    def upright_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def velocity_tolerance(self) -> float:
        """
        allowed overshoot factor, >= 1
        """
    @velocity_tolerance.setter
    def velocity_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ValidationReport:
    """
    The outcome of validate_trajectory; true when valid.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __str__(self) -> str:
        ...
    def summary(self) -> str:
        ...
    @property
    def problem_count(self) -> int:
        """
        All problems found.
        """
    @property
    def problems(self) -> list[str]:
        """
        The first max_problems problems, e.g. 'sample 41: in collision (panda_hand - box)'.
        """
    @property
    def valid(self) -> bool:
        ...
class ScoreForm:
    """
    The paper's weighted sum, or the form the authors' code computed.
    
    Members:
    
      PAPER
    
      AUTHORS_CODE
    """
    AUTHORS_CODE: typing.ClassVar[ScoreForm]
    PAPER: typing.ClassVar[ScoreForm]
    __members__: typing.ClassVar[dict[str, ScoreForm]]
    @typing.overload
    def __eq__(self, other: ScoreForm) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ScoreForm) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ScoreSettings:
    """
    Weights and threshold of W = w1/D + w2/c_dis + w3 c_comp.
    """
    form: ScoreForm
    similarity: SimilaritySettings
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def gamma(self) -> float:
        ...
    @gamma.setter
    def gamma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_completion(self) -> float:
        ...
    @min_completion.setter
    def min_completion(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_distance(self) -> float:
        ...
    @min_distance.setter
    def min_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_jump(self) -> float:
        ...
    @min_jump.setter
    def min_jump(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reference_distance(self) -> float:
        """
        D's unit: W takes w1 * reference_distance / D
        """
    @reference_distance.setter
    def reference_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w1(self) -> float:
        ...
    @w1.setter
    def w1(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w2(self) -> float:
        ...
    @w2.setter
    def w2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w3(self) -> float:
        ...
    @w3.setter
    def w3(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ScoreParts:
    def __repr__(self) -> str:
        ...
    @property
    def accepted(self) -> bool:
        ...
    @property
    def completion(self) -> float:
        ...
    @property
    def discontinuity(self) -> float:
        ...
    @property
    def dtw(self) -> float:
        ...
    @property
    def score(self) -> float:
        ...
class DeliveryRule:
    """
    What the executed part of a DMP motion must do for the action to be delivered.
    """
    over_opening: bool
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def dip_centre(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        world [m]
        """
    @dip_centre.setter
    def dip_centre(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def dip_height(self) -> float:
        """
        [m] world z; -inf: none
        """
    @dip_height.setter
    def dip_height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dip_length(self) -> float:
        """
        [m] the drag down there; 0: one pose
        """
    @dip_length.setter
    def dip_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dip_point(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        tool frame [m]
        """
    @dip_point.setter
    def dip_point(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def dip_radius(self) -> float:
        """
        [m]
        """
    @dip_radius.setter
    def dip_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def landing_radius(self) -> float:
        """
        [m]
        """
    @landing_radius.setter
    def landing_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lift_height(self) -> float:
        """
        [m] world z; -inf: none
        """
    @lift_height.setter
    def lift_height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lift_max_tilt(self) -> float:
        """
        [rad]
        """
    @lift_max_tilt.setter
    def lift_max_tilt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lift_point(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        tool frame [m]
        """
    @lift_point.setter
    def lift_point(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def min_tilt(self) -> float:
        """
        [rad]; 0: none
        """
    @min_tilt.setter
    def min_tilt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def opening_centre(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        world [m]
        """
    @opening_centre.setter
    def opening_centre(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def opening_radius(self) -> float:
        """
        [m]
        """
    @opening_radius.setter
    def opening_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rim_centre(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        tool frame [m]
        """
    @rim_centre.setter
    def rim_centre(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def rim_radius(self) -> float:
        """
        [m]
        """
    @rim_radius.setter
    def rim_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def roll_length(self) -> float:
        """
        [m]; 0: the content is not thrown
        """
    @roll_length.setter
    def roll_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MotorActionProblem:
    """
    A complex motor action to plan: robot holding its tool, scene, DMP, regions.
    """
    def __init__(self, robot: RobotModel, world: CollisionWorld, potential: ObstaclePotential, control_points: typing.Any, dmp: CartesianDmp, transition_region: TaskSpaceRegion, goal_region: TaskSpaceRegion, start: typing.Any, upright_axis: typing.Any = ..., spill_radius: typing.SupportsFloat | typing.SupportsIndex = 0.0, spill_tilt: typing.SupportsFloat | typing.SupportsIndex = 3.141592653589793, goal_approach_offset: typing.SupportsFloat | typing.SupportsIndex = 0.0, heading_axis: typing.Any = None, goal_lateral_offset: typing.SupportsFloat | typing.SupportsIndex = 0.0, goal_lean_angle: typing.SupportsFloat | typing.SupportsIndex = 0.0, delivery: DeliveryRule = ..., clearance_world: CollisionWorld | None = None, trace_clearance_world: CollisionWorld | None = None) -> None:
        ...
    @property
    def clearance_world(self) -> CollisionWorld | None:
        """
        the world with the obstacles grown by the clearance the planned motion keeps, or None
        """
    @property
    def control_points(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        the held object's points (k, 3) in the tool frame that the obstacles repel
        """
    @property
    def delivery(self) -> DeliveryRule:
        """
        a copy of the problem's DeliveryRule
        """
    @property
    def dmp(self) -> CartesianDmp:
        """
        a copy of the problem's trained CartesianDmp
        """
    @property
    def goal_approach_offset(self) -> float:
        """
        [m]
        """
    @property
    def goal_lateral_offset(self) -> float:
        """
        [m]
        """
    @property
    def goal_lean_angle(self) -> float:
        """
        [rad]
        """
    @property
    def heading_axis(self) -> typing.Any:
        """
        the tool axis turned toward the target and along the approach, or None
        """
    @property
    def nominal_goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        the baseline's goal: the goal region's centre, aligned from the start
        """
    @property
    def potential(self) -> ObstaclePotential:
        """
        a copy of the problem's ObstaclePotential (the field its DMP rolls out in)
        """
    @property
    def robot(self) -> RobotModel:
        ...
    @property
    def spill_radius(self) -> float:
        """
        [m]
        """
    @property
    def spill_tilt(self) -> float:
        """
        [rad]
        """
    @property
    def start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def trace_clearance_world(self) -> CollisionWorld | None:
        """
        the world with the obstacles grown by the clearance a transition's traced motion keeps, or None
        """
    @property
    def upright_axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def world(self) -> CollisionWorld:
        ...
class TransitionSamplerSettings:
    """
    IK, tracing, scoring and region relaxation of the transition sampler.
    """
    align_goal_yaw: bool
    score: ScoreSettings
    trace: IkTraceSettings
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def collision_retries(self) -> int:
        """
        more IK solutions from random seeds when the first collides
        """
    @collision_retries.setter
    def collision_retries(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def draws_ahead(self) -> int:
        """
        draws chosen ahead of their outcomes (what the threads evaluate at once)
        """
    @draws_ahead.setter
    def draws_ahead(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def goal_angle_tolerance(self) -> float:
        """
        [rad]
        """
    @goal_angle_tolerance.setter
    def goal_angle_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def goal_position_tolerance(self) -> float:
        """
        [m]
        """
    @goal_position_tolerance.setter
    def goal_position_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ik_restarts(self) -> int:
        ...
    @ik_restarts.setter
    def ik_restarts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def ik_seed_distance(self) -> float:
        """
        IK from an earlier draw's solution within this tool-pose distance (m + rad / 2); 0: from the start
        """
    @ik_seed_distance.setter
    def ik_seed_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def learn_action(self) -> bool:
        """
        rank region draws by how rollouts from their place about the goal fared too
        """
    @learn_action.setter
    def learn_action(self, arg0: bool) -> None:
        ...
    @property
    def max_relaxations(self) -> int:
        ...
    @max_relaxations.setter
    def max_relaxations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def potential_scales(self) -> list[float]:
        """
        draw i rolls out in the obstacle potential with its gains times potential_scales[i % len]; the DMP baseline keeps the full field
        """
    @potential_scales.setter
    def potential_scales(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def prefer_clear_goal(self) -> bool:
        """
        prefer region draws whose held object and hand clear the obstacles at their nominal goal
        """
    @prefer_clear_goal.setter
    def prefer_clear_goal(self, arg0: bool) -> None:
        ...
    @property
    def pretrace_stride(self) -> int:
        """
        traced samples per step of the coarse trace that rejects a rollout before its trace; 0: none
        """
    @pretrace_stride.setter
    def pretrace_stride(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def reach_candidates(self) -> int:
        ...
    @reach_candidates.setter
    def reach_candidates(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def reference_rollouts(self) -> int:
        ...
    @reference_rollouts.setter
    def reference_rollouts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def relative_similarity(self) -> bool:
        """
        D in units of the demonstration's own obstacle-free reproductions
        """
    @relative_similarity.setter
    def relative_similarity(self, arg0: bool) -> None:
        ...
    @property
    def relax_after(self) -> int:
        ...
    @relax_after.setter
    def relax_after(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def relax_angle(self) -> float:
        ...
    @relax_angle.setter
    def relax_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def relax_position(self) -> float:
        ...
    @relax_position.setter
    def relax_position(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def self_motion_step(self) -> float:
        """
        length of those steps, max-norm [rad]
        """
    @self_motion_step.setter
    def self_motion_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def self_motion_steps(self) -> int:
        """
        then steps each way along the first solution's self-motion (0, the default: none)
        """
    @self_motion_steps.setter
    def self_motion_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def trace_clearance(self) -> bool:
        """
        hold a transition's traced motion to the problem's trace_clearance_world
        """
    @trace_clearance.setter
    def trace_clearance(self, arg0: bool) -> None:
        ...
    @property
    def trace_clearance_release(self) -> float:
        """
        [rad] max-norm distance from the transition within which traced states need only clear the world
        """
    @trace_clearance_release.setter
    def trace_clearance_release(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def trace_resolution(self) -> float:
        ...
    @trace_resolution.setter
    def trace_resolution(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def trace_stride(self) -> int:
        ...
    @trace_stride.setter
    def trace_stride(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class HybridPlannerSettings:
    """
    Limits, tree and heap parameters of the hybrid planner.
    """
    sampler: TransitionSamplerSettings
    timing: TimingSettings
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def clearance_release(self) -> float:
        """
        near the start or a transition (max-norm [rad]) a planned state need not keep the problem's clearance_world clear
        """
    @clearance_release.setter
    def clearance_release(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def connect_transitions(self) -> bool:
        """
        grow trees from the transitions and connect the start's tree to them
        """
    @connect_transitions.setter
    def connect_transitions(self, arg0: bool) -> None:
        ...
    @property
    def constrained(self) -> bool:
        """
        keep the upright axis vertical
        """
    @constrained.setter
    def constrained(self, arg0: bool) -> None:
        ...
    @property
    def constraint_tolerance(self) -> float:
        ...
    @constraint_tolerance.setter
    def constraint_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def goal_bias(self) -> float:
        ...
    @goal_bias.setter
    def goal_bias(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def goal_threshold(self) -> float:
        ...
    @goal_threshold.setter
    def goal_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def initial_transitions(self) -> int:
        ...
    @initial_transitions.setter
    def initial_transitions(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_heap(self) -> int:
        ...
    @max_heap.setter
    def max_heap(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_initial_draws(self) -> int:
        ...
    @max_initial_draws.setter
    def max_initial_draws(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        <= 0: none
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def range(self) -> float:
        """
        tree step [rad]
        """
    @range.setter
    def range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reset_weight(self) -> float:
        ...
    @reset_weight.setter
    def reset_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def resolution(self) -> float:
        """
        edge check step [rad]
        """
    @resolution.setter
    def resolution(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sampler_draws_per_iteration(self) -> int:
        ...
    @sampler_draws_per_iteration.setter
    def sampler_draws_per_iteration(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sampler_period(self) -> int:
        ...
    @sampler_period.setter
    def sampler_period(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def shortcut_attempts(self) -> int:
        ...
    @shortcut_attempts.setter
    def shortcut_attempts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def threads(self) -> int:
        """
        threads that evaluate transition draws; 0: one per core (the plan is the same on any number)
        """
    @threads.setter
    def threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def time_limit(self) -> float:
        """
        [s]; <= 0: none
        """
    @time_limit.setter
    def time_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weighted_goal_bias(self) -> bool:
        """
        scale the bias by the top transition's weight / 0.5 (at most 1)
        """
    @weighted_goal_bias.setter
    def weighted_goal_bias(self, arg0: bool) -> None:
        ...
class PlanStatus:
    """
    Members:
    
      SOLVED
    
      TIMEOUT
    
      INVALID_START
    
      NO_TRANSITION_FOUND
    
      DMP_FAILED
    
      INTERRUPTED
    """
    DMP_FAILED: typing.ClassVar[PlanStatus]
    INTERRUPTED: typing.ClassVar[PlanStatus]
    INVALID_START: typing.ClassVar[PlanStatus]
    NO_TRANSITION_FOUND: typing.ClassVar[PlanStatus]
    SOLVED: typing.ClassVar[PlanStatus]
    TIMEOUT: typing.ClassVar[PlanStatus]
    __members__: typing.ClassVar[dict[str, PlanStatus]]
    @typing.overload
    def __eq__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def label(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class TransitionCandidate:
    @property
    def goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def id(self) -> int:
        ...
    @property
    def poses(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def score(self) -> ScoreParts:
        ...
    @property
    def times(self) -> list[float]:
        ...
    @property
    def trace(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def undelivered(self) -> str:
        """
        why the executed motion does not deliver the action; empty when it does
        """
    @property
    def weight(self) -> float:
        ...
class PlanResult:
    """
    Outcome of a plan: status, joint path, handover index, statistics.
    """
    def __repr__(self) -> str:
        ...
    @property
    def dmp_times(self) -> list[float]:
        ...
    @property
    def handover(self) -> int:
        ...
    @property
    def message(self) -> str:
        ...
    @property
    def path(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def seed(self) -> int:
        ...
    @property
    def solved(self) -> bool:
        ...
    @property
    def stats(self) -> dict:
        """
        The planner's counts and times: the tree's, the transition sampler's (draws and what became of them), and in start_contacts and trace_contacts the body pairs that the rejected draws met (at transitions in collision, where a collision cut a trace short), as (first, second, count), the most frequent first
        """
    @property
    def status(self) -> PlanStatus:
        ...
    @property
    def trajectory(self) -> JointTrajectory:
        """
        timed plan under the robot's limits
        """
    @property
    def trajectory_handover(self) -> int:
        ...
    @property
    def transition(self) -> TransitionCandidate:
        ...
class HybridPlanner:
    """
    Algorithm 1 of Sobti et al. (IROS 2021).
    """
    def __init__(self, problem: MotorActionProblem, settings: HybridPlannerSettings = ...) -> None:
        ...
    def solve(self) -> PlanResult:
        """
        Plan; Ctrl-C stops the search and raises KeyboardInterrupt.
        """
    @property
    def settings(self) -> HybridPlannerSettings:
        ...
def aligned_goal(problem: MotorActionProblem, start: typing.Any, goal: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    A goal-region sample (4, 4) turned to the approach from a start tool pose (4, 4), as the sampler turns it.
    """
def combine_score(dtw: typing.SupportsFloat | typing.SupportsIndex, discontinuity: typing.SupportsFloat | typing.SupportsIndex, completion: typing.SupportsFloat | typing.SupportsIndex, settings: ScoreSettings = ...) -> float:
    """
    W from D, c_dis and c_comp.
    """
def concatenate_trajectories(a: JointTrajectory, b: JointTrajectory) -> JointTrajectory:
    """
    a followed by b; b must start where a ends (within 1e-9), its first sample is dropped and
    its times shifted.
    """
def content_landing(rule: DeliveryRule, upright_axis: typing.Any, pose: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Where content leaving the tool at a pose (4, 4) meets the plane of the rule's opening.
    """
def delivery_failure(rule: DeliveryRule, upright_axis: typing.Any, spill_tilt: typing.SupportsFloat | typing.SupportsIndex, poses: typing.Any) -> str:
    """
    Why executed tool poses (m, 4, 4) do not deliver the action under a rule; empty when they do.
    """
def dip_travel(rule: DeliveryRule, upright_axis: typing.Any, poses: typing.Any) -> float:
    """
    How far tool poses (m, 4, 4) drag the rule's dip point under its content before they lift [m].
    """
def dtw(x: typing.Any, y: typing.Any, *, window: typing.Any = None, return_path: bool = False) -> typing.Any:
    """
    Exact dynamic time warping distance with Euclidean point costs.
    
    Parameters
    ----------
    x : array_like, shape (n, d) or (n,)
        First series, rows are samples in time.
    y : array_like, shape (m, d) or (m,)
        Second series with the same number of features.
    window : int or None
        Sakoe-Chiba band half-width in samples (|i - j| <= window); widened to |n - m| for series of
        unequal length. None: no band.
    return_path : bool
        Also return the optimal warping path.
    
    Returns
    -------
    distance : float
        Smallest sum of ||x_i - y_j|| over warping paths.
    path : ndarray of int, shape (k, 2)
        Only with return_path: matched index pairs (i, j) from (0, 0) to (n-1, m-1).
    """
def effective_limits(robot: RobotModel, velocity_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0, acceleration_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
    """
    The (velocity (dof,), acceleration (dof,)) limits a timing respects: the robot's, with
    DEFAULT_VELOCITY_LIMIT / DEFAULT_ACCELERATION_LIMIT where unknown, times the scales.
    """
def fastdtw(x: typing.Any, y: typing.Any, radius: typing.SupportsInt | typing.SupportsIndex = 1, *, return_path: bool = False) -> typing.Any:
    """
    FastDTW (Salvador & Chan 2007): approximate DTW in linear time and space.
    
    Coarsens both series by halving, solves the coarse problem recursively, projects the coarse path
    to the finer resolution, widens it by `radius` cells and refines within that window. The
    distance is never below the exact one.
    
    Parameters
    ----------
    x, y : array_like, shape (n, d) and (m, d), or 1-D
    radius : int
        Search radius (>= 0) around the projected path.
    return_path : bool
        Also return the warping path (k, 2).
    
    Returns
    -------
    distance : float, or (distance, path) with return_path.
    """
def forcing_map(learned: typing.Any, target: typing.Any, generalisation: Generalisation = ..., min_extent: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]]:
    """
    The DMP++ map S (3, 3) and its rotation R taking learned (3,) onto target (3,).
    """
def instruction_set() -> str:
    """
    The instruction set the vectorised kernels run on now: 'scalar', 'avx2' or 'avx512' (see CMAPLAN_SIMD).
    """
def load_demonstration_csv(path: str) -> Demonstration:
    """
    Read a CSV demonstration. Raises FileNotFoundError or ValueError naming the line.
    """
def parse_demonstration_csv(text: str, source_name: str = '<string>') -> Demonstration:
    ...
def penalised_weight(w: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    w <- w / (w + 1)
    """
def plan(planner: str, problem: MotorActionProblem, settings: HybridPlannerSettings = ...) -> PlanResult:
    """
    Plan with the planner of that name; Ctrl-C stops the search and raises KeyboardInterrupt.
    """
def plan_dmp_baseline(problem: MotorActionProblem, settings: TransitionSamplerSettings = ..., seed: typing.SupportsInt | typing.SupportsIndex = 0, timing: TimingSettings = ...) -> PlanResult:
    """
    The obstacle-aware DMP from the start to the nominal goal, traced by IK and scored.
    """
def planner_threads(settings: HybridPlannerSettings) -> int:
    """
    The threads a plan with these settings uses: settings.threads, or the machine's cores when it is 0.
    """
def planners() -> list[tuple[str, str, str, bool]]:
    """
    The planners as (name, label, description, executes_failures), in the order reports list them; executes_failures: its failed plans are executed as far as they go (the DMP baseline's).
    """
def promoted_weight(w: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    w <- min(1, w / (1 - w))
    """
def retime_timed_path(robot: RobotModel, times: typing.Any, positions: typing.Any, settings: typing.Any = None) -> JointTrajectory:
    """
    Retime a timed path, times (n,) and positions (n, dof), e.g. a DMP's IK trace.
    
    Intervals keep their durations where the limits allow and are stretched where they do not;
    the result rests at both ends (a moving end is braked on its last samples). Same positions,
    times strictly increasing from times[0].
    """
def save_demonstration_csv(demonstration: Demonstration, path: str) -> None:
    ...
def score_rollout(rollout: typing.Any, goal: typing.Any, template: typing.Any, template_goal: typing.Any, completion: typing.SupportsFloat | typing.SupportsIndex, max_jump: typing.SupportsFloat | typing.SupportsIndex, settings: ScoreSettings = ...) -> ScoreParts:
    """
    Score the executed poses (m, 4, 4) of a rollout against the template motion.
    """
def set_instruction_set(name: str) -> str:
    """
    Run the kernels on 'scalar', 'avx2' or 'avx512' (at most what the CPU has); returns the set in use.
    """
def similarity_cost(rollout_poses: typing.Any, rollout_goal: typing.Any, template_poses: typing.Any, template_goal: typing.Any, settings: typing.Any = None) -> float:
    """
    DTW distance D between a rollout's and the template motion's similarity features.
    
    Parameters
    ----------
    rollout_poses, template_poses : array_like, shape (n, 4, 4) and (m, 4, 4)
    rollout_goal, template_goal : array_like, shape (4, 4)
    settings : SimilaritySettings or None
    
    Returns
    -------
    float
        0 for identical trajectories; larger for less similar shapes.
    """
def similarity_features(poses: typing.Any, goal: typing.Any, features: FeatureSet = ..., downsample: typing.SupportsInt | typing.SupportsIndex = 0, symmetry_axis: typing.Any = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Similarity features of a tool-pose trajectory.
    
    Parameters
    ----------
    poses : array_like, shape (n, 4, 4)
    goal : array_like, shape (4, 4)
        Goal pose of the trajectory (TRANSLATION_2D only; ORIENTATION_AWARE uses the final pose).
    features : FeatureSet
    downsample : int
        Keep every k-th pose and the last; 0: the feature set's default (1 or 8).
    symmetry_axis : array_like, shape (3,), optional
        SHAPE: the tool-frame axis the tool is symmetric about (its direction replaces the quaternion).
    
    Returns
    -------
    ndarray, shape (n_kept, k)
        TRANSLATION_2D: k = 2, ORIENTATION_AWARE: k = 6, min-max normalised (every column in [0, 1], a
        constant column 0); SHAPE: k = 6, or 5 with a symmetry axis, positions over the motion's extent.
    """
def supported_instruction_set() -> str:
    """
    The widest instruction set this CPU and build support.
    """
def time_parameterize_path(robot: RobotModel, waypoints: typing.Any, settings: typing.Any = None) -> JointTrajectory:
    """
    Time-optimal rest-to-rest timing of the piecewise-linear path through waypoints (m, dof).
    
    The path is densified to settings.resolution; joint velocities and accelerations (finite
    differences) stay within effective_limits(robot, scales); sharp corners are passed nearly at
    rest. Phase-plane forward-backward pass (Kunz and Stilman, RSS 2012), on the samples.
    
    Returns
    -------
    JointTrajectory
        Passes through every waypoint, starts at time 0.
    """
def validate_trajectory(world: CollisionWorld, trajectory: JointTrajectory, settings: typing.Any = None) -> ValidationReport:
    """
    Check a JointTrajectory against the world: shape, finiteness and increasing times; every
    sample (limits, collisions); every edge at settings.resolution; joint jumps; finite-difference
    velocities and accelerations; the upright range. Bad settings raise ValueError; problems of
    the trajectory are reported.
    
    Returns
    -------
    ValidationReport
        .valid, .problems (list of str), .problem_count; bool(report) is .valid.
    """
def warping_path_cost(x: typing.Any, y: typing.Any, path: typing.Any) -> float:
    """
    Sum of Euclidean point costs ||x_i - y_j|| along a warping path (k, 2); checks the path.
    """
DEFAULT_ACCELERATION_LIMIT: float = 5.0
DEFAULT_VELOCITY_LIMIT: float = 1.0
MAX_SAMPLER_THREADS: int = 256
MIN_DEMONSTRATION_SAMPLES: int = 10
