"""A small process supervisor for the ROS 2 graph (this project's stand-in for ``ros2 launch``).

Each node runs as its own OS process, in its own process group (``start_new_session=True``), with
``ROS_DOMAIN_ID``, ``ROS_LOG_DIR`` and ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (the user's, LOCALHOST when
unset) in its environment.  Its stdout and stderr go to ``<run_dir>/logs/<name>.log`` and (``echo=True``) to our
stdout, each line prefixed with ``[name]``.

Typical use::

    specs = [NodeSpec("uav_sim", command_for("uav_sim", "uav_sim_node")),
             NodeSpec("planner", command_for("hdrl_planner", "planner"), may_exit=True)]
    with Supervisor(specs, run_dir, domain_id=21) as sup:    # start_all(): start + wait ready
        sup.wait(["planner"])                                 # planner done, or NodeExitedError
    # leaving the block stops every process group: SIGINT, wait, SIGTERM, wait, SIGKILL

Readiness: a process is up when its ROS node name (``NodeSpec.ros_name``, default ``/<name>``)
appears in the ROS graph seen by a probe node of ours (own rclpy context, same domain), plus the
optional ``NodeSpec.ready`` check.  A process that exits before :meth:`Supervisor.stop` (and is not
``may_exit``) raises :class:`NodeExitedError`, naming it and quoting its last log lines.

Orphans: :meth:`Supervisor.stop` signals whole process groups, so grandchildren go too.  On Linux
each child also gets ``PR_SET_PDEATHSIG=SIGTERM`` (set by a tiny exec wrapper), so even a supervisor
killed with SIGKILL takes its children along.  That signal is tied to the thread that started the
child: call :meth:`Supervisor.start` from a long-lived thread (normally the main thread).

Ctrl-C: SIGINT to the supervisor raises KeyboardInterrupt as usual; the context manager then stops
everything.  :func:`run_supervised` wraps that and returns 130.  A second Ctrl-C during shutdown
skips the remaining grace periods (straight to SIGKILL); it never leaves children behind.
"""

from __future__ import annotations

import collections
import datetime as _dt
import itertools
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from hdrl_interfaces.rosenv import ros_env

__all__ = [
    "NodeExitedError", "NodeNotReadyError", "NodeSpec", "Supervisor", "SupervisorError",
    "make_run_dir", "run_supervised",
]

# Runs between fork and the real command: parent-death signal, then exec (same pid, same group).
_PDEATHSIG_EXEC = (
    "import ctypes, os, signal, sys\n"
    "ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG\n"
    "if os.getppid() != int(sys.argv[1]):\n"
    "    sys.exit(125)  # the supervisor is already gone\n"
    "os.execvp(sys.argv[2], sys.argv[2:])\n"
)


_PROBES = itertools.count()


class SupervisorError(RuntimeError):
    """A supervised process failed (base class)."""


class NodeExitedError(SupervisorError):
    """A process exited while it should have been running."""

    def __init__(self, name: str, returncode: int, log_path: Path | None, tail: Sequence[str]):
        self.name, self.returncode, self.log_path, self.tail = name, returncode, log_path, list(tail)
        super().__init__(_with_tail(
            f"node '{name}' exited early with {_describe_rc(returncode)}"
            + (f" (log: {log_path})" if log_path else ""), tail))


class NodeNotReadyError(SupervisorError):
    """A process did not come up (its node never appeared in the ROS graph) in time."""

    def __init__(self, name: str, timeout: float, reason: str, log_path: Path | None,
                 tail: Sequence[str]):
        self.name, self.timeout, self.reason, self.log_path, self.tail = (
            name, timeout, reason, log_path, list(tail))
        super().__init__(_with_tail(
            f"node '{name}' did not come up within {timeout:g} s: {reason}"
            + (f" (log: {log_path})" if log_path else ""), tail))


def _describe_rc(rc: int) -> str:
    if rc < 0:
        try:
            return f"signal {signal.Signals(-rc).name}"
        except ValueError:
            return f"signal {-rc}"
    return f"exit code {rc}"


def _with_tail(msg: str, tail: Sequence[str]) -> str:
    if not tail:
        return msg + "; it printed nothing"
    return msg + "; last output lines:\n" + "\n".join("    " + line for line in tail)


@dataclass
class NodeSpec:
    """One supervised process.

    name:      label (log file ``logs/<name>.log``, output prefix, error messages).
    cmd:       argv to execute (e.g. from :func:`hdrl_planner.ros.run.command_for`).
    ros_name:  fully qualified ROS node name that marks it ready (default ``/<name>``);
               ``None`` means "ready once started" (not a ROS process).
    env:       extra environment variables (over ours and the ROS ones).
    ready:     optional extra readiness check, ``ready(probe_node) -> bool`` (e.g. a topic exists).
    may_exit:  exiting with code 0 before stop() is not an error (e.g. the planner at mission end).
    stage:     :meth:`Supervisor.start_all` (and the context manager) starts stage 0, waits until
               it is up, then stage 1, ... (e.g. the recorder before the nodes it records).
    stop_order: lower values are stopped first; equal values are stopped together.
    """

    name: str
    cmd: Sequence[str]
    ros_name: str | None = ""
    env: Mapping[str, str] = field(default_factory=dict)
    cwd: str | os.PathLike | None = None
    ready: Callable[[Any], bool] | None = None
    may_exit: bool = False
    stage: int = 0
    stop_order: int = 0

    def __post_init__(self) -> None:
        if not self.name or "/" in self.name or self.name.startswith("."):
            raise ValueError(f"bad node label {self.name!r}")
        if self.ros_name == "":
            self.ros_name = "/" + self.name
        if self.ros_name is not None and not self.ros_name.startswith("/"):
            self.ros_name = "/" + self.ros_name
        self.cmd = [str(c) for c in self.cmd]
        if not self.cmd:
            raise ValueError(f"node '{self.name}': empty command")


class _Child:
    """A started process, its output pump and its last lines."""

    def __init__(self, spec: NodeSpec, popen: subprocess.Popen, log_path: Path,
                 echo: IO[str] | None, echo_lock: threading.Lock, tail_lines: int):
        self.spec, self.popen, self.log_path = spec, popen, log_path
        self.pid = popen.pid
        self.tail: collections.deque[str] = collections.deque(maxlen=tail_lines)
        self.ready = spec.ros_name is None
        self.stop_signal: str | None = None   # what it took to stop it (for reports and tests)
        self._echo, self._echo_lock = echo, echo_lock
        self._log = log_path.open("a", encoding="utf-8", errors="replace")
        self._thread = threading.Thread(target=self._pump, name=f"pump-{spec.name}", daemon=True)
        self._thread.start()

    def _pump(self) -> None:
        prefix = f"[{self.spec.name}] "
        assert self.popen.stdout is not None
        for raw in iter(self.popen.stdout.readline, b""):
            line = raw.decode("utf-8", errors="replace").rstrip("\r\n")
            self.tail.append(line)
            try:
                self._log.write(line + "\n")
                self._log.flush()
            except ValueError:  # closed after a timeout in close(); keep draining the pipe
                pass
            if self._echo is not None:
                with self._echo_lock:
                    try:
                        self._echo.write(prefix + line + "\n")
                        self._echo.flush()
                    except (ValueError, OSError):
                        pass

    def close(self, timeout: float = 2.0) -> None:
        self._thread.join(timeout)
        try:
            self._log.close()
        except OSError:
            pass
        if not self._thread.is_alive() and self.popen.stdout is not None:
            self.popen.stdout.close()

    def tail_lines(self, wait: float = 0.2) -> list[str]:
        """Last output lines; after an exit, give the pump a moment to drain the pipe."""
        if self.popen.poll() is not None:
            self._thread.join(wait)
        return list(self.tail)


def make_run_dir(root: str | os.PathLike = "runs", stamp: str | None = None) -> Path:
    """Create and return ``<root>/<YYYYmmdd-HHMMSS>`` (``-2``, ``-3``... if it exists)."""
    stamp = stamp or _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    for i in range(1, 1000):
        path = root / (stamp if i == 1 else f"{stamp}-{i}")
        try:
            path.mkdir()
            return path
        except FileExistsError:
            continue
    raise SupervisorError(f"cannot create a run directory under {root}")


class Supervisor:
    """Start, watch and stop a set of node processes (see the module docstring)."""

    def __init__(self, nodes: Iterable[NodeSpec], run_dir: str | os.PathLike, *,
                 domain_id: int | None = None, ros_log_dir: str | os.PathLike | None = None,
                 echo: bool | IO[str] = True, ready_timeout: float = 30.0,
                 sigint_timeout: float = 5.0, sigterm_timeout: float = 3.0,
                 tail_lines: int = 20, pdeathsig: bool = True, poll_interval: float = 0.05):
        self.specs: dict[str, NodeSpec] = {}
        for spec in nodes:
            if spec.name in self.specs:
                raise ValueError(f"two nodes named '{spec.name}'")
            self.specs[spec.name] = spec
        self.run_dir = Path(run_dir)
        self.log_dir = self.run_dir / "logs"
        self.ros_log_dir = Path(ros_log_dir) if ros_log_dir else self.run_dir / "ros_log"
        if domain_id is None:
            domain_id = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
        self.domain_id = int(domain_id)
        self.echo: IO[str] | None = (sys.stdout if echo is True else (echo or None))
        self.ready_timeout = ready_timeout
        self.sigint_timeout, self.sigterm_timeout = sigint_timeout, sigterm_timeout
        self.tail_lines = tail_lines
        self.pdeathsig = pdeathsig and sys.platform.startswith("linux")
        self.poll_interval = poll_interval
        self.children: dict[str, _Child] = {}
        self.returncodes: dict[str, int] = {}
        self._echo_lock = threading.Lock()
        self._stopping = False
        self._hurry = False
        self._probe_ctx = None
        self._probe_node = None

    # ---- environment ------------------------------------------------------------------------
    def child_env(self, spec: NodeSpec) -> dict[str, str]:
        """Our environment + ``spec.env`` + the ROS variables (domain and log dir: ``spec.env`` cannot
        change them; the discovery range is the user's, LOCALHOST when unset)."""
        env = dict(os.environ)
        env.update({k: str(v) for k, v in spec.env.items()})
        ros_env(self.domain_id, self.ros_log_dir, env)
        env["PYTHONUNBUFFERED"] = "1"
        return env

    # ---- start ----------------------------------------------------------------------------------
    def start(self, names: Iterable[str] | None = None) -> Supervisor:
        """Start the named processes (default: all not yet started), in spec order."""
        names = list(self.specs) if names is None else list(names)
        self._check_names(names)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.ros_log_dir.mkdir(parents=True, exist_ok=True)
        for name in names:
            if name in self.children:
                continue
            spec = self.specs[name]
            cmd = list(spec.cmd)
            if self.pdeathsig:
                cmd = [sys.executable, "-c", _PDEATHSIG_EXEC, str(os.getpid()), *cmd]
            log_path = self.log_dir / f"{name}.log"
            try:
                popen = subprocess.Popen(
                    cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                    env=self.child_env(spec), cwd=spec.cwd, start_new_session=True)
            except OSError as exc:
                self.stop()
                raise SupervisorError(f"node '{name}': cannot start {spec.cmd[0]!r}: {exc}") from exc
            self.children[name] = _Child(spec, popen, log_path, self.echo, self._echo_lock,
                                         self.tail_lines)
        return self

    def start_all(self) -> Supervisor:
        """Start every node stage by stage (``NodeSpec.stage``), waiting for each to be up."""
        for stage in sorted({s.stage for s in self.specs.values()}):
            names = [n for n, s in self.specs.items() if s.stage == stage]
            self.start(names)
            self.wait_ready(names)
        return self

    def _check_names(self, names: Iterable[str]) -> None:
        unknown = [n for n in names if n not in self.specs]
        if unknown:
            raise ValueError(f"unknown node(s) {unknown}; known: {list(self.specs)}")

    # ---- watching -------------------------------------------------------------------------------
    def pids(self) -> dict[str, int]:
        return {name: child.pid for name, child in self.children.items()}

    def log_path(self, name: str) -> Path:
        return self.log_dir / f"{name}.log"

    def tail(self, name: str) -> list[str]:
        return self.children[name].tail_lines()

    def alive(self, name: str) -> bool:
        child = self.children.get(name)
        return child is not None and child.popen.poll() is None

    def check(self, allow: Iterable[str] = ()) -> None:
        """Raise NodeExitedError if a started process exited that should still be running.

        Exits of ``may_exit`` nodes, and of the names in ``allow``, are only recorded.
        """
        allow = set(allow)
        for name, child in self.children.items():
            rc = child.popen.poll()
            if rc is None:
                continue
            self.returncodes[name] = rc
            if self._stopping or name in allow or (child.spec.may_exit and rc == 0):
                continue
            raise NodeExitedError(name, rc, child.log_path, child.tail_lines())

    def _probe(self):
        """Our own node (own rclpy context, no signal handlers) used to look at the graph."""
        if self._probe_node is None:
            ros_env(env=os.environ)
            if not os.environ.get("ROS_LOG_DIR"):
                ros_env(log_dir=self.ros_log_dir, env=os.environ)
            import rclpy
            from rclpy.signals import SignalHandlerOptions

            ctx = rclpy.Context()
            rclpy.init(context=ctx, domain_id=self.domain_id,
                       signal_handler_options=SignalHandlerOptions.NO)
            self._probe_ctx = ctx
            self._probe_node = rclpy.create_node(f"_hdrl_supervisor_probe_{os.getpid()}_{next(_PROBES)}",
                                                 context=ctx,
                                                 start_parameter_services=False,
                                                 enable_rosout=False)
        return self._probe_node

    def graph_node_names(self) -> set[str]:
        """Fully qualified names of the nodes in the ROS graph, as our probe sees it."""
        node = self._probe()
        return {(ns.rstrip("/") + "/" + name) for name, ns in node.get_node_names_and_namespaces()}

    def wait_ready(self, names: Iterable[str] | None = None, timeout: float | None = None) -> None:
        """Block until the named started processes are up (default: all started).

        Raises NodeNotReadyError (naming the first node that is not up) after ``timeout``
        (default ``ready_timeout``), or NodeExitedError as soon as one exits.
        """
        names = list(self.children) if names is None else list(names)
        self._check_names(names)
        missing = [n for n in names if n not in self.children]
        if missing:
            raise SupervisorError(f"wait_ready: not started: {missing}")
        timeout = self.ready_timeout if timeout is None else timeout
        deadline = time.monotonic() + timeout
        pending = [n for n in names if not self.children[n].ready]
        seen: set[str] = set()
        while True:
            self.check()
            if pending:
                seen = self.graph_node_names()
            for name in list(pending):
                child = self.children[name]
                if child.spec.may_exit and child.popen.poll() == 0:
                    pending.remove(name)  # already done (check() accepted the exit)
                elif child.spec.ros_name in seen and (
                        child.spec.ready is None or child.spec.ready(self._probe())):
                    child.ready = True
                    pending.remove(name)
            if not pending:
                return
            if time.monotonic() >= deadline:
                name = pending[0]
                child = self.children[name]
                if child.spec.ros_name not in seen:
                    others = sorted(n for n in seen if not n.startswith("/_hdrl_supervisor_probe"))
                    reason = (f"ROS node '{child.spec.ros_name}' not in the graph "
                              f"(domain {self.domain_id}; nodes seen: {others or 'none'})")
                else:
                    reason = "its readiness check never passed"
                raise NodeNotReadyError(name, timeout, reason, child.log_path, child.tail_lines())
            time.sleep(self.poll_interval)

    def wait(self, names: Iterable[str] | None = None, timeout: float | None = None) -> dict[str, int]:
        """Block until the named processes (default: all started) have exited; return their codes.

        Any other process exiting meanwhile (unless ``may_exit`` with code 0) raises
        NodeExitedError; ``timeout`` (seconds) raises TimeoutError.
        """
        names = list(self.children) if names is None else list(names)
        self._check_names(names)
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            self.check(allow=names)
            done = {n: self.children[n].popen.poll() for n in names}
            if all(rc is not None for rc in done.values()):
                return {n: int(rc) for n, rc in done.items()}  # type: ignore[arg-type]
            if deadline is not None and time.monotonic() >= deadline:
                running = [n for n, rc in done.items() if rc is None]
                raise TimeoutError(f"still running after {timeout:g} s: {', '.join(running)}")
            time.sleep(self.poll_interval)

    # ---- stop ----------------------------------------------------------------------------------
    def stop(self) -> dict[str, int]:
        """Stop every process group (in ``stop_order``): SIGINT, wait, SIGTERM, wait, SIGKILL.

        Safe to call more than once.  Returns every child's exit code.
        """
        self._stopping = True
        restore = self._defer_signals()
        try:
            orders = sorted({c.spec.stop_order for c in self.children.values()})
            for order in orders:
                group = [c for c in self.children.values() if c.spec.stop_order == order]
                self._stop_group(group)
            for child in self.children.values():
                child.close()
                self.returncodes[child.spec.name] = child.popen.returncode
        finally:
            self._close_probe()
            restore()
        return dict(self.returncodes)

    def _stop_group(self, group: list[_Child]) -> None:
        for sig, grace in ((signal.SIGINT, self.sigint_timeout), (signal.SIGTERM, self.sigterm_timeout),
                           (signal.SIGKILL, 5.0)):
            running = [c for c in group if c.popen.poll() is None]
            if not running:
                break
            for child in running:
                child.stop_signal = sig.name
                _killpg(child.pid, sig)
            deadline = time.monotonic() + grace
            while any(c.popen.poll() is None for c in running):
                if time.monotonic() >= deadline or (self._hurry and sig != signal.SIGKILL):
                    break
                time.sleep(0.02)
        for child in group:
            if child.popen.poll() is None:  # not even SIGKILL worked within 5 s (zombie/D state)
                child.popen.wait()
            if child.stop_signal is None:
                child.stop_signal = "exited"
            # the leader is gone; make sure nothing else of its group survives it
            _killpg(child.pid, signal.SIGKILL)

    def _defer_signals(self) -> Callable[[], None]:
        """During stop(): Ctrl-C/SIGTERM only hurry the shutdown up (no KeyboardInterrupt)."""
        if threading.current_thread() is not threading.main_thread():
            return lambda: None

        def hurry(signum, frame):
            self._hurry = True

        old = {s: signal.signal(s, hurry) for s in (signal.SIGINT, signal.SIGTERM)}
        return lambda: [signal.signal(s, h) for s, h in old.items()]

    def _close_probe(self) -> None:
        node, ctx = self._probe_node, self._probe_ctx
        self._probe_node = self._probe_ctx = None
        if node is not None:
            try:
                node.destroy_node()
            finally:
                if ctx is not None and ctx.ok():
                    ctx.try_shutdown()

    # ---- context manager --------------------------------------------------------------------
    def __enter__(self) -> Supervisor:
        """start_all(); on any failure (or Ctrl-C) everything started is stopped again."""
        self._old_sigterm = None
        if threading.current_thread() is threading.main_thread():
            # SIGTERM to the supervisor behaves like Ctrl-C: unwind and stop the children; a mask
            # inherited from the parent must not hold these signals back
            self._old_sigterm = signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            self.start_all()
        except BaseException:
            self.__exit__(*sys.exc_info())
            raise
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            self.stop()
        finally:
            if getattr(self, "_old_sigterm", None) is not None:
                signal.signal(signal.SIGTERM, self._old_sigterm)
                self._old_sigterm = None
        return False


def _raise_keyboard_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")


def _killpg(pgid: int, sig: int) -> None:
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def run_supervised(specs: Sequence[NodeSpec], run_dir: str | os.PathLike, *, wait_for: Sequence[str] = (),
                   out: IO[str] | None = None, must_stop_cleanly: Sequence[str] = (), **kwargs) -> int:
    """Start ``specs``, wait until they are up, then until the ``wait_for`` processes exit (or until
    Ctrl-C / SIGTERM if empty), and stop everything.

    Returns 0 when the awaited processes all exited with 0 and the ``must_stop_cleanly`` ones exited
    with 0 when stopped (e.g. the recorder, which fails when it cannot close its bag), 1 when one
    failed or a node exited early / did not come up (the reason is printed to ``out``, default
    stderr), 130 on Ctrl-C.
    """
    out = out or sys.stderr
    try:
        with Supervisor(specs, run_dir, **kwargs) as sup:
            up = ", ".join(f"{n} (pid {pid})" for n, pid in sup.pids().items())
            print(f"supervisor: up: {up}; logs in {sup.log_dir}", file=out, flush=True)
            codes: dict[str, int] = {}
            if wait_for:
                codes = sup.wait(wait_for)
            else:
                while True:
                    sup.check()
                    time.sleep(0.1)
        bad = {n: rc for n, rc in codes.items() if rc != 0}
        bad.update({n: rc for n in must_stop_cleanly if (rc := sup.returncodes.get(n)) not in (0, None)})
        if bad:
            print("supervisor: " + ", ".join(f"'{n}' exited with {_describe_rc(rc)}"
                                             for n, rc in bad.items()), file=out)
            for n in bad:
                if n in must_stop_cleanly and n in sup.children:
                    print(_with_tail(f"supervisor: '{n}' (log: {sup.log_path(n)})", sup.tail(n)), file=out)
            return 1
        return 0
    except KeyboardInterrupt:
        print("supervisor: interrupted, all nodes stopped", file=out)
        return 130
    except SupervisorError as exc:
        print(f"supervisor: error: {exc}", file=out)
        return 1
