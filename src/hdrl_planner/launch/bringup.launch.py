"""ROS 2 launch file of the bringup graph: ``ros2 launch hdrl_planner bringup.launch.py``.

The same graph as ``hdrl bringup``: both build their processes from
:func:`hdrl_planner.ros.graph.graph_nodes` (the bag recorder, then uav_sim and iot_field, then the
planner; each node with its package's ``share/<pkg>/config/<node>.yaml`` and the arguments below
as parameters).  When the planner exits (mission done), the launch shuts down, which stops the
recorder with SIGINT so that it closes its bag.

Arguments (empty = the parameter file's value):

* ``scenario``         1, 2, 3 or a scenario YAML path
* ``policy``           hover, random, greedy, learned or package.module:factory
* ``seed``             episode seed
* ``real_time_factor`` 1 = wall-clock pace, 0 = as fast as possible
* ``record``           true (default) / false: run the bag recorder (``extra_subscribers`` 1 / 0)
* ``run_dir``          where the recorder writes ``bag/`` (default ``runs/<timestamp>``)
* ``params_dir``       a directory with ``<node>.yaml`` instead of the packages' own files

Example::

    ros2 launch hdrl_planner bringup.launch.py scenario:=2 policy:=learned real_time_factor:=0

This project's machines have no ``launch`` package (``hdrl bringup`` is the tested way to start the
graph); ``launch`` and ``launch_ros`` are therefore imported only inside
:func:`generate_launch_description`, and :func:`describe` -- the graph this file starts, as plain
data -- is what the tests compare with ``hdrl bringup``'s.
"""

from __future__ import annotations

import sys
import time

from hdrl_planner.ros import graph as G

#: launch argument -> (default, description)
ARGUMENTS = {
    "scenario": ("", "1, 2, 3 or a scenario YAML path ('' = the parameter file's)"),
    "policy": ("", "hover, random, greedy, learned or package.module:factory ('' = the parameter file's)"),
    "seed": ("", "episode seed ('' = the parameter file's)"),
    "real_time_factor": ("", "1 = wall clock, 0 = as fast as possible ('' = the parameter file's)"),
    "record": ("true", "run the bag recorder (every node then waits for it)"),
    "run_dir": ("", "the recorder writes RUN_DIR/bag ('' = runs/<timestamp>)"),
    "params_dir": ("", "directory with <node>.yaml ('' = share/<pkg>/config of each package)"),
}


def launch_values(args: dict[str, str]) -> tuple[dict, bool, str | None]:
    """(bringup values, record, params_dir) from the launch arguments' strings."""
    def opt(name, conv):
        text = args.get(name, ARGUMENTS[name][0]).strip()
        return conv(text) if text else None

    values = {"scenario": opt("scenario", str), "policy": opt("policy", str), "seed": opt("seed", int),
              "real_time_factor": opt("real_time_factor", float)}
    record = args.get("record", "true").strip().lower() in ("1", "true", "yes", "on")
    return values, record, opt("params_dir", str)


def describe(args: dict[str, str]) -> list[G.GraphNode]:
    """The nodes this launch file starts for these launch arguments (no ``launch`` needed)."""
    values, record, params_dir = launch_values(args)
    return G.graph_nodes(values, record=record, params_dir=params_dir)


def generate_launch_description():
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, EmitEvent, ExecuteProcess, OpaqueFunction, RegisterEventHandler
    from launch.event_handlers import OnProcessExit
    from launch.events import Shutdown
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node
    from launch_ros.parameter_descriptions import ParameterValue

    def setup(context):
        args = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
        _, record, _ = launch_values(args)
        actions = []
        if record:
            run_dir = args["run_dir"].strip() or f"runs/{time.strftime('%Y%m%d-%H%M%S')}"
            actions.append(ExecuteProcess(cmd=[sys.executable, *G.recorder_args(f"{run_dir}/bag")],
                                          name=G.RECORDER_NAME, output="screen", sigterm_timeout="10"))
        planner = None
        for node in describe(args):
            # strings stay strings (a scenario "1" must not become an integer)
            params = {k: ParameterValue(v, value_type=str) if isinstance(v, str) else v
                      for k, v in node.parameters.items()}
            action = Node(package=node.package, executable=node.executable, name=node.name, output="screen",
                          parameters=([str(node.params_file)] if node.params_file else []) + [params])
            actions.append(action)
            if node.label == "planner":
                planner = action
        actions.append(RegisterEventHandler(OnProcessExit(
            target_action=planner, on_exit=[EmitEvent(event=Shutdown(reason="mission finished"))])))
        return actions

    return LaunchDescription([DeclareLaunchArgument(name, default_value=default, description=text)
                              for name, (default, text) in ARGUMENTS.items()] + [OpaqueFunction(function=setup)])
