"""The cmaplan command line: plan files, exit codes, clear errors for bad input."""

from __future__ import annotations

import json

import cmaplan
from cmaplan.cli import main


def test_generate_writes_scenes_that_load(tmp_path, capsys):
    assert main(["generate", "easy", "--count", "2", "--seed", "4", "--out", str(tmp_path)]) == 0
    written = sorted(tmp_path.glob("*.yaml"))
    assert len(written) == 2
    for path in written:
        cmaplan.load_scene(path)
    assert "2 easy scenes" in capsys.readouterr().out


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
    scene.write_text("version: 1\ncolour: red\n")
    assert main(["plan", str(scene)]) == 1
    err = capsys.readouterr().err
    assert "unknown key 'colour'" in err
    assert main(["plan", str(tmp_path / "missing.yaml")]) == 1
    assert "missing.yaml" in capsys.readouterr().err
    assert not (tmp_path / "plan.json").exists()
