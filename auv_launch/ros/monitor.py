"""Follow a running graph's progress from outside it: the simulator's latched ``sim/status``.

A small rclpy node in its own Context (on the graph's domain) and thread; it costs one DDS
participant and about one message per wall second (the simulator's status rate).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable

import rclpy
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.signals import SignalHandlerOptions

from auv_contract.interface import SIM_STATUS
from auv_contract.ros.qos import msg_class, qos_profile
from auv_launch.processes import discovery_env


class StatusMonitor:
    """Calls ``on_status(t [s], state)`` for every ``sim/status`` of the graph on ``domain_id``.

    Use as a context manager around the graph run.
    """

    def __init__(
        self,
        domain_id: int,
        on_status: Callable[[float, str], None],
        namespace: str = "/",
        *,
        local_only: bool = True,
    ) -> None:
        self._domain, self._cb, self._ns = domain_id, on_status, namespace
        os.environ.update(discovery_env(local_only=local_only))  # as the graph's (launcher)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="status-monitor", daemon=True)

    def __enter__(self) -> StatusMonitor:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)

    def _on_msg(self, msg: object) -> None:
        values = {kv.key: kv.value for kv in msg.values}  # type: ignore[attr-defined]
        try:
            t = float(values.get("t", "nan"))
        except ValueError:
            t = float("nan")
        self._cb(t, values.get("state", ""))

    def _run(self) -> None:
        ctx = Context()
        rclpy.init(
            context=ctx, domain_id=self._domain, signal_handler_options=SignalHandlerOptions.NO
        )
        node = rclpy.create_node(
            "progress_monitor",
            context=ctx,
            namespace=self._ns,
            start_parameter_services=False,
            enable_rosout=False,
        )
        node.create_subscription(
            msg_class(SIM_STATUS), SIM_STATUS.name, self._on_msg, qos_profile(SIM_STATUS)
        )
        ex = EventsExecutor(context=ctx)
        ex.add_node(node)
        try:
            while not self._stop.is_set() and ctx.ok():
                ex.spin_once(timeout_sec=0.1)
        finally:
            ex.remove_node(node)
            ex.shutdown(timeout_sec=0.1)
            node.destroy_node()
            rclpy.try_shutdown(context=ctx)
