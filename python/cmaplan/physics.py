"""pybullet as the simulation uses it: the module loaded quietly, and rigid bodies built from primitives.

pybullet's C module prints banners and warnings on the process's own stdout and stderr; :func:`quiet`
sends them to /dev/null for the duration of a block. :func:`rigid_body` builds a body of boxes and
cylinders (a table, an obstacle, a task's tool or target: :func:`object_shapes`), and
:func:`container_shapes` gives a vessel's base and walls as such primitives.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import threading
from collections.abc import Iterator

import numpy as np

from .geometry import quaternion_from_rotation
from .task import MAX_PRIMITIVES

__all__ = ["container_shapes", "object_shapes", "pose_arguments", "pybullet", "quiet", "rigid_body"]

_quiet_lock = threading.Lock()
_quiet_saved: list[int] = []  # the process's stdout and stderr while they point at /dev/null
_quiet_depth = 0  # the _quiet blocks open, in every thread


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence what the pybullet C module prints on the process's stdout and stderr (banners, warnings).

    The redirection is the whole process's: blocks open at once (nested, or in several threads) share
    it, and the last to close restores the descriptors the first one saved."""
    if not _silence():
        yield  # nothing to silence
        return
    try:
        yield
    finally:
        _restore()


def _silence() -> bool:
    global _quiet_depth
    with _quiet_lock:
        if _quiet_depth == 0:
            try:
                _quiet_saved[:] = [os.dup(1), os.dup(2)]
            except OSError:
                return False
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
                os.dup2(null.fileno(), 2)
        _quiet_depth += 1
        return True


def _restore() -> None:
    global _quiet_depth
    with _quiet_lock:
        _quiet_depth -= 1
        if _quiet_depth > 0:
            return
        with contextlib.suppress(Exception):  # flush C stdio's buffers into /dev/null, not the terminal
            ctypes.CDLL(None).fflush(None)
        for fd, target in zip(_quiet_saved, (1, 2)):
            os.dup2(fd, target)
            os.close(fd)
        _quiet_saved.clear()


def pybullet():
    with quiet():
        import pybullet

    return pybullet


def pose_arguments(matrix: np.ndarray) -> tuple[list[float], list[float]]:
    """Position and xyzw quaternion of a 4x4 pose, as pybullet takes them."""
    return list(map(float, matrix[:3, 3])), list(map(float, quaternion_from_rotation(matrix[:3, :3])))


def _orientation(shape: dict, p) -> list[float]:
    """A primitive's xyzw quaternion: from its ``rotation`` matrix, or its ``yaw`` about z."""
    if "rotation" in shape:
        return list(map(float, quaternion_from_rotation(np.asarray(shape["rotation"]))))
    return list(p.getQuaternionFromEuler((0, 0, shape.get("yaw", 0.0))))


def container_shapes(
    radius: float, height: float, wall: float, segments: int, base: float | None = None
) -> list[dict]:
    """A vessel (cup, bowl, plate) as primitives in its base frame: a base disc and a ring of wall boxes.

    The ring is the regular polygon inscribed in the outer radius (neighbouring boxes meet at their
    outer corners, so there is no gap), so the container never reaches beyond the cylinder the
    planner checked.
    """
    base = wall if base is None else base  # the base's thickness
    shapes = [dict(type="cylinder", radius=radius, length=base, xyz=(0.0, 0.0, base / 2))]
    mid = radius * np.cos(np.pi / segments) - wall / 2
    half_length = radius * np.sin(np.pi / segments)
    for k in range(segments):
        a = 2 * np.pi * k / segments
        shapes.append(
            dict(
                type="box",
                half_extents=(wall / 2, half_length, height / 2),
                xyz=(mid * np.cos(a), mid * np.sin(a), height / 2),
                yaw=a,
            )
        )
    return shapes


def object_shapes(obj, wall_segments: int) -> list[dict]:
    """A task object's (tool's or target's) primitives in its body frame: a vessel as its base and
    ``wall_segments`` wall boxes (see :func:`container_shapes`), or the object's shapes."""
    if obj.vessel is not None:
        v = obj.vessel
        return container_shapes(v.radius, v.height, v.wall, wall_segments, v.floor)
    return [shape.primitive() for shape in obj.shapes]


def rigid_body(p, c: int, shapes: list[dict], pose: np.ndarray, mass: float, rgba) -> int:
    """A rigid body of at most MAX_PRIMITIVES primitives (positions and yaw in the body frame) in
    pybullet's client ``c``, at ``pose``."""

    def arrays(items: list[dict]) -> dict:
        return (
            dict(
                shapeTypes=[p.GEOM_BOX if shape["type"] == "box" else p.GEOM_CYLINDER for shape in items],
                halfExtents=[list(map(float, shape.get("half_extents", (0, 0, 0)))) for shape in items],
                radii=[float(shape.get("radius", 0.0)) for shape in items],
                lengths=[float(shape.get("length", 0.0)) for shape in items],
            ),
            [list(map(float, shape["xyz"])) for shape in items],
            [_orientation(shape, p) for shape in items],
        )

    if len(shapes) > MAX_PRIMITIVES:
        raise ValueError(f"a body is made of at most {MAX_PRIMITIVES} primitives, got {len(shapes)}")
    kinds, positions, orientations = arrays(shapes)
    collision = p.createCollisionShapeArray(
        **kinds,
        collisionFramePositions=positions,
        collisionFrameOrientations=orientations,
        physicsClientId=c,
    )
    visual = p.createVisualShapeArray(
        **kinds,
        rgbaColors=[list(rgba)] * len(shapes),
        meshScales=[[1.0, 1.0, 1.0]] * len(shapes),
        visualFramePositions=positions,
        visualFrameOrientations=orientations,
        physicsClientId=c,
    )
    position, quaternion = pose_arguments(pose)
    return p.createMultiBody(
        baseMass=mass,
        baseCollisionShapeIndex=collision,
        baseVisualShapeIndex=visual,
        basePosition=position,
        baseOrientation=quaternion,
        physicsClientId=c,
    )
