"""A Foxglove layout for the live view (``foxglove.layouts``): import it once, then every run of
``auv-tuner run --live`` opens with the vehicle in 3D and the errors and fins plotted.

Left: the 3D panel in ``odom`` (ENU) following ``base_link``'s position, with the hull, the actual
and desired paths and a 10 m grid at the surface. Right, stacked: depth error [m], yaw error [deg],
fin angles [deg] against time (the messages' log time = sim time). With several vehicles the 3D
panel follows the first one (``remus1/base_link``) and every plot has a series per vehicle, from
its own channel (``/remus1/tracking``), labelled with its name.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import foxglove.layouts as fl

from auv_contract.errors import ConfigError
from auv_contract.interface import FRAME_BASE, FRAME_ODOM
from auv_contract.vehicles import SINGLE_VEHICLE, VehicleNames
from auv_view.live import FINS, MODEL, PATHS, TRACKING, vehicle_topic


def _plot(title: str, series: list[tuple[str, str]], unit: str) -> fl.PlotPanel:
    return fl.PlotPanel(
        title=title,
        config=fl.PlotConfig(
            paths=[fl.PlotSeries(value=v, label=label, enabled=True) for v, label in series],
            y_axis_label=unit, show_legend=True, legend_display="top", x_axis_val="timestamp",
        ),
    )  # fmt: skip


PLOTS: tuple[tuple[str, str, tuple[tuple[str, str], ...], str], ...] = (
    ("depth error", TRACKING, (("depth_error_m", "z_ref - z"),), "m"),
    ("yaw error", TRACKING, (("yaw_error_deg", "psi_ref - psi"),), "deg"),
    ("fins", FINS, (("rudder_deg", "rudder"), ("stern_plane_deg", "stern plane")), "deg"),
)
"""Each plot, top to bottom: title, kind of channel, (field, label) of its series, unit."""


def _series(
    vehicles: Sequence[VehicleNames], kind: str, fields: Sequence[tuple[str, str]]
) -> list[tuple[str, str]]:
    """(message path, label) of each field of each vehicle's ``kind`` channel."""
    return [
        (f"{vehicle_topic(v, kind)}.{field}", f"{v.name} {label}" if v.name else label)
        for v in vehicles
        for field, label in fields
    ]


def live_layout(vehicles: Sequence[VehicleNames] = (SINGLE_VEHICLE,)) -> fl.Layout:
    """The layout of a view of ``vehicles``: 3D view (2/3 of the width) beside the error and fin
    plots."""
    three_d = fl.ThreeDeePanel(
        title="REMUS-100 spiral dive",
        config=fl.ThreeDeeConfig(
            follow_tf=vehicles[0].frame(FRAME_BASE), follow_mode="follow-position",
            fixed_frame=FRAME_ODOM,
            topics={
                MODEL: fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                PATHS: fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            },
            layers={
                "grid": fl.BaseRendererGridLayerSettings(
                    frame_id=FRAME_ODOM, size=100.0, divisions=10.0, label="surface grid (10 m)",
                ),
            },
        ),
    )  # fmt: skip
    plots = fl.SplitContainer(
        direction="column",
        items=[
            fl.SplitItem(content=_plot(title, _series(vehicles, kind, fields), unit))
            for title, kind, fields, unit in PLOTS
        ],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[fl.SplitItem(proportion=2, content=three_d), fl.SplitItem(content=plots)],
        )
    )


def write_layout(path: str | Path, vehicles: Sequence[VehicleNames] = (SINGLE_VEHICLE,)) -> Path:
    """Write :func:`live_layout` of ``vehicles`` as JSON to ``path`` (its folder created).

    Raises:
        ConfigError: the file cannot be written.
    """
    out = Path(path)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(live_layout(vehicles).to_json(), encoding="utf-8")
    except OSError as err:
        raise ConfigError(f"layout_file = {str(path)!r}: {err.strerror or err}") from err
    return out
