"""The Wavefront OBJ reader (cmaplan.meshes) shared by the replay and scripts/make_robot_urdfs.py."""

from __future__ import annotations

import re

import numpy as np
import pytest
from cmaplan.meshes import read_obj

# A unit square as a quad (split into a fan of two triangles) and a triangle given with negative
# indices, texture coordinates on some corners and two materials.
SQUARE = """\
# a comment, then blank lines

mtllib square.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0 1.0
vt 0.25 0.5
vt 0.75
vn 0 0 1
usemtl red
f 1/1/1 2/2/1 3//1 4
usemtl blue
v 0 0 1
f -1 -5 -4
"""


def write(tmp_path, text: str, name: str = "mesh.obj"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_reads_vertices_fanned_faces_texture_coordinates_and_materials(tmp_path):
    mesh = read_obj(write(tmp_path, SQUARE))
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1]])
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [4, 0, 1]])
    assert mesh.faces.dtype == np.int64
    np.testing.assert_array_equal(mesh.texture_coordinates, [[0.25, 0.5], [0.75, 0.0]])
    assert mesh.vertex_texture == {0: 0, 1: 1}
    assert mesh.vertex_material == {0: "red", 1: "red", 2: "red", 3: "red", 4: "blue"}
    assert mesh.material_libraries == (tmp_path / "square.mtl",)
    np.testing.assert_array_equal(mesh.triangles()[2], [[0, 0, 1], [0, 0, 0], [1, 0, 0]])


def test_reads_what_meshes_in_use_have_faces_ahead_of_vertices_nan_and_two_corner_faces(tmp_path):
    mesh = read_obj(write(tmp_path, "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv nan nan nan\nf 1 4\n"))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])
    assert np.isnan(mesh.vertices[3]).all()


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("v 1 2", r"line 4: expected 'v x y z' with three numbers, got 'v 1 2'"),
        ("v 1 two 3", r"line 4: expected 'v x y z' with three numbers, got 'v 1 two 3'"),
        ("vt", r"line 4: expected 'vt u \[v\]' with numbers, got 'vt'"),
        ("f 1 2 x", r"line 4: expected vertex indices counted from 1 \(or back from -1\), got 'x'"),
        ("f 0 1 2", r"line 4: expected vertex indices counted from 1 \(or back from -1\), got '0'"),
        ("f 1/0 2 3", r"line 4: expected texture coordinate indices counted from 1"),
        ("f -4 -1 -2", r"line 4: a face names vertex -4, only 3 come before it"),
        ("f 1 2 7", r"line 4: a face names vertex 7, the file has 3"),
        ("f 1/2 2 3", r"line 4: a face names texture coordinate 2, the file has 0"),
    ],
)
def test_a_malformed_line_is_an_error_naming_the_file_and_the_line(tmp_path, line, message):
    path = write(tmp_path, f"v 0 0 0\nv 1 0 0\nv 0 1 0\n{line}\nf 1 2 3\n")
    with pytest.raises(ValueError, match=f"^{re.escape(str(path))}, {message}"):
        read_obj(path)


def test_a_file_without_faces_is_an_error(tmp_path):
    path = write(tmp_path, "v 0 0 0\n")
    with pytest.raises(ValueError, match="expected an OBJ mesh with vertices and faces, found none"):
        read_obj(path)
    with pytest.raises(FileNotFoundError):
        read_obj(tmp_path / "absent.obj")
