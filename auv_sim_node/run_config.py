"""The simulator node's run settings: time mode, tick rate, handshake and end of run (pure).

The time modes and the handshake they drive are described in :mod:`auv_sim_node.lockstep`.
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_contract.errors import ConfigError
from auv_contract.paramspec import check_ranges, param

TIME_MODES = ("lockstep", "paced", "realtime")
"""How the simulator is clocked (see :mod:`auv_sim_node.lockstep`)."""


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
    publish_tf: bool = param(
        True,
        "Publish /tf (odom -> base_link every tick) and /tf_static (odom -> odom_ned, "
        "base_link -> base_link_fsd) with the frame prefix; needs the tf2_msgs package",
        read_only=True,
    )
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
