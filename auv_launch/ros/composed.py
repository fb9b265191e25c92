"""Composed mode: the whole graph in this process, one rclpy Context, one EventsExecutor.

The fast mode for the tuner's many short runs: no interpreter start per node, one DDS participant,
and (default) an in-process bus: the nodes' outlets and inlets (:mod:`auv_contract.ros.bus`) hand
raw CDR to each other without DDS and without an executor wake-up per message; DDS carries a topic
only to outside subscribers and from foreign publishers. ``bus=False`` runs every message through
DDS (the reference path the tests compare the bus with).
A private :class:`rclpy.context.Context` is initialised with the allocated domain id and without
signal handlers (the launcher handles signals; the caller's own rclpy use is untouched). Each node
class is imported from its ``"module:Class"`` string (from the node's ``script`` file if the
description gives one) and built with ``context=ctx, use_global_arguments=False,
cli_args=<the same --ros-args as process mode>``. The nodes and a hidden ``_graph_launcher`` guard
node are spun with :func:`auv_contract.ros.spin.spin_nodes` (a ``spin_once`` loop) until a node sets
``done``; the guard's wall timer (50 ms) sets it when the end node's ``state`` is finished/fault,
on the timeout and on a stop request. Then every node is ``close()``d and destroyed, and the
context is shut down.

Failures map onto process mode's: an import error is exit code 1, an error while building a node
(ConfigError, a malformed parameter file) exit code 2 (both in one line, as a node process prints
them; other exceptions get the tail of their traceback), an exception escaping a callback is exit
1 of the node whose method raised it, and a required node setting ``done`` on its own is a death
with its ``exit_code``. The DDS settings of :func:`auv_launch.processes.discovery_env` are set in
this process's environment (rcl reads them at context init, Fast DDS its profile file when the
process creates its first participant; there is no API for either).

Graphs may run in several threads at once (each has its own context and domain), but rcl's rosout
publishers are registered per node name process-wide, so same-named nodes in concurrent graphs
log a warning and share one; for parallel workers prefer one process per worker.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys
import threading
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from auv_contract.errors import ConfigError
from auv_contract.ros.bus import LocalBus, attach_bus, detach_bus
from auv_contract.ros.spin import spin_nodes
from auv_contract.stop import StopRequest
from auv_launch.description import GraphDescription, NodeSpec
from auv_launch.errors import LaunchError
from auv_launch.processes import discovery_env
from auv_launch.result import GraphResult, GraphStatus, NodeResult, interim_result

GUARD_PERIOD = 0.05  # wall [s]
END_STATES = ("finished", "fault")
DRAIN_WAIT = 5.0  # wall [s]: after the end node finishes, wait this long for ``drains`` nodes
_SCRIPT_LOCK = threading.Lock()


class _NodeFailedError(LaunchError):
    """A node of the composed graph could not be loaded or created (ends the graph)."""

    def __init__(self, name: str, code: int, message: str) -> None:
        super().__init__(message)
        self.name, self.code = name, code


def load_class(spec: NodeSpec) -> type[Node]:
    """The node class of ``spec``: its module imported, or loaded once from ``spec.script``."""
    name = spec.class_module
    if spec.script is None:
        module = importlib.import_module(name)  # thread-safe: waits for a concurrent import
    else:
        with _SCRIPT_LOCK:
            module = sys.modules.get(name) or _exec_script(name, spec.script)
    try:
        return getattr(module, spec.class_name)
    except AttributeError as err:
        raise ImportError(f"module '{name}' has no class '{spec.class_name}'") from err


def _exec_script(name: str, path: Path) -> ModuleType:
    loader_spec = importlib.util.spec_from_file_location(name, path)
    if loader_spec is None or loader_spec.loader is None:
        raise ImportError(f"cannot load {path}")
    module = importlib.util.module_from_spec(loader_spec)
    sys.modules[name] = module
    try:
        loader_spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


class _Guard(Node):
    """Hidden node whose wall timer decides when the graph ends (sets ``done``); it hosts the
    graph's bus (holds its DDS bridges, refreshes its view of the DDS graph every tick)."""

    def __init__(self, check: Callable[[], bool], bus: LocalBus | None, **node_kwargs: Any) -> None:
        super().__init__("_graph_launcher", **node_kwargs)
        self._check, self._bus, self.done = check, bus, False
        if bus is not None:
            bus.host(self)
        self.create_timer(GUARD_PERIOD, self._tick, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _tick(self) -> None:
        if self._bus is not None:
            self._bus.refresh()
        if self._check():
            self.done = True


class ComposedGraph:
    """The nodes of one graph in one context (see the module docstring)."""

    def __init__(
        self,
        desc: GraphDescription,
        *,
        domain_id: int,
        stop: StopRequest,
        timeout: float | None,
        log: Callable[[str], None],
        local_only: bool = True,
        bus: bool = True,
        members: tuple[str, ...] | None = None,
    ) -> None:
        self.desc, self.domain_id, self.stop, self._log = desc, domain_id, stop, log
        self.local_only = local_only
        self.bus = LocalBus() if bus else None
        # a process group builds only its members; the rest of the graph runs elsewhere
        self.members = members if members is not None else tuple(n.name for n in desc.nodes)
        self.has_end = desc.end_node.name in self.members
        self.deadline = None if timeout is None else time.monotonic() + timeout
        self._drain_deadline: float | None = None
        self._reported: set[str] = set()
        self.timeout = timeout
        self.nodes: dict[str, Node] = {}
        self._failure_codes: dict[str, int] = {}

    def _build(self, ctx: Context) -> None:
        for spec in (n for n in self.desc.nodes if n.name in self.members):
            try:
                cls = load_class(spec)
            except Exception as err:
                raise _NodeFailedError(spec.name, 1, f"cannot import {spec.cls}: {err}") from err
            try:
                node = cls(context=ctx, use_global_arguments=False, cli_args=spec.ros_args())
            except Exception as err:
                kind = "" if isinstance(err, ConfigError) else f"{type(err).__name__}: "
                raise _NodeFailedError(spec.name, 2, f"could not be created: {kind}{err}") from err
            self.nodes[spec.name] = node
            self._log(f"created {spec.name} ({spec.cls})")

    def _ended(self) -> bool:
        if not self.has_end:  # a group without the end node: until stopped or all stopped
            return self.stop.requested or all(
                getattr(n, "done", False) for n in self.nodes.values()
            )
        end = self.nodes.get(self.desc.end_node.name)
        if getattr(end, "state", None) in END_STATES or getattr(end, "done", False):
            if self._drain_deadline is None:
                self._drain_deadline = time.monotonic() + DRAIN_WAIT
            drains = [self.nodes.get(s.name) for s in self.desc.nodes if s.drains]
            drained = all(getattr(n, "done", True) for n in drains)
            return drained or time.monotonic() > self._drain_deadline
        timed_out = self.deadline is not None and time.monotonic() > self.deadline
        return self.stop.requested or timed_out

    def run(self) -> GraphResult:
        """Build, spin, close and destroy the graph; the result (wall_time left 0)."""
        os.environ.update(discovery_env(local_only=self.local_only))  # read at the first init
        ctx = Context()
        rclpy.init(
            context=ctx, domain_id=self.domain_id, signal_handler_options=SignalHandlerOptions.NO
        )
        guard: _Guard | None = None
        if self.bus is not None:
            attach_bus(ctx, self.bus)
        try:
            try:
                self._build(ctx)
                guard = _Guard(lambda: self._ended() or self._quit_early(), self.bus, context=ctx)
                self._spin(ctx, guard)
                result = self._outcome(ctx)
            except _NodeFailedError as fail:
                msg = f"node '{fail.name}' {fail} (exit {fail.code})"
                cause = fail.__cause__  # a configuration error says it all: no traceback
                expected = isinstance(cause, ConfigError | ImportError)
                result = self._failed(fail.name, fail.code, msg, None if expected else cause)
            except KeyboardInterrupt:
                result = self._result(GraphStatus.INTERRUPTED, "stopped: KeyboardInterrupt")
            except Exception as err:
                name = self._culprit(err)
                msg = f"node '{name}' raised {type(err).__name__}: {err} (exit 1)"
                result = self._failed(name, 1, msg, err)
        finally:
            self._teardown(ctx, guard)
        return GraphResult(
            status=result.status,
            message=result.message,
            wall_time=0.0,
            domain_id=self.domain_id,
            mode="composed",
            nodes=self._node_results(),
            failed_node=result.failed_node,
        )

    def _node_results(self) -> tuple[NodeResult, ...]:
        out = []
        for spec in (n for n in self.desc.nodes if n.name in self.members):
            node = self.nodes.get(spec.name)
            code = int(getattr(node, "exit_code", 0)) if node is not None else None
            code = self._failure_codes.get(spec.name, code)
            stopped = node is not None and not getattr(node, "done", False)
            out.append(NodeResult(name=spec.name, exit_code=code, stopped=stopped))
        return tuple(out)

    def _spin(self, ctx: Context, guard: _Guard) -> None:
        """Spin on one executor until the guard ends the graph (its 50 ms wall timer checks
        :meth:`_ended` and :meth:`_quit_early`, so the hot loop only reads one attribute)."""
        bus = self.bus
        if bus is not None:
            bus.resumed_by_loop()

        def between() -> bool:
            if bus is None or not bus.pending:
                return False
            bus.drain()
            return bus.pending > 0

        spin_nodes(
            [*self.nodes.values(), guard], context=ctx, until=lambda: guard.done,
            stop_on_done=False, between=between,
        )  # fmt: skip

    def _quit_early(self) -> bool:
        """A required node stopped itself before the end node finished.

        Optional nodes may stop themselves and the graph goes on; the end node stops at its
        finish while :meth:`_ended` waits for the ``drains`` nodes (a recorder catching the last
        tick).
        """
        end = self.nodes.get(self.desc.end_node.name)
        if getattr(end, "state", None) in END_STATES or getattr(end, "done", False):
            return False
        for name, node in self.nodes.items():
            if getattr(node, "done", False) and name not in self._reported:
                if self.desc.node(name).required:
                    return True
                self._reported.add(name)
                self._log(f"optional node {name} stopped itself; graph continues")
        return False

    def _outcome(self, ctx: Context) -> GraphResult:
        if not self.has_end:
            if self.stop.requested:
                return self._result(GraphStatus.INTERRUPTED, f"stopped: {self.stop.reason}")
            return self._result(GraphStatus.FINISHED, "every node of the group stopped itself")
        end = self.desc.end_node.name
        node = self.nodes[end]
        state = getattr(node, "state", None)
        code = int(getattr(node, "exit_code", 0))
        if state == "fault" or (state is None and getattr(node, "done", False) and code != 0):
            why = getattr(node, "end_message", "")  # the simulator's own words, as in its log
            return self._result(
                GraphStatus.FAULT,
                f"end node '{end}' reported a fault (exit {code})" + (f"\n{why}" if why else ""),
            )
        if state == "finished" or (state is None and getattr(node, "done", False)):
            return self._result(GraphStatus.FINISHED, f"end node '{end}' finished (exit {code})")
        for name, n in self.nodes.items():
            spec = self.desc.node(name)
            if getattr(n, "done", False) and spec.required:
                code = int(getattr(n, "exit_code", 0))
                msg = f"required node '{name}' stopped itself with exit code {code} before "
                return self._failed(name, code, f"{msg}'{end}' finished", None)
        if self.stop.requested:
            return self._result(GraphStatus.INTERRUPTED, f"stopped: {self.stop.reason}")
        if self.deadline is not None and time.monotonic() > self.deadline:
            return self._result(
                GraphStatus.TIMEOUT,
                f"timeout: '{end}' had not finished after {self.timeout} s (wall)",
            )
        reason = "context shut down" if not ctx.ok() else "spin ended"
        return self._result(GraphStatus.INTERRUPTED, f"stopped: {reason}")

    def _culprit(self, err: BaseException) -> str:
        """The node whose method raised ``err``: the innermost frame with ``self`` one of ours
        (on the bus one node's callback runs inside another's ``publish``)."""
        ours = {id(n): name for name, n in self.nodes.items()}
        tb, name = err.__traceback__, "<launcher>"
        while tb is not None:
            owner = tb.tb_frame.f_locals.get("self")
            if id(owner) in ours:
                name = ours[id(owner)]
            tb = tb.tb_next
        return name

    def _failed(self, name: str, code: int, msg: str, err: BaseException | None) -> GraphResult:
        """Status node_died for ``name`` with exit ``code``; ``err``'s traceback tail appended."""
        if err is not None:
            lines = traceback.format_exception(err)
            msg += "\ntraceback (last lines):\n" + "".join(lines[-6:]).rstrip()
        self._failure_codes[name] = code
        return self._result(GraphStatus.NODE_DIED, msg, failed=name)

    def _result(
        self, status: GraphStatus, message: str, *, failed: str | None = None
    ) -> GraphResult:
        return interim_result(
            status, message, domain_id=self.domain_id, mode="composed", failed=failed
        )

    def _teardown(self, ctx: Context, guard: _Guard | None) -> None:
        for name, node in reversed(list(self.nodes.items())):
            close = getattr(node, "close", None)
            try:
                if close is not None:
                    close()
            except Exception as err:
                self._log(f"close() of {name} raised {type(err).__name__}: {err}")
            node.destroy_node()
        if guard is not None:
            guard.destroy_node()
        detach_bus(ctx)
        rclpy.try_shutdown(context=ctx)


def run_composed(
    desc: GraphDescription,
    *,
    domain_id: int,
    stop: StopRequest,
    timeout: float | None,
    log: Callable[[str], None],
    local_only: bool = True,
    bus: bool = True,
) -> GraphResult:
    """Run ``desc`` in this process until it ends (see the module docstring); ``bus``: the
    nodes exchange messages on an in-process :class:`auv_contract.ros.bus.LocalBus` (DDS only
    for outside subscribers and foreign publishers), else all through DDS."""
    graph = ComposedGraph(
        desc, domain_id=domain_id, stop=stop, timeout=timeout, log=log, local_only=local_only,
        bus=bus,
    )  # fmt: skip
    result = graph.run()
    log(f"end: {result.status.value}: {result.message.splitlines()[0]}")
    return result
