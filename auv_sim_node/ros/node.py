"""The REMUS-100 simulator node: odometry and /clock out, fin commands in; lockstep, paced or
real time.

Thin by design: the physics is :class:`auv_sim_node.simulator.VehicleSimulator`, the handshake is
:class:`auv_sim_node.lockstep.Lockstep`, messages are built in :mod:`auv_contract.convert`. This
module translates messages, parameters and time, and owns the run state
(``discovering`` -> [real time: ``starting``] -> ``running`` -> ``finished`` | ``fault``).

Run it with ``auv-sim --ros-args --params-file my_sim.yaml`` (or ``python -m auv_sim_node``).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from collections.abc import Sequence
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from auv_contract import convert
from auv_contract.cdr import decode_time
from auv_contract.interface import (
    CLOCK,
    DIAGNOSTICS,
    FIN_RUDDER,
    FIN_STATE,
    FIN_STERN,
    ODOM,
    ODOM_NED,
    ODOM_NED_TRUTH,
    ODOM_TRUTH,
    RECORDER_ACK,
    RUDDER_CMD,
    SIM_STATUS,
    STERN_CMD,
    TF,
    TF_STATIC,
)
from auv_contract.nodecli import NodeUsage, param_group, render_usage
from auv_contract.ros.bus import Inlet, Outlet, Source
from auv_contract.ros.declare import (
    ConfigParameters,
    declare_vehicles,
    warn_undeclared_overrides,
)
from auv_contract.ros.qos import qos_profile
from auv_contract.ros.spin import run_command_line
from auv_sim_node.fleet import (
    FINS,
    VEHICLES_DESCRIPTION,
    VEHICLES_PARAM,
    Fleet,
    HostedVehicle,
    VehicleConfig,
    check_world,
    hosted_vehicle,
    single_vehicle,
)
from auv_sim_node.lockstep import (
    UNKNOWN_NODE,
    Lockstep,
    realtime_verdict,
    source_matches,
    unanswered_hint,
)
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.ros.tf_node import DiagnosticsOutlet, TfBroadcaster
from auv_sim_node.run_config import SimRunConfig
from auv_sim_node.sensors import SENSOR_PREFIX, SensorConfig, SensorModel

EXIT_FAULT = 3


def _endpoint(info: Any) -> str:
    """``/namespace/node`` of a graph endpoint."""
    return f"{info.node_namespace.rstrip('/')}/{info.node_name}"


def _gid(info: Any) -> str:
    """A graph endpoint's gid in hex (rmw's identity of the publisher)."""
    return bytes(info.endpoint_gid).hex()


INTAKE_COUNTS = (
    "rejected_foreign",
    "stale",
    "future",
    *(f"malformed_{kind}" for kind in convert.FIN_COMMAND_FAULTS),
)
"""Command rejections counted by the node (``sim/status`` values; see SIM_STATUS)."""
_WATCHDOG_PERIOD = 0.02  # wall [s]
_Messages = list[tuple[Outlet, bytes]]  # a tick's messages and their outlets, in publish order


class SimNode(Node):
    """Publishes the vehicle state every tick and integrates it with the fin commands."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("auv_sim", **node_kwargs)
        self._run = ConfigParameters(self, SimRunConfig)
        self._phys = ConfigParameters(self, PhysicsConfig)
        self._sensors = SensorModel(
            ConfigParameters(self, SensorConfig, prefix=SENSOR_PREFIX).current
        )
        self._measured: tuple[int, Sequence[float]] = (-1, ())  # (tick, measured state) published
        run = self._run.current
        self._hosted = self._declare_vehicles(run)
        warn_undeclared_overrides(self)
        check_world(self._hosted, run, self._sensors.enabled)
        self._fleet = Fleet(self._hosted, self._phys.current)
        self._inputs = {v.key(fin): (v, fin) for v in self._hosted for fin in FINS}
        self._lock = Lockstep(run, [v.name for v in self._hosted])
        self._cmd = dict.fromkeys(self._fleet.keys, 0.0)
        self._latest = dict(self._cmd)  # paced mode: last command received per input
        self._seen: set[str] = set()  # realtime: inputs heard from (the start handshake)
        self._frames = [
            {"frame_prefix": v.frame_prefix, "variance": run.odom_variance} for v in self._hosted
        ]
        self.state, self.exit_code, self.done = "discovering", 0, False
        self.end_message = ""  # how the run ended, in words (the final status message)
        self.timeouts = 0
        self._fin_bytes: list[bytes | None] = [None] * len(self._hosted)  # latest fins/state
        # Per vehicle, under its namespace; the truth publishers always exist (a recorder waits
        # for every topic's publisher). The world's /clock and status are the node's own.
        self._vpub = [
            {
                t: Outlet(self, dataclasses.replace(t, name=v.topic(t.name)))
                for t in (ODOM, ODOM_NED, ODOM_TRUTH, ODOM_NED_TRUTH, FIN_STATE, SIM_STATUS)
                if v.name or t is not SIM_STATUS
            }
            for v in self._hosted
        ]
        self._pub = {
            **self._vpub[0],
            SIM_STATUS: Outlet(self, SIM_STATUS),
            CLOCK: Outlet(self, CLOCK),
        }
        self._status_outs = [
            self._pub[SIM_STATUS],
            *(p[SIM_STATUS] for p in self._vpub if SIM_STATUS in p),
        ]
        self._tf = TfBroadcaster(
            self, [v.frame_prefix for v in self._hosted], enabled=run.publish_tf
        )
        self._diagnostics = DiagnosticsOutlet(self)
        self._clock_out = self._pub[CLOCK]  # the per-tick outlets, looked up once
        self._fin_outs = [p[FIN_STATE] for p in self._vpub]
        self._odom_outs = [(p[ODOM_NED], p[ODOM]) for p in self._vpub]
        self._truth_out = (self._pub[ODOM_NED_TRUTH], self._pub[ODOM_TRUTH])
        # Raw CDR: a command is decoded from its bytes (cheap to refuse in a flood). On a composed
        # graph's bus each command names its publisher; DDS commands are then taken only while
        # the source node is not on the bus (else they are foreign: never subscribed, counted).
        self._subs = {
            key: Inlet(
                self,
                dataclasses.replace(topic, name=v.topic(topic.name)),
                lambda d, src, n=key, j=joint: self._on_cmd(n, j, d, src),
                sourced=True,
                qos=qos_profile(dataclasses.replace(topic.qos, depth=run.command_queue)),
                foreign=lambda n=key: not self._source_on_bus(n),
            )
            for v in self._hosted
            for key, joint, topic in (
                (v.key("rudder"), FIN_RUDDER, RUDDER_CMD),
                (v.key("stern"), FIN_STERN, STERN_CMD),
            )
        }
        self._on_bus: dict[str, tuple[Any, bool]] = {}  # name -> ((bus epoch, config), found)
        self._intake = dict.fromkeys(INTAKE_COUNTS, 0)  # rejections by kind (sim/status values)
        self._matched = dict.fromkeys(self._subs, -1)  # publishers matched at the last graph look
        self._verdict = dict.fromkeys(self._subs, "ok")  # ok | unknown | a fault's message
        self._foreign_seen: dict[str, set[str]] = {n: set() for n in self._subs}  # gids
        self._acked_ns = -1  # wait_recorder: latest tick stamp the recorder acknowledged [ns]
        if run.wait_recorder:
            self._ack = Inlet(self, RECORDER_ACK, self._on_ack)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._started = self._waiting_since = self._sent_at = self._status_at = time.monotonic()
        self.create_timer(_WATCHDOG_PERIOD, self._watchdog, clock=wall)
        if run.time_mode == "realtime":
            self.create_timer(
                run.tick_period / run.real_time_factor, self._realtime_tick, clock=wall
            )
        self._publish_status("ok", "waiting for discovery")
        self.get_logger().info(
            f"{run.time_mode}: tick {run.tick_period} s, waiting for "
            f"{', '.join(self._lock.every) or 'no'} command(s)"
        )

    def _declare_vehicles(self, run: SimRunConfig) -> tuple[HostedVehicle, ...]:
        """The hosted vehicles: the ``vehicles`` parameter and each one's ``<vehicle>.*``."""
        declared = declare_vehicles(self, VEHICLES_DESCRIPTION, VehicleConfig)
        hosted = [hosted_vehicle(name, cfg, run) for name, cfg in declared]
        return tuple(hosted) or (single_vehicle(run),)

    def _source(self, name: str) -> str:
        """The source node of input ``name`` (the single vehicle's follows the run settings)."""
        vehicle, fin = self._inputs[name]
        return vehicle.source(fin) if vehicle.name else getattr(self._run.current, f"{fin}_source")

    def _source_param(self, name: str) -> str:
        """The parameter naming input ``name``'s source (``rudder_source``,
        ``remus1.rudder_source``)."""
        vehicle, fin = self._inputs[name]
        return f"{vehicle.name}.{fin}_source" if vehicle.name else f"{fin}_source"

    # -- commands ------------------------------------------------------------------------------
    def _on_cmd(self, name: str, joint: str, data: bytes, source: Source | None) -> None:
        if self.state in ("finished", "fault") or not self._attributed(name, source):
            return
        parsed = convert.decode_fin_command(data, joint)
        if isinstance(parsed, str):
            self._intake[f"malformed_{parsed}"] += 1
            return
        stamp_ns, angle = parsed
        run = self._run.current
        if run.time_mode == "realtime":
            verdict = realtime_verdict(stamp_ns, self._lock.t_ns, run.tick_ns, run.command_max_age)
            if verdict != "accepted":
                self._intake[verdict] += 1
                return
            self._cmd[name] = angle
            self._last_cmd_wall = time.monotonic()
            self._seen.add(name)
            return
        if self.state != "running":
            return
        if run.time_mode == "paced":
            if math.isfinite(angle):  # a NaN still answers the tick; the core rejects and holds
                self._latest[name] = angle
            offered = self._lock.offer_any(name, angle)
        else:
            offered = self._lock.offer(name, stamp_ns, angle)
        if offered == "accepted" and self._lock.ready():
            self._step_lockstep()

    def _on_ack(self, data: bytes) -> None:
        stamp = decode_time(data)
        if stamp is None:
            return
        self._acked_ns = max(self._acked_ns, stamp)
        if self.state == "running" and self._lock.ready():
            self._step_lockstep()

    def _recorded(self) -> bool:
        """The recorder has acknowledged the current tick (always true without wait_recorder)."""
        run = self._run.current
        return (
            not run.wait_recorder
            or run.time_mode == "realtime"
            or (self._acked_ns >= self._lock.t_ns)
        )

    def _source_on_bus(self, name: str) -> bool:
        """Whether ``name``'s source node publishes its command on this process's bus (looked
        up again at each refresh of the bus and after a parameter change)."""
        inlet = self._subs[name]
        if inlet.bus is None:
            return False
        key = (inlet.bus.epoch, self._run.current)
        cached = self._on_bus.get(name)
        if cached is not None and cached[0] == key:
            return cached[1]
        source = self._source(name)
        found = bool(source) and any(
            source_matches(source, node, ns) for node, ns in inlet.bus_sources()
        )
        self._on_bus[name] = (key, found)
        return found

    def _attributed(self, name: str, origin: Source | None) -> bool:
        """Whether a command on ``name``'s topic comes from its source node.

        From the bus (``origin`` given) the publisher is known per message: another node's
        command is counted (``rejected_foreign``) and ignored. From DDS while the source is on
        the bus, the command is foreign too. Otherwise rclpy 7.1 hands a callback no publisher
        identity (no publisher_gid in the message info, and EventsExecutor fails on (msg, info)
        callbacks), so attribution is per topic: every publisher matched on it must be the
        source. A publisher whose node is not discovered yet is refused (counted, the tick is
        re-sent); a known other node is a fault.
        """
        source = self._source(name)
        if not source:
            return True
        if origin is not None or self._source_on_bus(name):
            if origin is not None and source_matches(source, *origin):
                bus = self._subs[name].bus
                if bus is None or len(bus.outlets(self._subs[name].topic_name)) < 2:
                    return True  # the per-command path: one outlet on the topic, the source's
                twins = self._bus_twins(name, source)
                if not twins:
                    return True
                self._fault(twins)
            self._intake["rejected_foreign"] += 1
            return False
        matched = self._subs[name].matched_publishers()
        if matched != self._matched[name] or self._verdict[name] == "unknown":
            self._matched[name] = matched
            self._verdict[name] = self._publisher_verdict(name, source, matched)
        verdict = self._verdict[name]
        if verdict == "ok":
            return True
        self._intake["rejected_foreign"] += 1
        if verdict != "unknown":
            self._fault(verdict)
        return False

    def _publisher_verdict(self, name: str, source: str, matched: int) -> str:
        """``ok``, ``unknown`` (a publisher not discovered yet) or the fault's message: another
        node publishes on the topic, or two publishers carry the source's name."""
        topic = self._subs[name].topic_name
        infos = self.get_publishers_info_by_topic(topic)
        twins = self._twins(name, source, infos)
        if twins:
            return twins
        foreign = sorted(
            _endpoint(i)
            for i in infos
            if i.node_name != UNKNOWN_NODE
            and not source_matches(source, i.node_name, i.node_namespace)
        )
        if foreign:
            return (
                f"{topic} has publisher(s) {', '.join(foreign)} besides "
                f"{self._source_param(name)} = {source!r}: its commands cannot be attributed"
            )
        known = sum(1 for i in infos if i.node_name != UNKNOWN_NODE)
        return "ok" if known >= matched else "unknown"

    def _twins(self, name: str, source: str, infos: Sequence[Any]) -> str:
        """The fault's message if more than one publisher of ``name``'s topic carries the
        source's name (a node that took the controller's name beside the real one), else ``""``.
        Names are not credentials: a rogue that *replaced* the source is one publisher and
        passes; two where one is expected can be seen."""
        named = [
            i
            for i in infos
            if i.node_name != UNKNOWN_NODE and source_matches(source, i.node_name, i.node_namespace)
        ]
        if len(named) < 2:
            return ""
        listed = ", ".join(f"{_endpoint(i)} (gid {_gid(i)})" for i in named)
        return (
            f"{self._subs[name].topic_name} has {len(named)} publishers named {source!r} where "
            f"{self._source_param(name)} expects one: {listed}; a second node uses the source's "
            "name, so no command on it can be trusted"
        )

    def _bus_twins(self, name: str, source: str) -> str:
        """The fault's message if two outlets of this process's bus publish ``name``'s command
        under the source's name (a second node took it inside a composed graph), else ``""``:
        the bus names each message's node, not which of two such nodes sent it."""
        inlet = self._subs[name]
        named = [s for s in inlet.bus_sources() if source_matches(source, *s)]
        if len(named) < 2:
            return ""
        infos = self.get_publishers_info_by_topic(inlet.topic_name)
        listed = ", ".join(f"{ns.rstrip('/')}/{node}" for node, ns in named)
        return self._twins(name, source, infos) or (
            f"{inlet.topic_name} has {len(named)} publishers named {source!r} on this graph's "
            f"bus where {self._source_param(name)} expects one: {listed}; a second node uses the "
            "source's name, so no command on it can be trusted"
        )

    def _check_publishers(self) -> None:
        """Every mode, every watchdog period: the publishers of each command topic whose source
        is set, as far as rclpy shows them (node name, namespace, endpoint gid). Two under the
        source's name end the run (a fault listing both); the others are remembered by gid
        (``foreign_publishers_seen``: a count that survives their leaving)."""
        for name, inlet in self._subs.items():
            source = self._source(name)
            if not source:
                continue
            infos = self.get_publishers_info_by_topic(inlet.topic_name)
            self._foreign_seen[name].update(
                _gid(i)
                for i in infos
                if i.node_name != UNKNOWN_NODE
                and not source_matches(source, i.node_name, i.node_namespace)
            )
            twins = self._twins(name, source, infos)
            if twins:
                self._fault(twins)
                return

    def _step_lockstep(self) -> None:
        while self.state == "running" and self._lock.ready() and self._recorded():
            self._cmd.update(self._lock.take())
            sent = self._integrate()
            if self.state == "running":
                self._publish_tick(sent)

    def _integrate(self) -> _Messages | None:
        """Advance one tick; the new tick's ``/clock`` and odometry, already sent on DDS to other
        processes (``None`` after a fault)."""
        run = self._run.current
        t_ns = self._lock.t_ns - run.tick_ns
        applied = self._fleet.advance(run.tick_period, self._cmd)
        bad = self._fleet.nonfinite()
        if bad:
            self._fault(
                f"non-finite state at tick {self._lock.tick} (t = {self._lock.t_ns * 1e-9:.3f} s): "
                f"{bad} (check the vehicle file and the physics parameters)"
            )
            return None
        self._held_from_core()
        tick = self._tick_messages()
        for outlet, data in tick:  # a controllers process starts on it while this one works
            outlet.send_ahead(data)
        for i, fins in enumerate(applied):
            self._fin_bytes[i] = convert.fin_state_bytes(fins.rudder, fins.stern, t_ns)
            self._fin_outs[i].publish(self._fin_bytes[i])
        self._apply_pending()
        if run.end_time > 0.0 and self._lock.t_ns >= round(run.end_time * 1e9):
            self._publish_tick(tick)
            self._finish("finished", "ok", f"finished at t = {self._lock.t_ns * 1e-9:.3f} s")
        return tick

    def _held_from_core(self) -> None:
        # A rejected (non-finite) command is held at the previous one by the core; keep that value.
        for name, value in self._cmd.items():
            if not math.isfinite(value):
                self._cmd[name] = self._fleet.last_command(name)

    def _publish_tick(self, sent: _Messages | None = None) -> None:
        """``/clock`` and the odometry of the current tick (``sent``: those messages, already
        computed and sent on DDS by :meth:`_integrate`; the bus gets them here, after the fin
        state of the interval)."""
        if sent is None:
            for outlet, data in self._tick_messages():
                outlet.publish(data)
        else:
            for outlet, data in sent:
                outlet.publish(data, sent_ahead=True)
        self._waiting_since = self._sent_at = time.monotonic()

    def _tick_messages(self) -> _Messages:
        """``/clock`` (with ``publish_clock``), ``/tf`` and the odometry of the current tick."""
        odometry = self._odometry()
        tf = self._tf.tick(self._published_states(), self._lock.t_ns)
        if not self._run.current.publish_clock:
            return [*tf, *odometry]
        return [(self._clock_out, convert.clock_bytes(self._lock.t_ns)), *tf, *odometry]

    def _published_states(self) -> Sequence[Sequence[float]]:
        """The states the current tick's odometry carries, per vehicle (measured, with the
        sensor model on: a single vehicle then)."""
        return (self._measured[1],) if self._sensors.enabled else self._fleet.states

    def _odometry(self) -> _Messages:
        """The current tick's odometry messages in publish order: with the sensor options the
        truth, then what the sensors say (measured once per tick: a re-sent tick repeats it)."""
        t_ns = self._lock.t_ns
        messages: _Messages = []
        for state, frames, (ned_out, enu_out) in zip(
            self._fleet.states, self._frames, self._odom_outs, strict=True
        ):
            if self._sensors.enabled:  # a single vehicle (check_world)
                ned, enu = convert.odometry_pair_bytes(state, t_ns, **frames)
                messages += [(self._truth_out[0], ned), (self._truth_out[1], enu)]
                if self._measured[0] != self._lock.tick:
                    self._measured = (self._lock.tick, self._sensors.measure(state))
                state = self._measured[1]
            ned, enu = convert.odometry_pair_bytes(state, t_ns, **frames)
            messages += [(ned_out, ned), (enu_out, enu)]
        return messages

    def _publish_odometry(self) -> None:
        for outlet, data in self._odometry():
            outlet.publish(data)

    def _apply_pending(self) -> None:
        phys = self._phys.take_pending()
        if phys is not None:
            self._fleet.reconfigure(phys)
        self._run.take_pending()

    def _undiscovered(self) -> list[str]:
        """What the first tick still waits for (empty: start): each waited input's source
        publishing its command, the recorder's ack publisher, odometry readers (matched readers of
        our own publishers, not the graph cache: tick 0 reaches them)."""
        run = self._run.current
        missing = [
            f"{self._source(n) or 'any node'} publishing {self._subs[n].topic_name}"
            for n in self._lock.every
            if not self._source_present(n)
        ]
        missing += [  # a process group: the DDS subscription opens at the bus's next refresh
            f"our subscription to {self._subs[n].topic_name} from another process"
            for n in self._lock.every
            if not self._subs[n].receiving()
        ]
        if run.wait_recorder and (
            self.count_publishers(RECORDER_ACK.name) == 0 or not self._ack.receiving()
        ):
            missing.append(f"a {RECORDER_ACK.name} publisher (wait_recorder: true)")
        subs = sum(o.get_subscription_count() for outs in self._odom_outs for o in outs)
        if subs < run.min_subscribers:
            missing.append(f"{run.min_subscribers} odometry subscriptions (have {subs})")
        return missing

    def _discovered(self) -> bool:
        return not self._undiscovered()

    def _refuse_second_clock(self) -> bool:
        """Before the first tick: fault if another node already publishes ``/clock`` (a second
        simulator, a bag player) in this domain, so that a domain never has two clocks."""
        if not self._run.current.publish_clock:
            return False
        me = (self.get_name(), self.get_namespace())
        infos = self.get_publishers_info_by_topic(CLOCK.name)
        others = sorted(
            f"{i.node_namespace.rstrip('/')}/{i.node_name}"
            for i in infos
            if (i.node_name, i.node_namespace) != me and i.node_name != UNKNOWN_NODE
        )
        if not others and sum((i.node_name, i.node_namespace) == me for i in infos) <= 1:
            return False
        who = ", ".join(others) or "a node with this name"
        self._fault(
            f"another node publishes {CLOCK.name} in this domain ({who}): one domain has one "
            "clock. Give this run its own ROS_DOMAIN_ID, or set publish_clock:=false"
        )
        return True

    def _source_present(self, name: str) -> bool:
        """A publisher of ``name``'s command from its source node (any node if no source)."""
        source = self._source(name)
        if self._source_on_bus(name):
            return True
        infos = self.get_publishers_info_by_topic(self._subs[name].topic_name)
        return any(source_matches(source, i.node_name, i.node_namespace) for i in infos)

    def _watchdog(self) -> None:
        if not self.context.ok():
            return
        now, run = time.monotonic(), self._run.current
        self._matched = dict.fromkeys(self._subs, -1)  # look at the graph again (a swap)
        if self.state in ("discovering", "starting", "running"):
            self._check_publishers()
        if now - self._status_at > 1.0:
            self._publish_status("ok" if self.state != "fault" else "error", self.state)
        if run.time_mode == "realtime":
            return
        if self.state == "discovering":
            if self._refuse_second_clock():
                return
            if self._discovered():
                self.state = "running"
                self._publish_status("ok", "running")
                self._publish_tick()
                if self._lock.ready():  # nothing required at tick 0 (no waited inputs)
                    self._step_lockstep()
            elif now - self._started > run.discovery_timeout:
                self._fault(
                    f"discovery: still no {', '.join(self._undiscovered())} after "
                    f"{run.discovery_timeout} s"
                )
        elif self.state == "running":
            if (
                self._lock.ready()  # a missing command is named below, before the recorder
                and not self._recorded()
                and now - self._waiting_since > run.command_timeout
            ):
                self.timeouts += 1
                self._fault(
                    f"timeout: no recorder/ack for tick {self._lock.tick} (t = "
                    f"{self._lock.t_ns * 1e-9:.3f} s) within {run.command_timeout} s"
                )
            elif run.time_mode == "paced" and now - self._waiting_since > run.pace_timeout:
                self._lock.hold_missing(self._latest)  # never deadlock on a foreign controller
                self._step_lockstep()
            elif now - self._waiting_since > run.command_timeout:
                self.timeouts += 1
                missing = ", ".join(
                    f"{n} command from {self._source(n) or 'any node'}"
                    for n in self._lock.missing()
                )
                self._fault(
                    f"timeout: no {missing} for tick {self._lock.tick} "
                    f"(t = {self._lock.t_ns * 1e-9:.3f} s) within {run.command_timeout} s"
                    + unanswered_hint(run.time_mode, self._lock.tick, self._lock.protocol_errors)
                )
            elif now - self._sent_at > run.resend_after:
                self._resend_tick()
                self._sent_at = now

    def _resend_tick(self) -> None:
        # Waiting for the recorder: the whole tick again (the recorder acknowledges a tick only
        # when its /clock and the fin state of the interval before it are in too); else only the
        # odometry, which every waited input answers.
        if not self._recorded():
            if self._run.current.publish_clock:
                self._pub[CLOCK].publish(convert.clock_bytes(self._lock.t_ns))
            for outlet, data in zip(self._fin_outs, self._fin_bytes, strict=True):
                if data is not None:
                    outlet.publish(data)
        self._publish_odometry()

    # -- real time -----------------------------------------------------------------------------
    def _realtime_tick(self) -> None:
        run = self._run.current
        if self.state == "discovering":
            if self._refuse_second_clock():
                return
            if not self._discovered():  # as in lockstep: every reader sees the first tick
                if time.monotonic() - self._started > run.discovery_timeout:
                    self._fault(
                        f"discovery: still no {', '.join(self._undiscovered())} after "
                        f"{run.discovery_timeout} s"
                    )
                return
            # Tick 0 is a handshake, as in lockstep: re-sent until every waited input has
            # answered (so each reader has matched), then the clock runs free.
            self.state, self._last_cmd_wall = "starting", time.monotonic()
            self._publish_tick()
            return
        if self.state == "starting":
            now = time.monotonic()
            if (
                set(self._lock.every) <= self._seen
                or now - self._waiting_since > run.command_timeout
            ):
                self.state = "running"
                self._publish_status("ok", "running (real time)")
            elif now - self._sent_at > run.resend_after:
                self._publish_odometry()
                self._sent_at = now
            return
        if self.state != "running":
            return
        if time.monotonic() - self._last_cmd_wall > run.command_timeout:
            if any(self._cmd.values()):
                self.get_logger().warning("no fin command within command_timeout: fins centred")
                self.timeouts += 1
            self._cmd = dict.fromkeys(self._cmd, 0.0)
        self._lock.tick += 1
        sent = self._integrate()
        if self.state == "running":
            self._publish_tick(sent)

    # -- status --------------------------------------------------------------------------------
    def _fault(self, reason: str) -> None:
        self.get_logger().error(reason + "; fins centred, run ended")
        self._cmd = dict.fromkeys(self._cmd, 0.0)
        if self.state in ("running", "starting") and self.context.ok():
            # fins/state says so too: centred from the faulted tick on (nothing integrates after)
            for i, outlet in enumerate(self._fin_outs):
                self._fin_bytes[i] = convert.fin_state_bytes(0.0, 0.0, self._lock.t_ns)
                outlet.publish(self._fin_bytes[i])
        self._finish("fault", "error", reason)
        self.exit_code = EXIT_FAULT

    def _finish(self, state: str, level: str, message: str) -> None:
        self.state, self.end_message = state, message
        self._publish_status(level, message)
        if self._run.current.exit_on_finish:
            self.done = True

    def _publish_status(self, level: str, message: str) -> None:
        self._status_at = time.monotonic()
        run = self._run.current
        values = {
            "state": self.state,
            "tick": self._lock.tick,
            "t": self._lock.t_ns * 1e-9,
            "tick_period": run.tick_period,  # the recorder's clock follows these ticks
            "end_time": run.end_time,  # and ends the bag's expected span there (0: none)
            "rejected": self._fleet.rejected,
            "saturated": self._fleet.saturated,
            "timeouts": self.timeouts,
            "protocol_errors": self._lock.protocol_errors,
            "paced_holds": self._lock.holds,
            **self._intake,
            "foreign_publishers": sum(
                self._subs[n].foreign_publishers() for n in self._subs if self._source_on_bus(n)
            ),
            "foreign_publishers_seen": sum(len(g) for g in self._foreign_seen.values()),
        }
        values["stale"] += self._lock.stale
        values["future"] += self._lock.protocol_errors
        status = convert.status(level, message, values, name=self.get_name())
        for outlet in self._status_outs:
            outlet.publish(status)
        self._diagnostics.publish(status, self._lock.t_ns)

    def close(self) -> None:
        """Report the final status (if the context is still up)."""
        if self.context.ok():
            self._publish_status(
                "error" if self.state == "fault" else "ok", f"stopped ({self.state})"
            )


def usage(_: str | None = None) -> str:
    """The ``auv-sim --help`` text (parameters rendered from the config dataclasses)."""
    return render_usage(
        NodeUsage(
            prog="auv-sim",
            node_name="auv_sim",
            summary="The REMUS-100 simulator (Prestero 2001, 6 DOF): publishes odometry (ENU and "
            "NED), the applied fin angles, /clock and its run status every tick, and integrates "
            "the vehicle with the rudder and stern-plane commands it receives. Lockstep (default): "
            "tick k+1 is computed once every required command stamped t_k is in; paced: any "
            "command received after tick k answers it (stacks that do not echo stamps), held "
            "after pace_timeout; realtime: free-running, last command held.",
            publishes=(
                *(ODOM, ODOM_NED, ODOM_TRUTH, ODOM_NED_TRUTH, FIN_STATE, SIM_STATUS, CLOCK),
                *(TF, TF_STATIC, DIAGNOSTICS),
            ),
            subscribes=(RUDDER_CMD, STERN_CMD),
            groups=(
                param_group("run settings (SimRunConfig)", SimRunConfig),
                param_group("physics (PhysicsConfig)", PhysicsConfig),
                param_group("sensors (SensorConfig)", SensorConfig, prefix=SENSOR_PREFIX),
                param_group(
                    f"each hosted vehicle (VehicleConfig; {VEHICLES_PARAM}: "
                    f"{VEHICLES_DESCRIPTION})",
                    VehicleConfig,
                    prefix="<vehicle>.",
                ),
            ),
            notes=(
                "Exit codes: 0 finished or stopped (SIGINT/SIGTERM), 2 invalid parameters or "
                f"vehicle file, {EXIT_FAULT} fault (command timeout, another node on a command "
                "topic, non-finite state) with exit_on_finish.",
            ),
            examples=(
                "auv-sim --ros-args --params-file my_sim.yaml -p end_time:=60.0",
                "ros2 run auv_sim_node auv-sim --ros-args -r __ns:=/remus",
            ),
        )
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-sim``: ``--help`` without ROS, else run the node."""
    return run_command_line(argv, usage, prog="auv-sim", factories=[SimNode])


if __name__ == "__main__":
    sys.exit(main())
