"""A polite stop for a long training: SIGTERM ends it at the end of the current episode, with a checkpoint.

A job scheduler at its time limit (Slurm), ``docker stop``, systemd and a plain ``kill`` send
SIGTERM and, after a grace period, SIGKILL.  Python's default for SIGTERM ends the process at once,
so a training loses the episodes since its last checkpoint (up to ``checkpoint_every``: minutes of
a paper-preset run).  While :func:`stop_on_sigterm` is active, the first SIGTERM only asks the
training loop to stop: it finishes the episode, writes a checkpoint and raises
:class:`StopRequested`, and ``--resume`` continues from exactly there.  A second SIGTERM stops at
once (the last checkpoint stays).  SIGINT (Ctrl-C) is left as it is: it stops at once.

Signal handlers can only be set in the main thread; elsewhere (a Ray Tune trial runs in a worker
thread) the context sets no handler and SIGTERM keeps its previous meaning.  Such a training is
asked to stop by its caller instead: ``stop_on_sigterm(asked=...)`` polls a function once per
episode (a Ray sweep's driver catches the SIGTERM and its trials read it from a :class:`StopBoard`
actor, :mod:`hdrl_planner.reproduce.sweep`).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Callable, Iterator

#: The exit status of a process stopped by SIGTERM (128 + 15), as a shell reports it.
EXIT_SIGTERM = 128 + signal.SIGTERM


class StopRequested(KeyboardInterrupt):
    """The training stopped on SIGTERM.  A KeyboardInterrupt, so that whatever cleans up after
    Ctrl-C (closing files, the ROS backend's nodes, a sweep's summary) does so here too."""


class StopFlag:
    """Whether a SIGTERM asked the training to stop (``requested``); ``asked``, when given, is a
    second source, read by :meth:`poll`."""

    def __init__(self, asked: Callable[[], bool] | None = None) -> None:
        self.requested = False
        self.asked = asked

    def poll(self) -> bool:
        """``requested``, after asking ``asked`` (once per episode: it may be a remote call)."""
        if not self.requested and self.asked is not None and self.asked():
            self.requested = True
        return self.requested


class StopBoard:
    """Where a sweep's driver posts its stop for trials in other processes (a Ray actor in
    :func:`hdrl_planner.reproduce.sweep.run_ray`; a plain object in tests)."""

    def __init__(self) -> None:
        self._requested = False

    def request(self) -> None:
        self._requested = True

    def requested(self) -> bool:
        return self._requested


@contextlib.contextmanager
def stop_on_sigterm(asked: Callable[[], bool] | None = None) -> Iterator[StopFlag]:
    """Within: the first SIGTERM sets ``flag.requested``, the second raises :class:`StopRequested`
    where the program is.  The previous handler is restored on exit.  ``asked``: see
    :class:`StopFlag` (it works in any thread)."""
    flag = StopFlag(asked)
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return

    def on_sigterm(signum, frame) -> None:
        if flag.requested:
            raise StopRequested("a second SIGTERM: stopped at once")
        flag.requested = True

    previous = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        yield flag
    finally:  # a handler set outside Python (None) cannot be put back: the default then
        signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)
