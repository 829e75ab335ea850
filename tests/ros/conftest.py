"""What every test under tests/ros/ shares: the ``ros`` marker on the whole folder and the
``ros_env_vars`` fixture (a test asks for it by name; nothing to import).  Plain helpers (REPO,
LineReader, pid_alive, group_members, talker_cmd) are in ``helpers.py``."""

from __future__ import annotations

from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent

# This project's tests own ROS_DOMAIN_ID 21..29 (other work on the machine uses other domains).
DOMAINS = range(21, 30)


def pytest_collection_modifyitems(items):
    """Folder-level ``pytestmark = pytest.mark.ros``: every test of this folder is a ROS test."""
    for item in items:
        if HERE in Path(item.path).resolve().parents:
            item.add_marker(pytest.mark.ros)


def _hold_test_domain(domain: int, timeout_s: float = 600.0):
    """A machine-wide lock on this test domain while one test uses it, so that two test sessions at
    once on one machine (two checkouts, a helper's run beside CI) take turns instead of answering
    each other's parameter services.  A lock file of its own (``tests/`` under the bringup lock
    folder): a bringup started by the test still finds its requested domain free."""
    import time

    from hdrl_planner.ros.domains import lock_dir, try_lock

    deadline = time.monotonic() + timeout_s
    while True:
        lock = try_lock(domain, lock_dir() / "tests")
        if lock is not None:
            return lock
        if time.monotonic() > deadline:
            pytest.fail(f"ROS_DOMAIN_ID {domain} stayed in use by another test session for {timeout_s:.0f} s")
        time.sleep(0.2)


@pytest.fixture
def ros_env_vars(request, tmp_path, monkeypatch):
    """Loopback-only discovery, a per-test temporary ROS_LOG_DIR, and the test module's domain.

    The module picks its domain with ``ROS_TEST_DOMAIN = 2x`` (21..29); default 21.
    Returns the domain id.
    """
    domain = int(getattr(request.module, "ROS_TEST_DOMAIN", 21))
    assert domain in DOMAINS, f"tests must use ROS_DOMAIN_ID 21..29, not {domain}"
    request.addfinalizer(_hold_test_domain(domain).release)
    log_dir = tmp_path / "ros_log"
    log_dir.mkdir()
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_LOG_DIR", str(log_dir))
    monkeypatch.delenv("HDRL_DISCOVERY_RANGE", raising=False)
    return domain
