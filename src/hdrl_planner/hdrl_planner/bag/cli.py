"""``hdrl bag info | record | replay``."""

from __future__ import annotations

import json
import sys


def cmd_info(args) -> int:
    from .info import bag_info, format_info

    info = bag_info(args.run)
    print(json.dumps(info) if args.json else format_info(info))
    return 0


def cmd_record(args) -> int:
    from .recorder import record

    return record(args)


def cmd_replay(args) -> int:
    from .reader import resolve_bag_dir

    bag_dir = resolve_bag_dir(args.run)
    if args.plot:
        from .replay import plot_replay

        try:
            out = plot_replay(bag_dir, args.plot)
        except NotImplementedError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"wrote {out}")
        return 0
    from ..ros import ros_env

    ros_env(domain_id=args.domain_id)
    import rclpy

    rclpy.init()
    try:
        from .replay import republish

        counts = republish(bag_dir, rate=args.rate, topics=args.topics,
                           wait_for_subscribers=args.wait_subscribers)
    finally:
        rclpy.try_shutdown()
    total = sum(counts.values())
    print(f"republished {total} messages on {len(counts)} topics from {bag_dir}")
    return 0


def register(sub) -> None:
    bag = sub.add_parser("bag", help="recorded runs: info, record, replay")
    bsub = bag.add_subparsers(dest="bag_command", required=True)

    p = bsub.add_parser("info", help="topics, types, message counts, duration of a bag")
    p.add_argument("run", help="a run directory (runs/<timestamp>) or a bag directory")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object")
    p.set_defaults(func=cmd_info)

    from .recorder import add_arguments

    p = bsub.add_parser("record", help="record the ROS graph into a bag (MCAP) until Ctrl-C")
    add_arguments(p)
    p.set_defaults(func=cmd_record)

    p = bsub.add_parser("replay", help="republish a bag's messages (or --plot the recorded mission)")
    p.add_argument("run", help="a run directory or a bag directory")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed factor (0: as fast as possible)")
    p.add_argument("--topics", nargs="+", default=None, help="only these topics")
    p.add_argument("--wait-subscribers", type=float, default=0.0, metavar="S",
                   help="wait up to S seconds for a subscriber on every topic before starting")
    p.add_argument("--domain-id", type=int, default=None)
    p.add_argument("--plot", default=None, metavar="OUT_PNG",
                   help="recompute the mission summary from the bag and plot it (not implemented yet)")
    p.set_defaults(func=cmd_replay)
