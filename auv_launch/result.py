"""The outcome of one graph run, the same in process and composed mode."""

from __future__ import annotations

import enum
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


class GraphStatus(enum.StrEnum):
    """How a graph run ended."""

    FINISHED = "finished"
    """The end node finished its mission (process exit 0 / state ``finished``)."""
    FAULT = "fault"
    """The end node reported a fault (exit 3 / state ``fault``), e.g. a command timeout."""
    NODE_DIED = "node_died"
    """A required node exited or raised before the end node finished (or could not start)."""
    TIMEOUT = "timeout"
    """The wall-clock limit of the launch passed."""
    INTERRUPTED = "interrupted"
    """SIGINT/SIGTERM to the launcher, or a stop request from the caller."""


EXIT_CODES = {
    GraphStatus.FINISHED: 0,
    GraphStatus.FAULT: 3,
    GraphStatus.NODE_DIED: 4,
    GraphStatus.TIMEOUT: 5,
    GraphStatus.INTERRUPTED: 130,
}
"""Launcher exit code per status (fault = the simulator's own EXIT_FAULT)."""


@dataclass(frozen=True)
class NodeResult:
    """What became of one node."""

    name: str
    exit_code: int | None
    """Process exit code (negative: killed by that signal) or the node's ``exit_code``
    attribute in composed mode; ``None`` if it never started."""
    stopped: bool
    """True if the launcher stopped it (it was still running at the end of the graph)."""
    pid: int | None = None
    """Process id (process mode)."""
    log: Path | None = None
    """Its output (stdout + stderr) when a run folder was given (process mode)."""


@dataclass(frozen=True)
class GraphResult:
    """The result of :func:`auv_launch.launch`.

    ``message``'s first line is a one-line summary (:attr:`summary`); for a dead node the next
    lines are the tail of its output (or the traceback tail in composed mode).
    """

    status: GraphStatus
    message: str
    wall_time: float
    """Launch to last child gone [s] (wall clock)."""
    domain_id: int
    mode: str
    nodes: tuple[NodeResult, ...] = ()
    failed_node: str | None = None
    """The node that died (status ``node_died``)."""
    run_dir: Path | None = None
    exit_code: int = field(default=-1)
    """Launcher exit code (:data:`EXIT_CODES`); filled from the status when not given."""

    def __post_init__(self) -> None:
        if self.exit_code == -1:
            object.__setattr__(self, "exit_code", EXIT_CODES[self.status])

    @property
    def ok(self) -> bool:
        """True if the mission finished."""
        return self.status is GraphStatus.FINISHED

    @property
    def summary(self) -> str:
        """One line: status, message, exit code, domain and wall time."""
        first = self.message.splitlines()[0] if self.message else ""
        return (
            f"{self.status.value}: {first} (exit {self.exit_code}, {self.mode} mode, "
            f"domain {self.domain_id}, {self.wall_time:.2f} s wall)"
        )

    def cause(self) -> list[str]:
        """The failing node's own error lines from the tail of its output in :attr:`message`
        (``error: ...``, rclpy ``[ERROR]``/``[FATAL]`` lines; else the tail's last line)."""
        tail = [line.strip() for line in self.message.splitlines()[1:] if line.strip()]
        errors = [
            line
            for line in tail
            if line.startswith("error:") or "[ERROR]" in line or "[FATAL]" in line
        ]
        return errors or tail[-1:]

    def node_exit_codes(self) -> dict[str, int | None]:
        """``{node name: exit code}``."""
        return {n.name: n.exit_code for n in self.nodes}

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for ``--json``)."""
        return {
            "status": self.status.value,
            "exit_code": self.exit_code,
            "message": self.message,
            "wall_time": round(self.wall_time, 4),
            "domain_id": self.domain_id,
            "mode": self.mode,
            "failed_node": self.failed_node,
            "run_dir": str(self.run_dir) if self.run_dir else None,
            "nodes": [
                {
                    "name": n.name,
                    "exit_code": n.exit_code,
                    "stopped": n.stopped,
                    "pid": n.pid,
                    "log": str(n.log) if n.log else None,
                }
                for n in self.nodes
            ],
        }

    def to_json(self) -> str:
        """:meth:`to_dict` as one JSON line."""
        return json.dumps(self.to_dict())


def interim_result(
    status: GraphStatus, message: str, *, domain_id: int, mode: str, failed: str | None = None
) -> GraphResult:
    """A runner's outcome before the launcher adds the wall time and the run folder."""
    return GraphResult(
        status=status,
        message=message,
        wall_time=0.0,
        domain_id=domain_id,
        mode=mode,
        failed_node=failed,
    )
