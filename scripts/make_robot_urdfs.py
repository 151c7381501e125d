#!/usr/bin/env python3
"""Generate the shipped robot descriptions in urdf/ from pybullet_data's models.

For each robot the source URDF is read with xml.etree and copied element by element; only the
<visual> and <collision> mesh elements are replaced. Everything else (links, joints, origins, axes,
limits, inertials, contact and mimic data) is kept verbatim, so the kinematics and the limits are
exactly those of pybullet_data.

Each link's collision mesh (scale and collision <origin> applied, so in the link frame) is covered
by a few convex primitives, each one a box, a plain cylinder or a capsule (written as a cylinder
plus a sphere at each end, since URDF has no capsule). The fit is conservative: every point of the
mesh, not only its vertices, lies at least MARGIN inside one of the convex pieces. It is kept tight
by splitting the mesh with a plane into up to MAX_PIECES parts when that shrinks the total volume
markedly, and by choosing, per part, the primitive type and orientation of least volume.

The visual elements get the same primitives, with the colour of the source material, so the files
load without any mesh files. The output is deterministic.

Usage: python scripts/make_robot_urdfs.py [--out-dir DIR]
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
from scipy.spatial import ConvexHull, QhullError, cKDTree

REPO_ROOT = Path(__file__).resolve().parents[1]

MARGIN = 0.005  # [m] clearance between the mesh and the surface of the primitives
DECIMALS = 5  # 10 um resolution: far below MARGIN, so rounding cannot undo the clearance
MAX_PIECES = 3  # convex pieces per link: keeps the primitive count (collision cost) small
MIN_SPLIT_GAIN = 0.15  # a cut must make its piece stick out 15 % less, or the extra shapes are not worth it
PROTRUSION_TOLERANCE = 0.001  # [m] protrusions closer than this count as equal; then volume decides
SAMPLE_SPACING = 0.002  # [m] mesh surface sampling used to measure protrusion (good to ~1.5 mm)
SPLIT_QUANTILES = np.linspace(0.1, 0.9, 9)  # candidate split-plane positions along each direction
MIN_CYLINDER_LENGTH = 1e-4  # [m] capsules shorter than this are written as a single sphere

ROBOTS = [
    {
        "source": "franka_panda/panda.urdf",
        "output": "panda.urdf",
        "licence_name": "Apache-2.0",
        "licence_file": "LICENSE.franka_panda.txt",
        # The Panda folder ships its licence as a separate text file.
        "licence_source": "franka_panda/LICENSE.txt",
    },
    {
        "source": "kuka_iiwa/model.urdf",
        "output": "kuka_iiwa.urdf",
        "licence_name": "BSD-2-Clause",
        "licence_file": "LICENSE.kuka_iiwa.txt",
        # The iiwa folder has no licence file; its URDF carries the BSD licence in a header comment.
        "licence_source": None,
    },
]


# ----------------------------------------------------------------------------------------------
# Rotations and URDF origins


def rpy_to_matrix(rpy):
    """URDF roll-pitch-yaw (fixed axes X, then Y, then Z) to a rotation matrix."""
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
    """Inverse of rpy_to_matrix (pitch in [-pi/2, pi/2]; roll = 0 at gimbal lock)."""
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
    origin = elem.find("origin") if elem is not None else None
    if origin is None:
        return np.eye(3), np.zeros(3)
    xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()])
    rpy = np.array([float(v) for v in origin.get("rpy", "0 0 0").split()])
    return rpy_to_matrix(rpy), xyz


def rotation_from_z(axis):
    """A rotation taking +z onto the unit vector `axis` (URDF cylinders lie along their z axis).

    The shortest-arc rotation is used, so an axis already along z gives the identity and the
    written rpy stays simple.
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
    """The sign of a cylinder axis is arbitrary; fix it so its largest component is positive."""
    axis = axis / np.linalg.norm(axis)
    return axis if axis[np.argmax(np.abs(axis))] > 0 else -axis


# The 24 rotations that map the coordinate axes onto each other (signed permutation matrices).
AXIS_SHUFFLES = [
    shuffle
    for perm in ([0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0])
    for signs in np.ndindex(2, 2, 2)
    for shuffle in [np.eye(3)[:, perm] * (1 - 2 * np.array(signs))]
    if np.linalg.det(shuffle) > 0
]


def canonical_box_rotation(rot):
    """Permute and flip a box's axes (which leaves the box unchanged) to stay closest to identity.

    This keeps the written rpy small and readable, whatever order the principal axes came in.
    """
    traces = [np.trace(rot @ shuffle) for shuffle in AXIS_SHUFFLES]
    return rot @ AXIS_SHUFFLES[int(np.argmax(np.round(traces, 12)))]


# ----------------------------------------------------------------------------------------------
# Meshes


def load_obj(path):
    """Triangles (T, 3, 3) of a Wavefront OBJ file; polygons are fan-triangulated."""
    vertices, faces = [], []
    for line in Path(path).read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            vertices.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            # "f v/vt/vn ..." with 1-based or negative (relative) vertex indices.
            idx = [int(p.split("/")[0]) for p in parts[1:]]
            idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
            faces.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return np.asarray(vertices)[np.asarray(faces)]


def load_stl(path):
    """Triangles (T, 3, 3) of a binary or ASCII STL file."""
    data = Path(path).read_bytes()
    if len(data) >= 84:
        count = struct.unpack("<I", data[80:84])[0]
        if len(data) == 84 + 50 * count:
            record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
            return np.frombuffer(data, dtype=record, count=count, offset=84)["v"].astype(float)
    words = data.decode("ascii").split()
    coords = [float(words[i + k]) for i, w in enumerate(words) if w == "vertex" for k in (1, 2, 3)]
    return np.asarray(coords).reshape(-1, 3, 3)


def load_mesh(path):
    """Triangles of an OBJ or STL mesh file."""
    suffix = Path(path).suffix.lower()
    if suffix == ".obj":
        return load_obj(path)
    if suffix == ".stl":
        return load_stl(path)
    raise ValueError(f"unsupported mesh format: {path}")


def resolve_mesh_path(urdf_path, filename):
    """Mesh file of a URDF <mesh filename>; "package://" is relative to the URDF's folder, as pybullet reads it."""
    if filename.startswith("package://"):
        filename = filename[len("package://"):]
    return Path(urdf_path).parent / filename


def link_collision_triangles(urdf_path, link):
    """All collision-mesh triangles of a link, in the link frame (mesh scale and <origin> applied).

    Returns None for a link without a collision mesh.
    """
    soups = []
    for collision in link.findall("collision"):
        mesh = collision.find("geometry/mesh")
        if mesh is None:
            raise ValueError(f"link {link.get('name')}: only mesh collision geometry is expected in the source")
        tris = load_mesh(resolve_mesh_path(urdf_path, mesh.get("filename")))
        scale = np.array([float(v) for v in mesh.get("scale", "1 1 1").split()])
        rot, xyz = parse_origin(collision)
        soups.append((tris * scale) @ rot.T + xyz)
    return np.concatenate(soups) if soups else None


# ----------------------------------------------------------------------------------------------
# Splitting a triangle soup with a plane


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
    """Triangles of a convex polygon given as a vertex list."""
    return [np.array([poly[0], poly[k], poly[k + 1]]) for k in range(1, len(poly) - 1)]


def split_soup(tris, normal, offset):
    """Cut a triangle soup by the plane normal.x = offset into the parts below and above it.

    Triangles crossing the plane are clipped, and the cut points go to both sides. So each side's
    convex cover contains its half of every triangle, and the union of the covers contains the
    whole mesh surface, and of a closed mesh its inside too, not just the vertices.
    """
    dist = tris @ normal - offset
    below, above = (dist <= 0).all(axis=1), (dist >= 0).all(axis=1)
    lower, upper = [tris[below]], [tris[above]]
    for i in np.flatnonzero(~below & ~above):
        lower.append(np.array(fan(clip_polygon(tris[i], dist[i]))).reshape(-1, 3, 3))
        upper.append(np.array(fan(clip_polygon(tris[i], -dist[i]))).reshape(-1, 3, 3))
    return np.concatenate(lower), np.concatenate(upper)


def soup_points(tris):
    """Distinct vertices of a triangle soup (covering them covers the triangles: pieces are convex)."""
    return np.unique(tris.reshape(-1, 3), axis=0)


# ----------------------------------------------------------------------------------------------
# Fitting one convex piece


def min_enclosing_circle(pts):
    """Smallest circle (centre, radius) containing 2-D points: Welzl's incremental algorithm.

    Runs on the 2-D convex hull, in a fixed pseudo-random order (expected linear time, deterministic),
    with plain floats since the loops are scalar. The returned radius is recomputed over all the
    points, so round-off can never leave one outside.
    """
    try:
        hull = pts[ConvexHull(pts).vertices]
    except QhullError:  # collinear or too few points: the whole set is small enough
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
    """One convex cover; all sizes already include MARGIN.

    kind "box": a box of full extents `size`. kind "round": a cylinder of `radius` along the z axis
    of `rotation`, from `start` to `end` (coordinates along that axis, measured from `centre`),
    with a sphere of the same radius centred on each end listed in `caps` ("start", "end"). Both
    caps give a capsule; one cap (then end - start >= radius, so the sphere never pokes out of the
    flat end) gives a bullet; none a plain cylinder. Each of these shapes is convex.
    """

    kind: str
    volume: float
    centre: np.ndarray
    rotation: np.ndarray  # columns: the piece's axes in the link frame
    size: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    start: float = 0.0
    end: float = 0.0
    caps: tuple = ()

    @property
    def label(self):
        """Short name of the shape, for element names and the summary."""
        if self.kind == "box":
            return "box"
        return {0: "cylinder", 1: "bullet", 2: "capsule"}[len(self.caps)]


ROUND_LABELS = ("cylinder", "bullet", "capsule")


def perpendicular_basis(axis):
    """Two unit vectors completing `axis` to an orthonormal basis."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def round_pieces_along(pts, axis):
    """The best plain cylinder, bullet and capsule around `pts` along the given axis direction.

    Returns a dict label -> Piece. The axis line goes through the centre of the smallest circle
    enclosing the points' projection (the thinnest cylinder for that direction). Rounded ends may
    use a wider radius than that circle when it shortens the body enough to win; end spheres are
    placed as far in as the points allow.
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
        return Piece(kind="round", volume=volume, centre=centre, rotation=rotation,
                     radius=radius, start=start, end=end, caps=caps)

    best = {"cylinder": piece(r_min + MARGIN, flat_start, flat_end, ())}
    for r in r_min * (1 + np.linspace(0.0, 0.5, 11)):
        radius = r + MARGIN  # points within r of the axis segment (or of an end centre) are MARGIN inside
        # A point beyond a rounded end must lie in its sphere: |along - end| <= sqrt(r^2 - radial^2).
        reach = np.sqrt(np.maximum(r * r - radial * radial, 0.0))
        round_start, round_end = np.min(along + reach), np.max(along - reach)
        if round_start > round_end:  # one sphere anywhere in [round_end, round_start] holds every point
            round_start = round_end = (round_start + round_end) / 2
        candidates = [
            piece(radius, round_start, round_end, ("start", "end")),
            # A bullet's body must be at least one radius long, or its sphere would cross the flat end.
            piece(radius, min(flat_start, round_end - radius), round_end, ("end",)),
            piece(radius, round_start, max(flat_end, round_start + radius), ("start",)),
        ]
        for cand in candidates:
            if cand.label not in best or cand.volume < best[cand.label].volume:
                best[cand.label] = cand
    return best


def box_with_axes(pts, rotation):
    """The box with the given axes (columns of `rotation`) enclosing `pts` with MARGIN."""
    local = pts @ rotation
    lo, hi = local.min(axis=0), local.max(axis=0)
    size = hi - lo + 2 * MARGIN
    return Piece(kind="box", volume=float(np.prod(size)), centre=rotation @ ((lo + hi) / 2),
                 rotation=rotation, size=size)


def candidate_frames(pts):
    """Link-frame axes and principal axes of the points: the directions pieces are first tried along.

    Robot links are mostly built along their own frame axes; PCA catches the oblique parts.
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
    """For each shape (box, cylinder, bullet, capsule), the least-volume one holding `pts` with MARGIN.

    Shapes are tried along the link-frame and the principal axes only: that covers the links well
    (their parts are built along those axes) and keeps the written orientations simple.
    """
    frames = candidate_frames(pts)
    best = {"box": min((box_with_axes(pts, canonical_box_rotation(f)) for f in frames), key=lambda p: p.volume)}
    for frame in frames:
        for k in range(3):
            for label, cand in round_pieces_along(pts, frame[:, k]).items():
                if label not in best or cand.volume < best[label].volume:
                    best[label] = cand
    return best


# ----------------------------------------------------------------------------------------------
# Primitives: URDF shapes, rounding and the containment check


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
    """Round a size up, so that rounding never shrinks a primitive."""
    scale = 10.0**DECIMALS
    return np.ceil(np.asarray(x, dtype=float) * scale - 1e-6) / scale + 0.0


def piece_primitives(piece, tag):
    """URDF primitives of a convex piece: a box, or a cylinder plus a sphere on each rounded end."""
    rpy = rounded(matrix_to_rpy(piece.rotation))
    if piece.kind == "box":
        return [Primitive("box", rounded(piece.centre), rpy, tuple(rounded_up(piece.size)), f"{tag}_box")]
    axis = piece.rotation[:, 2]
    length = piece.end - piece.start
    if length < MIN_CYLINDER_LENGTH:
        # Only a capsule gets this short (a bullet is a radius long, a cylinder 2 MARGIN): write one
        # sphere at its middle, grown by half the length so that it still holds the capsule.
        centre = rounded(piece.centre + axis * (piece.start + piece.end) / 2)
        return [Primitive("sphere", centre, np.zeros(3), (float(rounded_up(piece.radius + length / 2)),),
                          f"{tag}_sphere")]
    radius = float(rounded_up(piece.radius))
    middle = rounded(piece.centre + axis * (piece.start + piece.end) / 2)
    prims = [Primitive("cylinder", middle, rpy, (radius, float(rounded_up(length))), f"{tag}_cylinder")]
    for cap in piece.caps:
        where = piece.start if cap == "start" else piece.end
        prims.append(Primitive("sphere", rounded(piece.centre + axis * where), np.zeros(3), (radius,),
                               f"{tag}_{cap}_sphere"))
    return prims


def primitive_depth(prim, pts):
    """How deep each point lies inside the primitive (negative: outside); a lower bound of the distance to its surface."""
    local = (pts - prim.xyz) @ rpy_to_matrix(prim.rpy)
    if prim.kind == "sphere":
        return prim.dims[0] - np.linalg.norm(local, axis=1)
    if prim.kind == "cylinder":
        radius, length = prim.dims
        return np.minimum(radius - np.linalg.norm(local[:, :2], axis=1), length / 2 - np.abs(local[:, 2]))
    return np.min(np.asarray(prim.dims) / 2 - np.abs(local), axis=1)


def primitive_volume(prim):
    """Volume of one primitive."""
    if prim.kind == "sphere":
        return 4 / 3 * math.pi * prim.dims[0] ** 3
    if prim.kind == "cylinder":
        return math.pi * prim.dims[0] ** 2 * prim.dims[1]
    return float(np.prod(prim.dims))


def clearance(prims, pts):
    """Per point, the depth inside the union of primitives (the best single primitive's depth)."""
    return np.max([primitive_depth(p, pts) for p in prims], axis=0)


# ----------------------------------------------------------------------------------------------
# Tightness: how far a cover sticks out beyond the mesh


def fibonacci_sphere(count):
    """Evenly spread unit vectors (deterministic)."""
    i = np.arange(count) + 0.5
    polar = np.arccos(1 - 2 * i / count)
    azimuth = math.pi * (1 + math.sqrt(5)) * i
    return np.stack([np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar), np.cos(polar)], axis=1)


UNIT_SPHERE = fibonacci_sphere(200)


def surface_samples(prim):
    """Deterministic points on a primitive's surface, corners and rims included (they stick out most)."""
    if prim.kind == "sphere":
        local = UNIT_SPHERE * prim.dims[0]
    elif prim.kind == "cylinder":
        radius, length = prim.dims
        angle = np.linspace(0, 2 * math.pi, 32, endpoint=False)
        ring = np.stack([np.cos(angle), np.sin(angle)], axis=1)
        side = [np.column_stack([radius * ring, np.full(len(ring), z)]) for z in np.linspace(-length / 2, length / 2, 5)]
        caps = [np.column_stack([0.5 * radius * ring, np.full(len(ring), z)]) for z in (-length / 2, length / 2)]
        local = np.concatenate(side + caps)
    else:
        grid = np.linspace(-1, 1, 7)
        cube = np.array(np.meshgrid(grid, grid, grid)).reshape(3, -1).T
        local = cube[(np.abs(cube) == 1).any(axis=1)] * np.asarray(prim.dims) / 2
    return local @ rpy_to_matrix(prim.rpy).T + prim.xyz


def boundary_samples(prims):
    """Sample points on the boundary of a union of primitives (surface points inside another are dropped)."""
    pts = np.concatenate([surface_samples(p) for p in prims])
    return pts[clearance(prims, pts) <= 1e-9]


def mesh_surface_samples(tris, spacing=SAMPLE_SPACING):
    """Points spread over every triangle, about `spacing` apart, plus the vertices (deterministic).

    Each triangle gets points in proportion to its area, from the R2 low-discrepancy sequence
    folded into the triangle.
    """
    g = 1.32471795724474602596  # plastic number: the R2 sequence's generator
    steps = np.array([1 / g, 1 / g**2])
    out = [tris.reshape(-1, 3)]
    for tri in tris:
        area = np.linalg.norm(np.cross(tri[1] - tri[0], tri[2] - tri[0])) / 2
        count = int(np.ceil(area / spacing**2))
        uv = (0.5 + np.outer(np.arange(count), steps)) % 1.0
        fold = uv.sum(axis=1) > 1
        uv[fold] = 1 - uv[fold]
        out.append(tri[0] + uv[:, :1] * (tri[1] - tri[0]) + uv[:, 1:] * (tri[2] - tri[0]))
    return np.concatenate(out)


class MeshDistance:
    """Distance from points to a mesh's surface, through a k-d tree of surface samples."""

    def __init__(self, tris):
        self.tree = cKDTree(mesh_surface_samples(tris))

    def __call__(self, pts):
        return self.tree.query(pts)[0] if len(pts) else np.zeros(0)


def piece_protrusion(piece, mesh_distance, other_hulls):
    """How far a piece reaches beyond the mesh: the largest distance from its surface to the mesh.

    Surface points inside another part's convex hull are skipped: they lie within the link (near a
    cut, where the neighbour's piece takes over), not beyond it. Every other surface point is
    outside the mesh (the piece holds its part with MARGIN), so its distance to the sampled
    surface is its distance to the mesh.
    """
    pts = boundary_samples(piece_primitives(piece, "probe"))
    for planes in other_hulls:
        if planes is not None:
            pts = pts[(pts @ planes[:, :3].T + planes[:, 3]).max(axis=1) > 0]
    distance = mesh_distance(pts)
    return float(distance.max()) if len(distance) else 0.0


def cover_protrusion(prims, mesh_distance):
    """The largest distance from the boundary of a link's whole cover to its mesh.

    Every boundary point of the union is outside the mesh (which is inside with MARGIN), so no
    point needs skipping; this is the figure the summary reports.
    """
    return float(mesh_distance(boundary_samples(prims)).max())


# ----------------------------------------------------------------------------------------------
# Decomposing a link into convex pieces


def least_volume_within(candidates, tolerance=PROTRUSION_TOLERANCE):
    """From (protrusion, volume, item) triples: the smallest volume among those sticking out at
    most `tolerance` more than the best one.

    Protrusion is what makes a cover loose where it matters (a box corner, a sphere past a flat
    end); volume settles near ties.
    """
    best = min(c[0] for c in candidates)
    return min((c for c in candidates if c[0] <= best + tolerance), key=lambda c: c[1])


@dataclass
class Part:
    """A piece of a link's mesh, with its convex hull's face planes and its candidate shapes."""

    tris: np.ndarray
    hull: np.ndarray  # rows (n, d) with n.x + d <= 0 inside; None for a flat part
    shapes: dict  # label -> least-volume Piece of that shape (fit_shapes)

    @classmethod
    def of(cls, tris):
        """Fit the candidate shapes of a triangle soup."""
        pts = soup_points(tris)
        try:
            hull = ConvexHull(pts).equations
        except QhullError:
            hull = None
        return cls(tris, hull, fit_shapes(pts))


def choose_shapes(parts, mesh_distance):
    """(protrusion, volume, piece) per part: its shape that sticks out least (volume settling near ties).

    Each part is judged against the hulls of all the other parts (see piece_protrusion).
    """
    fits = []
    for part in parts:
        other_hulls = [q.hull for q in parts if q is not part]
        options = [(piece_protrusion(p, mesh_distance, other_hulls), p.volume, p) for p in part.shapes.values()]
        fits.append(least_volume_within(options))
    return fits


def plane_cuts(tris):
    """Candidate cuts of a part in two: planes across the link-frame and principal directions, at
    quantiles of the vertex positions; yields (lower, upper) soups, both non-empty."""
    pts = soup_points(tris)
    normals = []
    for frame in candidate_frames(pts):
        for k in range(3):
            if all(abs(frame[:, k] @ n) < 0.999 for n in normals):  # principal axes often are frame axes
                normals.append(frame[:, k])
    for normal in normals:
        for offset in np.unique(np.quantile(pts @ normal, SPLIT_QUANTILES).round(6)):
            lower, upper = split_soup(tris, normal, offset)
            if len(lower) and len(upper):
                yield lower, upper


def decompose(tris):
    """Convex pieces covering a link's mesh.

    Start from one piece. Then, while there are fewer than MAX_PIECES, cut the part whose piece
    sticks out most: of all plane cuts, take the one whose two new pieces stick out least (volume
    settling near ties), and keep it if they stick out at least MIN_SPLIT_GAIN less than the piece
    they replace, without any other piece getting worse than that one was.
    """
    mesh_distance = MeshDistance(tris)
    parts = [Part.of(tris)]
    fits = choose_shapes(parts, mesh_distance)
    while len(parts) < MAX_PIECES:
        worst = max(range(len(parts)), key=lambda i: fits[i][0])
        before = fits[worst][0]
        candidates = []
        for halves in plane_cuts(parts[worst].tris):
            new_parts = parts[:worst] + [Part.of(h) for h in halves] + parts[worst + 1:]
            new_fits = choose_shapes(new_parts, mesh_distance)
            if max(f[0] for f in new_fits) > before:
                continue  # the cut made a neighbour stick out more than the piece it set out to improve
            halves_fits = new_fits[worst:worst + 2]
            candidates.append((max(f[0] for f in halves_fits), sum(f[1] for f in new_fits), (new_parts, new_fits)))
        if not candidates:
            break
        prot, _, (new_parts, new_fits) = least_volume_within(candidates)
        if prot > (1 - MIN_SPLIT_GAIN) * before:
            break
        parts, fits = new_parts, new_fits
    return [f[2] for f in fits]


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
    """Colour of each material name, from top-level and visual-level definitions (first one wins)."""
    colours = {}
    for material in list(robot.findall("material")) + list(robot.findall("link/visual/material")):
        color = material.find("color")
        if color is not None and material.get("name") not in colours:
            colours[material.get("name")] = color.get("rgba")
    return colours


def visual_material(link):
    """Name of the material the link's source visual uses, or None."""
    material = link.find("visual/material")
    return None if material is None else material.get("name")


def replace_geometry(link, prims):
    """Replace the link's <visual>/<collision> elements by primitives, in place, keeping the order of the rest."""
    material = visual_material(link)
    children = list(link)
    for child in children:
        link.remove(child)
    placed = set()
    for child in children:
        if child.tag in ("visual", "collision"):
            if child.tag not in placed:  # the new elements go where the first old one was
                placed.add(child.tag)
                for prim in prims:
                    link.append(geometry_element(child.tag, prim, material if child.tag == "visual" else None))
        else:
            link.append(child)


def source_licence_comment(source_path):
    """The licence text the source URDF carries in its header comments ("LICENSE:" onwards), or None."""
    # The header comments precede <robot>, where xml.etree does not keep comments: read the raw text.
    text = Path(source_path).read_text()
    header = text[: text.index("<robot")]
    lines = [seg.split("-->")[0].strip() for seg in header.split("<!--")[1:]]
    if not any(line.startswith("LICENSE:") for line in lines):
        return None
    start = next(i for i, line in enumerate(lines) if line.startswith("LICENSE:"))
    body = [lines[start][len("LICENSE:"):].strip()] + lines[start + 1:]
    return "\n".join(body).strip() + "\n"


def header_comment(robot_cfg, licence_text):
    """The generated-file notice (and, for BSD sources, the copyright notice the licence requires kept)."""
    lines = [
        f"Generated by scripts/make_robot_urdfs.py from pybullet_data's {robot_cfg['source']}.",
        "DO NOT EDIT BY HAND: change the script and run it again.",
        f"Source licence: {robot_cfg['licence_name']}, see {robot_cfg['licence_file']} next to this file.",
        "Changes from the source: every link's visual and collision meshes are replaced by boxes,",
        "cylinders and spheres (a cylinder with a sphere at each end forms a capsule) that contain the",
        f"collision mesh with a {MARGIN * 1000:g} mm margin; links, joints, limits and inertials are unchanged.",
    ]
    if robot_cfg["licence_source"] is None and licence_text:
        lines += ["", "Licence of the source model:"] + licence_text.rstrip("\n").split("\n")
    return "<!--\n" + "\n".join("  " + line if line else "" for line in lines) + "\n-->\n"


def make_robot(robot_cfg, out_dir):
    """Write one robot's URDF and licence file into out_dir; return a per-link summary."""
    source = Path(pybullet_data.getDataPath()) / robot_cfg["source"]
    tree = ET.parse(source)
    robot = tree.getroot()
    colours = collect_materials(robot)

    summary = []
    for link in robot.findall("link"):
        tris = link_collision_triangles(source, link)
        if tris is None:
            if link.find("visual") is not None:
                raise ValueError(f"link {link.get('name')} has a visual but no collision mesh to fit")
            summary.append((link.get("name"), [], None))
            continue
        pieces = decompose(tris)
        prims = [prim for i, piece in enumerate(pieces) for prim in piece_primitives(piece, f"{piece.label}{i}")]
        depth = clearance(prims, soup_points(tris))
        # The fit guarantees MARGIN on the exact shapes; rounding may cost a few micrometres at most.
        if depth.min() < MARGIN - 5e-4:
            raise AssertionError(f"{link.get('name')}: a mesh vertex is only {depth.min():.6f} m inside")
        replace_geometry(link, prims)
        summary.append((link.get("name"), prims, tris))

    # Materials go to the top level once, with their colours, and visuals refer to them by name:
    # urdfdom and pybullet both resolve that, and no definition depends on link order.
    for material in robot.findall("material"):
        robot.remove(material)
    for i, (name, rgba) in enumerate(sorted(colours.items())):
        material = ET.Element("material", {"name": name})
        ET.SubElement(material, "color", {"rgba": rgba})
        robot.insert(i, material)

    ET.indent(tree, space="  ")
    out_dir.mkdir(parents=True, exist_ok=True)
    licence_text = None
    if robot_cfg["licence_source"] is not None:
        shutil.copyfile(Path(pybullet_data.getDataPath()) / robot_cfg["licence_source"],
                        out_dir / robot_cfg["licence_file"])
    else:
        licence_text = source_licence_comment(source)
        if licence_text is None:
            raise ValueError(f"{source} carries no licence text")
        (out_dir / robot_cfg["licence_file"]).write_text(licence_text)
    body = ET.tostring(robot, encoding="unicode")
    text = '<?xml version="1.0"?>\n' + header_comment(robot_cfg, licence_text) + body + "\n"
    (out_dir / robot_cfg["output"]).write_text(text, encoding="ascii")
    return summary


def print_summary(robot_cfg, summary):
    """Per link: the primitives, the smallest vertex clearance, and how loose the cover is.

    Looseness is given twice: the largest distance from the cover's surface to the mesh surface
    (the mesh sampled every SAMPLE_SPACING), and the primitives' summed volume over the volume of
    the mesh's axis-aligned box grown by MARGIN (the figure tests/python/test_robot_urdfs.py bounds).
    """
    print(f"{robot_cfg['output']}:")
    for name, prims, tris in summary:
        if not prims:
            print(f"  {name:20s} no geometry")
            continue
        pts = soup_points(tris)
        kinds = ", ".join(f"{sum(p.kind == k for p in prims)} {k}" for k in ("box", "cylinder", "sphere")
                          if any(p.kind == k for p in prims))
        far = cover_protrusion(prims, MeshDistance(tris))
        grown_box = np.prod(pts.max(axis=0) - pts.min(axis=0) + 2 * MARGIN)
        ratio = sum(primitive_volume(p) for p in prims) / grown_box
        print(f"  {name:20s} {len(prims)} primitives ({kinds}); min vertex clearance "
              f"{clearance(prims, pts).min() * 1000:.2f} mm; max protrusion {far * 1000:.1f} mm; "
              f"volume / grown box {ratio:.2f}")


def main(argv=None):
    """Generate every robot in ROBOTS."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out-dir", type=Path, default=REPO_ROOT / "urdf", help="output folder (default: urdf/)")
    parser.add_argument("--quiet", action="store_true", help="do not print the per-link summary")
    args = parser.parse_args(argv)
    for robot_cfg in ROBOTS:
        summary = make_robot(robot_cfg, args.out_dir)
        if not args.quiet:
            print_summary(robot_cfg, summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
