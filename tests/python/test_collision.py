"""Collision world from Python: constructed cases, the Panda's self-collision, attached objects,
batches, bad input, and contacts against pybullet's own collision detection."""

from __future__ import annotations

import threading

import cmaplan
import numpy as np
import pybullet as p
import pytest

HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
FOLDED = np.array([0.0, 0.6, 0.0, -2.8, 0.0, 1.7, 0.785])  # the hand down on the base

# A planar two-joint arm: at q = 0 the upper arm is a cylinder (radius 0.05) along x from 0 to 0.5
# at height 0.1, the forearm a box 0.4 x 0.06 x 0.06 from x = 0.5 to 0.9.
TWO_LINK_URDF = """<robot name="two_link">
  <link name="base">
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/>
  </joint>
  <link name="upper">
    <collision><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" velocity="1" effort="1"/>
  </joint>
  <link name="fore">
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.06 0.06"/></geometry></collision>
  </link>
</robot>"""


def translation(x: float, y: float, z: float) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, 3] = (x, y, z)
    return pose


def rotation_y(angle: float) -> np.ndarray:
    pose = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    pose[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return pose


@pytest.fixture()
def two_link() -> cmaplan.CollisionWorld:
    robot = cmaplan.RobotModel.from_urdf_string(TWO_LINK_URDF, "base", "fore")
    return cmaplan.CollisionWorld(robot, cmaplan.CollisionSettings(self_collision_samples=0))


@pytest.fixture(scope="module")
def panda() -> cmaplan.RobotModel:
    return cmaplan.RobotModel.builtin("panda")


# --- constructed cases ---------------------------------------------------------------------------


def test_sphere_at_the_shape_touches_and_one_centimetre_away_does_not(two_link):
    q = np.zeros(2)
    two_link.add_sphere("ball", 0.02, translation(0.25, 0, 0.1))
    assert two_link.in_collision(q)
    assert not two_link.is_valid(q)
    assert two_link.contacts(q) == [("upper", "ball")]
    assert two_link.clearance(q) <= 0
    two_link.remove_obstacle("ball")
    two_link.add_sphere("ball", 0.02, translation(0.25, 0, 0.1 + 0.05 + 0.02 + 0.01))
    assert two_link.is_valid(q)
    assert two_link.contacts(q) == []
    assert two_link.clearance(q) == pytest.approx(0.01, abs=1e-5)


def test_clearance_decreases_as_an_obstacle_approaches(two_link):
    q = np.zeros(2)
    values = []
    for z in np.linspace(0.4, 0.1, 13):
        two_link.add_sphere("ball", 0.03, translation(0.3, 0, z))
        values.append(two_link.clearance(q))
        assert two_link.in_collision(q) == (z < 0.18)
        if z < 0.18:
            assert values[-1] <= 0
        else:
            assert values[-1] == pytest.approx(z - 0.18, abs=1e-5)
        two_link.remove_obstacle("ball")
    assert np.all(np.diff(values) < 0)


def test_boxes_cylinders_and_obstacle_bookkeeping(two_link):
    q = np.zeros(2)
    two_link.add_box("crate", [0.1, 0.5, 0.5], translation(0.97, 0, 0.1))
    two_link.add_cylinder("can", 0.04, 0.3, translation(0.7, 0.075, 0.1))
    two_link.add_obstacle("ball", cmaplan.CollisionShape.sphere(0.05), translation(3, 0, 0))
    assert two_link.obstacle_names == ["crate", "can", "ball"]
    assert two_link.clearance(q) == pytest.approx(0.005, abs=1e-5)
    assert ("fore", "can") in two_link.contacts(np.array([0, 0.2]))
    two_link.remove_obstacle("can")
    assert two_link.clearance(q) == pytest.approx(0.02, abs=1e-5)
    two_link.clear_obstacles()
    assert two_link.obstacle_names == []
    assert two_link.body_names == ["base", "upper", "fore"]


def test_allowed_collision_matrix_changes_the_answer(two_link):
    q = np.zeros(2)
    two_link.add_sphere("ball", 0.02, translation(0.25, 0, 0.1))
    assert not two_link.is_collision_allowed("upper", "ball")
    two_link.allow_collision("upper", "ball")
    assert two_link.is_collision_allowed("ball", "upper")
    assert not two_link.in_collision(q)
    two_link.disallow_collision("ball", "upper")
    assert two_link.in_collision(q)
    assert two_link.is_collision_allowed("base", "upper")  # adjacent links


def test_joint_limits_and_motion_validity(two_link):
    assert not two_link.is_valid(np.array([3.1, 0]))
    assert not two_link.in_collision(np.array([3.1, 0]))
    two_link.add_cylinder("post", 0.02, 0.5, translation(0, 0.3, 0.25))
    q0, q1 = np.array([-1.0, 0]), np.array([2.5, 0])
    assert two_link.is_valid(q0) and two_link.is_valid(q1)
    assert not two_link.is_motion_valid(q0, q1)
    assert two_link.is_motion_valid(q0, q1, resolution=10.0)  # only the ends
    assert two_link.is_motion_valid(q0, np.array([-2.5, 0]), resolution=0.05)


def test_attached_objects_from_shapes_and_dicts(two_link):
    q = np.zeros(2)
    two_link.add_box("wall", [0.05, 1, 1], translation(1.05, 0, 0.1))
    assert not two_link.in_collision(q)
    rod = cmaplan.CollisionShape.cylinder(0.02, 0.6, translation(0.32, 0, 0) @ rotation_y(np.pi / 2))
    assert rod.type == "cylinder"
    np.testing.assert_allclose(rod.size, [0.02, 0.6, 0])
    two_link.attach("rod", [rod], touch_links=["fore"])
    assert two_link.attached_names == ["rod"]
    assert two_link.contacts(q) == [("rod", "wall")]
    two_link.detach("rod")
    assert not two_link.in_collision(q)
    # The same object as dicts; a ball inside the forearm touches only its touch link.
    two_link.attach(
        "held",
        [
            {"type": "sphere", "radius": 0.04, "origin": translation(0.05, 0, 0)},
            {"type": "box", "size": [0.01] * 3, "origin": translation(0.1, 0, 0)},
        ],
        touch_links=["fore"],
    )
    assert not two_link.in_collision(q)
    two_link.detach("held")
    two_link.attach("held", [{"type": "sphere", "radius": 0.04, "origin": translation(0.05, 0, 0)}])
    assert two_link.contacts(q) == [("fore", "held")]


def test_the_hand_is_checked_at_a_tool_pose_without_the_arm(two_link):
    """hand_clear: the held objects and the links on the chain's last frame (here the forearm), placed
    by the tool pose alone; attached_clear: the held objects alone."""
    q = np.zeros(2)
    tool = two_link.robot.tool_pose(q)  # the forearm's frame, at x = 0.5
    two_link.add_box("post", [0.05, 0.05, 1], translation(0.25, 0, 0.1))  # through the upper arm only
    assert two_link.in_collision(q)
    assert two_link.hand_clear(tool) and two_link.attached_clear(tool)
    two_link.add_box("stake", [0.05, 0.05, 1], translation(0.7, 0, 0.1))  # through the forearm
    assert two_link.attached_clear(tool)
    assert not two_link.hand_clear(tool)
    turned = tool.copy()
    turned[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # the forearm along y, clear of the stake
    assert two_link.hand_clear(turned)
    short = turned.copy()
    short[:3, 3] = (0.7, -0.5, 0.1)  # the forearm along y from -0.5 to -0.1, short of the stake
    assert two_link.hand_clear(short)
    two_link.attach("ball", [cmaplan.CollisionShape.sphere(0.03, translation(0.5, 0, 0))])  # held beyond it
    assert not two_link.attached_clear(short) and not two_link.hand_clear(short)
    with pytest.raises(ValueError, match="tool_pose: expected finite values"):
        two_link.hand_clear(np.full((4, 4), np.nan))


def test_the_panda_in_clutter_is_checked_in_batches_as_one_at_a_time(panda):
    world = cmaplan.CollisionWorld(panda)
    rng = np.random.default_rng(11)
    for i in range(12):
        r, a = rng.uniform(0.3, 0.8), rng.uniform(-np.pi, np.pi)
        pose = translation(r * np.cos(a), r * np.sin(a), rng.uniform(0.0, 0.9))
        if i % 2:
            world.add_box(f"box_{i}", rng.uniform(0.05, 0.3, size=3), pose)
        else:
            world.add_cylinder(f"bottle_{i}", rng.uniform(0.02, 0.08), rng.uniform(0.1, 0.4), pose)
    qs = rng.uniform(panda.lower_limits, panda.upper_limits, size=(2000, panda.dof))
    expected = np.array([world.is_valid(q) for q in qs])
    assert 200 < expected.sum() < 1800
    world.reset_stats()
    np.testing.assert_array_equal(world.are_valid(qs), expected)
    # With vector lanes most configurations are decided by the spheres alone.
    decided = world.stats.batch_decided
    assert decided == 0 if cmaplan._core.instruction_set() == "scalar" else decided > len(qs) // 2


def test_batches_match_single_queries_from_several_threads(two_link):
    two_link.add_cylinder("post", 0.02, 0.5, translation(0, 0.3, 0.25))
    rng = np.random.default_rng(5)
    qs = rng.uniform([-3.2, -3.0], [3.2, 3.0], size=(500, 2))
    expected = np.array([two_link.is_valid(q) for q in qs])
    assert 0 < expected.sum() < len(qs)
    results = [None] * 4

    def run(i):
        results[i] = two_link.are_valid(qs)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert r.dtype == np.bool_ and r.shape == (500,)
        np.testing.assert_array_equal(r, expected)
    within = np.all((qs >= two_link.robot.lower_limits) & (qs <= two_link.robot.upper_limits), axis=1)
    assert two_link.stats.states == 5 * within.sum()  # states outside the limits are not collision-checked
    two_link.reset_stats()
    assert two_link.stats.states == 0


def test_bad_input_raises_value_error(two_link):
    two_link.add_sphere("ball", 0.02, translation(2, 0, 0))
    cases = [
        (lambda: two_link.add_sphere("ball", 0.02), "already taken by an obstacle"),
        (lambda: two_link.add_box("upper", [0.1, 0.1, 0.1]), "already taken by a robot link"),
        (lambda: two_link.remove_obstacle("nope"), "unknown obstacle 'nope'"),
        (lambda: two_link.detach("nope"), "unknown attached object 'nope'"),
        (lambda: two_link.allow_collision("upper", "nope"), "unknown name 'nope'"),
        (lambda: two_link.is_collision_allowed("nope", "ball"), "unknown name 'nope'"),
        (lambda: two_link.add_box("b", [0.1, -0.1, 0.1]), "finite positive full extents"),
        (lambda: two_link.add_box("b", [0.1, 0.1]), "size: expected shape (3,)"),
        (lambda: two_link.add_sphere("s", float("nan")), "finite positive radius"),
        (lambda: two_link.add_cylinder("c", 0.1, 0.0), "finite positive (radius, length)"),
        (lambda: two_link.add_sphere("s", 0.1, np.eye(3)), "4x4"),
        (lambda: two_link.attach("o", []), "at least one shape"),
        (lambda: two_link.attach("o", [{"type": "cone", "radius": 1}]), "expected type 'box'"),
        (
            lambda: two_link.attach("o", [{"type": "sphere", "radius": 1, "colour": 2}]),
            "unknown key 'colour'",
        ),
        (lambda: two_link.attach("o", [{"type": "box"}]), "expected a key 'size'"),
        (lambda: two_link.attach("o", [3]), "expected a CollisionShape or a dict"),
        (
            lambda: two_link.attach("o", [{"type": "sphere", "radius": 0.1}], touch_links=["x"]),
            "touch link 'x'",
        ),
        (lambda: two_link.is_valid(np.zeros(3)), "q: expected shape (2,)"),
        (lambda: two_link.contacts([0.0, float("nan")]), "finite"),
        (lambda: two_link.clearance([0.0]), "expected shape (2,)"),
        (lambda: two_link.are_valid(np.zeros((4, 3))), "qs: expected shape (m, 2)"),
        (lambda: two_link.is_motion_valid([0, 0], [1, 0], resolution=0.0), "resolution > 0"),
        (lambda: two_link.is_motion_valid([0, 0], [1, 0], resolution=-1.0), "resolution > 0"),
        (lambda: two_link.is_motion_valid([0, 0], [1], resolution=0.1), "q1: expected shape (2,)"),
        (lambda: cmaplan.CollisionSettings(samples=3), "unknown field 'samples'"),
    ]
    for fn, fragment in cases:
        with pytest.raises(ValueError, match=None) as info:
            fn()
        assert fragment in str(info.value), (fragment, str(info.value))
    assert two_link.obstacle_names == ["ball"]


def test_mesh_links_are_rejected():
    urdf = TWO_LINK_URDF.replace('<cylinder radius="0.05" length="0.5"/>', '<mesh filename="upper.obj"/>')
    robot = cmaplan.RobotModel.from_urdf_string(urdf, "base", "fore")
    with pytest.raises(ValueError, match="link 'upper'.*mesh.*primitive"):
        cmaplan.CollisionWorld(robot)


# --- the Panda -----------------------------------------------------------------------------------


def test_panda_home_is_free_and_a_folded_arm_hits_its_base(panda):
    world = cmaplan.CollisionWorld(panda)
    assert world.is_valid(HOME)
    assert world.contacts(HOME) == []
    assert world.clearance(HOME) > 0
    assert world.in_collision(FOLDED)
    assert ("panda_link0", "panda_hand") in world.contacts(FOLDED)
    assert world.clearance(FOLDED) <= 0


def test_panda_default_matrix_is_deterministic(panda):
    a = cmaplan.CollisionWorld(panda)
    b = cmaplan.CollisionWorld(panda)
    links = panda.link_names
    allowed_a = [[a.is_collision_allowed(x, y) for y in links if y != x] for x in links]
    allowed_b = [[b.is_collision_allowed(x, y) for y in links if y != x] for x in links]
    assert allowed_a == allowed_b
    assert a.is_collision_allowed("panda_link0", "panda_link1")
    assert not a.is_collision_allowed("panda_hand", "panda_link0")


# --- pybullet as a reference ---------------------------------------------------------------------


@pytest.fixture()
def bullet():
    client = p.connect(p.DIRECT)
    yield client
    p.disconnect(client)


def bullet_link_names(body: int, client: int) -> dict[int, str]:
    names = {-1: p.getBodyInfo(body, physicsClientId=client)[0].decode()}
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        names[j] = p.getJointInfo(body, j, physicsClientId=client)[12].decode()
    return names


def test_contacts_agree_with_pybullet(bullet, panda):
    """For configurations where the answer is clear (a box overlapping a link by centimetres, or
    more than 2 cm from the whole arm), cmaplan and pybullet name the same links in contact."""
    # Cylinders as true cylinders, not pybullet's default convex-hull approximation.
    robot = p.loadURDF(
        cmaplan.urdf_path("panda"),
        useFixedBase=True,
        flags=p.URDF_USE_IMPLICIT_CYLINDER,
        physicsClientId=bullet,
    )
    names = bullet_link_names(robot, bullet)
    joint_index = {p.getJointInfo(robot, j, physicsClientId=bullet)[1].decode(): j for j in names if j >= 0}
    half = np.array([0.06, 0.05, 0.04])
    box_shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half.tolist(), physicsClientId=bullet)
    box = p.createMultiBody(0, box_shape, physicsClientId=bullet)

    world = cmaplan.CollisionWorld(panda)
    for a in panda.link_names:  # robot against the box only
        for b in panda.link_names:
            if a < b:
                world.allow_collision(a, b)
    rng = np.random.default_rng(11)
    shaped = [name for name in panda.link_names if name in names.values()]
    contact_cases = separated_cases = 0
    for _ in range(3000):
        if contact_cases >= 15 and separated_cases >= 15:
            break
        q = rng.uniform(panda.lower_limits, panda.upper_limits)
        link_poses = dict(zip(panda.link_names, panda.link_poses(q)))
        target = shaped[rng.integers(len(shaped))]
        centre = link_poses[target][:3, 3] + rng.uniform(-0.3, 0.3, size=3)
        angle = rng.uniform(-np.pi, np.pi)
        pose = translation(*centre)
        pose[:3, :3] = [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
        world.add_box("box", 2 * half, pose)
        ours = {first for first, second in world.contacts(q) if second == "box"}
        clearance = world.clearance(q)
        world.remove_obstacle("box")

        for joint, value in zip(panda.joint_names, q):
            p.resetJointState(robot, joint_index[joint], value, physicsClientId=bullet)
        quaternion = [0, 0, np.sin(angle / 2), np.cos(angle / 2)]
        p.resetBasePositionAndOrientation(box, centre.tolist(), quaternion, physicsClientId=bullet)
        points = p.getClosestPoints(robot, box, distance=0.05, physicsClientId=bullet)
        distance = {}
        for point in points:
            link = names[point[3]]
            distance[link] = min(distance.get(link, np.inf), point[8])
        theirs = {link for link, d in distance.items() if d <= 0}

        if clearance > 0.02:
            separated_cases += 1
            assert theirs == set() and ours == set()
            assert min(distance.values(), default=np.inf) > 0.015, (q, centre, distance)
        elif min(distance.values(), default=np.inf) < -0.01:
            contact_cases += 1
            assert ours, (q, centre, distance)
            clearly_theirs = {link for link, d in distance.items() if d < -0.005}
            assert clearly_theirs <= ours, (q, centre, distance, ours)
            assert all(distance.get(link, np.inf) < 0.005 for link in ours), (q, centre, distance, ours)
    assert contact_cases >= 15 and separated_cases >= 15


def test_self_collision_sampling_is_bounded(panda):
    with pytest.raises(ValueError, match="self_collision_samples: expected 0 to 100000, got 2147483647"):
        cmaplan.CollisionWorld(panda, cmaplan.CollisionSettings(self_collision_samples=2**31 - 1))
    world = cmaplan.CollisionWorld(panda, cmaplan.CollisionSettings(self_collision_samples=0))
    with pytest.raises(ValueError, match="expected samples 0 to 100000"):
        world.compute_never_colliding_pairs(2**31 - 1)


def test_many_obstacles_build_in_one_pass(panda):
    # 20,000 add_box calls once took minutes (every call recompiled every check).
    world = cmaplan.CollisionWorld(panda, cmaplan.CollisionSettings(self_collision_samples=0))
    for i in range(20_000):
        world.add_box(f"box{i}", (0.01, 0.01, 0.01), translation(-3.0 - 0.02 * i, 0.0, 0.0))
    assert world.is_valid(HOME)
    world.add_sphere("on_the_hand", 0.05, panda.link_pose(HOME, "panda_hand"))
    assert not world.is_valid(HOME)
    assert {b for _, b in world.contacts(HOME)} == {"on_the_hand"}
    assert len(world.obstacle_names) == 20_001


def test_the_sphere_model_changes_no_answer_and_spares_fcl_calls(panda):
    # The same cluttered world with and without the sphere model: every check answers alike, and the
    # model decides pairs that would otherwise reach FCL's narrow phase.
    rng = np.random.default_rng(5)
    worlds = {}
    for spheres in (True, False):
        world = cmaplan.CollisionWorld(panda, cmaplan.CollisionSettings(sphere_model=spheres))
        layout = np.random.default_rng(3)
        for k in range(12):
            r, angle = layout.uniform(0.3, 0.8), layout.uniform(-np.pi, np.pi)
            pose = np.eye(4)
            pose[:3, 3] = (r * np.cos(angle), r * np.sin(angle), layout.uniform(0.0, 0.8))
            if k % 2:
                world.add_box(f"box_{k}", layout.uniform(0.05, 0.3, 3), pose)
            else:
                world.add_cylinder(f"cylinder_{k}", layout.uniform(0.03, 0.1), layout.uniform(0.1, 0.3), pose)
        worlds[spheres] = world
    lower, upper = panda.lower_limits, panda.upper_limits
    qs = rng.uniform(lower, upper, size=(1500, len(lower)))
    with_model = [worlds[True].in_collision(q) for q in qs]
    assert with_model == [worlds[False].in_collision(q) for q in qs]
    assert 100 < sum(with_model) < 1400  # both answers occur
    assert worlds[True].stats.sphere_culled > 0 and worlds[False].stats.sphere_culled == 0
    assert worlds[True].stats.narrow_phase < worlds[False].stats.narrow_phase
