"""One ``hdrl bringup`` graph per ROS domain on this machine: :func:`claim_domain`.

Why: every bringup graph uses the same node names and the same (root-namespace) topic names --
that is the external contract a user of a single graph sees (``ros2 topic echo /uav/pose``, the
bag's topic names).  Two such graphs on one ``ROS_DOMAIN_ID`` would hear each other: the nodes
would take commands from both planners and the recorders would record both missions.  With the
default discovery range LOCALHOST (:func:`hdrl_planner.ros.ros_env`), a graph can
only ever meet graphs of this machine, so a machine-wide lock per domain is enough to keep them
apart:

* bringup takes an exclusive ``flock`` on ``<tmp>/hdrl-ros-domains/domain-<D>.lock`` for the
  requested domain D and holds it until it exits (the kernel drops it even after SIGKILL, so a
  lock is never stale);
* when another bringup holds D, it takes the next domain (D+1, D+2, ..., wrapping, 0..232) whose
  lock is free and on which a short probe sees no ROS node at all, runs the whole graph there and
  says so on stderr (``bringup: ROS_DOMAIN_ID 71 is in use by another hdrl bringup (pid 1234) on
  this machine; this graph runs on ROS_DOMAIN_ID 72``).

Topic names, node names, record layouts and bags stay exactly those of a single graph.  Not
covered: a graph started by hand (``hdrl run`` of each node) on the same domain, which takes no
lock; ``hdrl episode --backend ros`` puts its nodes under a private namespace instead
(:func:`hdrl_planner.ros.lockstep.make_ros_sim`).
"""

from __future__ import annotations

import fcntl
import itertools
import os
import tempfile
import time
from collections.abc import Callable, Iterable
from pathlib import Path

MAX_DOMAIN = 232  # ros_env's bound (Fast DDS ports for LOCALHOST discovery)


def lock_dir() -> Path:
    return Path(tempfile.gettempdir()) / "hdrl-ros-domains"


class DomainLock:
    """An exclusive flock on one domain's lock file (released by :meth:`release` or at exit)."""

    def __init__(self, domain: int, fd: int, path: Path) -> None:
        self.domain, self._fd, self.path = domain, fd, path

    def release(self) -> None:
        fd, self._fd = self._fd, None
        if fd is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_UN)
            finally:
                os.close(fd)

    def __enter__(self) -> DomainLock:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def try_lock(domain: int, directory: Path | None = None) -> DomainLock | None:
    """The lock of ``domain``, or None when another process holds it."""
    directory = lock_dir() if directory is None else Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"domain-{domain}.lock"
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)  # O_CLOEXEC by default: children do not inherit it
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()}\n".encode())
    return DomainLock(domain, fd, path)


def holder(domain: int, directory: Path | None = None) -> str:
    """The pid written into a domain's lock file by its holder ("?" if unknown)."""
    import time

    directory = lock_dir() if directory is None else Path(directory)
    for _ in range(20):  # the holder truncates, then writes its pid: wait out that gap (at most 0.2 s)
        try:
            pid = (directory / f"domain-{domain}.lock").read_text().strip()
        except OSError:
            return "?"
        if pid:
            return pid
        time.sleep(0.01)
    return "?"


def domain_has_nodes(domain: int, wait_s: float = 1.0) -> bool:
    """Whether a probe node on ``domain`` sees any other ROS node within ``wait_s``."""
    from hdrl_interfaces.rosenv import ros_env

    ros_env(env=os.environ)
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
    try:
        name = f"_hdrl_domain_probe_{os.getpid()}"
        node = rclpy.create_node(name, context=ctx, start_parameter_services=False, enable_rosout=False)
        try:
            deadline = time.monotonic() + wait_s
            while True:
                if any(n != name for n, _ in node.get_node_names_and_namespaces()):
                    return True
                if time.monotonic() >= deadline:
                    return False
                time.sleep(0.05)
        finally:
            node.destroy_node()
    finally:
        ctx.try_shutdown()


def candidates(requested: int) -> Iterable[int]:
    """The other domains, in the order they are tried: requested + 1, ..., 232, 0, ..., requested - 1."""
    return itertools.chain(range(requested + 1, MAX_DOMAIN + 1), range(0, requested))


def claim_domain(requested: int, *, directory: Path | None = None,
                 in_use: Callable[[int], bool] = domain_has_nodes) -> tuple[DomainLock, str | None]:
    """Lock ``requested``, or the first free other domain (see the module docstring).

    Returns (the lock, whose ``domain`` the graph must use; a note for the user when it is not
    the requested one, else None).  RuntimeError when no domain is free.
    """
    lock = try_lock(requested, directory)
    if lock is not None:
        return lock, None
    who = holder(requested, directory)
    for domain in candidates(requested):
        lock = try_lock(domain, directory)
        if lock is None:
            continue
        if in_use(domain):
            lock.release()
            continue
        return lock, (f"ROS_DOMAIN_ID {requested} is in use by another hdrl bringup (pid {who}) on this "
                      f"machine; this graph runs on ROS_DOMAIN_ID {domain}")
    raise RuntimeError(f"ROS_DOMAIN_ID {requested} is in use by another hdrl bringup (pid {who}) and no other "
                       "domain is free")
