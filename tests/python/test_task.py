"""Task files: the shipped tasks, a message for each kind of bad file, and a task defined only in data."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import cmaplan
import numpy as np
import pytest
import yaml
from cmaplan import _core
from cmaplan.planning import build_problem, default_planner_settings, plan
from cmaplan.simulation import simulate
from cmaplan.task import TaskError, load_task, parse_task, shipped_tasks, task_path

POUR = yaml.safe_load(Path(task_path("pour")).read_text())


def write(folder: Path, document, name: str = "task.yaml") -> Path:
    path = folder / name
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def broken(edit) -> dict:
    document = copy.deepcopy(POUR)
    edit(document)
    return document


def test_the_shipped_tasks_load():
    assert shipped_tasks() == ["pour", "scoop"]
    pour, scoop = load_task(task_path("pour")), load_task(task_path("scoop"))
    assert pour.tool.vessel is not None and pour.content.start == "in_tool"
    assert pour.success.measure == "in_target" and pour.heading_axis is None
    assert scoop.tool.vessel is None and len(scoop.tool.shapes) <= 16 and scoop.tool.holds is not None
    assert scoop.target.tool_contact and scoop.content.start == "on_target"
    assert scoop.success.measure == "in_tool" and scoop.success.min_height == pytest.approx(0.20)
    assert scoop.heading_axis == (1.0, 0.0, 0.0)


def test_the_scoop_holds_its_content_in_its_tray():
    scoop = load_task(task_path("scoop")).tool
    holds = scoop.holds.pose.matrix()
    low = holds[:3, 3] - np.asarray(scoop.holds.size) / 2
    # The tray's floor is the body frame's xy plane: what it holds lies above it, between the walls.
    assert low[2] == pytest.approx(0.0, abs=1e-6)
    walls = [s for s in scoop.shapes if s.size[1] < 0.01 and s.size[0] > 0.05]
    assert len(walls) == 2
    inner = min(abs(w.pose.xyz[1]) - w.size[1] / 2 for w in walls)
    assert holds[1, 3] + scoop.holds.size[1] / 2 <= inner + 1e-9


BAD = {
    "unknown key": (
        lambda d: d.update(colour="red"),
        r"unknown key 'colour' \(expected one of: version, name,",
    ),
    "unknown nested key": (lambda d: d["tool"].update(handle=1), r"tool: unknown key 'handle'"),
    "missing key": (lambda d: d["tool"].pop("grasp"), r"tool: missing required key 'grasp'"),
    # Beyond the documented limits (cmaplan.limits).
    "a 1e308 kg tool": (
        lambda d: d["tool"].update(mass=1e308),
        r"tool\.mass: expected a number in \(0, 20\], got 1e\+308",
    ),
    "a start height of 1e6 m": (
        lambda d: d["tool"].update(start_height=1e6),
        r"tool\.start_height: expected a number in \[0, 1\], got 1000000\.0",
    ),
    "a goal tolerance of 1e308": (
        lambda d: d["goal"].update(angle_tolerance=[1e308, 0.15]),
        r"goal\.angle_tolerance\[0\]: expected a number in \[0, 3\.14159\], got 1e\+308",
    ),
    "beads denser than osmium": (
        lambda d: d["content"].update(density=1e6),
        r"content\.density: expected a number in \(0, 25000\], got 1000000\.0",
    ),
    "spin without the scene's pose": (
        lambda d: d["tool"].update(spin=[0.2, 1.0]),
        r"tool.spin: expected -pi <= low <= 0 <= high <= pi, got \[0.2, 1.0\]",
    ),
    "bad version": (
        lambda d: d.update(version=3),
        r"version: unsupported task version 3 \(this reader reads versions 1 and 2\)",
    ),
    "vessel and shapes": (
        lambda d: d["tool"].update(shapes=[{"type": "box", "size": [0.1, 0.1, 0.1]}]),
        r"tool: expected exactly one of 'vessel', 'shapes', got both",
    ),
    "neither vessel nor shapes": (
        lambda d: d["target"].pop("vessel"),
        r"target: expected exactly one of 'vessel', 'shapes', got neither",
    ),
    "wall thicker than the cup": (
        lambda d: d["tool"]["vessel"].update(wall=0.05),
        r"tool\.vessel\.wall: expected wall < radius, got wall 0\.05 m >= radius 0\.035 m",
    ),
    "NaN": (
        lambda d: d["tool"]["vessel"].update(radius=math.nan),
        r"tool\.vessel\.radius: expected a number in \(0, 5\]",
    ),
    "box without a size": (
        lambda d: d["tool"].update(vessel=None, shapes=[{"type": "box", "radius": 0.1}]),
        r"tool\.shapes\[0\]: a box needs 'size'",
    ),
    "content in a tool that holds none": (
        lambda d: d["tool"].update(vessel=None, shapes=[{"type": "box", "size": [0.05, 0.05, 0.1]}]),
        r"content\.start: content that starts in_tool needs a vessel tool",
    ),
    "unknown region coordinate": (
        lambda d: d["transition"]["bounds"].update(depth=[0, 1]),
        r"transition\.bounds: unknown key 'depth'",
    ),
    "cartesian bounds in a cylindrical region": (
        lambda d: d["transition"]["bounds"].update(x=[0, 1]),
        r"transition\.bounds: a cylindrical region has no coordinate 'x'",
    ),
    "inverted bounds": (
        lambda d: d["transition"]["bounds"].update(z=[0.4, 0.15]),
        r"transition\.bounds\.z: expected lower <= upper, got \[0\.4, 0\.15\]",
    ),
    "transition below the rim": (
        lambda d: d["target"]["vessel"].update(height=0.2),
        r"transition\.bounds\.z: the transition region's lowest z 0\.15 m is not above the bowl "
        r"\(0\.2 m high\)",
    ),
    "headed tool with a fixed yaw": (
        lambda d: (d.update(heading_axis=[1, 0, 0]), d["transition"]["bounds"].update(yaw=[0, 0.5])),
        r"transition\.bounds\.yaw: a headed tool is turned to face the target",
    ),
    "zero axis": (lambda d: d.update(upright_axis=[0, 0, 0]), r"upright_axis: expected a non-zero axis"),
    "unknown score weight": (lambda d: d.update(scoring={"w4": 1.0}), r"scoring: unknown key 'w4'"),
    "negative score weight": (
        lambda d: d.update(scoring={"w1": -1.0}),
        r"scoring: w1: expected >= 0, got -1\.0",
    ),
    "more successes than beads": (
        lambda d: d["success"].update(min_beads=60),
        r"success\.min_beads: expected at most the content's 50 beads, got 60",
    ),
    "unknown measure": (
        lambda d: d["success"].update(measure="in_bowl"),
        r"success\.measure: expected one of: in_target, in_tool; got 'in_bowl'",
    ),
    "unknown generalisation": (
        lambda d: d.update(generalisation="mirror"),
        r"generalisation: expected one of: rotation_dilatation, z_rotation_dilatation,",
    ),
    "spill tilt beyond a half turn": (
        lambda d: d["spill"].update(tilt=4.0),
        r"spill\.tilt: expected at most pi, got 4\.0",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_task_gives_its_message(tmp_path, case):
    edit, message = BAD[case]
    path = write(tmp_path, broken(edit))
    with pytest.raises(TaskError, match=message) as caught:
        load_task(path)
    assert str(caught.value).startswith(f"{path}: ")


def test_the_unbroken_task_is_valid(tmp_path):
    # Without this, a bad-file test could pass on an unrelated error in the copy itself.
    assert load_task(write(tmp_path, POUR)) == load_task(task_path("pour"))


def test_a_scene_names_the_task_file_that_breaks(tmp_path):
    write(tmp_path, broken(lambda d: d["success"].update(min_beads=0)), "mine.yaml")
    scene = yaml.safe_load(Path(cmaplan.scene_path("pour_default")).read_text())
    scene["task"] = "mine.yaml"
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scene))
    with pytest.raises(
        cmaplan.SceneError, match=r"scene\.yaml: task: .*mine\.yaml: success\.min_beads: expected"
    ):
        cmaplan.load_problem(path)


def test_a_missing_demonstration_is_reported(tmp_path):
    task = load_task(write(tmp_path, broken(lambda d: d.update(demonstration="nowhere.csv"))))
    with pytest.raises(TaskError, match=r"demonstration: demonstration file not found: .*nowhere\.csv"):
        task.load_demonstration()


def test_syntax_errors_name_the_line(tmp_path):
    with pytest.raises(TaskError, match=r"^t\.yaml: line 3, column 1: YAML syntax error"):
        parse_task("version: 1\nname: [unclosed\n", source="t.yaml")


# A task the planner, the sampler and the simulator have never seen, described only in data: tipping
# 20 large beads out of a wide mug into a low basin, from the pouring demonstration (copied next to
# the task file), with its own regions, weights and success measure.
BASIN = {
    "version": 1,
    "name": "tip_into_basin",
    "demonstration": "tip_demo.csv",
    "tool": {
        "name": "mug",
        "vessel": {"radius": 0.04, "height": 0.09, "wall": 0.004},
        "frame": {"xyz": [0.0, 0.0, 0.09], "rpy": [0.0, 0.0, 0.0]},
        "grasp": {"xyz": [0.075, 0.0, 0.095], "rpy": [0.0, -1.5707963267948966, 0.0]},
        "mass": 0.2,
        "control_points": [[0.0, 0.0, -0.045], [0.04, 0.0, 0.0], [-0.04, 0.0, 0.0]],
    },
    "target": {"name": "basin", "vessel": {"radius": 0.11, "height": 0.05, "wall": 0.005}, "mass": 0.5},
    "transition": {
        "coordinates": "cylindrical",
        "bounds": {
            "radius": [0.16, 0.36],
            "azimuth": [-math.pi, math.pi],
            "z": [0.14, 0.36],
            "roll": [-0.1, 0.1],
            "pitch": [-0.1, 0.1],
            "yaw": [-math.pi, math.pi],
        },
    },
    "goal": {"position_tolerance": [0.02, 0.02, 0.02], "angle_tolerance": [0.1, 0.1]},
    "constraint": {"type": "upright", "tolerance": 0.05},
    "spill": {"tilt": 0.7, "radius": 0.13},
    "scoring": {"gamma": 1.2},
    "content": {"count": 20, "radius": 0.008, "density": 2500.0, "start": "in_tool"},
    "success": {"measure": "in_target", "min_beads": 15},
}


def test_a_task_defined_only_in_data_plans_and_simulates(tmp_path):
    (tmp_path / "tip_demo.csv").write_text(Path(cmaplan.demonstration_path("pour")).read_text())
    write(tmp_path, BASIN, "basin.yaml")
    scene = yaml.safe_load(Path(cmaplan.scene_path("pour_default")).read_text())
    scene["task"] = "basin.yaml"
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scene))
    setup = build_problem(cmaplan.load_scene(path))
    assert setup.task.name == "tip_into_basin" and setup.task.score_settings().gamma == 1.2
    settings = default_planner_settings(setup.task)
    assert settings.constraint_tolerance == 0.05 and settings.sampler.score.gamma == 1.2
    settings.max_iterations = 3000
    result = plan(setup, "hybrid", seed=0, time_limit=None, settings=settings)
    assert result.status == _core.PlanStatus.SOLVED, result.message
    # The rollout ends within the task's goal tolerances of the basin, at the demonstration's height.
    end = np.asarray(result.transition.poses)[-1]
    basin = setup.scene.target.pose.matrix()
    assert abs(end[2, 3] - basin[2, 3] - setup.demonstration.poses[-1][2, 3]) < 0.02 + 0.03
    simulated = simulate(setup, result.trajectory)
    assert simulated.beads.total == 20
    assert simulated.delivered == simulated.beads.target >= setup.task.success.min_beads


def test_the_planner_keeps_the_target_clearance():
    bowl = load_task(task_path("pour")).target
    (shape,) = bowl.planner_shapes()
    radius, length, _ = shape.size
    assert shape.type == "cylinder" and bowl.clearance == 0.005
    assert radius == pytest.approx(bowl.vessel.radius + bowl.clearance)
    assert length == pytest.approx(bowl.vessel.height + bowl.clearance)
    assert shape.origin[2, 3] - length / 2 == pytest.approx(0.0)  # standing on the table
    assert load_task(task_path("scoop")).target.clearance == 0.0


def test_a_static_demonstration_names_the_task_and_the_file(tmp_path):
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("pour"))
    still = cmaplan.Demonstration(demo.t, np.repeat(demo.poses[:1], len(demo), axis=0))
    cmaplan.save_demonstration(still, tmp_path / "still.csv")
    path = write(tmp_path, dict(POUR, demonstration="still.csv"))
    with pytest.raises(TaskError) as caught:
        load_task(path).load_demonstration()
    assert str(caught.value).startswith(f"{path}: demonstration: {tmp_path / 'still.csv'}: expected a tool")
    scene = cmaplan.load_scene(cmaplan.scene_path("pour_default"))
    with pytest.raises(ValueError, match="the demonstration: expected a tool that moves"):
        build_problem(scene, demonstration=still)


def test_version_1_grasps_are_in_the_tip_link_frame_and_version_2_in_the_grasp_frame(tmp_path):
    from cmaplan.problem import resolve_problem

    def on_tip(problem):  # the tool's body frame in the tip link's frame, as the robot holds it
        return problem.robot.tool @ problem.tool_from_body

    problem = cmaplan.load_problem(cmaplan.scene_path("pour_default"))
    assert problem.task.version == 2
    # The Panda's grasp frame is 10.34 cm along panda_hand's z: the same cup in a version 1 file.
    text = Path(cmaplan.task_path("pour")).read_text()
    old = text.replace("\nversion: 2\n", "\nversion: 1\n").replace(
        "[0.07, 0.0, 0.0016]", "[0.07, 0.0, 0.105]"
    )
    (tmp_path / "pour_v1.yaml").write_text(old)
    v1 = cmaplan.load_task(tmp_path / "pour_v1.yaml")
    assert v1.version == 1
    np.testing.assert_allclose(on_tip(resolve_problem(problem.scene, v1)), on_tip(problem), atol=1e-12)
    grasp_frame = problem.description.grasp_frame.matrix()
    np.testing.assert_allclose(on_tip(problem), grasp_frame @ problem.task.tool.grasp.matrix(), atol=1e-12)
