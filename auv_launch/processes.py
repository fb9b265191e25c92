"""Process mode: every node is its own process, as in a real ROS 2 stack.

Each node is started as ``python -m <module> [args] --ros-args -r __node:=<name> --params-file f ...
-p k:=v ... -r from:=to`` with ``ROS_DOMAIN_ID=<allocated>`` and, for a ``local_only`` graph (the
default), the loopback-only DDS settings of :func:`discovery_env`, stdin from ``/dev/null`` and
stdout + stderr to ``<log_dir>/<name>.log``; the nodes of a group (:mod:`auv_launch.groups`)
share one process, ``<log_dir>/<group>.log``. The launcher polls them (every 20 ms): the graph ends
when the end node exits (0 = finished, 3 = fault, anything else = node_died), when a required node
exits first (node_died, with its exit code and the tail of its output), on the wall-clock timeout,
or on a stop request (SIGINT/SIGTERM to the launcher). A required node that exits with code 0 (say,
a recorder that stops when it sees the mission end) gets ``CLEAN_EXIT_GRACE`` for the end node to
exit too, so that a normal finish is not mistaken for a death; a non-zero exit is a death at once.

Ownership, no orphans:

* Each child leads its own process group (``process_group=0``): a terminal's Ctrl-C reaches only
  the launcher, which then stops the children in order, and signals go to the whole group
  (``killpg``), so anything a node spawned is stopped with it.
* Stopping is SIGINT, wait ``sigint_timeout`` [s]; SIGTERM, wait ``sigterm_timeout`` [s]; SIGKILL.
  rclpy nodes exit cleanly on the first (``close()`` runs: bags finished, fins centred); with the
  defaults (1 s + 1 s) everything is gone within ~2.1 s.
* ``prctl(PR_SET_PDEATHSIG, SIGTERM)`` in each child (Linux): if the launcher dies without
  stopping them (SIGKILL, crash), the kernel sends SIGTERM to its direct children. It fires when
  the *thread* that started the child exits, which is the thread running the graph loop, so it is
  safe to launch from worker threads as long as that thread waits for the graph (it does).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from auv_contract.stop import StopRequest
from auv_launch.description import GraphDescription, NodeSpec
from auv_launch.groups import group_argv, is_group, process_units, unit_spec
from auv_launch.result import GraphResult, GraphStatus, NodeResult, interim_result

POLL_PERIOD = 0.02  # wall [s]
EXIT_FAULT = 3  # the simulator's exit code for a fault
DRAIN_WAIT = 5.0  # wall [s]: after the end node exits, wait this long for ``drains`` nodes
CLEAN_EXIT_GRACE = 1.0  # wall [s]: after a required node exits 0, wait this long for the end node
_PR_SET_PDEATHSIG = 1
LOCAL_ONLY_PROFILE = Path(__file__).with_name("fastdds_local_only.xml")
"""Fast DDS profile of ``local_only`` graphs: shared memory + UDPv4 whitelisted to 127.0.0.1."""


@dataclass
class _Child:
    spec: NodeSpec
    proc: subprocess.Popen[bytes] | None
    log_path: Path
    log_file: IO[bytes]
    stopped: bool = False  # signalled by the launcher
    reported: bool = False  # an optional node's own exit was logged
    exited_at: float | None = None  # when a clean exit of a required node was first seen
    error: str = ""  # why it could not start


def discovery_env(*, local_only: bool) -> dict[str, str]:
    """The DDS settings of a graph's processes (see :data:`LOCAL_ONLY_PROFILE`).

    ``local_only`` with Fast DDS (the default RMW): the loopback profile, and discovery range
    ``SUBNET`` - the profile's interface whitelist confines it to the loopback interface (with
    ``LOCALHOST``, rmw_fastrtps adds output sockets on every interface). With another RMW:
    ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``. Not ``local_only``: the caller's settings.
    """
    if not local_only:
        return {}
    if os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") != "rmw_fastrtps_cpp":
        return {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    profile = str(LOCAL_ONLY_PROFILE)
    return {
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
        "FASTRTPS_DEFAULT_PROFILES_FILE": profile,  # Fast DDS 2.x (Jazzy)
        "FASTDDS_DEFAULT_PROFILES_FILE": profile,  # Fast DDS 3.x
    }


def child_env(domain_id: int, *, local_only: bool = True) -> dict[str, str]:
    """The environment of every node process: this one's plus domain and discovery settings."""
    env = dict(os.environ)
    env.update(
        ROS_DOMAIN_ID=str(domain_id),
        PYTHONUNBUFFERED="1",
        RCUTILS_COLORIZED_OUTPUT="0",
        **discovery_env(local_only=local_only),
    )
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; conflicts with the range
    return env


def _death_signal_setup() -> Callable[[], None] | None:
    """A ``preexec_fn`` setting PDEATHSIG = SIGTERM (``None`` where prctl is unavailable)."""
    if not sys.platform.startswith("linux"):
        return None
    prctl = ctypes.CDLL(None, use_errno=True).prctl  # looked up before fork, not in the child
    parent = os.getpid()

    def setup() -> None:
        prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
        if os.getppid() != parent:  # the launcher died between fork and prctl
            os._exit(1)

    return setup


def tail(path: Path, *, lines: int = 15, max_bytes: int = 4096) -> str:
    """The last ``lines`` lines of a log file (at most ``max_bytes`` read)."""
    try:
        with path.open("rb") as f:
            f.seek(max(0, f.seek(0, os.SEEK_END) - max_bytes))
            text = f.read().decode("utf-8", "replace")
    except OSError:
        return ""
    return "\n".join(text.rstrip().splitlines()[-lines:])


def describe_exit(code: int) -> str:
    """``'exited with code 2'`` or ``'was killed by SIGKILL'``."""
    if code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with code {code}"


class ProcessGraph:
    """The node processes of one graph run (see the module docstring).

    Args:
        desc: The graph.
        domain_id: ROS_DOMAIN_ID of every child.
        log_dir: Folder for ``<node>.log`` files (must exist).
        log: Sink for the launcher's own progress lines.
        python: Interpreter for the nodes [default: this one].
        local_only: DDS on loopback only (:func:`discovery_env`).
    """

    def __init__(
        self,
        desc: GraphDescription,
        *,
        domain_id: int,
        log_dir: Path,
        log: Callable[[str], None],
        python: str = sys.executable,
        local_only: bool = True,
    ) -> None:
        self.desc, self.domain_id, self.log_dir, self._log = desc, domain_id, log_dir, log
        self.python, self.local_only = python, local_only
        self.children: list[_Child] = []
        self._unit: dict[str, str] = {}  # node -> the group whose process runs it

    def start(self) -> None:
        """Start every node (or node group, :mod:`auv_launch.groups`) in description order."""
        env = child_env(self.domain_id, local_only=self.local_only)
        setup = _death_signal_setup()
        for name, members in process_units(self.desc):
            if is_group(members):
                spec = unit_spec(name, members)
                argv = group_argv(self.python, self.desc, members)
                self._unit.update({m.name: name for m in members})
            else:
                spec = members[0]
                argv = spec.command(self.python)
            path = self.log_dir / f"{spec.name}.log"
            out = path.open("wb")
            try:
                proc: subprocess.Popen[bytes] | None = subprocess.Popen(
                    argv,
                    stdin=subprocess.DEVNULL,
                    stdout=out,
                    stderr=subprocess.STDOUT,
                    env=env,
                    process_group=0,
                    preexec_fn=setup,
                    close_fds=True,
                )
            except OSError as err:
                proc, error = None, f"could not be started: {err}"
            else:
                error = ""
            self.children.append(_Child(spec, proc, path, out, error=error))
            shown = argv if not is_group(members) else [*argv[:3], f"<{len(members)} nodes>"]
            self._log(
                f"start {spec.name} pid {proc.pid if proc else '-'}: "
                f"{subprocess.list2cmdline(shown)}"
                + (f" ({', '.join(m.name for m in members)})" if is_group(members) else "")
            )
            if proc is None:
                return

    def check(self) -> GraphResult | None:
        """The outcome if the graph has ended by itself, else ``None`` (non-blocking)."""
        for child in sorted(self.children, key=lambda c: not c.spec.ends_graph):  # end node first
            if child.proc is None:
                return self._died(child, f"node '{child.spec.name}' {child.error}")
            code = child.proc.poll()
            if code is None:
                continue
            name = child.spec.name
            if child.spec.ends_graph:
                if code == 0:
                    return self._result(
                        GraphStatus.FINISHED, f"end node '{name}' finished (exit 0)"
                    )
                if code == EXIT_FAULT:
                    return self._result(
                        GraphStatus.FAULT,
                        f"end node '{name}' reported a fault (exit {code})\n"
                        f"last output of {name}:\n{tail(child.log_path)}",
                    )
                return self._died(
                    child, f"end node '{name}' {describe_exit(code)} before finishing"
                )
            if child.spec.required:
                if code == 0 and not self._grace_over(child):
                    continue  # it may have left because the mission ended: let the end node exit
                return self._died(
                    child,
                    f"required node '{name}' {describe_exit(code)} before "
                    f"'{self.desc.end_node.name}' finished",
                )
            if not child.reported:
                child.reported = True  # the graph goes on without it
                self._log(f"optional node {name} {describe_exit(code)}; graph continues")
        return None

    @staticmethod
    def _grace_over(child: _Child) -> bool:
        now = time.monotonic()
        if child.exited_at is None:
            child.exited_at = now
        return now - child.exited_at >= CLEAN_EXIT_GRACE

    def _died(self, child: _Child, message: str) -> GraphResult:
        output = tail(child.log_path)
        return self._result(
            GraphStatus.NODE_DIED,
            message + (f"\nlast output of {child.spec.name}:\n{output}" if output else ""),
            failed=child.spec.name,
        )

    def _result(
        self, status: GraphStatus, message: str, *, failed: str | None = None
    ) -> GraphResult:
        return interim_result(
            status, message, domain_id=self.domain_id, mode="process", failed=failed
        )

    def wait_for_drains(self, wait: float, stop: StopRequest) -> None:
        """Give the ``drains`` nodes up to ``wait`` [s] to stop by themselves (a recorder that
        catches the final tick's messages), unless a stop is requested."""
        deadline = time.monotonic() + wait
        pending = [c for c in self.children if c.spec.drains and c.proc is not None]
        while pending and time.monotonic() < deadline and not stop.requested:
            pending = [c for c in pending if c.proc.poll() is None]
            if pending:
                time.sleep(POLL_PERIOD)

    def stop(
        self,
        *,
        sigint_timeout: float = 1.0,
        sigterm_timeout: float = 1.0,
        urgent: Callable[[], bool] = lambda: False,
    ) -> None:
        """SIGINT, then SIGTERM, then SIGKILL to every child still running; reap them all."""
        steps = (
            (signal.SIGINT, sigint_timeout),
            (signal.SIGTERM, sigterm_timeout),
            (signal.SIGKILL, 5.0),
        )
        for sig, wait in steps:
            alive = self._alive()
            if not alive:
                break
            if sig != signal.SIGKILL and urgent():
                continue
            self._log(f"{sig.name} to {', '.join(c.spec.name for c in alive)}")
            for child in alive:
                child.stopped = True
                _signal_group(child, sig)
            deadline = time.monotonic() + wait
            try:
                while (
                    self._alive()
                    and time.monotonic() < deadline
                    and (sig == signal.SIGKILL or not urgent())
                ):
                    time.sleep(0.01)
            except KeyboardInterrupt:  # a second Ctrl-C without our handler: go on to SIGKILL
                continue
        for child in self.children:
            if child.proc is not None:
                child.proc.wait()
                _signal_group(child, signal.SIGKILL)  # anything the node left in its group
            child.log_file.close()

    def _alive(self) -> list[_Child]:
        return [c for c in self.children if c.proc is not None and c.proc.poll() is None]

    def node_results(self) -> tuple[NodeResult, ...]:
        """Exit code, pid and log of every node (after :meth:`stop`)."""
        started = {c.spec.name: c for c in self.children}
        out = []
        for spec in self.desc.nodes:
            child = started.get(self._unit.get(spec.name, spec.name))
            proc = child.proc if child else None
            out.append(
                NodeResult(
                    name=spec.name,
                    exit_code=proc.returncode if proc else None,
                    stopped=bool(child and child.stopped and proc),
                    pid=proc.pid if proc else None,
                    log=child.log_path if child else None,
                )
            )
        return tuple(out)


def _signal_group(child: _Child, sig: signal.Signals) -> None:
    if child.proc is None:
        return
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(child.proc.pid, sig)


def run_processes(
    desc: GraphDescription,
    *,
    domain_id: int,
    log_dir: Path,
    stop: StopRequest,
    timeout: float | None,
    log: Callable[[str], None],
    sigint_timeout: float = 1.0,
    sigterm_timeout: float = 1.0,
    local_only: bool = True,
) -> GraphResult:
    """Run ``desc`` as processes until it ends; always stop and reap every child.

    Args:
        desc: The graph.
        domain_id: ROS_DOMAIN_ID of every child.
        log_dir: Existing folder for the ``<node>.log`` files.
        stop: Stop request (signals or the caller).
        timeout: Wall-clock limit [s]; ``None`` = none.
        log: Sink for progress lines.
        sigint_timeout: Wait after SIGINT before SIGTERM [s].
        sigterm_timeout: Wait after SIGTERM before SIGKILL [s].
        local_only: DDS on loopback only (:func:`discovery_env`).

    Returns:
        The result; ``wall_time`` is left 0 for the caller to fill in.
    """
    graph = ProcessGraph(desc, domain_id=domain_id, log_dir=log_dir, log=log, local_only=local_only)
    deadline = None if timeout is None else time.monotonic() + timeout
    result: GraphResult | None = None
    try:
        graph.start()
        while result is None:
            result = graph.check()
            if result is None and stop.requested:
                result = graph._result(GraphStatus.INTERRUPTED, f"stopped: {stop.reason}")
            elif result is None and deadline is not None and time.monotonic() > deadline:
                result = graph._result(
                    GraphStatus.TIMEOUT,
                    f"timeout: '{desc.end_node.name}' had not finished after {timeout} s (wall)",
                )
            if result is None:
                time.sleep(POLL_PERIOD)
        if result.status in (GraphStatus.FINISHED, GraphStatus.FAULT):
            graph.wait_for_drains(DRAIN_WAIT, stop)
    except KeyboardInterrupt:
        stop.signals += 1
        result = graph._result(GraphStatus.INTERRUPTED, "stopped: KeyboardInterrupt")
    finally:
        graph.stop(
            sigint_timeout=sigint_timeout,
            sigterm_timeout=sigterm_timeout,
            urgent=lambda: stop.urgent,
        )
    log(f"end: {result.status.value}: {result.message.splitlines()[0]}")
    return GraphResult(
        status=result.status,
        message=result.message,
        wall_time=0.0,
        domain_id=domain_id,
        mode="process",
        nodes=graph.node_results(),
        failed_node=result.failed_node,
    )
