"""What an executor costs apart from the work: its start (a Ray cluster started and connected, a pool's
workers spawned and cmaplan imported in them) and the time per task of tasks that do nothing.

The benchmark's and batch planning's tasks take seconds, so the cost per task matters when there are
many tasks on many CPUs: the driver takes every result and hands out the next task one at a time.
Printed per executor: the start [s], the wall time of ``--tasks`` empty tasks and the time per task
[ms] (the wall time over the tasks; on N CPUs a task's share of the driver's time).

    python bench/executor_overhead.py [--tasks 1000] [--workers 2] [--executors local ray]
"""

from __future__ import annotations

import argparse
import time

from cmaplan.executors import make_executor


def nothing(item: int) -> int:
    """An empty task: imports cmaplan's C++ module (once per worker, as a run does) and returns."""
    from cmaplan import _core  # noqa: F401

    return item


def measure(name: str, tasks: int, workers: int) -> tuple[float, float]:
    """The start [s] and the wall time of ``tasks`` empty tasks [s] on executor ``name``."""
    started = time.perf_counter()
    with make_executor(name, workers) as executor:
        for _ in executor.run(nothing, list(range(2 * workers))):  # the workers up, the module imported
            pass
        ready = time.perf_counter()
        results = dict(executor.run(nothing, list(range(tasks))))
        finished = time.perf_counter()
    assert results == {i: i for i in range(tasks)}
    return ready - started, finished - ready


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--executors", nargs="+", default=["local", "ray"])
    args = parser.parse_args()
    print(f"{'executor':<10} {'start [s]':>10} {'tasks':>6} {'wall [s]':>9} {'per task [ms]':>14}")
    for name in args.executors:
        start, wall = measure(name, args.tasks, args.workers)
        print(f"{name:<10} {start:>10.2f} {args.tasks:>6} {wall:>9.2f} {1000 * wall / args.tasks:>14.2f}")


if __name__ == "__main__":
    main()
