#!/usr/bin/env python3
"""Generate variants of the synthetic demonstrations in bench/variants/, to evaluate the planner on
demonstrations other than the shipped ones.

Each variant is a named combination of a few knobs applied to the keyframe model of
scripts/make_demonstrations.py (whose machinery this script imports: minimum-jerk segments, slerp,
jittered time stamps, low-pass noise):

  azimuth     the whole demonstration recorded in a frame turned about z: positions, tilt axis and
              the tool's heading turned about the target's axis, so the approach is not along x
  start z     the tool's starting height (pour: the cup held above its final height instead of
              standing on the table; scoop: lower or higher than the shipped 0.16 m)
  duration    the keyframe times scaled (0.6x - 1.8x); rate the nominal sample rate (50 - 250 Hz,
              time stamps jittered as shipped)
  tilt        pour: the largest tilt (120 - 160 degrees), about the horizontal axis perpendicular to
              the approach (as shipped) or, "sideways", about the approach axis itself, the cup
              ending beside the bowl's near side, offset laterally so that its lip is over the bowl
  pause       an extra hold after one of the keyframes
  noise       the standard deviations of the low-pass noise (0.2 - 1.5 mm, 0.2 - 1 degree)

All random choices (time jitter, noise) come from --seed, per variant. Every variant is checked
numerically before it is written (see check_pour, check_scoop): a pour keeps the cup's lip (the
lowest point of its rim) inside the bowl's opening and above its rim whenever the cup's axis leans
more than 45 degrees, and ends over the bowl's near side; a scoop's floor dips to the plate and
ends level at least 25 cm above the table.

Besides a CSV per variant (<name>.csv) the script writes a task file per variant (<name>.yaml),
the shipped task file (python/cmaplan/tasks/pour.yaml or scoop.yaml) with only its name and
demonstration changed and a header comment naming the variant, and a README.md with the table of
variants.

Usage: python scripts/make_demonstration_variants.py [--out-dir DIR] [--seed S]
"""

from __future__ import annotations

import argparse
import importlib.util
import re
import sys
import zlib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np


def _sibling(name: str):
    """The module scripts/<name>.py (also when this script is itself loaded from its file)."""
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().with_name(f"{name}.py"))
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # before running it: dataclasses look their module up
        spec.loader.exec_module(module)
    return sys.modules[name]


demos = _sibling("make_demonstrations")
Keyframe = demos.Keyframe

REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT_DIR = REPO_ROOT / "bench" / "variants"
DEFAULT_SEED = 2021
TASKS_DIR = REPO_ROOT / "python" / "cmaplan" / "tasks"

# Geometry (python/cmaplan/tasks/*.yaml, python/cmaplan/data/README.md).
CUP_RIM_RADIUS = 0.035  # tool frame: the rim centre, z the cup's axis out of the opening
BOWL_RADIUS = 0.08  # at the origin
BOWL_WALL = 0.005
BOWL_RIM_HEIGHT = 0.07
POUR_TILT = 45.0  # [deg] beyond this lean the content may leave the cup
LIP_RADIUS = 0.064  # where the lip is kept from the bowl's axis while the cup pours
SIDEWAYS_LIP_AZIMUTH = 55.0  # [deg] sideways: the lip's direction from the bowl's axis, from -x toward +y
SCOOP_REACH = 0.03  # the scoop's floor dips at least this low (plate surface ~0.015)
SCOOP_FLOOR_LOWEST = 0.012  # and no lower (the shipped dip: 0.020)
SCOOP_END_HEIGHT = 0.25  # and ends at least this high, level
SCOOP_END_Z = 0.255  # the last keyframe's height: 5 mm of margin for the noise
LEVEL_DEG = 3.0  # "upright" or "level" within this, or four standard deviations of the noise

SHIPPED_RATE = {"pour": 120.0, "scoop": 150.0}
SHIPPED_START_Z = {"pour": 0.10, "scoop": 0.16}


# --------------------------------------------------------------------------------------------------
# Keyframes in the approach frame (x toward the target), before the variant's knobs.


def pour_keyframes(start_z: float, tilt_max_deg: float, sideways: bool) -> list[tuple[str, Keyframe]]:
    """The shipped pour's keyframes with a start height, a largest tilt and a tilt axis.

    The timing and the stages are the shipped ones (lift, carry, reach the rim tilting, tilt slowly,
    hold while pouring, end inverted-ish). Over the bowl the rim centre is placed so that the lip, the
    lowest point of the rim, stays LIP_RADIUS from the bowl's axis: on the near side (-x) when the cup
    tilts about +y, its mouth turning toward +x; beside the near side when it tilts about +x
    (sideways), its mouth turning toward -y, the cup offset toward +y.
    """
    axis = np.array([1.0, 0.0, 0.0]) if sideways else np.array([0.0, 1.0, 0.0])
    mouth = np.cross(axis, [0.0, 0.0, 1.0])  # the horizontal direction the cup's axis leans toward
    beta = np.radians(SIDEWAYS_LIP_AZIMUTH if sideways else 0.0)
    lip = LIP_RADIUS * np.array([-np.cos(beta), np.sin(beta), 0.0])

    def over_bowl(tilt_deg: float, z: float) -> tuple[float, float, float]:
        # The lip is r cos(tilt) along the mouth direction from the rim centre (tilt in (0, 180)).
        centre = lip - CUP_RIM_RADIUS * np.cos(np.radians(tilt_deg)) * mouth
        return (round(float(centre[0]), 4), round(float(centre[1]), 4), z)

    rim, pour = 0.4 * tilt_max_deg, 0.8 * tilt_max_deg  # shipped: 60, 120, 125 (hold), 150
    hold = pour + 5.0
    lift_z = 0.240 if start_z < 0.240 else start_z - 0.020  # held above: no lift, a small settle
    carry_y = round(0.5 * over_bowl(rim, 0.0)[1], 4) if sideways else 0.004
    start = (-0.400, 0.000, start_z)
    k = tuple(float(v) for v in axis)
    return [
        ("start", Keyframe(0.00, start, 0.0, k)),
        ("react", Keyframe(0.35, start, 0.0, k)),
        ("lift", Keyframe(1.25, (-0.380, 0.010, lift_z), 0.0, k)),
        ("carry", Keyframe(2.35, (-0.115, carry_y, 0.260), 8.0, k)),
        ("rim", Keyframe(3.05, over_bowl(rim, 0.240), rim, k)),
        ("pour", Keyframe(4.25, over_bowl(pour, 0.230), pour, k)),
        ("hold", Keyframe(5.05, over_bowl(hold, 0.226), hold, k)),
        ("end", Keyframe(5.75, over_bowl(tilt_max_deg, 0.230), tilt_max_deg, k)),
        ("settle", Keyframe(6.00, over_bowl(tilt_max_deg, 0.230), tilt_max_deg, k)),
    ]


def scoop_keyframes(start_z: float) -> list[tuple[str, Keyframe]]:
    """The shipped scoop's keyframes with a start height; the dip and drag as shipped, the lift to
    SCOOP_END_Z."""
    labels = ("start", "react", "approach", "dip", "drag", "curl", "lift", "carry", "settle")
    frames = list(demos.SCOOP)
    frames[0] = replace(frames[0], position=(*frames[0].position[:2], start_z))
    frames[1] = replace(frames[1], position=(*frames[1].position[:2], start_z))
    frames[-2] = replace(frames[-2], position=(*frames[-2].position[:2], SCOOP_END_Z))
    frames[-1] = replace(frames[-1], position=(*frames[-1].position[:2], SCOOP_END_Z))
    return list(zip(labels, frames))


# --------------------------------------------------------------------------------------------------
# Variants.


@dataclass(frozen=True)
class Variant:
    name: str  # the file stem: <name>.csv, <name>.yaml
    task: str  # "pour" or "scoop"
    summary: str
    azimuth_deg: float = 0.0  # the approach direction in the recording's frame (0: along +x)
    start_z: float | None = None  # the tool frame's starting height [m] (None: as shipped)
    duration_scale: float = 1.0
    rate: float | None = None  # nominal sample rate [Hz] (None: as shipped)
    tilt_max_deg: float = 150.0  # pour only
    sideways: bool = False  # pour only: tilt about the approach axis
    pause: tuple[str, float] | None = None  # (keyframe label, seconds): an extra hold after it
    position_noise: float = 0.0006  # [m]
    orientation_noise_deg: float = 0.4

    @property
    def start(self) -> float:
        return SHIPPED_START_Z[self.task] if self.start_z is None else self.start_z

    @property
    def level_deg(self) -> float:
        """The tilt [deg] still counted as upright or level, noise included."""
        return max(LEVEL_DEG, 4.0 * self.orientation_noise_deg)

    @property
    def sample_rate(self) -> float:
        return SHIPPED_RATE[self.task] if self.rate is None else self.rate

    def keyframes(self) -> list[Keyframe]:
        if self.task == "pour":
            labelled = pour_keyframes(self.start, self.tilt_max_deg, self.sideways)
        else:
            labelled = scoop_keyframes(self.start)
        frames = [replace(k, t=k.t * self.duration_scale) for _, k in labelled]
        if self.pause is not None:
            label, seconds = self.pause
            i = [name for name, _ in labelled].index(label)
            frames = frames[: i + 1] + [k.shifted(seconds) for k in frames[i:]]
        return [k.turned(self.azimuth_deg) for k in frames]

    def generate(self, seed: int) -> tuple[np.ndarray, ...]:
        rng = np.random.default_rng([seed, zlib.crc32(self.name.encode())])
        return demos.generate(
            self.keyframes(), self.sample_rate, rng, self.position_noise, self.orientation_noise_deg
        )


VARIANTS = (
    Variant("pour_turned", "pour", "approach from 60 degrees", azimuth_deg=60.0),
    Variant("pour_from_above", "pour", "cup held above its final height", start_z=0.35),
    Variant(
        "pour_quick",
        "pour",
        "fast, sparse and clean",
        duration_scale=0.6,
        rate=50.0,
        tilt_max_deg=140.0,
        position_noise=0.0002,
        orientation_noise_deg=0.2,
    ),
    Variant(
        "pour_slow_pause",
        "pour",
        "slow and dense, a hold after the lift",
        duration_scale=1.8,
        rate=250.0,
        tilt_max_deg=130.0,
        pause=("lift", 0.8),
    ),
    Variant(
        "pour_steep_noisy",
        "pour",
        "steepest tilt, most noise",
        rate=200.0,
        tilt_max_deg=160.0,
        position_noise=0.0015,
        orientation_noise_deg=1.0,
    ),
    Variant("pour_shallow", "pour", "least tilt", duration_scale=1.2, rate=80.0, tilt_max_deg=120.0),
    Variant("pour_sideways", "pour", "tilt about the approach axis, beside the bowl", sideways=True),
    Variant(
        "pour_sideways_turned",
        "pour",
        "sideways, approach from -100 degrees",
        azimuth_deg=-100.0,
        duration_scale=1.4,
        rate=150.0,
        sideways=True,
        tilt_max_deg=140.0,
    ),
    Variant(
        "pour_combined",
        "pour",
        "turned, from above, 100 Hz, 150 degrees, a hold, noisier",
        azimuth_deg=135.0,
        start_z=0.35,
        duration_scale=1.3,
        rate=100.0,
        tilt_max_deg=150.0,
        pause=("carry", 0.6),
        position_noise=0.001,
        orientation_noise_deg=0.7,
    ),
    Variant("scoop_turned", "scoop", "drag along -70 degrees", azimuth_deg=-70.0),
    Variant(
        "scoop_low_start", "scoop", "low start, fast, dense", start_z=0.10, duration_scale=0.7, rate=200.0
    ),
    Variant(
        "scoop_high_start",
        "scoop",
        "high start, slow, sparse, a hold before the dip, noisy",
        start_z=0.24,
        duration_scale=1.5,
        rate=60.0,
        pause=("approach", 0.6),
        position_noise=0.0012,
        orientation_noise_deg=0.8,
    ),
    Variant(
        "scoop_combined",
        "scoop",
        "turned, higher start, 100 Hz, a hold in the plate, clean",
        azimuth_deg=150.0,
        start_z=0.21,
        duration_scale=1.3,
        rate=100.0,
        pause=("dip", 0.4),
        position_noise=0.0003,
        orientation_noise_deg=0.3,
    ),
)


# --------------------------------------------------------------------------------------------------
# Checks.


def rotation_matrices(q: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotation matrices of (n, 4) quaternions (x, y, z, w)."""
    x, y, z, w = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1),
        ],
        axis=1,
    )


def tilt_deg(q: np.ndarray) -> np.ndarray:
    """The angle of the tool's z axis from the vertical [deg]."""
    return np.degrees(np.arccos(np.clip(rotation_matrices(q)[:, 2, 2], -1.0, 1.0)))


def cup_lip(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The lowest point of the cup's rim (circle of CUP_RIM_RADIUS about the tool frame's origin,
    normal to its z axis); undefined (nan) while the cup is upright."""
    axis = rotation_matrices(q)[:, :, 2]
    down = np.array([0.0, 0.0, -1.0]) - (-axis[:, 2:3]) * axis  # -z projected onto the rim's plane
    norm = np.linalg.norm(down, axis=1, keepdims=True)
    return p + CUP_RIM_RADIUS * down / np.where(norm > 1e-9, norm, np.nan)


def _heading(azimuth_deg: float) -> np.ndarray:
    a = np.radians(azimuth_deg)
    return np.array([np.cos(a), np.sin(a)])


def check_pour(variant: Variant, t: np.ndarray, p: np.ndarray, q: np.ndarray) -> dict:
    """Assert a successful pour in the variant's frame; returns a few measures for the README."""
    name, level = variant.name, variant.level_deg
    tilt = tilt_deg(q)
    tilted = tilt > POUR_TILT
    assert tilted.any(), f"{name}: the cup never tilts beyond {POUR_TILT} degrees"
    lip = cup_lip(p, q)[tilted]
    lip_radius = np.hypot(lip[:, 0], lip[:, 1])
    assert lip_radius.max() < BOWL_RADIUS - BOWL_WALL, (
        f"{name}: the lip leaves the bowl's opening while tilted ({lip_radius.max():.4f} m from its axis)"
    )
    assert lip[:, 2].min() > BOWL_RIM_HEIGHT, f"{name}: the lip dips below the bowl's rim while tilted"
    assert tilt[0] < level, f"{name}: the cup does not start upright"
    start = np.array([-0.4 * _heading(variant.azimuth_deg)[0], -0.4 * _heading(variant.azimuth_deg)[1]])
    assert np.allclose(p[0], [*start, variant.start], atol=0.005), f"{name}: starts at {p[0]}"
    assert abs(tilt.max() - variant.tilt_max_deg) < level, f"{name}: largest tilt {tilt.max():.1f}"
    assert abs(tilt[-1] - variant.tilt_max_deg) < level, f"{name}: ends tilted {tilt[-1]:.1f}"
    approach = _heading(variant.azimuth_deg)
    end = p[-1]
    assert np.hypot(*end[:2]) < BOWL_RADIUS - BOWL_WALL, f"{name}: the rim centre ends outside the opening"
    assert end[:2] @ approach < -0.02, f"{name}: the rim centre does not end over the bowl's near side"
    assert abs(end[2] - 0.23) < 0.01, f"{name}: ends at height {end[2]:.3f}"
    mouth = rotation_matrices(q[-1:])[0, :2, 2]
    mouth /= np.linalg.norm(mouth)
    lateral = end[:2] @ np.array([-approach[1], approach[0]])
    if variant.sideways:
        assert abs(mouth @ approach) < 0.1, f"{name}: the cup does not tilt about the approach axis"
        assert abs(lateral) > 0.01, f"{name}: the cup does not end beside the bowl"
        assert (mouth @ np.array([-approach[1], approach[0]])) * lateral < 0, f"{name}: mouth not inward"
    else:
        assert mouth @ approach > 0.99, f"{name}: the cup does not tilt toward the bowl"
    return {"lip radius": lip_radius.max(), "lip height": lip[:, 2].min()}


def check_scoop(variant: Variant, t: np.ndarray, p: np.ndarray, q: np.ndarray) -> dict:
    """Assert a scoop that dips into the plate along its heading and lifts level; returns measures."""
    name, level = variant.name, variant.level_deg
    z = p[:, 2]
    assert SCOOP_FLOOR_LOWEST <= z.min() <= SCOOP_REACH, f"{name}: the floor's lowest point is {z.min():.4f}"
    assert z[-1] >= SCOOP_END_HEIGHT, f"{name}: ends {z[-1]:.4f} m high"
    tilt = tilt_deg(q)
    assert tilt[0] < level and tilt[-1] < level, f"{name}: does not start and end level"
    assert abs(z[0] - variant.start) < 0.005, f"{name}: starts at height {z[0]:.3f}"
    low = np.flatnonzero(z <= SCOOP_REACH)
    drag = p[low[-1], :2] - p[low[0], :2]
    heading = _heading(variant.azimuth_deg)
    assert np.linalg.norm(drag) > 0.08, f"{name}: drags only {np.linalg.norm(drag):.3f} m"
    assert drag @ heading > 0.98 * np.linalg.norm(drag), f"{name}: does not drag along its heading"
    tool_x = rotation_matrices(q[low])[:, :2, 0]
    tool_x /= np.linalg.norm(tool_x, axis=1, keepdims=True)
    assert (tool_x @ heading).min() > 0.98, f"{name}: the scoop does not point along the drag"
    return {"lowest": z.min(), "end": z[-1]}


# --------------------------------------------------------------------------------------------------
# Files.


def task_text(variant: Variant) -> str:
    """The shipped task file with the variant's name and demonstration, and a header naming it."""
    text = (TASKS_DIR / f"{variant.task}.yaml").read_text()
    for key, value in (("name", variant.name), ("demonstration", f"{variant.name}.csv")):
        text, count = re.subn(rf"^{key}: {variant.task}$", f"{key}: {value}", text, flags=re.MULTILINE)
        if count != 1:
            raise ValueError(f"python/cmaplan/tasks/{variant.task}.yaml: no line '{key}: {variant.task}'")
    header = (
        f"# Demonstration variant {variant.name}: {variant.summary} (see README.md).\n"
        "# Generated by scripts/make_demonstration_variants.py from python/cmaplan/tasks/"
        f"{variant.task}.yaml,\n# the same task but for its name and demonstration. Do not edit by hand.\n"
        "#\n"
    )
    return header + text


def _parameters(variant: Variant, t: np.ndarray) -> list[str]:
    pause = f"{variant.pause[1]:.1f} s after {variant.pause[0]}" if variant.pause else "-"
    if variant.task == "pour":
        tilt = f"{variant.tilt_max_deg:.0f} about {'x (sideways)' if variant.sideways else 'y'}"
    else:
        tilt = "as shipped"
    end = variant.keyframes()[-1].position
    return [
        f"`{variant.name}`",
        f"{variant.azimuth_deg:.0f}",
        f"{variant.start:.2f}",
        tilt,
        "(" + ", ".join(f"{v:.3f}" for v in end) + ")",
        f"{t[-1]:.2f} ({variant.duration_scale:.1f}x)",
        f"{variant.sample_rate:.0f}",
        pause,
        f"{variant.position_noise * 1000:.1f} mm, {variant.orientation_noise_deg:.1f} deg",
        str(len(t)),
        variant.summary,
    ]


README_HEAD = """\
# Demonstration variants

Variants of the shipped synthetic demonstrations (`python/cmaplan/data/`), to evaluate the planner on
demonstrations other than the shipped ones. Each variant has a demonstration (`<name>.csv`, the
loader's format) and a task file (`<name>.yaml`): the shipped task file (`python/cmaplan/tasks/pour.yaml`
or `scoop.yaml`) with only its `name` and `demonstration` changed, so a scene can name it
(`task: <path>/<name>.yaml`) in place of the shipped task. Everything here is generated: do not edit
by hand, regenerate with

    python scripts/make_demonstration_variants.py          # --out-dir bench/variants --seed {seed}

The keyframes, minimum-jerk segments, slerp, time-stamp jitter and low-pass noise are those of
`scripts/make_demonstrations.py`; all random choices come from `--seed`. Frames as in
`python/cmaplan/data/README.md`, with these knobs:

- **Azimuth**: the approach direction in the recording's frame, degrees from +x (the shipped
  demonstrations approach along +x): the whole demonstration is turned about the target's axis
  (positions, tilt axis and the tool's heading; the scoop drags along its turned heading). The target
  stays at the origin.
- **Start z**: the tool frame's starting height (shipped: pour 0.10, the cup standing on the table;
  scoop 0.16). The task files keep the shipped `start_height` and transition bounds.
- **Tilt** (pour): the largest tilt [deg] and its axis before the turn: y, across the approach (as
  shipped), or x, the approach axis itself ("sideways": the cup ends beside the bowl's near side,
  offset laterally, its mouth turned toward the bowl). **Ends at**: the tool frame's last keyframe
  position (noise-free), in the recording's frame.
- **Duration** [s] (scale of the shipped keyframe times), **rate** [Hz] (nominal, time stamps
  jittered), **pause** (an extra hold after a keyframe), **noise** (standard deviations of the
  low-pass noise in position and orientation).

Checked for every variant when it is generated, and by `tests/python/test_demonstration_variants.py`:
a pour keeps the cup's lip (the lowest point of its rim, radius 0.035 m about the tool frame's origin)
within {opening:.3f} m of the bowl's axis (its radius less its wall) and above its rim ({rim:.2f} m)
whenever the cup's axis leans more than {lean:.0f} degrees, and ends over the bowl's near side at the
largest tilt. Over the bowl the lip is kept {lip:.3f} m from its axis, so the rim centre ends nearer the
bowl's axis than in the shipped demonstration (whose lip passes outside the opening near the end of
the pour). A scoop's floor dips to z <= {reach:.2f} (the plate's surface is about 0.015 above the table)
along its heading and ends level at least {end:.2f} m high (its last keyframe at {end_z:.3f}).
"""


def readme_text(rows: dict[str, list[list[str]]], seed: int) -> str:
    text = README_HEAD.format(
        seed=seed,
        opening=BOWL_RADIUS - BOWL_WALL,
        rim=BOWL_RIM_HEIGHT,
        lean=POUR_TILT,
        lip=LIP_RADIUS,
        reach=SCOOP_REACH,
        end=SCOOP_END_HEIGHT,
        end_z=SCOOP_END_Z,
    )
    columns = ["Variant", "Azimuth", "Start z", "Tilt", "Ends at", "Duration", "Rate", "Pause", "Noise"]
    columns += ["Samples", "Summary"]
    for task, title in (("pour", "Pouring"), ("scoop", "Scooping")):
        text += f"\n## {title}\n\n| " + " | ".join(columns) + " |\n"
        text += "|" + "|".join("---" for _ in columns) + "|\n"
        text += "".join("| " + " | ".join(row) + " |\n" for row in rows[task])
    return text


def write_variants(
    out_dir: Path = DEFAULT_OUT_DIR, seed: int = DEFAULT_SEED, verbose: bool = True
) -> list[Path]:
    """Generate, check and write every variant (CSV and task file) and README.md into `out_dir`;
    returns the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    rows: dict[str, list[list[str]]] = {"pour": [], "scoop": []}
    for variant in VARIANTS:
        assert variant.name.startswith(f"{variant.task}_"), variant.name
        t, p, q = variant.generate(seed)
        (check_pour if variant.task == "pour" else check_scoop)(variant, t, p, q)
        csv = out_dir / f"{variant.name}.csv"
        demos.write_csv(csv, t, p, q)
        task = out_dir / f"{variant.name}.yaml"
        task.write_text(task_text(variant))
        paths += [csv, task]
        rows[variant.task].append(_parameters(variant, t))
        if verbose:
            print(demos.describe(csv, t))
    readme = out_dir / "README.md"
    readme.write_text(readme_text(rows, seed))
    return paths + [readme]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out-dir", type=Path, default=DEFAULT_OUT_DIR)
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    args = parser.parse_args()
    write_variants(args.out_dir, args.seed)


if __name__ == "__main__":
    main()
