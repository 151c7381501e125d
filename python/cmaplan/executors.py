"""Where independent tasks run: in this process, on worker processes of this machine, or on a Ray
cluster (https://docs.ray.io).

The benchmark (one run a task) and batch planning (one scene a task) hand an executor a function and
the items to apply it to, and take the results as they come, in any order. Every executor keeps the
same rules:

- The function and the items are sent to the workers by pickling: the function is one that the
  workers import from the installed cmaplan (or a ``functools.partial`` of one), and the C++ module
  is imported once per worker process, which then runs many tasks.
- A worker that dies while it runs a task (killed, out of memory, a crash in native code, a lost
  node) costs that task alone: the task is run once more, and when its worker dies again the
  executor yields a :class:`Lost` in place of its result. The other tasks go on.
- Ctrl-C (KeyboardInterrupt) in the driver stops the workers and propagates; no result of a task that
  did not finish is yielded. An exception the function raises propagates too (the benchmark's run
  function records its own errors instead of raising).

:func:`make_executor` builds one by name: ``local`` (the default: worker processes, or this process
for one worker) or ``ray`` (the optional extra: ``pip install 'cmaplan[ray]'``).
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import signal
import socket
from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Callable

#: The executors by name, the default first.
EXECUTORS = ("local", "ray")
#: How to install the Ray extra, as messages say it.
RAY_INSTALL = "pip install 'cmaplan[ray]' (from a source tree: pip install '.[ray]')"
#: Tasks kept submitted per CPU of a Ray cluster: enough to keep every CPU busy between two results,
#: few enough that Ctrl-C has little to cancel.
RAY_TASKS_PER_CPU = 2
#: [s] how long to wait for a Ray cluster's address to answer before calling it unreachable.
RAY_CONNECT_TIMEOUT = 10.0


@dataclass(frozen=True)
class Lost:
    """The outcome of a task whose worker died twice: ``message`` says how the second one ended."""

    message: str


class Executor:
    """Runs ``function(item)`` for every item; see the module docstring for the rules.

    Use it as a context manager (or call :meth:`close`) to release what it started.
    """

    #: the executor's name in :data:`EXECUTORS`
    name = ""

    def run(self, function: Callable[[Any], Any], items: Sequence) -> Iterator[tuple[int, Any]]:
        """``(index, result)`` for every item as it finishes, a :class:`Lost` as the result of an item
        whose worker died twice."""
        raise NotImplementedError

    def describe(self) -> str:
        """Where the tasks run, for a progress line ("2 worker processes")."""
        raise NotImplementedError

    def close(self) -> None:
        """Release what the executor started (a no-op unless it started something)."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def make_executor(name: str = "local", workers: int | None = None, address: str | None = None) -> Executor:
    """The executor called ``name`` (see :data:`EXECUTORS`).

    ``local``: ``workers`` processes (default: the machine's cores), this process for one; ``address``
    is refused. ``ray``: the Ray cluster at ``address`` (``host:port`` of its head, ``auto`` for the one
    ``ray start`` started on this machine, a ``ray://`` client address), all of its CPUs; or, when no
    address is given, a new cluster on this machine with ``workers`` CPUs (default: its cores).
    Bad settings are ValueErrors, a Ray that is not installed an ImportError saying how to install it,
    an unreachable cluster a ConnectionError.
    """
    if name not in EXECUTORS:
        raise ValueError(f"unknown executor {name!r}; expected one of: {', '.join(EXECUTORS)}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"expected workers >= 1, got {workers!r}")
    if name == "local":
        if address is not None:
            raise ValueError("an address is for the ray executor; the local executor runs on this machine")
        workers = workers or os.cpu_count() or 1
        return InProcess() if workers == 1 else ProcessPool(workers)
    if address is not None and workers is not None:
        raise ValueError(
            f"workers are the CPUs of a Ray cluster started here; the cluster at {address} has its own"
        )
    return RayCluster(address, workers)


# -- this process --------------------------------------------------------------------------------------


class InProcess(Executor):
    """Every task in this process, one after the other (a crash here ends the driver too)."""

    name = "local"

    def run(self, function, items):
        for index, item in enumerate(items):
            yield index, function(item)

    def describe(self) -> str:
        return "1 worker (this process)"


# -- worker processes of this machine ------------------------------------------------------------------


class ProcessPool(Executor):
    """Tasks on ``workers`` fresh processes of this machine (``concurrent.futures``, spawned: the
    driver's pybullet and OMPL state is not forked into them). Workers ignore Ctrl-C: the driver stops
    them, so that no half-done task is reported.

    When a worker dies the pool breaks and stops its other workers too, and which of the tasks that
    had started and not finished killed it is unknown: each of them is run again alone on a fresh
    worker, where a death is its own (a :class:`Lost`, the second death it was running at); the tasks
    that had not started go on on a new pool.
    """

    name = "local"

    def __init__(self, workers: int) -> None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"expected workers >= 1, got {workers!r}")
        self.workers = workers

    def describe(self) -> str:
        return f"{self.workers} worker processes"

    def run(self, function, items):
        todo = list(range(len(items)))
        suspects: deque[int] = deque()  # running when a worker died: each to run again, alone
        died_once: set[int] = set()
        while todo or suspects:
            if suspects:
                batch = [suspects.popleft()]
            else:
                batch, todo = todo, []
            finished, started, death = yield from self._run_pool(function, items, batch)
            if death is None:
                continue
            if not started and not finished:  # every time again: the workers cannot start
                raise RuntimeError(f"the worker processes died before running a task ({death})")
            for index in batch:
                if index in finished:
                    continue
                if index not in started:
                    todo.append(index)
                elif index not in died_once:
                    died_once.add(index)
                    suspects.append(index)
                else:
                    yield index, Lost(f"its worker process died twice ({death})")

    def _run_pool(self, function, items, batch: list[int]):
        """Run ``batch`` on a new pool; yields results, returns the indices finished and started, and
        how a worker died (None when none did)."""
        context = multiprocessing.get_context("spawn")
        notices = context.SimpleQueue()  # each worker puts the index of a task it starts
        pool = concurrent.futures.ProcessPoolExecutor(
            min(self.workers, len(batch)), mp_context=context, initializer=_start_worker, initargs=(notices,)
        )
        finished: set[int] = set()
        started: set[int] = set()
        broken = False
        try:
            futures = {pool.submit(_run_task, function, index, items[index]): index for index in batch}
            processes = list((pool._processes or {}).values())  # noqa: SLF001 - for their exit codes
            for future in concurrent.futures.as_completed(futures):
                _take_notices(notices, started)
                try:
                    result = future.result()
                except concurrent.futures.process.BrokenProcessPool:
                    broken = True
                    continue
                finished.add(futures[future])
                yield futures[future], result
        except BaseException:  # Ctrl-C, the consumer stopped, or the function raised
            _stop(pool)
            raise
        pool.shutdown()
        _take_notices(notices, started)
        notices.close()
        return finished, started, _death_of(processes) if broken else None


def _start_worker(notices) -> None:
    global _notices
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _notices = notices


_notices = None


def _run_task(function, index: int, item):
    """A task in a pool worker: says that it started before it runs."""
    _notices.put(index)
    return function(item)


def _take_notices(notices, started: set[int]) -> None:
    while not notices.empty():
        started.add(notices.get())


def _death_of(processes) -> str:
    """How a broken pool's worker died: the first exit code of its processes other than the SIGTERM
    with which the pool stops the others."""
    codes = [p.exitcode for p in processes if p.exitcode]
    first = next((c for c in codes if c != -signal.SIGTERM), codes[0] if codes else None)
    if first is None:
        return "a worker process ended abruptly"
    return f"signal {signal.Signals(-first).name}" if first < 0 else f"exit code {first}"


def _stop(pool) -> None:
    processes = list((pool._processes or {}).values())  # noqa: SLF001 - no public way to stop them
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()


# -- a Ray cluster -------------------------------------------------------------------------------------


def import_ray():
    """The ``ray`` module, or an ImportError that says how to install it."""
    try:
        import ray
    except ImportError:
        raise ImportError(f"the ray executor needs Ray, which is not installed: {RAY_INSTALL}") from None
    return ray


class RayCluster(Executor):
    """Tasks on a Ray cluster, one task an item, each on one CPU.

    Connects to the cluster at ``address`` (see :func:`make_executor`), or starts one on this machine
    with ``workers`` CPUs; a cluster it started (or a connection it opened) ends with :meth:`close`,
    and one that was already connected in this process is used as it is. Ray retries a task whose
    worker died once (``max_retries=1``); an exception the function raises is not retried.
    """

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None) -> None:
        ray = import_ray()
        self.address = address
        self._owned = not ray.is_initialized()
        if self._owned:
            if address is None:
                # Ray starts its workers at niceness 15; here they are the work, as the local pool's are.
                ray.init(
                    address="local",
                    num_cpus=workers,
                    include_dashboard=False,
                    log_to_driver=False,
                    _system_config={"worker_niceness": 0},
                )
            else:
                check_reachable(address)
                try:
                    ray.init(address=address, log_to_driver=False)
                except ConnectionError as error:
                    raise ConnectionError(
                        f"cannot connect to the Ray cluster at {address}: {error}"
                    ) from None
        self.cpus = max(1, int(ray.cluster_resources().get("CPU", 0)))
        self.window = RAY_TASKS_PER_CPU * self.cpus
        self._task = ray.remote(num_cpus=1, max_retries=1, retry_exceptions=False)(_apply)

    def describe(self) -> str:
        where = (
            "a Ray cluster on this machine" if self.address is None else f"the Ray cluster at {self.address}"
        )
        return f"{where} ({self.cpus} CPUs)"

    def close(self) -> None:
        import ray

        if self._owned and ray.is_initialized():
            ray.shutdown()
        self._owned = False

    def run(self, function, items):
        import ray
        from ray.exceptions import RayTaskError, TaskCancelledError

        function_ref = ray.put(function)
        pending: dict = {}  # object ref -> item index
        next_index = 0
        try:
            while pending or next_index < len(items):
                while next_index < len(items) and len(pending) < self.window:
                    pending[self._task.remote(function_ref, items[next_index])] = next_index
                    next_index += 1
                ready, _ = ray.wait(list(pending), num_returns=1)
                index = pending.pop(ready[0])
                try:
                    result = ray.get(ready[0])
                except RayTaskError as error:  # the function raised: as in this process
                    raise error.as_instanceof_cause() from None
                except TaskCancelledError:
                    raise
                except ray.exceptions.RayError as error:  # its worker or node died, twice
                    result = Lost(f"its Ray worker died twice ({type(error).__name__}: {_first_line(error)})")
                yield index, result
        except BaseException:
            # A cluster this executor started or connected to ends its tasks with the job, in close().
            # Cancelling them here as well can crash the driver: in Ray 2.x a cancel that meets a task's
            # completion fails a check in the core worker ("Tried to complete task that was not
            # pending", ray-project/ray#54798), so only a caller's own connection gets the cancels.
            if not self._owned:
                for ref in pending:
                    ray.cancel(ref)
            raise


def _apply(function, item):
    return function(item)


def _first_line(error: BaseException) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else ""


def check_reachable(address: str) -> None:
    """A ConnectionError unless something answers at a ``host:port`` cluster address (``auto`` and
    addresses without a port are left to Ray)."""
    target = address.split("://", 1)[-1]
    host, _, port = target.rpartition(":")
    if not host or not port.isdigit():
        return
    try:
        socket.create_connection((host, int(port)), timeout=RAY_CONNECT_TIMEOUT).close()
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise ConnectionError(
            f"cannot reach a Ray cluster at {address} ({reason}): start one with `ray start --head` "
            "and give the address it prints"
        ) from None
