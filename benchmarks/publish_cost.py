#!/usr/bin/env python3
"""What one rclpy publish of a lockstep-sized record costs, alone on the machine.

    .venv/bin/python benchmarks/publish_cost.py [--count 1500] [--domain-id 78]

A publisher of ``std_msgs/Float64MultiArray`` (36 doubles and a record label, a period's split
record) in this process and an idle subscriber in another, the lockstep QoS (reliable,
keep_last 1000, volatile), ~0.2 ms of Python work between publishes. It prints the median and p90
publish time with no subscriber, and with one under the default transports, the ASYNCHRONOUS
publication mode and UDPv4 only. Compare these with the per-call publish time cProfile shows during
ROS training (BENCHMARKS.md): the difference is time spent waiting for the CPU.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

SUBSCRIBER = r"""
import sys, time, rclpy
from std_msgs.msg import Float64MultiArray
from hdrl_interfaces.topics import EVENT_QOS
rclpy.init()
node = rclpy.create_node("publish_cost_sub")
node.create_subscription(Float64MultiArray, "publish_cost", lambda m: None, EVENT_QOS)
from rclpy.executors import ExternalShutdownException
end = time.monotonic() + float(sys.argv[1])
try:
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.1)
except ExternalShutdownException:  # SIGTERM from the benchmark: done
    pass
rclpy.try_shutdown()
"""

PUBLISHER = r"""
import array, statistics, sys, time, rclpy
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from hdrl_interfaces.topics import EVENT_QOS
rclpy.init()
node = rclpy.create_node("publish_cost_pub")
pub = node.create_publisher(Float64MultiArray, "publish_cost", EVENT_QOS)
want, count = int(sys.argv[1]), int(sys.argv[2])
deadline = time.monotonic() + 10.0
while pub.get_subscription_count() < want and time.monotonic() < deadline:
    time.sleep(0.05)
time.sleep(0.5)
msg = Float64MultiArray()
label = "FIELD_SPLIT: session seq stamp_ns period slot cell_x cell_y slots bandwidth_hz[28]"
msg.layout = MultiArrayLayout(dim=[MultiArrayDimension(label=label, size=36, stride=36)])
msg.data = array.array("d", [1.0] * 36)
times = []
for _ in range(count):
    sum(i * i for i in range(3000))  # the planner's work between two publishes
    t0 = time.perf_counter()
    pub.publish(msg)
    times.append(time.perf_counter() - t0)
times.sort()
print(f"{pub.get_subscription_count()} {statistics.median(times) * 1e6:.0f} {times[int(0.9 * len(times))] * 1e6:.0f}")
rclpy.try_shutdown()
"""


def run(code: str, args: list[str], env: dict) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", code, *args], env=env, stdout=subprocess.PIPE, text=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=1500)
    ap.add_argument("--domain-id", type=int, default=78)
    args = ap.parse_args()
    base = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=str(args.domain_id))
    print(f"date {time.strftime('%Y-%m-%d %H:%M:%S %Z')}, load average {os.getloadavg()[0]:.2f}")
    cases = [("no subscriber", {}, 0), ("default transports", {}, 1),
             ("ASYNCHRONOUS publication", {"RMW_FASTRTPS_PUBLICATION_MODE": "ASYNCHRONOUS"}, 1),
             ("UDPv4 only", {"FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}, 1)]
    for name, extra, subscribers in cases:
        env = dict(base, **extra)
        sub = run(SUBSCRIBER, ["30"], env) if subscribers else None
        try:
            out, _ = run(PUBLISHER, [str(subscribers), str(args.count)], env).communicate(timeout=60)
        finally:
            if sub is not None:
                sub.terminate()
                sub.wait(timeout=10)
        matched, median_us, p90_us = out.split()
        print(f"{name:26s} subscribers {matched}: publish median {median_us} us, p90 {p90_us} us")


if __name__ == "__main__":
    main()
