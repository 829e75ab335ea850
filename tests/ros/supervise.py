"""Driver for the Ctrl-C test: supervise N talkers with run_supervised() until interrupted.

    python tests/ros/supervise.py RUN_DIR DOMAIN [--talkers 2] [--grandchild]

Prints "supervisor: up: talker_0 (pid P), ..." once all are up; exits with run_supervised's code
(130 after SIGINT or SIGTERM).
"""

from __future__ import annotations

import argparse
import os
import sys

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# helpers.py sits next to this script, so it is importable (sys.path[0] is this folder)
from helpers import talker_cmd  # noqa: E402

from hdrl_planner.ros.supervisor import NodeSpec, run_supervised  # noqa: E402


def main() -> int:
    import faulthandler
    import signal

    faulthandler.register(signal.SIGUSR1, all_threads=True)  # a test that times out dumps our stacks
    # A shell starts background jobs with SIGINT ignored, and Python then keeps it ignored; the
    # tests send SIGINT on purpose, so take the default Ctrl-C behaviour back.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    p = argparse.ArgumentParser()
    p.add_argument("run_dir")
    p.add_argument("domain", type=int)
    p.add_argument("--talkers", type=int, default=2)
    p.add_argument("--grandchild", action="store_true")
    args = p.parse_args()
    specs = []
    for i in range(args.talkers):
        extra = ["--spawn-grandchild"] if args.grandchild and i == 0 else []
        specs.append(NodeSpec(f"talker_{i}", talker_cmd("--name", f"talker_{i}", "--count", "0",
                                                         "--rate", "5", "--topic", f"/chatter_{i}",
                                                         "--pose-topic", f"/pose_{i}", *extra)))
    return run_supervised(specs, args.run_dir, domain_id=args.domain, out=sys.stdout,
                          ready_timeout=20, sigint_timeout=3, sigterm_timeout=2)


if __name__ == "__main__":
    sys.exit(main())
