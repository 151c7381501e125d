"""Loading and saving demonstrations (.csv and .npz) and the shipped synthetic demonstrations.

A demonstration is a time-stamped sequence of tool poses. Two file formats:

- CSV: header ``t,x,y,z,qx,qy,qz,qw``, one row per sample (read by the C++ loader).
- NPZ: arrays ``t`` (n,), ``positions`` (n, 3) and ``quaternions`` (n, 4) in x, y, z, w order.

Both pass the same checks (strictly increasing finite times, unit quaternions renormalised within
1e-3, at least 10 samples); a failure is a ValueError naming the line (CSV) or sample (NPZ).
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

import numpy as np

from ._core import Demonstration, load_demonstration_csv, save_demonstration_csv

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

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    ValueError
        For an unknown extension, missing or unexpected arrays, or any failed check.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return load_demonstration_csv(str(path))
    if suffix != ".npz":
        raise ValueError(f"{path}: expected a .csv or .npz demonstration, got extension {path.suffix!r}")
    if not path.is_file():
        raise FileNotFoundError(f"demonstration file not found: {path}")
    with np.load(path, allow_pickle=False) as data:
        names = set(data.files)
        missing = [a for a in NPZ_ARRAYS if a not in names]
        extra = sorted(names - set(NPZ_ARRAYS))
        if missing or extra:
            raise ValueError(
                f"{path}: expected exactly the arrays {', '.join(NPZ_ARRAYS)}, "
                f"got {', '.join(sorted(names)) or 'none'}"
                + (f" (missing {', '.join(missing)})" if missing else "")
                + (f" (unexpected {', '.join(extra)})" if extra else "")
            )
        arrays = {a: np.asarray(data[a], dtype=float) for a in NPZ_ARRAYS}
    return Demonstration.from_arrays(
        arrays["t"], arrays["positions"], arrays["quaternions"], source=str(path)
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
