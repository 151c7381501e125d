#!/usr/bin/env python3
"""Generate the shipped synthetic demonstrations in python/cmaplan/data/.

Each demonstration is a time-stamped sequence of tool poses built from a few keyframes (time,
position, tilt about a horizontal axis of the demonstration frame, its y axis for the shipped ones,
and a heading about z, zero for the shipped ones). Between consecutive keyframes the position
follows a minimum-jerk profile, s(u) = 10 u^3 - 15 u^4 + 6 u^5 (Flash & Hogan 1985), and the
orientation is slerped with the same s, so every segment starts and ends at rest. On top of that
come the imperfections of a recording: time stamps at a nominal rate with jitter, and a little
low-pass filtered noise on position and orientation. All random choices come from --seed.

Frames (also in python/cmaplan/data/README.md):
  pour  - origin at the centre of the bowl's base on the table top, z up, x horizontal from the
          cup's start toward the bowl, y = z cross x. Tool frame: the centre of the cup's opening,
          z along the cup's axis out of the opening, identity when the cup stands upright. The cup
          (10 cm tall) starts on the table 40 cm from the bowl, is lifted, carried to the bowl's
          rim, tilted slowly about +y (opening toward the bowl) to 125 degrees over the bowl's near
          side, held while pouring, and ends inverted-ish (150 degrees) 5.5 cm before the bowl's
          axis, 23 cm above its base.
  scoop - origin at the centre of the plate on the table top, z up, x the drag direction. Tool
          frame: the centre of the scoop's head, x along the handle toward the tip, z the head's
          normal, identity when the scoop is level. The scoop is lowered into the plate tip down,
          dragged 12 cm along x, curled up and lifted level to 25 cm above the table.

Usage: python scripts/make_demonstrations.py [--out-dir DIR] [--seed S]

The machinery (Keyframe, generate, write_csv) is imported by scripts/make_demonstration_variants.py.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[1]
HEADER = "t,x,y,z,qx,qy,qz,qw"
Y_AXIS = (0.0, 1.0, 0.0)


@dataclass(frozen=True)
class Keyframe:
    """A tool pose at a time: orientation R = R_axis(tilt) Rz(heading), the tool's heading about the
    vertical first, then a tilt about a horizontal axis of the demonstration frame."""

    t: float  # [s]
    position: tuple[float, float, float]  # [m]
    tilt_deg: float  # rotation about tilt_axis [deg]
    tilt_axis: tuple[float, float, float] = Y_AXIS  # a horizontal unit vector of the frame
    heading_deg: float = 0.0  # rotation about the frame's +z axis, before the tilt [deg]

    def __post_init__(self) -> None:
        axis = np.asarray(self.tilt_axis, dtype=float)
        if abs(axis[2]) > 1e-12 or abs(np.linalg.norm(axis) - 1.0) > 1e-9:
            raise ValueError(f"tilt_axis must be a horizontal unit vector, got {self.tilt_axis}")

    def quaternion(self) -> np.ndarray:
        """The orientation as a quaternion (x, y, z, w)."""
        q = quat_about_axis(self.tilt_axis, np.radians(self.tilt_deg))
        if self.heading_deg == 0.0:
            return q
        return quat_multiply(q, quat_about_axis((0.0, 0.0, 1.0), np.radians(self.heading_deg)))

    def turned(self, azimuth_deg: float) -> Keyframe:
        """The pose turned by `azimuth_deg` about the frame's z axis (the same motion recorded in a frame
        turned by -azimuth): position and tilt axis turned about the vertical, heading increased."""
        c, s = np.cos(np.radians(azimuth_deg)), np.sin(np.radians(azimuth_deg))
        x, y, z = self.position
        ax, ay, _ = self.tilt_axis
        return replace(
            self,
            position=(c * x - s * y, s * x + c * y, z),
            tilt_axis=(c * ax - s * ay, s * ax + c * ay, 0.0),
            heading_deg=self.heading_deg + azimuth_deg,
        )

    def shifted(self, dt: float) -> Keyframe:
        return replace(self, t=self.t + dt)


# Cup rim centre; bowl of radius 8 cm at the origin. The pour is slow and from the bowl's near side:
# content leaves a tilted cup with some forward speed, so a mouth over the near side puts the stream
# into the middle of the bowl. At 120 degrees the cup's lip (its lowest rim point, on the side away
# from the bowl once the cup is past 90 degrees) is 13 cm above the bowl's rim but 8.75 cm from its
# axis, just outside the rim; scripts/make_demonstration_variants.py keeps the lip over the opening.
POUR = [
    Keyframe(0.00, (-0.400, 0.000, 0.100), 0.0),  # standing on the table, grasped
    Keyframe(0.35, (-0.400, 0.000, 0.100), 0.0),  # reaction time before moving
    Keyframe(1.25, (-0.380, 0.010, 0.240), 0.0),  # lift
    Keyframe(2.35, (-0.140, 0.004, 0.260), 8.0),  # carry toward the bowl, slight anticipatory tilt
    Keyframe(3.05, (-0.090, 0.000, 0.240), 60.0),  # reach the rim, tilting
    Keyframe(4.25, (-0.070, 0.000, 0.230), 120.0),  # tilt slowly over the near side: the content runs out
    Keyframe(5.05, (-0.066, 0.000, 0.226), 125.0),  # hold while the content pours out
    Keyframe(5.75, (-0.055, 0.000, 0.230), 150.0),  # end inverted-ish over the near side of the bowl
    Keyframe(6.00, (-0.055, 0.000, 0.230), 150.0),  # settle
]

# Scoop head centre; plate surface about 1.5 cm above the table. Positive tilt is tip down.
SCOOP = [
    Keyframe(0.00, (-0.220, 0.000, 0.160), 0.0),  # held level beside the plate
    Keyframe(0.30, (-0.220, 0.000, 0.160), 0.0),  # reaction time
    Keyframe(1.30, (-0.080, 0.005, 0.070), 15.0),  # approach, tip lowering
    Keyframe(2.00, (-0.060, 0.000, 0.022), 25.0),  # dip into the plate
    Keyframe(3.10, (0.060, -0.004, 0.020), 5.0),  # drag 12 cm
    Keyframe(3.60, (0.075, 0.000, 0.040), -15.0),  # curl up to keep the food
    Keyframe(4.50, (0.080, 0.000, 0.170), 0.0),  # lift level
    Keyframe(5.30, (0.100, 0.000, 0.250), 0.0),  # carry the beans up, 25 cm above the table
    Keyframe(5.55, (0.100, 0.000, 0.250), 0.0),  # settle
]

DEMONSTRATIONS = {
    "pour": (POUR, 120.0),  # keyframes, nominal sample rate [Hz]
    "scoop": (SCOOP, 150.0),
}


def min_jerk(u: np.ndarray) -> np.ndarray:
    return u**3 * (10.0 - 15.0 * u + 6.0 * u**2)


def quat_about_axis(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of a rotation by `angle` [rad] about the unit vector `axis`."""
    return np.append(np.asarray(axis, dtype=float) * np.sin(angle / 2), np.cos(angle / 2))


def quat_about_y(angle: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of a rotation by `angle` [rad] about +y."""
    return quat_about_axis(Y_AXIS, angle)


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions in (x, y, z, w) order, row-wise for (n, 4) arrays."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quat_from_rotvec(v: np.ndarray) -> np.ndarray:
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    safe = np.where(angle > 1e-12, angle, 1.0)
    return np.concatenate([v / safe * np.sin(angle / 2), np.cos(angle / 2)], axis=-1)


def slerp(q0: np.ndarray, q1: np.ndarray, s: np.ndarray) -> np.ndarray:
    dot = float(np.dot(q0, q1))
    if dot < 0:
        q1, dot = -q1, -dot
    theta = np.arccos(min(1.0, dot))
    if theta < 1e-9:
        return np.repeat(q0[None, :], len(s), axis=0)
    w0 = np.sin((1 - s) * theta) / np.sin(theta)
    w1 = np.sin(s * theta) / np.sin(theta)
    return w0[:, None] * q0 + w1[:, None] * q1


def sample_times(duration: float, rate: float, rng: np.random.Generator, jitter: float = 0.08) -> np.ndarray:
    """Time stamps at a nominal rate with a relative jitter per interval (standard deviation `jitter`,
    clipped to +-30 %), spanning [0, duration]."""
    dt = 1.0 / rate
    steps = dt * np.clip(1.0 + jitter * rng.standard_normal(int(duration * rate * 1.5) + 10), 0.7, 1.3)
    t = np.concatenate([[0.0], np.cumsum(steps)])
    t = t[t < duration - 0.5 * dt]  # no sliver of an interval before the last stamp
    return np.append(t, duration)


def smooth_noise(n: int, std: float, rng: np.random.Generator, width: int = 15) -> np.ndarray:
    """(n, 3) Gaussian noise low-passed by a moving average of `width` samples, rescaled to `std`."""
    raw = rng.standard_normal((n + width, 3))
    kernel = np.ones(width) / width
    smooth = np.stack([np.convolve(raw[:, k], kernel, mode="valid")[:n] for k in range(3)], axis=1)
    return smooth / smooth.std(axis=0, keepdims=True) * std


def generate(
    keyframes: list[Keyframe],
    rate: float,
    rng: np.random.Generator,
    position_noise: float = 0.0006,
    orientation_noise_deg: float = 0.4,
    jitter: float = 0.08,
) -> tuple[np.ndarray, ...]:
    """Sample times (n,), positions (n, 3) and quaternions (n, 4, x, y, z, w) of a recording through
    the keyframes at a nominal `rate` [Hz], with low-pass noise of the given standard deviations [m],
    [deg] (defaults: the shipped demonstrations' 0.6 mm and 0.4 degrees)."""
    times = np.array([k.t for k in keyframes])
    if np.any(np.diff(times) <= 0):
        raise ValueError("keyframe times must be strictly increasing")
    positions = np.array([k.position for k in keyframes])
    quats = np.array([k.quaternion() for k in keyframes])
    t = sample_times(times[-1], rate, rng, jitter)
    seg = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(keyframes) - 2)
    u = (t - times[seg]) / (times[seg + 1] - times[seg])
    s = min_jerk(np.clip(u, 0.0, 1.0))
    p = positions[seg] + s[:, None] * (positions[seg + 1] - positions[seg])
    q = np.empty((len(t), 4))
    for k in range(len(keyframes) - 1):
        rows = seg == k
        q[rows] = slerp(quats[k], quats[k + 1], s[rows])
    # Hand tremor and tracking noise.
    p = p + smooth_noise(len(t), position_noise, rng)
    q = quat_multiply(quat_from_rotvec(smooth_noise(len(t), np.radians(orientation_noise_deg), rng)), q)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return t, p, q


def write_csv(path: Path, t: np.ndarray, p: np.ndarray, q: np.ndarray) -> None:
    lines = [HEADER]
    for ti, pi, qi in zip(t, p, q):
        lines.append(f"{ti:.6f}," + ",".join(f"{v:.6f}" for v in pi) + "," + ",".join(f"{v:.9f}" for v in qi))
    path.write_text("\n".join(lines) + "\n")


def describe(path: Path, t: np.ndarray) -> str:
    return f"{path}: {len(t)} samples over {t[-1]:.2f} s ({(len(t) - 1) / t[-1]:.0f} Hz)"


def write_demonstrations(out_dir: Path, seed: int = 2021) -> list[Path]:
    """Write the shipped demonstrations (<name>_demo.csv) into `out_dir`; returns their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for offset, (name, (keyframes, rate)) in enumerate(DEMONSTRATIONS.items()):
        rng = np.random.default_rng(seed + offset)
        t, p, q = generate(keyframes, rate, rng)
        path = out_dir / f"{name}_demo.csv"
        write_csv(path, t, p, q)
        print(describe(path, t))
        paths.append(path)
    return paths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out-dir", type=Path, default=REPO_ROOT / "python" / "cmaplan" / "data")
    parser.add_argument("--seed", type=int, default=2021)
    args = parser.parse_args()
    write_demonstrations(args.out_dir, args.seed)


if __name__ == "__main__":
    main()
