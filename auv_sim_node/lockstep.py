"""The simulator's run settings and the lockstep handshake by stamps (pure, no rclpy).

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

from dataclasses import dataclass

from auv_contract.errors import ConfigError
from auv_contract.paramspec import check_ranges, param

TIME_MODES = ("lockstep", "paced", "realtime")
"""How the simulator is clocked (see the module docstring)."""


@dataclass(frozen=True, kw_only=True)
class SimRunConfig:
    """How the simulator node runs: time mode, tick rate, handshake and end of run."""

    vehicle_file: str = param(
        "",
        "Vehicle coefficient YAML file; empty = the packaged Prestero (2001) file",
        read_only=True,
    )
    time_mode: str = param(
        "lockstep",
        "lockstep: wait for the commands stamped with each tick (deterministic, as fast as the "
        "graph); paced: wait for any command received after each tick, hold it after "
        "pace_timeout (controllers that ignore stamps); realtime: free-running at "
        "real_time_factor, last command held",
        choices=TIME_MODES,
        read_only=True,
    )
    tick_period: float = param(
        0.05,
        "Sim time between odometry ticks (and /clock messages)",
        unit="s",
        lo=1e-3,
        hi=1.0,
        read_only=True,
    )
    rudder_period: float = param(
        0.0,
        "Period of the rudder command in lockstep (multiple of tick_period; 0 = every tick)",
        unit="s",
        lo=0.0,
        hi=10.0,
        read_only=True,
    )
    stern_period: float = param(
        0.0,
        "Period of the stern-plane command in lockstep (multiple of tick_period; 0 = every tick)",
        unit="s",
        lo=0.0,
        hi=10.0,
        read_only=True,
    )
    rudder_source: str = param(
        "heading_controller",
        "Node whose rudder commands are accepted (its name, or /namespace/name); while any other "
        "node publishes on fins/rudder_cmd, a command cannot be attributed and the run faults. "
        "Empty = any publisher",
    )
    stern_source: str = param(
        "depth_controller",
        "Node whose stern-plane commands are accepted (as rudder_source, on fins/stern_cmd). "
        "Empty = any publisher",
    )
    command_queue: int = param(
        1000,
        "Depth of the simulator's keep_last queue on each fin command topic: a flood of other "
        "messages on the topic (refused, counted) cannot push the source's command out of the "
        "queue before it is read. With 10 (the publishers' depth) a 10 kHz flood drops the real "
        "command and every tick waits resend_after",
        lo=1,
        hi=100000,
        read_only=True,
    )
    command_max_age: int = param(
        10,
        "Real time: a command stamped more than this many ticks before the current tick is "
        "stale and rejected (as is one stamped after it); commands must carry sim-time stamps",
        lo=0,
        hi=100000,
    )
    wait_rudder: bool = param(True, "Lockstep requires a rudder command (else: held, centred)")
    wait_stern: bool = param(True, "Lockstep requires a stern-plane command (else: held, centred)")
    wait_recorder: bool = param(
        False,
        "Lockstep and paced: publish tick k+1 only after the recorder acknowledged tick k on "
        "recorder/ack (a stalled recorder then stalls the run instead of losing ticks; no ack "
        "within command_timeout faults the run)",
        read_only=True,
    )
    real_time_factor: float = param(
        1.0, "Real-time mode: sim seconds per wall second", lo=0.01, hi=1000.0
    )
    pace_timeout: float = param(
        0.5,
        "Paced mode: wall time to wait for a required command after a tick before holding the "
        "last one for that tick",
        unit="s",
        lo=0.001,
        hi=60.0,
    )
    command_timeout: float = param(
        5.0,
        "Wall time to wait for a required command before the run faults",
        unit="s",
        lo=0.01,
        hi=3600.0,
    )
    resend_after: float = param(
        0.25,
        "Wall time after which an unanswered tick is published again (recovers a message "
        "lost at discovery; controllers answer a repeated stamp without stepping)",
        unit="s",
        lo=0.01,
        hi=60.0,
    )
    discovery_timeout: float = param(
        30.0,
        "Wall time to wait for the command publishers and an odometry subscriber before "
        "the first tick",
        unit="s",
        lo=0.1,
        hi=3600.0,
    )
    min_subscribers: int = param(
        1,
        "Odometry subscriptions (odom + odom_ned, all nodes) to wait for before the first tick; "
        "a launcher sets it so that the recorder and every controller see tick 0",
        lo=0,
        hi=1000,
    )
    end_time: float = param(
        0.0, "Sim time at which the run finishes; 0 = run until stopped", unit="s", lo=0.0, hi=1e6
    )
    exit_on_finish: bool = param(
        False, "End the node when the run finishes (exit 0) or faults (exit 3)"
    )
    publish_clock: bool = param(True, "Publish /clock every tick (for use_sim_time nodes)")
    frame_prefix: str = param(
        "",
        "Put before every frame id of the odometry (odom, base_link and the NED twins), e.g. "
        "'remus1/' so that two vehicles in one graph do not share frames",
        read_only=True,
    )
    odom_variance: float = param(
        1e-9,
        "Diagonal of the odometry pose and twist covariances (units squared of each "
        "component). The odometry is the simulation's ground truth: the default says 'exact' "
        "without the all-zero matrix that many consumers read as 'unknown' (with sensors.* "
        "noise on, the odometry is measured: set this to the noise variance it should claim)",
        lo=0.0,
        hi=1e6,
        read_only=True,
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        for name in ("rudder_period", "stern_period"):
            period = getattr(self, name)
            if period > 0.0:
                ratio = period / self.tick_period
                if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
                    raise ConfigError(
                        f"{name} = {period} s is not a whole multiple of tick_period = "
                        f"{self.tick_period} s"
                    )

    @property
    def tick_ns(self) -> int:
        """Tick period [ns]."""
        return round(self.tick_period * 1e9)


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
