"""The live view's settings: where it serves, how often each channel is sent, the hull drawn.

The rates are wall-clock limits per channel [Hz]: a lockstep run goes about 20x faster than real
time (some 400 odometry ticks per wall second), more than a viewer can draw or a plot needs; the
messages that do go out carry the sim time of the tick they show. 0 sends every tick.

The hull defaults are the packaged vehicle's (``auv_sim_node/data/remus100_prestero.yaml``: ``L``,
``d``, ``x_fin``, ``fin_area``; a test keeps them equal); ``auv-tuner run --live`` passes the loaded
vehicle's values.

Which vehicles it shows is the node's ``vehicles`` parameter (:data:`VEHICLES_DESCRIPTION`; each
one's ``<vehicle>.namespace`` and ``<vehicle>.frame_prefix``, named as the simulator names them:
:mod:`auv_contract.vehicles`), a list that is no field here.
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_contract.paramspec import check_ranges, param

RATE_HI = 1000.0
VEHICLES_DESCRIPTION = (
    "Vehicles to show, as the simulator's vehicles parameter lists them, e.g. [remus1, remus2]: "
    "each one's odom_ned, guidance/reference and fins/state under its namespace (<vehicle>."
    "namespace, default /<vehicle>), drawn in its frames (<vehicle>.frame_prefix, default "
    "'<vehicle>/') below the shared odom frame, its plots on <namespace>/tracking and "
    "<namespace>/fins. Empty = the one vehicle of the node's namespace, frames unprefixed"
)


@dataclass(frozen=True, kw_only=True)
class ViewConfig:
    """Parameters of the live-view node."""

    host: str = param(
        "127.0.0.1",
        "Address the Foxglove WebSocket server binds to (0.0.0.0: every interface)",
        read_only=True,
    )
    port: int = param(
        8765, "TCP port of the Foxglove WebSocket server; 0 = any free port", lo=0, hi=65535,
        read_only=True,
    )  # fmt: skip
    layout_file: str = param(
        "",
        "Write the Foxglove layout for the shown vehicles (3D, error and fin plots) to this file "
        "at start-up; empty = none",
        read_only=True,
    )
    transform_rate: float = param(
        30.0, "Most frames per wall second on /tf and /vehicle/model; 0 = every tick",
        unit="Hz", lo=0.0, hi=RATE_HI,
    )  # fmt: skip
    plot_rate: float = param(
        50.0, "Most messages per wall second on /tracking and /fins; 0 = every tick",
        unit="Hz", lo=0.0, hi=RATE_HI,
    )  # fmt: skip
    path_rate: float = param(
        2.0, "Most updates per wall second of the actual and desired paths on /paths; 0 = every "
        "tick", unit="Hz", lo=0.0, hi=RATE_HI,
    )  # fmt: skip
    path_spacing: float = param(
        0.5, "Sim time between two points of the drawn paths", unit="s", lo=0.0, hi=60.0
    )
    path_max_points: int = param(
        20000, "Points kept per path (the oldest are dropped)", lo=2, hi=1_000_000
    )
    hull_length: float = param(1.33, "Hull length (vehicle L)", unit="m", lo=0.01, hi=100.0)
    hull_diameter: float = param(0.191, "Hull diameter (vehicle d)", unit="m", lo=0.001, hi=10.0)
    nose_x: float = param(
        0.611,
        "Nose position ahead of the body origin (the centre of buoyancy)",
        unit="m",
        lo=0.0,
        hi=100.0,
    )
    fin_x: float = param(
        -0.638, "Fin post x-position relative to the body origin (vehicle x_fin)", unit="m",
        lo=-100.0, hi=100.0,
    )  # fmt: skip
    fin_area: float = param(
        0.00665, "Planform area of one fin (vehicle fin_area), drawn square", unit="m^2",
        lo=1e-6, hi=10.0,
    )  # fmt: skip

    def __post_init__(self) -> None:
        check_ranges(self)
