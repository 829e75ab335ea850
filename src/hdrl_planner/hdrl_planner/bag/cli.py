"""``hdrl bag info | record | replay``."""

from __future__ import annotations

import json
import sys


def cmd_info(args) -> int:
    """Exit 0 (a damaged bag too: what can be read is described, its problems listed), 2 when it
    cannot be read at all (BagError, one line)."""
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
    if args.json or args.plot or args.summary:
        rc = _replay_mission(bag_dir, args)
        if rc or not args.republish:
            return rc
    return _republish(bag_dir, args, out=sys.stderr if args.json else sys.stdout)


def _replay_mission(bag_dir, args) -> int:
    """The recorded mission from the bag alone: its summary recomputed (printed as ``hdrl episode``
    prints it, or exactly that JSON object with --json), compared with the recorded mission/summary,
    and with --plot the Fig. 7 row.  Exit 0, 1 when the summaries differ, 2 when the bag holds no
    complete mission.

    A damaged bag (killed recorder) is replayed as far as it goes, each problem on a ``warning:``
    line; an incomplete episode (its recording ends before the mission does) is named on a
    ``replay:`` line; ``--episode K`` counts the complete episodes."""
    from ..runner import format_summary as fmt_summary
    from ..ros.replay_summary import ReplayError
    from .reader import open_bag
    from .replay import mission_messages, pick_episode, plot_replay, recompute_summaries, recorded_summaries

    note = sys.stderr if args.json else sys.stdout  # with --json, stdout is exactly one JSON object
    try:
        with open_bag(bag_dir) as bag:
            for problem in bag.problems:
                print(f"warning: {problem}", file=sys.stderr)
        messages = mission_messages(bag_dir)
        incomplete: list = []
        summaries = recompute_summaries(bag_dir, messages, incomplete)
        for e in incomplete:
            print(f"replay: {e.describe()}", file=note)
        if not summaries:
            why = f": {incomplete[-1].describe()}" if incomplete else ""
            raise ReplayError(f"{bag_dir}: no complete episode recorded{why}")
        index = len(summaries) - 1 if args.episode is None else args.episode
        summary = pick_episode(summaries, index, "episode")
        index %= len(summaries)  # -1 = the last
        if incomplete:
            print(f"replay: the bag holds {len(summaries) + len(incomplete)} episodes, {len(summaries)} complete; "
                  f"this is complete episode {index}", file=note)
        elif len(summaries) > 1:
            print(f"replay: the bag holds {len(summaries)} episodes; this is episode {index}", file=note)
        recorded = recorded_summaries(bag_dir, messages)
        print(json.dumps(summary) if args.json else fmt_summary(summary), flush=True)
        rc = 0
        if index >= len(recorded):
            print("replay: no recorded mission/summary to compare with (the planner did not finish, or the "
                  "recorder missed it)", file=note)
        elif recorded[index] == json.dumps(summary):
            print("replay: recomputed summary matches the recorded mission/summary exactly", file=note)
        else:
            want = json.loads(recorded[index])
            keys = sorted(k for k in {*want, *summary} if want.get(k) != summary.get(k))
            print(f"replay: recomputed summary DIFFERS from the recorded mission/summary in: "
                  f"{', '.join(keys) or '(formatting only)'}", file=note)
            rc = 1
        if args.plot:
            out = plot_replay(bag_dir, args.plot, index, summary)
            print(f"wrote {out}", file=note)
        return rc
    except ReplayError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


def _republish(bag_dir, args, out=None) -> int:
    from hdrl_interfaces.rosenv import ros_env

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
    print(f"republished {total} messages on {len(counts)} topics from {bag_dir}", file=out or sys.stdout)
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

    p = bsub.add_parser(
        "replay", help="the recorded mission (--summary, --json, --plot) or republish a bag's messages",
        description="With --summary, --json or --plot: recompute the mission summary from the recorded topics "
                    "alone (no ROS graph), print it like `hdrl episode` (--json: exactly that JSON object), "
                    "say whether it equals the recorded mission/summary, and --plot the Fig. 7 row.  "
                    "Otherwise (or with --republish too): publish the bag's messages again on their topics, "
                    "paced by their timestamps (--rate).")
    p.add_argument("run", help="a run directory or a bag directory")
    mission = p.add_argument_group("the recorded mission (no ROS graph needed)")
    mission.add_argument("--summary", action="store_true", help="recompute and print the mission summary")
    mission.add_argument("--json", action="store_true",
                         help="print exactly the summary JSON object (as `hdrl episode --json`)")
    mission.add_argument("--plot", default=None, metavar="OUT_PNG",
                         help="also draw the Fig. 7 row (trajectory, cumulative data, bandwidth ratio) as PNG")
    mission.add_argument("--episode", type=int, default=None, metavar="K",
                         help="which recorded episode (0-based; default: the last)")
    pub = p.add_argument_group("republishing")
    pub.add_argument("--republish", action="store_true",
                     help="republish the messages (the default without --summary/--json/--plot)")
    pub.add_argument("--rate", type=float, default=1.0, help="playback speed factor (0: as fast as possible)")
    pub.add_argument("--topics", nargs="+", default=None, help="only these topics")
    pub.add_argument("--wait-subscribers", type=float, default=0.0, metavar="S",
                     help="wait up to S seconds for a subscriber on every topic before starting")
    pub.add_argument("--domain-id", type=int, default=None)
    p.set_defaults(func=cmd_replay)
