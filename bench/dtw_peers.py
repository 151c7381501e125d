#!/usr/bin/env python3
"""cmaplan's DTW against fastdtw and dtaidistance, in one process on the same random inputs.

Calls timed (milliseconds per call, median and mean over --samples calls cycling through a pool
of seeded random-walk pairs, x of n samples and y of round(ratio * n)):

  cmaplan.dtw(x, y, window=w)            exact, Sakoe-Chiba band |i - j| <= max(w, |n - m|)
  cmaplan.dtw(x, y)                      exact, full matrix
  cmaplan.fastdtw(x, y, radius=1)        FastDTW
  fastdtw.fastdtw(x, y, radius=1, dist=2)  its Cython fast path needs an integer p-norm
  dtaidistance.dtw_ndim.distance(x, y, use_c=True)               full, default inner distance
  dtaidistance.dtw_ndim.distance(x, y, window=w + 1, use_c=True) banded

Like with like: dtaidistance's default inner distance is the squared Euclidean one and it returns
sqrt(sum of squared point distances) along the path that minimises that sum, a different
quantity from the sum of Euclidean distances that cmaplan and fastdtw compute. Its
inner_dist="euclidean" computes the same quantity as cmaplan; the agreement check uses that, and
the table times both. Its window w' admits |i - j| <= w' - 1 for equal lengths (window=1 is the
Euclidean distance); for unequal lengths it spans the band between the two diagonals, so the
banded agreement is checked on equal-length pairs, where both definitions are the same band.

Usage: python bench/dtw_peers.py [--n 300] [--d 6] [--ratio 1.1] [--samples 300] [--seed 1]
fastdtw's compiled module is used when present (pip builds it from source when Cython is
installed: pip install cython setuptools wheel && pip install --no-binary fastdtw
--no-build-isolation fastdtw); otherwise its pure-Python fallback is timed and flagged.
"""

from __future__ import annotations

import argparse
import statistics
import time

import cmaplan
import numpy as np

try:
    import fastdtw as fastdtw_pkg
    from fastdtw import fastdtw as peer_fastdtw

    FASTDTW_COMPILED = hasattr(fastdtw_pkg, "_fastdtw") or "_fastdtw" in getattr(
        peer_fastdtw, "__module__", ""
    )
except ImportError:  # pragma: no cover - optional peer
    fastdtw_pkg = None
try:
    from dtaidistance import dtw_ndim
except ImportError:  # pragma: no cover - optional peer
    dtw_ndim = None


def random_walk(rng: np.random.Generator, n: int, d: int) -> np.ndarray:
    return np.cumsum(rng.normal(0.0, 0.1, size=(n, d)), axis=0)


def time_calls(fn, pairs, samples: int) -> tuple[float, float]:
    ms = []
    for k in range(samples):
        x, y = pairs[k % len(pairs)]
        start = time.perf_counter()
        fn(x, y)
        ms.append((time.perf_counter() - start) * 1e3)
    return statistics.median(ms), statistics.fmean(ms)


def band_cells(n: int, m: int, lo, hi) -> int:
    return int(sum(max(0, min(m - 1, hi(i)) - max(0, lo(i)) + 1) for i in range(n)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=300)
    parser.add_argument("--d", type=int, default=6)
    parser.add_argument("--ratio", type=float, default=1.1)
    parser.add_argument("--samples", type=int, default=300)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    n, d = args.n, args.d
    m = max(2, round(args.ratio * n))
    w = round(0.1 * n)
    rng = np.random.default_rng(args.seed)
    pairs = [(random_walk(rng, n, d), random_walk(rng, m, d)) for _ in range(min(args.samples, 32))]

    calls = {
        "cmaplan dtw banded": (lambda x, y: cmaplan.dtw(x, y, window=w), "cmaplan dtw banded"),
        "cmaplan dtw full": (lambda x, y: cmaplan.dtw(x, y), "cmaplan dtw full"),
        "cmaplan fastdtw r=1": (lambda x, y: cmaplan.fastdtw(x, y, 1), "cmaplan fastdtw r=1"),
    }
    if fastdtw_pkg is not None:
        label = "fastdtw r=1" + ("" if FASTDTW_COMPILED else " (pure Python)")
        calls[label] = (lambda x, y: peer_fastdtw(x, y, radius=1, dist=2), "cmaplan fastdtw r=1")
    if dtw_ndim is not None:
        calls["dtaidistance full"] = (lambda x, y: dtw_ndim.distance(x, y, use_c=True), "cmaplan dtw full")
        calls["dtaidistance full euclidean"] = (
            lambda x, y: dtw_ndim.distance(x, y, use_c=True, inner_dist="euclidean"),
            "cmaplan dtw full",
        )
        calls["dtaidistance banded"] = (
            lambda x, y: dtw_ndim.distance(x, y, window=w + 1, use_c=True),
            "cmaplan dtw banded",
        )
        calls["dtaidistance banded euclidean"] = (
            lambda x, y: dtw_ndim.distance(x, y, window=w + 1, use_c=True, inner_dist="euclidean"),
            "cmaplan dtw banded",
        )

    for fn, _ in calls.values():  # warm-up (imports, caches)
        fn(*pairs[0])
    results = {name: time_calls(fn, pairs, args.samples) for name, (fn, _) in calls.items()}

    print(
        f"n={n} m={m} d={d} window={w} (dtaidistance window={w + 1}) samples={args.samples} seed={args.seed}"
    )
    wide = max(w, abs(n - m))
    ours_cells = band_cells(n, m, lambda i: i - wide, lambda i: i + wide)
    peer_cells = band_cells(n, m, lambda i: i - max(0, n - m) - w, lambda i: i + max(0, m - n) + w)
    print(f"cells visited: full {n * m}, cmaplan band {ours_cells}, dtaidistance band {peer_cells}")
    print(f"{'call':34s} {'median ms':>10s} {'mean ms':>10s}  {'ratio to cmaplan counterpart':s}")
    for name, (_, counterpart) in calls.items():
        median, mean = results[name]
        ratio = median / results[counterpart][0]
        print(f"{name:34s} {median:10.4f} {mean:10.4f}  {ratio:6.2f}x  ({counterpart})")

    print("\nagreement of exact distances (sum of Euclidean point distances):")
    worst = 0.0
    equal_pairs = [(x, random_walk(rng, n, d)) for x, _ in pairs[:8]]
    for k, (x, y) in enumerate(pairs[:8]):
        ours = cmaplan.dtw(x, y)
        peers = {}
        if fastdtw_pkg is not None:
            peers["fastdtw.dtw"] = fastdtw_pkg.dtw(x, y, dist=2)[0]
        if dtw_ndim is not None:
            peers["dtaidistance"] = dtw_ndim.distance(x, y, use_c=True, inner_dist="euclidean")
        xe, ye = equal_pairs[k]
        banded = cmaplan.dtw(xe, ye, window=w)
        if dtw_ndim is not None:
            peers["dtaidistance banded (n=m)"] = dtw_ndim.distance(
                xe, ye, window=w + 1, use_c=True, inner_dist="euclidean"
            )
        rel = {
            name: abs(v - (banded if "banded" in name else ours)) / (banded if "banded" in name else ours)
            for name, v in peers.items()
        }
        worst = max([worst, *rel.values()])
        fast_ours = cmaplan.fastdtw(x, y, 1)
        fast_note = f"cmaplan {fast_ours / ours - 1:.2%}"
        if fastdtw_pkg is not None:
            fast_note += f", fastdtw {peer_fastdtw(x, y, radius=1, dist=2)[0] / ours - 1:.2%}"
        print(
            f"  pair {k}: cmaplan full {ours:.9f}, banded (n=m) {banded:.9f}; "
            + ", ".join(f"{name} rel. diff {r:.1e}" for name, r in rel.items())
            + f"; FastDTW r=1 excess over exact: {fast_note}"
        )
    verdict = "AGREE" if worst < 1e-9 else "DISAGREE"
    print(f"exact distances {verdict}: largest relative difference {worst:.2e}")


if __name__ == "__main__":
    main()
