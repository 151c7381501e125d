"""``cmaplan replay``: a recorded execution (:mod:`cmaplan.recording`) as one HTML file that a browser
opens from disk, with no server and no network: the robot with its visual meshes, the tool, the target,
the obstacles and the beads moving over time, the planned tool path drawn (the tree planner's part in
:data:`~cmaplan.render.PLANNED_COLOUR`, the DMP's in :data:`~cmaplan.render.DMP_COLOUR`).

It is built on meshcat (https://github.com/rdeits/meshcat, MIT licence): the file holds meshcat's
viewer (``meshcat/viewer/dist/main.min.js``, three.js inside it, from the installed meshcat package)
and the scene as meshcat's own commands (:mod:`meshcat.commands`, MessagePack) run when the page loads,
as meshcat's static HTML export writes them, but made here without meshcat's server. The viewer gives
orbit, pan and zoom with the mouse, and its "Animations" panel play, pause, reset, a time slider and
the playback speed; a caption names the method, the scene and the phase at the slider's time.
``FILE.html#t=5.2`` opens the execution 5.2 s in, paused.

The geometry is the simulation's: the recording's scene is built in pybullet
(:class:`~cmaplan.simulation.ActionSimulation`, the robot with :mod:`cmaplan.visuals`' meshes), every
visual shape read back from it (``getVisualShapeData``), and every recorded state put back into it
(:meth:`~cmaplan.simulation.ActionSimulation.restore`) to read the links' poses. A scene, task or
demonstration changed since the recording is an error (as ``cmaplan simulate`` refuses a plan), unless
``ignore_scene_change``.
"""

from __future__ import annotations

import base64
import html
import json
import os
import warnings
from pathlib import Path

import numpy as np

from . import render
from .files import write_atomically
from .geometry import axis_rotation, pose_matrix, translation
from .meshes import ObjMesh, read_obj
from .recording import PHASE_CAPTIONS, Recording, load_recording

#: The vertical field of view of meshcat's camera [deg].
VIEWER_FOV = 75.0


def write_replay(
    recording_file: str | os.PathLike, out: str | os.PathLike, ignore_scene_change: bool = False
) -> Path:
    """Write the replay of a recording file (``cmaplan simulate --record``, ``cmaplan demo``) as a
    self-contained HTML file, atomically. Raises ValueError for a recording that does not fit its
    scene, FileNotFoundError for a missing file."""
    recording = load_recording(recording_file)
    problem = _recorded_problem(recording, recording_file, ignore_scene_change)
    return write_atomically(out, replay_html(recording, problem, title=Path(recording_file).name))


def _recorded_problem(recording: Recording, source, ignore_scene_change: bool):
    from .planning import fingerprint_changes
    from .problem import load_problem

    scene_file = Path(recording.scene_file)
    if not scene_file.is_absolute() and not scene_file.exists():
        scene_file = Path(source).parent / scene_file
    if not scene_file.exists():
        raise FileNotFoundError(f"{source}: the recording's scene file was not found: {recording.scene_file}")
    problem = load_problem(scene_file)
    if recording.fingerprint is not None and not ignore_scene_change:
        changed = fingerprint_changes(recording.fingerprint, problem.scene, problem.task)
        if changed:
            raise ValueError(
                f"{source}: the {' and '.join(changed)} changed since the recording ({scene_file}): "
                "record it again, or pass --ignore-scene-change"
            )
    return problem


def replay_html(recording: Recording, problem, title: str = "") -> str:
    """The replay page of a recording in its resolved scene (see the module docstring)."""
    commands = _scene_commands(recording, problem)
    viewer = (Path(_meshcat_folder()) / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
    notices = _licences().replace("*/", "* /")
    encoded = json.dumps([base64.b64encode(command).decode("ascii") for command in commands])
    phases = json.dumps(
        [{"start": p.start, "end": p.end, "caption": PHASE_CAPTIONS[p.name]} for p in recording.phases]
    )
    from .planning import METHOD_LABELS

    heading = f"{METHOD_LABELS.get(recording.method, recording.method)} on {Path(recording.scene_file).name}"
    return _PAGE.format(
        title=html.escape(title or heading),
        heading=html.escape(heading),
        viewer=viewer.replace("</script>", "<\\/script>"),
        notices=notices.replace("</script>", "<\\/script>"),
        commands=encoded,
        phases=phases,
        planned=_css(render.PLANNED_COLOUR),
        dmp=_css(render.DMP_COLOUR),
    )


def _meshcat_folder() -> str:
    import importlib.util

    spec = importlib.util.find_spec("meshcat")
    if spec is None or spec.origin is None:
        raise RuntimeError("cmaplan replay needs the meshcat package (pip install meshcat)")
    return str(Path(spec.origin).parent)


def _licences() -> str:
    """meshcat's licence and those of the libraries its viewer bundles (three.js and others), which the
    page carries with the viewer."""
    from importlib import metadata

    texts = []
    try:
        licence = metadata.distribution("meshcat").read_text("LICENSE.txt")
    except metadata.PackageNotFoundError:
        licence = None
    texts.append(f"meshcat (https://github.com/rdeits/meshcat-python):\n{licence or 'MIT License'}")
    bundled = Path(_meshcat_folder()) / "viewer" / "dist" / "main.min.js.LICENSE.txt"
    if bundled.is_file():
        texts.append(f"Libraries in meshcat's viewer:\n{bundled.read_text(encoding='utf-8')}")
    return "\n\n".join(texts)


def _css(rgba) -> str:
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgba[:3])


# -- the scene as meshcat commands ----------------------------------------------------------------------


def _meshcat():
    """meshcat's modules for building a scene. Importing meshcat also imports its server, whose pyzmq
    event loop warns that it is deprecated: that part is never used here."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from meshcat import animation, commands, geometry, path
    return animation, commands, geometry, path


def _scene_commands(recording: Recording, problem) -> list[bytes]:
    import umsgpack

    animations, mc, g, paths = _meshcat()
    Animation, NodePath = animations.Animation, paths.Path

    from .simulation import ActionSimulation, SimulationSettings

    out: list[bytes] = []

    def send(command) -> None:
        out.append(umsgpack.packb(command.lower()))

    root = NodePath(("cmaplan",))
    animation = Animation(default_framerate=recording.rate)
    with ActionSimulation(problem, SimulationSettings(beads=0), meshes=True) as simulation:
        _check_fits(recording, simulation)
        p, c = simulation.p, simulation.client
        # Static: the table. Moving: the bodies the recording holds, and the robot's links.
        bodies = {name: simulation.bodies[name] for name in ("table", *recording.bodies)}
        for name, body in bodies.items():
            for k, (geometry, material, local) in enumerate(_visuals(p, c, body, -1, g)):
                send(mc.SetObject(geometry, material, root.append(f"{name}/shape{k}")))
                send(mc.SetTransform(local, root.append(f"{name}/shape{k}")))
        robot = simulation.arm.body
        links = list(range(-1, p.getNumJoints(robot, physicsClientId=c)))
        for link in links:
            for k, (geometry, material, local) in enumerate(_visuals(p, c, robot, link, g)):
                path = root.append(f"robot/link{link + 1}/shape{k}")
                send(mc.SetObject(geometry, material, path))
                send(mc.SetTransform(local, path))
        radius = problem.task.content.radius
        bead_material = g.MeshLambertMaterial(color=0xC0C2CC)
        for b in range(recording.beads.shape[1]):
            send(mc.SetObject(g.Sphere(radius), bead_material, root.append(f"beads/{b}")))
        _path_commands(recording, root, send, g)

        for k, t in enumerate(recording.times):
            joints, poses, beads = recording.joints[k], recording.poses[k], recording.beads[k]
            simulation.restore(joints, poses, beads)
            frame = float(t) * recording.rate  # meshcat counts keys in frames of its clip's rate
            for name, pose in zip(recording.bodies, poses):
                _key(animation, root.append(name), frame, pose[:3], pose[3:])
            for link in links:
                position, quaternion = _link_frame(p, c, robot, link)
                _key(animation, root.append(f"robot/link{link + 1}"), frame, position, quaternion)
            for b, position in enumerate(beads):
                _key(animation, root.append(f"beads/{b}"), frame, position)
        first = recording.poses[0]
        for name, pose in zip(recording.bodies, first):  # where everything starts, before any playing
            send(mc.SetTransform(pose_matrix(pose[:3], pose[3:]), root.append(name)))
    # The viewer orbits its origin: the scene moved so that the pictures' camera target is there, and
    # the camera where the pictures' camera is.
    camera = render.scene_camera(problem.scene)
    centre, eye = np.asarray(camera.target), camera_position(camera) - np.asarray(camera.target)
    eye *= np.tan(np.radians(camera.fov / 2)) / np.tan(np.radians(VIEWER_FOV / 2))  # the same framing
    send(mc.SetTransform(translation(*-centre), root))
    send(mc.SetProperty("visible", False, NodePath(("Grid",))))
    send(mc.SetProperty("visible", False, NodePath(("Axes",))))
    # The viewer's camera sits in a frame turned from three.js's y-up to z-up: (x, y, z) is (x, z, -y).
    camera_node = NodePath(("Cameras", "default", "rotated", "<object>"))
    send(mc.SetProperty("position", [float(eye[0]), float(eye[2]), float(-eye[1])], camera_node))
    send(mc.SetAnimation(animation, play=True, repetitions=1))
    return out


def camera_position(camera: render.Camera) -> np.ndarray:
    """Where a picture's camera (:class:`~cmaplan.render.Camera`) stands in the world [m]."""
    yaw, pitch = np.radians(camera.yaw), np.radians(camera.pitch)
    # pybullet's yaw 0 looks along +y from the -y side; pitch below zero looks down.
    looking = np.array([-np.sin(yaw) * np.cos(pitch), np.cos(yaw) * np.cos(pitch), np.sin(pitch)])
    return np.asarray(camera.target, dtype=float) - camera.distance * looking


def _check_fits(recording: Recording, simulation) -> None:
    joints = tuple(name for _, name in simulation.arm.movable)
    if joints != recording.joint_names:
        raise ValueError(
            f"the recording's joints ({', '.join(recording.joint_names)}) are not the scene's robot's "
            f"({', '.join(joints)})"
        )
    bodies = tuple(simulation.moving_bodies())
    if bodies != recording.bodies:
        raise ValueError(
            f"the recording's bodies ({', '.join(recording.bodies)}) are not the scene's "
            f"({', '.join(bodies)})"
        )


def _key(animation, path, frame: float, position, quaternion=None) -> None:
    clip = animation.clips.setdefault(path, _meshcat()[0].AnimationClip(fps=animation.default_framerate))
    clip.set_property(frame, "position", "vector3", [float(v) for v in position])
    if quaternion is not None:
        clip.set_property(frame, "quaternion", "quaternion", [float(v) for v in quaternion])  # x y z w


def _link_frame(p, c: int, body: int, link: int):
    """The frame a link's visual shapes are placed in: its URDF frame."""
    if link < 0:
        return p.getBasePositionAndOrientation(body, physicsClientId=c)
    state = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=c)
    return state[4], state[5]


def _visuals(p, c: int, body: int, link: int, g) -> list:
    """The visual shapes of a body's link as meshcat (geometry, material, local transform): boxes,
    cylinders, spheres and meshes (OBJ files), placed in the link's centre of mass frame."""
    shapes = []
    for shape in p.getVisualShapeData(body, physicsClientId=c):
        if shape[1] != link:
            continue
        kind, size, filename = shape[2], shape[3], shape[4].decode()
        local = pose_matrix(shape[5], shape[6])
        colour = int("".join(f"{round(255 * min(max(v, 0.0), 1.0)):02x}" for v in shape[7][:3]), 16)
        material = g.MeshLambertMaterial(color=colour)
        if kind == p.GEOM_BOX:
            geometry = g.Box(list(size))
        elif kind == p.GEOM_SPHERE:
            geometry = g.Sphere(size[0])
        elif kind in (p.GEOM_CYLINDER, p.GEOM_CAPSULE):
            geometry = g.Cylinder(size[0], size[1])  # (length, radius); meshcat's axis is y, pybullet's z
            local = local @ axis_rotation((1.0, 0.0, 0.0), np.pi / 2)
        elif kind == p.GEOM_MESH and filename.lower().endswith(".obj"):
            for part in _obj_parts(Path(filename), np.asarray(size), shape[7][:3]):
                shapes.append((part, g.MeshLambertMaterial(vertexColors=True), local))
            continue
        else:
            continue  # a shape meshcat is not given (none in cmaplan's scenes and robots)
        shapes.append((geometry, material, local))
    return shapes


def _obj_parts(path: Path, scale: np.ndarray, rgb) -> list:
    """A Wavefront OBJ file as meshcat triangle meshes with per-vertex colours and normals."""
    geometry = _meshcat()[2]

    class ShadedMesh(geometry.TriangularMeshGeometry):
        """meshcat's triangle mesh with its vertex normals (so that it is shaded, not flat)."""

        def __init__(self, vertices, faces, colours, normals):
            super().__init__(vertices, faces, colours)
            self.normals = np.asarray(normals, dtype=np.float32)

        def lower(self, object_data):
            data = super().lower(object_data)
            data["data"]["attributes"]["normal"] = geometry.pack_numpy_array(self.normals.T)
            return data

    mesh = read_obj(path)
    vertices = mesh.vertices * scale
    colours = _vertex_colours(mesh, rgb)
    return [ShadedMesh(vertices, mesh.faces, colours, vertex_normals(vertices, mesh.faces))]


def _vertex_colours(mesh: ObjMesh, rgb) -> np.ndarray:
    """A colour per vertex (n, 3): its material's diffuse colour (``Kd``) times its texture's colour at
    the vertex (``map_Kd``), times ``rgb``."""
    materials: dict[str, tuple[np.ndarray, np.ndarray | None]] = {}
    for library in mesh.material_libraries:
        materials.update(_read_mtl(library))
    colours = np.ones((len(mesh.vertices), 3))
    for v in range(len(mesh.vertices)):
        diffuse, texture = materials.get(mesh.vertex_material.get(v, ""), (np.ones(3), None))
        colour = diffuse
        if texture is not None and v in mesh.vertex_texture:
            u, w = mesh.texture_coordinates[mesh.vertex_texture[v]]
            height, width = texture.shape[:2]
            x = min(max(int((u % 1.0) * width), 0), width - 1)
            y = min(max(int((1.0 - w % 1.0) * height), 0), height - 1)
            colour = diffuse * texture[y, x, :3]
        colours[v] = colour
    return np.clip(colours * np.asarray(rgb, dtype=float), 0.0, 1.0)


def _read_mtl(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray | None]]:
    """The diffuse colour and texture (as an (h, w, 3) array in 0..1) of each material of an MTL file."""
    if not path.is_file():
        return {}
    materials: dict[str, tuple[np.ndarray, np.ndarray | None]] = {}
    name = None
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "newmtl":
            name = " ".join(parts[1:])
            materials[name] = (np.ones(3), None)
        elif name is not None and parts[0] == "Kd":
            materials[name] = (np.asarray([float(v) for v in parts[1:4]]), materials[name][1])
        elif name is not None and parts[0] == "map_Kd":
            materials[name] = (materials[name][0], _texture(path.parent / parts[-1]))
    return materials


def _texture(path: Path) -> np.ndarray | None:
    if not path.is_file():
        return None
    from PIL import Image

    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"), dtype=float) / 255.0


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit normals (n, 3) at the vertices: the area-weighted mean of their faces' normals."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    face_normals = np.cross(b - a, c - a)
    normals = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(normals, faces[:, k], face_normals)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.where(length > 1e-12, normals / np.maximum(length, 1e-12), [0.0, 0.0, 1.0])


def _path_commands(recording: Recording, root, send, g) -> None:
    """The planned tool path as points: the tree planner's part and the DMP's, in their colours."""
    mc = _meshcat()[1]

    points = recording.tool_path
    if len(points) == 0:
        return
    handover = min(recording.handover, len(points) - 1)
    parts = {
        "planned": (points[: handover + 1], render.PLANNED_COLOUR),
        "dmp": (points[handover:], render.DMP_COLOUR),
    }
    for name, (part, rgba) in parts.items():
        if name == "planned" and handover == 0:
            continue
        dense = render.spaced(part, 0.004)
        colours = np.tile(np.asarray(rgba[:3], np.float32), (len(dense), 1))
        cloud = g.PointCloud(dense.T.astype(np.float32), colours.T, size=0.008)
        send(mc.SetObject(cloud, path=root.append(f"tool_path/{name}")))


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; font-family: sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#caption {{ position: absolute; left: 12px; top: 10px; padding: 6px 10px; background: rgba(255,255,255,0.85);
  border-radius: 4px; font-size: 14px; color: #222; pointer-events: none; }}
.key {{ display: inline-block; width: 10px; height: 10px; margin: 0 4px 0 10px; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="caption"><b>{heading}</b><span class="key" style="background:{planned}"></span>tree path
<span class="key" style="background:{dmp}"></span>DMP action<br><span id="phase"></span></div>
<script>
/*
{notices}
*/
{viewer}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var commands = {commands};
for (var k = 0; k < commands.length; k++) {{
  var text = atob(commands[k]);
  var bytes = new Uint8Array(text.length);
  for (var i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}}
var phases = {phases};
function showPhase() {{
  var t = viewer.animator ? viewer.animator.time : 0;
  var caption = phases[phases.length - 1].caption;
  for (var k = 0; k < phases.length; k++) {{
    if (t <= phases[k].end + 1e-9) {{ caption = phases[k].caption; break; }}
  }}
  document.getElementById("phase").textContent = caption + "   t = " + t.toFixed(1) + " s";
}}
// A moment to open at: FILE.html#t=5.2 shows the execution 5.2 s in, paused.
var moment = /t=([0-9.]+)/.exec(location.hash);
if (moment && viewer.animator) {{
  viewer.animator.pause();
  viewer.animator.seek(parseFloat(moment[1]));
  viewer.animator.display_progress(parseFloat(moment[1]));
}}
setInterval(showPhase, 100);
showPhase();
document.body.dataset.commands = String(commands.length);
</script>
</body>
</html>
"""
