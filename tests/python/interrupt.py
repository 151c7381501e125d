"""Runs a script in a child Python, sends it SIGINT once it says it started, and returns how it ended."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

# A shell may start the tests with SIGINT ignored, which a child inherits: Python's handler back first.
_RESTORE_HANDLER = "import signal\nsignal.signal(signal.SIGINT, signal.default_int_handler)\n"


def interrupted(script: Path, body: str, started: str, timeout: float) -> tuple[int, str]:
    """Write ``body`` to ``script``, run it, wait for the line ``started``, send SIGINT, and return the
    child's exit code and the rest of its output (within ``timeout`` seconds; no process is left behind)."""
    script.write_text(_RESTORE_HANDLER + body)
    process = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline().strip() == started
        process.send_signal(signal.SIGINT)
        out, _ = process.communicate(timeout=timeout)
    finally:
        process.kill()  # no process left behind when the interrupt failed
    return process.returncode, out
