"""A simulator node waits, at a session's first reset, until its topics are matched to the extra
subscribers (a bag recorder) besides the planner: ``LockstepServer.wait_for_subscribers``, on real
rclpy publishers and subscriptions in one process (DDS matches them as it would across processes)."""

from __future__ import annotations

import time

import pytest

ROS_TEST_DOMAIN = 27


@pytest.fixture
def ros(ros_env_vars):
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_env_vars, signal_handler_options=SignalHandlerOptions.NO)
    nodes = []

    def make(name, **kwargs):
        nodes.append(rclpy.create_node(name, context=ctx, **kwargs))
        return nodes[-1]

    yield make
    for node in nodes:
        node.destroy_node()
    ctx.try_shutdown()


def _server(make, extra: int):
    from rclpy.parameter import Parameter
    from std_msgs.msg import String

    from hdrl_interfaces import topics as T
    from hdrl_interfaces.runtime import LockstepServer

    node = make("uav_sim", parameter_overrides=[Parameter("extra_subscribers", value=extra)])
    server = LockstepServer(node, T.UAV_NODE, T.UAV_ERROR)
    reply = node.create_publisher(String, "/wait_test/state", 10)
    view = node.create_publisher(String, "/wait_test/pose", 10)
    server.watch(replies=[reply], views=[view])
    return server


def test_the_node_waits_for_the_planner_and_the_recorder_on_each_topic(ros):
    from std_msgs.msg import String

    server = _server(ros, extra=1)
    assert server.extra_subscribers == 1
    # nobody: both topics short, after the whole timeout
    t0 = time.monotonic()
    assert server.wait_for_subscribers(timeout_s=0.3) == ["/wait_test/state", "/wait_test/pose"]
    assert time.monotonic() - t0 >= 0.3
    # the planner on the reply: the reply needs 1 + 1 and the view 1, so both are still short
    planner = ros("planner")
    planner.create_subscription(String, "/wait_test/state", lambda m: None, 10)
    assert server.wait_for_subscribers(timeout_s=1.0) == ["/wait_test/state", "/wait_test/pose"]
    # the recorder on both: matched (DDS discovery, well within 20 s even on a loaded machine)
    recorder = ros("hdrl_recorder")
    for topic in ("/wait_test/state", "/wait_test/pose"):
        recorder.create_subscription(String, topic, lambda m: None, 10)
    t0 = time.monotonic()
    assert server.wait_for_subscribers(timeout_s=20.0) == []
    assert time.monotonic() - t0 < 20.0


def test_without_extra_subscribers_the_node_does_not_wait(ros):
    server = _server(ros, extra=0)
    t0 = time.monotonic()
    assert server.wait_for_subscribers(timeout_s=5.0) == []  # nobody subscribes, and no wait
    assert time.monotonic() - t0 < 1.0
