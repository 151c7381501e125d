"""Pictures of a pybullet world, rendered offscreen (no display needed), written as PNG files."""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .files import write_atomically


@dataclass
class Camera:
    """A perspective camera looking at ``target`` from ``distance`` at ``yaw`` and ``pitch`` [deg]."""

    target: tuple[float, float, float] = (0.45, 0.0, 0.1)
    distance: float = 1.6
    yaw: float = 60.0  # about the vertical axis [deg]
    pitch: float = -32.0  # down is negative [deg]
    width: int = 800
    height: int = 600
    fov: float = 50.0  # vertical field of view [deg]

    def check(self) -> None:
        if not (
            isinstance(self.width, int)
            and isinstance(self.height, int)
            and 16 <= self.width <= 4096
            and 16 <= self.height <= 4096
        ):
            raise ValueError(
                f"Camera: expected an image size within 16..4096 pixels, got {self.width}x{self.height}"
            )
        if not (np.isfinite(self.distance) and self.distance > 0):
            raise ValueError(f"Camera.distance: expected > 0 m, got {self.distance!r}")
        if not 1.0 <= self.fov <= 170.0:
            raise ValueError(f"Camera.fov: expected 1..170 degrees, got {self.fov!r}")


#: How far the camera turns from straight in front of the robot toward the target's side [deg].
SIDE_ANGLE = 5.0
#: How far the camera looks down [deg]: enough to see the tool and the target over the clutter.
SCENE_PITCH = -45.0
#: The height the camera looks at [m]: about the middle of the arm's reach over the table.
TARGET_HEIGHT = 0.3


def scene_camera(scene, width: int = 800, height: int = 600) -> Camera:
    """A camera that frames the robot, the tool, the target and the clutter, the target unobstructed.

    It stands in front of the robot, facing it across the table, turned by :data:`SIDE_ANGLE` toward
    the side the robot acts on (the target's side of the tool), and looks down by :data:`SCENE_PITCH`
    at the middle of the robot's base, the tool, the target and the obstacles, :data:`TARGET_HEIGHT` above
    the table, from far enough that the arm raised over them stays in the picture.
    """
    base = np.asarray(scene.robot.base_pose.xyz, dtype=float)
    tool = np.asarray(scene.tool.pose.xyz, dtype=float)
    target = np.asarray(scene.target.pose.xyz, dtype=float)
    points = np.asarray([base, tool, target, *(o.pose.xyz for o in scene.obstacles)], dtype=float)
    low, high = points[:, :2].min(axis=0), points[:, :2].max(axis=0)
    centre = (low + high) / 2
    half_diagonal = float(np.linalg.norm(high - low)) / 2
    forward = (tool[:2] + target[:2]) / 2 - base[:2]  # the robot looks at the tool and the target
    if np.linalg.norm(forward) < 1e-9:
        forward = np.array([1.0, 0.0])
    side = (
        np.sign(forward[0] * (target - tool)[1] - forward[1] * (target - tool)[0]) or 1.0
    )  # target left: +1
    # pybullet's yaw 0 puts the camera on the -y side looking along +y: the camera's azimuth is yaw - 90.
    azimuth = np.degrees(np.arctan2(forward[1], forward[0])) + side * SIDE_ANGLE
    return Camera(
        target=(float(centre[0]), float(centre[1]), TARGET_HEIGHT),
        distance=max(1.2, 1.0 + 1.4 * half_diagonal),
        yaw=float(azimuth + 90.0),
        pitch=SCENE_PITCH,
        width=width,
        height=height,
    )


def action_camera(scene, width: int = 800, height: int = 600) -> Camera:
    """A close camera on the target, looking along the way the tool comes from, so that the action
    (the cup over the bowl and the beads falling into it, the scoop in the plate) is seen from the side."""
    tool = np.asarray(scene.tool.pose.xyz, dtype=float)
    target = np.asarray(scene.target.pose.xyz, dtype=float)
    approach = target[:2] - tool[:2]
    azimuth = np.degrees(np.arctan2(approach[1], approach[0])) if np.linalg.norm(approach) > 1e-9 else 0.0
    return Camera(
        target=(float(target[0]), float(target[1]), float(target[2]) + 0.18),
        distance=0.95,
        yaw=float(azimuth),
        pitch=-22.0,
        width=width,
        height=height,
    )


def animation_camera(scene, width: int = 480, height: int = 360) -> Camera:
    """A camera for an execution in motion: :func:`scene_camera`'s view of the whole scene (the arm's
    way from the tool to the target and over it), a little closer and higher on the target."""
    camera = scene_camera(scene, width, height)
    target = np.asarray(scene.target.pose.xyz, dtype=float)
    centre = np.asarray(camera.target, dtype=float)
    centre[:2] = 0.5 * centre[:2] + 0.5 * target[:2]
    camera.target = (float(centre[0]), float(centre[1]), float(centre[2]) + 0.05)
    camera.distance *= 0.8
    return camera


def render(p, client: int, camera: Camera) -> np.ndarray:
    """An RGB image (height, width, 3) of the world, by pybullet's software renderer."""
    camera.check()
    view = p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(camera.target),
        distance=camera.distance,
        yaw=camera.yaw,
        pitch=camera.pitch,
        roll=0.0,
        upAxisIndex=2,
        physicsClientId=client,
    )
    projection = p.computeProjectionMatrixFOV(
        fov=camera.fov, aspect=camera.width / camera.height, nearVal=0.05, farVal=10.0, physicsClientId=client
    )
    _, _, rgba, _, _ = p.getCameraImage(
        camera.width,
        camera.height,
        view,
        projection,
        renderer=p.ER_TINY_RENDERER,
        lightDirection=[0.6, -0.4, 1.0],
        shadow=1,
        physicsClientId=client,
    )
    image = np.reshape(np.asarray(rgba, dtype=np.uint8), (camera.height, camera.width, 4))
    return np.ascontiguousarray(image[:, :, :3])


def add_markers(
    p, client: int, points: np.ndarray, rgba=(0.1, 0.45, 0.95, 1.0), radius: float = 0.006
) -> list[int]:
    """Small spheres at ``points`` (n, 3), drawn only: no mass, no collision."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(points) == 0:
        return []
    visual = p.createVisualShape(p.GEOM_SPHERE, radius=radius, rgbaColor=list(rgba), physicsClientId=client)
    return [
        p.createMultiBody(
            baseMass=0.0,
            baseVisualShapeIndex=visual,
            basePosition=list(map(float, point)),
            physicsClientId=client,
        )
        for point in points
    ]


def spaced(points: np.ndarray, spacing: float) -> np.ndarray:
    """The points of a path (n, 3) at least ``spacing`` apart along it: the first, every point that far
    from the last one kept, and the last."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if not (np.isfinite(spacing) and spacing > 0):
        raise ValueError(f"expected a spacing > 0 m, got {spacing!r}")
    if len(points) == 0:
        return points
    kept = [0]
    for k in range(1, len(points)):
        if np.linalg.norm(points[k] - points[kept[-1]]) >= spacing:
            kept.append(k)
    if kept[-1] != len(points) - 1:
        kept.append(len(points) - 1)
    return points[kept]


def add_path(
    p,
    client: int,
    points: np.ndarray,
    rgba=(0.1, 0.45, 0.95, 1.0),
    spacing: float = 0.012,
    radius: float = 0.006,
) -> list[int]:
    """A path drawn as markers (see :func:`add_markers`) about ``spacing`` apart along it."""
    return add_markers(p, client, spaced(points, spacing), rgba=rgba, radius=radius)


#: Path markers: the motion-planned part of a trajectory (before the handover) and the DMP's part.
PLANNED_COLOUR = (0.12, 0.47, 0.71, 1.0)  # blue
DMP_COLOUR = (1.0, 0.50, 0.05, 1.0)  # orange


def add_plan_path(p, client: int, points: np.ndarray, handover: int) -> list[int]:
    """A planned tool path (n, 3) drawn as markers (see :func:`add_path`): before sample ``handover``
    in :data:`PLANNED_COLOUR`, from it on in :data:`DMP_COLOUR`. Returns the marker bodies."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    handover = min(max(handover, 0), len(points))
    # The DMP's part starts at the handover sample, so the two parts meet.
    markers = add_path(p, client, points[: handover + 1], PLANNED_COLOUR) if handover > 0 else []
    return markers + add_path(p, client, points[handover:], DMP_COLOUR)


def start_simulation(setup, settings=None, gui: bool = False, start: np.ndarray | None = None):
    """A planning setup's scene in a simulation world of its own, before any motion: the robot at the
    problem's start configuration (or ``start``, with a resolved scene as ``setup``) holding the tool, the
    beads settled (as an execution begins).

    The world is for pictures (the robot drawn with its visual meshes): drawing in it (markers) changes
    no execution. Close it when done.
    """
    from .simulation import ActionSimulation

    simulation = ActionSimulation(setup, settings, gui=gui, meshes=True)
    try:
        simulation.prepare(np.asarray(setup.problem.start if start is None else start, dtype=float))
    except BaseException:
        simulation.close()
        raise
    return simulation


def render_scene(scene_file_or_scene, out_png: str | Path, camera: Camera | None = None) -> Path:
    """Picture a scene before the motion (``cmaplan render SCENE --out PNG``).

    ``scene_file_or_scene`` is a scene file or a loaded :class:`~cmaplan.scene.Scene`. The robot stands at
    its start configuration (the scene's joint angles, or the IK grasp of the tool) holding the tool with
    the beads in it; ``camera`` defaults to :func:`scene_camera`. Returns the PNG's path.
    """
    import dataclasses

    from .planning import start_state
    from .problem import resolve_problem
    from .scene import Scene, load_scene
    from .world import collision_world

    scene = scene_file_or_scene if isinstance(scene_file_or_scene, Scene) else load_scene(scene_file_or_scene)
    camera = camera or scene_camera(scene)
    camera.check()
    # Only the start (the grasp's IK and collision checks): a picture needs no DMP or planning problem.
    problem = resolve_problem(scene)
    planned, start, _ = start_state(problem, collision_world(problem))
    with start_simulation(dataclasses.replace(problem, scene=planned), start=start) as simulation:
        image = render(simulation.p, simulation.client, camera)
    return write_png(out_png, image)


def caption_image(image: np.ndarray, text: str) -> np.ndarray:
    """``image`` (h, w, 3) with ``text`` on a white band across its top, its size from the image's height."""
    from PIL import Image, ImageDraw, ImageFont

    picture = Image.fromarray(np.asarray(image, dtype=np.uint8)).convert("RGBA")
    overlay = Image.new("RGBA", picture.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(overlay)
    size = caption_size(picture.size[1])
    draw.rectangle((0, 0, picture.size[0], round(size * 1.7)), fill=(255, 255, 255, 200))
    font = ImageFont.load_default(size=size)
    draw.text((round(size * 0.6), round(size * 0.3)), text, fill=(20, 20, 20, 255), font=font)
    return np.asarray(Image.alpha_composite(picture, overlay).convert("RGB"))


def caption_size(height: int) -> int:
    """The caption's font size [pixels] in a picture ``height`` pixels high."""
    return max(10, round(height / 26))


def png_bytes(image: np.ndarray) -> bytes:
    """An 8-bit RGB or grey image as PNG data."""
    image = np.asarray(image)
    channels_ok = image.ndim == 2 or (image.ndim == 3 and image.shape[2] in (3, 4))
    if image.dtype != np.uint8 or not channels_ok:
        raise ValueError(
            f"expected a uint8 image of shape (h, w), (h, w, 3) or (h, w, 4), got {image.dtype} {image.shape}"
        )
    height, width = image.shape[:2]
    colour = {2: 0, 3: 2}[image.ndim] if image.ndim == 2 or image.shape[2] == 3 else 6
    rows = image.reshape(height, -1)
    raw = b"".join(b"\x00" + rows[y].tobytes() for y in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    header = struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0)
    chunks = chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    return b"\x89PNG\r\n\x1a\n" + chunks


def write_png(path: str | Path, image: np.ndarray) -> Path:
    """Write an image as a PNG file atomically (a temporary file in the same folder, then a rename)."""
    return write_atomically(path, png_bytes(image))
