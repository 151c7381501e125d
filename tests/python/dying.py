"""Task functions for the executor tests whose worker process dies: wrappers around a real function
that count their attempts in a folder and die at chosen items (SIGKILL of their own process), or
tell their pid to the test, which kills them mid-task.

They are picklable objects, imported by the workers of a local pool (which start with the test's
``sys.path``); the Ray tests ship this module by value. The wrapped function is named by its dotted
path and imported in the worker, so that a test may replace the benchmark's ``execute_run`` by one of
them.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable


def _resolve(function):
    """A function, or one named ``"module:name"``, imported here."""
    if callable(function):
        return function
    module, _, attribute = function.partition(":")
    return getattr(importlib.import_module(module), attribute)


def item_key(item) -> str:
    """A run's key, a plan job's scene file, or the item itself."""
    for name in ("key", "scene_file"):
        if hasattr(item, name):
            return getattr(item, name)
    return str(item)


def attempts(folder: str | os.PathLike, key: str) -> int:
    """How many times a task of ``key`` started."""
    path = Path(folder) / f"{_digest(key)}.attempts"
    return len(path.read_text().splitlines()) if path.exists() else 0


def pid_file(folder: str | os.PathLike, key: str) -> Path:
    """Where a :class:`Dying` task that announces itself writes its pid."""
    return Path(folder) / f"{_digest(key)}.pid"


def _digest(key: str) -> str:
    return hashlib.sha256(key.encode()).hexdigest()[:16]


def _count_attempt(folder: str, key: str) -> int:
    with open(Path(folder) / f"{_digest(key)}.attempts", "a") as f:
        f.write(f"{os.getpid()}\n")
    return attempts(folder, key)


@dataclass(frozen=True)
class Dying:
    """Runs ``function`` (or the one named ``"module:name"``), but its worker dies: by its own SIGKILL
    on the first attempt at an item of ``once`` and on every attempt at an item of ``always``; killed
    by the test on the first attempt at an item of ``announce``, which writes its pid to
    :func:`pid_file` and waits ``pause`` seconds for the kill (:func:`kill_when_announced`)."""

    function: Callable | str
    folder: str
    once: tuple[str, ...] = ()
    always: tuple[str, ...] = ()
    announce: tuple[str, ...] = ()
    pause: float = 60.0

    def __call__(self, item):
        key = item_key(item)
        attempt = _count_attempt(self.folder, key)
        if key in self.always or (key in self.once and attempt == 1):
            os.kill(os.getpid(), signal.SIGKILL)
        if key in self.announce and attempt == 1:
            path = pid_file(self.folder, key)
            path.with_suffix(".tmp").write_text(str(os.getpid()))
            path.with_suffix(".tmp").rename(path)
            time.sleep(self.pause)
            raise AssertionError(f"the task of {key} was not killed within {self.pause} s")
        return _resolve(self.function)(item)


def kill_when_announced(folder: str | os.PathLike, key: str, timeout: float = 120.0) -> int:
    """Wait for the task of ``key`` to write its pid, SIGKILL that process, and return the pid."""
    path = pid_file(folder, key)
    deadline = time.monotonic() + timeout
    while not path.exists():
        if time.monotonic() > deadline:
            raise TimeoutError(f"no task of {key} announced its pid within {timeout} s")
        time.sleep(0.02)
    pid = int(path.read_text())
    os.kill(pid, signal.SIGKILL)  # the task waits for it: the process is there
    return pid


def negate(x: int) -> int:
    """A cheap task function."""
    return -x
