"""An execution recorded: the simulation's state at a modest rate while it runs, for the animation
(:mod:`cmaplan.animation`) and the browser replay (:mod:`cmaplan.replay`) made from it afterwards.

A :class:`Recorder` is the ``on_step`` of :meth:`ActionSimulation.execute
<cmaplan.simulation.ActionSimulation.execute>`: every ``1 / rate`` simulated seconds it keeps the
positions of the robot's moving joints, the poses of the tool, the target and the obstacles, and the
beads' positions. The :class:`Recording` it gives also holds what the picture marks: the plan's phases
(the tree planner's path, the DMP's action, the hold while everything settles) and the planned tool
path. ``cmaplan simulate --record FILE`` and ``cmaplan demo`` write it as JSON::

    {"format": "cmaplan-recording", "version": 1, "scene": "path/to/scene.yaml",
     "fingerprint": {"scene": ..., "task": ..., "demonstration": ...}, "method": "hybrid",
     "rate": 25.0, "phases": [{"name": "tree path", "start": 0.0, "end": 4.1}, ...],
     "tool_path": [[x, y, z], ...], "handover": 57,
     "joints": ["panda_joint1", ...], "bodies": ["tool", "target", "cereal", ...],
     "frames": {"times": [...], "joints": [[...], ...], "poses": [[[x, y, z, qx, qy, qz, qw], ...], ...],
                "beads": [[[x, y, z], ...], ...]}}

Times are seconds from the start of the motion; lengths are metres in the world frame.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from .files import read_json_file, write_atomically
from .schema import Key, check_json, check_version, numeric_array

RECORDING_FORMAT = "cmaplan-recording"
RECORDING_VERSION = 1
#: States recorded per simulated second: smooth enough to watch, small enough to keep.
RATE = 25.0
#: A recording file larger than this is refused [bytes] (a minute at RATE with 200 beads is ~20 MB).
MAX_RECORDING_BYTES = 200_000_000

#: The plan's phases, by the names a recording gives them.
TREE_PATH, DMP_ACTION, HOLD = "tree path", "DMP action", "hold"
PHASES = (TREE_PATH, DMP_ACTION, HOLD)
#: What a caption says of each phase.
PHASE_CAPTIONS = {
    TREE_PATH: "tree path: motion planned to the transition",
    DMP_ACTION: "DMP action",
    HOLD: "holding while everything settles",
}


@dataclass(frozen=True)
class Phase:
    """A part of an execution: one of :data:`PHASES`, from ``start`` to ``end`` [s]."""

    name: str
    start: float
    end: float


def plan_phases(trajectory: _core.JointTrajectory, handover: int, settle: float) -> tuple[Phase, ...]:
    """The phases of executing a timed trajectory whose motion-planned part ends at sample
    ``handover`` (0: all of it the DMP's), held for ``settle`` seconds after its end."""
    times = np.asarray(trajectory.times, dtype=float)
    t0, end = float(times[0]), float(times[-1])
    switch = float(times[min(max(handover, 0), len(times) - 1)]) - t0
    phases = [Phase(TREE_PATH, 0.0, switch)] if switch > 0 else []
    phases.append(Phase(DMP_ACTION, switch, end - t0))
    return (*phases, Phase(HOLD, end - t0, end - t0 + settle))


@dataclass
class Recording:
    """An execution's states over time (see the module docstring); arrays by frame first."""

    scene_file: str
    fingerprint: dict[str, str] | None
    method: str
    rate: float
    phases: tuple[Phase, ...]
    tool_path: np.ndarray  # (m, 3) the planned tool frame's positions
    handover: int  # the tool path's first sample of the DMP's part
    joint_names: tuple[str, ...]
    bodies: tuple[str, ...]
    times: np.ndarray  # (f,) [s]
    joints: np.ndarray  # (f, j) [rad or m]
    poses: np.ndarray  # (f, b, 7) position [m] and xyzw quaternion
    beads: np.ndarray  # (f, n, 3) [m]

    @property
    def duration(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0

    def phase_at(self, t: float) -> Phase:
        """The phase ``t`` [s] falls in (the first that ends at or after it; the last after the end)."""
        for phase in self.phases:
            if t <= phase.end + 1e-9:
                return phase
        return self.phases[-1]

    def to_document(self) -> dict:
        def rounded(values: np.ndarray, digits: int) -> list:
            return np.round(np.asarray(values, dtype=float), digits).tolist()

        return {
            "format": RECORDING_FORMAT,
            "version": RECORDING_VERSION,
            "scene": self.scene_file,
            "fingerprint": self.fingerprint,
            "method": self.method,
            "rate": self.rate,
            "phases": [{"name": p.name, "start": p.start, "end": p.end} for p in self.phases],
            "tool_path": rounded(self.tool_path, 5),
            "handover": self.handover,
            "joints": list(self.joint_names),
            "bodies": list(self.bodies),
            "frames": {
                "times": rounded(self.times, 4),
                "joints": rounded(self.joints, 5),
                "poses": rounded(self.poses, 5),
                "beads": rounded(self.beads, 5),
            },
        }


class Recorder:
    """Records a simulation's state every ``1 / rate`` simulated seconds: pass it as ``on_step`` to
    ``ActionSimulation.execute``; then :meth:`recording`."""

    def __init__(self, simulation, rate: float = RATE) -> None:
        if not (np.isfinite(rate) and 1.0 <= rate <= 240.0):
            raise ValueError(f"expected a recording rate within 1..240 Hz, got {rate!r}")
        self.simulation, self.rate = simulation, float(rate)
        self.times: list[float] = []
        self.states: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def __call__(self, t: float) -> None:
        # The k-th state at the first step at or after k / rate seconds from the first: ``rate`` a second.
        if not self.times or t >= self.times[0] + len(self.times) / self.rate - 1e-9:
            self.times.append(float(t))
            self.states.append(self.simulation.state())

    def recording(
        self,
        trajectory: _core.JointTrajectory,
        handover: int,
        method: str,
        scene_file: str,
        fingerprint: dict[str, str] | None,
        tool_path: np.ndarray,
    ) -> Recording:
        """The states recorded, with the plan's phases and its tool path (m, 3) (the motion-planned
        part before sample ``handover``)."""
        if not self.states:
            raise RuntimeError("nothing was recorded: the simulation did not run")
        settings = self.simulation.settings
        settle = settings.hold_after + settings.settle_after
        simulation = self.simulation
        return Recording(
            scene_file=str(scene_file),
            fingerprint=fingerprint,
            method=method,
            rate=self.rate,
            phases=plan_phases(trajectory, handover, settle),
            tool_path=np.asarray(tool_path, dtype=float).reshape(-1, 3),
            handover=int(handover),
            joint_names=tuple(name for _, name in simulation.arm.movable),
            bodies=tuple(simulation.moving_bodies()),
            times=np.asarray(self.times),
            joints=np.array([s[0] for s in self.states]),
            poses=np.array([s[1] for s in self.states]),
            beads=np.array([s[2] for s in self.states]).reshape(len(self.states), -1, 3),
        )


def write_recording(path: str | os.PathLike, recording: Recording) -> Path:
    """Write a recording as JSON, atomically."""
    return write_atomically(path, json.dumps(recording.to_document(), separators=(",", ":")) + "\n")


RECORDING_KEYS = (
    Key("format", "string", constant=RECORDING_FORMAT),
    Key("version", "integer"),
    Key("scene", "string", non_empty=True, expected="the scene file's path"),
    Key("fingerprint", "string map", nullable=True),
    Key("method", "string", choices=tuple(name for name, *_ in _core.planners())),
    Key("rate", "number", minimum=1.0, maximum=240.0),
    Key("phases", "list"),
    Key("tool_path", "list"),
    Key("handover", "integer", minimum=0),
    Key("joints", "strings"),
    Key("bodies", "strings"),
    Key("frames", "object"),
)
FRAME_KEYS = (Key("times", "list"), Key("joints", "list"), Key("poses", "list"), Key("beads", "list"))


def load_recording(path: str | os.PathLike) -> Recording:
    """Read and check a recording file; errors name the file and the key, and say what was expected.

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    ValueError
        For anything else wrong with it.
    """
    path = Path(path)

    def fail(message: str) -> ValueError:
        return ValueError(f"{path}: {message}")

    data = read_json_file(path, "recording", MAX_RECORDING_BYTES)
    if not isinstance(data, dict):
        raise fail(f"expected a JSON object, found {type(data).__name__}")
    if data.get("format") != RECORDING_FORMAT:
        raise fail(
            f"key 'format': expected {RECORDING_FORMAT!r} (a file of cmaplan simulate --record), "
            f"found {data.get('format')!r:.60}"
        )
    check_version(data.get("version"), (RECORDING_VERSION,), fail)
    check_json(data, RECORDING_KEYS, fail)
    check_json(data["frames"], FRAME_KEYS, fail, prefix="frames.")
    frames = data["frames"]
    times = numeric_array(frames["times"], "frames.times", fail, (None,))
    count = len(times)
    if count == 0:
        raise fail("key 'frames.times': expected at least one frame, found none")
    if not np.all(np.diff(times) > 0):
        raise fail("key 'frames.times': expected increasing times")
    joints = numeric_array(frames["joints"], "frames.joints", fail, (count, len(data["joints"])))
    poses = numeric_array(frames["poses"], "frames.poses", fail, (count, len(data["bodies"]), 7))
    beads = numeric_array(frames["beads"], "frames.beads", fail, (count, None, 3), empty_ok=True)
    tool_path = numeric_array(data["tool_path"], "tool_path", fail, (None, 3), empty_ok=True)
    if tool_path.size and data["handover"] >= len(tool_path):
        raise fail(
            f"key 'handover': expected an index into the {len(tool_path)} tool path samples, "
            f"found {data['handover']}"
        )
    return Recording(
        scene_file=data["scene"],
        fingerprint=data["fingerprint"],
        method=data["method"],
        rate=float(data["rate"]),
        phases=_phases(data["phases"], fail),
        tool_path=tool_path.reshape(-1, 3),
        handover=data["handover"],
        joint_names=tuple(data["joints"]),
        bodies=tuple(data["bodies"]),
        times=times,
        joints=joints,
        poses=poses,
        beads=beads.reshape(count, -1, 3),
    )


def _phases(value: list, fail) -> tuple[Phase, ...]:
    keys = (
        Key("name", "string", choices=PHASES),
        Key("start", "number"),
        Key("end", "number"),
    )
    phases = []
    for k, item in enumerate(value):
        check_json(item, keys, fail, prefix=f"phases.{k}.")
        if not item["start"] <= item["end"]:
            raise fail(f"key 'phases.{k}': expected start <= end, found {item['start']} > {item['end']}")
        phases.append(Phase(item["name"], float(item["start"]), float(item["end"])))
    if not phases:
        raise fail("key 'phases': expected at least one phase, found none")
    return tuple(phases)
