"""The demonstration variants in bench/variants/ (scripts/make_demonstration_variants.py): they load,
they are what the generator writes, their task files are the shipped ones renamed, and each is still a
successful pour or scoop."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import cmaplan
import numpy as np
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = REPO_ROOT / "scripts"
COMMITTED = REPO_ROOT / "bench" / "variants"
TASKS = REPO_ROOT / "python" / "cmaplan" / "tasks"

CUP_RIM_RADIUS = 0.035
BOWL_OPENING = 0.08 - 0.005  # the bowl's radius less its wall
BOWL_RIM_HEIGHT = 0.07


def load_script(name: str):
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


@pytest.fixture(scope="module")
def variants():
    return load_script("make_demonstration_variants")


@pytest.fixture(scope="module")
def generated(variants, tmp_path_factory):
    out = tmp_path_factory.mktemp("variants")
    variants.write_variants(out, verbose=False)
    return out


def committed_names(kind: str) -> list[str]:
    return sorted(p.stem for p in COMMITTED.glob(f"{kind}_*.csv"))


# --------------------------------------------------------------------------------------------------
# Independent checks of a loaded demonstration.


def pour_failures(demo) -> list[str]:
    """Why a demonstration is not a successful pour into the bowl at the origin (empty: it is)."""
    p, r = demo.positions, demo.poses[:, :3, :3]
    axis = r[:, :, 2]  # the cup's axis
    tilt = np.degrees(np.arccos(np.clip(axis[:, 2], -1.0, 1.0)))
    tilted = tilt > 45.0
    failures = []
    if not tilted.any():
        return ["never tilts beyond 45 degrees"]
    # The lip: the rim's lowest point, r along -z projected onto the rim's plane from its centre.
    down = -np.eye(3)[2] + axis[:, 2:3] * axis
    lip = p[tilted] + CUP_RIM_RADIUS * down[tilted] / np.linalg.norm(down[tilted], axis=1, keepdims=True)
    radius = np.hypot(lip[:, 0], lip[:, 1])
    if radius.max() >= BOWL_OPENING:
        failures.append(f"lip {radius.max():.4f} m from the bowl's axis while tilted")
    if lip[:, 2].min() <= BOWL_RIM_HEIGHT:
        failures.append(f"lip down to {lip[:, 2].min():.4f} m while tilted")
    end, start = p[-1, :2], p[0, :2]
    if np.hypot(*end) >= BOWL_OPENING or end @ start <= 0:  # the cup starts on the near side
        failures.append(f"ends at {p[-1]}, not over the bowl's near side")
    if not 0.2 <= p[-1, 2] <= 0.26:
        failures.append(f"ends {p[-1, 2]:.3f} m high")
    if not 118.0 <= tilt.max() <= 162.0 or tilt[-1] < tilt.max() - 5.0:
        failures.append(f"tilts to {tilt.max():.1f}, ends at {tilt[-1]:.1f} degrees")
    if tilt[0] > 5.0:
        failures.append(f"starts tilted {tilt[0]:.1f} degrees")
    return failures


def scoop_failures(demo) -> list[str]:
    """Why a demonstration is not a scoop through the plate at the origin lifted level (empty: it is)."""
    p, r = demo.positions, demo.poses[:, :3, :3]
    failures = []
    if p[:, 2].min() > 0.03:
        failures.append(f"the floor only reaches {p[:, 2].min():.4f} m")
    if p[-1, 2] < 0.25:
        failures.append(f"ends {p[-1, 2]:.4f} m high")
    end_tilt = np.degrees(np.arccos(np.clip(r[-1, 2, 2], -1.0, 1.0)))
    if end_tilt > 4.0:
        failures.append(f"ends tilted {end_tilt:.1f} degrees")
    low = p[:, 2] <= 0.03
    if low.any():
        drag = p[low][-1, :2] - p[low][0, :2]
        tip = r[low][:, :2, 0]  # the scoop's x axis, toward its tip: the drag direction
        along = tip @ drag / np.linalg.norm(tip, axis=1) / max(np.linalg.norm(drag), 1e-9)
        if np.linalg.norm(drag) < 0.08 or along.min() < 0.95:
            failures.append("does not drag through the plate along its heading")
    return failures


# --------------------------------------------------------------------------------------------------
# The variants.


def test_there_are_enough_variants_and_a_combined_pour(variants, generated):
    names = [v.name for v in variants.VARIANTS]
    assert len(set(names)) == len(names)
    assert sum(v.task == "pour" for v in variants.VARIANTS) >= 5
    assert sum(v.task == "scoop" for v in variants.VARIANTS) >= 3
    assert any(v.sideways for v in variants.VARIANTS)
    combined = [
        v
        for v in variants.VARIANTS
        if v.task == "pour" and v.azimuth_deg % 90 and v.start > 0.23 and v.sample_rate == 100
        if v.tilt_max_deg == 150
    ]
    assert combined
    assert sorted(p.name for p in generated.iterdir()) == sorted(
        ["README.md"] + [f"{n}.{ext}" for n in names for ext in ("csv", "yaml")]
    )


def test_the_committed_variants_are_what_the_generator_writes(generated):
    written = sorted(p.name for p in generated.iterdir())
    assert sorted(p.name for p in COMMITTED.iterdir()) == written
    stale = [name for name in written if (COMMITTED / name).read_bytes() != (generated / name).read_bytes()]
    assert not stale, (
        f"bench/variants is out of date (python scripts/make_demonstration_variants.py): {stale}"
    )


def test_the_seed_changes_the_noise_only(variants, tmp_path):
    variants.write_variants(tmp_path, seed=7, verbose=False)
    other = np.loadtxt(tmp_path / "pour_turned.csv", delimiter=",", skiprows=1)
    committed = np.loadtxt(COMMITTED / "pour_turned.csv", delimiter=",", skiprows=1)
    assert other.shape != committed.shape or not np.array_equal(other, committed)
    assert np.allclose(other[-1, 1:4], committed[-1, 1:4], atol=0.005)


@pytest.mark.parametrize("where", ["generated", "committed"])
def test_every_variant_and_its_task_file_load(where, generated):
    folder = generated if where == "generated" else COMMITTED
    tasks = sorted(folder.glob("*.yaml"))
    assert len(tasks) >= 8
    for path in tasks:
        demo = cmaplan.load_demonstration(path.with_suffix(".csv"))
        assert len(demo) >= 100
        task = cmaplan.load_task(path)
        assert task.name == path.stem
        assert task.demonstration == f"{path.stem}.csv"
        assert Path(task.demonstration_path()).resolve() == path.with_suffix(".csv").resolve()
        assert np.array_equal(task.load_demonstration().positions, demo.positions)


def test_the_task_files_are_the_shipped_ones_renamed():
    for path in sorted(COMMITTED.glob("*.yaml")):
        shipped_name = path.stem.split("_")[0]
        shipped = (TASKS / f"{shipped_name}.yaml").read_text().splitlines()
        lines = path.read_text().splitlines()
        header = lines[: len(lines) - len(shipped)]
        assert header and all(line.startswith("#") for line in header)
        assert path.stem in header[0]
        body = lines[len(header) :]
        changed = [(a, b) for a, b in zip(shipped, body) if a != b]
        assert changed == [
            (f"name: {shipped_name}", f"name: {path.stem}"),
            (f"demonstration: {shipped_name}", f"demonstration: {path.stem}.csv"),
        ]
        variant = cmaplan.load_task(path)
        original = cmaplan.load_task(cmaplan.task_path(shipped_name))
        assert variant.tool == original.tool and variant.target == original.target
        assert variant.transition == original.transition and variant.goal == original.goal


@pytest.mark.parametrize("name", committed_names("pour"))
def test_each_pour_keeps_the_lip_over_the_bowl(name):
    assert pour_failures(cmaplan.load_demonstration(COMMITTED / f"{name}.csv")) == []


@pytest.mark.parametrize("name", committed_names("scoop"))
def test_each_scoop_dips_into_the_plate_and_lifts_level(name):
    assert scoop_failures(cmaplan.load_demonstration(COMMITTED / f"{name}.csv")) == []


def test_the_checks_reject_a_spilling_pour_and_a_low_scoop():
    pour = cmaplan.load_demonstration(COMMITTED / "pour_combined.csv")
    outward = pour.positions[0] * np.array([1.0, 1.0, 0.0])
    outward *= 0.03 / np.linalg.norm(outward)  # 3 cm back toward the start: the lip leaves the opening
    shifted = cmaplan.Demonstration.from_arrays(pour.t, pour.positions + outward, pour.quaternions)
    assert any("lip" in f for f in pour_failures(shifted))
    scoop = cmaplan.load_demonstration(COMMITTED / "scoop_turned.csv")
    lowered = cmaplan.Demonstration.from_arrays(scoop.t, scoop.positions - [0, 0, 0.01], scoop.quaternions)
    assert any("high" in f for f in scoop_failures(lowered))


def test_the_generator_asserts_its_checks(variants):
    variant = next(v for v in variants.VARIANTS if v.name == "pour_turned")
    t, p, q = variant.generate(variants.DEFAULT_SEED)
    variants.check_pour(variant, t, p, q)
    with pytest.raises(AssertionError, match="lip leaves"):
        variants.check_pour(variant, t, p * [1.3, 1.3, 1.0], q)
    scoop = next(v for v in variants.VARIANTS if v.task == "scoop")
    t, p, q = scoop.generate(variants.DEFAULT_SEED)
    with pytest.raises(AssertionError, match="lowest point"):
        variants.check_scoop(scoop, t, p + [0, 0, 0.02], q)


def test_a_turned_keyframe_is_the_same_pose_turned_about_z():
    demos = load_script("make_demonstrations")
    key = demos.Keyframe(0.0, (0.1, 0.2, 0.3), 40.0, (np.sqrt(0.5), -np.sqrt(0.5), 0.0), heading_deg=10.0)
    turned = key.turned(75.0)
    rz = demos.quat_about_axis((0.0, 0.0, 1.0), np.radians(75.0))
    assert np.allclose(turned.quaternion(), demos.quat_multiply(rz, key.quaternion()))
    c, s = np.cos(np.radians(75.0)), np.sin(np.radians(75.0))
    assert np.allclose(turned.position, [c * 0.1 - s * 0.2, s * 0.1 + c * 0.2, 0.3])
    with pytest.raises(ValueError, match="horizontal"):
        demos.Keyframe(0.0, (0.0, 0.0, 0.0), 10.0, (0.0, 0.6, 0.8))


def test_the_shipped_demonstrations_are_what_their_script_writes(tmp_path):
    demos = load_script("make_demonstrations")
    for path in demos.write_demonstrations(tmp_path):
        shipped = REPO_ROOT / "python" / "cmaplan" / "data" / path.name
        assert path.read_bytes() == shipped.read_bytes(), path.name
