"""SIGTERM to a training process once it is far enough (tests of the polite stop,
hdrl_planner.learning.stopping): the learning tests' ``hdrl train`` and the planner tests' serial
``hdrl reproduce --run``."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from typing import Callable


def sigterm_when(proc: subprocess.Popen, ready: Callable[[], bool], timeout_s: float = 240.0) -> str:
    """Wait (at most ``timeout_s``) until ``ready()``, send ``proc`` one SIGTERM and wait for it to
    exit; its stderr.  ``proc`` runs in its own session (``start_new_session=True``), with stderr
    piped as text: should it hang, its whole group is killed and the test fails on its exit status."""
    try:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not ready():
            time.sleep(0.02)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
        return err
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
