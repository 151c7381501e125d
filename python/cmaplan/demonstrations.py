"""Loading and saving demonstrations (.csv and .npz) and the shipped synthetic demonstrations.

A demonstration is a time-stamped sequence of tool poses. Two file formats:

- CSV: header ``t,x,y,z,qx,qy,qz,qw``, one row per sample (read by the C++ loader).
- NPZ: arrays ``t`` (n,), ``positions`` (n, 3) and ``quaternions`` (n, 4) in x, y, z, w order.

Both pass the same checks (strictly increasing finite times, unit quaternions renormalised within
1e-3, at least 10 samples) and the limits of :mod:`cmaplan.limits` (duration, sampling rate, number
of samples, a tool that moves); a failure is a ValueError naming the file and the line (CSV) or
sample (NPZ).
"""

from __future__ import annotations

import os
import zipfile
from importlib import resources
from pathlib import Path

import numpy as np

from ._core import Demonstration, parse_demonstration_csv, save_demonstration_csv
from .limits import (
    MAX_COORDINATE,
    MAX_DEMONSTRATION_BYTES,
    MAX_DEMONSTRATION_SAMPLES,
    MAX_DEMONSTRATION_SECONDS,
    MIN_DEMONSTRATION_MOTION,
    MIN_DEMONSTRATION_SECONDS,
    MIN_SAMPLE_INTERVAL,
    real_array,
)

CSV_HEADER = "t,x,y,z,qx,qy,qz,qw"
NPZ_ARRAYS = ("t", "positions", "quaternions")
#: The shipped synthetic demonstrations: every ``cmaplan/data/<name>_demo.csv``.
SHIPPED = tuple(
    sorted(
        f.name[: -len("_demo.csv")]
        for f in resources.files("cmaplan").joinpath("data").iterdir()
        if f.name.endswith("_demo.csv")
    )
)


def demonstration_path(name: str) -> str:
    """Path of a shipped synthetic demonstration (``"pour"`` or ``"scoop"``).

    Parameters
    ----------
    name : str
        Name of the demonstration.

    Returns
    -------
    str
        Path of ``cmaplan/data/<name>_demo.csv`` inside the installed package.
    """
    if name not in SHIPPED:
        raise ValueError(f"unknown shipped demonstration {name!r}; expected one of: {', '.join(SHIPPED)}")
    path = resources.files("cmaplan") / "data" / f"{name}_demo.csv"
    if not path.is_file():
        raise FileNotFoundError(f"shipped demonstration {name!r} is missing from the installation: {path}")
    return str(path)


def load_demonstration(path: str | os.PathLike) -> Demonstration:
    """Read a demonstration from a .csv or .npz file.

    Parameters
    ----------
    path : str or PathLike
        A ``.csv`` file (header ``t,x,y,z,qx,qy,qz,qw``) or a ``.npz`` file holding exactly the
        arrays ``t`` (n,), ``positions`` (n, 3) and ``quaternions`` (n, 4), x, y, z, w order.

    Returns
    -------
    Demonstration
        Within the limits of :func:`check_demonstration`.

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    ValueError
        For an unknown extension, missing or unexpected arrays, or any failed check, naming the file.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".npz"):
        raise ValueError(f"{path}: expected a .csv or .npz demonstration, got extension {path.suffix!r}")
    if not path.exists():
        raise FileNotFoundError(f"demonstration file not found: {path}")
    if not path.is_file():
        raise ValueError(f"{path}: expected a demonstration file, got {_file_kind(path)}")
    size = path.stat().st_size
    if size > MAX_DEMONSTRATION_BYTES:
        raise ValueError(
            f"{path}: expected a demonstration file of at most {MAX_DEMONSTRATION_BYTES} bytes, got {size}"
        )
    demonstration = _load_csv(path) if suffix == ".csv" else _load_npz(path)
    check_demonstration(demonstration, str(path))
    return demonstration


def _file_kind(path: Path) -> str:
    return "a directory" if path.is_dir() else "a special file (a device, a pipe or a socket)"


def _printable(text: str) -> str:
    """``text`` with control characters escaped: a message quoting a binary file stays on one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _load_csv(path: Path) -> Demonstration:
    data = path.read_bytes()
    if data.startswith(b"\xef\xbb\xbf"):
        raise ValueError(
            f"{path}, line 1: the file starts with a UTF-8 byte order mark: expected the header "
            f"'{CSV_HEADER}' with nothing before it (save the file as UTF-8 without a BOM)"
        )
    try:
        if b"\0" in data:
            raise UnicodeDecodeError("utf-8", data, data.index(b"\0"), data.index(b"\0") + 1, "a NUL byte")
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ValueError(
            f"{path}: expected a CSV text file (UTF-8), found binary data at byte {error.start}"
        ) from None
    try:
        return parse_demonstration_csv(text, str(path))
    except ValueError as error:
        raise ValueError(_printable(str(error))) from None


def _load_npz(path: Path) -> Demonstration:
    if not zipfile.is_zipfile(path):
        raise ValueError(
            f"{path}: expected an NPZ file (a zip archive of NumPy arrays), found no zip archive"
        )
    try:
        with np.load(path, allow_pickle=False) as data:
            _check_npz_names(path, set(data.files))
            arrays = {a: _npz_array(path, data, a) for a in NPZ_ARRAYS}
    except (OSError, EOFError, zipfile.BadZipFile) as error:
        raise ValueError(f"{path}: not a readable NPZ file ({error})") from None
    try:
        return Demonstration.from_arrays(
            arrays["t"], arrays["positions"], arrays["quaternions"], source=str(path)
        )
    except ValueError as error:
        message = str(error)
        raise ValueError(message if message.startswith(str(path)) else f"{path}: {message}") from None


def _check_npz_names(path: Path, names: set) -> None:
    missing = [a for a in NPZ_ARRAYS if a not in names]
    extra = sorted(names - set(NPZ_ARRAYS))
    if missing or extra:
        raise ValueError(
            f"{path}: expected exactly the arrays {', '.join(NPZ_ARRAYS)}, "
            f"got {', '.join(sorted(names)) or 'none'}"
            + (f" (missing {', '.join(missing)})" if missing else "")
            + (f" (unexpected {', '.join(extra)})" if extra else "")
        )


def _npz_array(path: Path, data, name: str) -> np.ndarray:
    """One array of an NPZ file as floats; a ValueError naming the file and the array unless it holds
    real numbers (pickled objects are never loaded)."""
    try:
        array = data[name]
    except ValueError:
        raise ValueError(
            f"{path}: array {name!r} holds Python objects (pickled data, never loaded): expected numbers"
        ) from None
    return real_array(array, f"{path}: array {name!r}")


def check_demonstration(demonstration: Demonstration, source: str = "the demonstration") -> None:
    """A ValueError naming ``source`` unless the demonstration is within the documented limits
    (:mod:`cmaplan.limits`): its duration, its sampling rate, its number of samples, its positions,
    and a tool that moves."""
    t = np.asarray(demonstration.t)
    if len(t) > MAX_DEMONSTRATION_SAMPLES:
        raise ValueError(f"{source}: expected at most {MAX_DEMONSTRATION_SAMPLES} samples, got {len(t)}")
    duration = float(t[-1] - t[0])
    if not MIN_DEMONSTRATION_SECONDS <= duration <= MAX_DEMONSTRATION_SECONDS:
        raise ValueError(
            f"{source}: expected a duration of {MIN_DEMONSTRATION_SECONDS:g} s to "
            f"{MAX_DEMONSTRATION_SECONDS:g} s (first to last time stamp), got {duration:.6g} s"
        )
    steps = np.diff(t)
    shortest = int(np.argmin(steps))
    if steps[shortest] < MIN_SAMPLE_INTERVAL:
        raise ValueError(
            f"{source}: expected samples at least {MIN_SAMPLE_INTERVAL:g} s apart (at most "
            f"{1 / MIN_SAMPLE_INTERVAL:g} Hz), got {steps[shortest]:.3g} s between samples {shortest} and "
            f"{shortest + 1}"
        )
    positions = np.asarray(demonstration.positions)
    farthest = int(np.argmax(np.max(np.abs(positions), axis=1)))
    if np.max(np.abs(positions[farthest])) > MAX_COORDINATE:
        raise ValueError(
            f"{source}: expected positions within {MAX_COORDINATE:g} m of the target (the frame's origin), "
            f"got {positions[farthest].tolist()} at sample {farthest}"
        )
    _check_motion(np.asarray(demonstration.poses), source)


def _check_motion(poses: np.ndarray, source: str) -> None:
    distance = float(np.max(np.linalg.norm(poses[:, :3, 3] - poses[0, :3, 3], axis=1)))
    relative = np.einsum("ji,njk->nik", poses[0, :3, :3], poses[:, :3, :3])
    cosine = np.clip((np.trace(relative, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0)
    turn = float(np.max(np.arccos(cosine)))
    least_distance, least_turn = MIN_DEMONSTRATION_MOTION
    if distance < least_distance and turn < least_turn:
        raise ValueError(
            f"{source}: expected a tool that moves (at least {least_distance:g} m from its start or "
            f"{least_turn:g} rad of turn), got {distance:.3g} m and {turn:.3g} rad: a static demonstration"
        )


def save_demonstration(demonstration: Demonstration, path: str | os.PathLike) -> None:
    """Write a demonstration as .csv or .npz (chosen by the extension).

    Parameters
    ----------
    demonstration : Demonstration
    path : str or PathLike
        Target file; ``.csv`` writes the loader's CSV format, ``.npz`` the arrays ``t``,
        ``positions`` and ``quaternions``.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        save_demonstration_csv(demonstration, str(path))
    elif suffix == ".npz":
        np.savez(
            path,
            t=demonstration.t,
            positions=demonstration.positions,
            quaternions=demonstration.quaternions,
        )
    else:
        raise ValueError(f"{path}: expected a .csv or .npz file name, got extension {path.suffix!r}")
