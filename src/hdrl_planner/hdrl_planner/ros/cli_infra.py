"""CLI commands of the ROS infrastructure: ``hdrl run`` and ``hdrl bringup``.

``hdrl bringup`` is this project's launch file: it starts the bag recorder, then uav_sim and
iot_field, then the planner, each as its own process under :class:`Supervisor`, waits until each
stage is up, waits for the planner to exit (mission done) or Ctrl-C (exit 130), stops everything
and prints where the run (bag, logs) is and the mission summary as recorded in the bag.

Recording the whole mission: the recorder subscribes to every topic of the graph at start-up
(``--preset hdrl``), and with it the planner gets ``extra_subscribers`` = 1 (0 with ``--no-record``):
before its first message it waits until the recorder subscribes to every lockstep and mission topic,
so that /clock, mission/*, uav/cmd/* and iot_field/cmd/* are recorded from the first message on
(volatile messages published before a subscriber is matched are not delivered to it).  At the end
the planner waits until mission/summary is acknowledged and then lingers ``linger_s`` (default 1 s)
before it exits; the recorder is stopped last.

Node parameters: ``ros2_ws/config/<node>.yaml`` (``--params-dir``) as ``--params-file``, then the
options given here as ``-p name:=value`` (they win).  Node names are fixed with
``-r __node:=<name>`` so that readiness checks and the YAML keys always match.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .run import command_for, register as register_run
from .supervisor import NodeSpec, make_run_dir, run_supervised

#: bringup label -> (package, executable, ROS node name, parameters it declares that bringup sets).
#: The nodes' own parameters are documented in their modules (uav_sim.node, iot_field.node,
#: hdrl_planner.ros.planner_node); scenario/config/overrides must be equal for all three.
GRAPH = {
    "uav_sim": ("uav_sim", "uav_sim_node", "uav_sim", ("scenario", "config", "overrides")),
    "iot_field": ("iot_field", "iot_field_node", "iot_field", ("scenario", "config", "overrides")),
    "planner": ("hdrl_planner", "planner", "planner",
                ("scenario", "config", "overrides", "seed", "policy", "model_path", "real_time_factor",
                 "step_timeout_s", "startup_timeout_s", "extra_subscribers", "linger_s")),
}
STRING_PARAMS = ("scenario", "config", "policy", "model_path")
FLOAT_PARAMS = ("real_time_factor", "step_timeout_s", "startup_timeout_s", "linger_s")


def default_params_dir() -> Path | None:
    """ros2_ws/config of the source tree (editable install) or of the current directory."""
    candidates = [Path.cwd() / "ros2_ws" / "config", Path(__file__).resolve().parents[4] / "ros2_ws" / "config"]
    for c in candidates:
        if c.is_dir():
            return c
    return None


def _yaml_str(value: str) -> str:
    return "'" + str(value).replace("'", "''") + "'"


def param_args(values: dict) -> list[str]:
    """``-p name:=value`` pairs with explicit YAML types (a scenario "1" stays a string)."""
    out: list[str] = []
    for name, value in values.items():
        if value is None:
            continue
        if name in STRING_PARAMS:
            text = _yaml_str(value)
        elif name in FLOAT_PARAMS:
            text = repr(float(value))
        elif name == "overrides":
            if not value:
                continue  # ROS 2 cannot type an empty list; the node's default applies
            text = "[" + ", ".join(_yaml_str(v) for v in value) + "]"
        else:
            text = str(int(value))
        out += ["-p", f"{name}:={text}"]
    return out


def node_command(label: str, values: dict, params_dir: Path | None) -> list[str]:
    package, executable, node_name, accepted = GRAPH[label]
    ros_args = ["--ros-args", "-r", f"__node:={node_name}"]
    if params_dir is not None and (params_dir / f"{label}.yaml").is_file():
        ros_args += ["--params-file", str(params_dir / f"{label}.yaml")]
    ros_args += param_args({k: v for k, v in values.items() if k in accepted})
    return command_for(package, executable, ros_args)


def bringup_specs(values: dict, run_dir: Path, *, record: bool = True, params_dir: Path | None = None,
                  stamp: str = "receive") -> list[NodeSpec]:
    """The supervised graph: recorder (stage 0, stopped last), sims (stage 1), planner (stage 2).

    With ``record``, the planner gets ``extra_subscribers`` = 1 (0 without, unless ``values`` sets
    it): it waits until the recorder subscribes to every lockstep and mission topic before its first
    message, so that the bag holds the whole mission, /clock, mission/*, uav/cmd/* and
    iot_field/cmd/* included.
    """
    if values.get("extra_subscribers") is None:
        values = {**values, "extra_subscribers": 1 if record else 0}
    specs = []
    if record:
        specs.append(NodeSpec(
            "recorder", [sys.executable, "-m", "hdrl_planner.bag.recorder", "--out", str(run_dir / "bag"),
                         "--stamp", stamp, "--preset", "hdrl"],
            ros_name="/hdrl_recorder", stage=0, stop_order=1))
    for label in ("uav_sim", "iot_field"):
        specs.append(NodeSpec(label, node_command(label, values, params_dir), ros_name="/" + GRAPH[label][2],
                              stage=1))
    specs.append(NodeSpec("planner", node_command("planner", values, params_dir),
                          ros_name="/" + GRAPH["planner"][2], stage=2, may_exit=True))
    return specs


def bringup_values(args) -> dict:
    """The node parameters ``hdrl bringup`` sets (None = the params file's value or the default)."""
    return {"scenario": args.scenario, "seed": args.seed, "config": args.config,
            "overrides": args.overrides, "real_time_factor": args.real_time_factor,
            "policy": args.policy, "model_path": args.model_path, "step_timeout_s": args.step_timeout_s,
            "startup_timeout_s": args.startup_timeout_s, "linger_s": args.linger_s}


def cmd_bringup(args) -> int:
    from .policy import check_launch_inputs  # bad files fail here, before a run directory exists

    check_launch_inputs(args.scenario, args.config, args.overrides, args.policy, args.model_path)
    run_dir = Path(args.run_dir) if args.run_dir else make_run_dir(args.runs_root)
    run_dir.mkdir(parents=True, exist_ok=True)
    params_dir = Path(args.params_dir) if args.params_dir else default_params_dir()
    values = bringup_values(args)
    specs = bringup_specs(values, run_dir, record=not args.no_record, params_dir=params_dir, stamp=args.stamp)
    domain = args.domain_id if args.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    print(f"bringup: run directory {run_dir} (ROS_DOMAIN_ID {domain}, params {params_dir or 'none'})",
          file=sys.stderr, flush=True)
    rc = run_supervised(specs, run_dir, wait_for=["planner"], domain_id=domain, echo=not args.quiet,
                        ready_timeout=args.ready_timeout)
    if not args.no_record:
        bag = run_dir / "bag"
        if (bag / "metadata.yaml").is_file():
            print(f"bag: {bag}  (hdrl bag info {run_dir})", file=sys.stderr)
            if rc == 0:
                _print_recorded_summary(bag)
        else:
            print(f"bag: none written (see {run_dir / 'logs' / 'recorder.log'})", file=sys.stderr)
    return rc


def _print_recorded_summary(bag: Path) -> None:
    """The mission summary as recorded on mission/summary (the ``hdrl episode`` text), on stdout."""
    import json

    from ..cli import fmt_summary
    from . import topics as T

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
    p.add_argument("--model-path", default=None, help="trained model for a learned policy")
    p.add_argument("--real-time-factor", type=float, default=None,
                   help="0: as fast as possible (lockstep); 1: real time")
    p.add_argument("--step-timeout-s", type=float, default=None, help="planner: max wait for one step's answer")
    p.add_argument("--startup-timeout-s", type=float, default=None, help="planner: max wait for the nodes")
    p.add_argument("--linger-s", type=float, default=None,
                   help="planner: stay up this long after the mission summary (default: params file, 1 s)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--run-dir", default=None, help="run directory (default: RUNS_ROOT/<timestamp>)")
    where.add_argument("--runs-root", default="runs")
    p.add_argument("--params-dir", default=None, help="directory with <node>.yaml (default: ros2_ws/config)")
    p.add_argument("--domain-id", type=int, default=None, help="ROS_DOMAIN_ID (default: inherited or 0)")
    p.add_argument("--no-record", action="store_true", help="do not start the bag recorder")
    p.add_argument("--stamp", default="receive", choices=("receive", "sim"), help="bag timestamps")
    p.add_argument("--ready-timeout", type=float, default=30.0, help="seconds each stage may take to come up")
    p.add_argument("--quiet", action="store_true", help="node output only to the log files")
    p.set_defaults(func=cmd_bringup)
