"""Waiting on a few subscriptions without the executor's per-call overhead.

``Executor.spin_once`` rebuilds its wait set from every entity of every node (publishers' QoS
event handlers, parameter services, timers ...) on each call, which costs a few hundred
microseconds of Python per message -- more than the DDS round trip itself.  The lockstep hot path
(a node waiting for its next command, the client waiting for a reply) only needs a handful of
subscriptions: :class:`DirectWaiter` waits on exactly those and runs their callbacks in the
calling thread.  Everything else (timers, parameter services) is still served by the node's
executor, run with a zero timeout at least every ``housekeeping_s`` (:func:`spin_lockstep`).

It uses rclpy's wait-set binding (``rclpy.impl.implementation_singleton``), as rclpy's own
``wait_for_message`` does.
"""

from __future__ import annotations

import time
from contextlib import ExitStack, contextmanager
from typing import Sequence

from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy


class DirectWaiter:
    """Wait on ``subscriptions`` and call their callbacks for every message taken."""

    def __init__(self, node, subscriptions: Sequence) -> None:
        self.node = node
        self.subs = list(subscriptions)
        self._ws = None

    def add(self, subscription) -> None:
        self.subs.append(subscription)
        self._ws = None

    def wait(self, timeout_s: float) -> int:
        """Wait up to ``timeout_s`` for a message; handle all that are ready; return how many."""
        ctx = self.node.context
        with shutdown_ends(ctx), ExitStack() as stack:  # a signal may shut the context down mid-wait
            for sub in self.subs:
                stack.enter_context(sub.handle)
            stack.enter_context(ctx.handle)
            if self._ws is None:
                self._ws = _rclpy.WaitSet(len(self.subs), 0, 0, 0, 0, 0, ctx.handle)
            ws = self._ws
            ws.clear_entities()
            for sub in self.subs:
                ws.add_subscription(sub.handle)
            ws.wait(max(int(timeout_s * 1e9), 0))
            ready = [sub for i, sub in enumerate(self.subs) if ws.is_ready("subscription", i)]
        handled = 0
        with shutdown_ends(ctx):  # ... or while a callback publishes its reply
            for sub in ready:
                with sub.handle:
                    while (taken := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                        sub.callback(taken[0])
                        handled += 1
        if not ctx.ok():
            raise ExternalShutdownException()
        return handled


@contextmanager
def shutdown_ends(ctx):
    """A callback that fails because SIGINT/SIGTERM shut the context down under it (a publish then
    raises RCLError "publisher's context is invalid") ends the spin as a clean shutdown, not a crash;
    any other error is raised as it is."""
    try:
        yield
    except ExternalShutdownException:
        raise
    except Exception:
        if not ctx.ok():
            raise ExternalShutdownException() from None
        raise


def spin_lockstep(node, executor, subscriptions: Sequence, housekeeping_s: float = 0.05) -> None:
    """Like ``executor.spin()``, with the lockstep ``subscriptions`` on the fast path.

    Returns when the context shuts down (SIGINT/SIGTERM with rclpy's signal handlers) by raising
    ExternalShutdownException, as ``rclpy.spin`` does.
    """
    waiter = DirectWaiter(node, subscriptions)
    last = time.monotonic()
    while True:
        handled = waiter.wait(housekeeping_s)
        now = time.monotonic()
        if not handled or now - last >= housekeeping_s:
            last = now
            with shutdown_ends(node.context):
                executor.spin_once(timeout_sec=0.0)
            if not node.context.ok():
                raise ExternalShutdownException()
