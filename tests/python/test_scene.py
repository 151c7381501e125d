"""Scene files: the shipped scene, round trips, and a message for each kind of bad file."""

from __future__ import annotations

import copy
import math
import shutil
from pathlib import Path

import cmaplan
import numpy as np
import pytest
import yaml
from cmaplan.problem import resolve_problem, scene_task
from cmaplan.scene import Obstacle, Pose, Scene

DATA = Path(__file__).resolve().parents[1] / "data" / "scenes"

# A small valid scene; each bad-file test breaks one thing in a copy of it.
MINIMAL = {
    "version": 2,
    "task": "pour",
    "robot": {"urdf": "panda", "start": [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8]},
    "table": {"size": [1.0, 1.0, 0.05], "pose": {"xyz": [0.4, 0.0, -0.025], "rpy": [0, 0, 0]}},
    "tool": {"pose": {"xyz": [0.5, -0.2, 0.0], "rpy": [0, 0, 0]}},
    "target": {"pose": {"xyz": [0.45, 0.3, 0.0], "quat_xyzw": [0, 0, 0, 1]}},
    "obstacles": [
        {
            "name": "box",
            "type": "box",
            "size": [0.1, 0.1, 0.2],
            "pose": {"xyz": [0.6, 0.0, 0.1], "rpy": [0, 0, 0.3]},
        },
        {
            "name": "jar",
            "type": "cylinder",
            "radius": 0.04,
            "length": 0.12,
            "pose": {"xyz": [0.4, 0.1, 0.06], "rpy": [0, 0, 0]},
        },
    ],
    "seed": 3,
}


def write(tmp_path: Path, document, name: str = "scene.yaml") -> Path:
    path = tmp_path / name
    path.write_text(document if isinstance(document, str) else yaml.safe_dump(document, sort_keys=False))
    return path


def broken(edit) -> dict:
    document = copy.deepcopy(MINIMAL)
    edit(document)
    return document


def test_the_shipped_scene_loads():
    assert "pour_default" in cmaplan.shipped_scenes()
    scene = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    assert scene.version == 2 and scene.task == "pour" and scene.robot.start == "grasp_tool"
    assert scene_task(scene).name == "pour"
    assert 4 <= len(scene.obstacles) <= 6
    assert {o.type for o in scene.obstacles} == {"box", "cylinder"}
    assert resolve_problem(scene).robot.dof == 7


def test_the_shipped_scene_is_a_sensible_tabletop():
    scene = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    table_top = scene.table.pose.xyz[2] + scene.table.size[2] / 2
    assert table_top == pytest.approx(0.0)
    cup, bowl = np.array(scene.tool.pose.xyz), np.array(scene.target.pose.xyz)
    task = scene_task(scene)
    assert cup[2] == bowl[2] == table_top
    assert np.linalg.norm(cup[:2] - bowl[:2]) >= 0.40
    assert 0.4 <= np.linalg.norm(cup[:2]) <= 0.65  # about 0.5 m in front of the base
    # Footprints as circles: nothing overlaps, and everything stands on the table top.
    things = [("cup", cup[:2], task.tool.vessel.radius), ("bowl", bowl[:2], task.target.vessel.radius)]
    for o in scene.obstacles:
        half_height = o.size[2] / 2 if o.type == "box" else o.length / 2
        assert o.pose.xyz[2] - half_height == pytest.approx(table_top), o.name
        radius = np.linalg.norm(o.size[:2]) / 2 if o.type == "box" else o.radius
        things.append((o.name, np.array(o.pose.xyz[:2]), radius))
    for i, (a, pa, ra) in enumerate(things):
        for b, pb, rb in things[i + 1 :]:
            assert np.linalg.norm(pa - pb) > ra + rb, (a, b)
    # Clutter between the cup and the bowl: obstacles near the segment joining them.
    direction = (bowl[:2] - cup[:2]) / np.linalg.norm(bowl[:2] - cup[:2])
    between = 0
    for o in scene.obstacles:
        rel = np.array(o.pose.xyz[:2]) - cup[:2]
        along = rel @ direction
        across = abs(rel[0] * direction[1] - rel[1] * direction[0])
        between += 0 < along < np.linalg.norm(bowl[:2] - cup[:2]) and across < 0.15
    assert between >= 2


def test_the_grasp_holds_an_upright_cup_with_a_horizontal_hand():
    scene = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    tcp = scene.tool.pose.matrix() @ np.linalg.inv(scene_task(scene).tool.grasp.matrix())  # the grasp frame
    assert abs(tcp[2, 2]) < 1e-9  # approach axis horizontal
    assert tcp[2, 3] > 0.05  # the grasp is above the table top


def test_round_trip(tmp_path):
    scene = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    cmaplan.save_scene(scene, tmp_path / "copy.yaml")
    again = cmaplan.load_scene(tmp_path / "copy.yaml")
    assert again == scene
    assert again.to_yaml() == scene.to_yaml()
    assert not list(tmp_path.glob(".*.tmp"))  # the temporary file was renamed, not left behind


def test_round_trip_keeps_quaternions_and_joint_starts(tmp_path):
    scene = cmaplan.load_scene(write(tmp_path, MINIMAL))
    assert scene.target.pose.quat_xyzw == (0.0, 0.0, 0.0, 1.0)
    assert scene.robot.start == tuple(MINIMAL["robot"]["start"])
    cmaplan.save_scene(scene, tmp_path / "copy.yaml")
    assert cmaplan.load_scene(tmp_path / "copy.yaml") == scene
    assert cmaplan.parse_scene(scene.to_yaml()) == scene


def test_a_relative_urdf_path_follows_the_file_when_saved_elsewhere(tmp_path):
    (tmp_path / "robots").mkdir()
    shutil.copy(cmaplan.urdf_path("panda"), tmp_path / "robots" / "arm.urdf")
    document = broken(
        lambda d: d["robot"].update(urdf="robots/arm.urdf", base_link="panda_link0", tip_link="panda_hand")
    )
    scene = cmaplan.load_scene(write(tmp_path, document))
    assert resolve_problem(scene).robot.dof == 7
    (tmp_path / "elsewhere").mkdir()
    cmaplan.save_scene(scene, tmp_path / "elsewhere" / "scene.yaml")
    moved = cmaplan.load_scene(tmp_path / "elsewhere" / "scene.yaml")
    assert moved.robot.urdf == "../robots/arm.urdf"
    assert resolve_problem(moved).robot.dof == 7


def test_poses_convert_to_matrices_both_ways():
    rpy = Pose(xyz=(0.1, 0.2, 0.3), rpy=(0.3, -0.4, 1.2))
    m = rpy.matrix()
    c, s = math.cos, math.sin
    rz = np.array([[c(1.2), -s(1.2), 0], [s(1.2), c(1.2), 0], [0, 0, 1]])
    ry = np.array([[c(-0.4), 0, s(-0.4)], [0, 1, 0], [-s(-0.4), 0, c(-0.4)]])
    rx = np.array([[1, 0, 0], [0, c(0.3), -s(0.3)], [0, s(0.3), c(0.3)]])
    np.testing.assert_allclose(m[:3, :3], rz @ ry @ rx, atol=1e-12)
    np.testing.assert_allclose(Pose.from_matrix(m).matrix(), m, atol=1e-12)
    with pytest.raises(ValueError, match="Pose.from_matrix: expected real numbers, found dtype complex128"):
        Pose.from_matrix(m + 1e-3j)  # not cast to its real part


def test_numbers_in_exponent_notation_are_numbers(tmp_path):
    text = write(tmp_path, MINIMAL).read_text().replace("length: 0.12", "length: 1.2e-1")
    assert "1.2e-1" in text
    assert cmaplan.parse_scene(text).obstacles[1].length == pytest.approx(0.12)


# Each kind of bad file and the message it must give (after "<file>: ").
BAD = {
    "unknown top-level key": (
        lambda d: d.update(colour="red"),
        r"unknown key 'colour' \(expected one of: version, robot, table, task, tool, target, obstacles, "
        r"seed\)",
    ),
    "unknown nested key": (
        lambda d: d["obstacles"][1].update(colour="red"),
        r"obstacles\[1\]: unknown key 'colour' \(expected one of: name, type, size, radius, length, pose\)",
    ),
    "unknown key in a pose": (
        lambda d: d["tool"]["pose"].update(euler=[0, 0, 0]),
        r"tool\.pose: unknown key 'euler' \(expected one of: xyz, rpy, quat_xyzw\)",
    ),
    "missing key": (lambda d: d["tool"].pop("pose"), r"tool: missing required key 'pose'"),
    "missing top-level key": (lambda d: d.pop("seed"), r"^[^:]+: missing required key 'seed'$"),
    "missing version": (lambda d: d.pop("version"), r"missing required key 'version'"),
    "bad version": (
        lambda d: d.update(version=3),
        r"version: unsupported version 3 \(this reader reads version 2\)",
    ),
    "a version 1 scene": (
        lambda d: d.update(version=1),
        r"version: unsupported version 1 \(this reader reads version 2\): version 2 names a task file",
    ),
    "non-unit quaternion": (
        lambda d: d["target"]["pose"].update(quat_xyzw=[0, 0, 0, 1.1]),
        r"target\.pose\.quat_xyzw: expected a unit quaternion \(norm within 1e-06 of 1\), got norm 1\.1",
    ),
    "rpy and quaternion": (
        lambda d: d["target"]["pose"].update(rpy=[0, 0, 0]),
        r"target\.pose: expected exactly one of 'rpy', 'quat_xyzw', got both",
    ),
    "negative size": (
        lambda d: d["obstacles"][0].update(size=[0.1, -0.1, 0.2]),
        r"obstacles\[0\]\.size\[1\]: expected a number in \(0, 5\], got -0\.1",
    ),
    "zero radius": (
        lambda d: d["obstacles"][1].update(radius=0),
        r"obstacles\[1\]\.radius: expected a number in \(0, 5\], got 0\.0",
    ),
    "NaN": (
        lambda d: d["obstacles"][1].update(radius=float("nan")),
        r"obstacles\[1\]\.radius: expected a number in \(0, 5\], got nan",
    ),
    "infinity in a position": (
        lambda d: d["table"]["pose"].update(xyz=[0, float("inf"), 0]),
        r"table\.pose\.xyz\[1\]: expected a number in \[-10, 10\], got inf",
    ),
    "wrong type": (
        lambda d: d["obstacles"][1].update(length="tall"),
        r"obstacles\[1\]\.length: expected a number in \(0, 5\], got the string 'tall'",
    ),
    "boolean for a number": (
        lambda d: d.update(seed=True),
        r"seed: expected an integer, got the boolean True",
    ),
    "wrong shape": (
        lambda d: d["table"].update(size=[1.0, 1.0]),
        r"table\.size: expected a list of 3 numbers \[m\], got 2",
    ),
    "duplicate obstacle names": (
        lambda d: d["obstacles"][1].update(name="box"),
        r"obstacles\[1\]\.name: duplicate obstacle name 'box' \(also obstacles\[0\]\)",
    ),
    "box with a radius": (
        lambda d: d["obstacles"][0].update(radius=0.1),
        r"obstacles\[0\]: a box obstacle takes 'size', not 'radius'",
    ),
    "cylinder without a length": (
        lambda d: d["obstacles"][1].pop("length"),
        r"obstacles\[1\]: a cylinder obstacle needs 'length'",
    ),
    "unknown obstacle type": (
        lambda d: d["obstacles"][0].update(type="sphere"),
        r"obstacles\[0\]\.type: expected one of: box, cylinder; got 'sphere'",
    ),
    "obstacles not a list": (
        lambda d: d.update(obstacles={"name": "x"}),
        r"obstacles: expected a list, got a mapping",
    ),
    "unknown task": (
        lambda d: d.update(task="stir"),
        r"task: unknown shipped task 'stir'; expected one of: pour, scoop",
    ),
    "missing task file": (
        lambda d: d.update(task="tasks/stir.yaml"),
        r"task: task file not found: .*tasks/stir\.yaml",
    ),
    "task not a string": (
        lambda d: d.update(task={"type": "pour"}),
        r"task: expected a non-empty string, got a mapping",
    ),
    "unknown robot": (
        lambda d: d["robot"].update(urdf="pandas"),
        r"robot\.urdf: unknown shipped robot 'pandas' \(expected one of: kuka_iiwa, panda; or a path",
    ),
    "missing URDF file": (
        lambda d: d["robot"].update(urdf="nowhere.urdf", base_link="a", tip_link="b"),
        r"robot\.urdf: URDF file not found: .*nowhere\.urdf",
    ),
    "start of the wrong length": (
        lambda d: d["robot"].update(start=[0.0] * 6),
        r"robot\.start: expected 7 joint values for panda, got 6",
    ),
    "start outside the limits": (
        lambda d: d["robot"]["start"].__setitem__(3, 1.0),
        r"robot\.start\[3\]: panda_joint4 = 1\.0 is outside its limits \[-[\d.]+, -?[\d.]+\]",
    ),
    "start neither list nor grasp_tool": (
        lambda d: d["robot"].update(start="home"),
        r"robot\.start: expected a list of joint values or the string 'grasp_tool', got 'home'",
    ),
    "negative clearance": (
        lambda d: d["robot"].update(clearance=-0.01),
        r"robot\.clearance: expected a number in \[0, 0\.1\], got -0\.01",
    ),
    "clearance beyond the limit": (
        lambda d: d["robot"].update(clearance=0.5),
        r"robot\.clearance: expected a number in \[0, 0\.1\], got 0\.5",
    ),
    # Beyond the documented limits (cmaplan.limits).
    "the table 5 m below the robot": (
        lambda d: d["table"]["pose"].update(xyz=[0.4, 0.0, -5.025]),
        r"table\.pose\.xyz: expected the table's top within 1 m of the robot base's height 0 m, got its "
        r"top at -5 m",
    ),
    "an obstacle at x = 1e308": (
        lambda d: d["obstacles"][0]["pose"].update(xyz=[1e308, 0.0, 0.1]),
        r"obstacles\[0\]\.pose\.xyz\[0\]: expected a number in \[-10, 10\], got 1e\+308",
    ),
    "an obstacle out of reach": (
        lambda d: d["obstacles"][1]["pose"].update(xyz=[4.0, 0.0, 0.06]),
        r"obstacles\[1\]\.pose\.xyz: expected a position within 3 m of the robot's base, got one 4 m from it",
    ),
    "a target out of reach": (
        lambda d: d["target"]["pose"].update(xyz=[0.0, -3.5, 0.0]),
        r"target\.pose\.xyz: expected a position within 3 m of the robot's base, got one 3\.5 m from it",
    ),
    "a table 100 m long": (
        lambda d: d["table"].update(size=[100.0, 1.0, 0.05]),
        r"table\.size\[0\]: expected a number in \(0, 5\], got 100\.0",
    ),
    "too many obstacles": (
        lambda d: d.update(obstacles=[dict(d["obstacles"][0], name=f"box_{i}") for i in range(1001)]),
        r"obstacles: expected at most 1000 items, got 1001",
    ),
}


#: Cases that only the files a scene names tell: the scene file alone reads (it is plain data), the
#: problem (the scene with its task and robot) does not.
NAMED = {
    "unknown task",
    "missing task file",
    "missing URDF file",
    "start of the wrong length",
    "start outside the limits",
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scene_gives_its_message(tmp_path, case):
    edit, message = BAD[case]
    path = write(tmp_path, broken(edit))
    loaders = [cmaplan.load_problem] if case in NAMED else [cmaplan.load_scene, cmaplan.load_problem]
    for load in loaders:
        with pytest.raises(cmaplan.SceneError, match=message) as caught:
            load(path)
        assert str(caught.value).startswith(f"{path}: ")
        assert isinstance(caught.value, ValueError)
    if case in NAMED:
        assert cmaplan.load_scene(path).task == broken(edit)["task"]


def test_a_robot_urdf_error_names_the_scene_and_the_urdf(tmp_path):
    # The URDF is read with the problem, after the scene file.
    (tmp_path / "arm.urdf").write_text("<robot name='arm'><link name='base'/></robot>")
    robot = {"urdf": "arm.urdf", "base_link": "base", "tip_link": "hand", "start": "grasp_tool"}
    path = write(tmp_path, dict(MINIMAL, robot=robot))
    cmaplan.load_scene(path)
    with pytest.raises(cmaplan.SceneError) as caught:
        cmaplan.load_problem(path)
    assert str(caught.value).startswith(
        f"{path}: robot.urdf: {tmp_path / 'arm.urdf'}: unknown tip link 'hand'"
    )


@pytest.mark.parametrize("task", ["/dev/zero", "folder.yaml"])
def test_a_task_that_is_no_regular_file_is_named_for_what_it_is(tmp_path, task):
    (tmp_path / "folder.yaml").mkdir()
    path = write(tmp_path, dict(MINIMAL, task=task))
    kind = "a directory" if task == "folder.yaml" else r"a special file \(a device, a pipe or a socket\)"
    with pytest.raises(cmaplan.SceneError, match=f"task: .*: expected a task file, got {kind}"):
        cmaplan.load_problem(path)


def test_a_scene_file_larger_than_the_limit_is_refused_unread(tmp_path):
    path = write(tmp_path, "#" * (4 * 1024 * 1024 + 1))
    with pytest.raises(
        cmaplan.SceneError, match="expected a scene file of at most 4194304 bytes, got 4194305"
    ):
        cmaplan.load_scene(path)


def test_the_minimal_scene_is_valid(tmp_path):
    # Without this, a bad-file test could pass on an unrelated error in MINIMAL itself.
    scene = cmaplan.load_scene(write(tmp_path, MINIMAL))
    assert [o.name for o in scene.obstacles] == ["box", "jar"]


@pytest.mark.parametrize(
    ("name", "message"),
    [
        (
            "syntax_error.yaml",
            r"syntax_error\.yaml: line 5, column 10: YAML syntax error: mapping values are not allowed",
        ),
        (
            "not_a_mapping.yaml",
            r"not_a_mapping\.yaml: expected a mapping with keys version, robot, .*; got a list of 2",
        ),
        ("duplicate_key.yaml", r"duplicate_key\.yaml: line 5: duplicate key 'radius' \(first at line 3\)"),
    ],
)
def test_malformed_files_give_their_message(name, message):
    with pytest.raises(cmaplan.SceneError, match=message):
        cmaplan.load_scene(DATA / name)


def test_an_empty_file_is_an_error(tmp_path):
    with pytest.raises(ValueError, match=r"expected a mapping .*; got an empty document"):
        cmaplan.load_scene(write(tmp_path, ""))


def test_a_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="scene file not found: .*absent.yaml"):
        cmaplan.load_scene(tmp_path / "absent.yaml")


def test_unknown_shipped_scene():
    with pytest.raises(ValueError, match="unknown shipped scene 'nope'; expected one of: .*pour_default"):
        cmaplan.scene_path("nope")


def test_dataclasses_validate_when_built_in_python():
    with pytest.raises(cmaplan.SceneError, match=r"^missing required key 'pose'$"):
        Obstacle(name="a", type="box", size=(0.1, 0.1, 0.1))
    obstacle = Obstacle(name="a", type="box", size=[0.1, 0.1, 0.1], pose={"xyz": [0, 0, 0], "rpy": [0, 0, 0]})
    assert obstacle.size == (0.1, 0.1, 0.1) and isinstance(obstacle.pose, Pose)
    scene = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    with pytest.raises(cmaplan.SceneError, match=r"obstacles\[1\]\.name: duplicate obstacle name 'a'"):
        Scene(
            **{
                **{
                    f: getattr(scene, f)
                    for f in ("version", "robot", "table", "tool", "target", "task", "seed")
                },
                "obstacles": (obstacle, obstacle),
            }
        )
