"""The ``uav_sim`` ROS 2 node: a thin adapter over :class:`uav_sim.flight.UavSim`.

It executes the lockstep commands of the planner (``uav/cmd/reset``, ``uav/cmd/fly``), answers each
on ``uav/state`` (exact float64 record, see :mod:`hdrl_interfaces.records`) and then publishes
the views: ``uav/pose`` (PoseStamped in ``map``, cell centre in m, z = altitude), ``uav/battery``
(BatteryState in ``base_link``: percentage = E / E_max in [0, 1]; charge, capacity and voltage
unknown, NaN), ``uav/path`` (the flown path, latched) and ``uav/status`` (std_msgs/String JSON:
energy, collision, landed, crashed ...).
Topic names and QoS: :mod:`hdrl_interfaces.topics`.

Parameters: ``scenario``, ``config``, ``overrides`` (must match the planner's; checked with a
fingerprint at every reset), ``viewer_rate_hz`` (re-publish pose and battery at this wall-clock
rate for viewers; 0 = only on events), ``path_rate_hz`` (the growing path is published at most at
this wall-clock rate, and always at reset, landing and empty battery), ``use_sim_time``;
``extra_subscribers`` (at a session's first reset, wait until each topic has this many subscribers
besides the planner: a bag recorder; :class:`~hdrl_interfaces.runtime.LockstepServer`);
``viewer_rate_hz`` and ``path_rate_hz`` are writable at runtime, the others read-only.  Message
stamps are the sim time at which the pose/energy holds: the episode start after a reset, the end
of the period after a flight (the fly command itself is stamped with the period's start).

Run: ``hdrl run uav_sim uav_sim_node --ros-args -p scenario:=2`` (or ``python -m uav_sim.node``).
"""

from __future__ import annotations

import json
import math
import sys
import time

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import BatteryState
from std_msgs.msg import String

from hdrl_interfaces import topics as T
from hdrl_interfaces.runtime import LockstepServer, declare, declare_mission, nonnegative, run_node
from hdrl_interfaces.records import SimTime, stamp_msg, uav_schemas

from .flight import MOVES, NUM_OPTIONS, Option, UavSim


def _yaw_quaternion(yaw: float) -> tuple[float, float]:
    return math.sin(yaw / 2.0), math.cos(yaw / 2.0)  # (z, w)


class UavSimNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__(T.UAV_NODE, **kwargs)
        setup = declare_mission(self)
        self.fingerprint = setup.fingerprint
        self.world = setup.scenario.world
        self.config = setup.config
        self.altitude_m = setup.config.uav.altitude_m
        self.sim = UavSim(self.world, setup.config.uav_params())
        self._viewer_timer = None
        viewer_rate = declare(self, "viewer_rate_hz", 0.0,
                              "re-publish pose and battery at this wall-clock rate (0 = only on events; writable)",
                              check=nonnegative, on_set=self._set_viewer_rate)
        path_rate = declare(self, "path_rate_hz", 2.0, "publish uav/path at most at this wall-clock rate, and at "
                            "reset, landing and empty battery (0 = every period; writable)", check=nonnegative,
                            on_set=self._set_path_rate)
        self._set_path_rate(path_rate)
        self._path_published = -math.inf

        self.period_ns = SimTime(setup.config).period_ns
        self.schemas = uav_schemas()
        self.server = LockstepServer(self, T.UAV_NODE, T.UAV_ERROR)
        self.state_pub = self.create_publisher(T.UAV_STATE.msg_type, T.UAV_STATE.name, T.UAV_STATE.qos)
        self.pose_pub = self.create_publisher(PoseStamped, T.UAV_POSE.name, T.UAV_POSE.qos)
        self.battery_pub = self.create_publisher(BatteryState, T.UAV_BATTERY.name, T.UAV_BATTERY.qos)
        self.path_pub = self.create_publisher(Path, T.UAV_PATH.name, T.UAV_PATH.qos)
        self.status_pub = self.create_publisher(String, T.UAV_STATUS.name, T.UAV_STATUS.qos)
        self.server.watch(replies=[self.state_pub],
                          views=[self.pose_pub, self.battery_pub, self.path_pub, self.status_pub])
        self.lockstep_subscriptions = [
            self.create_subscription(T.UAV_CMD_RESET.msg_type, T.UAV_CMD_RESET.name, self.on_reset,
                                     T.UAV_CMD_RESET.qos),
            self.create_subscription(T.UAV_CMD_FLY.msg_type, T.UAV_CMD_FLY.name, self.on_fly, T.UAV_CMD_FLY.qos),
        ]

        self.path = Path()
        self.path.header.frame_id = T.FRAME_ID
        self.yaw = 0.0
        self.period = -1
        self.stamp_ns = 0
        self._set_viewer_rate(viewer_rate)
        self.get_logger().info(f"ready: {setup.scenario.name}, start {self.world.default_start()}, "
                               f"fingerprint {self.fingerprint:012x}")

    # ---- writable parameters (node_common.declare on_set) -----------------------------------------
    def _set_path_rate(self, rate_hz: float) -> None:
        self.path_interval_s = 1.0 / rate_hz if rate_hz > 0.0 else 0.0

    def _set_viewer_rate(self, rate_hz: float) -> None:
        if self._viewer_timer is not None:
            self.destroy_timer(self._viewer_timer)
            self._viewer_timer = None
        if rate_hz > 0.0:
            self._viewer_timer = self.create_timer(1.0 / rate_hz, self.publish_pose_battery,
                                                   clock=Clock(clock_type=ClockType.STEADY_TIME))

    # ---- lockstep commands ---------------------------------------------------------------------
    def on_reset(self, msg) -> None:
        if not self.server.accept(msg, is_reset=True):
            return
        cmd = self.server.decode(self.schemas["reset"], msg)
        if cmd is None:
            return
        x, y = cmd["start_x"], cmd["start_y"]
        start = (int(x), int(y)) if x.is_integer() and y.is_integer() else None  # (not NaN or inf)
        if start is None or not self.world.inside(start) or self.world.no_fly[start[1], start[0]]:
            self.server.refuse(msg, f"start cell {[x, y] if start is None else list(start)} is outside the map "
                               "or in a no-fly cell")
            return
        self.sim.reset(start)
        self.server.episode_ready = True
        self.period, self.stamp_ns, self.yaw = -1, int(cmd["stamp_ns"]), 0.0
        self.path.poses = []
        self.server.reply((self.state_pub, self._state(cmd, collided=False, landed=False, used=0.0)))
        self.publish_views(None, False, False, 0.0)

    def on_fly(self, msg) -> None:
        if not self.server.accept(msg):
            return
        cmd = self.server.decode(self.schemas["fly"], msg)
        if cmd is None:
            return
        option = cmd["option"]
        if not self.server.episode_ready:
            self.server.refuse(msg, "fly before reset")
            return
        if not (option.is_integer() and 0 <= option < NUM_OPTIONS):
            self.server.refuse(msg, f"option must be an integer in 0..{NUM_OPTIONS - 1}, got {option!r}")
            return
        option = Option(int(option))
        res = self.sim.fly(option)
        # the command is stamped with the start of its period; the pose, energy and status after
        # the period's flight hold at its end (MODEL.md 3: position p_u(delta_{n+1}))
        self.period, self.stamp_ns = int(cmd["period"]), int(cmd["stamp_ns"]) + self.period_ns
        if option in MOVES and not res.collided:
            dx, dy = MOVES[option]
            self.yaw = math.atan2(dy, dx)
        self.server.reply((self.state_pub, self._state(cmd, res.collided, res.landed, res.energy_used)))
        self.publish_views(option, res.collided, res.landed, res.energy_used)

    def _state(self, cmd, collided: bool, landed: bool, used: float):
        header = [cmd[k] for k in ("session", "seq", "stamp_ns", "period", "slot")]
        sim = self.sim
        return self.schemas["state"].encode(
            header, fingerprint=self.fingerprint, cell_x=sim.cell[0], cell_y=sim.cell[1], energy=sim.energy,
            energy_used=used, collided=float(collided), landed=float(landed), energy_max=sim.params.energy_max,
            move_cost=sim.move_cost, hover_cost=sim.hover_cost)

    # ---- views -----------------------------------------------------------------------------------
    def _pose(self) -> PoseStamped:
        pose = PoseStamped()
        pose.header.frame_id = T.FRAME_ID
        pose.header.stamp = stamp_msg(self.stamp_ns)
        x, y = self.world.cell_centre_m(self.sim.cell)
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = float(x), float(y), self.altitude_m
        pose.pose.orientation.z, pose.pose.orientation.w = _yaw_quaternion(self.yaw)
        return pose

    def _battery(self) -> BatteryState:
        """sensor_msgs/BatteryState semantics: the model's energy is not in Ah, so charge, capacity
        and design_capacity are unknown (NaN), as are voltage, current and temperature; percentage
        = E / E_max in [0, 1].  The energy itself is in uav/status and the uav/state record."""
        e, e_max = self.sim.energy, self.sim.params.energy_max
        msg = BatteryState()
        msg.header.frame_id = T.UAV_FRAME_ID
        msg.header.stamp = stamp_msg(self.stamp_ns)
        nan = float("nan")
        msg.voltage = msg.temperature = msg.current = nan
        msg.charge = msg.capacity = msg.design_capacity = nan
        msg.percentage = float(min(max(e / e_max, 0.0), 1.0))
        msg.power_supply_status = (BatteryState.POWER_SUPPLY_STATUS_NOT_CHARGING if self.sim.landed
                                   else BatteryState.POWER_SUPPLY_STATUS_DISCHARGING)
        msg.power_supply_health = (BatteryState.POWER_SUPPLY_HEALTH_DEAD if e <= 0.0
                                   else BatteryState.POWER_SUPPLY_HEALTH_GOOD)
        msg.power_supply_technology = BatteryState.POWER_SUPPLY_TECHNOLOGY_UNKNOWN
        msg.present = True
        msg.location = "uav"
        return msg

    def publish_pose_battery(self) -> None:
        if self.server.episode_ready:
            self.pose_pub.publish(self._pose())
            self.battery_pub.publish(self._battery())

    def publish_views(self, option: Option | None, collided: bool, landed: bool, used: float) -> None:
        pose = self._pose()
        if self.pose_pub.get_subscription_count():  # volatile views: built only when someone listens
            self.pose_pub.publish(pose)
        if self.battery_pub.get_subscription_count():
            self.battery_pub.publish(self._battery())
        self.path.header.stamp = pose.header.stamp
        self.path.poses.append(pose)
        empty = self.sim.energy <= 0.0
        now = time.monotonic()
        if option is None or landed or empty or now - self._path_published >= self.path_interval_s:
            self._path_published = now
            self.path_pub.publish(self.path)  # latched: always (a viewer may join later)
        if not self.status_pub.get_subscription_count():
            return
        x, y = self.world.cell_centre_m(self.sim.cell)
        status = {
            "stamp_ns": self.stamp_ns, "period": self.period,
            "option": option.name.lower() if option is not None else None,
            "cell": [int(self.sim.cell[0]), int(self.sim.cell[1])],
            "position_m": [float(x), float(y), float(self.altitude_m)],
            "energy": float(self.sim.energy), "energy_used": float(used), "collision": bool(collided),
            "landed": bool(landed), "battery_empty": bool(empty), "crashed": bool(empty and not landed),
        }
        self.status_pub.publish(String(data=json.dumps(status)))


def main(args: list[str] | None = None) -> int:
    return run_node(UavSimNode, args)


if __name__ == "__main__":
    sys.exit(main())
