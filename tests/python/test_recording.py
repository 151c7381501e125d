"""Executions recorded (cmaplan.recording) and animated from the recording (cmaplan.animation)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cmaplan import animation, render
from cmaplan.recording import DMP_ACTION, HOLD, TREE_PATH, load_recording, write_recording
from cmaplan.simulation import ActionSimulation, SimulationSettings
from PIL import Image
from recorded import SECONDS, SETTINGS, record_short_run, write_short_plan_file


@pytest.fixture(scope="module")
def recorded():
    recording, setup, scene_file = record_short_run()
    return recording, setup, scene_file


def test_the_recorder_keeps_the_state_25_times_a_second_with_the_plans_phases(recorded):
    recording, setup, _ = recorded
    settle = SETTINGS["hold_after"] + SETTINGS["settle_after"]
    # The plan's first SECONDS timed again to stop at rest, then held: about SECONDS long (longer for
    # the stop, shorter where the DMP's own timing was slower than the limits allow).
    moving = recording.phases[-1].start
    assert 0.5 * SECONDS <= moving <= 1.5 * SECONDS
    assert recording.duration == pytest.approx(moving + settle, abs=0.05)
    count = len(recording.times)
    assert count == pytest.approx(25 * recording.duration, abs=2)
    assert np.all(np.diff(recording.times) > 0)
    # k / 25 s after the first, to a physics step (1/240 s).
    np.testing.assert_allclose(
        recording.times - recording.times[0], np.arange(count) / 25, atol=1 / 240 + 1e-9
    )
    assert recording.joints.shape == (count, 9)  # 7 arm joints and 2 fingers
    assert recording.joint_names[:7] == tuple(setup.robot.joint_names)
    assert recording.bodies[:2] == ("tool", "target") and len(recording.bodies) == 2 + len(
        setup.scene.obstacles
    )
    assert recording.poses.shape == (count, len(recording.bodies), 7)
    assert recording.beads.shape == (count, 50, 3)
    # The arm moves during the motion and is still while it holds.
    motion = recording.times <= moving
    assert np.abs(np.diff(recording.joints[motion, :7], axis=0)).max() > 1e-3
    assert [phase.name for phase in recording.phases] == [TREE_PATH, DMP_ACTION, HOLD]
    tree, dmp, hold = recording.phases
    assert tree.start == 0.0 and tree.end == dmp.start and dmp.end == hold.start
    assert hold.end == pytest.approx(hold.start + settle)
    assert recording.phase_at(0.01) == tree and recording.phase_at(hold.start + 0.1) == hold
    assert recording.tool_path.shape[1] == 3 and 0 < recording.handover < len(recording.tool_path)


def test_a_recording_reads_back_as_written(recorded, tmp_path):
    recording = recorded[0]
    path = write_recording(tmp_path / "run.json", recording)
    assert [p.name for p in tmp_path.iterdir()] == ["run.json"]  # no temporary file left behind
    back = load_recording(path)
    assert back.phases == recording.phases and back.bodies == recording.bodies
    assert back.joint_names == recording.joint_names and back.handover == recording.handover
    assert back.fingerprint == recording.fingerprint and back.scene_file == recording.scene_file
    for name in ("times", "joints", "poses", "beads", "tool_path"):
        np.testing.assert_allclose(getattr(back, name), getattr(recording, name), atol=1e-4, err_msg=name)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d.update(format="cmaplan-plan"), "key 'format': expected 'cmaplan-recording'"),
        (lambda d: d.update(version=7), "key 'version': expected 1"),
        (lambda d: d.pop("bodies"), "bodies"),
        (lambda d: d["frames"]["times"].reverse(), "expected increasing times"),
        (lambda d: d["frames"]["joints"][0].pop(), "key 'frames.joints': expected numbers in rows of equal"),
        (
            lambda d: [row.pop() for row in d["frames"]["joints"]],
            r"frames.joints': expected an array of shape \d+ x 9, found shape \(\d+, 8\)",
        ),
        (lambda d: d["frames"]["beads"][0][0].__setitem__(0, None), "frames.beads"),
        (lambda d: d["phases"][0].update(name="pouring"), "phases.0.name"),
        (lambda d: d.update(handover=10**6), "key 'handover'"),
        (lambda d: d["frames"].update(times=[], joints=[], poses=[], beads=[]), "at least one frame"),
    ],
)
def test_a_broken_recording_is_an_error_naming_the_key(recorded, tmp_path, change, message):
    data = recorded[0].to_document()
    change(data)
    path = tmp_path / "run.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=message) as error:
        load_recording(path)
    assert str(path) in str(error.value)


def test_a_file_that_is_no_recording_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="recording not found"):
        load_recording(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ValueError, match="not a JSON recording"):
        load_recording(tmp_path / "bad.json")
    with pytest.raises(ValueError, match="found a directory"):
        load_recording(tmp_path)


def test_restoring_a_recorded_state_puts_everything_back(recorded):
    recording, setup, _ = recorded
    with ActionSimulation(setup, SimulationSettings(**SETTINGS)) as simulation:
        simulation.prepare(np.asarray(setup.problem.start))
        k = len(recording.times) // 2
        simulation.restore(recording.joints[k], recording.poses[k], recording.beads[k])
        joints, poses, beads = simulation.state()
    np.testing.assert_allclose(joints, recording.joints[k], atol=1e-9)
    np.testing.assert_allclose(poses, recording.poses[k], atol=1e-9)
    np.testing.assert_allclose(beads, recording.beads[k], atol=1e-9)


# -- animations ----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def animated(recorded, tmp_path_factory):
    """The short run animated as WebP, GIF and MP4, 160 x 120."""
    recording, setup, _ = recorded
    folder = tmp_path_factory.mktemp("animated")
    camera = render.animation_camera(setup.scene, 160, 120)
    written = {}
    with ActionSimulation(setup, SimulationSettings(**SETTINGS), meshes=True) as simulation:
        simulation.prepare(np.asarray(setup.problem.start))
        for suffix in (".webp", ".gif", ".mp4"):
            path = folder / f"run{suffix}"
            written[suffix] = animation.animate(simulation, recording, path, camera, "hybrid planner")
    return recording, written


def test_the_animation_shows_every_frame_in_real_time(animated):
    recording, written = animated
    expected = len(animation.frame_times(recording))
    assert expected == int(recording.duration * animation.FPS) + 1
    for suffix in (".webp", ".gif"):
        with Image.open(written[suffix]) as image:
            assert image.n_frames == expected and image.size == (160, 120), suffix
            image.seek(1)
            image.load()  # a frame's duration is known once it is read
            assert image.info["duration"] == 80  # ms: 12.5 frames a second
            assert image.info["loop"] == 0
            image.seek(expected // 2)
            middle = np.asarray(image.convert("RGB"))
            image.seek(0)
            first = np.asarray(image.convert("RGB"))
        assert np.abs(middle.astype(int) - first.astype(int)).max() > 60  # the arm moved


def test_the_mp4_plays_at_the_animations_rate(animated):
    import imageio_ffmpeg

    recording, written = animated
    assert written[".mp4"].read_bytes()[4:8] == b"ftyp"  # an MP4 container
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(written[".mp4"]))
    assert frames == len(animation.frame_times(recording))
    assert seconds == pytest.approx(frames / animation.FPS, abs=0.1)
    reader = imageio_ffmpeg.read_frames(str(written[".mp4"]))
    try:
        meta = next(reader)
    finally:
        reader.close()
    assert tuple(meta["size"]) == (160, 120) and meta["fps"] == pytest.approx(animation.FPS, abs=0.01)


def test_each_frame_is_captioned_with_its_phase(animated):
    recording, written = animated
    tree, dmp, hold = recording.phases
    with Image.open(written[".webp"]) as image:
        frames = []
        for t in (tree.start + 0.05, dmp.start + 0.05, hold.start + 0.1):
            image.seek(int(round(t * animation.FPS)))
            frames.append(np.asarray(image.convert("RGB")).astype(int))
    # The phase bar along the bottom: blue, orange and grey parts in every frame.
    for frame in frames:
        bar = frame[-5:-3, 5:-5].reshape(-1, 3)
        for colour in (render.PLANNED_COLOUR, render.DMP_COLOUR, animation.PHASE_COLOURS[HOLD]):
            near = (np.abs(bar - 255 * np.asarray(colour[:3])).max(axis=1) < 40).sum()
            assert near > 3, colour
    # The caption band at the top: dark text on white, different in each phase.
    bands = [frame[:8] for frame in frames]
    assert all(((band.max(axis=2) < 100).sum() > 20) for band in bands)
    assert np.abs(bands[0] - bands[2]).max() > 100


def test_an_animation_file_of_another_kind_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"expected an animation file ending in \.webp, \.gif, \.mp4"):
        animation.check_animation_path(tmp_path / "run.avi")
    with pytest.raises(ValueError, match="no frames"):
        animation.write_animation(tmp_path / "run.webp", [])
    assert list(tmp_path.iterdir()) == []


# -- the command line ----------------------------------------------------------------------------------


def test_simulate_records_and_animates_a_plan(tmp_path, capsys):
    from cmaplan.cli import main

    plan = write_short_plan_file(tmp_path)
    record, video = tmp_path / "run.json", tmp_path / "run.gif"
    argv = [
        "simulate",
        str(plan),
        "--record",
        str(record),
        "--video",
        str(video),
        "--width",
        "96",
        "--height",
        "72",
    ]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert (
        f"recording written to {record}" in captured.out and f"animation written to {video}" in captured.out
    )
    assert "executing:" in captured.err and "rendering:" in captured.err  # progress, on stderr
    recording = load_recording(record)
    assert recording.method == "hybrid" and len(recording.times) > 25
    with Image.open(video) as image:
        assert image.size == (96, 72) and image.n_frames == len(animation.frame_times(recording))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.gif", "run.json", "short_plan.json"]


def test_simulate_refuses_an_animation_it_cannot_write_before_it_runs(tmp_path, capsys):
    from cmaplan.cli import main

    plan = write_short_plan_file(tmp_path)
    assert main(["simulate", str(plan), "--video", str(tmp_path / "run.avi")]) == 1
    captured = capsys.readouterr()
    assert "expected an animation file ending in .webp, .gif, .mp4" in captured.err
    assert "executing" not in captured.err
    assert main(["simulate", str(plan), "--video", str(tmp_path / "run.webp"), "--width", "8"]) == 1
    assert "expected an image size within 16..4096 pixels" in capsys.readouterr().err
