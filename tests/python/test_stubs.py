"""The type stubs shipped with the package name every public member of the compiled module."""

from __future__ import annotations

import ast
from importlib import resources

import cmaplan._core as core


def stub_names() -> set[str]:
    text = (resources.files("cmaplan") / "_core.pyi").read_text()
    tree = ast.parse(text)
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def test_stubs_cover_the_module():
    public = {name for name in dir(core) if not name.startswith("_")}
    missing = public - stub_names()
    assert not missing, (
        f"_core.pyi is out of date (regenerate with scripts/make_stubs.sh); missing: {sorted(missing)}"
    )
