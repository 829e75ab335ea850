"""CLI commands of the node graph and lockstep: ``hdrl ros-graph``.

(``hdrl episode --backend ros`` is in :mod:`hdrl_planner.episode_cli`; it runs the episode through
:func:`hdrl_planner.ros.lockstep.make_ros_sim`.)
"""

from __future__ import annotations


def cmd_ros_graph(args) -> int:
    from hdrl_interfaces import topics as T

    if args.markdown:
        print(T.markdown_table())
        return 0
    width = max(len(t.name) for t in T.TOPICS)
    for t in T.TOPICS:
        print(f"{t.name:<{width}}  {t.type_name:<34}  {'latched' if t.latched else 'event  '}  "
              f"{t.publisher} -> {t.subscribers or '(viewers, recorder)'}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("ros-graph", help="list the ROS 2 topics of the node graph (names, types, QoS)")
    p.add_argument("--markdown", action="store_true", help="print the docs/ROS_GRAPH.md topic table")
    p.set_defaults(func=cmd_ros_graph)
