"""The process of a node group (process mode, :mod:`auv_launch.groups`): its members composed on
one in-process bus, the rest of the graph reached over DDS.

Started by the launcher as ``python -m auv_launch.ros.group <payload>`` with the graph's
``ROS_DOMAIN_ID`` and DDS settings in its environment. It runs until the graph's end node (if it
is a member) has finished and the member ``drains`` nodes are done, until every member has
stopped, or until SIGINT/SIGTERM (then each member's ``close()`` runs: a recorder finishes its
bag). Exit code: 0 finished or stopped, 3 the end node's fault, 2 a member that could not be
built, else the largest exit code of the members (that of the member that failed, if one did).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

from auv_contract.stop import StopRequest
from auv_launch.errors import GraphError
from auv_launch.groups import load_payload
from auv_launch.result import GraphStatus
from auv_launch.ros.composed import ComposedGraph

EXIT_FAULT = 3


def _log(line: str) -> None:
    print(f"[group] {line}", file=sys.stderr, flush=True)


def main(argv: Sequence[str] | None = None) -> int:
    """Run one group's members; the process exit code (see the module docstring)."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        print("usage: python -m auv_launch.ros.group <payload> (started by the launcher)")
        return 2
    try:
        desc, members = load_payload(args[0])
    except GraphError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    stop = StopRequest()
    with stop.handling_signals():
        graph = ComposedGraph(
            desc, domain_id=int(os.environ.get("ROS_DOMAIN_ID", "0")), stop=stop, timeout=None,
            log=_log, local_only=desc.local_only, members=members,
        )  # fmt: skip
        result = graph.run()
    _log(f"end: {result.status.value}: {result.message.splitlines()[0]}")
    if result.status is GraphStatus.FAULT:
        return EXIT_FAULT
    codes = [n.exit_code for n in result.nodes if n.exit_code is not None]
    if result.status is GraphStatus.NODE_DIED:
        failed = next((n for n in result.nodes if n.name == result.failed_node), None)
        return (failed.exit_code if failed is not None else None) or 1
    return max(codes, default=0)


if __name__ == "__main__":
    sys.exit(main())
