"""The robots drawn with their visual meshes (cmaplan.visuals): in pictures and the --gui window, while
the physics and the planner keep the collision primitives."""

from __future__ import annotations

from pathlib import Path

import cmaplan
import numpy as np
import pybullet_data
import pytest
from cmaplan import render, visuals
from cmaplan.planning import build_problem
from cmaplan.scene import load_scene
from cmaplan.simulation import ActionSimulation, SimulationSettings

DATA = Path(pybullet_data.getDataPath())


@pytest.fixture(scope="module")
def setup():
    return build_problem(load_scene(cmaplan.scene_path("pour_default")))


def visual_files(simulation: ActionSimulation) -> dict[int, list[str]]:
    """The mesh files of the robot's visual shapes, by link index (-1 the base)."""
    p, c = simulation.p, simulation.client
    files: dict[int, list[str]] = {}
    for shape in p.getVisualShapeData(simulation.arm.body, physicsClientId=c):
        if shape[2] == p.GEOM_MESH:
            files.setdefault(shape[1], []).append(shape[4].decode())
    return files


def collision_shapes(simulation: ActionSimulation) -> list[tuple]:
    p, c, body = simulation.p, simulation.client, simulation.arm.body
    return [
        (link, shape[2], tuple(np.round(shape[3], 6)))
        for link in range(-1, p.getNumJoints(body, physicsClientId=c))
        for shape in p.getCollisionShapeData(body, link, physicsClientId=c)
    ]


def test_pictures_load_the_pandas_meshes_and_keep_its_collision_primitives(setup):
    with ActionSimulation(setup, meshes=True) as drawn, ActionSimulation(setup) as plain:
        files = visual_files(drawn)
        assert visual_files(plain) == {}  # the primitives, drawn as themselves
        # Every link of the Panda with geometry (11 of its 13: link8 and the grasp target have none).
        assert len(files) == 11
        meshes = {
            Path(name).relative_to(DATA / "franka_panda" / "meshes").as_posix()
            for f in files.values()
            for name in f
        }
        assert {"visual/link1.obj", "visual/hand.obj", "visual/finger.obj", "collision/link0.obj"} <= meshes
        assert all(Path(name).is_file() for f in files.values() for name in f)
        # Collision: the same primitives in both, none of them read from a mesh file (pybullet turns
        # a URDF cylinder into a convex mesh of its own, named by no file).
        assert collision_shapes(drawn) == collision_shapes(plain)
        body, p = drawn.arm.body, drawn.p
        for link in range(-1, p.getNumJoints(body, physicsClientId=drawn.client)):
            for shape in p.getCollisionShapeData(body, link, physicsClientId=drawn.client):
                assert not shape[4].decode().endswith((".obj", ".stl")), shape


def test_the_meshes_change_nothing_in_the_physics(setup):
    q0 = np.asarray(setup.problem.start)
    states = []
    for meshes in (False, True):
        with ActionSimulation(setup, SimulationSettings(seed=3), meshes=meshes) as simulation:
            simulation.prepare(q0)  # grasp, beads, a second of settling
            simulation.step(120)
            states.append((simulation.joint_positions(), simulation.bead_positions()))
    np.testing.assert_array_equal(states[0][0], states[1][0])
    np.testing.assert_array_equal(states[0][1], states[1][1])


def test_a_picture_shows_the_mesh_robot_not_the_primitives(setup):
    camera = render.scene_camera(setup.scene, 320, 240)
    images = {}
    for meshes in (False, True):
        with ActionSimulation(setup, meshes=meshes) as simulation:
            simulation.set_configuration(np.asarray(setup.problem.start))
            images[meshes] = render.render(simulation.p, simulation.client, camera).astype(int)
    changed = np.abs(images[True] - images[False]).max(axis=2) > 40
    assert changed.mean() > 0.01  # the arm's silhouette moved: meshes lie inside the primitives
    # The Panda's joint caps are dark grey; the primitives are white and light grey.
    dark = {
        meshes: int(((np.ptp(image, axis=2) < 12) & (image.max(axis=2) < 110)).sum())
        for meshes, image in images.items()
    }
    assert dark[True] > 100 and dark[False] == 0, dark


def test_render_scene_draws_the_meshes_from_the_start_alone(tmp_path, monkeypatch):
    from cmaplan import planning
    from cmaplan.problem import load_problem
    from cmaplan.world import collision_world

    scene = cmaplan.scene_path("pour_default")
    # The picture's start is the plan's (the same grasp), found without a DMP or a planning problem.
    problem = load_problem(scene)
    _, start, grasp = planning.start_state(problem, collision_world(problem))
    assert grasp is not None
    np.testing.assert_array_equal(start, planning.build_problem(problem).problem.start)

    def no_planning(*args, **kwargs):
        raise AssertionError("a picture built the planning problem")

    monkeypatch.setattr(planning, "build_problem", no_planning)
    out = render.render_scene(scene, tmp_path / "scene.png", render.Camera(width=64, height=48))
    assert out.read_bytes().startswith(b"\x89PNG")


def test_the_iiwa_gets_its_arm_meshes_and_keeps_the_gripper_primitives():
    text = Path(cmaplan.urdf_path("kuka_iiwa")).read_text()
    variant = visuals.with_visuals(text, DATA / "kuka_iiwa" / "model.urdf")
    import xml.etree.ElementTree as ET

    links = {link.get("name"): link for link in ET.fromstring(variant).iter("link")}
    for k in range(8):
        meshes = [m.get("filename") for m in links[f"lbr_iiwa_link_{k}"].iter("mesh")]
        assert meshes == [str((DATA / "kuka_iiwa" / "meshes" / f"link_{k}.obj").resolve())]
    gripper = links["iiwa_gripper"]
    assert gripper.findall("visual/geometry/mesh") == []
    assert gripper.findall("visual/geometry/box") or gripper.findall("visual/geometry/cylinder")
    # The collision elements are the shipped file's.
    original = {link.get("name"): link for link in ET.fromstring(text).iter("link")}
    for name, link in links.items():
        assert [ET.tostring(e) for e in link.findall("collision")] == [
            ET.tostring(e) for e in original[name].findall("collision")
        ]


def test_a_missing_visual_model_or_mesh_is_an_error_naming_it(tmp_path):
    model = tmp_path / "model.urdf"
    model.write_text(
        '<robot name="r"><link name="panda_link1"><visual><geometry>'
        '<mesh filename="package://meshes/absent.obj"/></geometry></visual></link></robot>'
    )
    text = Path(cmaplan.urdf_path("panda")).read_text()
    with pytest.raises(FileNotFoundError, match="absent.obj"):
        visuals.with_visuals(text, model)
    model.write_text("<robot")
    with pytest.raises(ValueError, match="cannot read the URDF"):
        visuals.with_visuals(text, model)


def test_a_description_naming_a_visual_model_that_is_not_there_is_an_error(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(Path(cmaplan.urdf_path("panda")).read_text())
    shipped = Path(cmaplan.urdf_path("panda")).with_suffix(".yaml").read_text()
    (tmp_path / "arm.yaml").write_text(
        shipped.replace("pybullet_data/franka_panda/panda.urdf", "nowhere.urdf")
    )
    scene_text = Path(cmaplan.scene_path("pour_default")).read_text()
    scene_file = tmp_path / "scene.yaml"
    robot = f"urdf: {urdf.name}\n  base_link: panda_link0\n  tip_link: panda_hand"
    scene_file.write_text(scene_text.replace("urdf: panda", robot))
    scene = load_scene(scene_file)
    assert scene.urdf_path() is not None
    with pytest.raises(FileNotFoundError, match="visual_urdf.*nowhere.urdf"):
        visuals.visual_urdf(scene)
