"""``launch()``: run a graph description once, as processes or composed, and say how it ended.

Library use (the tuner calls it many times)::

    from auv_launch import launch
    result = launch("auv_launch/graphs/spiral_dive.yaml", mode="composed",
                    overrides={"auv_sim.end_time": 60.0}, timeout=120.0)
    if not result.ok:
        print(result.message)

Command line::

    python -m auv_launch auv_launch/graphs/spiral_dive.yaml --mode composed \
        -p auv_sim.end_time:=60.0

prints one line (``finished: end node 'auv_sim' finished (exit 0) (exit 0, composed mode, domain 17,
3.12 s wall)``; the tail of a dead node's output follows on stderr) and exits with the result's
exit code (0 finished, 3 fault, 4 node_died, 5 timeout, 130 interrupted; 2 for a bad description).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import math
import sys
import tempfile
import threading
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, TextIO

from auv_contract.errors import AuvError
from auv_contract.nodecli import ArgumentParser
from auv_contract.stop import StopRequest
from auv_contract.verdict import Verdict, write_sidecar
from auv_launch.description import GraphDescription, load_description
from auv_launch.domains import allocate_domain
from auv_launch.errors import GraphError
from auv_launch.groups import parse_group_option, with_groups
from auv_launch.live import DEFAULT_PORT, with_live_view
from auv_launch.params import parse_override
from auv_launch.result import GraphResult, GraphStatus

MODES = ("process", "composed")
LAYOUT_FILE = "foxglove_layout.json"
"""The live view's Foxglove layout in the run folder (``--live --run-dir DIR``)."""
RECORDER_CLASS = "auv_bag.ros.recorder_node:RecorderNode"
"""The recorder's class in a description: the launcher writes the run's verdict next to its
``output`` bag (:func:`write_verdicts`)."""
_logger = logging.getLogger("auv_launch")


class _RunLog:
    """The launcher's progress lines: ``<run_dir>/launcher.log`` (if any) and ``logging``."""

    def __init__(self, path: Path | None) -> None:
        self._t0 = time.monotonic()
        self._file: TextIO | None = path.open("a", encoding="utf-8") if path else None

    def __call__(self, line: str) -> None:
        _logger.debug(line)
        if self._file is not None:
            self._file.write(f"[{time.monotonic() - self._t0:8.3f}] {line}\n")
            self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()


def _overrides(overrides: Mapping[str, Any] | Sequence[str] | None) -> dict[str, Any]:
    if overrides is None:
        return {}
    if isinstance(overrides, Mapping):
        return dict(overrides)
    return dict(parse_override(item) for item in overrides)


def launch(
    description: GraphDescription | str | Path,
    *,
    mode: str = "process",
    overrides: Mapping[str, Any] | Sequence[str] | None = None,
    without: Iterable[str] = (),
    run_dir: str | Path | None = None,
    timeout: float | None = None,
    domain_id: int | None = None,
    stop: threading.Event | None = None,
    sigint_timeout: float = 1.0,
    sigterm_timeout: float = 1.0,
    local_only: bool | None = None,
    bus: bool = True,
    groups: Mapping[str, str] | None = None,
) -> GraphResult:
    """Run a graph until its end node finishes, a required node dies, or it is stopped.

    Args:
        description: A :class:`GraphDescription` or the path of its YAML file.
        mode: ``"process"`` (one process per node, the default) or ``"composed"`` (all nodes in
            this process on one executor).
        overrides: Parameter overrides, ``{"node.param": value}`` / ``{"node": {"param": value}}``
            or CLI-style ``["node.param:=value", ...]``.
        without: Names of nodes to leave out (not the end node).
        run_dir: Folder for ``launcher.log`` and (process mode) ``<node>.log``; created if needed.
            ``None``: process-mode logs go to a temporary folder, deleted afterwards.
        timeout: Wall-clock limit [s]; ``None`` = none.
        domain_id: Use this ROS domain id instead of allocating a free one.
        stop: An event the caller may set (from another thread) to stop the graph.
        sigint_timeout: Process mode: wait after SIGINT before SIGTERM [s].
        sigterm_timeout: Process mode: wait after SIGTERM before SIGKILL [s].
        local_only: Bind DDS to the loopback interface only (Fast DDS: shared memory and UDPv4
            on 127.0.0.1, :data:`auv_launch.processes.LOCAL_ONLY_PROFILE`); ``None``: the
            description's ``local_only`` (default true). Composed mode sets it in this process's
            environment, which Fast DDS reads when the process creates its first participant.
        bus: Composed mode: the nodes exchange messages on an in-process bus (DDS only for
            outside subscribers and foreign publishers, :mod:`auv_contract.ros.bus`); ``False``:
            every message through DDS.
        groups: Process mode: node -> group name; the nodes of a group share one process
            (:mod:`auv_launch.groups`; e.g. :data:`auv_launch.groups.TUNER_GROUPING`), the others
            keep the description's ``group`` (default: a process each).

    Returns:
        The :class:`GraphResult`. SIGINT/SIGTERM during the call (main thread) stop the graph
        and give status ``interrupted`` instead of raising.

    Raises:
        GraphError: invalid description, overrides or node names.
        NoFreeDomainError: no free ROS domain id.
        ValueError: unknown ``mode``.
    """
    if mode not in MODES:
        raise ValueError(f"mode = {mode!r}, expected one of {', '.join(MODES)}")
    if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
        raise GraphError(f"timeout = {timeout!r} s: expected a finite number > 0 (or None)")
    t0 = time.monotonic()
    desc = (
        description if isinstance(description, GraphDescription) else load_description(description)
    )
    desc = desc.with_overrides(_overrides(overrides)).without(without)
    if groups:
        desc = with_groups(desc, {n: g for n, g in groups.items() if n not in set(without)})
    if mode == "composed" and (foreign := [n.name for n in desc.nodes if n.cmd]):
        raise GraphError(
            f"{desc.source or desc.name}: node(s) {', '.join(foreign)} run an external 'cmd': "
            "process mode only (--mode process)"
        )
    local = desc.local_only if local_only is None else local_only
    folder = Path(run_dir).resolve() if run_dir is not None else None
    used = desc.placeholders_in_use()
    if used and folder is None:
        raise GraphError(
            f"{desc.source or desc.name}: {', '.join(used)} use{'s' * (len(used) == 1)}"
            f" ${{run_dir}}: pass run_dir= (CLI: --run-dir DIR)"
        )
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        desc = desc.with_run_dir(folder)
    log = _RunLog(folder / "launcher.log" if folder else None)
    request = StopRequest(stop)
    started = time.time() - 0.05  # file times: a bag written during this run is newer
    try:
        with request.handling_signals(), _domain(domain_id) as domain:
            scope = "local only" if local else "all interfaces"
            log(f"graph {desc.name} ({desc.source}), {mode} mode, domain {domain}, {scope}")
            if mode == "composed":
                from auv_launch.ros.composed import run_composed  # imports rclpy

                result = run_composed(
                    desc, domain_id=domain, stop=request, timeout=timeout, log=log,
                    local_only=local, bus=bus,
                )  # fmt: skip
            else:
                from auv_launch.processes import run_processes

                logs = (
                    contextlib.nullcontext(str(folder))
                    if folder is not None
                    else tempfile.TemporaryDirectory(prefix="graph-logs-")
                )
                with logs as log_dir:
                    result = run_processes(
                        desc,
                        domain_id=domain,
                        log_dir=Path(log_dir),
                        stop=request,
                        timeout=timeout,
                        log=log,
                        sigint_timeout=sigint_timeout,
                        sigterm_timeout=sigterm_timeout,
                        local_only=local,
                    )
                    if folder is None:  # the logs are gone with the folder
                        result = _without_logs(result)
        final = GraphResult(
            status=result.status,
            message=result.message,
            wall_time=time.monotonic() - t0,
            domain_id=result.domain_id,
            mode=mode,
            nodes=result.nodes,
            failed_node=result.failed_node,
            run_dir=folder,
        )
        for path in write_verdicts(desc, final, since=started):
            log(f"verdict of the run ({final.status.value}) written to {path}")
    finally:
        log.close()
    return final


def recorder_outputs(desc: GraphDescription) -> list[Path]:
    """The bags the recorder nodes of ``desc`` write (their ``output`` parameter)."""
    return [
        Path(str(n.parameters["output"]))
        for n in desc.nodes
        if n.cls == RECORDER_CLASS and isinstance(n.parameters.get("output"), str)
    ]


def write_verdicts(desc: GraphDescription, result: GraphResult, *, since: float) -> list[Path]:
    """Write the graph's verdict next to each bag its recorders wrote during this run
    (modified at or after ``since``, a ``time.time()``): :func:`auv_contract.verdict.write_sidecar`
    with the status, the summary line and the failing node's own error lines."""
    reason = result.summary
    if not result.ok and (cause := result.cause()):
        reason += " | " + " | ".join(cause)
    verdict = Verdict(result.status.value, reason, None, "launcher")
    written = []
    for bag in recorder_outputs(desc):
        try:
            if bag.exists() and bag.stat().st_mtime >= since:
                written.append(write_sidecar(bag, verdict))
        except OSError as err:  # the bag's folder went away or is read-only: say so, go on
            _logger.warning("cannot write the verdict of %s: %s", bag, err)
    return written


@contextlib.contextmanager
def _domain(domain_id: int | None) -> Iterator[int]:
    """A freshly allocated domain id, or the fixed one when given."""
    if domain_id is not None:
        if not 0 <= domain_id <= 232:
            raise GraphError(f"domain id {domain_id} is outside 0..232 (the DDS limit)")
        yield domain_id
        return
    with allocate_domain() as lease:
        yield lease.domain_id


def _without_logs(result: GraphResult) -> GraphResult:
    return replace(result, nodes=tuple(replace(n, log=None) for n in result.nodes))


# -- command line ------------------------------------------------------------------------------
def _positive(text: str) -> float:
    """A finite number > 0 (argparse type)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The ``python -m auv_launch`` argument parser."""
    p = ArgumentParser(prog="auv-launch", description="Run a ROS 2 graph description once.")
    p.add_argument("description", type=Path, help="graph description YAML file")
    p.add_argument(
        "--mode",
        choices=MODES,
        default="process",
        help="process: one process per node (default); composed: one process",
    )
    p.add_argument(
        "-p",
        dest="overrides",
        action="append",
        default=[],
        metavar="NODE.PARAM:=VALUE",
        help="parameter override (repeatable), e.g. -p auv_sim.end_time:=60.0",
    )
    p.add_argument(
        "--without",
        action="append",
        default=[],
        metavar="NODE",
        help="leave this node out (repeatable)",
    )
    p.add_argument("--run-dir", type=Path, help="folder for launcher.log and the node logs")
    p.add_argument(
        "--domain-id",
        type=int,
        metavar="N",
        help="use this ROS_DOMAIN_ID (0-232) so outside nodes can join; default: a free one",
    )
    p.add_argument("--timeout", type=_positive, help="wall-clock limit [s], > 0")
    p.add_argument(
        "--group",
        action="append",
        default=[],
        metavar="NAME=NODE,NODE",
        help="process mode: run these nodes in one process (repeatable), e.g. "
        "--group simulation=auv_sim,recorder",
    )
    p.add_argument(
        "--no-bus",
        dest="bus",
        action="store_false",
        help="composed mode: every message through DDS (default: the in-process bus)",
    )
    p.add_argument(
        "--live",
        nargs="?",
        const=DEFAULT_PORT,
        type=_port,
        metavar="PORT",
        help=f"add the live view for Foxglove of the simulator's vehicles (WebSocket on "
        f"127.0.0.1:PORT, default {DEFAULT_PORT}; with --run-dir, its layout in "
        f"DIR/{LAYOUT_FILE})",
    )
    p.add_argument("--json", action="store_true", help="print the result as one JSON line")
    return p


def _port(text: str) -> int:
    """A TCP port 1-65535 (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 0 < value < 65536:
        raise argparse.ArgumentTypeError(f"{text!r} must be a port in 1..65535")
    return value


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m auv_launch``; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        description: GraphDescription | Path = args.description
        overrides: list[str] = args.overrides
        if args.live is not None:  # the view shows the vehicles the overrides leave
            layout = args.run_dir / LAYOUT_FILE if args.run_dir else None
            loaded = load_description(args.description).with_overrides(_overrides(overrides))
            description, overrides = with_live_view(loaded, port=args.live, layout=layout), []
            print(f"live view: open ws://127.0.0.1:{args.live} in Foxglove", file=sys.stderr)
        result = launch(
            description,
            mode=args.mode,
            overrides=overrides,
            without=args.without,
            run_dir=args.run_dir,
            timeout=args.timeout,
            domain_id=args.domain_id,
            bus=args.bus,
            groups={k: v for g in args.group for k, v in parse_group_option(g).items()},
        )
    except (AuvError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.json:
        print(result.to_json(), flush=True)
    else:
        print(result.summary, flush=True)
    rest = result.message.splitlines()[1:]
    if rest and result.status is not GraphStatus.FINISHED:
        print("\n".join(rest), file=sys.stderr)
    return result.exit_code
