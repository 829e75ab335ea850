"""Helpers for the ROS tests (tests/ros/): process and line-reading utilities and the talker
command.  Plain functions, no pytest: ``supervise.py`` imports it as a script.  The fixtures
(``ros_env_vars``) are in ``conftest.py`` next to it.  A test module imports it as
``from helpers import LineReader``: pytest puts this folder on ``sys.path``."""

from __future__ import annotations

import sys
from pathlib import Path

HELPERS = Path(__file__).resolve().parent
REPO = HELPERS.parents[1]
TALKER = HELPERS / "talker.py"


def talker_cmd(*args: str) -> list[str]:
    return [sys.executable, str(TALKER), *args]


def pid_alive(pid: int) -> bool:
    """True if ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
        return state != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


def group_members(pgid: int) -> list[int]:
    """Live pids whose process group is ``pgid`` (Linux /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except (FileNotFoundError, ProcessLookupError, PermissionError):
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            out.append(int(entry.name))
    return out


class LineReader:
    """Collects a subprocess's stdout lines in a thread; :meth:`wait_for` a matching line."""

    def __init__(self, proc):
        import queue
        import threading

        self.proc, self.lines, self._q = proc, [], queue.Queue()
        self._thread = threading.Thread(target=self._pump, daemon=True)
        self._thread.start()

    def _pump(self):
        for line in self.proc.stdout:
            self._q.put(line)
        self._q.put(None)

    def wait_for(self, pattern: str, timeout: float):
        """The first new line matching regex ``pattern`` (re.Match), or None on timeout/EOF."""
        import queue
        import re
        import time

        deadline = time.monotonic() + timeout
        while True:
            try:
                line = self._q.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                return None
            if line is None:
                return None
            self.lines.append(line)
            m = re.search(pattern, line)
            if m:
                return m

    def text(self) -> str:
        return "".join(self.lines)
