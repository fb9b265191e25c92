"""Run figures: every PNG is written next to the bag, the error figure included."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auv_score.bagdata import RunData
from auv_score.plots import plot_errors, write_plots


def _run(n: int = 201) -> RunData:
    """A synthetic spiral: 1.5 m/s, yaw ramp with a 0.2 deg lag, depth 7 cm short of the ramp."""
    t = 0.1 * np.arange(n)
    yaw_ref = np.radians(2.4) * t
    yaw = yaw_ref - np.radians(0.2)
    depth_ref = 0.1 * t
    state = np.zeros((n, 12))
    state[:, 0] = np.cumsum(1.5 * np.cos(yaw)) * 0.1
    state[:, 1] = np.cumsum(1.5 * np.sin(yaw)) * 0.1
    state[:, 2] = depth_ref - 0.07
    state[:, 5] = yaw
    state[:, 6] = 1.5
    fins = np.full(n, math.radians(2.0))
    return RunData(
        path=Path("synthetic.mcap"), t=t, state=state, depth_ref=depth_ref, yaw_ref=yaw_ref,
        rudder=fins, stern=-fins, truncated=False, reference_source="synthetic",
    )  # fmt: skip


def test_write_plots_writes_every_figure_with_the_errors(tmp_path):
    pngs = write_plots(_run(), tmp_path, stem="spiral_dive", title="test")
    names = [p.name for p in pngs]
    assert names == [
        f"spiral_dive_{f}.png" for f in ("trajectory", "states", "rates", "fins", "errors")
    ]
    for png in pngs:
        assert png.parent == tmp_path
        data = png.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_error_figure_shows_the_errors_on_their_own_scale(tmp_path):
    import matplotlib.image

    png = plot_errors(_run(), tmp_path / "errors.png", "test")
    assert png.stat().st_size > 5000
    image = matplotlib.image.imread(png)
    assert image.shape[0] > 300 and image.shape[1] > 600


@pytest.mark.parametrize("n", [0, 1])
def test_error_figure_of_an_empty_or_one_tick_run(tmp_path, n):
    assert plot_errors(_run(n), tmp_path / "e.png", "short").stat().st_size > 0
