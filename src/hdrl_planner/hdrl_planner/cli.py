"""The ``hdrl`` command line.

Subcommands are registered by modules listed in :data:`COMMAND_MODULES`; each has
``register(subparsers)`` that adds its parsers with ``set_defaults(func=...)``.  User mistakes
(bad files, bad values) end with a one-line-per-problem message and exit status 2 (1 for
``validate``), never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from pathlib import Path
from typing import Any

from hdrl_interfaces.config import Config, ConfigError, load_config, read_yaml
from .mission import ActionError

COMMAND_MODULES = ["hdrl_planner.cli", "hdrl_planner.learning.cli", "hdrl_planner.ros.cli_infra", "hdrl_planner.bag.cli", "hdrl_planner.ros.cli", "hdrl_planner.layouts_cli", "hdrl_planner.reproduce.cli"]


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



def add_common(p: argparse.ArgumentParser, policy: bool = True, seed: bool = True) -> None:
    p.add_argument("--scenario", default="1", help="1, 2, 3 (built-in) or a scenario YAML path (default 1)")
    p.add_argument("--config", default=None, help="config YAML (default: the packaged default.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config value, e.g. --set channel.bandwidth_hz=350000 (repeatable)")
    if seed:
        p.add_argument("--seed", type=count(0), default=0, help="episode seed, not negative (default 0)")
    if policy:
        p.add_argument("--policy", default="greedy",
                       help="hover, random, greedy, climb, oracle (reference policies), learned (trained actors: "
                            "--model, default the shipped TBH-DDPG planner) or package.module:factory (default greedy)")
        p.add_argument("--model", default="", help="actors file for --policy learned (default: the shipped model)")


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


def fmt_summary(s: dict[str, Any]) -> str:
    per_node = ", ".join(f"{v:.1f}" for v in s["per_node_collected_mb"])
    outcome = "landed" if s["landed"] else ("CRASHED (battery empty)" if s["crashed"] else "running")
    return "\n".join([
        f"mission summary: {s['scenario']} seed {s['seed']}",
        f"  outcome        {outcome} after {s['flight_periods']} flight periods ({s['slots']} slots), "
        f"{s['collisions']} collisions, energy left {s['energy_left']:.2f}",
        f"  reward         {s['reward']:.2f}"
        + (f" ({100 * s['reward_fraction_of_ceiling']:.1f}% of the ceiling {s['ceiling']:.1f})"
           if s.get("reward_fraction_of_ceiling") is not None else ""),
        f"  data (Mb)      collected {s['collected_mb']:.2f}, lost {s['lost_mb']:.2f}, "
        f"remaining {s['remaining_mb']:.2f} (initial {s['initial_mb']:.1f} + generated {s['generated_mb']:.1f})",
        f"  per node (Mb)  {per_node}",
    ])


# ---- episode, validate, plot-episode ------------------------------------------------------------
def policy_from_args(args, config: Config, scenario=None):
    from .ros.policy import load_policy  # no rclpy: the planner node's policy loader, shared

    return load_policy(args.policy, args.model, config, scenario)


def cmd_episode(args) -> int:
    from .bounds import reward_ceiling, with_ceiling
    from .runner import run_episode

    cfg = config_from_args(args)
    from hdrl_interfaces.scenario import load_scenario

    scenario = load_scenario(args.scenario, cfg)
    policy = policy_from_args(args, cfg, scenario)  # a model that does not fit fails before the sim starts
    from .envs import make_sim

    sim = make_sim(scenario, cfg, getattr(args, "backend", "direct"))
    try:
        summary = run_episode(sim, policy, args.seed)
        summary = with_ceiling(summary, reward_ceiling(sim.scenario, sim.config, sim.start_cell).reward)
    finally:
        close = getattr(sim, "close", None)
        if close:
            close()
    print(json_text(summary) if args.json else fmt_summary(summary))
    return 0


def cmd_validate(args) -> int:
    from hdrl_interfaces.scenario import scenario_from_dict

    path = Path(args.file)
    try:
        data = read_yaml(path)
        if isinstance(data, dict) and "map" in data:
            cfg = load_config(args.config) if args.config else Config()
            scenario_from_dict(data, str(path), cfg)
        else:
            from hdrl_interfaces.config import config_from_dict

            config_from_dict(data, str(path))
    except ConfigError as exc:
        for p in exc.problems:
            print(p)
        return 1
    print("ok")
    return 0


def cmd_plot_episode(args) -> int:
    from .plotting import plot_episode
    from .runner import EpisodeTrace, run_episode

    sim = sim_from_args(args)
    policy = policy_from_args(args, sim.config, sim.scenario)
    trace = EpisodeTrace()
    summary = run_episode(sim, policy, args.seed, trace)
    a = trace.arrays()
    sc = sim.scenario
    title = (f"{sc.name}, policy {args.policy}, seed {args.seed}: reward {summary['reward']:.1f}, "
             f"collected {summary['collected_mb']:.1f} Mb")
    out = plot_episode(sc.world, sc.node_cells, sc.jammer_cells, a["cells"], a["cumulative_collected_mb"],
                       a["bandwidth_ratio"], args.out, title)
    print(f"wrote {out}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("episode", help="run one episode and print its summary")
    add_common(p)
    p.add_argument("--backend", default="direct", choices=("direct", "ros"),
                   help="direct: in-process cores; ros: the ROS 2 nodes in lockstep")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object")
    p.set_defaults(func=cmd_episode)

    p = sub.add_parser("validate", help="check a scenario or config YAML file")
    p.add_argument("file")
    p.add_argument("--config", default=None, help="config to validate a scenario against (energy, D_max)")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("plot-episode", help="run one episode and draw the Fig. 7 row (PNG)")
    add_common(p)
    p.add_argument("--out", required=True, help="output PNG path")
    p.set_defaults(func=cmd_plot_episode)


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
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
