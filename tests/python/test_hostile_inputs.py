"""Property-based tests of the readers: scenes, tasks, demonstrations and plan files, valid and mutated.

Every outcome is a result or one of the documented errors (SceneError, TaskError, ValueError,
FileNotFoundError, each a ValueError or an OSError that cli.main reports in one line), never another
exception. Bounded and derandomized: the same examples on every run and machine.
"""

from __future__ import annotations

import copy
import json
import math
import tempfile
from pathlib import Path

import cmaplan
import numpy as np
import pytest
import yaml
from cmaplan import limits
from cmaplan.planning import load_plan
from cmaplan.scene import SceneError, parse_scene
from cmaplan.task import TaskError, parse_task
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

BOUNDED = settings(
    max_examples=40,
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)

# -- values a careless or hostile file may hold where another was expected -----------------------------

FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
HOSTILE = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    FLOATS,
    st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324, 2**64, -1, 1e6]),
    st.text(max_size=12),
    st.lists(st.floats(-2.0, 2.0), max_size=5),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
)


def _paths(document, prefix=()) -> list[tuple]:
    """Every place in a nested document of dicts and lists (its keys and indices)."""
    places = [prefix]
    if isinstance(document, dict):
        for key, value in document.items():
            places += _paths(value, (*prefix, key))
    elif isinstance(document, list):
        for i, value in enumerate(document):
            places += _paths(value, (*prefix, i))
    return places


@st.composite
def mutated(draw, document: dict) -> dict:
    """``document`` with one to three places replaced by a hostile value, deleted, or given an
    unknown key."""
    document = copy.deepcopy(document)
    for _ in range(draw(st.integers(1, 3))):
        places = [p for p in _paths(document) if p]
        if not places:
            break
        *parents, last = draw(st.sampled_from(places))
        parent = document
        for part in parents:
            parent = parent[part]
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "replace":
            parent[last] = draw(HOSTILE)
        elif action == "delete" and isinstance(parent, dict):
            del parent[last]
        elif isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(HOSTILE)
    return document


def _dump(document) -> str:
    return yaml.safe_dump(document, sort_keys=False, allow_unicode=True)


# -- scenes --------------------------------------------------------------------------------------------

SCENE = yaml.safe_load(Path(cmaplan.scene_path("pour_default")).read_text())


@st.composite
def obstacles(draw) -> list[dict]:
    """Boxes and cylinders within the documented bounds (on the table, within reach)."""
    out = []
    for i in range(draw(st.integers(0, 6))):
        pose = {
            "xyz": [draw(st.floats(0.2, 1.0)), draw(st.floats(-0.6, 0.6)), draw(st.floats(0.0, 0.5))],
            "rpy": [0.0, 0.0, draw(st.floats(-math.pi, math.pi))],
        }
        if draw(st.booleans()):
            size = [draw(st.floats(0.01, 0.4)) for _ in range(3)]
            out.append({"name": f"box_{i}", "type": "box", "size": size, "pose": pose})
        else:
            radius, length = draw(st.floats(0.01, 0.1)), draw(st.floats(0.02, 0.4))
            out.append(
                {"name": f"jar_{i}", "type": "cylinder", "radius": radius, "length": length, "pose": pose}
            )
    return out


@st.composite
def valid_scenes(draw) -> dict:
    document = copy.deepcopy(SCENE)
    document["obstacles"] = draw(obstacles())
    document["seed"] = draw(st.integers(0, limits.MAX_SEED))
    document["target"]["pose"]["xyz"][:2] = [draw(st.floats(0.3, 0.7)), draw(st.floats(0.1, 0.5))]
    return document


@BOUNDED
@given(valid_scenes())
def test_valid_scenes_parse(document):
    scene = parse_scene(_dump(document), "generated.yaml")
    assert len(scene.obstacles) == len(document["obstacles"]) and scene.seed == document["seed"]


@BOUNDED
@given(st.one_of(mutated(SCENE), valid_scenes().flatmap(mutated)))
def test_mutated_scenes_parse_or_raise_a_scene_error(document):
    try:
        parse_scene(_dump(document), "mutated.yaml")
    except SceneError as error:
        assert str(error).startswith("mutated.yaml: ")


@BOUNDED
@given(st.text(max_size=200))
def test_any_text_is_a_scene_or_a_scene_error(text):
    with pytest.raises(SceneError, match="^scene.txt: "):
        parse_scene(text, "scene.txt")


# -- tasks ---------------------------------------------------------------------------------------------

TASK = yaml.safe_load(Path(cmaplan.task_path("pour")).read_text())


@BOUNDED
@given(mutated(TASK))
def test_mutated_tasks_parse_or_raise_a_task_error(document):
    try:
        task = parse_task(_dump(document), "mutated.yaml")
    except TaskError as error:
        assert str(error).startswith("mutated.yaml: ")
        return
    assert task.tool.mass <= limits.MAX_MASS and task.tool.start_height <= limits.MAX_START_HEIGHT


# -- demonstrations ------------------------------------------------------------------------------------


@st.composite
def valid_arrays(draw) -> dict[str, np.ndarray]:
    """A moving tool, sampled within the documented duration and rate."""
    n = draw(st.integers(10, 300))
    duration = draw(st.floats(limits.MIN_DEMONSTRATION_SECONDS * 1.01, 60.0))
    t = np.linspace(0.0, duration, n) + draw(st.floats(-10.0, 10.0))
    reach = draw(st.floats(0.05, 1.0))
    s = np.linspace(0.0, 1.0, n)
    positions = np.column_stack([-reach * (1 - s), 0.01 * np.sin(3 * s), 0.1 + 0.05 * s])
    angle = draw(st.floats(0.0, 2.5)) * s
    quaternions = np.column_stack([np.zeros(n), np.sin(angle / 2), np.zeros(n), np.cos(angle / 2)])
    return {"t": t, "positions": positions, "quaternions": quaternions}


@st.composite
def mutated_arrays(draw) -> dict[str, np.ndarray]:
    arrays = dict(draw(valid_arrays()))
    name = draw(st.sampled_from(sorted(arrays)))
    array = arrays[name].copy()
    action = draw(st.sampled_from(["value", "shape", "scale", "dtype", "drop"]))
    if action == "value":
        index = tuple(draw(st.integers(0, d - 1)) for d in array.shape)
        array[index] = draw(FLOATS)
    elif action == "shape":
        array = array.reshape(-1)[: draw(st.integers(0, array.size))]
    elif action == "scale":
        array = array * draw(st.sampled_from([0.0, -1.0, 1e-9, 1e6, 1e300]))
    elif action == "dtype":
        array = array.astype(draw(st.sampled_from([np.complex128, np.int8, np.float32, object, str])))
    else:
        del arrays[name]
        return arrays
    arrays[name] = array
    return arrays


def _load_npz(arrays: dict[str, np.ndarray]):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "demo.npz"
        np.savez(path, **arrays)
        return cmaplan.load_demonstration(path)


@BOUNDED
@given(valid_arrays())
def test_valid_demonstration_arrays_load(arrays):
    demo = _load_npz(arrays)
    assert len(demo) == len(arrays["t"])


@BOUNDED
@given(mutated_arrays())
def test_mutated_demonstration_arrays_load_or_raise_a_value_error(arrays):
    try:
        demo = _load_npz(arrays)
    except ValueError as error:
        assert "demo.npz" in str(error)
        return
    duration = demo.t[-1] - demo.t[0]
    assert limits.MIN_DEMONSTRATION_SECONDS <= duration <= limits.MAX_DEMONSTRATION_SECONDS


def _csv(arrays: dict[str, np.ndarray]) -> str:
    rows = np.column_stack([arrays["t"], arrays["positions"], arrays["quaternions"]])
    return "t,x,y,z,qx,qy,qz,qw\n" + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in rows)


@st.composite
def mutated_csv(draw) -> bytes:
    """A valid CSV with bytes inserted, replaced or cut at random places."""
    data = bytearray(_csv(draw(valid_arrays())).encode())
    for _ in range(draw(st.integers(1, 4))):
        at = draw(st.integers(0, len(data)))
        action = draw(st.sampled_from(["insert", "replace", "cut"]))
        chunk = draw(
            st.one_of(st.binary(max_size=6), st.sampled_from([b",", b"\n", b"nan", b"\xef\xbb\xbf"]))
        )
        if action == "insert":
            data[at:at] = chunk
        elif action == "replace":
            data[at : at + len(chunk)] = chunk
        else:
            del data[at : at + draw(st.integers(1, 40))]
    return bytes(data)


@BOUNDED
@given(mutated_csv())
def test_mutated_csv_loads_or_raises_a_value_error_naming_the_file(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "demo.csv"
        path.write_bytes(data)
        try:
            cmaplan.load_demonstration(path)
        except ValueError as error:
            assert str(error).startswith(str(path)) and str(error).isprintable()


# -- plan files ----------------------------------------------------------------------------------------


def _plan(positions: np.ndarray, times: np.ndarray) -> dict:
    return {
        "format": "cmaplan-plan",
        "version": 2,
        "scene": cmaplan.scene_path("pour_default"),
        "fingerprint": {"scene": "0" * 64, "task": "0" * 64, "demonstration": "0" * 64},
        "method": "hybrid",
        "seed": 0,
        "status": "solved",
        "trajectory": {"times": times.tolist(), "positions": positions.tolist(), "handover": 1},
    }


PLAN = _plan(np.linspace(np.zeros(7), np.full(7, 0.3), 6), np.linspace(0.0, 2.0, 6))


@BOUNDED
@given(mutated(PLAN))
def test_mutated_plan_files_load_or_raise_a_documented_error(document):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "plan.json"
        path.write_text(json.dumps(document))
        try:
            plan = load_plan(path)
        except (ValueError, FileNotFoundError) as error:
            assert str(path) in str(error)
            return
    assert plan.trajectory.duration <= limits.MAX_PLAN_SECONDS


@BOUNDED
@given(st.binary(max_size=300))
def test_any_bytes_are_a_plan_or_a_value_error(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "plan.json"
        path.write_bytes(data)
        with pytest.raises(ValueError, match="plan.json"):
            load_plan(path)
