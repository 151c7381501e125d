"""The cmaplan command line: plan files, exit codes, clear errors for bad input."""

from __future__ import annotations

import copy
import dataclasses
import json
import os
import socket
import struct
from pathlib import Path

import cmaplan
import pytest
import yaml
from cmaplan import benchmark, rerun
from cmaplan.cli import main
from cmaplan.files import exclusive_lock, write_atomically
from cmaplan.planning import build_problem, fingerprint_changes, load_plan, plan_fingerprint
from cmaplan.problem import scene_task
from cmaplan.report import RecordError, load_records
from cmaplan.scene import SceneError
from records import make_record

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_generate_writes_scenes_that_load(tmp_path, capsys):
    assert main(["generate", "easy", "--count", "2", "--seed", "4", "--out", str(tmp_path)]) == 0
    written = sorted(tmp_path.glob("*.yaml"))
    assert len(written) == 2
    for path in written:
        cmaplan.load_scene(path)
    assert "2 easy pour scenes" in capsys.readouterr().out


def test_generate_writes_scenes_of_a_family(tmp_path, capsys):
    assert main(["generate", "easy", "--family", "ring", "--count", "1", "--out", str(tmp_path)]) == 0
    (path,) = tmp_path.glob("*.yaml")
    assert path.name == "easy_ring_000.yaml"
    assert cmaplan.load_scene(path).obstacle("ring_bottle_1").length >= 0.2
    assert "1 easy ring pour scenes" in capsys.readouterr().out
    assert main(["generate", "easy", "--family", "maze", "--out", str(tmp_path / "none")]) == 1
    err = capsys.readouterr().err
    assert "unknown scene family 'maze'; expected one of: scattered, wall, ring, canopy, beside_tool" in err
    assert not (tmp_path / "none").exists()


def test_plan_writes_a_plan_file(tmp_path, capsys):
    out = tmp_path / "plan.json"
    code = main(["plan", cmaplan.scene_path("pour_default"), "--method", "dmp", "--out", str(out)])
    assert code == 3  # the baseline's DMP fails in this cluttered scene: a plan that did not solve
    plan = json.loads(out.read_text())
    assert plan["format"] == "cmaplan-plan"
    assert plan["method"] == "dmp"
    assert plan["status"] == "dmp_failed"
    assert {"path", "trajectory", "transition", "stats", "seed"} <= plan.keys()
    assert "dmp_failed" in capsys.readouterr().out


def test_bad_scene_file_is_a_clear_error(tmp_path, capsys):
    scene = tmp_path / "bad.yaml"
    scene.write_text("version: 2\ncolour: red\n")
    assert main(["plan", str(scene)]) == 1
    err = capsys.readouterr().err
    assert "unknown key 'colour'" in err
    assert main(["plan", str(tmp_path / "missing.yaml")]) == 1
    assert "missing.yaml" in capsys.readouterr().err
    assert not (tmp_path / "plan.json").exists()


@pytest.mark.parametrize(
    "option, message",
    [
        (["--seed", "-1"], "--seed: expected an integer in [0, 2**64 - 1], got -1"),
        (["--seed", str(2**64)], f"--seed: expected an integer in [0, 2**64 - 1], got {2**64}"),
        (["--time-limit", "-1"], "--time-limit: expected a finite time limit > 0 s, got -1.0"),
        (["--time-limit", "0"], "--time-limit: expected a finite time limit > 0 s, got 0.0"),
        (["--time-limit", "nan"], "--time-limit: expected a finite time limit > 0 s, got nan"),
        (["--threads", "-1"], "--threads: expected 0 (one per core) to 256, got -1"),
    ],
)
def test_plan_refuses_a_bad_seed_or_time_limit(option, message, capsys):
    assert main(["plan", cmaplan.scene_path("pour_default"), *option]) == 1
    err = capsys.readouterr().err
    assert err == f"cmaplan plan: error: {message}\n"


def test_plan_names_a_demonstration_that_spans_hours(tmp_path, capsys):
    demo = cmaplan.load_demonstration(cmaplan.demonstration_path("pour"))
    cmaplan.save_demonstration(cmaplan.Demonstration(demo.t * 3600, demo.poses), tmp_path / "hours.csv")
    task = (
        Path(cmaplan.task_path("pour")).read_text().replace("demonstration: pour", "demonstration: hours.csv")
    )
    (tmp_path / "task.yaml").write_text(task)
    scene = Path(cmaplan.scene_path("pour_default")).read_text().replace("task: pour ", "task: task.yaml ")
    (tmp_path / "scene.yaml").write_text(scene)
    assert main(["plan", str(tmp_path / "scene.yaml")]) == 1
    err = capsys.readouterr().err
    assert err.startswith(
        f"cmaplan plan: error: {tmp_path / 'task.yaml'}: demonstration: {tmp_path / 'hours.csv'}: "
    )
    assert "expected a duration of 0.1 s to 120 s (first to last time stamp), got 21600 s" in err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["demo", "--time-limit", "0"], "--time-limit: expected a finite time limit > 0 s, got 0.0"),
        (["demo", "--seed", "-1"], "--seed: expected an integer in [0, 2**64 - 1], got -1"),
        (["simulate", "plan.json", "--seed", str(2**64)], "--seed: expected an integer in [0, 2**64 - 1]"),
    ],
)
def test_demo_and_simulate_refuse_a_bad_seed_or_time_limit_first(argv, message, tmp_path, capsys):
    assert main([*argv[:1], *(str(tmp_path / a) if a == "plan.json" else a for a in argv[1:])]) == 1
    assert capsys.readouterr().err.startswith(f"cmaplan {argv[0]}: error: {message}")
    assert list(tmp_path.iterdir()) == []


# -- simulate ------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """An easy generated scene and a plan of it by the DMP baseline (fast, and it solves this scene)."""
    folder = tmp_path_factory.mktemp("planned")
    assert main(["generate", "easy", "--count", "1", "--seed", "0", "--out", str(folder)]) == 0
    (scene,) = folder.glob("*.yaml")
    plan = folder / "plan.json"
    assert main(["plan", str(scene), "--method", "dmp", "--time-limit", "2", "--out", str(plan)]) == 0
    return scene, plan


def test_simulate_executes_a_plan_file(planned, tmp_path, capsys):
    _, plan = planned
    capsys.readouterr()
    out = tmp_path / "sim.json"
    assert main(["simulate", str(plan), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "dmp plan (solved)" in printed and "beads in the bowl" in printed
    result = json.loads(out.read_text())
    assert result["format"] == "cmaplan-simulation" and result["plan"] == str(plan)
    beads = result["beads"]
    assert beads["total"] == 50 and beads["target"] + beads["tool"] + beads["elsewhere"] == 50
    assert f"{beads['target']} of 50 beads in the bowl" in printed
    assert result["delivered"] == beads["target"]


def _mutated(plan: dict, change) -> dict:
    plan = copy.deepcopy(plan)
    change(plan)
    return plan


def _set(*keys_and_value):
    *keys, last, value = keys_and_value

    def change(plan: dict) -> None:
        for key in keys:
            plan = plan[key]
        plan[last] = value

    return change


def _nan_position(plan: dict) -> None:
    plan["trajectory"]["positions"][3][2] = float("nan")


def _six_joints(plan: dict) -> None:
    trajectory = plan["trajectory"]
    trajectory["positions"] = [q[:6] for q in trajectory["positions"]]


def _no_samples(plan: dict) -> None:  # what a plan that did not solve holds
    plan["status"] = "timeout"
    plan["trajectory"] = {"times": [], "positions": [], "handover": 0}


#: A Panda configuration within its joint limits whose links collide with each other.
SELF_COLLIDING = [-0.29, 1.09, -1.6, -2.98, -0.57, 0.69, -2.43]


def _set_position(sample: int, joint: int, value: float):
    def change(plan: dict) -> None:
        plan["trajectory"]["positions"][sample][joint] = value

    return change


def _scaled_times(factor: float):
    def change(plan: dict) -> None:
        plan["trajectory"]["times"] = [t * factor for t in plan["trajectory"]["times"]]

    return change


BAD_PLANS = {
    "wrong format": (_set("format", "cmaplan-scene"), "key 'format': expected 'cmaplan-plan'"),
    "version true": (_set("version", True), "key 'version': expected 1"),
    "no trajectory": (lambda plan: plan.pop("trajectory"), "missing key 'trajectory'"),
    "trajectory not an object": (_set("trajectory", [0.0, 1.0]), "key 'trajectory': expected an object"),
    "NaN position": (_nan_position, "expected finite numbers, found NaN"),
    "times as strings": (
        lambda plan: plan["trajectory"].update(times=[str(t) for t in plan["trajectory"]["times"]]),
        "key 'trajectory.times': expected numbers, found strings",
    ),
    "times decreasing": (
        lambda plan: plan["trajectory"].update(times=plan["trajectory"]["times"][::-1]),
        "expected increasing times",
    ),
    "handover null": (_set("trajectory", "handover", None), "key 'trajectory.handover': expected an index"),
    "seed null": (_set("seed", None), "key 'seed': expected an integer >= 0"),
    "unknown method": (_set("method", "rrt"), "key 'method': expected one of"),
    "missing scene file": (_set("scene", "no_such_scene.yaml"), "scene file was not found"),
    "six joints": (_six_joints, "expected positions of the scene's 7 robot joints, found 6"),
    "no samples": (_no_samples, "the plan (timeout) has no trajectory to execute"),
    # Plans checked against their scene before they run (validate_trajectory), and bounded in duration.
    "a joint at 9 rad": (
        _set_position(5, 0, 9.0),
        "the plan is not valid in its scene ",
        "sample 5: joint panda_joint1 at 9 rad beyond its limits [-2.967, 2.967]",
    ),
    "a joint just past its limit": (
        _set_position(5, 0, 2.98),
        "sample 5: joint panda_joint1 at 2.98 rad beyond its limits",
    ),
    "a start in self-collision": (
        lambda plan: plan["trajectory"]["positions"].__setitem__(0, SELF_COLLIDING),
        "sample 0: in collision (panda_link1 - panda_link5",
    ),
    "a 10 us trajectory": (
        _scaled_times(1e-5),
        "the plan is not valid in its scene ",
        "rad/s exceeds",
    ),
    "a trajectory of days": (
        _scaled_times(1e6),
        "key 'trajectory.times': expected a plan of at most 300 s, found 8",
    ),
    "no fingerprint": (
        lambda plan: plan.pop("fingerprint"),
        "key 'fingerprint': expected the content hashes of the plan's scene, task, demonstration",
    ),
    "a version 1 plan file": (
        lambda plan: plan.update(version=1),
        "a version 1 plan file carries no fingerprint of its scene",
        "plan it again, or pass --ignore-scene-change",
    ),
}


@pytest.mark.parametrize("case", BAD_PLANS)
def test_simulate_rejects_a_bad_plan_file(case, planned, tmp_path, capsys):
    change, *messages = BAD_PLANS[case]
    _, plan = planned
    data = _mutated(json.loads(plan.read_text()), change)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))  # NaN is written as the bare constant, which Python's JSON reads
    out = tmp_path / "sim.json"
    capsys.readouterr()
    assert main(["simulate", str(bad), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("cmaplan simulate: error: ") and err.count("\n") == 1
    assert all(message in err for message in messages) and str(bad) in err
    assert not out.exists()


def _moved_scene(planned, folder: Path, edit) -> Path:
    """A copy of the planned scene, edited, and of its plan file, which names the copy."""
    scene_file, plan_file = planned
    document = yaml.safe_load(scene_file.read_text())
    edit(document)
    (folder / "scene.yaml").write_text(yaml.safe_dump(document, sort_keys=False))
    plan = json.loads(plan_file.read_text()) | {"scene": "scene.yaml"}
    (folder / "plan.json").write_text(json.dumps(plan))
    return folder / "plan.json"


def _obstacle_on_the_path(planned):
    """An edit that puts a box where the plan's tool passes halfway through the motion."""
    scene_file, plan_file = planned
    positions = json.loads(plan_file.read_text())["trajectory"]["positions"]
    setup = build_problem(cmaplan.load_scene(scene_file))
    x, y, z = setup.robot.tool_pose(positions[len(positions) // 2])[:3, 3]
    box = {"name": "in_the_way", "type": "box", "size": [0.06, 0.06, 0.06]}
    box["pose"] = {"xyz": [float(x), float(y), float(z)], "rpy": [0.0, 0.0, 0.0]}
    return lambda document: document["obstacles"].append(box)


def test_simulate_refuses_a_plan_whose_scene_changed(planned, tmp_path, capsys):
    plan = _moved_scene(planned, tmp_path, _obstacle_on_the_path(planned))
    capsys.readouterr()
    assert main(["simulate", str(plan)]) == 1
    err = capsys.readouterr().err
    assert err == (
        f"cmaplan simulate: error: {plan}: the scene changed since planning ({tmp_path / 'scene.yaml'}): "
        "plan it again, or pass --ignore-scene-change to run it in the scene as it is now\n"
    )
    # Asked to run anyway, the plan is checked in the scene as it is: it goes through the new box.
    assert main(["simulate", str(plan), "--ignore-scene-change"]) == 1
    err = capsys.readouterr().err
    assert "the scene changed since planning; running it anyway" in err
    assert "the plan is not valid in its scene" in err and "in collision" in err and "in_the_way" in err


def test_simulate_runs_a_changed_scene_when_asked(planned, tmp_path, capsys):
    def nudge(document: dict) -> None:  # a millimetre, far from the motion
        document["table"]["size"][0] += 0.001

    plan = _moved_scene(planned, tmp_path, nudge)
    assert main(["simulate", str(plan)]) == 1
    assert "the scene changed since planning" in capsys.readouterr().err
    assert main(["simulate", str(plan), "--ignore-scene-change"]) == 0
    captured = capsys.readouterr()
    assert captured.err.startswith("cmaplan simulate: warning: ") and "beads in the bowl" in captured.out


def test_a_plan_fingerprint_ignores_comments_and_names_what_changed(planned, tmp_path):
    scene_file, plan_file = planned
    fingerprint = json.loads(plan_file.read_text())["fingerprint"]
    commented = tmp_path / "scene.yaml"
    commented.write_text("# a comment and a blank line\n\n" + scene_file.read_text())
    scene = cmaplan.load_scene(commented)
    assert fingerprint_changes(fingerprint, scene, scene_task(scene)) == []
    assert plan_fingerprint(scene, scene_task(scene)) == fingerprint
    pour = cmaplan.load_task(cmaplan.task_path("pour"))
    heavier = dataclasses.replace(pour, tool=dataclasses.replace(pour.tool, mass=0.2))
    assert fingerprint_changes(fingerprint, scene, heavier) == ["task"]


def test_a_plan_fingerprint_covers_the_robot_urdf_a_scene_names(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(Path(cmaplan.urdf_path("panda")).read_text())
    document = yaml.safe_load(Path(cmaplan.scene_path("pour_default")).read_text())
    document["robot"].update(urdf="arm.urdf", base_link="panda_link0", tip_link="panda_hand")
    (tmp_path / "scene.yaml").write_text(yaml.safe_dump(document))
    scene = cmaplan.load_scene(tmp_path / "scene.yaml")
    fingerprint = plan_fingerprint(scene, scene_task(scene))
    urdf.write_text(urdf.read_text() + "<!-- edited -->\n")
    assert fingerprint_changes(fingerprint, scene, scene_task(scene)) == ["scene"]


@pytest.mark.parametrize(
    "text, message",
    [
        ("{not json", "not a JSON plan file"),
        ("[1, 2]", "expected a JSON object, found list"),
        ("", "not a JSON plan file"),
    ],
)
def test_simulate_rejects_a_file_that_is_no_plan(text, message, tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    out = tmp_path / "sim.json"
    assert main(["simulate", str(bad), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert message in err and str(bad) in err
    assert not out.exists()


def test_simulate_names_a_missing_plan_file_or_a_folder(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "missing.json")]) == 1
    assert "plan file not found" in capsys.readouterr().err
    assert main(["simulate", str(tmp_path)]) == 1
    assert "expected a plan file, found a directory" in capsys.readouterr().err


def test_a_plan_finds_its_scene_next_to_it(planned, tmp_path, monkeypatch):
    scene, plan = planned
    data = json.loads(plan.read_text())
    data["scene"] = scene.name  # relative to the plan's folder, not to the working directory
    moved = scene.parent / "relative.json"
    moved.write_text(json.dumps(data))
    monkeypatch.chdir(tmp_path)
    loaded = load_plan(moved)
    assert Path(loaded.scene_file) == scene
    assert loaded.method == "dmp" and loaded.seed == 0 and len(loaded.trajectory) > 1


# -- render --------------------------------------------------------------------------------------------


def test_render_writes_a_png_of_the_requested_size(planned, tmp_path, capsys):
    scene, _ = planned
    out = tmp_path / "pictures" / "x.png"
    assert main(["render", str(scene), "--out", str(out), "--width", "160", "--height", "120"]) == 0
    data = out.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    length, kind, width, height = struct.unpack(">I4sII", data[8:24])
    assert (length, kind, width, height) == (13, b"IHDR", 160, 120)
    assert data[-12:] == b"\x00\x00\x00\x00IEND\xaeB`\x82"
    assert str(out) in capsys.readouterr().out


def test_render_rejects_a_bad_size_or_scene(planned, tmp_path, capsys):
    scene, _ = planned
    out = tmp_path / "x.png"
    assert main(["render", str(scene), "--out", str(out), "--width", "0"]) == 1
    assert "image size within 16..4096 pixels" in capsys.readouterr().err
    assert main(["render", str(tmp_path / "none.yaml"), "--out", str(out)]) == 1
    assert "scene file not found" in capsys.readouterr().err
    assert not out.exists()


# -- report --------------------------------------------------------------------------------------------


def record(level: str, method: str, scene: int, bowl: int | None) -> dict:
    """A run record made by hand; ``bowl=None`` is a run that did not plan and was not simulated."""
    return make_record(
        level,
        method,
        scene,
        bowl,
        computation=0.25,
        execution=9.0,
        status=None if bowl is not None else "timeout",
    )


RECORDS = [
    record("easy", "dmp", 0, 12),
    record("easy", "hybrid", 0, 48),
    record("easy", "dmp", 1, None),
    record("easy", "hybrid", 1, 50),
]


def write_records(path: Path, records: list[dict], tail: str = "") -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in records) + tail)
    return path


def test_report_writes_the_figure_and_the_tables(tmp_path, capsys):
    runs = write_records(tmp_path / "runs.jsonl", RECORDS)
    out = tmp_path / "report"
    assert main(["report", str(runs), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "fig5.png",
        "scenes.md",
        "summary.json",
        "table1.csv",
        "table1.md",
    ]
    assert (out / "fig5.png").read_bytes()[:8] == PNG_SIGNATURE
    summary = json.loads((out / "summary.json").read_text())
    assert summary["format"] == "cmaplan-report" and summary["records"] == str(runs)
    easy = summary["levels"]["easy"]
    assert easy["dmp"]["runs"] == 2 and easy["dmp"]["successes"] == 0
    assert easy["hybrid"]["successes"] == 2 and easy["hybrid"]["mean_beads"] == 49.0
    assert "| easy |" in (out / "table1.md").read_text()
    assert "fig5.png" in capsys.readouterr().out
    # Without --out the report goes next to the records.
    assert main(["report", str(runs)]) == 0
    assert (tmp_path / "table1.csv").exists()


def test_report_names_the_bad_line(tmp_path, capsys):
    bad = dict(RECORDS[2], seed="0")
    runs = write_records(tmp_path / "runs.jsonl", [RECORDS[0], RECORDS[1], bad])
    out = tmp_path / "report"
    assert main(["report", str(runs), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert f"{runs}:3: key 'seed': expected an integer" in err
    assert not out.exists()


def test_report_skips_a_partial_last_line_only_when_asked(tmp_path, capsys):
    runs = write_records(tmp_path / "runs.jsonl", RECORDS, tail='{"format": "cmaplan-r')
    out = tmp_path / "report"
    assert main(["report", str(runs), "--out", str(out)]) == 1
    assert f"{runs}:5: expected one JSON object per line" in capsys.readouterr().err
    assert main(["report", str(runs), "--out", str(out), "--allow-partial"]) == 0
    assert json.loads((out / "summary.json").read_text())["warnings"][0].startswith(f"{runs}:5: skipped")
    # and says so, naming the line
    warning = f"cmaplan report: warning: {runs}:5: skipped a partial last line"
    assert capsys.readouterr().err.startswith(warning)


def test_report_on_a_missing_file(tmp_path, capsys):
    assert main(["report", str(tmp_path / "none.jsonl")]) == 1
    assert "none.jsonl" in capsys.readouterr().err


# -- bench ---------------------------------------------------------------------------------------------


@pytest.fixture(autouse=True)
def pictured(monkeypatch) -> list[str]:
    """The worst runs the reports pictured: found again as the real picture finds them, then only noted,
    a PNG signature for a picture (the real one plans and executes the run again: test_report.py)."""
    keys: list[str] = []
    find = rerun.run_of_record

    def fake_picture(record, records_path, out):
        find(record, records_path)  # a ValueError when its scene cannot be had again
        keys.append(record["key"])
        return write_atomically(out, PNG_SIGNATURE)

    monkeypatch.setattr(rerun, "picture_run", fake_picture)
    return keys


def fake_run(run) -> dict:
    """What ``benchmark.execute_run`` returns, without planning or simulating: the hybrid pours more."""
    return record(run.level, run.method, run.scene_index, 45 if run.method == "hybrid" else 5)


BENCH = ["bench", "--levels", "easy", "--count", "1", "--workers", "1", "--time-limit", "2", "--quiet"]


def test_bench_writes_the_runs_and_the_report(tmp_path, monkeypatch, capsys, pictured):
    # The real benchmark (planning and physics) is in test_benchmark.py: here only the command's bookkeeping.
    monkeypatch.setattr(benchmark, "execute_run", fake_run)
    out = tmp_path / "bench"
    assert main([*BENCH, "--out", str(out)]) == 0
    records = load_records(out / "runs.jsonl")
    assert [r["key"] for r in records] == ["pour/easy/00/dmp/0", "pour/easy/00/hybrid/0"]
    assert sorted(p.name for p in out.iterdir()) == [
        "fig5.png",
        "runs.jsonl",
        "runs.jsonl.lock",
        "runs.jsonl.settings.json",
        "scenes.md",
        "summary.json",
        "table1.csv",
        "table1.md",
        "worst_run.png",
    ]
    assert pictured == ["pour/easy/00/hybrid/0"]
    printed = capsys.readouterr().out
    assert "1 levels x 1 scenes x 2 methods on 1 worker (this process)" in printed
    assert "Table I" in printed and "| easy |" in printed


def test_bench_without_the_worst_runs_picture(tmp_path, monkeypatch, pictured):
    monkeypatch.setattr(benchmark, "execute_run", fake_run)
    out = tmp_path / "bench"
    assert main([*BENCH, "--no-picture", "--out", str(out)]) == 0
    assert (out / "table1.md").exists() and not (out / "worst_run.png").exists()
    assert pictured == []


def test_a_second_bench_into_the_same_folder_is_refused(tmp_path, monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(benchmark, "execute_run", lambda run: calls.append(run) or fake_run(run))
    out = tmp_path / "bench"
    with exclusive_lock(out / "runs.jsonl", "held by the test"):  # as a first bench would hold it
        assert main([*BENCH, "--out", str(out)]) == 1
    err = capsys.readouterr().err
    holder = f"pid {os.getpid()} on {socket.gethostname()} holds {out / 'runs.jsonl.lock'}"
    assert err.startswith("cmaplan bench: error: ") and "another cmaplan bench is writing" in err
    assert holder in err
    assert calls == [] and not (out / "runs.jsonl").exists()
    assert main([*BENCH, "--out", str(out)]) == 0  # once the first has ended
    assert len(calls) == 2


def test_bench_interrupted_says_how_to_resume(tmp_path, monkeypatch, capsys):
    calls = []

    def interrupted(run):
        calls.append(run.key)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return fake_run(run)

    monkeypatch.setattr(benchmark, "execute_run", interrupted)
    out = tmp_path / "bench"
    assert main([*BENCH, "--out", str(out)]) == 130
    assert "run the same command to resume" in capsys.readouterr().err
    assert [r["key"] for r in load_records(out / "runs.jsonl")] == ["pour/easy/00/dmp/0"]
    assert not (out / "summary.json").exists()

    monkeypatch.setattr(benchmark, "execute_run", fake_run)
    assert main([*BENCH, "--out", str(out)]) == 0
    assert len(load_records(out / "runs.jsonl")) == 2


@pytest.mark.parametrize(
    "option, message",
    [
        (["--workers", "0"], "workers >= 1, got 0"),
        (["--count", "0"], "scene count >= 1, got 0"),
        (["--time-limit", "-1"], "time limit > 0 s, got -1.0"),
    ],
)
def test_bench_rejects_bad_settings(option, message, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(benchmark, "execute_run", fake_run)
    out = tmp_path / "bench"
    assert main([*BENCH, "--out", str(out), *option]) == 1
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_bench_of_a_family(tmp_path, monkeypatch, capsys):
    def fake_family_run(run):
        return fake_run(run) | {"key": run.key, "family": run.family, "scene": run.scene_name}

    monkeypatch.setattr(benchmark, "execute_run", fake_family_run)
    out = tmp_path / "bench"
    assert main([*BENCH, "--family", "wall", "--methods", "hybrid", "--out", str(out)]) == 0
    (only,) = load_records(out / "runs.jsonl")
    assert only["key"] == "pour/wall/easy/00/hybrid/0"
    assert (only["family"], only["scene"]) == ("wall", "easy_wall_000")
    assert "1 levels x 1 scenes (wall) x 1 methods" in capsys.readouterr().out
    assert main([*BENCH, "--family", "maze", "--out", str(tmp_path / "none")]) == 1
    assert "unknown scene family 'maze'" in capsys.readouterr().err


@pytest.mark.parametrize("option", [["--levels", "easy"], ["--count", "1"], ["--family", "wall"]])
def test_bench_scene_files_take_no_generation_options(option, tmp_path, capsys):
    (tmp_path / "scenes").mkdir()
    code = main(["bench", "--scenes", str(tmp_path / "scenes"), *option, "--out", str(tmp_path / "out")])
    assert code == 1
    assert f"{option[0]}: for generated scenes, not with --scenes" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_bench_on_scene_files_with_a_task_file(tmp_path, monkeypatch, capsys):
    """The real thing on two scene files: the task file's beads, measure and name reach the records."""
    scenes = tmp_path / "scenes"
    assert main(["generate", "easy", "--count", "1", "--seed", "0", "--out", str(scenes)]) == 0
    assert main(["generate", "easy", "--count", "1", "--seed", "2", "--out", str(scenes / "hard")]) == 0
    # A variant of pouring: 30 beads, success counted as the beads the cup keeps.
    text = Path(cmaplan.task_path("pour")).read_text()
    for old, new in (
        ("name: pour\n", "name: pour_kept\n"),
        ("count: 50", "count: 30"),
        ("success: {measure: in_target, min_beads: 45}", "success: {measure: in_tool, min_beads: 20}"),
    ):
        assert old in text
        text = text.replace(old, new)
    task = tmp_path / "pour_kept.yaml"
    task.write_text(text)
    out = tmp_path / "bench"
    command = ["bench", "--scenes", str(scenes), "--task", str(task), "--methods", "hybrid", "--workers", "1"]
    command += ["--time-limit", "3", "--quiet", "--out", str(out)]
    capsys.readouterr()
    assert main(command) == 0
    assert f"cmaplan bench: {task}: 2 scene files in {scenes} x 1 methods" in capsys.readouterr().out
    records = load_records(out / "runs.jsonl")
    assert [(r["key"], r["level"], r["scene"]) for r in records] == [
        ("pour_kept/files/easy_000/hybrid/0", "custom", "easy_000"),
        ("pour_kept/files/hard/easy_000/hybrid/0", "hard", "hard/easy_000"),
    ]
    for r in records:
        assert (r["task"], r["family"]) == ("pour_kept", "files")
        assert (r["measure"], r["success_beads"]) == ("in_tool", 20)
        assert r["scene_file"] == str(scenes / f"{r['scene']}.yaml")
        assert r["status"] == "solved", r["message"]
        assert r["beads"]["total"] == 30 and r["delivered"] == r["beads"]["tool"]  # the variant simulated
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["task"], summary["family"], summary["measure"]) == ("pour_kept", "files", "in_tool")
    assert sorted(summary["levels"]) == ["custom", "hard"]
    # The worst run found again from the settings file: a scene file's run, with the task file.
    assert summary["worst_run"]["picture"] == "worst_run.png", summary["worst_run"]

    def no_run(run):
        raise AssertionError(f"ran {run.key} again")

    monkeypatch.setattr(benchmark, "execute_run", no_run)
    assert main(command) == 0  # resumed: every run finished
    assert main([*command[:3], "--methods", "hybrid", "--out", str(out), "--quiet"]) == 1
    assert "other settings" in capsys.readouterr().err


def test_report_shows_each_task_and_family(tmp_path, capsys):
    records = [
        make_record("hard", "hybrid", 0, 48, family="scattered"),
        make_record("hard", "hybrid", 0, 20, family="wall", key="pour/wall/hard/00/hybrid/0"),
        make_record("custom", "dmp", 0, 8, task="scoop", family="files", key="scoop/files/x/dmp/0"),
    ]
    runs = write_records(tmp_path / "runs.jsonl", records)
    assert main(["report", str(runs)]) == 0
    table = (tmp_path / "table1.md").read_text()
    assert [line for line in table.splitlines() if line.startswith("**")] == [
        "**pour, scattered**",
        "**pour, wall**",
        "**scoop, files**",
    ]
    assert "| custom |" in table and "beads held by the tool" in table
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [(g["task"], g["family"]) for g in summary["groups"]] == [
        ("pour", "scattered"),
        ("pour", "wall"),
        ("scoop", "files"),
    ]
    assert "levels" not in summary and summary["groups"][1]["levels"]["hard"]["hybrid"]["mean_beads"] == 20


# -- errors --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "command, name, message",
    [
        ("simulate", "plan.json", "plan.json: not a JSON plan file (nested too deeply to read)"),
        ("plan", "scene.yaml", "scene.yaml: expected a YAML document, got one nested too deeply to read"),
        ("report", "runs.jsonl", "runs.jsonl:1: expected one JSON object per line, found one nested too"),
    ],
)
def test_a_file_nested_too_deeply_is_a_clear_error(command, name, message, tmp_path, capsys):
    path = tmp_path / name
    path.write_text("[" * 100_000 + "\n")
    assert main([command, str(path)]) == 1
    assert capsys.readouterr().err.startswith(f"cmaplan {command}: error: {tmp_path}/{message}")


@pytest.mark.parametrize(
    "command, kind",
    [("simulate", "a plan file, found a special file"), ("report", "a run file, got a special file")],
)
def test_a_device_is_refused_unread(command, kind, capsys):
    assert main([command, "/dev/zero"]) == 1  # reading it would never end
    assert capsys.readouterr().err == (
        f"cmaplan {command}: error: /dev/zero: expected {kind} (a device, a pipe or a socket)\n"
    )


def test_input_errors_are_value_errors():
    # cli.main turns ValueError and OSError into exit code 1 with a one-line message.
    assert issubclass(RecordError, ValueError)
    assert issubclass(SceneError, ValueError)
