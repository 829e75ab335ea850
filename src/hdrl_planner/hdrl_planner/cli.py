"""The ``hdrl`` command line.

Subcommands are registered by modules listed in :data:`COMMAND_MODULES`, one per command group
(``episode``/``validate``/``plot-episode`` in :mod:`hdrl_planner.episode_cli`); each has
``register(subparsers)`` that adds its parsers with ``set_defaults(func=...)``.  This module only
assembles them and holds the arguments and output helpers they share.  User mistakes
(bad files, bad values) end with a one-line-per-problem message and exit status 2 (1 for
``validate``), never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from typing import Any

from hdrl_interfaces.config import Config, ConfigError, load_config
from .mission import ActionError
from .runner import format_summary as fmt_summary  # noqa: F401  (the mission summary text; its old name and home)

COMMAND_MODULES = ["hdrl_planner.episode_cli", "hdrl_planner.learning.cli", "hdrl_planner.ros.cli_infra", "hdrl_planner.bag.cli",
                   "hdrl_planner.ros.cli", "hdrl_planner.layouts_cli", "hdrl_planner.reproduce.cli"]


from hdrl_interfaces.inputs import UsageError  # noqa: E402,F401  (defined below the CLI, so no layer imports the CLI for it)


# ---- shared arguments ------------------------------------------------------------------------
def count(minimum: int):
    """argparse type: an integer >= ``minimum`` (argparse turns the ValueError into a usage error, exit 2)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text[:40]!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be at least {minimum}, got {value}")
        return value

    parse.__name__ = "integer"
    return parse



SCENARIO_HELP = "1, 2, 3 (built-in) or a scenario YAML path (default 1)"


def add_common(p: argparse.ArgumentParser, policy: bool = True, seed: bool = True,
               scenario_help: str = SCENARIO_HELP, scenario_default: str | None = "1") -> None:
    p.add_argument("--scenario", default=scenario_default, help=scenario_help)
    p.add_argument("--config", default=None, help="config YAML (default: the packaged default.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config value, e.g. --set channel.bandwidth_hz=350000 (repeatable)")
    if seed:
        p.add_argument("--seed", type=count(0), default=0, help="episode seed, not negative (default 0)")
    if policy:
        p.add_argument("--policy", default="greedy",
                       help="hover, random, greedy, climb, reach, field, oracle (reference policies), learned (trained actors: "
                            "--model, default the shipped TBH-DDPG planner) or package.module:factory (default greedy)")
        p.add_argument("--model", default="", help="actors file for --policy learned, or a shipped model's name "
                       "(many_nodes; default: the shipped planner for the scenario's node count)")


def config_from_args(args) -> Config:
    return load_config(args.config, args.overrides)


def sim_from_args(args, backend: str = "direct"):
    from .envs import make_sim

    cfg = config_from_args(args)
    return make_sim(args.scenario, cfg, backend)


def json_text(obj: Any) -> str:
    """JSON that is valid everywhere: a NaN or infinite number is written as null (RFC 8259 has no
    NaN/Infinity), so ``hdrl ... --json`` never prints ``Infinity``."""
    import math

    def clean(x):
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        return x

    return json.dumps(clean(obj), allow_nan=False)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hdrl", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def stdout_closed() -> int:
    """The reader of our stdout went away (``hdrl bag info | head``): stop quietly, as a CLI killed
    by SIGPIPE would, with exit status 141 (128 + SIGPIPE).  stdout is pointed at /dev/null so that
    Python's final flush does not report the broken pipe either."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # no real stdout (captured in-process)
        pass
    return 141


def main(argv: list[str] | None = None) -> int:
    for stream in (sys.stdout, sys.stderr):  # a file name that is not UTF-8 must not break an error message
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="backslashreplace")
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        rc = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe (`hdrl bag info | head`) shows here, not at exit
        return rc
    except BrokenPipeError:
        return stdout_closed()
    except ConfigError as exc:
        for p in exc.problems:
            print(f"error: {p}", file=sys.stderr)
        return 2
    except (ActionError, UsageError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        from .learning.stopping import EXIT_SIGTERM, StopRequested

        if isinstance(exc, StopRequested):  # SIGTERM during a training: stopped with a checkpoint
            print(f"stopped: {exc}", file=sys.stderr)
            return EXIT_SIGTERM
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
