"""Writing result files atomically: a reader (or an interrupted run) never sees half a file; a lock
that keeps a second writer out of a file another process is writing."""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import socket
import tempfile
from collections.abc import Iterator
from pathlib import Path


def write_atomically(path: str | os.PathLike, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder, flushed to disk, then
    moved onto ``path`` in one step. Creates the folder; the file is readable by everyone (0644)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode("utf-8") if isinstance(data, str) else data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)  # mkstemp's file is private to its owner; results are to be read
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return path


def write_json_atomically(path: str | os.PathLike, data) -> Path:
    """``data`` as indented JSON, written atomically."""
    return write_atomically(path, json.dumps(data, indent=2) + "\n")


class LockedError(OSError):
    """A file another process holds the lock of: the message names its pid and host."""


@contextlib.contextmanager
def exclusive_lock(path: str | os.PathLike, what: str) -> Iterator[None]:
    """Hold ``<path>.lock`` while the block runs, or raise LockedError naming the process that holds it.

    The lock is the operating system's (``flock``): it ends with the process that holds it, so a
    killed writer leaves no stale lock. The file keeps the holder's pid and host, for the message.
    """
    lock = Path(f"{path}.lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 200).decode("utf-8", "replace").strip() or "another process"
            raise LockedError(f"{path}: {what} ({holder} holds {lock}): wait for it to end") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"pid {os.getpid()} on {socket.gethostname()}\n".encode())
        yield
    finally:
        os.close(fd)  # releases the lock
