"""``hdrl layouts``: write random valid scenario layouts (hdrl_planner.layouts) as YAML files."""

from __future__ import annotations

from .cli import UsageError


def cmd_layouts(args) -> int:
    """Write ``--count`` layouts of ``--seed`` into ``--out`` and print one line per file."""
    from hdrl_interfaces.config import Config, load_config
    from .layouts import write_layouts
    from hdrl_interfaces.scenario import MAX_NODES, load_scenario

    if args.seed < 0:
        raise UsageError(f"--seed must not be negative, got {args.seed}")
    if args.count <= 0:
        raise UsageError(f"--count must be a positive number of layouts, got {args.count}")
    if not 1 <= args.nodes <= MAX_NODES:
        raise UsageError(f"--nodes must be 1 to {MAX_NODES} (the scenario limit), got {args.nodes}")
    cfg = load_config(args.config) if args.config else Config()
    try:
        paths = write_layouts(args.out, args.seed, args.count, cfg, num_nodes=args.nodes)
    except ValueError as exc:  # the map has too few free cells for the nodes and jammers
        raise UsageError(str(exc)) from None
    for path in paths:
        sc = load_scenario(path, cfg)  # re-read: every written file is a valid scenario
        nodes, jammers = sc.num_nodes, len(sc.jammer_cells)
        print(f"wrote {path} ({nodes} node{'s' * (nodes != 1)}, {jammers} jammer{'s' * (jammers != 1)})")
    return 0


def register(sub) -> None:
    """Add the ``layouts`` subcommand."""
    from hdrl_interfaces.scenario import MAX_NODES
    from .layouts import NUM_NODES

    p = sub.add_parser("layouts", help="write random valid scenario layouts (YAML) for training",
                       description=f"Write COUNT random 16x16 layouts ({NUM_NODES} nodes unless --nodes, 2 jammers) drawn "
                                   "from SEED as OUT/random-SEED-K.yaml; the generator rules are in "
                                   "hdrl_planner.layouts.")
    p.add_argument("--seed", type=int, default=0, help="layout seed, not negative (default 0)")
    p.add_argument("--count", type=int, default=8, help="number of files (default 8)")
    p.add_argument("--nodes", type=int, default=NUM_NODES, help=f"IoT nodes per layout, 1 to {MAX_NODES} (default "
                   f"{NUM_NODES}; the shipped planner flies any count)")
    p.add_argument("--out", required=True, help="output directory (created if missing)")
    p.add_argument("--config", default=None, help="config the layouts must be valid for (energy, D_max)")
    p.set_defaults(func=cmd_layouts)
