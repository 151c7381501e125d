"""A task's content (beads, beans) in a vessel: where it starts, and which of it a tool or target holds.

:func:`bead_slots` lays the content out in rings inside a vessel's walls, layer on layer;
:func:`inside_object` and :func:`inside_container` say which points a task object holds, from the
same wall geometry that :func:`cmaplan.physics.container_shapes` builds; :class:`BeadCount` is the
count a run reports.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["BeadCount", "bead_slots", "inside_container", "inside_object", "interior_radius"]


@dataclass
class BeadCount:
    """Where the beads ended up: in the target's interior, held by the tool, or elsewhere."""

    total: int
    target: int
    tool: int
    elsewhere: int

    def to_dict(self) -> dict:
        return asdict(self)


def bead_slots(
    vessel, patch: float, centre, content, count: int, segments: int, seed: int, name: str
) -> list[tuple[float, float, float]]:
    """Where ``count`` beads of the task's ``content`` start, in a vessel's frame (the vessel named
    ``name`` in messages, its walls ``segments`` boxes): rings inside ``patch`` [m] about ``centre``
    and inside its walls, layer on layer, jittered by ``seed``."""
    r = content.radius
    rng = np.random.default_rng(seed)
    inner = min(interior_radius(vessel.radius, vessel.wall, segments) - float(np.hypot(*centre)), patch)
    inner -= r * 1.05
    if inner < 0:
        raise ValueError(
            f"beads of radius {r} m do not fit in the {name} (radius {vessel.radius} m, "
            f"walls {vessel.wall} m)"
        )
    # Rings of beads from the edge inward, each bead at least `spacing` from its neighbours (the
    # chord between neighbours, not the arc), a bead in the middle when there is room for it.
    spacing = 2.05 * r
    ring = []
    radius = inner
    while radius >= spacing / 2:
        n = int(np.pi / np.arcsin(min(1.0, spacing / (2 * radius))))
        ring += [(radius * np.cos(2 * np.pi * k / n), radius * np.sin(2 * np.pi * k / n)) for k in range(n)]
        radius -= spacing
    innermost = radius + spacing
    if not ring or innermost >= spacing:
        ring.append((0.0, 0.0))
    per_layer = len(ring)
    layers = -(-count // per_layer)
    top = vessel.floor + r + spacing * layers
    if content.start == "in_tool" and top > vessel.height:
        raise ValueError(
            f"{count} beads of radius {r} m do not fit in the {name}: {per_layer} a layer, they stack "
            f"{top:.3g} m high, above the rim at {vessel.height} m"
        )
    slots = []
    for k in range(count):
        layer, slot = divmod(k, per_layer)
        x, y = ring[slot]
        # Small enough that no two beads start inside each other (each moves less than half the gap).
        jitter = rng.uniform(-1.0, 1.0, 2) * 0.9 * (spacing - 2 * r) / (2 * np.sqrt(2))
        slots.append(
            (
                centre[0] + x + jitter[0],
                centre[1] + y + jitter[1],
                vessel.floor + r * 1.02 + spacing * layer,
            )
        )
    return slots


def inside_object(points: np.ndarray, pose: np.ndarray, obj, segments: int) -> np.ndarray:
    """Which points a task object holds: a vessel's interior, or a tool's ``holds`` box."""
    if obj.vessel is not None:
        v = obj.vessel
        return inside_container(points, pose, v.radius, v.height, v.wall, segments, v.floor)
    holds = getattr(obj, "holds", None)
    if holds is None:
        return np.zeros(len(points), dtype=bool)
    box = pose @ holds.pose.matrix()
    local = (np.asarray(points, dtype=float).reshape(-1, 3) - box[:3, 3]) @ box[:3, :3]
    return np.all(np.abs(local) <= np.asarray(holds.size) / 2, axis=1)


def interior_radius(radius: float, wall: float, segments: int | None = None) -> float:
    """The radius of the circle inside a container's walls: those of a cylinder, or of the ring of
    ``segments`` wall boxes that container_shapes inscribes in it."""
    return (radius if segments is None else radius * np.cos(np.pi / segments)) - wall


def inside_container(
    points: np.ndarray,
    pose: np.ndarray,
    radius: float,
    height: float,
    wall: float,
    segments: int | None = None,
    base: float | None = None,
) -> np.ndarray:
    """Which points lie in a container's interior: inside its walls (see interior_radius), above its
    base (``base`` thick, the wall's thickness by default), below its rim."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    local = (points - pose[:3, 3]) @ pose[:3, :3]
    radial = np.hypot(local[:, 0], local[:, 1])
    inner = interior_radius(radius, wall, segments)
    floor = wall if base is None else base
    return (radial <= inner) & (local[:, 2] >= floor - 1e-3) & (local[:, 2] <= height)
