"""Progress lines (cmaplan.progress): seconds simulated and frames rendered, on a terminal and off it."""

from __future__ import annotations

import io

from cmaplan.progress import Progress, say


def test_seconds_simulated_are_shown_to_a_tenth_every_tenth_off_a_terminal():
    stream = io.StringIO()
    bar = Progress(20.4, unit="s simulated", what="executing:", stream=stream)
    for step in range(1, 4897):  # 240 steps a second
        bar.update(round(step / 240, 1))
    bar.update(bar.total)
    lines = stream.getvalue().splitlines()
    assert lines[0] == "  executing: 0.0/20.4 s simulated, 0 s"
    assert len(lines) == 11 and lines[-1].startswith("  executing: 20.4/20.4 s simulated")


def test_a_terminal_line_is_redrawn_at_most_ten_times_a_second_and_ends_the_line():
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    stream = Terminal()
    bar = Progress(100, unit="frames", what="rendering:", stream=stream)
    for k in range(1, 100):
        bar.update(k)  # in well under a tenth of a second: not redrawn
    assert stream.getvalue().count("\r") == 1
    bar.advance()
    text = stream.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n") and "100/100 frames" in text


def test_say_writes_one_flushed_line():
    stream = io.StringIO()
    say("  planning hybrid planner (at most 10 s)", stream)
    assert stream.getvalue() == "  planning hybrid planner (at most 10 s)\n"
