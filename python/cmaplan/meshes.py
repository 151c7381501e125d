"""Wavefront OBJ meshes: the one reader of the browser replay's robot meshes (:mod:`cmaplan.replay`)
and of the collision meshes that ``scripts/make_robot_urdfs.py`` covers with primitives.

Reads the elements both need: vertices (``v``), texture coordinates (``vt``), faces (``f``, polygons
split into fans), and which material (``usemtl``, from the ``mtllib`` files) each vertex is drawn
with. Normals, groups and the other elements are left out. Vertices are as the file gives them: a
URDF's mesh scale is the caller's to apply.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["ObjMesh", "read_obj"]


@dataclass(frozen=True)
class ObjMesh:
    """The triangles of a Wavefront OBJ file and what colours them."""

    vertices: np.ndarray  # (n, 3) positions, unscaled
    faces: np.ndarray  # (m, 3) indices into vertices (from 0) of each triangle's corners
    texture_coordinates: np.ndarray  # (k, 2) (u, v); a ``vt`` without v has v = 0
    vertex_texture: dict[int, int]  # vertex -> its texture coordinate (the first face corner to give one)
    vertex_material: dict[int, str]  # vertex -> the material of the first face using it ("" before any)
    material_libraries: tuple[Path, ...]  # the ``mtllib`` files in the order named, from the OBJ's folder

    def triangles(self) -> np.ndarray:
        """The corners of each triangle, (m, 3, 3)."""
        return self.vertices[self.faces]


def read_obj(path: str | os.PathLike) -> ObjMesh:
    """The mesh of a Wavefront OBJ file. Raises ValueError naming the file and the line for a malformed
    element or a face corner naming a vertex that is not there, and for a file without vertices or
    faces; FileNotFoundError for a missing file."""
    path = Path(path)
    vertices: list[list[float]] = []
    uvs: list[list[float]] = []
    faces: list[tuple[int, int, int]] = []
    vertex_texture: dict[int, int] = {}
    vertex_material: dict[int, str] = {}
    libraries: list[Path] = []
    material = ""
    # what -> (index, line): the highest index a face names ahead of those read so far, where first
    ahead: dict[str, tuple[int, int]] = {}
    for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
        parts = line.split()
        if not parts:
            continue
        where = f"{path}, line {number}"
        if parts[0] == "v":
            vertices.append(_numbers(parts[1:4], 3, f"{where}: expected 'v x y z' with three numbers", line))
        elif parts[0] == "vt":
            uv = _numbers(parts[1:3], 1, f"{where}: expected 'vt u [v]' with numbers", line)
            uvs.append(uv + [0.0] * (2 - len(uv)))
        elif parts[0] == "f":  # fewer than 3 corners make no triangle (pybullet_data has such faces)
            corners = []
            for corner in parts[1:]:
                fields = corner.split("/")
                v = _index(fields[0], vertices, "vertex", number, ahead, where)
                if len(fields) > 1 and fields[1]:
                    t = _index(fields[1], uvs, "texture coordinate", number, ahead, where)
                    vertex_texture.setdefault(v, t)
                vertex_material.setdefault(v, material)
                corners.append(v)
            faces += [(corners[0], corners[k], corners[k + 1]) for k in range(1, len(corners) - 1)]
        elif parts[0] == "mtllib":
            libraries.append(path.parent / " ".join(parts[1:]))
        elif parts[0] == "usemtl":
            material = " ".join(parts[1:])
    if not vertices or not faces:
        raise ValueError(f"{path}: expected an OBJ mesh with vertices and faces, found none")
    for what, count in (("vertex", len(vertices)), ("texture coordinate", len(uvs))):
        index, number = ahead.get(what, (-1, 0))
        if index >= count:
            raise ValueError(f"{path}, line {number}: a face names {what} {index + 1}, the file has {count}")
    return ObjMesh(
        np.asarray(vertices, dtype=float),
        np.asarray(faces, dtype=np.int64),
        np.asarray(uvs, dtype=float).reshape(-1, 2),
        vertex_texture,
        vertex_material,
        tuple(libraries),
    )


def _numbers(fields: list[str], least: int, message: str, line: str) -> list[float]:
    """At least `least` numbers, or ValueError(message, and the line). NaN is a number, as float()
    reads it: pybullet_data's random_urdfs/168/168.obj has NaN vertices."""
    try:
        values = [float(f) for f in fields]
    except ValueError:
        values = []
    if len(values) < least:
        raise ValueError(f"{message}, got {line.strip()!r}")
    return values


def _index(field: str, elements: list, what: str, number: int, ahead: dict, where: str) -> int:
    """A face corner's index into `elements`, from 0. OBJ counts from 1, or back from -1 (the latest
    element so far); a positive index may name an element later in the file, which `ahead` notes
    for read_obj to check at the end."""
    try:
        index = int(field)
    except ValueError:
        index = 0
    if index == 0:
        raise ValueError(f"{where}: expected {what} indices counted from 1 (or back from -1), got {field!r}")
    if index < 0:
        if len(elements) + index < 0:
            raise ValueError(f"{where}: a face names {what} {index}, only {len(elements)} come before it")
        return len(elements) + index
    if index > len(elements) and index - 1 > ahead.get(what, (-1, 0))[0]:
        ahead[what] = (index - 1, number)
    return index - 1
