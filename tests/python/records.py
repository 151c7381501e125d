"""Run records made by hand for the report, benchmark and CLI tests (cmaplan.report's format)."""

from __future__ import annotations


def make_record(
    level: str | None,
    method: str,
    scene: int,
    delivered: int | None,
    *,
    task: str = "pour",
    computation: float = 1.0,
    execution: float = 10.0,
    status: str | None = None,
    seed: int = 0,
    key: str | None = None,
    scene_name: str | None = None,
    total: int = 50,
    success_beads: int = 45,
    family: str | None = "scattered",
    scene_file: str | None = None,
) -> dict:
    """A valid record; ``delivered=None`` is a run that did not plan and so was not simulated. The
    beads not delivered stay in the tool (pouring) or end elsewhere (scooping)."""
    simulated = delivered is not None
    measure = "in_tool" if task.startswith("scoop") else "in_target"
    beads = None
    if simulated:
        target, tool = (delivered, total - delivered) if measure == "in_target" else (0, delivered)
        beads = {"total": total, "target": target, "tool": tool, "elsewhere": total - target - tool}
    unsolved = "dmp_failed" if method == "dmp" else "timeout"
    return {
        "format": "cmaplan-run",
        "version": 3,
        "key": key or f"{task}/{level}/{scene:02d}/{method}/{seed}",
        "task": task,
        "level": level,
        "family": family,
        "scene_index": scene,
        "scene": scene_name or f"{level}_{scene:02d}",
        "scene_file": scene_file,
        "method": method,
        "seed": seed,
        "status": status or ("solved" if simulated else unsolved),
        "message": "",
        "computation_seconds": computation,
        "execution_seconds": execution if simulated else None,
        "measure": measure,
        "success_beads": success_beads,
        "beads": beads,
        "delivered": delivered,
        "contacts": [],
        "moved_obstacles": [],
        "tool_dropped": False if simulated else None,
        "max_tracking_error": 0.01 if simulated else None,
        "simulation_seconds": 2.0 if simulated else None,
        "versions": {"cmaplan": "0.1.0", "pybullet": "3.2.7", "python": "3.11.7"},
    }
