"""Give each running graph its own ``ROS_DOMAIN_ID`` so that graphs side by side never cross.

Graphs on one host see each other on the same domain even with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``; a domain per graph isolates them. Ids 1..101 are used
(0 is everyone's default; ids above 101 can collide with the Linux ephemeral port range, see the
Jazzy docs "About Domain ID").

Reservation is an exclusive, non-blocking ``fcntl.flock`` on ``<lock_dir>/<id>.lock``, held for
the graph's lifetime by the launcher process. The kernel drops the lock when the holder exits, even
if it is killed, so a crash never leaks an id. Launchers that do not use these locks (a test
fixture, a developer's own nodes) are detected by a probe: Fast DDS binds UDP port
``7410 + 250 * id + 2 * p`` for participant ``p`` of a domain without ``SO_REUSEADDR``, so if one of
the first ports cannot be bound, the domain is in use and skipped.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from auv_launch.errors import NoFreeDomainError

FIRST_DOMAIN = 1
LAST_DOMAIN = 101
_PORT_BASE, _DOMAIN_GAIN, _UNICAST_OFFSET, _PARTICIPANT_GAIN = 7400, 250, 10, 2
_PROBED_PARTICIPANTS = 8


@dataclass(frozen=True)
class DomainLease:
    """A reserved ROS domain id; valid while the ``allocate_domain`` block runs."""

    domain_id: int
    lock_path: Path


def default_lock_dir() -> Path:
    """``$TMPDIR/remus-ros-domains-<uid>`` (per user, so permissions never get in the way)."""
    return Path(tempfile.gettempdir()) / f"remus-ros-domains-{os.getuid()}"


def domain_in_use(domain_id: int, participants: int = _PROBED_PARTICIPANTS) -> bool:
    """True if a DDS participant of ``domain_id`` holds one of the first unicast discovery ports."""
    for p in range(participants):
        port = _PORT_BASE + _DOMAIN_GAIN * domain_id + _UNICAST_OFFSET + _PARTICIPANT_GAIN * p
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            try:
                sock.bind(("", port))
            except OSError:
                return True
    return False


@contextlib.contextmanager
def allocate_domain(
    *,
    lock_dir: Path | None = None,
    first: int = FIRST_DOMAIN,
    last: int = LAST_DOMAIN,
    probe: bool = True,
) -> Iterator[DomainLease]:
    """Reserve a free domain id in ``first..last`` for the duration of the ``with`` block.

    Args:
        lock_dir: Folder of the lock files (default :func:`default_lock_dir`).
        first: Lowest id to hand out.
        last: Highest id to hand out (at most 232, the DDS limit; keep <= 101).
        probe: Also skip ids on which some DDS participant is already running.

    Raises:
        NoFreeDomainError: every id in the range is reserved or in use.
    """
    if not 0 <= first <= last <= 232:
        raise ValueError(f"domain range {first}..{last} is outside 0..232")
    folder = lock_dir or default_lock_dir()
    folder.mkdir(parents=True, exist_ok=True)
    count = last - first + 1
    start = os.getpid() % count  # spread concurrent launchers over the range
    for i in range(count):
        domain = first + (start + i) % count
        path = folder / f"{domain}.lock"
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        try:
            if probe and domain_in_use(domain):
                continue
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            yield DomainLease(domain, path)
            return
        finally:
            os.close(fd)  # releases the lock
    raise NoFreeDomainError(f"no free ROS domain id in {first}..{last} (locks in {folder})")
