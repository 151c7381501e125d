#!/usr/bin/env python3
"""Generate the shipped robot descriptions in urdf/ from pybullet_data's models.

Each source URDF is read with xml.etree and written back with only its <visual> and <collision>
mesh elements replaced. Everything else (link and joint names, the tree, origins, axes, limits,
inertials, contact, dynamics and mimic data) is kept verbatim, so the kinematics and the limits
are exactly pybullet_data's.

A link's collision mesh (its scale and the collision <origin> applied, so in the link frame) is
covered by at most MAX_PIECES convex pieces. A piece is a box, a plain cylinder, a capsule or a
"bullet" (a cylinder rounded at one end); URDF has no capsule, so a rounded end is written as a
sphere of the cylinder's radius centred on that end face.

Conservative: every point of the mesh, not only its vertices, lies at least MARGIN inside one of
the pieces. The mesh is cut into parts by planes; triangles that cross a cut are clipped, and
each piece contains all the points of its part, cut points included, with MARGIN. As the pieces
are convex, each then holds its whole share of the mesh.

Tight: the measure of looseness is protrusion, how far the cover's surface reaches beyond the mesh
(a box corner around a round link, a sphere past a flat end). For each part the shape that sticks
out least is kept (each shape sized to its least volume along the link-frame and principal axes),
and the part that sticks out most is cut in two while that makes it stick out markedly less.

The visual elements get the same primitives, with the source's material colours, so the files
load without any mesh file. The output is deterministic: the one pseudo-random order used (in
min_enclosing_circle) comes from a fixed seed, and nothing depends on timing.

Usage: python scripts/make_robot_urdfs.py [--out-dir DIR] [--quiet] [--urdf MY_ARM.urdf]
Needs numpy, scipy, pybullet (for pybullet_data) and cmaplan (its OBJ reader, cmaplan.meshes); prints
a per-link summary of the fit.
"""

import argparse
import math
import shutil
import struct
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet_data
from cmaplan.meshes import read_obj
from scipy.spatial import ConvexHull, QhullError, cKDTree

REPO_ROOT = Path(__file__).resolve().parents[1]

MARGIN = 0.005  # [m] the mesh stays at least this far inside the primitives
DECIMALS = 5  # written numbers: 10 um resolution, far below MARGIN; sizes are rounded up
MAX_PIECES = 3  # convex pieces per link, so at most 9 primitives: keeps collision checks cheap
MIN_SPLIT_GAIN = 0.15  # a cut must make its piece stick out 15 % less, or the extra shapes are not worth it
PROTRUSION_TOLERANCE = 0.001  # [m] protrusions closer than this count as equal, and volume decides
SAMPLE_SPACING = 0.002  # [m] spacing of the mesh surface samples protrusion is measured against
SPLIT_QUANTILES = np.linspace(0.1, 0.9, 9)  # where cut planes are tried, as quantiles of the vertices
MIN_CYLINDER_LENGTH = 1e-4  # [m] a capsule shorter than this is written as a single sphere
CHECK_SLACK = 5e-4  # [m] see check_cover

ROBOTS = [
    {
        "source": "franka_panda/panda.urdf",
        "output": "panda.urdf",
        "licence_name": "Apache-2.0",
        "licence_file": "LICENSE.franka_panda.txt",
        # The Panda folder ships its licence as a text file of its own.
        "licence_source": "franka_panda/LICENSE.txt",
    },
    {
        "source": "kuka_iiwa/model.urdf",
        "output": "kuka_iiwa.urdf",
        "licence_name": "BSD-2-Clause",
        "licence_file": "LICENSE.kuka_iiwa.txt",
        # The iiwa folder has no licence file: its URDF carries the licence in its header comment.
        "licence_source": None,
        # pybullet_data's iiwa ends at its flange: a parallel gripper from primitives goes on it.
        # Mounted at 45 degrees about its closing axis: a side grasp low on the table keeps the wrist
        # (16 cm across) above the grasp instead of on the table.
        # More pieces where a loose cover takes free space the arm needs: link 5's top (joint 6's
        # housing) and the flange swing past each other whenever the wrist bends. Their covers met
        # in 73 % of random configurations with link 5 in three pieces, in 17 % with six; their
        # meshes meet in 8 %.
        "max_pieces": {"lbr_iiwa_link_5": 6},
        "gripper": {"parent": "lbr_iiwa_link_7", "flange": 0.05, "prefix": "iiwa", "mount_pitch": -0.7853981633974483},
    },
]


# ----------------------------------------------------------------------------------------------
# Rotations and URDF origins


def rpy_to_matrix(rpy):
    """URDF roll-pitch-yaw (fixed axes: X, then Y, then Z) to a rotation matrix."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(rot):
    """Inverse of rpy_to_matrix (pitch in [-pi/2, pi/2]; roll 0 at gimbal lock)."""
    pitch = math.asin(max(-1.0, min(1.0, -rot[2, 0])))
    if abs(rot[2, 0]) < 1.0 - 1e-12:
        roll = math.atan2(rot[2, 1], rot[2, 2])
        yaw = math.atan2(rot[1, 0], rot[0, 0])
    else:
        roll = 0.0
        yaw = math.atan2(-rot[0, 1], rot[1, 1])
    return np.array([roll, pitch, yaw])


def parse_origin(elem):
    """(rotation, translation) of an element's <origin> child; identity when there is none."""
    origin = elem.find("origin")
    if origin is None:
        return np.eye(3), np.zeros(3)
    xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()])
    rpy = np.array([float(v) for v in origin.get("rpy", "0 0 0").split()])
    return rpy_to_matrix(rpy), xyz


def rotation_from_z(axis):
    """The shortest-arc rotation taking +z onto the unit vector `axis` (URDF cylinders lie along z).

    Shortest arc keeps the written rpy simple: an axis along z gives the identity.
    """
    z = np.array([0.0, 0.0, 1.0])
    cross = np.cross(z, axis)
    s, c = np.linalg.norm(cross), float(np.dot(z, axis))
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = cross / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def canonical_axis(axis):
    """A direction's sign is arbitrary (e.g. from an eigensolver): fix it so its largest component is positive."""
    axis = axis / np.linalg.norm(axis)
    return axis if axis[np.argmax(np.abs(axis))] > 0 else -axis


# The 24 rotations that map the coordinate axes onto one another (signed permutation matrices).
AXIS_SHUFFLES = [
    shuffle
    for perm in ([0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0])
    for signs in np.ndindex(2, 2, 2)
    for shuffle in [np.eye(3)[:, perm] * (1 - 2 * np.array(signs))]
    if np.linalg.det(shuffle) > 0
]


def canonical_box_rotation(rot):
    """Permute and flip a box's axes (the box stays the same) to be as close to identity as possible.

    This keeps the written rpy small and readable, whatever order the principal axes came in.
    """
    traces = [np.trace(rot @ shuffle) for shuffle in AXIS_SHUFFLES]
    return rot @ AXIS_SHUFFLES[int(np.argmax(np.round(traces, 12)))]


# ----------------------------------------------------------------------------------------------
# Meshes


def load_stl(path):
    """Triangles (T, 3, 3) of a binary or ASCII STL file."""
    data = Path(path).read_bytes()
    if len(data) >= 84:
        count = struct.unpack("<I", data[80:84])[0]
        if len(data) == 84 + 50 * count:  # binary: header, count, then 50-byte records
            record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
            return np.frombuffer(data, dtype=record, count=count, offset=84)["v"].astype(float)
    words = data.decode("ascii").split()
    coords = [float(words[i + k]) for i, w in enumerate(words) if w == "vertex" for k in (1, 2, 3)]
    return np.asarray(coords).reshape(-1, 3, 3)


def load_mesh(path):
    """Triangles of an OBJ or STL mesh file."""
    suffix = Path(path).suffix.lower()
    if suffix == ".obj":
        return read_obj(path).triangles()
    if suffix == ".stl":
        return load_stl(path)
    raise ValueError(f"unsupported mesh format: {path}")


def resolve_mesh_path(urdf_path, filename):
    """The file of a <mesh filename>; pybullet reads "package://" as relative to the URDF's folder."""
    if filename.startswith("package://"):
        filename = filename[len("package://") :]
    return Path(urdf_path).parent / filename


def link_collision_triangles(urdf_path, link):
    """All collision-mesh triangles of a link in the link frame (mesh scale, then <origin>); None if it has none."""
    soups = []
    for collision in link.findall("collision"):
        mesh = collision.find("geometry/mesh")
        if mesh is None:
            raise ValueError(
                f"link {link.get('name')}: the source is expected to have mesh collision geometry only"
            )
        tris = load_mesh(resolve_mesh_path(urdf_path, mesh.get("filename")))
        scale = np.array([float(v) for v in mesh.get("scale", "1 1 1").split()])
        rot, xyz = parse_origin(collision)
        soups.append((tris * scale) @ rot.T + xyz)
    return np.concatenate(soups) if soups else None


def soup_points(tris):
    """Distinct vertices of a triangle soup; a convex piece holding them holds the triangles."""
    return np.unique(tris.reshape(-1, 3), axis=0)


# ----------------------------------------------------------------------------------------------
# Cutting a triangle soup with a plane


def clip_polygon(poly, dist):
    """Sutherland-Hodgman: the part of a convex polygon where the signed distance `dist` is <= 0."""
    out = []
    n = len(poly)
    for i in range(n):
        j = (i + 1) % n
        if dist[i] <= 0:
            out.append(poly[i])
        if (dist[i] < 0 < dist[j]) or (dist[j] < 0 < dist[i]):
            t = dist[i] / (dist[i] - dist[j])
            out.append(poly[i] + t * (poly[j] - poly[i]))
    return out


def fan(poly):
    """Triangles (K, 3, 3) of a convex polygon given as a vertex list."""
    return np.array([[poly[0], poly[k], poly[k + 1]] for k in range(1, len(poly) - 1)]).reshape(-1, 3, 3)


def split_soup(tris, normal, offset):
    """Cut a triangle soup by the plane normal.x = offset into the parts below and above it.

    Triangles crossing the plane are clipped and the cut points go to both sides, so the two
    parts together are exactly the original surface.
    """
    dist = tris @ normal - offset
    below, above = (dist <= 0).all(axis=1), (dist >= 0).all(axis=1)
    lower, upper = [tris[below]], [tris[above]]
    for i in np.flatnonzero(~below & ~above):
        lower.append(fan(clip_polygon(tris[i], dist[i])))
        upper.append(fan(clip_polygon(tris[i], -dist[i])))
    return np.concatenate(lower), np.concatenate(upper)


# ----------------------------------------------------------------------------------------------
# Fitting one convex piece


def min_enclosing_circle(pts):
    """Smallest circle (centre, radius) containing 2-D points: Welzl's incremental algorithm.

    Runs on the 2-D convex hull in a fixed pseudo-random order (expected linear time, and
    deterministic), with plain floats since the loops are scalar. The radius is recomputed over all
    the points at the end, so round-off cannot leave one outside.
    """
    try:
        hull = pts[ConvexHull(pts).vertices]
    except QhullError:  # collinear or too few points: use them all
        hull = pts
    hull = [tuple(map(float, p)) for p in hull[np.random.default_rng(0).permutation(len(hull))]]

    def inside(circle, p):
        cx, cy, r = circle
        return math.hypot(p[0] - cx, p[1] - cy) <= r * (1 + 1e-12) + 1e-15

    def diametral(a, b):
        return ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, math.hypot(a[0] - b[0], a[1] - b[1]) / 2)

    def circumcircle(a, b, c):
        d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
        if abs(d) < 1e-18:  # collinear: the widest pair spans the circle
            return max((diametral(a, b), diametral(a, c), diametral(b, c)), key=lambda circle: circle[2])
        sa, sb, sc = a[0] ** 2 + a[1] ** 2, b[0] ** 2 + b[1] ** 2, c[0] ** 2 + c[1] ** 2
        ux = (sa * (b[1] - c[1]) + sb * (c[1] - a[1]) + sc * (a[1] - b[1])) / d
        uy = (sa * (c[0] - b[0]) + sb * (a[0] - c[0]) + sc * (b[0] - a[0])) / d
        return (ux, uy, math.hypot(a[0] - ux, a[1] - uy))

    circle = (hull[0][0], hull[0][1], 0.0)
    for i in range(1, len(hull)):
        if inside(circle, hull[i]):
            continue
        circle = (hull[i][0], hull[i][1], 0.0)
        for j in range(i):
            if inside(circle, hull[j]):
                continue
            circle = diametral(hull[i], hull[j])
            for k in range(j):
                if not inside(circle, hull[k]):
                    circle = circumcircle(hull[i], hull[j], hull[k])
    centre = np.array(circle[:2])
    return centre, float(np.max(np.linalg.norm(pts - centre, axis=1)))


@dataclass
class Piece:
    """One convex piece of a cover, in the link frame; its sizes already include MARGIN.

    kind "box": a box of full extents `size` and axes the columns of `rotation`, centred on `centre`.
    kind "round": a cylinder of `radius` along the z axis of `rotation`, through `centre`, from
    `start` to `end` (positions along that axis, relative to `centre`), with a sphere of the same
    radius centred on each end named in `caps`. Both caps make a capsule, none a plain cylinder,
    one a bullet; a bullet is at least one radius long, so its sphere never pokes out of the flat
    end and the shape stays convex.
    """

    kind: str
    volume: float
    centre: np.ndarray
    rotation: np.ndarray
    size: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    start: float = 0.0
    end: float = 0.0
    caps: tuple = ()

    @property
    def label(self):
        """The shape's name, for element names and the summary."""
        if self.kind == "box":
            return "box"
        if len(self.caps) == 2 and self.end - self.start < MIN_CYLINDER_LENGTH:
            return "sphere"
        return {0: "cylinder", 1: "bullet", 2: "capsule"}[len(self.caps)]

    def depth(self, pts):
        """Exact distance of each point inside the piece to its surface (negative outside)."""
        local = (pts - self.centre) @ self.rotation
        if self.kind == "box":
            return np.min(self.size / 2 - np.abs(local), axis=1)
        along, radial = local[:, 2], np.linalg.norm(local[:, :2], axis=1)
        # Alongside the body the surface is the side or a flat end face; a rounded end adds no
        # nearer surface there (its hemisphere is never closer than the side).
        depth = self.radius - radial
        if "start" not in self.caps:
            depth = np.minimum(depth, along - self.start)
        if "end" not in self.caps:
            depth = np.minimum(depth, self.end - along)
        # Past a rounded end, the end sphere is the surface.
        if "start" in self.caps:
            depth = np.where(along < self.start, self.radius - np.hypot(radial, along - self.start), depth)
        if "end" in self.caps:
            depth = np.where(along > self.end, self.radius - np.hypot(radial, along - self.end), depth)
        return depth


def perpendicular_basis(axis):
    """Two unit vectors completing `axis` to an orthonormal basis."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def round_pieces_along(pts, axis):
    """The least-volume plain cylinder, bullet and capsule around `pts` along a direction.

    Returns {label: Piece}. The axis goes through the centre of the smallest circle enclosing the
    points' projection (the thinnest cylinder for that direction). Rounded ends may use a wider
    radius than that circle when it shortens the body enough to pay off; end spheres sit as far in
    as the points allow.
    """
    axis = canonical_axis(axis)
    e1, e2 = perpendicular_basis(axis)
    planar = np.stack([pts @ e1, pts @ e2], axis=1)
    centre2, r_min = min_enclosing_circle(planar)
    along = pts @ axis
    radial = np.linalg.norm(planar - centre2, axis=1)
    centre = centre2[0] * e1 + centre2[1] * e2
    rotation = rotation_from_z(axis)
    flat_start, flat_end = along.min() - MARGIN, along.max() + MARGIN

    def piece(radius, start, end, caps):
        volume = math.pi * radius**2 * (end - start) + len(caps) * 2 / 3 * math.pi * radius**3
        return Piece(
            kind="round",
            volume=volume,
            centre=centre,
            rotation=rotation,
            radius=radius,
            start=start,
            end=end,
            caps=caps,
        )

    best = {"cylinder": piece(r_min + MARGIN, flat_start, flat_end, ())}
    for r in r_min * (1 + np.linspace(0.0, 0.5, 11)):
        radius = r + MARGIN  # a point within r of the axis segment is MARGIN inside
        # A point past a rounded end must be in its sphere: |along - end| <= sqrt(r^2 - radial^2).
        reach = np.sqrt(np.maximum(r * r - radial * radial, 0.0))
        round_start, round_end = np.min(along + reach), np.max(along - reach)
        if round_start > round_end:  # then one sphere anywhere in [round_end, round_start] holds them all
            round_start = round_end = (round_start + round_end) / 2
        for cand in (
            piece(radius, round_start, round_end, ("start", "end")),
            piece(radius, min(flat_start, round_end - radius), round_end, ("end",)),
            piece(radius, round_start, max(flat_end, round_start + radius), ("start",)),
        ):
            label = {0: "cylinder", 1: "bullet", 2: "capsule"}[len(cand.caps)]
            if label not in best or cand.volume < best[label].volume:
                best[label] = cand
    return best


def box_with_axes(pts, rotation):
    """The box with the given axes (columns of `rotation`) holding `pts` with MARGIN."""
    local = pts @ rotation
    lo, hi = local.min(axis=0), local.max(axis=0)
    size = hi - lo + 2 * MARGIN
    return Piece(
        kind="box",
        volume=float(np.prod(size)),
        centre=rotation @ ((lo + hi) / 2),
        rotation=rotation,
        size=size,
    )


def candidate_frames(pts):
    """The link frame's axes and the points' principal axes: the directions shapes are tried along.

    Robot links are mostly built along their own frame axes; the principal axes catch oblique parts.
    """
    centred = pts - pts.mean(axis=0)
    _, vecs = np.linalg.eigh(centred.T @ centred)
    vecs = vecs[:, ::-1]  # principal axis first
    for k in range(3):
        vecs[:, k] = canonical_axis(vecs[:, k])
    if np.linalg.det(vecs) < 0:
        vecs[:, 2] = -vecs[:, 2]
    return [np.eye(3), vecs]


def fit_shapes(pts):
    """{label: Piece}: for each shape (box, cylinder, bullet, capsule) the least-volume one holding `pts`.

    Only the candidate_frames directions are tried: they suit the links, and keep the written
    orientations simple.
    """
    frames = candidate_frames(pts)
    best = {
        "box": min((box_with_axes(pts, canonical_box_rotation(f)) for f in frames), key=lambda p: p.volume)
    }
    for frame in frames:
        for k in range(3):
            for label, cand in round_pieces_along(pts, frame[:, k]).items():
                if label not in best or cand.volume < best[label].volume:
                    best[label] = cand
    return best


# ----------------------------------------------------------------------------------------------
# URDF primitives


@dataclass
class Primitive:
    """One URDF shape in the link frame."""

    kind: str  # "box", "cylinder" or "sphere"
    xyz: np.ndarray
    rpy: np.ndarray
    dims: tuple  # box: (x, y, z) extents; cylinder: (radius, length); sphere: (radius,)
    name: str


def rounded(x):
    """Round to DECIMALS, without a negative zero."""
    return np.round(np.asarray(x, dtype=float), DECIMALS) + 0.0


def rounded_up(x):
    """Round a size up to DECIMALS, so that rounding never shrinks a primitive."""
    scale = 10.0**DECIMALS
    return np.ceil(np.asarray(x, dtype=float) * scale - 1e-6) / scale + 0.0


def piece_primitives(piece, tag):
    """The URDF primitives of a piece: a box; or a cylinder plus a sphere on each rounded end."""
    if piece.kind == "box":
        return [
            Primitive(
                "box",
                rounded(piece.centre),
                rounded(matrix_to_rpy(piece.rotation)),
                tuple(float(v) for v in rounded_up(piece.size)),
                tag,
            )
        ]
    axis = piece.rotation[:, 2]
    length = piece.end - piece.start
    middle = rounded(piece.centre + axis * (piece.start + piece.end) / 2)
    if piece.label == "sphere":
        # Grown by half the (tiny) length so that the sphere still holds the whole capsule.
        return [
            Primitive("sphere", middle, np.zeros(3), (float(rounded_up(piece.radius + length / 2)),), tag)
        ]
    radius = float(rounded_up(piece.radius))
    prims = [
        Primitive(
            "cylinder",
            middle,
            rounded(matrix_to_rpy(piece.rotation)),
            (radius, float(rounded_up(length))),
            f"{tag}_cylinder" if piece.caps else tag,
        )
    ]
    for cap in piece.caps:
        where = piece.start if cap == "start" else piece.end
        prims.append(
            Primitive("sphere", rounded(piece.centre + axis * where), np.zeros(3), (radius,), f"{tag}_{cap}")
        )
    return prims


def primitive_depth(prim, pts):
    """Distance of each point inside the primitive to its surface (negative outside)."""
    local = (pts - prim.xyz) @ rpy_to_matrix(prim.rpy)
    if prim.kind == "sphere":
        return prim.dims[0] - np.linalg.norm(local, axis=1)
    if prim.kind == "cylinder":
        radius, length = prim.dims
        return np.minimum(radius - np.linalg.norm(local[:, :2], axis=1), length / 2 - np.abs(local[:, 2]))
    return np.min(np.asarray(prim.dims) / 2 - np.abs(local), axis=1)


def clearance(prims, pts):
    """Per point, its depth in the deepest single primitive: a lower bound of its depth in the union.

    It can read up to a few tenths of a millimetre low near the seam of a cylinder and its end
    sphere, where neither primitive alone holds a ball of the union's depth.
    """
    return np.max([primitive_depth(p, pts) for p in prims], axis=0)


def primitive_volume(prim):
    """Volume of one primitive."""
    if prim.kind == "sphere":
        return 4 / 3 * math.pi * prim.dims[0] ** 3
    if prim.kind == "cylinder":
        return math.pi * prim.dims[0] ** 2 * prim.dims[1]
    return float(np.prod(prim.dims))


# ----------------------------------------------------------------------------------------------
# Tightness: how far a cover reaches beyond the mesh


def fibonacci_sphere(count):
    """Evenly spread unit vectors (deterministic)."""
    i = np.arange(count) + 0.5
    polar = np.arccos(1 - 2 * i / count)
    azimuth = math.pi * (1 + math.sqrt(5)) * i
    return np.stack([np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar), np.cos(polar)], axis=1)


UNIT_SPHERE = fibonacci_sphere(200)


def surface_samples(prim):
    """Points on a primitive's surface, corners and rims included (that is where it sticks out most)."""
    if prim.kind == "sphere":
        local = UNIT_SPHERE * prim.dims[0]
    elif prim.kind == "cylinder":
        radius, length = prim.dims
        angle = np.linspace(0, 2 * math.pi, 32, endpoint=False)
        ring = np.stack([np.cos(angle), np.sin(angle)], axis=1)
        side = [
            np.column_stack([radius * ring, np.full(len(ring), z)])
            for z in np.linspace(-length / 2, length / 2, 5)
        ]
        caps = [
            np.column_stack([0.5 * radius * ring, np.full(len(ring), z)]) for z in (-length / 2, length / 2)
        ]
        local = np.concatenate(side + caps)
    else:
        grid = np.linspace(-1, 1, 7)
        cube = np.array(np.meshgrid(grid, grid, grid)).reshape(3, -1).T
        local = cube[(np.abs(cube) == 1).any(axis=1)] * np.asarray(prim.dims) / 2
    return local @ rpy_to_matrix(prim.rpy).T + prim.xyz


def boundary_samples(prims):
    """Points on the boundary of a union of primitives (surface points inside another primitive dropped)."""
    pts = np.concatenate([surface_samples(p) for p in prims])
    return pts[clearance(prims, pts) <= 1e-9]


def mesh_surface_samples(tris, spacing=SAMPLE_SPACING):
    """The vertices plus points spread over every triangle about `spacing` apart (deterministic).

    Each triangle gets points in proportion to its area, from the R2 low-discrepancy sequence
    folded into the triangle.
    """
    g = 1.32471795724474602596  # the plastic number, generator of the R2 sequence
    steps = np.array([1 / g, 1 / g**2])
    out = [tris.reshape(-1, 3)]
    for tri in tris:
        area = np.linalg.norm(np.cross(tri[1] - tri[0], tri[2] - tri[0])) / 2
        uv = (0.5 + np.outer(np.arange(int(np.ceil(area / spacing**2))), steps)) % 1.0
        fold = uv.sum(axis=1) > 1
        uv[fold] = 1 - uv[fold]
        out.append(tri[0] + uv[:, :1] * (tri[1] - tri[0]) + uv[:, 1:] * (tri[2] - tri[0]))
    return np.concatenate(out)


class MeshDistance:
    """Distance from points to a mesh's surface, through a k-d tree of its surface samples."""

    def __init__(self, tris):
        self.tree = cKDTree(mesh_surface_samples(tris))

    def __call__(self, pts):
        return self.tree.query(pts)[0] if len(pts) else np.zeros(0)


def piece_protrusion(piece, mesh_distance, other_hulls):
    """How far one piece reaches beyond the mesh: the largest distance from its surface to the mesh.

    Surface points inside another part's convex hull are skipped: they lie within the link, where
    the neighbour's piece takes over past a cut, not beyond it. Every other surface point is
    outside the mesh (the piece holds its part with MARGIN), so its distance to the surface samples
    is its distance to the mesh.
    """
    pts = boundary_samples(piece_primitives(piece, "probe"))
    for planes in other_hulls:
        if planes is not None:
            pts = pts[(pts @ planes[:, :3].T + planes[:, 3]).max(axis=1) > 0]
    distance = mesh_distance(pts)
    return float(distance.max()) if len(distance) else 0.0


def cover_protrusion(prims, mesh_distance):
    """How far a link's whole cover reaches beyond its mesh (the figure the summary reports).

    Every point of the union's boundary is outside the mesh, so none needs skipping.
    """
    return float(mesh_distance(boundary_samples(prims)).max())


# ----------------------------------------------------------------------------------------------
# Covering a link with convex pieces


@dataclass
class Part:
    """A part of a link's mesh, with its convex hull's face planes and its candidate shapes."""

    tris: np.ndarray
    hull: np.ndarray  # rows (n, d), n.x + d <= 0 inside; None for a flat part
    shapes: dict  # fit_shapes

    @classmethod
    def of(cls, tris):
        """A part from a triangle soup, its shapes fitted."""
        pts = soup_points(tris)
        try:
            hull = ConvexHull(pts).equations
        except QhullError:
            hull = None
        return cls(tris, hull, fit_shapes(pts))


def least_volume_within(candidates, tolerance=PROTRUSION_TOLERANCE):
    """From (protrusion, volume, item) triples: the least volume among those sticking out at most
    `tolerance` more than the best; the first such one on a tie."""
    best = min(c[0] for c in candidates)
    return min((c for c in candidates if c[0] <= best + tolerance), key=lambda c: c[1])


def choose_shapes(parts, mesh_distance):
    """(protrusion, volume, piece) for each part: its shape that sticks out least (volume settles ties)."""
    fits = []
    for part in parts:
        other_hulls = [q.hull for q in parts if q is not part]
        options = [
            (piece_protrusion(p, mesh_distance, other_hulls), p.volume, p) for p in part.shapes.values()
        ]
        fits.append(least_volume_within(options))
    return fits


def plane_cuts(tris):
    """Candidate cuts of a part in two, as (lower, upper) soups, both non-empty.

    The planes are normal to the link-frame and principal axes, at quantiles of the vertices.
    """
    pts = soup_points(tris)
    normals = []
    for frame in candidate_frames(pts):
        for k in range(3):
            if all(abs(frame[:, k] @ n) < 0.999 for n in normals):  # principal axes are often frame axes
                normals.append(frame[:, k])
    for normal in normals:
        for offset in np.unique(np.quantile(pts @ normal, SPLIT_QUANTILES).round(6)):
            lower, upper = split_soup(tris, normal, offset)
            if len(lower) and len(upper):
                yield lower, upper


def decompose(tris, max_pieces=MAX_PIECES):
    """The convex pieces covering a link's mesh.

    Start from one piece. Then, while there are fewer than max_pieces, take the part whose piece
    sticks out most and find the plane cut whose two new pieces stick out least (volume settling
    near ties), leaving no other piece sticking out more than the one being replaced. Keep the
    cut if it makes that piece stick out at least MIN_SPLIT_GAIN less; otherwise stop.
    """
    mesh_distance = MeshDistance(tris)
    parts = [Part.of(tris)]
    fits = choose_shapes(parts, mesh_distance)
    while len(parts) < max_pieces:
        worst = max(range(len(parts)), key=lambda i: fits[i][0])
        before = fits[worst][0]
        candidates = []
        for halves in plane_cuts(parts[worst].tris):
            new_parts = parts[:worst] + [Part.of(h) for h in halves] + parts[worst + 1 :]
            new_fits = choose_shapes(new_parts, mesh_distance)
            if max(f[0] for f in new_fits) > before:
                continue
            halves_protrusion = max(f[0] for f in new_fits[worst : worst + 2])
            candidates.append((halves_protrusion, sum(f[1] for f in new_fits), (new_parts, new_fits)))
        if not candidates:
            break
        protrusion, _, (new_parts, new_fits) = least_volume_within(candidates)
        if protrusion > (1 - MIN_SPLIT_GAIN) * before:
            break
        parts, fits = new_parts, new_fits
    return [f[2] for f in fits]


def check_cover(name, tris, pieces, prims):
    """Fail unless the mesh is inside the cover with MARGIN: vertices and surface samples alike.

    On the exact pieces the margin must hold to round-off. The written primitives are checked too,
    against CHECK_SLACK: their per-primitive depth reads a little low at cylinder/sphere seams (see
    clearance), and rounding to DECIMALS moves them by micrometres.
    """
    pts = np.concatenate([soup_points(tris), mesh_surface_samples(tris)])
    exact = np.max([piece.depth(pts) for piece in pieces], axis=0)
    if exact.min() < MARGIN - 1e-9:
        raise AssertionError(f"{name}: a mesh point is only {exact.min():.6f} m inside the cover")
    written = clearance(prims, pts)
    if written.min() < MARGIN - CHECK_SLACK:
        raise AssertionError(
            f"{name}: a mesh point is only {written.min():.6f} m inside the written primitives"
        )


# ----------------------------------------------------------------------------------------------
# Writing the URDF


def fmt(x):
    """A number with at most DECIMALS decimals and no trailing zeros."""
    text = f"{float(x) + 0.0:.{DECIMALS}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def geometry_element(tag, prim, material=None):
    """A <collision> or <visual> element for one primitive."""
    elem = ET.Element(tag, {"name": prim.name})
    ET.SubElement(elem, "origin", {"xyz": " ".join(map(fmt, prim.xyz)), "rpy": " ".join(map(fmt, prim.rpy))})
    geometry = ET.SubElement(elem, "geometry")
    if prim.kind == "box":
        ET.SubElement(geometry, "box", {"size": " ".join(map(fmt, prim.dims))})
    elif prim.kind == "cylinder":
        ET.SubElement(geometry, "cylinder", {"radius": fmt(prim.dims[0]), "length": fmt(prim.dims[1])})
    else:
        ET.SubElement(geometry, "sphere", {"radius": fmt(prim.dims[0])})
    if material is not None:
        ET.SubElement(elem, "material", {"name": material})
    return elem


def collect_materials(robot):
    """{name: rgba} of the materials, from top-level and visual-level definitions (the first wins)."""
    colours = {}
    for material in robot.findall("material") + robot.findall("link/visual/material"):
        color = material.find("color")
        if color is not None and material.get("name") not in colours:
            colours[material.get("name")] = color.get("rgba")
    return colours


def replace_geometry(link, prims):
    """Replace a link's <visual> and <collision> elements by the primitives, in place.

    The new elements go where the first old one of their kind was; the other children keep their
    order. Visuals keep the source visual's material, by name.
    """
    material = link.find("visual/material")
    material = None if material is None else material.get("name")
    children = list(link)
    for child in children:
        link.remove(child)
    placed = set()
    for child in children:
        if child.tag not in ("visual", "collision"):
            link.append(child)
        elif child.tag not in placed:
            placed.add(child.tag)
            for prim in prims:
                link.append(geometry_element(child.tag, prim, material if child.tag == "visual" else None))


def set_top_level_materials(robot, colours):
    """Define every material once at the top, with its colour, for visuals to refer to by name.

    urdfdom and pybullet both resolve those names, and no definition then hangs on link order.
    """
    for material in robot.findall("material"):
        robot.remove(material)
    for i, (name, rgba) in enumerate(sorted(colours.items())):
        material = ET.Element("material", {"name": name})
        ET.SubElement(material, "color", {"rgba": rgba})
        robot.insert(i, material)


def source_licence_text(source_path):
    """The licence the source URDF states in its header comments (from "LICENSE:" on), or None."""
    # xml.etree drops comments, and these precede <robot>: read them from the raw text.
    text = Path(source_path).read_text()
    header = text[: text.index("<robot")]
    lines = [segment.split("-->")[0].strip() for segment in header.split("<!--")[1:]]
    starts = [i for i, line in enumerate(lines) if line.startswith("LICENSE:")]
    if not starts:
        return None
    body = [lines[starts[0]][len("LICENSE:") :].strip()] + lines[starts[0] + 1 :]
    return "\n".join(body).strip() + "\n"


def header_comment(robot_cfg, licence_text):
    """The notice at the top of a generated file; for a licence given inline, its text as well
    (the BSD licence asks for the copyright notice to be kept with the file)."""
    origin = "" if Path(robot_cfg["source"]).is_absolute() else "pybullet_data's "
    lines = [
        f"Generated by scripts/make_robot_urdfs.py from {origin}{robot_cfg['source']}.",
        "Do not edit by hand: change the script and run it again.",
    ]
    if robot_cfg.get("licence_file") is not None:
        lines.append(
            f"Source licence: {robot_cfg['licence_name']}, see {robot_cfg['licence_file']} next to this file."
        )
    lines += [
        "Changes from the source: every link's visual and collision meshes are replaced by boxes,",
        "cylinders and spheres (a cylinder with a sphere on an end face rounds that end) that contain",
        f"the collision mesh with a {MARGIN * 1000:g} mm margin; links, joints, limits and inertials are unchanged.",
    ]
    if licence_text is not None:
        lines += ["", "Licence of the source model:"] + licence_text.rstrip("\n").split("\n")
    return "<!--\n" + "\n".join("  " + line if line else "" for line in lines) + "\n-->\n"


def write_licence(robot_cfg, source, out_dir):
    """Copy (or, when the source states it inline, extract) the source's licence next to the URDF.

    Returns the licence text when it came from the URDF itself, else None.
    """
    if robot_cfg.get("licence_file") is None:  # a user's own model: its licence is the user's business
        return None
    target = out_dir / robot_cfg["licence_file"]
    if robot_cfg["licence_source"] is not None:
        shutil.copyfile(Path(pybullet_data.getDataPath()) / robot_cfg["licence_source"], target)
        return None
    text = source_licence_text(source)
    if text is None:
        raise ValueError(f"{source} states no licence")
    target.write_text(f"Licence of pybullet_data's {robot_cfg['source']}, from its header comment:\n\n{text}")
    return text


# A parallel gripper for an arm that ends at a flange [m]: a round adapter and a palm, and two fingers
# on prismatic joints that open along the palm's y axis (each by its joint value from the centre, as the
# Panda's do). The tool centre point between the fingertips lies GRIPPER_TCP above the flange face.
GRIPPER_ADAPTER = (0.04, 0.02)  # radius, length
GRIPPER_PALM = (0.05, 0.16, 0.04)  # x, y (the closing axis), z
GRIPPER_FINGER = (0.02, 0.012, 0.06)  # x, y (thickness), z (length)
GRIPPER_OPENING = 0.06  # [m] each finger's stroke from the centre
GRIPPER_TCP = 0.105  # [m] from the flange face: 4.5 cm up the fingers, as on the Panda's hand


def _box_or_cylinder(parent, tag, name, xyz, geometry, material=None):
    elem = ET.SubElement(parent, tag, name=name)
    ET.SubElement(elem, "origin", xyz=" ".join(f"{v:g}" for v in xyz), rpy="0 0 0")
    shape = ET.SubElement(elem, "geometry")
    kind, attributes = geometry
    ET.SubElement(shape, kind, **attributes)
    if material:
        ET.SubElement(elem, "material", name=material)


def _gripper_link(robot, name, mass, shapes):
    link = ET.SubElement(robot, "link", name=name)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz="0 0 0.02", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=f"{mass:g}")
    i = f"{mass * 1e-3:g}"
    ET.SubElement(inertial, "inertia", ixx=i, ixy="0", ixz="0", iyy=i, iyz="0", izz=i)
    for tag in ("visual", "collision"):
        for shape_name, xyz, geometry in shapes:
            _box_or_cylinder(link, tag, shape_name, xyz, geometry, "Grey" if tag == "visual" else None)


def add_parallel_gripper(robot, parent, flange, prefix, mount_pitch=0.0):
    """Append the gripper (links `<prefix>_gripper`, `<prefix>_leftfinger`, `<prefix>_rightfinger`, joints
    `<prefix>_gripper_joint` fixed and `<prefix>_finger_joint1/2` prismatic) on `parent`'s flange, `flange`
    along its z axis, turned by `mount_pitch` about the flange's y axis (the closing axis) [rad]."""
    r, length = GRIPPER_ADAPTER
    px, py, pz = GRIPPER_PALM
    fx, fy, fz = GRIPPER_FINGER
    palm_top = length + pz
    joint = ET.SubElement(robot, "joint", name=f"{prefix}_gripper_joint", type="fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=f"{prefix}_gripper")
    ET.SubElement(joint, "origin", xyz=f"0 0 {flange:g}", rpy=f"0 {mount_pitch:.10g} 0")
    _gripper_link(
        robot,
        f"{prefix}_gripper",
        0.5,
        [
            ("adapter", (0, 0, length / 2), ("cylinder", {"radius": f"{r:g}", "length": f"{length:g}"})),
            ("palm", (0, 0, length + pz / 2), ("box", {"size": f"{px:g} {py:g} {pz:g}"})),
        ],
    )
    for index, (side, sign) in enumerate((("left", 1), ("right", -1)), start=1):
        joint = ET.SubElement(robot, "joint", name=f"{prefix}_finger_joint{index}", type="prismatic")
        ET.SubElement(joint, "parent", link=f"{prefix}_gripper")
        ET.SubElement(joint, "child", link=f"{prefix}_{side}finger")
        ET.SubElement(joint, "origin", xyz=f"0 0 {palm_top:g}", rpy="0 0 0")
        ET.SubElement(joint, "axis", xyz=f"0 {sign} 0")
        ET.SubElement(joint, "limit", effort="40", lower="0.0", upper=f"{GRIPPER_OPENING:g}", velocity="0.2")
        _gripper_link(
            robot,
            f"{prefix}_{side}finger",
            0.05,
            [("finger", (0, sign * fy / 2, fz / 2), ("box", {"size": f"{fx:g} {fy:g} {fz:g}"}))],
        )


def make_robot(robot_cfg, out_dir):
    """Write one robot's URDF and licence file into out_dir; return [(link name, pieces, primitives, triangles)]."""
    source = Path(pybullet_data.getDataPath()) / robot_cfg["source"]  # an absolute source stays as it is
    tree = ET.parse(source)
    robot = tree.getroot()
    colours = collect_materials(robot)

    summary = []
    for link in robot.findall("link"):
        tris = link_collision_triangles(source, link)
        if tris is None:
            if link.find("visual") is not None:
                raise ValueError(f"link {link.get('name')} has a visual but no collision mesh to fit")
            summary.append((link.get("name"), [], [], None))
            continue
        pieces = decompose(tris, robot_cfg.get("max_pieces", {}).get(link.get("name"), MAX_PIECES))
        prims = [
            prim for i, piece in enumerate(pieces) for prim in piece_primitives(piece, f"{piece.label}{i}")
        ]
        check_cover(link.get("name"), tris, pieces, prims)
        replace_geometry(link, prims)
        summary.append((link.get("name"), pieces, prims, tris))
    set_top_level_materials(robot, colours)
    if "gripper" in robot_cfg:
        add_parallel_gripper(robot, **robot_cfg["gripper"])

    out_dir.mkdir(parents=True, exist_ok=True)
    licence_text = write_licence(robot_cfg, source, out_dir)
    ET.indent(tree, space="  ")
    text = (
        '<?xml version="1.0"?>\n'
        + header_comment(robot_cfg, licence_text)
        + ET.tostring(robot, encoding="unicode")
    )
    (out_dir / robot_cfg["output"]).write_text(text + "\n", encoding="ascii")
    return summary


def print_summary(robot_cfg, summary):
    """Per link: the primitives, how deep the mesh lies inside them, and how loose they are.

    Clearance is the least depth of a mesh vertex, exact on the fitted pieces and as the written
    primitives' per-primitive lower bound (see clearance). Looseness is shown twice: the largest
    distance from the cover's surface to the mesh (protrusion, from sampled surfaces, so good to a
    couple of millimetres), and the summed primitive volume over the volume of the mesh's
    axis-aligned box grown by MARGIN (the figure tests/python/test_robot_urdfs.py bounds).
    """
    print(f"{robot_cfg['output']}:")
    for name, pieces, prims, tris in summary:
        if not prims:
            print(f"  {name:18s} no geometry")
            continue
        pts = soup_points(tris)
        counts = ", ".join(
            f"{sum(p.kind == k for p in prims)} {k}"
            for k in ("box", "cylinder", "sphere")
            if any(p.kind == k for p in prims)
        )
        exact = np.max([piece.depth(pts) for piece in pieces], axis=0).min()
        protrusion = cover_protrusion(prims, MeshDistance(tris))
        grown_box = np.prod(pts.max(axis=0) - pts.min(axis=0) + 2 * MARGIN)
        ratio = sum(primitive_volume(p) for p in prims) / grown_box
        print(
            f"  {name:18s} {len(prims)} primitives ({counts}); clearance {exact * 1000:.2f} mm "
            f"(per primitive {clearance(prims, pts).min() * 1000:.2f}); max protrusion {protrusion * 1000:.1f} mm; "
            f"volume / grown box {ratio:.2f}"
        )


def main(argv=None):
    """Generate every robot in ROBOTS."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--out-dir", type=Path, default=REPO_ROOT / "urdf", help="output folder (default: urdf/)"
    )
    parser.add_argument("--quiet", action="store_true", help="do not print the per-link summary")
    parser.add_argument(
        "--urdf",
        type=Path,
        help="fit this URDF (mesh collision geometry) instead of the shipped robots: writes <stem>.urdf into"
        " --out-dir, its meshes replaced by primitives",
    )
    args = parser.parse_args(argv)
    robots = ROBOTS
    if args.urdf is not None:
        robots = [{"source": str(args.urdf.resolve()), "output": args.urdf.with_suffix(".urdf").name}]
    for robot_cfg in robots:
        summary = make_robot(robot_cfg, args.out_dir)
        if not args.quiet:
            print_summary(robot_cfg, summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
