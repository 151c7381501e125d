"""Demonstration loading (.csv, .npz), its checks, and the shipped synthetic demonstrations."""

from __future__ import annotations

import importlib.resources
from pathlib import Path

import cmaplan
import numpy as np
import pytest

HEADER = "t,x,y,z,qx,qy,qz,qw"


def valid_rows(n: int = 12) -> list[str]:
    rows = []
    for i in range(n):
        a = 0.1 * i
        rows.append(f"{0.01 * i:.3f},{0.1 * i:.3f},0,0.2,0,0,{np.sin(a / 2):.12f},{np.cos(a / 2):.12f}")
    return rows


def write_csv(tmp_path: Path, rows: list[str], header: str = HEADER) -> Path:
    path = tmp_path / "demo.csv"
    path.write_text("\n".join([header, *rows]) + "\n")
    return path


@pytest.mark.parametrize("name", ["pour", "scoop"])
def test_shipped_demonstrations_load_through_package_resources(name):
    resource = importlib.resources.files("cmaplan") / "data" / f"{name}_demo.csv"
    assert resource.is_file()
    assert Path(cmaplan.demonstration_path(name)) == Path(str(resource))
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path(name))
    n = len(demo)
    assert n >= 200
    assert demo.t.shape == (n,)
    assert demo.poses.shape == (n, 4, 4)
    assert demo.positions.shape == (n, 3)
    assert demo.quaternions.shape == (n, 4)
    assert np.all(np.diff(demo.t) > 0)
    assert 100 <= (n - 1) / demo.duration <= 200
    np.testing.assert_allclose(np.linalg.norm(demo.quaternions, axis=1), 1.0, atol=1e-12)
    q = demo.quaternions
    assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0)  # one hemisphere throughout
    np.testing.assert_allclose(demo.positions, demo.poses[:, :3, 3])


def test_shipped_readme_describes_the_data_as_synthetic():
    text = (importlib.resources.files("cmaplan") / "data" / "README.md").read_text()
    assert "synthetic" in text.lower()
    assert "make_demonstrations.py" in text


def test_unknown_shipped_demonstration():
    with pytest.raises(ValueError, match="pour, scoop"):
        cmaplan.demonstration_path("stir")


def test_pour_demonstration_tilts_the_cup_over_the_bowl():
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("pour"))
    axis = demo.poses[:, :3, 2]  # cup axis in the demonstration frame
    assert axis[0, 2] > 0.99  # starts upright
    assert np.linalg.norm(demo.positions[0, :2]) == pytest.approx(0.40, abs=0.01)
    tilt = np.degrees(np.arccos(np.clip(axis[:, 2], -1, 1)))
    pouring = (tilt > 120) & (tilt < 135)
    assert pouring.sum() > 50  # holds the pouring tilt for a while
    assert np.all(np.linalg.norm(demo.positions[pouring, :2], axis=1) < 0.08)  # within the bowl's rim
    assert tilt[-1] > 140  # ends inverted-ish


def test_scoop_demonstration_drags_through_the_plate_and_lifts_level():
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("scoop"))
    p = demo.positions
    low = p[:, 2] < 0.03
    assert 0.10 <= np.ptp(p[low, 0]) <= 0.15  # the drag
    assert demo.poses[0, 2, 2] > 0.99 and demo.poses[-1, 2, 2] > 0.99  # level at both ends
    assert p[-1, 2] > 0.15


def test_csv_and_npz_round_trip(tmp_path):
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("scoop"))
    for suffix in (".csv", ".npz"):
        path = tmp_path / f"copy{suffix}"
        cmaplan.save_demonstration(demo, path)
        back = cmaplan.load_demonstration(path)
        np.testing.assert_array_equal(back.t, demo.t)
        np.testing.assert_allclose(back.poses, demo.poses, atol=1e-15)


def test_loader_tolerates_whitespace_and_renormalises(tmp_path):
    rows = valid_rows()
    rows[3] = "0.030,0.3,0,0.2,0,0,0,0.9995"
    path = write_csv(tmp_path, rows, header=" t, x ,y,z , qx,qy,qz,qw ")
    demo = cmaplan.load_demonstration(path)
    np.testing.assert_allclose(demo.poses[3, :3, :3], np.eye(3), atol=1e-12)


@pytest.mark.parametrize(
    ("line", "row", "message"),
    [
        (5, "0.030,nan,0,0.2,0,0,0,1", r"line 5: expected a finite number in column 'x', got 'nan'"),
        (6, "0.010,0.4,0,0.2,0,0,0,1", r"line 6: expected a time greater than .* \(strictly increasing\)"),
        (7, "0.040,0.5,0,0.2,0,0,0,1", r"line 7: expected a time greater than"),
        (8, "0.060,0.6,0,0.2,0,0,0.3,0.8", r"line 8: expected a unit quaternion .* got \|q\| = 0.854"),
        (9, "0.070,0.7,0,0.2,0,0,1", r"line 9: expected 8 comma-separated values .* got 7"),
    ],
)
def test_loader_rejects_bad_rows_naming_the_line(tmp_path, line, row, message):
    rows = valid_rows()
    rows[line - 2] = row  # line 1 is the header
    with pytest.raises(ValueError, match=message):
        cmaplan.load_demonstration(write_csv(tmp_path, rows))


def test_loader_rejects_wrong_header(tmp_path):
    with pytest.raises(
        ValueError, match=r"line 1: expected the header 't,x,y,z,qx,qy,qz,qw', got 't,x,y,z,qw,qx,qy,qz'"
    ):
        cmaplan.load_demonstration(write_csv(tmp_path, valid_rows(), header="t,x,y,z,qw,qx,qy,qz"))


def test_loader_rejects_too_few_rows(tmp_path):
    with pytest.raises(ValueError, match="expected at least 10 samples, got 9"):
        cmaplan.load_demonstration(write_csv(tmp_path, valid_rows(9)))


def test_loader_reports_missing_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.csv"):
        cmaplan.load_demonstration(tmp_path / "missing.csv")
    with pytest.raises(FileNotFoundError, match="missing.npz"):
        cmaplan.load_demonstration(tmp_path / "missing.npz")
    with pytest.raises(ValueError, match="expected a .csv or .npz"):
        cmaplan.load_demonstration(tmp_path / "demo.txt")


def npz_arrays(n: int = 12) -> dict[str, np.ndarray]:
    a = 0.1 * np.arange(n)
    return {
        "t": 0.01 * np.arange(n),
        "positions": np.column_stack([0.1 * np.arange(n), np.zeros(n), np.full(n, 0.2)]),
        "quaternions": np.column_stack([np.zeros(n), np.zeros(n), np.sin(a / 2), np.cos(a / 2)]),
    }


def test_npz_loader_applies_the_same_checks(tmp_path):
    path = tmp_path / "demo.npz"
    np.savez(path, **npz_arrays())
    assert len(cmaplan.load_demonstration(path)) == 12
    cases = {
        "nan": ("positions", (4, 1), np.nan, "sample 4: expected finite numbers"),
        "time": ("t", (6,), 0.0, "sample 6: expected a time greater than"),
        "quat": ("quaternions", (7, 3), 0.5, "sample 7: expected a unit quaternion"),
    }
    for key, index, value, message in cases.values():
        arrays = npz_arrays()
        arrays[key][index] = value
        np.savez(path, **arrays)
        with pytest.raises(ValueError, match=message):
            cmaplan.load_demonstration(path)
    np.savez(path, **{k: v[:9] for k, v in npz_arrays().items()})
    with pytest.raises(ValueError, match="at least 10 samples"):
        cmaplan.load_demonstration(path)
    np.savez(path, t=npz_arrays()["t"], positions=npz_arrays()["positions"])
    with pytest.raises(ValueError, match="missing quaternions"):
        cmaplan.load_demonstration(path)
    np.savez(path, **npz_arrays(), velocities=np.zeros(12))
    with pytest.raises(ValueError, match="unexpected velocities"):
        cmaplan.load_demonstration(path)
    arrays = npz_arrays()
    arrays["quaternions"] = arrays["quaternions"][:, :3]
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match=r"quaternions: expected shape \(n, 4\)"):
        cmaplan.load_demonstration(path)


def test_demonstration_from_poses_and_quaternion_hemisphere():
    arrays = npz_arrays(20)
    q = arrays["quaternions"].copy()
    q[1::2] *= -1  # same rotations, alternating signs
    demo = cmaplan.Demonstration.from_arrays(arrays["t"], arrays["positions"], q, source="test")
    out = demo.quaternions
    assert out[0, 3] >= 0
    assert np.all(np.sum(out[1:] * out[:-1], axis=1) > 0)
    np.testing.assert_allclose(np.abs(out), np.abs(arrays["quaternions"]), atol=1e-12)
    again = cmaplan.Demonstration(demo.t, demo.poses)
    np.testing.assert_allclose(again.poses, demo.poses, atol=1e-15)
    with pytest.raises(ValueError, match="as many times as poses"):
        cmaplan.Demonstration(demo.t[:-1], demo.poses)


# -- files that are no demonstration, and demonstrations beyond the limits -----------------------------


def test_a_csv_with_a_byte_order_mark_says_so(tmp_path):
    path = tmp_path / "demo.csv"
    path.write_text("\n".join([HEADER, *valid_rows()]) + "\n", encoding="utf-8-sig")
    with pytest.raises(ValueError, match="demo.csv, line 1: the file starts with a UTF-8 byte order mark"):
        cmaplan.load_demonstration(path)


def test_a_binary_csv_is_named_and_its_bytes_are_not_printed(tmp_path):
    path = tmp_path / "demo.csv"
    path.write_bytes(b"\r\x00\xff\xfe" * 64)
    with pytest.raises(ValueError) as raised:
        cmaplan.load_demonstration(path)
    assert str(raised.value) == f"{path}: expected a CSV text file (UTF-8), found binary data at byte 1"
    path.write_bytes(("\n".join([HEADER, *valid_rows()]) + "\n1\r2,\x1b[2J\n").encode())
    with pytest.raises(ValueError, match="demo.csv, line 14") as raised:
        cmaplan.load_demonstration(path)
    assert str(raised.value).isprintable()


def test_npz_errors_name_the_file_and_say_what_it_holds(tmp_path):
    path = tmp_path / "demo.npz"
    arrays = npz_arrays()
    arrays["positions"] = arrays["positions"][:, :2]
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match=r"demo.npz: positions: expected shape \(n, 3\)"):
        cmaplan.load_demonstration(path)
    np.savez(path, **npz_arrays() | {"t": np.array([{"t": 0.0}] * 12, dtype=object)})
    with pytest.raises(ValueError, match="demo.npz: array 't' holds Python objects"):
        cmaplan.load_demonstration(path)
    np.savez(path, **npz_arrays() | {"t": npz_arrays()["t"] + 1j})
    with pytest.raises(ValueError, match="demo.npz: array 't': expected real numbers, found dtype complex"):
        cmaplan.load_demonstration(path)
    for data in (b"", b"not a zip archive"):
        path.write_bytes(data)
        with pytest.raises(ValueError, match="demo.npz: expected an NPZ file .a zip archive of NumPy arrays"):
            cmaplan.load_demonstration(path)


def test_a_demonstration_file_that_is_a_folder(tmp_path):
    (tmp_path / "demo.csv").mkdir()
    with pytest.raises(ValueError, match="demo.csv: expected a demonstration file, got a directory"):
        cmaplan.load_demonstration(tmp_path / "demo.csv")


def _scaled_in_time(factor: float) -> cmaplan.Demonstration:
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("pour"))
    return cmaplan.Demonstration(demo.t * factor, demo.poses)


@pytest.mark.parametrize(
    "factor, message",
    [
        (3600.0, r"expected a duration of 0.1 s to 120 s \(first to last time stamp\), got 21600 s"),
        (1e-3, "expected a duration of 0.1 s to 120 s .first to last time stamp., got 0.006 s"),
    ],
)
def test_demonstrations_beyond_the_duration_and_rate_limits_are_refused(tmp_path, factor, message):
    path = tmp_path / "demo.csv"
    cmaplan.save_demonstration(_scaled_in_time(factor), path)
    with pytest.raises(ValueError, match=f"demo.csv: {message}"):
        cmaplan.load_demonstration(path)


def test_a_demonstration_sampled_faster_than_the_rate_limit_is_refused(tmp_path):
    path = tmp_path / "demo.npz"
    np.savez(path, **npz_arrays(3000) | {"t": 5e-5 * np.arange(3000)})
    message = "expected samples at least 0.0001 s apart .at most 10000 Hz., got 5e-05 s between samples"
    with pytest.raises(ValueError, match=f"demo.npz: {message}"):
        cmaplan.load_demonstration(path)


def test_a_static_demonstration_is_refused(tmp_path):
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("pour"))
    still = cmaplan.Demonstration(demo.t, np.repeat(demo.poses[:1], len(demo), axis=0))
    path = tmp_path / "demo.npz"
    cmaplan.save_demonstration(still, path)
    with pytest.raises(ValueError, match="demo.npz: expected a tool that moves .* a static demonstration"):
        cmaplan.load_demonstration(path)


def test_a_demonstration_far_from_its_target_is_refused(tmp_path):
    path = tmp_path / "demo.npz"
    arrays = npz_arrays(200)
    arrays["t"] = 0.01 * np.arange(200)
    arrays["positions"][150] = [1e6, 0.0, 0.2]
    np.savez(path, **arrays)
    message = (
        r"expected positions within 10 m of the target .the frame's origin., got \[1000000.0, 0.0, 0.2\]"
    )
    with pytest.raises(ValueError, match=f"demo.npz: {message} at sample 150"):
        cmaplan.load_demonstration(path)
