"""Run nodes on one EventsExecutor with a clean exit on SIGINT/SIGTERM (rclpy 7.1).

``EventsExecutor.spin()`` in rclpy 7.1.6 busy-loops and ignores signals, so nodes are spun with a
``spin_once`` loop. rclpy's own C signal handler shuts the context down asynchronously, which races
with callbacks still running (``context is invalid`` errors, and an abort seen in the executor's
teardown). So :func:`run_nodes` installs plain Python handlers for SIGINT and SIGTERM instead: they
only ask the loop to stop. The loop ends within one ``spin_once`` timeout (0.1 s), every node's
``close()`` runs while the context is still valid (publish a final status, finish a bag), then the
nodes, the executor and the context are torn down in that order. The process exits with the largest
``exit_code`` the nodes report (default 0).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from auv_contract.errors import AuvError
from auv_contract.nodecli import check_param_files, command_line
from auv_contract.stop import StopRequest

SPIN_TIMEOUT = 0.1
"""Longest wait of one ``spin_once`` [s]: the reaction time to a stop request."""


def spin_nodes(
    nodes: Sequence[Node],
    *,
    context: Context | None = None,
    stop: StopRequest | None = None,
    until: Callable[[], bool] | None = None,
    stop_on_done: bool = True,
    between: Callable[[], bool] | None = None,
) -> None:
    """Spin until ``stop`` is requested, the context ends, ``until()``, or (with
    ``stop_on_done``) a node sets ``done``; without ``stop_on_done`` a node that sets ``done`` is
    taken off the executor (as if its process had ended) and the others go on. One executor for
    the whole call: messages in flight are never dropped by a change of executor. ``between``
    runs between executor turns (an in-process bus's drain) and says whether work is left; then
    the next turn only takes what is ready instead of waiting."""
    executor = EventsExecutor(context=context) if context is not None else EventsExecutor()
    attached = list(nodes)
    for node in attached:
        executor.add_node(node)
    ok = context.ok if context is not None else rclpy.ok
    try:
        while ok() and not (stop is not None and stop.requested):
            if any(getattr(n, "done", False) for n in attached):
                if stop_on_done:
                    break
                for node in [n for n in attached if getattr(n, "done", False)]:
                    executor.remove_node(node)
                    attached.remove(node)
            if until is not None and until():
                break
            busy = between is not None and between()
            executor.spin_once(timeout_sec=0.0 if busy else SPIN_TIMEOUT)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        if ok():
            raise
    finally:
        for node in attached:
            executor.remove_node(node)
        executor.shutdown(timeout_sec=SPIN_TIMEOUT)


def close_nodes(nodes: Sequence[Node]) -> None:
    """Call each node's ``close()`` (if any), newest first, then destroy it."""
    for node in reversed(nodes):
        close = getattr(node, "close", None)
        if close is not None:
            close()
        node.destroy_node()


def run_nodes(factories: Sequence[Callable[[], Node]], argv: Sequence[str] | None = None) -> int:
    """Init rclpy, build the nodes, spin them, close them, shut down; return the exit code.

    A :class:`ConfigError` (or a subclass: a vehicle or controller file error) raised while
    building a node, or a malformed ``--params-file`` (read with the strict YAML reader before
    rcl sees it: a repeated key, a binary file), is printed as ``error: ...`` (no traceback):
    exit code 2.
    """
    try:
        check_param_files(list(argv) if argv is not None else sys.argv[1:])
    except AuvError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    stop = StopRequest()
    with stop.handling_signals():
        try:
            rclpy.init(
                args=list(argv) if argv is not None else sys.argv,
                signal_handler_options=SignalHandlerOptions.NO,
            )
        except RCLError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        nodes: list[Node] = []
        try:
            try:
                nodes = [make() for make in factories]
            except AuvError as err:
                print(f"error: {err}", file=sys.stderr)
                return 2
            spin_nodes(nodes, stop=stop)
            return max((int(getattr(n, "exit_code", 0)) for n in nodes), default=0)
        finally:
            close_nodes(nodes)
            rclpy.try_shutdown()


def run_command_line(
    argv: Sequence[str] | None,
    usage: Callable[[str | None], str],
    *,
    prog: str,
    factories: Sequence[Callable[[], Node]],
) -> int:
    """A node executable's ``main``: ``--help`` and argument errors answered without ROS
    (:func:`auv_contract.nodecli.command_line`), else :func:`run_nodes`; the exit code."""
    cmd = command_line(list(sys.argv if argv is None else argv), usage, prog=prog)
    if isinstance(cmd, int):
        return cmd
    return run_nodes(factories, cmd.argv)
