"""One stop request for every loop of the project: SIGINT/SIGTERM, or a caller's event.

Used by the node runner (:func:`auv_contract.ros.spin.run_nodes`: a node process ends its spin loop
and closes its nodes cleanly) and by the launcher (it stops its children in order instead of dying
with them orphaned). While installed in the main thread, SIGINT and SIGTERM only set the request
(the previous handlers are restored afterwards); a second signal marks it urgent (the launcher then
skips the polite steps and kills). In other threads signal handlers cannot be installed; there a
caller stops the loop by setting the ``threading.Event`` passed in.

If rclpy's own C-level handlers are installed in this process (``rclpy.init()`` on the default
context), they are left alone: they shut every context down, which composed mode sees as a stop,
and then raise ``KeyboardInterrupt``, which both modes also treat as a stop.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator
from types import FrameType

_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """A stop flag fed by signals and/or a caller's event.

    Args:
        event: Optional event a caller sets to stop the graph.
    """

    def __init__(self, event: threading.Event | None = None) -> None:
        self._event = event if event is not None else threading.Event()
        self.signals = 0
        """Number of SIGINT/SIGTERM received while installed."""
        self.reason = ""

    def set(self, reason: str = "stop requested") -> None:
        """Ask the graph to stop."""
        if not self._event.is_set():
            self.reason = reason
        self._event.set()

    @property
    def requested(self) -> bool:
        """True once a stop was asked for."""
        return self._event.is_set()

    @property
    def urgent(self) -> bool:
        """True after a second signal: skip SIGINT/SIGTERM, kill."""
        return self.signals >= 2

    def _on_signal(self, signum: int, _frame: FrameType | None) -> None:
        self.signals += 1
        self.set(f"{signal.Signals(signum).name} received")

    @contextlib.contextmanager
    def handling_signals(self) -> Iterator[StopRequest]:
        """Route SIGINT/SIGTERM to this request inside the block (main thread only)."""
        if threading.current_thread() is not threading.main_thread() or _rclpy_handlers():
            yield self
            return
        old = {sig: signal.getsignal(sig) for sig in _SIGNALS}
        if any(h is None for h in old.values()):  # installed outside Python: cannot restore
            yield self
            return
        for sig in _SIGNALS:
            signal.signal(sig, self._on_signal)
        try:
            yield self
        finally:
            for sig, handler in old.items():
                signal.signal(sig, handler)


def _rclpy_handlers() -> bool:
    """True if rclpy installed its signal handlers in this process (never imports rclpy)."""
    signals = sys.modules.get("rclpy.signals")
    if signals is None:
        return False
    try:
        current = signals.get_current_signal_handlers_options()
    except Exception:  # an rclpy without the query: assume none
        return False
    return current != signals.SignalHandlerOptions.NO
