"""A tiny test node: publishes std_msgs/String and geometry_msgs/PoseStamped, and optionally one
latched (transient_local) std_msgs/String, then lingers.  Knobs exist to misbehave on purpose
(exit early, ignore SIGINT/SIGTERM, leave a grandchild behind).

    python tests/ros/talker.py --name talker --count 20 --rate 50 --wait-subscribers 1

Message i (0-based): String data "msg <i>"; PoseStamped frame_id "map", stamp = i * 0.25 s,
position (i, 2 i, 30), orientation w = 1.  Latched: String "latched <name>" on --latched-topic.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # before rclpy.init: never leave loopback


def parse(argv):
    p = argparse.ArgumentParser()
    p.add_argument("--name", default="talker")
    p.add_argument("--count", type=int, default=10, help="messages per topic (0: until stopped)")
    p.add_argument("--rate", type=float, default=20.0)
    p.add_argument("--topic", default="/chatter")
    p.add_argument("--pose-topic", default="/pose")
    p.add_argument("--latched-topic", default="", help="also publish one transient_local String here")
    p.add_argument("--wait-subscribers", type=int, default=0,
                   help="before publishing, wait until each publisher has this many subscriptions")
    p.add_argument("--wait-timeout", type=float, default=10.0)
    p.add_argument("--linger", type=float, default=-1.0, help="after publishing, stay this long (<0: forever)")
    p.add_argument("--exit-after", type=float, default=-1.0, help="exit with --exit-code after this long")
    p.add_argument("--exit-code", type=int, default=3)
    p.add_argument("--ignore-signals", action="store_true", help="ignore SIGINT and SIGTERM")
    p.add_argument("--spawn-grandchild", action="store_true", help="start a 'sleep 300' in our group")
    p.add_argument("--no-ros", action="store_true", help="do not create a node at all")
    return p.parse_known_args(argv)[0]


def main(argv=None) -> int:
    args = parse(sys.argv[1:] if argv is None else argv)
    if args.ignore_signals:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if args.spawn_grandchild:
        child = subprocess.Popen(["sleep", "300"])
        print(f"grandchild pid {child.pid}", flush=True)
    t_start = time.monotonic()
    if args.no_ros:
        print("started (no ROS)", flush=True)
        while args.exit_after < 0 or time.monotonic() - t_start < args.exit_after:
            time.sleep(0.05)
        print("exiting on purpose", flush=True)
        return args.exit_code

    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions
    from std_msgs.msg import String

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO if args.ignore_signals else None)
    node = rclpy.create_node(args.name)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = [node.create_publisher(String, args.topic, qos), node.create_publisher(PoseStamped, args.pose_topic, qos)]
    if args.latched_topic:
        latched = node.create_publisher(
            String, args.latched_topic, QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        latched.publish(String(data=f"latched {args.name}"))
    print(f"talker {args.name} up (pid {os.getpid()})", flush=True)

    def expired() -> bool:
        return args.exit_after >= 0 and time.monotonic() - t_start >= args.exit_after

    try:
        if args.wait_subscribers:
            deadline = time.monotonic() + args.wait_timeout
            while any(p.get_subscription_count() < args.wait_subscribers for p in pubs):
                if time.monotonic() > deadline:
                    print("timed out waiting for subscribers", flush=True)
                    return 4
                rclpy.spin_once(node, timeout_sec=0.02)
            print(f"subscribers matched after {args.wait_timeout - (deadline - time.monotonic()):.2f} s",
                  flush=True)
            t_end = time.monotonic() + 0.3  # let the subscriber side finish matching too
            while time.monotonic() < t_end:
                rclpy.spin_once(node, timeout_sec=0.02)
        i = 0
        period = 1.0 / args.rate
        next_t = time.monotonic()
        while args.count == 0 or i < args.count:
            if expired():
                break
            pubs[0].publish(String(data=f"msg {i}"))
            pose = PoseStamped()
            pose.header.frame_id = "map"
            pose.header.stamp.sec, pose.header.stamp.nanosec = divmod(i * 250_000_000, 1_000_000_000)
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = float(i), 2.0 * i, 30.0
            pose.pose.orientation.w = 1.0
            pubs[1].publish(pose)
            i += 1
            next_t += period
            while time.monotonic() < next_t:
                rclpy.spin_once(node, timeout_sec=max(0.0, next_t - time.monotonic()))
        print(f"talker {args.name} published {i}", flush=True)
        t_linger = time.monotonic()
        while args.linger < 0 or time.monotonic() - t_linger < args.linger:
            if expired():
                print("exiting on purpose", flush=True)
                return args.exit_code
            rclpy.spin_once(node, timeout_sec=0.05)
        return 0
    except KeyboardInterrupt:
        return 0
    except Exception as exc:  # rclpy's ExternalShutdownException on SIGTERM
        if type(exc).__name__ == "ExternalShutdownException":
            return 0
        raise
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    try:
        code = main()
    except KeyboardInterrupt:
        # SIGINT outside main's try block (while starting up, or in the cleanup after rclpy's own
        # shutdown was caught): still a clean stop, not death by SIGINT (-2)
        code = 0
    sys.exit(code)
