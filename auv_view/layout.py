"""A Foxglove layout for the live view (``foxglove.layouts``): import it once, then every run of
``auv-tuner run --live`` opens with the vehicle in 3D and the errors and fins plotted.

Left: the 3D panel in ``odom`` (ENU) following ``base_link``'s position, with the hull, the actual
and desired paths and a 10 m grid at the surface. Right, stacked: depth error [m], yaw error [deg],
fin angles [deg] against time (the messages' log time = sim time).
"""

from __future__ import annotations

import foxglove.layouts as fl

from auv_contract.interface import FRAME_BASE, FRAME_ODOM
from auv_view.live import FINS, MODEL, PATHS, TRACKING


def _plot(title: str, series: list[tuple[str, str]], unit: str) -> fl.PlotPanel:
    return fl.PlotPanel(
        title=title,
        config=fl.PlotConfig(
            paths=[fl.PlotSeries(value=v, label=label, enabled=True) for v, label in series],
            y_axis_label=unit, show_legend=True, legend_display="top", x_axis_val="timestamp",
        ),
    )  # fmt: skip


def live_layout() -> fl.Layout:
    """The layout: 3D view (2/3 of the width) beside the error and fin plots."""
    three_d = fl.ThreeDeePanel(
        title="REMUS-100 spiral dive",
        config=fl.ThreeDeeConfig(
            follow_tf=FRAME_BASE, follow_mode="follow-position", fixed_frame=FRAME_ODOM,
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
            fl.SplitItem(
                content=_plot("depth error", [(f"{TRACKING}.depth_error_m", "z_ref - z")], "m")
            ),
            fl.SplitItem(
                content=_plot("yaw error", [(f"{TRACKING}.yaw_error_deg", "psi_ref - psi")], "deg")
            ),
            fl.SplitItem(
                content=_plot(
                    "fins",
                    [(f"{FINS}.rudder_deg", "rudder"), (f"{FINS}.stern_plane_deg", "stern plane")],
                    "deg",
                )
            ),
        ],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[fl.SplitItem(proportion=2, content=three_d), fl.SplitItem(content=plots)],
        )
    )
