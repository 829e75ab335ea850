"""``hdrl run <package> <executable> [args...]``: this project's ``ros2 run``.

Resolution of (package, executable), in this order:

1. a colcon / ament install space, when ``AMENT_PREFIX_PATH`` is set (i.e. after
   ``source ros2_ws/install/setup.bash``): the first prefix whose ament index lists the package
   and that has an executable ``<prefix>/lib/<package>/<executable>`` -- exactly the file
   ``ros2 run`` would execute;
2. otherwise the table :data:`EXECUTABLES` (the pip ``-e .`` development install, whose
   pyproject declares only the ``hdrl`` script): run ``module:function`` with this Python.

:data:`EXECUTABLES` is the one place that lists the node executables outside the per-package
setup.py files; ``tests/ros/test_colcon.py`` checks that it equals their ``console_scripts``.

Arguments after the executable (``--ros-args ...`` included) are passed on untouched.  The process
is replaced (``os.execv``), so signals reach the node directly.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

#: (package, executable) -> "module:function"; must equal the setup.py console_scripts.
EXECUTABLES: Mapping[tuple[str, str], str] = {
    ("uav_sim", "uav_sim_node"): "uav_sim.node:main",
    ("iot_field", "iot_field_node"): "iot_field.node:main",
    ("hdrl_planner", "planner"): "hdrl_planner.ros.planner_node:main",
}

class RunError(LookupError):
    """Unknown package or executable (the message lists what is available)."""


@dataclass(frozen=True)
class Resolved:
    package: str
    executable: str
    kind: str            # "ament" (install space file) or "python" (module:function)
    target: str          # the file path, or "module:function"

    def argv(self, args: Sequence[str] = ()) -> list[str]:
        """The full command line that runs it with ``args``."""
        if self.kind == "ament":
            return [self.target, *args]
        module, _, func = self.target.partition(":")
        # what a console script does: argv[0] is the executable's name, exit status = main()'s
        code = (f"import sys; from {module} import {func} as _main; "
                f"sys.argv[0] = {self.executable!r}; sys.exit(_main())")
        return [sys.executable, "-c", code, *args]


def _ament_prefixes(env: Mapping[str, str]) -> list[Path]:
    return [Path(p) for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]


def _ament_lookup(package: str, executable: str, env: Mapping[str, str]) -> Path | None:
    for prefix in _ament_prefixes(env):
        marker = prefix / "share" / "ament_index" / "resource_index" / "packages" / package
        exe = prefix / "lib" / package / executable
        if marker.is_file() and exe.is_file() and os.access(exe, os.X_OK):
            return exe
    return None


def _ament_executables(env: Mapping[str, str]) -> dict[str, list[str]]:
    found: dict[str, list[str]] = {}
    for prefix in _ament_prefixes(env):
        index = prefix / "share" / "ament_index" / "resource_index" / "packages"
        if not index.is_dir():
            continue
        for marker in index.iterdir():
            libdir = prefix / "lib" / marker.name
            if libdir.is_dir():
                exes = sorted(p.name for p in libdir.iterdir()
                              if p.is_file() and os.access(p, os.X_OK))
                if exes:
                    found.setdefault(marker.name, exes)
    return found


def available(env: Mapping[str, str] | None = None) -> dict[str, list[str]]:
    """package -> executables that ``resolve`` can find (ours, plus any install space's)."""
    env = os.environ if env is None else env
    out: dict[str, list[str]] = {}
    for (pkg, exe) in EXECUTABLES:
        out.setdefault(pkg, []).append(exe)
    for pkg, exes in _ament_executables(env).items():
        out[pkg] = sorted(set(out.get(pkg, [])) | set(exes))
    return dict(sorted(out.items()))


def _listing(env: Mapping[str, str]) -> str:
    return "\n".join(f"  {pkg}: {', '.join(exes)}" for pkg, exes in available(env).items())


def resolve(package: str, executable: str, env: Mapping[str, str] | None = None) -> Resolved:
    """Find (package, executable) (see the module docstring); RunError if unknown."""
    env = os.environ if env is None else env
    exe = _ament_lookup(package, executable, env)
    if exe is not None:
        return Resolved(package, executable, "ament", str(exe))
    target = EXECUTABLES.get((package, executable))
    if target is not None:
        return Resolved(package, executable, "python", target)
    known = available(env)
    if package not in known:
        raise RunError(f"package '{package}' not found; available packages and executables:\n"
                       + _listing(env))
    raise RunError(f"no executable '{executable}' in package '{package}'; available: "
                   + ", ".join(known[package]))


def command_for(package: str, executable: str, args: Sequence[str] = (),
                env: Mapping[str, str] | None = None) -> list[str]:
    """The argv that ``hdrl run package executable *args`` executes (for NodeSpec.cmd)."""
    return resolve(package, executable, env).argv(args)


def exec_node(package: str, executable: str, args: Sequence[str] = ()) -> None:
    """Replace this process with the node (never returns; RunError if unknown)."""
    from hdrl_interfaces.rosenv import ros_env

    argv = command_for(package, executable, args)
    ros_env(env=os.environ)  # discovery range (LOCALHOST when unset) for the node we become
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(argv[0], argv)


# ---- CLI ---------------------------------------------------------------------------------------
def cmd_run(args) -> int:
    if args.list or not args.package:
        print("available packages and executables:\n" + _listing(os.environ))
        return 0
    if not args.executable:
        print(f"error: hdrl run {args.package}: give an executable; available:\n" + _listing(os.environ),
              file=sys.stderr)
        return 2
    try:
        resolved = resolve(args.package, args.executable)
    except RunError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.print:
        import shlex

        print(shlex.join(resolved.argv(args.args)))
        return 0
    exec_node(args.package, args.executable, args.args)
    return 0  # not reached


def register(sub) -> None:
    import argparse

    p = sub.add_parser("run", help="run a node executable of our packages (like `ros2 run`)",
                       description=__doc__.split("\n\n")[0] + "  Arguments after the executable, "
                       "--ros-args included, go to the node untouched.")
    p.add_argument("package", nargs="?", help="uav_sim, iot_field or hdrl_planner")
    p.add_argument("executable", nargs="?", help="e.g. uav_sim_node, iot_field_node, planner")
    p.add_argument("args", nargs=argparse.REMAINDER, help="passed to the node (e.g. --ros-args -p seed:=3)")
    p.add_argument("--list", action="store_true", help="list the available executables")
    p.add_argument("--print", action="store_true", help="print the command line instead of running it")
    p.set_defaults(func=cmd_run)
