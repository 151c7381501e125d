"""Robot model and IK from Python: FK against pybullet, Jacobian, IK round trips, bad input."""

from __future__ import annotations

import cmaplan
import numpy as np
import pybullet as p
import pytest

ROBOTS = ["panda", "kuka_iiwa"]


@pytest.fixture()
def bullet():
    client = p.connect(p.DIRECT)
    yield client
    p.disconnect(client)


def random_configurations(robot: cmaplan.RobotModel, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower_limits, robot.upper_limits, size=(count, robot.dof))


def pose_from_bullet(position, quaternion_xyzw) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = np.reshape(p.getMatrixFromQuaternion(quaternion_xyzw), (3, 3))
    pose[:3, 3] = position
    return pose


@pytest.mark.parametrize("name", ROBOTS)
def test_forward_kinematics_matches_pybullet_for_every_link(bullet, name):
    robot = cmaplan.RobotModel.builtin(name)
    body = p.loadURDF(cmaplan.urdf_path(name), useFixedBase=True, physicsClientId=bullet)
    joint_index = {}
    link_index = {p.getBodyInfo(body, physicsClientId=bullet)[0].decode(): -1}
    for j in range(p.getNumJoints(body, physicsClientId=bullet)):
        info = p.getJointInfo(body, j, physicsClientId=bullet)
        joint_index[info[1].decode()] = j
        link_index[info[12].decode()] = j
    for q in random_configurations(robot, 20, seed=1):
        for joint, value in zip(robot.joint_names, q):
            p.resetJointState(body, joint_index[joint], value, physicsClientId=bullet)
        poses = robot.link_poses(q)
        for link, pose in zip(robot.link_names, poses):
            index = link_index[link]
            if index == -1:
                expected = np.eye(4)  # fixed base at the origin
            else:
                state = p.getLinkState(body, index, computeForwardKinematics=True, physicsClientId=bullet)
                expected = pose_from_bullet(state[4], state[5])  # URDF link frame, not the inertial frame
            np.testing.assert_allclose(pose, expected, atol=1e-6, err_msg=f"{name}: link {link}")


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_matches_finite_differences(name):
    robot = cmaplan.RobotModel.builtin(name)
    h = 1e-6
    for q in random_configurations(robot, 10, seed=2):
        jac = robot.jacobian(q)
        assert jac.shape == (6, robot.dof)
        for i in range(robot.dof):
            dq = np.zeros(robot.dof)
            dq[i] = h
            plus, minus = robot.tool_pose(q + dq), robot.tool_pose(q - dq)
            np.testing.assert_allclose(jac[:3, i], (plus[:3, 3] - minus[:3, 3]) / (2 * h), atol=1e-6)
            skew = (plus[:3, :3] - minus[:3, :3]) / (2 * h) @ robot.tool_pose(q)[:3, :3].T
            omega = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
            np.testing.assert_allclose(jac[3:, i], omega, atol=1e-6)


def test_batch_tool_poses_equal_single_calls():
    robot = cmaplan.RobotModel.builtin("panda")
    qs = random_configurations(robot, 5, seed=3)
    batch = robot.tool_poses(qs)
    assert batch.shape == (5, 4, 4)
    for q, pose in zip(qs, batch):
        np.testing.assert_array_equal(pose, robot.tool_pose(q))


@pytest.mark.parametrize("name", ROBOTS)
def test_ik_round_trip(name):
    robot = cmaplan.RobotModel.builtin(name)
    solver = cmaplan.IkSolver(robot, cmaplan.IkSettings(timeout=0.0, max_restarts=300, seed=5))
    targets = random_configurations(robot, 50, seed=4)
    seeds = random_configurations(robot, 50, seed=6)
    for q_true, seed in zip(targets, seeds):
        target = robot.tool_pose(q_true)
        result = solver.solve(target, seed)
        assert result.success
        assert robot.within_limits(result.q)
        reached = robot.tool_pose(result.q)
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 1e-5


def test_ik_trace_reports_completion_and_jump():
    robot = cmaplan.RobotModel.builtin("panda")
    q0 = np.array([0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8])
    start = robot.tool_pose(q0)
    poses = np.repeat(start[None], 30, axis=0)
    poses[:, 1, 3] += np.linspace(0.0, 0.15, 30)
    poses[20:, 0, 3] = 3.0  # out of reach from waypoint 20 on
    solver = cmaplan.IkSolver(robot, cmaplan.IkSettings(timeout=0.0, max_restarts=50, seed=1))
    trace = solver.trace(poses, q0, cmaplan.IkTraceSettings(max_joint_jump=0.2))
    assert trace.traced == 20
    assert trace.completion == pytest.approx(20 / 30)
    assert trace.path.shape == (20, 7)
    assert 0.0 < trace.max_jump <= 0.2


def test_shipped_urdf_path_and_builtin_text_agree():
    with open(cmaplan.urdf_path("panda")) as f:
        assert f.read() == cmaplan.RobotModel.builtin_urdf("panda")
    with pytest.raises(ValueError, match="unknown shipped robot"):
        cmaplan.urdf_path("fetch")


def test_model_from_file_with_tool_and_base_pose():
    tool = np.eye(4)
    tool[2, 3] = 0.1
    base = np.eye(4)
    base[:3, 3] = [0.2, 0.3, 0.4]
    robot = cmaplan.RobotModel.from_urdf_file(
        cmaplan.urdf_path("panda"), "panda_link0", "panda_hand", tool=tool, base_pose=base
    )
    plain = cmaplan.RobotModel.builtin("panda")
    q = np.full(7, 0.1)
    np.testing.assert_allclose(robot.tool_pose(q), base @ plain.tool_pose(q) @ tool, atol=1e-12)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda r: r.tool_pose(np.zeros(6)), r"expected shape \(7,\), got shape \(6,\)"),
        (lambda r: r.tool_pose(np.full(7, np.nan)), "finite"),
        (lambda r: r.jacobian(np.zeros((7, 1))), "expected shape"),
        (lambda r: r.link_pose(np.zeros(7), "panda_link42"), "unknown link 'panda_link42'"),
        (lambda r: r.with_tool(np.eye(3)), "4x4"),
        (lambda r: r.with_tool(np.diag([1.0, 1.0, -1.0, 1.0])), "rotation"),
        (lambda r: r.tool_pose("abc"), "array of numbers"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    robot = cmaplan.RobotModel.builtin("panda")
    with pytest.raises(ValueError, match=match):
        call(robot)


def test_bad_urdf_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        cmaplan.RobotModel.from_urdf_file(str(tmp_path / "missing.urdf"), "a", "b")
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="malformed URDF"):
        cmaplan.RobotModel.from_urdf_file(str(broken), "a", "b")
    with pytest.raises(ValueError, match="unknown base link 'nope'"):
        cmaplan.RobotModel.from_urdf_string(cmaplan.RobotModel.builtin_urdf("panda"), "nope", "panda_hand")


def test_ik_bad_input():
    robot = cmaplan.RobotModel.builtin("panda")
    solver = cmaplan.IkSolver(robot)
    with pytest.raises(ValueError, match="expected shape"):
        solver.solve(np.eye(4), np.zeros(3))
    target = np.eye(4)
    target[0, 3] = np.inf
    with pytest.raises(ValueError, match="finite"):
        solver.solve(target, np.zeros(7))
    with pytest.raises(ValueError, match="unknown field 'timout'"):
        cmaplan.IkSettings(timout=1.0)
    with pytest.raises(ValueError, match="never end"):
        cmaplan.IkSolver(robot, cmaplan.IkSettings(timeout=0.0, max_restarts=-1))


def test_ik_budgets_that_would_never_end_are_rejected():
    robot = cmaplan.RobotModel.builtin("panda")
    with pytest.raises(ValueError, match=r"max_restarts: expected at most 100000 .* got 2147483647"):
        cmaplan.IkSolver(robot, cmaplan.IkSettings(timeout=0, max_restarts=2**31 - 1))
    with pytest.raises(ValueError, match=r"timeout: expected 0 to 60 s .* got -1"):
        cmaplan.IkSolver(robot, cmaplan.IkSettings(timeout=-1.0, max_restarts=10))
    with pytest.raises(ValueError, match="max_iterations: expected 1 to 10000"):
        cmaplan.IkSolver(robot, cmaplan.IkSettings(max_iterations=2**31 - 1))
    solver = cmaplan.IkSolver(robot)
    q0 = np.zeros(7)
    with pytest.raises(ValueError, match="local_restarts: expected 0 to 10000"):
        solver.trace(robot.tool_pose(q0)[None], q0, cmaplan.IkTraceSettings(local_restarts=2**31 - 1))


def test_ctrl_c_stops_a_long_ik_solve(tmp_path):
    """SIGINT during a minute-long solve of an unreachable pose raises KeyboardInterrupt at once."""
    from interrupt import interrupted

    body = (
        "import sys, numpy as np, cmaplan\n"
        "robot = cmaplan.RobotModel.builtin('panda')\n"
        "solver = cmaplan.IkSolver(robot, cmaplan.IkSettings(timeout=60.0, max_restarts=-1))\n"
        "far = np.eye(4)\n"
        "far[0, 3] = 5.0\n"
        "try:\n"
        "    print('solving', flush=True)\n"
        "    solver.solve(far, np.zeros(7))\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(7)\n"
    )
    # The solve alone would take 60 s.
    returncode, out = interrupted(tmp_path / "long_ik.py", body, "solving", timeout=30)
    assert returncode == 7
    assert "interrupted" in out
