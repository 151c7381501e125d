"""Pictures of a pybullet world, rendered offscreen (no display needed), written as PNG files."""

from __future__ import annotations

import os
import struct
import tempfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np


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
        if not (isinstance(self.width, int) and isinstance(self.height, int) and 16 <= self.width <= 4096
                and 16 <= self.height <= 4096):
            raise ValueError(f"Camera: expected an image size within 16..4096 pixels, got {self.width}x{self.height}")
        if not (np.isfinite(self.distance) and self.distance > 0):
            raise ValueError(f"Camera.distance: expected > 0 m, got {self.distance!r}")
        if not 1.0 <= self.fov <= 170.0:
            raise ValueError(f"Camera.fov: expected 1..170 degrees, got {self.fov!r}")


def scene_camera(scene, width: int = 800, height: int = 600) -> Camera:
    """A camera that frames the cup, the bowl and the clutter, seen from the front left of the robot."""
    points = [scene.cup.pose.xyz, scene.bowl.pose.xyz, *(o.pose.xyz for o in scene.obstacles)]
    centre = np.mean(np.asarray(points, dtype=float), axis=0)
    spread = float(np.max(np.linalg.norm(np.asarray(points)[:, :2] - centre[:2], axis=1), initial=0.3))
    return Camera(
        target=(float(centre[0]), float(centre[1]), 0.12),
        distance=max(1.1, 1.2 + 1.6 * spread),
        width=width,
        height=height,
    )


def render(p, client: int, camera: Camera) -> np.ndarray:
    """An RGB image (height, width, 3) of the world, by pybullet's software renderer."""
    camera.check()
    view = p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(camera.target), distance=camera.distance, yaw=camera.yaw, pitch=camera.pitch,
        roll=0.0, upAxisIndex=2, physicsClientId=client,
    )
    projection = p.computeProjectionMatrixFOV(
        fov=camera.fov, aspect=camera.width / camera.height, nearVal=0.05, farVal=10.0, physicsClientId=client
    )
    _, _, rgba, _, _ = p.getCameraImage(
        camera.width, camera.height, view, projection, renderer=p.ER_TINY_RENDERER,
        lightDirection=[0.6, -0.4, 1.0], shadow=1, physicsClientId=client,
    )
    image = np.reshape(np.asarray(rgba, dtype=np.uint8), (camera.height, camera.width, 4))
    return np.ascontiguousarray(image[:, :, :3])


def add_markers(p, client: int, points: np.ndarray, rgba=(0.1, 0.45, 0.95, 1.0), radius: float = 0.006) -> list[int]:
    """Small spheres at ``points`` (n, 3), drawn only: no mass, no collision."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(points) == 0:
        return []
    visual = p.createVisualShape(p.GEOM_SPHERE, radius=radius, rgbaColor=list(rgba), physicsClientId=client)
    return [
        p.createMultiBody(baseMass=0.0, baseVisualShapeIndex=visual, basePosition=list(map(float, point)),
                          physicsClientId=client)
        for point in points
    ]


def png_bytes(image: np.ndarray) -> bytes:
    """An 8-bit RGB or grey image as PNG data."""
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] not in (3, 4)):
        raise ValueError(f"expected a uint8 image of shape (h, w), (h, w, 3) or (h, w, 4), got {image.dtype} {image.shape}")
    height, width = image.shape[:2]
    colour = {2: 0, 3: 2}[image.ndim] if image.ndim == 2 or image.shape[2] == 3 else 6
    rows = image.reshape(height, -1)
    raw = b"".join(b"\x00" + rows[y].tobytes() for y in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")


def write_png(path: str | Path, image: np.ndarray) -> Path:
    """Write an image as a PNG file atomically (a temporary file in the same folder, then a rename)."""
    path = Path(path)
    data = png_bytes(image)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path
