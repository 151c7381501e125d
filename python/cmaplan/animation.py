"""An execution in motion: frames rendered offscreen from a recording (:mod:`cmaplan.recording`) after
the simulation ran, captioned with the plan's phase, written as an animated WebP or GIF (pillow) or
an MP4 (imageio with its ffmpeg).

Each frame puts the simulation world where the recording had it at that moment
(:meth:`ActionSimulation.restore <cmaplan.simulation.ActionSimulation.restore>`) and renders it with
pybullet's software renderer (:func:`cmaplan.render.render`), the planned tool path drawn in it, the
tree planner's part in :data:`~cmaplan.render.PLANNED_COLOUR` and the DMP's in
:data:`~cmaplan.render.DMP_COLOUR`. A caption at the top names the method, the phase and the time; a
bar at the bottom shows the phases in the same colours (the hold in grey) and where the frame is.
The animation plays in real time at :data:`FPS` frames per second.
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Callable

import numpy as np

from . import render
from .files import replacing, write_atomically
from .recording import DMP_ACTION, HOLD, PHASE_CAPTIONS, TREE_PATH, Recording

#: Frames per second: real time at a rate a person watches (and a file small enough to keep).
FPS = 12.5
#: The files an animation can be written as, by suffix.
FORMATS = (".webp", ".gif", ".mp4")
#: The phase bar's colours, as the tool path is drawn.
PHASE_COLOURS = {TREE_PATH: render.PLANNED_COLOUR, DMP_ACTION: render.DMP_COLOUR, HOLD: (0.6, 0.6, 0.6, 1.0)}


def check_animation_path(path: str | os.PathLike) -> Path:
    """An animation file's path, its suffix one of :data:`FORMATS` (a ValueError otherwise)."""
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        suffix = path.suffix or "none"
        raise ValueError(f"{path}: expected an animation file ending in {', '.join(FORMATS)}, got {suffix!r}")
    if path.is_dir():
        raise ValueError(f"{path}: expected an animation file, found a directory")
    return path


def frame_times(recording: Recording, fps: float = FPS) -> np.ndarray:
    """The moments [s] an animation shows: from the first recorded frame to the last, ``1 / fps`` apart."""
    if not (np.isfinite(fps) and 1.0 <= fps <= 60.0):
        raise ValueError(f"expected 1..60 frames per second, got {fps!r}")
    start, end = float(recording.times[0]), float(recording.times[-1])
    return start + np.arange(int(np.floor((end - start) * fps + 1e-9)) + 1) / fps


def render_frames(
    simulation, recording: Recording, camera: render.Camera, fps: float = FPS, title: str = ""
) -> Iterator[np.ndarray]:
    """The animation's frames (h, w, 3), captioned: the simulation world put where the recording had it
    at each of :func:`frame_times` (the recorded state nearest before it), then rendered."""
    camera.check()
    times = recording.times
    for t in frame_times(recording, fps):
        k = max(int(np.searchsorted(times, t + 1e-9)) - 1, 0)
        simulation.restore(recording.joints[k], recording.poses[k], recording.beads[k])
        image = render.render(simulation.p, simulation.client, camera)
        yield caption(image, recording, float(t), title)


def caption(image: np.ndarray, recording: Recording, t: float, title: str = "") -> np.ndarray:
    """``image`` with the caption (title, phase, time) at the top and the phase bar at the bottom."""
    from PIL import Image, ImageDraw

    phase = recording.phase_at(t)
    text = (f"{title}: " if title else "") + f"{PHASE_CAPTIONS[phase.name]}   t = {t:4.1f} s"
    picture = Image.fromarray(render.caption_image(image, text))
    width, height = picture.size
    draw = ImageDraw.Draw(picture)
    # The phase bar: each phase as long as it lasts, the frame's moment a dark line.
    size = render.caption_size(height)
    bar_top, bar_bottom = height - round(size * 0.9), height - round(size * 0.3)
    left, right = round(size * 0.6), width - round(size * 0.6)
    total = max(recording.phases[-1].end, t, 1e-9)

    def x(seconds: float) -> int:
        return left + round((right - left) * min(max(seconds / total, 0.0), 1.0))

    for part in recording.phases:
        colour = tuple(round(255 * c) for c in PHASE_COLOURS[part.name][:3])
        draw.rectangle((x(part.start), bar_top, x(part.end), bar_bottom), fill=colour)
    draw.rectangle((x(t) - 1, bar_top - 3, x(t) + 1, bar_bottom + 3), fill=(20, 20, 20))
    return np.asarray(picture)


def write_animation(path: str | os.PathLike, frames: Iterable[np.ndarray], fps: float = FPS) -> Path:
    """Write frames (each (h, w, 3), uint8) as an animation, atomically: an animated WebP or GIF
    (looping) or an MP4 (H.264), by the file's suffix (:data:`FORMATS`)."""
    path = check_animation_path(path)
    if path.suffix.lower() == ".mp4":
        return _write_mp4(path, frames, fps)
    from PIL import Image

    pictures = [Image.fromarray(np.asarray(frame, dtype=np.uint8)) for frame in frames]
    if not pictures:
        raise ValueError(f"{path}: no frames to write")
    data = io.BytesIO()
    options = dict(save_all=True, append_images=pictures[1:], duration=round(1000 / fps), loop=0)
    if path.suffix.lower() == ".webp":
        pictures[0].save(data, format="WEBP", quality=60, method=4, **options)
    else:
        pictures[0].save(data, format="GIF", optimize=True, **options)
    return write_atomically(path, data.getvalue())


def _write_mp4(path: Path, frames: Iterable[np.ndarray], fps: float) -> Path:
    import imageio.v2 as imageio

    with replacing(path, suffix=".mp4") as tmp:
        count = 0
        # 8-pixel blocks: 480 x 360 and the like go through unscaled.
        with imageio.get_writer(
            tmp, format="FFMPEG", fps=fps, codec="libx264", quality=6, macro_block_size=8
        ) as writer:
            for frame in frames:
                writer.append_data(np.asarray(frame, dtype=np.uint8))
                count += 1
        if count == 0:
            raise ValueError(f"{path}: no frames to write")
    return path


def animate(
    simulation,
    recording: Recording,
    path: str | os.PathLike,
    camera: render.Camera,
    title: str = "",
    fps: float = FPS,
    on_frame: Callable[[], None] | None = None,
) -> Path:
    """Render a recorded execution in its simulation world (after it ran: the world is left where the
    last frame has it) with the planned tool path drawn, and write the animation to ``path``;
    ``on_frame`` is called after each frame is rendered."""
    path = check_animation_path(path)
    render.add_plan_path(simulation.p, simulation.client, recording.tool_path, recording.handover)

    def frames() -> Iterator[np.ndarray]:
        for frame in render_frames(simulation, recording, camera, fps, title):
            yield frame
            if on_frame is not None:
                on_frame()

    return write_animation(path, frames(), fps)
