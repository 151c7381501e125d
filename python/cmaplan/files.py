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
from typing import Any


@contextlib.contextmanager
def replacing(path: str | os.PathLike, suffix: str = ".tmp") -> Iterator[str]:
    """A temporary file in ``path``'s folder (created, with ``suffix``) to write ``path`` through: moved
    onto ``path`` in one step when the block ends, removed when it raises. Creates the folder; the file
    is readable by everyone (0644)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o644)  # mkstemp's file is private to its owner; results are to be read
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_atomically(path: str | os.PathLike, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder, flushed to disk, then
    moved onto ``path`` in one step (:func:`replacing`)."""
    with replacing(path) as tmp, open(tmp, "wb") as f:
        f.write(data.encode("utf-8") if isinstance(data, str) else data)
        f.flush()
        os.fsync(f.fileno())
    return Path(path)


def read_json_file(path: Path, kind: str, max_bytes: int) -> Any:
    """The JSON document in ``path``, a ``kind`` ("plan file", "recording") of at most ``max_bytes``.

    Raises FileNotFoundError when it does not exist, ValueError naming the path for a directory, a
    special file, a larger file or text that is not JSON."""
    if not path.exists():
        raise FileNotFoundError(f"{kind} not found: {path}")
    if path.is_dir():
        raise ValueError(f"{path}: expected a {kind}, found a directory")
    if not path.is_file():
        raise ValueError(f"{path}: expected a {kind}, found a special file (a device, a pipe or a socket)")
    size = path.stat().st_size
    if size > max_bytes:
        raise ValueError(f"{path}: expected a {kind} of at most {max_bytes} bytes, found {size}")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"{path}: not a JSON {kind} ({error})") from None
    except RecursionError:
        raise ValueError(f"{path}: not a JSON {kind} (nested too deeply to read)") from None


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
