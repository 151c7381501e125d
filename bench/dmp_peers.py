"""Peer benchmark: one Cartesian DMP rollout, cmaplan against movement_primitives, in one process.

Both learn the same smooth synthetic demonstration (minimum-jerk position with a lift, slerped
orientation tilting 100 degrees), are configured with the demonstration's own start and goal and
rolled out open loop without obstacles. Printed per rollout length: milliseconds per rollout (median
of the repeats), the ratio, and each one's largest position and orientation error against the
demonstration.

movement_primitives' ``CartesianDMP`` (Fabisch, DFKI; the Cython step functions when built) integrates
internally at ``int_dt`` (default 1 ms) between output steps, RK4 for the position; it is timed with its
default and with ``int_dt = dt`` (as many integration steps as cmaplan's semi-implicit Euler).

    python bench/dmp_peers.py [--steps 101 1000] [--repeats 30] [--peer-repeats 5] [--basis 50]
"""

from __future__ import annotations

import argparse
import statistics
import time

import cmaplan
import numpy as np


def quaternion_wxyz(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    t = np.trace(r)
    if t > 0:
        s = 2 * np.sqrt(t + 1)
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2 * np.sqrt(1 + r[i, i] - r[j, j] - r[k, k])
        q = np.empty(4)
        q[0] = (r[k, j] - r[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + k] = (r[k, i] + r[i, k]) / s
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q)


def rotation_from_wxyz(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def demonstration(samples: int, duration: float = 2.0):
    """Times (n,), poses (n, 4, 4) and states (n, 7) as [x y z qw qx qy qz]."""
    u = np.linspace(0.0, 1.0, samples)
    sigma = u**3 * (10 - 15 * u + 6 * u**2)
    p0, p1 = np.array([0.4, -0.2, 0.25]), np.array([0.6, 0.2, 0.35])
    positions = p0 + sigma[:, None] * (p1 - p0)
    positions[:, 2] += 0.12 * np.sin(np.pi * sigma)
    angle = np.radians(100.0)
    # slerp from identity to a 100 degree turn about x: the angle grows linearly in sigma
    quats = np.stack([np.cos(angle * sigma / 2), np.sin(angle * sigma / 2), 0 * sigma, 0 * sigma], axis=1)
    poses = np.tile(np.eye(4), (samples, 1, 1))
    poses[:, :3, 3] = positions
    poses[:, :3, :3] = [rotation_from_wxyz(q) for q in quats]
    return u * duration, poses, np.hstack([positions, quats])


def errors(positions: np.ndarray, rotations: np.ndarray, demo_poses: np.ndarray) -> tuple[float, float]:
    n = min(len(positions), len(demo_poses))
    position = float(np.max(np.linalg.norm(positions[:n] - demo_poses[:n, :3, 3], axis=1)))
    cos = [(np.trace(a.T @ b[:3, :3]) - 1) / 2 for a, b in zip(rotations[:n], demo_poses[:n])]
    return position, float(np.max(np.arccos(np.clip(cos, -1.0, 1.0))))


def median_ms(fn, repeats: int) -> float:
    fn()  # warm up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(1e3 * (time.perf_counter() - start))
    return statistics.median(times)


def run(samples: int, repeats: int, peer_repeats: int, basis: int) -> None:
    t, poses, states = demonstration(samples)
    duration = float(t[-1])
    dt = duration / (samples - 1)

    ours = cmaplan.CartesianDmp(cmaplan.DmpSettings(dt=dt, n_basis=basis))
    ours.imitate(t, poses)
    ours.configure(start=poses[0], goal=poses[-1])
    ms_ours = median_ms(ours.rollout, repeats)
    _, rolled = ours.rollout()
    err_ours = errors(rolled[:, :3, 3], rolled[:, :3, :3], poses)
    rows = [("cmaplan CartesianDmp (semi-implicit Euler, dt)", ms_ours, len(rolled), err_ours)]

    try:
        from movement_primitives.dmp import CartesianDMP
    except ImportError:
        print(f"steps={samples}: movement_primitives is not installed; only cmaplan: {ms_ours:.4f} ms")
        return
    for label, int_dt in (("int_dt=1 ms (default)", 0.001), ("int_dt=dt", dt)):
        peer = CartesianDMP(execution_time=duration, dt=dt, n_weights_per_dim=basis, int_dt=int_dt)
        peer.imitate(t, states)
        peer.configure(start_y=states[0], goal_y=states[-1])
        ms_peer = median_ms(peer.open_loop, peer_repeats)
        _, y = peer.open_loop()
        err_peer = errors(y[:, :3], np.array([rotation_from_wxyz(q) for q in y[:, 3:]]), poses)
        rows.append((f"movement_primitives CartesianDMP ({label})", ms_peer, len(y), err_peer))

    print(f"\n{samples} demonstration samples, dt = {dt * 1e3:.3f} ms, {basis} basis functions per dimension")
    print(
        f"{'implementation':52s} {'ms/rollout':>11s} {'points':>7s} {'x/cmaplan':>10s} "
        f"{'max pos err [m]':>16s} {'max rot err [rad]':>18s}"
    )
    for name, ms, points, (ep, eo) in rows:
        print(f"{name:52s} {ms:11.4f} {points:7d} {ms / ms_ours:10.1f} {ep:16.2e} {eo:18.2e}")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, nargs="+", default=[101, 1000], help="demonstration samples")
    parser.add_argument("--repeats", type=int, default=30, help="timed cmaplan rollouts")
    parser.add_argument("--peer-repeats", type=int, default=5, help="timed movement_primitives rollouts")
    parser.add_argument("--basis", type=int, default=50, help="basis functions per dimension (both)")
    args = parser.parse_args()
    for samples in args.steps:
        run(samples, args.repeats, args.peer_repeats, args.basis)


if __name__ == "__main__":
    main()
