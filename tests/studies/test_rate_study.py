"""The control-rate study's summary: the lowest rate that keeps a set's fitness."""

from __future__ import annotations

import math
from types import SimpleNamespace

from auv_studies.missions import aided_set, lowest_rate_within


def _run(name: str, rate: float, fitness: float) -> SimpleNamespace:
    return SimpleNamespace(name=name, rate_hz=rate, metrics=SimpleNamespace(
        summary=SimpleNamespace(fitness=fitness)))  # fmt: skip


def test_lowest_rate_keeps_every_higher_rate_within_the_tolerance():
    runs = [_run("a", 20, 13.0), _run("a", 50, 10.4), _run("a", 100, 10.2), _run("a", 1000, 10.0)]
    runs += [_run("b", 20, 9.0), _run("b", 50, 20.0), _run("b", 1000, 9.1)]  # 20 Hz: a fluke
    runs += [_run("c", 20, 5.0), _run("c", 1000, math.nan)]
    lowest = lowest_rate_within(runs, 0.05)
    assert (lowest["a"], lowest["b"]) == (50, 1000)  # b: 50 Hz is out, so 20 Hz does not count
    assert math.isnan(lowest["c"])  # no finite fitness at the highest rate


def test_aided_set_loads_the_overlay_after_the_working_set():
    s = aided_set("ts_flc")
    assert [f.name for f in s.files] == ["ts_flc_cascade.yaml", "aids.yaml"]
    heading, depth = s.setups(0.05)
    assert heading.cfg.feedforward and depth.cfg.controller_type == "ts_flc"
    assert depth.params["cascade_depth"]["integral"]["ki"] < 0.0
