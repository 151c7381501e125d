"""``cmaplan demo`` end to end: both methods planned, executed in physics, recorded and pictured.

One run of the demo (planning, two executions, recorded and animated, eleven pictures) serves every
check below.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cmaplan.demo import run_demo
from cmaplan.render import DMP_COLOUR, PLANNED_COLOUR
from cmaplan.report import load_records

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PICTURES = [
    "scene.png",
    "path_dmp.png",
    "path_hybrid.png",
    "end_dmp.png",
    "action_hybrid_1.png",
    "action_hybrid_2.png",
    "action_hybrid_3.png",
    "action_hybrid_4.png",
    "end_hybrid.png",
]
#: The files of each method's execution in motion, in the order the demo writes them.
RECORDINGS = ["recording_dmp.json", "recording_hybrid.json"]
ANIMATIONS = ["action_dmp.webp", "action_hybrid.webp"]


def pixels_near(image: np.ndarray, rgba) -> int:
    """Pixels within a shading's reach of a colour."""
    return int((np.abs(image[..., :3] - np.asarray(rgba[:3])).max(axis=-1) < 0.12).sum())


def test_demo_plans_executes_records_and_pictures_both_methods(tmp_path, capsys):
    from matplotlib.image import imread

    out = tmp_path / "demo"
    assert run_demo(seed=0, out=str(out)) == 0
    printed = capsys.readouterr().out
    assert "hybrid planner: solved" in printed and "of 50 beads in the bowl" in printed

    names = {"plan_dmp.json", "plan_hybrid.json", "runs.jsonl", "summary.json", *PICTURES, *RECORDINGS}
    names |= set(ANIMATIONS)
    assert sorted(p.name for p in out.iterdir()) == sorted(names)  # and no temporary file left behind

    images = {}
    for name in PICTURES:
        path = out / name
        assert path.read_bytes()[:8] == PNG_SIGNATURE, name
        image = imread(path)[..., :3]
        assert image.shape == (600, 800, 3), name
        colours = np.unique((image * 255).astype(np.uint8).reshape(-1, 3), axis=0)
        assert len(colours) > 50, f"{name}: {len(colours)} colours"
        images[name] = image
    # The paths are drawn: the motion-planned part in blue, the DMP's in orange; the scene has neither.
    assert pixels_near(images["scene.png"], PLANNED_COLOUR) == 0
    assert pixels_near(images["scene.png"], DMP_COLOUR) == 0
    assert pixels_near(images["path_hybrid.png"], PLANNED_COLOUR) > 100
    assert (
        pixels_near(images["path_hybrid.png"], DMP_COLOUR) > 30
    )  # the DMP part: short when the transition is near the bowl
    assert pixels_near(images["path_dmp.png"], DMP_COLOUR) > 30  # the baseline has no motion-planned part
    assert pixels_near(images["path_dmp.png"], PLANNED_COLOUR) == 0
    frames = [images[f"action_hybrid_{k}.png"] for k in (1, 2, 3, 4)]
    assert all(np.abs(a - b).max() > 0.1 for a, b in zip(frames, frames[1:]))  # the arm moves between frames

    records = load_records(out / "runs.jsonl")
    assert [r["key"] for r in records] == ["pour/demo/00/dmp/0", "pour/demo/00/hybrid/0"]
    assert all(r["level"] is None and r["scene"] == "pour_default" for r in records)
    dmp, hybrid = records
    assert hybrid["status"] == "solved" and hybrid["beads"]["total"] == 50
    assert hybrid["delivered"] == hybrid["beads"]["target"] >= hybrid["success_beads"] == 45
    assert dmp["beads"] is not None  # the baseline executes as far as it planned, solved or not

    summary = json.loads((out / "summary.json").read_text())
    assert summary["pictures"] == PICTURES[:4] + ["action_dmp.webp"] + PICTURES[4:] + ["action_hybrid.webp"]
    assert summary["recordings"] == RECORDINGS
    # Each execution recorded and animated: the hybrid's longer (its tree path first), both 480 x 360.
    from cmaplan.recording import load_recording
    from PIL import Image

    for method in ("dmp", "hybrid"):
        recording = load_recording(out / f"recording_{method}.json")
        record = next(r for r in records if r["method"] == method)
        assert recording.phases[-1].start == pytest.approx(record["execution_seconds"], abs=1e-6)
        with Image.open(out / f"action_{method}.webp") as image:
            assert image.size == (480, 360) and image.n_frames > 12 * recording.duration
    phases = [p.name for p in load_recording(out / "recording_hybrid.json").phases]
    assert phases == ["tree path", "DMP action", "hold"]
    assert [p.name for p in load_recording(out / "recording_dmp.json").phases] == ["DMP action", "hold"]
    for record in records:
        entry = summary["methods"][record["method"]]
        for key in (
            "status",
            "message",
            "computation_seconds",
            "execution_seconds",
            "beads",
            "contacts",
            "simulation_seconds",
        ):
            assert entry[key] == record[key], (record["method"], key)
        assert entry["simulated"] is True
        plan = json.loads((out / f"plan_{record['method']}.json").read_text())
        assert plan["status"] == record["status"]
        assert plan["execution_seconds"] == pytest.approx(record["execution_seconds"])
    assert summary["methods"]["hybrid"]["valid"] is True


def test_the_scooping_demo_runs_from_the_command_line(tmp_path, capsys):
    from cmaplan.cli import main

    out = tmp_path / "scoop"
    assert main(["demo", "--task", "scoop", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "cmaplan demo: scoop, scoop_default.yaml" in printed
    assert "hybrid planner: solved" in printed and "beads held in the scoop" in printed
    records = load_records(out / "runs.jsonl")
    assert [r["key"] for r in records] == ["scoop/demo/00/dmp/0", "scoop/demo/00/hybrid/0"]
    hybrid = records[1]
    assert hybrid["measure"] == "in_tool" and hybrid["success_beads"] == 5
    assert hybrid["beads"]["total"] == 40 and hybrid["delivered"] == hybrid["beads"]["tool"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["task"] == "scoop" and summary["methods"]["hybrid"]["tool_height"] >= 0.20
    assert summary["pictures"] == PICTURES[:4] + ["action_dmp.webp"] + PICTURES[4:] + ["action_hybrid.webp"]
    assert summary["recordings"] == RECORDINGS
