"""The robots as pictures show them: each link's visual meshes in place of its collision primitives.

The shipped URDFs (``urdf/``) give every link the primitives planning and physics use, and draw them
too. Their robot descriptions name the model the primitives were fitted to (``visual_urdf``, for the
shipped robots pybullet_data's ``franka_panda/panda.urdf`` and ``kuka_iiwa/model.urdf``): that model has
the same link frames, so its ``<visual>`` elements go onto the same links unchanged. :func:`visual_urdf`
writes that variant of a scene's URDF (the collision elements, inertials and joints untouched, only
the visual elements of the links the model has replaced; a link it lacks, such as the iiwa's gripper,
keeps its primitives), its mesh paths made absolute. Only pictures, the ``--gui`` window and the
browser replay load it: the visual elements take no part in pybullet's dynamics, and the planner reads
the URDF's collision elements alone.
"""

from __future__ import annotations

import atexit
import copy
import os
import shutil
import tempfile
import threading
import xml.etree.ElementTree as ET
from pathlib import Path

from .scene import Scene

#: A ``visual_urdf`` that starts with this names a file in pybullet's data folder (pybullet_data).
PYBULLET_DATA = "pybullet_data/"

_lock = threading.Lock()
_written: dict[tuple, Path] = {}  # (URDF, its mtime, the visual model, its mtime) -> the variant
_folder: list[Path] = []  # the process's folder of variants, removed at exit


def robot_urdf(scene: Scene) -> Path:
    """The URDF file of a scene's robot: a shipped one, or the file the scene names."""
    urdf = scene.urdf_path()
    if urdf is None:
        from . import urdf_path

        urdf = Path(urdf_path(scene.robot.urdf))
    return urdf


def visual_model(scene: Scene) -> Path | None:
    """The URDF whose visual elements pictures show for a scene's robot (its description's
    ``visual_urdf``), or None when the description names none."""
    from .robot import description_path, robot_description

    named = robot_description(scene).visual_urdf
    if named is None:
        return None
    if named.startswith(PYBULLET_DATA):
        import pybullet_data

        path = Path(pybullet_data.getDataPath()) / named[len(PYBULLET_DATA) :]
    else:
        path = description_path(scene).parent / named
    if not path.is_file():
        raise FileNotFoundError(
            f"{description_path(scene)}: key 'visual_urdf': the visual model {named!r} was not found "
            f"(looked for {path})"
        )
    return path


def visual_urdf(scene: Scene) -> Path:
    """A URDF file of the scene's robot with its visual model's meshes (see the module docstring); the
    robot's own URDF when its description names no visual model. Written once per process and kept
    until it ends."""
    urdf = robot_urdf(scene)
    model = visual_model(scene)
    if model is None:
        return urdf
    key = (str(urdf.resolve()), urdf.stat().st_mtime_ns, str(model.resolve()), model.stat().st_mtime_ns)
    with _lock:
        if key not in _written:
            text = with_visuals(urdf.read_text(encoding="utf-8"), model, str(urdf))
            _written[key] = _write(f"{urdf.stem}.visual{len(_written)}.urdf", text)
        return _written[key]


def with_visuals(urdf_text: str, model: Path, source: str = "<string>") -> str:
    """``urdf_text`` with the ``<visual>`` elements of every link that ``model`` (a URDF file) has
    replaced by the model's, their mesh file names made absolute and named materials given their colour."""
    try:
        robot = ET.fromstring(urdf_text)
        visuals = ET.parse(model).getroot()
    except ET.ParseError as error:
        raise ValueError(f"{source}: cannot read the URDF with its visual model {model}: {error}") from None
    colours = _material_colours(visuals)
    by_link = {link.get("name"): link.findall("visual") for link in visuals.iter("link")}
    for link in robot.iter("link"):
        replacements = by_link.get(link.get("name"))
        if not replacements:
            continue
        for visual in link.findall("visual"):
            link.remove(visual)
        for index, visual in enumerate(replacements):
            visual = copy.deepcopy(visual)
            _resolve_meshes(visual, model.parent)
            _fill_material(visual, colours)
            link.insert(index, visual)
    return ET.tostring(robot, encoding="unicode")


def _material_colours(robot: ET.Element) -> dict[str, ET.Element]:
    """The ``<color>`` of every named material a URDF defines, at its top level or inside a visual."""
    colours: dict[str, ET.Element] = {}
    for material in robot.iter("material"):
        colour = material.find("color")
        if material.get("name") and colour is not None:
            colours.setdefault(material.get("name"), colour)
    return colours


def _resolve_meshes(visual: ET.Element, folder: Path) -> None:
    for mesh in visual.iter("mesh"):
        name = mesh.get("filename", "")
        relative = name[len("package://") :] if name.startswith("package://") else name
        path = Path(relative) if os.path.isabs(relative) else folder / relative
        if not path.is_file():
            raise FileNotFoundError(f"the visual model's mesh {name!r} was not found (looked for {path})")
        mesh.set("filename", str(path.resolve()))


def _fill_material(visual: ET.Element, colours: dict[str, ET.Element]) -> None:
    material = visual.find("material")
    if material is None or material.find("color") is not None or material.find("texture") is not None:
        return
    colour = colours.get(material.get("name"))
    if colour is not None:
        material.append(copy.deepcopy(colour))


def _write(name: str, text: str) -> Path:
    if not _folder:
        _folder.append(Path(tempfile.mkdtemp(prefix="cmaplan-visuals-")))
        atexit.register(_remove, _folder[0], os.getpid())
    path = _folder[0] / name
    path.write_text(text, encoding="utf-8")
    return path


def _remove(folder: Path, owner: int) -> None:
    if os.getpid() == owner:  # not in a forked worker that happens to exit through atexit
        shutil.rmtree(folder, ignore_errors=True)
