"""Robustness tooling: seeded coefficient perturbation, current directions, a perturbed mission."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_control_node.paramfile import packaged_param_file
from auv_sim_node.vehicle import load_vehicle
from tuner.mission import MissionSpec, axis_setup_from_files
from tuner.robustness import (
    HYDRODYNAMIC,
    current_cases,
    current_ned,
    perturb_vehicle,
    run_case,
    uncertainty_cases,
)


def test_perturbation_is_seeded_bounded_and_leaves_the_rest_alone():
    v = load_vehicle()
    a = perturb_vehicle(v, 0.2, np.random.default_rng(7))
    b = perturb_vehicle(v, 0.2, np.random.default_rng(7))
    assert a == b
    for name in HYDRODYNAMIC:
        ratio = getattr(a, name) / getattr(v, name)
        assert 0.8 <= ratio <= 1.2, name
    untouched = {f.name for f in dataclasses.fields(v)} - set(HYDRODYNAMIC)
    assert all(getattr(a, n) == getattr(v, n) for n in untouched)
    assert "W" in untouched and "X_prop" in untouched and "Ixx" in untouched
    with pytest.raises(ValueError, match="spread"):
        perturb_vehicle(v, 1.5, np.random.default_rng(0))


def test_current_comes_from_the_bearing():
    north, east, down = current_ned(0.5, 0.0)  # from the north: flows south
    assert (north, east, down) == pytest.approx((-0.5, 0.0, 0.0))
    assert current_ned(0.2, 90.0)[1] == pytest.approx(-0.2)  # from the east: flows west
    assert math.hypot(*current_ned(0.3, 33.0)[:2]) == pytest.approx(0.3)


def test_working_sifoflc_tracks_under_a_current_and_perturbed_coefficients():
    f = packaged_param_file("sifoflc").with_name("sifoflc_cascade.yaml")
    base = MissionSpec(
        heading=axis_setup_from_files(f), depth=axis_setup_from_files(f), end_time=60.0
    )
    still = run_case(base, "still water").summary
    (label, spec), (vlabel, vspec) = current_cases(base, [0.3], [90.0], [0.1])
    res = run_case(spec, label)
    assert not res.diverged and res.summary is not None
    # a uniform horizontal current only carries the vehicle: the metrics are those of still water
    assert res.summary.metrics == pytest.approx(still.metrics, rel=1e-9)  # to rounding
    vert = run_case(vspec, vlabel).summary
    assert vert.metrics != pytest.approx(still.metrics, rel=1e-3)
    assert abs(vert.final_depth_error_m) < 1.0
    cases = uncertainty_cases(base, load_vehicle(), [0.2], 2, seed=3)
    assert [c[0] for c in cases] == ["coefficients +-20% #0", "coefficients +-20% #1"]
    for label, spec in cases:
        res = run_case(spec, label)
        assert not res.diverged and abs(res.summary.final_depth_error_m) < 1.0
