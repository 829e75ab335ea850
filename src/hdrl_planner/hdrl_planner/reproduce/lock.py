"""One lock per trial: ``runs/reproduce/<trial_id>.lock``, held with ``flock`` while the trial runs.

A second ``hdrl reproduce --run`` on the same runs directory (another terminal, an overlapping
``--only`` or ``--seeds``) finds the lock held and skips the trial (:class:`TrialBusy`) instead of
training it twice (and one that takes the lock after the other finished the trial does nothing:
:func:`.trial.not_done_yet`), and ``--status`` counts the trials whose lock is held as running.
The lock goes with the process that holds it (a killed trial leaves no stale lock, only the
file); on shared storage it holds as far as that storage's ``flock`` does.  The holder writes its
process id and host name into the file, and those of the sweep it runs for (:func:`lock_holder`),
so that ``--status`` can say which process to stop: ``kill`` of the sweep's process (a serial
sweep's is the holder itself, a Ray sweep's is its driver) stops the training at the end of its
episode, with a checkpoint.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import time
from dataclasses import dataclass
from pathlib import Path


class TrialBusy(RuntimeError):
    """Another process holds the trial's lock (it is training or evaluating it now)."""


def lock_path(runs_root: str | Path, trial_id: str) -> Path:
    return Path(runs_root) / f"{trial_id}.lock"


PROBE_GRACE_S = 0.5  # a held lock is retried this long: an --status probe holds it for microseconds


@dataclass(frozen=True)
class LockHolder:
    """Who holds a trial's lock: the process (``pid`` on ``host``) and the sweep it runs the trial
    for (``sweep_pid`` on ``sweep_host``: the same process for a serial sweep, the driver on Ray)."""

    pid: int
    host: str
    sweep_pid: int
    sweep_host: str


@contextlib.contextmanager
def trial_lock(runs_root: str | Path, trial_id: str, sweep: tuple[int, str] | None = None):
    """Hold the trial's lock exclusively, or raise :class:`TrialBusy` (after ``PROBE_GRACE_S``).
    ``sweep``: (process id, host name) of the sweep's process, when it is not this one (Ray)."""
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
        here = (os.getpid(), socket.gethostname())
        sweep_pid, sweep_host = sweep or here
        fh.write(f"{here[0]} {here[1]} {sweep_pid} {sweep_host}\n")
        fh.flush()
        try:
            yield path
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def lock_holder(runs_root: str | Path, trial_id: str) -> LockHolder | None:
    """What the holder of the trial's lock wrote, or None (no file, a lock of an older version,
    which wrote nothing; one that wrote only its own pid and host ran for its own sweep).
    Meaningful while :func:`is_running` says it is held."""
    try:
        fields = lock_path(runs_root, trial_id).read_text().split()
        pid, host = int(fields[0]), fields[1]
        sweep_pid, sweep_host = (int(fields[2]), fields[3]) if len(fields) >= 4 else (pid, host)
    except (OSError, ValueError, IndexError):
        return None
    return LockHolder(pid, host, sweep_pid, sweep_host)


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
