"""The ROS 2 graph in one place: every topic name, its message type, its QoS and who publishes it.

All three nodes (``uav_sim``, ``iot_field``, ``planner``), the lockstep client
(:mod:`hdrl_planner.ros.lockstep`), the bag recorder/replay and the docs use this module; nothing
else spells a topic name.  ``docs/ROS_GRAPH.md`` is checked against :data:`TOPICS` by the tests
(``hdrl ros-graph --markdown`` prints the table).

Names are *relative* (no leading ``/``) so that a whole graph can run under a namespace
(``make_ros_sim`` puts each spawned graph under its own ``/hdrl_<pid>_<n>``); the only absolute
name is ``/clock``.  Frame: ``map`` (REP-103: x east, y north, z up).

QoS (see :data:`EVENT_QOS`, :data:`LATCHED_QOS`, :data:`CLOCK_QOS`):

* lockstep commands and replies, and per-event views (pose, battery, per-node data, status):
  reliable, keep_last 1000, volatile -- nothing is dropped even when a recorder lags behind a
  lockstep run at full speed;
* static / per-episode topics (maps, markers, flown path, episode setup, mission summary):
  reliable, keep_last 1, transient_local ("latched": a viewer or recorder that joins later still
  gets the last one).

The exact payload of every ``Float64MultiArray`` *record* topic (the lockstep protocol) is defined
in :mod:`hdrl_interfaces.records` (re-exported as ``hdrl_planner.ros.protocol``).
"""

from __future__ import annotations

from dataclasses import dataclass

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState
from std_msgs.msg import Float64MultiArray, String
from visualization_msgs.msg import MarkerArray

FRAME_ID = "map"
#: The UAV's body frame (REP-105): frame of uav/battery.
UAV_FRAME_ID = "base_link"

#: Lockstep commands/replies and per-event topics: nothing may be lost or reordered.
EVENT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
#: Static or per-episode topics: the last message is kept for late joiners.
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: /clock publisher: reliable with a deep history (so a recorder that lags behind a lockstep run at
#: full speed still gets every tick); compatible with the best-effort subscription rclpy's time
#: source uses for use_sim_time.
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)

#: ROS node names.
UAV_NODE = "uav_sim"
FIELD_NODE = "iot_field"
PLANNER_NODE = "planner"
LOCKSTEP_NODE = "hdrl_lockstep"  # the lockstep client of make_ros_sim (hdrl episode --backend ros)


@dataclass(frozen=True)
class TopicSpec:
    name: str
    msg_type: type
    qos: QoSProfile
    publisher: str  # node that publishes it
    subscribers: str  # nodes that subscribe to it ("" = viewers / recorder only)
    role: str  # "command", "reply", "view", "mission"
    description: str

    @property
    def type_name(self) -> str:
        """e.g. ``std_msgs/msg/Float64MultiArray``."""
        mod = self.msg_type.__module__.split(".")[0]
        return f"{mod}/msg/{self.msg_type.__name__}"

    @property
    def latched(self) -> bool:
        return self.qos.durability == DurabilityPolicy.TRANSIENT_LOCAL


_PLANNER = f"{PLANNER_NODE} / {LOCKSTEP_NODE}"


def _t(name, msg_type, qos, publisher, subscribers, role, description) -> TopicSpec:
    return TopicSpec(name, msg_type, qos, publisher, subscribers, role, description)


# ---- uav_sim --------------------------------------------------------------------------------------
UAV_CMD_RESET = _t("uav/cmd/reset", Float64MultiArray, EVENT_QOS, _PLANNER, UAV_NODE, "command",
                   "record UAV_RESET: new episode, start cell")
UAV_CMD_FLY = _t("uav/cmd/fly", Float64MultiArray, EVENT_QOS, _PLANNER, UAV_NODE, "command",
                 "record UAV_FLY: the flight option of this period (0 north, 1 east, 2 south, 3 west, "
                 "4 hover, 5 land)")
UAV_STATE = _t("uav/state", Float64MultiArray, EVENT_QOS, UAV_NODE, _PLANNER, "reply",
               "record UAV_STATE: reply to reset/fly (cell, energy, collision, landed; exact float64)")
UAV_ERROR = _t("uav/error", String, EVENT_QOS, UAV_NODE, _PLANNER, "reply",
               "JSON {session, seq, node, error}: a refused command")
UAV_POSE = _t("uav/pose", PoseStamped, EVENT_QOS, UAV_NODE, "", "view",
              "cell centre in m, z = altitude H; yaw = last move's heading; one per reset and period, "
              "stamped with the sim time it holds (period end)")
UAV_BATTERY = _t("uav/battery", BatteryState, EVENT_QOS, UAV_NODE, "", "view",
                 "frame base_link; percentage = E / E_max (0..1); charge, capacity, design_capacity, "
                 "voltage, current, temperature unknown (NaN); DISCHARGING, NOT_CHARGING when landed")
UAV_PATH = _t("uav/path", Path, LATCHED_QOS, UAV_NODE, "", "view", "the flown path of this episode")
UAV_STATUS = _t("uav/status", String, EVENT_QOS, UAV_NODE, "", "view",
                "JSON {stamp_ns, period, option, cell, position_m, energy, energy_used, collision, "
                "landed, battery_empty, crashed}; crashed = battery empty while not landed")

# ---- iot_field ------------------------------------------------------------------------------------
FIELD_CMD_RESET = _t("iot_field/cmd/reset", Float64MultiArray, EVENT_QOS, _PLANNER, FIELD_NODE, "command",
                     "record FIELD_RESET: new episode with this seed (jammer draw, shadowing stream)")
FIELD_CMD_BEGIN = _t("iot_field/cmd/begin_slot", Float64MultiArray, EVENT_QOS, _PLANNER, FIELD_NODE, "command",
                     "record FIELD_BEGIN: draw the channels of the next `slots` slots of the period at the "
                     "UAV's cell (the planner asks for all of a flight period's slots at once)")
FIELD_CMD_SPLIT = _t("iot_field/cmd/split", Float64MultiArray, EVENT_QOS, _PLANNER, FIELD_NODE, "command",
                     "record FIELD_SPLIT: the bandwidth splits in Hz of the next `slots` slots begun and the "
                     "UAV cell they apply at (a flight period's splits in one record; one per slot in real time); "
                     "with no slot begun it begins its slots at that cell")
FIELD_EPISODE = _t("iot_field/episode", Float64MultiArray, EVENT_QOS, FIELD_NODE, _PLANNER, "reply",
                   "record FIELD_EPISODE: reply to reset (jammer draw, jammer layer, initial data)")
FIELD_SLOT_CHANNEL = _t("iot_field/slot_channel", Float64MultiArray, EVENT_QOS, FIELD_NODE, _PLANNER, "reply",
                        "record FIELD_CHANNEL: reply to begin_slot (or to a split that begins its slots): the "
                        "channel of each slot begun (perfect CSI: signal_w per node, interference_w, "
                        "noise_factor), slot after slot")
FIELD_SLOT = _t("iot_field/slot", Float64MultiArray, EVENT_QOS, FIELD_NODE, _PLANNER, "reply",
                "record FIELD_SLOT: reply to split, for each slot of it: rate/collected/lost per node, "
                "nodes at D_max, cumulative remaining/collected/lost/generated per node")
FIELD_ERROR = _t("iot_field/error", String, EVENT_QOS, FIELD_NODE, _PLANNER, "reply",
                 "JSON {session, seq, node, error}: a refused command")
FIELD_REMAINING = _t("iot_field/remaining_mb", Float64MultiArray, EVENT_QOS, FIELD_NODE, "", "view",
                     "remaining data per node (Mb), layout dim 'node'; at reset and after every slot "
                     "(volatile views are published only while subscribed)")
FIELD_COLLECTED = _t("iot_field/collected_mb", Float64MultiArray, EVENT_QOS, FIELD_NODE, "", "view",
                     "data collected so far per node (Mb), layout dim 'node'")
FIELD_LOST = _t("iot_field/lost_mb", Float64MultiArray, EVENT_QOS, FIELD_NODE, "", "view",
                "data lost so far per node (storage overflow, Mb), layout dim 'node'")
FIELD_JAMMER_MAP = _t("iot_field/jammer_map", OccupancyGrid, LATCHED_QOS, FIELD_NODE, "", "view",
                      "observation jammer layer (INR dB / inr_db_max in [0, 1]) x 100, per episode")
FIELD_JAMMER_LAYER = _t("iot_field/jammer_layer", Float64MultiArray, LATCHED_QOS, FIELD_NODE, "", "view",
                        "the exact jammer layer [y, x] (float64, layout dims 'y', 'x'), per episode")
FIELD_SINR_MAP = _t("iot_field/sinr_map", OccupancyGrid, LATCHED_QOS, FIELD_NODE, "", "view",
                    "mean SINR of the best node with the whole band, scaled from sinr_grid_range_db to "
                    "0..100, per episode")
FIELD_SINR_DB = _t("iot_field/sinr_db", Float64MultiArray, LATCHED_QOS, FIELD_NODE, "", "view",
                   "the exact mean SINR map in dB [y, x] (no shadowing, whole band B, best node)")
FIELD_MARKERS = _t("iot_field/markers", MarkerArray, LATCHED_QOS, FIELD_NODE, "", "view",
                   "IoT nodes (colour and label = remaining data) and jammers (main-lobe footprint at "
                   "altitude H, power, beamwidth)")

# ---- mission (planner node, or the lockstep client of make_ros_sim) -------------------------------
CLOCK = _t("/clock", Clock, CLOCK_QOS, PLANNER_NODE, "any node with use_sim_time", "mission",
           "sim time: flight period n, slot m at n * 1 s + m * 0.25 s (cumulative over episodes)")
MISSION_EPISODE = _t("mission/episode", String, LATCHED_QOS, _PLANNER, "", "mission",
                     "JSON {scenario, config, seed, start, fingerprint, session, stamp_ns}: what replay "
                     "needs to rebuild the mission")
MISSION_PERIOD = _t("mission/period", Float64MultiArray, EVENT_QOS, _PLANNER, "", "mission",
                    "record MISSION_PERIOD: per flight period option, r_f, r_up (eq. 13), reward so far")
MISSION_SUMMARY = _t("mission/summary", String, LATCHED_QOS, _PLANNER, "", "mission",
                     "JSON of MissionSim.summary() (the `hdrl episode --json` object) at mission end")

TOPICS: tuple[TopicSpec, ...] = (
    UAV_CMD_RESET, UAV_CMD_FLY, UAV_STATE, UAV_ERROR, UAV_POSE, UAV_BATTERY, UAV_PATH, UAV_STATUS,
    FIELD_CMD_RESET, FIELD_CMD_BEGIN, FIELD_CMD_SPLIT, FIELD_EPISODE, FIELD_SLOT_CHANNEL, FIELD_SLOT, FIELD_ERROR,
    FIELD_REMAINING, FIELD_COLLECTED, FIELD_LOST, FIELD_JAMMER_MAP, FIELD_JAMMER_LAYER, FIELD_SINR_MAP,
    FIELD_SINR_DB, FIELD_MARKERS,
    CLOCK, MISSION_EPISODE, MISSION_PERIOD, MISSION_SUMMARY,
)

#: What a bag needs so that replay can recompute MissionSim.summary() (see docs/ROS_GRAPH.md): the
#: one list of replay topics (``hdrl bag replay`` reads these and only these).
REPLAY_TOPICS: tuple[TopicSpec, ...] = (
    MISSION_EPISODE, UAV_CMD_FLY, UAV_STATE, FIELD_EPISODE, FIELD_CMD_SPLIT, FIELD_SLOT, MISSION_PERIOD,
    MISSION_SUMMARY,
)
#: The replay topics that drive MissionSim again (:func:`hdrl_planner.ros.replay_summary.summaries_from_messages`);
#: a recording without one of them holds no mission.  The others (the per-period record and the
#: published summary) are there to compare with.
REPLAY_INPUTS: tuple[TopicSpec, ...] = tuple(t for t in REPLAY_TOPICS if t not in (MISSION_PERIOD, MISSION_SUMMARY))


def by_name(name: str) -> TopicSpec:
    """The spec of a topic by its (relative or /-prefixed) name."""
    key = name.lstrip("/")
    for t in TOPICS:
        if t.name.lstrip("/") == key:
            return t
    raise KeyError(f"unknown topic {name!r}; known: {', '.join(t.name for t in TOPICS)}")


def qos_text(qos: QoSProfile) -> str:
    rel = "reliable" if qos.reliability == ReliabilityPolicy.RELIABLE else "best_effort"
    dur = "transient_local" if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL else "volatile"
    hist = f"keep_last {qos.depth}" if qos.history == HistoryPolicy.KEEP_LAST else "keep_all"
    return f"{rel}, {hist}, {dur}"


def markdown_table() -> str:
    """The topic table of docs/ROS_GRAPH.md."""
    lines = ["| topic | type | QoS | publisher | subscribers | what |", "|---|---|---|---|---|---|"]
    for t in TOPICS:
        lines.append(f"| `{t.name}` | `{t.type_name}` | {qos_text(t.qos)} | {t.publisher} | "
                     f"{t.subscribers or '(viewers, recorder)'} | {t.description} |")
    return "\n".join(lines)
