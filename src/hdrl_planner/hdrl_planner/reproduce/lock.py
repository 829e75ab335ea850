"""One lock per trial: ``runs/reproduce/<trial_id>.lock``, held with ``flock`` while the trial runs.

A second ``hdrl reproduce --run`` on the same runs directory (another terminal, an overlapping
``--only`` or ``--seeds``) finds the lock held and skips the trial (:class:`TrialBusy`) instead of
training it twice (and one that takes the lock after the other finished the trial does nothing:
:func:`.trial.not_done_yet`), and ``--status`` counts the trials whose lock is held as running.
The lock goes with the process that holds it (a killed trial leaves no stale lock, only the
file); on shared storage it holds as far as that storage's ``flock`` does.  The holder writes its
process id and host name into the file (:func:`lock_holder`), so that ``--status`` can say which
process to stop (``kill PID``: a SIGTERM stops its training at the end of the episode, with a
checkpoint).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import time
from pathlib import Path


class TrialBusy(RuntimeError):
    """Another process holds the trial's lock (it is training or evaluating it now)."""


def lock_path(runs_root: str | Path, trial_id: str) -> Path:
    return Path(runs_root) / f"{trial_id}.lock"


PROBE_GRACE_S = 0.5  # a held lock is retried this long: an --status probe holds it for microseconds


@contextlib.contextmanager
def trial_lock(runs_root: str | Path, trial_id: str):
    """Hold the trial's lock exclusively, or raise :class:`TrialBusy` (after ``PROBE_GRACE_S``)."""
    path = lock_path(runs_root, trial_id)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a+") as fh:
        deadline = time.monotonic() + PROBE_GRACE_S
        while True:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() >= deadline:
                    raise TrialBusy(f"{trial_id}: another process is running it ({path}); skipped") from None
                time.sleep(0.05)
        fh.truncate(0)  # "a+": the write below goes to the (new) end, the start
        fh.write(f"{os.getpid()} {socket.gethostname()}\n")
        fh.flush()
        try:
            yield path
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def lock_holder(runs_root: str | Path, trial_id: str) -> tuple[int, str] | None:
    """(process id, host name) the holder of the trial's lock wrote, or None (no file, a lock of an
    older version, which wrote nothing).  Meaningful while :func:`is_running` says it is held."""
    try:
        pid, host = lock_path(runs_root, trial_id).read_text().split()
        return int(pid), host
    except (OSError, ValueError):
        return None


def is_running(runs_root: str | Path, trial_id: str) -> bool:
    """Some process holds the trial's lock now.  A probe: it takes and drops the lock when it is free,
    and a trial starting in that instant waits for it (``PROBE_GRACE_S``) instead of skipping."""
    path = lock_path(runs_root, trial_id)
    if not path.is_file():
        return False
    with open(path, "a+") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(fh, fcntl.LOCK_UN)
        return False
