"""pytest fixtures for the ROS infrastructure tests: import them into a test module with
``from ros_helpers.fixtures import ros_env_vars  # noqa: F401``."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

HELPERS = Path(__file__).resolve().parent
REPO = HELPERS.parents[1]
TALKER = HELPERS / "talker.py"

# This project's tests own ROS_DOMAIN_ID 21..29 (other work on the machine uses other domains).
DOMAINS = range(21, 30)


def talker_cmd(*args: str) -> list[str]:
    return [sys.executable, str(TALKER), *args]


@pytest.fixture
def ros_env_vars(request, tmp_path, monkeypatch):
    """Loopback-only discovery, a per-test temporary ROS_LOG_DIR, and the test module's domain.

    The module picks its domain with ``ROS_TEST_DOMAIN = 2x`` (21..29); default 21.
    Returns the domain id.
    """
    domain = int(getattr(request.module, "ROS_TEST_DOMAIN", 21))
    assert domain in DOMAINS, f"tests must use ROS_DOMAIN_ID 21..29, not {domain}"
    log_dir = tmp_path / "ros_log"
    log_dir.mkdir()
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_LOG_DIR", str(log_dir))
    monkeypatch.delenv("HDRL_DISCOVERY_RANGE", raising=False)
    return domain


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
