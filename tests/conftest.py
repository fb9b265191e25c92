"""Shared fixtures: an isolated ROS domain per graph test, a polling ``wait_for``, and the 20 s
mission the bag tests write (``mission_bags.py``)."""

from __future__ import annotations

import itertools
import os
import time
from collections.abc import Callable, Iterator

import pytest

# Graph tests talk over loopback only, and each gets its own domain (see ros_domain).
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

# Spread sessions that run at the same time on one machine (CI, a developer) over the 0..101 range.
_DOMAINS = itertools.count((os.getpid() * 37) % 90)


def next_domain_id() -> int:
    """A ROS domain id in 1..101 not used by an earlier test of this session."""
    return 1 + next(_DOMAINS) % 101


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """This test's own ``ROS_DOMAIN_ID`` (also exported for child processes)."""
    domain = next_domain_id()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return domain


@pytest.fixture
def ros_context(ros_domain: int) -> Iterator[object]:
    """An initialised rclpy Context on this test's domain, shut down afterwards."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx, domain_id=ros_domain, signal_handler_options=None)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def wait_for(
    cond: Callable[[], bool],
    timeout: float,
    step: Callable[[], None] | None = None,
    poll: float = 0.01,
) -> bool:
    """Call ``step`` (or sleep) until ``cond()`` is true or ``timeout`` [s] passes."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        if step is not None:
            step()
        else:
            time.sleep(poll)
    return cond()


@pytest.fixture(scope="module")
def mission() -> object:
    """The 20 s plain-loop mission of the working SIFOFLC set (a ``MissionRecord``)."""
    from mission_bags import working_mission

    return working_mission()
