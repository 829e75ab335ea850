"""The bringup graph, described once: ``hdrl bringup`` (:mod:`hdrl_planner.ros.cli_infra`) and the
ROS 2 launch file ``launch/bringup.launch.py`` (installed to ``share/hdrl_planner/launch``) both
build their processes from :func:`graph_nodes`.

A node of the graph is (package, executable, ROS node name, parameter file, parameters):

* the parameter file is ``<label>.yaml`` of ``params_dir`` when one is given (``hdrl bringup
  --params-dir``), else the package's own file found by :func:`params_file` --
  ``share/<package>/config/<label>.yaml`` through the ament index (a colcon install space or a
  ROS 2 install, ``AMENT_PREFIX_PATH`` set), else the same file as package data
  (``<package>/config/<label>.yaml`` next to the Python modules: the ``pip install -e .`` tree);
* the parameters are those of the bringup/launch arguments that the node declares (``None`` =
  keep the file's value or the node's default), typed as the node declares them.

No rclpy here: the launch file imports this module without a ROS context.
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: bringup label -> (package, executable, ROS node name, parameters it declares that bringup sets).
#: The nodes' own parameters are documented in their modules (uav_sim.node, iot_field.node,
#: hdrl_planner.ros.planner_node); scenario/config/overrides must be equal for all three.
GRAPH = {
    "uav_sim": ("uav_sim", "uav_sim_node", "uav_sim", ("scenario", "config", "overrides", "extra_subscribers")),
    "iot_field": ("iot_field", "iot_field_node", "iot_field", ("scenario", "config", "overrides", "extra_subscribers")),
    "planner": ("hdrl_planner", "planner", "planner",
                ("scenario", "config", "overrides", "seed", "policy", "model_path", "real_time_factor",
                 "step_timeout_s", "startup_timeout_s", "extra_subscribers", "linger_s", "mirror")),
}
#: Start stage of each label (the recorder is stage 0): sims first, then the planner.
STAGES = {"uav_sim": 1, "iot_field": 1, "planner": 2}
STRING_PARAMS = ("scenario", "config", "policy", "model_path", "mirror")
#: The planner's ``mirror`` values: how much of the nodes' work the lockstep client runs itself
#: instead of waiting for them (``make_ros_sim(..., mirror=...)``, :class:`~.proxies.RosFieldProxy`).
MIRRORS = ("none", "field", "all")


def mirror_problem(value: Any) -> str | None:
    """What is wrong with a ``mirror`` value (None: nothing)."""
    return None if value in MIRRORS else f"must be one of {', '.join(MIRRORS)}, got {value!r}"
FLOAT_PARAMS = ("real_time_factor", "step_timeout_s", "startup_timeout_s", "linger_s")
INT_PARAMS = ("seed", "extra_subscribers")
#: The bag recorder of the graph (a node too: ROS name /hdrl_recorder), started first, stopped last.
RECORDER_MODULE = "hdrl_planner.bag.recorder"
RECORDER_NAME = "hdrl_recorder"


@dataclass(frozen=True)
class GraphNode:
    """One node process of the graph, as both bringup and the launch file start it."""

    label: str
    package: str
    executable: str
    name: str  # ROS node name (``-r __node:=<name>`` / launch_ros ``name=``)
    stage: int
    params_file: Path | None
    parameters: dict[str, Any] = field(default_factory=dict)  # typed: str, float, int, list[str]


# ---- parameter files -------------------------------------------------------------------------------
def package_data_dir(package: str) -> Path | None:
    """``<package>/`` next to its Python modules (the source tree or site-packages), without
    importing it; None if the package is not importable."""
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0])


def ament_share_dir(package: str, env: Mapping[str, str] | None = None) -> Path | None:
    """``share/<package>`` of the first ament prefix that has the package, or None (no
    ``AMENT_PREFIX_PATH``, or the package is not in any of its prefixes)."""
    env = os.environ if env is None else env
    if not env.get("AMENT_PREFIX_PATH"):
        return None
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    except ImportError:  # no ament_index_python: look the marker up ourselves
        for prefix in env["AMENT_PREFIX_PATH"].split(os.pathsep):
            if prefix and (Path(prefix) / "share/ament_index/resource_index/packages" / package).is_file():
                return Path(prefix) / "share" / package
        return None
    saved = os.environ.get("AMENT_PREFIX_PATH")
    os.environ["AMENT_PREFIX_PATH"] = env["AMENT_PREFIX_PATH"]  # ament_index_python reads os.environ
    try:
        return Path(get_package_share_directory(package))
    except (PackageNotFoundError, OSError, ValueError):
        return None
    finally:
        if saved is None:
            os.environ.pop("AMENT_PREFIX_PATH", None)
        else:
            os.environ["AMENT_PREFIX_PATH"] = saved


def params_file(label: str, params_dir: str | os.PathLike | None = None,
                env: Mapping[str, str] | None = None) -> Path | None:
    """The parameter file of a graph node (see the module docstring for the order); None if none."""
    package = GRAPH[label][0]
    if params_dir is not None:
        candidates = [Path(params_dir) / f"{label}.yaml"]
    else:
        candidates = []
        share = ament_share_dir(package, env)
        if share is not None:
            candidates.append(share / "config" / f"{label}.yaml")
        data = package_data_dir(package)
        if data is not None:
            candidates.append(data / "config" / f"{label}.yaml")
    for c in candidates:
        if c.is_file():
            return c
    return None


# ---- parameters --------------------------------------------------------------------------------------
def typed_parameters(values: Mapping[str, Any]) -> dict[str, Any]:
    """The set values (None dropped, an empty ``overrides`` dropped: the node's default applies),
    each converted to the type the nodes declare (a scenario ``1`` stays the string ``"1"``)."""
    out: dict[str, Any] = {}
    for name, value in values.items():
        if value is None:
            continue
        if name in STRING_PARAMS:
            out[name] = str(value)
        elif name in FLOAT_PARAMS:
            out[name] = float(value)
        elif name in INT_PARAMS:
            out[name] = int(value)
        elif name == "overrides":
            if value:
                out[name] = [str(v) for v in value]
        else:
            raise ValueError(f"unknown bringup parameter {name!r}")
    return out


def graph_nodes(values: Mapping[str, Any], *, record: bool = True, params_dir: str | os.PathLike | None = None,
                env: Mapping[str, str] | None = None) -> list[GraphNode]:
    """uav_sim, iot_field, planner (in start order) with their parameter files and parameters.

    With ``record``, every node gets ``extra_subscribers`` = 1 (0 without, unless ``values`` sets
    it): the planner waits until the recorder subscribes to every lockstep and mission topic, and
    each simulator node, at its first reset, until its own topics are matched to the recorder.
    """
    if values.get("extra_subscribers") is None:
        values = {**values, "extra_subscribers": 1 if record else 0}
    typed = typed_parameters(values)
    out = []
    for label, (package, executable, node_name, accepted) in GRAPH.items():
        out.append(GraphNode(label, package, executable, node_name, STAGES[label],
                             params_file(label, params_dir, env),
                             {k: typed[k] for k in accepted if k in typed}))  # in GRAPH's order
    return out


def _yaml_str(value: str) -> str:
    return "'" + str(value).replace("'", "''") + "'"


def param_args(parameters: Mapping[str, Any]) -> list[str]:
    """``-p name:=value`` pairs with explicit YAML types (from :func:`typed_parameters` values)."""
    out: list[str] = []
    for name, value in typed_parameters(parameters).items():
        if isinstance(value, str):
            text = _yaml_str(value)
        elif isinstance(value, float):
            text = repr(value)
        elif isinstance(value, list):
            text = "[" + ", ".join(_yaml_str(v) for v in value) + "]"
        else:
            text = str(int(value))
        out += ["-p", f"{name}:={text}"]
    return out


def ros_args(node: GraphNode) -> list[str]:
    """The node's ``--ros-args`` (name remap, parameter file, then the set parameters, which win)."""
    out = ["--ros-args", "-r", f"__node:={node.name}"]
    if node.params_file is not None:
        out += ["--params-file", str(node.params_file)]
    return out + param_args(node.parameters)


def recorder_args(bag_dir: str | os.PathLike, stamp: str = "receive") -> list[str]:
    """Arguments after ``python -m``: the graph's recorder writing ``bag_dir``."""
    return ["-m", RECORDER_MODULE, "--out", str(bag_dir), "--stamp", stamp, "--preset", "hdrl"]
