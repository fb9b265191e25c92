"""The replay node: a bag's odometry and references, in lockstep, into real controller nodes.

``python -m auv_bag.ros.replay_node --ros-args -p bag:=run.mcap -p output:=replay.mcap`` (or the
graph that ``auv-tuner replay`` launches, this node its end node). The pure part is
:mod:`auv_bag.replay`. The node plays the simulator's part of the lockstep without integrating
anything: tick k is the references stamped ``t_k``, ``/clock`` (``t_k``) and the recorded
odometry of ``t_k`` (``/odom``, then the odometry topic), and tick k+1 goes out once every
required command stamped ``t_k`` (``fins/rudder_cmd``, ``fins/stern_cmd``, from any node) is in.
Commands are written into the new bag at once, beside a copy of the source
(``/replay/fins/rudder_cmd``, ...). Commands stamped otherwise are dropped (counted).

Run states: ``discovering`` (until a publisher on every waited command topic and
``min_subscribers`` subscriptions on the odometry and the references) -> ``running`` ->
``finished`` (every tick answered; exit 0) or ``fault`` (a command missing ``command_timeout``
after its tick, or no controllers within ``discovery_timeout``; the bag is finished with the
ticks answered so far; exit 3). A tick unanswered for ``resend_after`` is published again (the
project's controllers answer a repeated stamp with the same command).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from auv_bag.errors import BagError
from auv_bag.reader import open_bag
from auv_bag.replay import ReplayConfig, ReplayTick, ReplayWriter, replay_ticks
from auv_contract.cdr import decode_time, time_bytes
from auv_contract.errors import ConfigError
from auv_contract.interface import CLOCK, ODOM_NED, REFERENCE, RUDDER_CMD, STERN_CMD, Topic
from auv_contract.nodecli import NodeUsage, param_group, render_usage
from auv_contract.ros.bus import Inlet, Outlet
from auv_contract.ros.declare import ConfigParameters, warn_undeclared_overrides
from auv_contract.ros.spin import run_command_line

__all__ = ["EXIT_FAULT", "ReplayNode", "main"]

EXIT_FAULT = 3
_COMMANDS = {"rudder": RUDDER_CMD, "stern": STERN_CMD}
_WATCHDOG = 0.02  # wall [s]


class ReplayNode(Node):
    """Replays one bag into the controllers (see the module docstring).

    Attributes:
        state: ``discovering``, ``running``, ``finished`` or ``fault``.
        done, exit_code: As the simulator's (the launcher ends the graph on them).
        dropped: Commands not stamped with the current tick (late answers, repeats) [1].
    """

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("replay", **node_kwargs)
        self._cfg = cfg = ConfigParameters(self, ReplayConfig).current
        warn_undeclared_overrides(self)
        try:
            self._reader = open_bag(cfg.bag)
            self._ticks = replay_ticks(
                self._reader, odom_topic=cfg.odom_topic,
                reference_topic=cfg.reference_topic or None, fins=cfg.fins,
            )  # fmt: skip
            self._out = ReplayWriter(self._reader, cfg.output, cfg.fins, overwrite=cfg.overwrite)
        except BagError as err:
            raise ConfigError(f"{self.get_name()}: {err}") from err
        types = {t.name: t.msg_type for t in self._reader.topics}
        self._outlets: dict[str, Outlet] = {}
        for name in dict.fromkeys(n for tick in self._ticks for n, _ in tick.odometry):
            self._outlets[name] = Outlet(self, Topic(name, types[name], ODOM_NED.qos, "", ""))
        self._odom = self._outlets[cfg.odom_topic]
        ref_name = cfg.reference_topic or REFERENCE.name
        self._ref = Outlet(self, Topic(ref_name, REFERENCE.msg_type, REFERENCE.qos, "", ""))
        self._clock = Outlet(self, CLOCK)
        self._inlets = {
            fin: Inlet(self, _COMMANDS[fin], lambda d, f=fin: self._on_command(f, d))
            for fin in cfg.fins
        }
        self.state, self.done, self.exit_code = "discovering", False, 0
        self.dropped, self.resent, self.message = 0, 0, ""
        self._k, self._closed = 0, False
        self._answers: dict[str, bytes] = {}
        self._started = self._sent_at = self._waiting_since = time.monotonic()
        self.create_timer(_WATCHDOG, self._watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))
        restamped = sum(t.restamped for t in self._ticks)
        self.get_logger().info(
            f"replaying {len(self._ticks)} ticks of {cfg.bag} into {', '.join(cfg.fins)} "
            f"command(s) -> {cfg.output}"
            + (f" ({restamped} references re-stamped onto odometry ticks)" if restamped else "")
        )

    # -- the lockstep ------------------------------------------------------------------------
    def _publish_tick(self) -> None:
        tick = self._ticks[self._k]
        for data in tick.references:
            self._ref.publish(data)
        self._clock.publish(time_bytes(tick.stamp_ns))
        for name, data in tick.odometry:
            self._outlets[name].publish(data)
        self._sent_at = self._waiting_since = time.monotonic()

    def _on_command(self, fin: str, data: bytes) -> None:
        if self.state != "running":
            return
        tick = self._ticks[self._k]
        if decode_time(data) != tick.stamp_ns or fin in self._answers:
            self.dropped += 1
            return
        self._answers[fin] = bytes(data)
        self._advance()

    def _advance(self) -> None:
        while self.state == "running":
            tick: ReplayTick = self._ticks[self._k]
            if not tick.required <= self._answers.keys():
                return
            self._out.tick(tick, self._answers)
            self._answers = {}
            self._k += 1
            if self._k == len(self._ticks):
                self._finish("finished", f"replayed {len(self._ticks)} ticks")
                return
            self._publish_tick()

    # -- discovery, re-sends, timeouts -----------------------------------------------------
    def _undiscovered(self) -> list[str]:
        cfg, missing = self._cfg, []
        for fin, inlet in self._inlets.items():
            if inlet.get_publisher_count() == 0 or not inlet.receiving():
                missing.append(f"a publisher on {inlet.topic_name} ({fin} command)")
        for outlet in (self._odom, self._ref):
            have = outlet.get_subscription_count()
            if have < cfg.min_subscribers:
                missing.append(f"{cfg.min_subscribers} subscriptions on {outlet.topic_name} "
                               f"(have {have})")  # fmt: skip
        return missing

    def _watchdog(self) -> None:
        if not self.context.ok() or self.state in ("finished", "fault"):
            return
        now, cfg = time.monotonic(), self._cfg
        if self.state == "discovering":
            missing = self._undiscovered()
            if not missing:
                self.state = "running"
                self._publish_tick()
                self._advance()  # a tick that requires nothing
            elif now - self._started > cfg.discovery_timeout:
                self._fault(f"discovery: still no {', '.join(missing)} after "
                            f"{cfg.discovery_timeout} s")  # fmt: skip
            return
        tick = self._ticks[self._k]
        if now - self._waiting_since > cfg.command_timeout:
            missing = sorted(tick.required - self._answers.keys())
            self._fault(
                f"timeout: no {' or '.join(missing)} command for tick {self._k} "
                f"(t = {tick.stamp_ns * 1e-9:.3f} s) within {cfg.command_timeout} s"
            )
        elif now - self._sent_at > cfg.resend_after:
            self.resent += 1
            for name, data in tick.odometry:
                self._outlets[name].publish(data)
            self._sent_at = now

    def _fault(self, reason: str) -> None:
        self.get_logger().error(reason + "; the bag holds the ticks answered so far")
        self._finish("fault", reason)
        self.exit_code = EXIT_FAULT

    def _finish(self, state: str, message: str) -> None:
        self.state, self.message, self.done = state, message, True
        self.close()

    def close(self) -> None:
        """Finish the new bag with what has been replayed (idempotent)."""
        if self._closed:
            return
        self._closed, cfg = True, self._cfg
        self._out.close(
            {
                "source": str(cfg.bag),
                "odom_topic": cfg.odom_topic,
                "reference_topic": cfg.reference_topic,
                "ticks": str(len(self._ticks)),
                "answered": str(self._k),
                "state": self.state,
                "dropped": str(self.dropped),
                "resent": str(self.resent),
                "message": self.message,
            }
        )
        if self.state == "finished":
            counts = ", ".join(f"{fin} {n}" for fin, n in self._out.counts.items())
            self.get_logger().info(f"{self.message}; wrote {cfg.output} (commands: {counts})")


def usage(_: str | None = None) -> str:
    """The replay node's ``--help`` text (parameters from :class:`ReplayConfig`)."""
    return render_usage(
        NodeUsage(
            prog="auv-replay",
            node_name="replay",
            summary="Open-loop replay: publishes a bag's references, /clock and odometry tick by "
            "tick, in lockstep with the controllers (the next tick once the required commands "
            "stamped with this one are in), and writes a new bag: the source's messages and, "
            "beside them, the replayed commands under /replay (e.g. /replay/fins/rudder_cmd). "
            "auv-tuner replay BAG --controller TYPE launches it with the project's controllers.",
            publishes=(REFERENCE, CLOCK, ODOM_NED),
            subscribes=(RUDDER_CMD, STERN_CMD),
            groups=(param_group("replay (ReplayConfig)", ReplayConfig),),
            notes=(
                f"Exit codes: 0 every tick answered, 2 invalid parameters or bag, {EXIT_FAULT} "
                "fault (a command timeout, no controllers).",
            ),
            examples=(
                "auv-replay --ros-args -p bag:=run.mcap -p output:=replay.mcap",
                "ros2 run auv_bag auv-replay --ros-args -p bag:=trial -p wait_stern:=false",
            ),
        )
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-replay`` (``python -m auv_bag.ros.replay_node``): ``--help``
    without ROS, else run the node."""
    return run_command_line(argv, usage, prog="auv-replay", factories=[ReplayNode])


if __name__ == "__main__":
    sys.exit(main())
