"""CLI commands of the ROS infrastructure: ``hdrl run`` and ``hdrl bringup``.

``hdrl bringup`` is this project's launch file: it starts the bag recorder, then uav_sim and
iot_field, then the planner, each as its own process under :class:`Supervisor`, waits until each
stage is up, waits for the planner to exit (mission done) or Ctrl-C (exit 130), stops everything
and prints where the run (bag, logs) is and the mission summary as recorded in the bag.

Recording the whole mission: the recorder subscribes to every topic of the graph at start-up
(``--preset hdrl``), and with it every node gets ``extra_subscribers`` = 1 (0 with ``--no-record``):
before its first message the planner waits until the recorder subscribes to every lockstep and
mission topic, and each simulator node, at its first reset, until the recorder is matched to its
own topics, so that every topic is recorded from the first message on (volatile messages published
before a subscriber is matched are not delivered to it).  At the end
the planner waits until mission/summary is acknowledged and then lingers ``linger_s`` (default 1 s)
before it exits; the recorder is stopped last.

Node parameters: each node's own parameter file (``share/<pkg>/config/<node>.yaml`` through the
ament index, else the same file as package data; ``--params-dir DIR`` uses ``DIR/<node>.yaml``
instead) as ``--params-file``, then the options given here as ``-p name:=value`` (they win).  The
graph (:mod:`hdrl_planner.ros.graph`) is the one ``launch/bringup.launch.py`` starts.  Node names are fixed with
``-r __node:=<name>`` so that readiness checks and the YAML keys always match.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from . import graph as G
from .run import command_for, register as register_run
from .supervisor import NodeSpec, make_run_dir, run_supervised

# The graph itself (nodes, parameter files, typed parameters) is described once, in .graph, for
# this command and for launch/bringup.launch.py; these names are kept for existing importers.
GRAPH, STRING_PARAMS, FLOAT_PARAMS = G.GRAPH, G.STRING_PARAMS, G.FLOAT_PARAMS
param_args = G.param_args


def default_params_dir() -> Path | None:
    """None: each node's own parameter file (``share/<pkg>/config`` via the ament index, else the
    package data; :func:`hdrl_planner.ros.graph.params_file`).  ``--params-dir`` overrides it."""
    return None


def node_command(label: str, values: dict, params_dir: Path | None) -> list[str]:
    node = next(n for n in G.graph_nodes(values, params_dir=params_dir) if n.label == label)
    return command_for(node.package, node.executable, G.ros_args(node))


def bringup_specs(values: dict, run_dir: Path, *, record: bool = True, params_dir: Path | None = None,
                  stamp: str = "receive") -> list[NodeSpec]:
    """The supervised graph: recorder (stage 0, stopped last), then :func:`graph.graph_nodes`
    (sims stage 1, planner stage 2; the planner may exit).

    With ``record``, every node gets ``extra_subscribers`` = 1 (0 without, unless ``values`` sets
    it, :func:`graph.graph_nodes`), so that the bag holds the whole mission from its first message.
    """
    specs = []
    if record:
        specs.append(NodeSpec("recorder", [sys.executable, *G.recorder_args(run_dir / "bag", stamp)],
                              ros_name="/" + G.RECORDER_NAME, stage=0, stop_order=1))
    for node in G.graph_nodes(values, record=record, params_dir=params_dir):
        specs.append(NodeSpec(node.label, command_for(node.package, node.executable, G.ros_args(node)),
                              ros_name="/" + node.name, stage=node.stage, may_exit=node.label == "planner"))
    return specs


def bringup_values(args) -> dict:
    """The node parameters ``hdrl bringup`` sets (None = the params file's value or the default)."""
    return {"scenario": args.scenario, "seed": args.seed, "config": args.config,
            "overrides": args.overrides, "real_time_factor": args.real_time_factor,
            "policy": args.policy, "model_path": args.model_path, "step_timeout_s": args.step_timeout_s,
            "startup_timeout_s": args.startup_timeout_s, "linger_s": args.linger_s, "mirror": args.mirror}


def check_launch_inputs(scenario: str | None, config_path: str | None, overrides: list[str], policy: str | None,
                        model_path: str | None) -> None:
    """``hdrl bringup``'s own arguments, checked before anything starts or is written: the config
    and overrides, the scenario, and a learned policy's model against the scenario (ConfigError).
    Values left to the params file are checked by the nodes themselves."""
    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario
    from ..policies import load_policy, loads_model

    config = load_config(config_path or None, overrides or [])
    sc = load_scenario(scenario, config) if scenario is not None else None
    if (policy is not None and loads_model(policy)) or (policy is None and model_path):
        load_policy(policy or "learned", model_path or "", config, sc)


def cmd_bringup(args) -> int:
    """Exit 0 when the mission finished and (unless --no-record) the recorder closed its bag; 1 when
    a node failed, the recorder died or could not write; 130 on Ctrl-C."""
    from .domains import claim_domain

    # bad files fail here, before a run directory exists
    check_launch_inputs(args.scenario, args.config, args.overrides, args.policy, args.model_path)
    run_dir = Path(args.run_dir) if args.run_dir else make_run_dir(args.runs_root)
    run_dir.mkdir(parents=True, exist_ok=True)
    params_dir = Path(args.params_dir) if args.params_dir else default_params_dir()
    values = bringup_values(args)
    specs = bringup_specs(values, run_dir, record=not args.no_record, params_dir=params_dir, stamp=args.stamp)
    requested = args.domain_id if args.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    try:
        lock, note = claim_domain(requested)  # one bringup graph per domain on this machine (ros/domains.py)
    except RuntimeError as exc:
        print(f"bringup: error: {exc}", file=sys.stderr)
        return 1
    try:
        domain = lock.domain
        if note:
            print(f"bringup: {note}", file=sys.stderr, flush=True)
        where = params_dir or "each package's config/<node>.yaml"
        print(f"bringup: run directory {run_dir} (ROS_DOMAIN_ID {domain}, params {where})",
              file=sys.stderr, flush=True)
        rc = run_supervised(specs, run_dir, wait_for=["planner"], domain_id=domain, echo=not args.quiet,
                            ready_timeout=args.ready_timeout, must_stop_cleanly=[] if args.no_record else ["recorder"])
    finally:
        lock.release()
    if not args.no_record:
        bag = run_dir / "bag"
        if (bag / "metadata.yaml").is_file():
            print(f"bag: {bag}  (hdrl bag info {run_dir})", file=sys.stderr)
            if rc == 0:
                _print_recorded_summary(bag)
        elif any(bag.glob("*.mcap")):
            print(f"bag: {bag} is incomplete: the recorder did not close it (see {run_dir / 'logs' / 'recorder.log'}); "
                  f"`hdrl bag info {run_dir}` reads what it wrote", file=sys.stderr)
            rc = rc or 1
        else:
            print(f"bag: none written (see {run_dir / 'logs' / 'recorder.log'})", file=sys.stderr)
            rc = rc or 1
    return rc


def _print_recorded_summary(bag: Path) -> None:
    """The mission summary as recorded on mission/summary (the ``hdrl episode`` text), on stdout."""
    import json

    from ..runner import format_summary as fmt_summary
    from hdrl_interfaces import topics as T

    try:
        from ..bag.reader import iter_messages

        recorded = [m.msg.data for m in iter_messages(bag, ["/" + T.MISSION_SUMMARY.name])]
    except (OSError, ValueError, KeyError) as exc:  # BagError is a FileNotFoundError
        print(f"bag: cannot read mission/summary: {exc}", file=sys.stderr)
        return
    if not recorded:
        print("bag: no mission/summary recorded", file=sys.stderr)
        return
    print(fmt_summary(json.loads(recorded[-1])), flush=True)


def register(sub) -> None:
    register_run(sub)

    p = sub.add_parser("bringup", help="start recorder, uav_sim, iot_field and planner; fly one mission",
                       description=__doc__.split("\n\n")[1])
    p.add_argument("--scenario", default=None, help="1, 2, 3 or a scenario YAML path (default: params file)")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--config", default=None, help="config YAML")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="config override (repeatable)")
    p.add_argument("--policy", default=None, help="planner policy: hover, random, greedy, learned, pkg.mod:factory")
    p.add_argument("--model-path", default=None, help="trained model for a learned policy, or a shipped model's "
                   "name (default, many_nodes); default: the shipped planner for the scenario's node count")
    p.add_argument("--real-time-factor", type=float, default=None,
                   help="0: as fast as possible (lockstep); 1: real time")
    p.add_argument("--step-timeout-s", type=float, default=None, help="planner: max wait for one step's answer")
    p.add_argument("--startup-timeout-s", type=float, default=None, help="planner: max wait for the nodes")
    p.add_argument("--linger-s", type=float, default=None,
                   help="planner: stay up this long after the mission summary (default: params file, 1 s)")
    p.add_argument("--mirror", default=None, choices=G.MIRRORS,
                   help="planner: what it mirrors instead of waiting for the nodes (default: params file, "
                        "field; none for nodes with their own models; docs/ROS_GRAPH.md)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--run-dir", default=None, help="run directory (default: RUNS_ROOT/<timestamp>)")
    where.add_argument("--runs-root", default="runs")
    p.add_argument("--params-dir", default=None,
                   help="directory with <node>.yaml (default: each package's config/<node>.yaml, via the ament index)")
    p.add_argument("--domain-id", type=int, default=None, help="ROS_DOMAIN_ID (default: inherited or 0)")
    p.add_argument("--no-record", action="store_true", help="do not start the bag recorder")
    p.add_argument("--stamp", default="receive", choices=("receive", "sim"), help="bag timestamps")
    p.add_argument("--ready-timeout", type=float, default=30.0, help="seconds each stage may take to come up")
    p.add_argument("--quiet", action="store_true", help="node output only to the log files")
    p.set_defaults(func=cmd_bringup)
