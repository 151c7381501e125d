"""Progress on the command line: what a long command is doing, and how far it got.

:class:`Progress` is a one-line bar redrawn in place on a terminal, and a line every tenth elsewhere
(a log, a CI run); :func:`say` one line of what starts now. Both write to stderr, so that what a
command prints on stdout (its summary) stays the same.
"""

from __future__ import annotations

import sys
import time


def say(text: str, stream=None) -> None:
    """One line on stderr (or ``stream``), flushed: what a command starts doing."""
    print(text, file=stream or sys.stderr, flush=True)


class Progress:
    """A one-line progress bar on a terminal; a line every 10 % elsewhere.

    ``total`` things (``unit``: runs, frames, seconds simulated) of which ``done`` are done; a bar that
    counts whole things shows them as integers, one over ``total`` seconds to a tenth."""

    def __init__(
        self, total: float, done: float = 0, stream=None, unit: str = "runs", what: str = ""
    ) -> None:
        self.total, self.done, self.unit, self.what = total, done, unit, what
        self.stream = stream or sys.stderr
        self.started = time.monotonic()
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last_tenth = -1
        self._shown = -1.0  # when the terminal's line was last drawn
        self.show()

    def advance(self, note: str = "") -> None:
        self.done += 1
        self.show(note)

    def update(self, done: float, note: str = "") -> None:
        """Set how much is done (redrawn at most ten times a second on a terminal)."""
        self.done = min(done, self.total)
        if self.tty and self.done < self.total and time.monotonic() - self._shown < 0.1:
            return
        self.show(note)

    def _tenth(self) -> int:
        """The tenths done, counted exactly for whole things."""
        if not self.total:
            return 10
        if isinstance(self.total, int) and isinstance(self.done, int):
            return self.done * 10 // self.total
        return int(10 * self.done / self.total + 1e-9)

    def _count(self) -> str:
        if isinstance(self.total, int) and isinstance(self.done, int):
            return f"{self.done}/{self.total} {self.unit}"
        return f"{self.done:.1f}/{self.total:.1f} {self.unit}"

    def show(self, note: str = "") -> None:
        elapsed = time.monotonic() - self.started
        fraction = self.done / self.total if self.total else 1.0
        what = f"{self.what} " if self.what else ""
        if self.tty:
            width = 30
            bar = "#" * int(width * fraction) + "-" * (width - int(width * fraction))
            text = f"\r{what}[{bar}] {self._count()}, {elapsed:.0f} s {note[:40]:<40}"
            self.stream.write(text)
            if self.done >= self.total:
                self.stream.write("\n")
            self.stream.flush()
            self._shown = time.monotonic()
        elif self._tenth() != self._last_tenth:
            self._last_tenth = self._tenth()
            print(f"  {what}{self._count()}, {elapsed:.0f} s", file=self.stream, flush=True)
