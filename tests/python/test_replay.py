"""The browser replay (cmaplan replay): one HTML file, opened from disk in headless Chromium.

Chromium is Debian's ``chromium`` package (``scripts/run.sh test`` installs it); WebGL runs on its
software rasteriser (SwiftShader), so no display or GPU is needed.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import numpy as np
import pytest
from cmaplan import replay
from cmaplan.cli import main
from cmaplan.recording import write_recording
from PIL import Image
from recorded import record_short_run

WIDTH, HEIGHT = 800, 600


@pytest.fixture(scope="module")
def replayed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("replay")
    recording, setup, _ = record_short_run(with_meshes=False)  # the meshes are the replay's own
    path = write_recording(folder / "run.json", recording)
    html = replay.write_replay(path, folder / "run.html")
    return recording, path, html


def chromium() -> str:
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    pytest.fail("headless Chromium is needed (Debian's chromium package: scripts/run.sh test installs it)")


def screenshot(page, out, moment: float, budget_ms: int = 2500) -> np.ndarray:
    """A screenshot of ``page`` opened at ``moment`` [s] into the execution (``#t=``, paused), after
    ``budget_ms`` of the page's (virtual) time."""
    command = [
        chromium(),
        "--headless",
        "--no-sandbox",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--hide-scrollbars",
        "--mute-audio",
        f"--user-data-dir={out.parent / 'profile'}",
        f"--window-size={WIDTH},{HEIGHT}",
        f"--virtual-time-budget={budget_ms}",
        f"--screenshot={out}",
        f"{page.resolve().as_uri()}#t={moment}",
    ]
    subprocess.run(command, check=True, capture_output=True, timeout=120)
    with Image.open(out) as image:
        return np.asarray(image.convert("RGB")).astype(int)


def near(image: np.ndarray, rgb, tolerance: float) -> np.ndarray:
    return np.abs(image - np.asarray(rgb)).max(axis=2) < tolerance


def test_the_replay_is_one_file_that_needs_no_network(replayed):
    _, _, html = replayed
    text = html.read_text(encoding="utf-8")
    assert (
        re.search(r"<script[^>]+src=", text) is None and "<link" not in text
    )  # nothing loaded from elsewhere
    assert "MeshCat.Viewer" in text and "Copyright 2010-2021 Three.js Authors" in text
    assert "hybrid planner on pour_default.yaml" in text


def test_chromium_draws_the_scene_from_the_file(replayed, tmp_path):
    recording, _, html = replayed
    image = screenshot(html, tmp_path / "start.png", 0.0)
    assert image.shape == (HEIGHT, WIDTH, 3)
    scene = image[60:]  # below the caption
    # meshcat's background is a blue gradient: the scene's colours are none of it.
    table = near(scene, (184, 148, 107), 45) & (scene[..., 0] > scene[..., 2] + 40)
    robot = (scene.min(axis=2) > 200) & (np.ptp(scene, axis=2) < 20)  # the Panda's white shell
    joint_caps = (scene.max(axis=2) < 70) & (np.ptp(scene, axis=2) < 15)  # its dark grey rings
    cup = (scene[..., 0] > 120) & (scene[..., 1] < 80) & (scene[..., 2] < 80)
    obstacles = (scene[..., 2] > scene[..., 0] + 20) & (scene[..., 0] > 90)  # blue-grey, lighter than the sky
    assert table.mean() > 0.10, table.mean()
    assert robot.sum() > 2000, robot.sum()
    assert joint_caps.sum() > 100, joint_caps.sum()
    assert cup.sum() > 30, cup.sum()
    assert obstacles.sum() > 2000, obstacles.sum()
    # The caption names the phase at the animation's time.
    caption = image[:60, :400]
    assert (caption.min(axis=2) > 230).mean() > 0.3 and (caption.max(axis=2) < 80).sum() > 200
    # Later on the arm has moved, and the caption's time and phase changed with it.
    later = screenshot(html, tmp_path / "later.png", recording.phases[-1].start)
    moved = np.abs(later[60:] - scene).max(axis=2) > 60
    assert moved.sum() > 1000, moved.sum()
    assert np.abs(later[:60, :400] - caption).max() > 100


def test_the_replay_animates_every_recorded_frame(replayed):
    recording, _, html = replayed
    text = html.read_text(encoding="utf-8")
    encoded = json.loads(re.search(r"var commands = (\[.*?\]);", text, re.S).group(1))
    import base64

    import umsgpack

    commands = [umsgpack.unpackb(base64.b64decode(c)) for c in encoded]
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    tracks = {a["path"]: a["clip"] for a in animation["animations"]}
    assert "/cmaplan/tool" in tracks and "/cmaplan/robot/link8" in tracks and "/cmaplan/beads/49" in tracks
    clip = tracks["/cmaplan/robot/link8"]
    times = [key["time"] / clip["fps"] for key in clip["tracks"][0]["keys"]]
    np.testing.assert_allclose(times, recording.times, atol=1e-4)  # as the file rounds them
    meshes = [c for c in commands if c["type"] == "set_object" and c["path"].startswith("/cmaplan/robot/")]
    assert sum(1 for c in meshes if c["object"]["geometries"][0]["type"] == "BufferGeometry") >= 11


def test_replay_refuses_a_recording_of_a_changed_scene(replayed, tmp_path, capsys):
    recording, path, _ = replayed
    data = json.loads(path.read_text())
    data["fingerprint"]["scene"] = "0" * 64
    changed = tmp_path / "changed.json"
    changed.write_text(json.dumps(data))
    assert main(["replay", str(changed), "--out", str(tmp_path / "r.html")]) == 1
    assert "the scene changed since the recording" in capsys.readouterr().err
    assert not (tmp_path / "r.html").exists()
    assert main(["replay", str(changed), "--out", str(tmp_path / "r.html"), "--ignore-scene-change"]) == 0
    assert (tmp_path / "r.html").stat().st_size > 1_000_000


def test_replay_names_a_missing_or_broken_recording(tmp_path, capsys):
    assert main(["replay", str(tmp_path / "none.json")]) == 1
    assert "recording not found" in capsys.readouterr().err
    (tmp_path / "plan.json").write_text(json.dumps({"format": "cmaplan-plan", "version": 2}))
    assert main(["replay", str(tmp_path / "plan.json")]) == 1
    assert "key 'format': expected 'cmaplan-recording'" in capsys.readouterr().err
