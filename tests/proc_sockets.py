"""The socket table of processes, from ``/proc`` (Linux): the addresses their sockets are bound to.

``/proc/net/{tcp,udp}{,6}`` list every socket of the network namespace with its inode;
``/proc/<pid>/fd/*`` links to ``socket:[<inode>]`` tie them to processes.
"""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass
from pathlib import Path

_LISTEN = "0A"


@dataclass(frozen=True)
class Socket:
    """One socket: protocol (``tcp``, ``udp``, ``tcp6``, ``udp6``), local address and TCP state."""

    proto: str
    host: str
    port: int
    listening: bool
    pid: int


def children(pid: int) -> list[int]:
    """``pid`` and all its live descendants."""
    kids: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            kids.setdefault(ppid, []).append(int(entry.name))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += kids.get(p, [])
    return out


def _inodes(pid: int) -> set[str]:
    found = set()
    try:
        fds = list(Path(f"/proc/{pid}/fd").iterdir())
    except OSError:
        return found
    for fd in fds:
        try:
            link = str(fd.readlink())
        except OSError:
            continue
        if link.startswith("socket:["):
            found.add(link[8:-1])
    return found


def _address(text: str) -> tuple[str, int]:
    host, port = text.split(":")
    raw = bytes.fromhex(host)
    if len(raw) == 4:
        addr = ipaddress.IPv4Address(raw[::-1])
    else:  # four little-endian 32-bit words
        addr = ipaddress.IPv6Address(b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4)))
    return str(addr), int(port, 16)


def sockets(pids: list[int]) -> list[Socket]:
    """Every TCP and UDP socket (IPv4 and IPv6) held by one of ``pids``."""
    owner = {inode: pid for pid in pids for inode in _inodes(pid)}
    out = []
    for proto in ("tcp", "tcp6", "udp", "udp6"):
        try:
            lines = Path(f"/proc/net/{proto}").read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            cols = line.split()
            inode = cols[9]
            if inode in owner:
                host, port = _address(cols[1])
                listening = proto.startswith("tcp") and cols[3] == _LISTEN
                out.append(Socket(proto, host, port, listening, owner[inode]))
    return out
