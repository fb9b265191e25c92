"""The lockstep handshake by stamps (pure, no rclpy); the run settings it reads are
:class:`auv_sim_node.run_config.SimRunConfig`.

Lockstep protocol (one tick = ``tick_period`` of sim time):

1. the simulator publishes tick k (``/clock``, odometry, all stamped ``t_k = k * tick_period``);
2. every controller whose command is required at tick k answers with a command stamped ``t_k``;
3. when all required answers for tick k are in, the simulator integrates ``[t_k, t_k+1]`` with them
   and publishes tick k+1.

A controller running slower than the ticks (``<input>_period`` a multiple of ``tick_period``) is
only required at the ticks that are multiples of its period; in between, its last command is held (a
zero-order hold at the controller's rate). Answers with an older stamp are duplicates or late and
are ignored; answers with a newer stamp violate the protocol and are ignored and counted.

Paced mode (``time_mode: paced``) is the same loop for controllers that know nothing of the
protocol (an ordinary node with a ``use_sim_time`` timer and its own stamps): at a tick where an
input is required, any finite command received after the tick was published answers it, whatever
its stamp; an input that does not answer within ``pace_timeout`` (wall time) keeps its last
command for that tick (counted as a hold) and the simulation goes on, so it never deadlocks.

In every mode only the configured source node may answer (``rudder_source``, ``stern_source``; see
:func:`source_matches`), and real time checks each stamp against sim time
(:func:`realtime_verdict`); the node applies both before the handshake sees a command.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from auv_sim_node.run_config import SimRunConfig


def realtime_verdict(stamp_ns: int, tick_ns: int, tick_period_ns: int, max_age: int) -> str:
    """Real time: ``accepted`` if a command stamped ``stamp_ns`` may steer the tick stamped
    ``tick_ns``, else ``stale`` (more than ``max_age`` ticks old) or ``future`` (after it).

    A stamp is sim time: a node stamping in wall time (or not at all, stamp 0) is rejected once
    the run is ``max_age`` ticks old, never silently applied.
    """
    if stamp_ns > tick_ns:
        return "future"
    if stamp_ns < tick_ns - max_age * tick_period_ns:
        return "stale"
    return "accepted"


def unanswered_hint(time_mode: str, tick: int, future: int) -> str:
    """What to add to a command timeout at tick 0 of a lockstep run, where the waited node
    exists (discovery found its publisher) but never answered: the setting that fixes it.

    A node driven by a ``use_sim_time`` timer never runs in lockstep, since sim time stays at 0
    until it answers; a node that stamps its commands itself (``future``: commands stamped after
    the tick) never matches the tick's stamp. Both fly the simulator in paced mode. Empty after
    tick 0 or in another mode.
    """
    if time_mode != "lockstep" or tick != 0:
        return ""
    if future:
        why = (
            f"its {future} command(s) carried stamps after the tick's: lockstep takes only "
            "commands stamped with the tick they answer"
        )
    else:
        why = (
            "the node publishes on the topic but never answered tick 0: a node on a "
            "use_sim_time timer never runs in lockstep (sim time stays at 0 until it answers)"
        )
    return f"; {why}. Run the simulator with time_mode:=paced (-p time_mode:=paced) for such nodes"


UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""The node name the graph reports for an endpoint whose node is not discovered yet."""


def source_matches(source: str, node_name: str, node_namespace: str) -> bool:
    """Whether a publisher's node is ``source``: a bare name matches that node name in any
    namespace, ``/ns/name`` only that fully qualified name; empty matches any node."""
    if not source:
        return True
    if source.startswith("/"):
        return f"{node_namespace.rstrip('/')}/{node_name}" == source
    return node_name == source


def _every(period: float, tick_period: float) -> int:
    return 1 if period <= 0.0 else round(period / tick_period)


class Lockstep:
    """Bookkeeping of the stamp handshake for named inputs (``"rudder"``, ``"stern"``)."""

    def __init__(self, cfg: SimRunConfig) -> None:
        self.tick_ns = cfg.tick_ns
        self.every: dict[str, int] = {}
        if cfg.wait_rudder:
            self.every["rudder"] = _every(cfg.rudder_period, cfg.tick_period)
        if cfg.wait_stern:
            self.every["stern"] = _every(cfg.stern_period, cfg.tick_period)
        self.tick = 0
        self._required: tuple[int, tuple[str, ...]] = (-1, ())  # (tick, its required inputs)
        self._answers: dict[str, float] = {}
        self.protocol_errors = 0
        """Answers stamped after the current tick (lockstep: ignored)."""
        self.stale = 0
        """Lockstep: answers stamped before the current tick, or a second answer of it (ignored;
        a controller answering a re-sent tick is counted here too)."""
        self.holds = 0
        """Paced mode: required inputs that did not answer a tick and kept their command."""

    @property
    def t_ns(self) -> int:
        """Stamp of the current tick [ns]."""
        return self.tick * self.tick_ns

    def required(self) -> tuple[str, ...]:
        """Inputs that must answer the current tick (worked out once per tick)."""
        if self._required[0] != self.tick:
            now = tuple(n for n, every in self.every.items() if self.tick % every == 0)
            self._required = (self.tick, now)
        return self._required[1]

    def missing(self) -> tuple[str, ...]:
        """Required inputs that have not answered the current tick yet."""
        return tuple(n for n in self.required() if n not in self._answers)

    def offer(self, name: str, stamp_ns: int, value: float) -> str:
        """Register an answer; returns ``accepted``, ``stale``, ``future`` or ``unexpected``."""
        t_ns = self.tick * self.tick_ns
        if stamp_ns < t_ns:
            self.stale += 1
            return "stale"
        if stamp_ns > t_ns:
            self.protocol_errors += 1
            return "future"
        if name not in self.required() or name in self._answers:
            if name in self.required():
                self.stale += 1
                return "stale"
            return "unexpected"
        self._answers[name] = value
        return "accepted"

    def offer_any(self, name: str, value: float) -> str:
        """Paced mode: the first command of a required input after the tick answers it, whatever
        its stamp; returns ``accepted`` or ``unexpected`` (not required now, or already answered,
        so the latest value is only held)."""
        if name not in self.required() or name in self._answers:
            return "unexpected"
        self._answers[name] = value
        return "accepted"

    def hold_missing(self, held: dict[str, float]) -> None:
        """Paced mode: answer this tick's missing inputs with ``held`` (their last commands)."""
        for name in self.missing():
            self._answers[name] = held[name]
            self.holds += 1

    def ready(self) -> bool:
        """All required answers for the current tick are in."""
        answers, (tick, names) = self._answers, self._required
        if tick != self.tick:  # the per-command path reads the cached tuple without a call
            names = self.required()
        return len(answers) >= len(names) and all(n in answers for n in names)

    def take(self) -> dict[str, float]:
        """The answers of the current tick, and move on to the next tick."""
        answers, self._answers = self._answers, {}
        self.tick += 1
        return answers
