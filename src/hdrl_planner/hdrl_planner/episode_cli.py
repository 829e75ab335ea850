"""``hdrl episode``, ``hdrl validate`` and ``hdrl plot-episode``: one episode with any policy of the
registry (:func:`hdrl_planner.policies.load_policy`), the file checks, and the Fig. 7 row."""

from __future__ import annotations

import sys
from pathlib import Path

from hdrl_interfaces.config import Config, ConfigError, load_config, read_yaml
from hdrl_interfaces.inputs import yaml_files_in
from .cli import add_common, config_from_args, json_text, sim_from_args
from .runner import format_summary


def policy_from_args(args, config: Config, scenario=None):
    from .policies import load_policy  # the one policy registry, shared with the planner node

    return load_policy(args.policy, args.model, config, scenario)


def cmd_episode(args) -> int:
    from .bounds import reward_ceiling, with_ceiling
    from .runner import run_episode

    cfg = config_from_args(args)
    from hdrl_interfaces.scenario import load_scenario

    scenario = load_scenario(args.scenario, cfg)
    policy = policy_from_args(args, cfg, scenario)  # a model that does not fit fails before the sim starts
    from .policies import scenario_note

    note = scenario_note(policy, scenario)
    if note:
        print(f"note: {note}", file=sys.stderr)
    from .envs import make_sim

    sim = make_sim(scenario, cfg, getattr(args, "backend", "direct"))
    try:
        summary = run_episode(sim, policy, args.seed)
        summary = with_ceiling(summary, reward_ceiling(sim.scenario, sim.config, sim.start_cell).reward)
    finally:
        close = getattr(sim, "close", None)
        if close:
            close()
    print(json_text(summary) if args.json else format_summary(summary))
    return 0


def validation_problems(path: Path, config_file: str | None) -> list[str]:
    """The problems of one scenario, config or experiment file (by what it holds); [] when it is right."""
    from hdrl_interfaces.scenario import scenario_from_dict

    try:
        data = read_yaml(path)
        if isinstance(data, dict) and "map" in data:
            cfg = load_config(config_file) if config_file else Config()
            scenario_from_dict(data, str(path), cfg)
        elif isinstance(data, dict) and "experiment" in data:  # an experiment file of hdrl reproduce
            from .reproduce.spec import experiment_from_dict

            experiment_from_dict(data, str(path))
        else:
            from hdrl_interfaces.config import config_from_dict

            config_from_dict(data, str(path))
    except ConfigError as exc:
        return list(exc.problems)
    return []


def cmd_validate(args) -> int:
    path = Path(args.file)
    if path.is_dir():  # a folder: each of its YAML files
        files = yaml_files_in(path)
        if not files:
            print(f"{path}: no YAML files (*.yaml, *.yml) in this folder")
            return 1
    else:
        files = [path]
    problems = [p for f in files for p in validation_problems(f, args.config)]
    for p in problems:
        print(p)
    if problems:
        return 1
    print("ok" if not path.is_dir() else f"ok: {len(files)} file{'s' * (len(files) != 1)}")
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

    p = sub.add_parser("validate", help="check a scenario, config or experiment (hdrl reproduce) YAML file, "
                       "or every YAML file of a folder")
    p.add_argument("file", help="a YAML file or a folder of them")
    p.add_argument("--config", default=None, help="config to validate a scenario against (energy, D_max)")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("plot-episode", help="run one episode and draw the Fig. 7 row (PNG)")
    add_common(p)
    p.add_argument("--out", required=True, help="output PNG path")
    p.set_defaults(func=cmd_plot_episode)
