"""Eq. 12 fitness, packaged paper tables, options and yaw-error helpers (auv_score.fitness)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_contract.paramspec import ConfigError, config_from_mapping
from auv_score import (
    Metrics,
    MetricsError,
    ScoringFileError,
    ScoringOptions,
    SignalError,
    compute_metrics,
    compute_report,
    default_metric_set,
    fitness,
    fitness_terms,
    itae,
    load_paper_table4,
    load_targets,
    oscillation_count,
    settling_time,
    wrap_angle,
    yaw_error,
)

T = np.linspace(0.0, 60.0, 6001)

# Paper Table 4 fitness (2 decimals) and its recomputation to 4 decimals with sum ln(1 + x/x0)
# (control_algorithms.md §5, "Fitness check against Table 4"); tolerance 1e-4.
TABLE4 = [
    pytest.param("SIFOFLC", 6.83, 6.8280, id="SIFOFLC"),
    pytest.param("FOPID", 8.39, 8.3936, id="FOPID"),
    pytest.param("T-S FLC", 7.92, 7.9198, id="T-S FLC"),
]


NAMES = default_metric_set().names


def _metrics(*values: float) -> Metrics:
    return Metrics(dict(zip(NAMES, values, strict=True)))


def test_targets_are_table_a2():
    targets = load_targets()
    # pins the packaged data on purpose: Table A2 in the order of auv_score/data/metrics.yaml
    assert tuple(targets.values()) == (6.0, 4.0, 2.0, 5.0, 5.0, 5.0, 5.0, 5.0)
    assert NAMES[0] == "p_vibration" and NAMES[-1] == "psi_itae"
    assert tuple(targets) == NAMES == targets.names()


@pytest.mark.parametrize(("name", "paper", "four_decimals"), TABLE4)
def test_table4_fitness(name, paper, four_decimals):
    row = load_paper_table4()[name]
    value = fitness(row.metrics, load_targets())
    assert round(value, 2) == row.fitness == paper
    assert value == pytest.approx(four_decimals, abs=1e-4)


def test_table4_terms_sifoflc():
    # per-term ln values from control_algorithms.md §5, tolerance 1e-4
    terms = fitness_terms(load_paper_table4()["SIFOFLC"].metrics, load_targets())
    expected = (0.9163, 0.8109, 0.4055, 0.9670, 1.3717, 0.6901, 0.4305, 1.2361)
    assert tuple(terms) == NAMES
    np.testing.assert_allclose(list(terms.values()), expected, atol=1e-4)


def test_fitness_properties():
    targets = load_targets()
    zero = Metrics(dict.fromkeys(NAMES, 0))
    assert fitness(zero, targets) == 0.0
    on_target = targets
    assert fitness(on_target, targets) == pytest.approx(len(NAMES) * math.log(2.0))
    worse = on_target.replace(psi_itae=on_target["psi_itae"] * 3)
    assert fitness(worse, targets) > fitness(on_target, targets)


def test_metrics_validation():
    with pytest.raises(MetricsError, match=r"q_ts = -1\.0: expected a finite number >= 0"):
        _metrics(0, 0, 0, 0, -1.0, 0, 0, 0)
    with pytest.raises(MetricsError, match="z_itae = nan"):
        _metrics(0, 0, 0, 0, 0, 0, float("nan"), 0)
    with pytest.raises(MetricsError, match="p_vibration = '3': expected a number"):
        _metrics("3", 0, 0, 0, 0, 0, 0, 0)
    with pytest.raises(MetricsError, match=r"target r_ts = 0\.0: expected a value > 0"):
        fitness(load_targets(), _metrics(1, 1, 1, 1, 1, 0, 1, 1))
    unknown = r"missing \['psi_itae'\] / have unknown \['no_such_metric'\]"
    with pytest.raises(MetricsError, match=unknown):
        Metrics({**dict.fromkeys(NAMES[:-1], 1.0), "no_such_metric": 1.0})


def _record(options: ScoringOptions | None = None):
    p = 1.0 - np.exp(-0.2 * T) * np.cos(T)
    q = 0.1 * np.exp(-0.5 * T) * np.sin(2.0 * T)
    r = np.full_like(T, 0.3)
    e_z = np.exp(-T / 2.0)
    e_psi = 0.01 * np.exp(-T / 2.0)
    return (T, p, q, r, e_z, e_psi), compute_report(T, p, q, r, e_z, e_psi, options)


def test_compute_metrics_matches_the_metric_functions():
    (t, p, q, r, e_z, e_psi), report = _record()
    m = report.metrics
    assert m == compute_metrics(t, p, q, r, e_z, e_psi)
    assert (m["p_vibration"], m["q_vibration"], m["r_vibration"]) == (4.0, 3.0, 0.0)
    assert m["p_ts"] == pytest.approx(13.334, abs=1e-3)
    assert m["q_ts"] == pytest.approx(5.916, abs=1e-3)
    assert m["r_ts"] == 0.0
    assert m["z_itae"] == pytest.approx(3.999992, abs=1e-6)
    assert m["psi_itae"] == pytest.approx(0.01 * 3.999992, abs=1e-8)
    assert report.unsettled == ()


def test_compute_metrics_options():
    opt = ScoringOptions(
        t0=2.0, oscillation_mode="half_crossings", yaw_itae_unit="deg", itae_horizon=20.0
    )
    (t, p, _, _, e_z, e_psi), report = _record(opt)
    m = report.metrics
    assert m["p_vibration"] == oscillation_count(t, p, t0=2.0, mode="half_crossings")
    assert m["p_ts"] == settling_time(t, p, t0=2.0).time
    assert m["z_itae"] == pytest.approx(itae(t, e_z, t0=2.0, t_end=22.0))
    assert m["psi_itae"] == pytest.approx(itae(t, np.degrees(e_psi), t0=2.0, t_end=22.0))
    long = compute_metrics(*_record()[0], ScoringOptions(itae_horizon=500.0))
    # horizon capped at the record
    assert long["z_itae"] == compute_metrics(*_record()[0])["z_itae"]


def test_compute_report_flags_unsettled_rates():
    (t, p, q, _, e_z, e_psi), _ = _record()
    report = compute_report(t, p, q, t.copy(), e_z, e_psi)
    assert report.unsettled == ("r",)
    assert report.metrics["r_ts"] == pytest.approx(60.0)


def test_compute_metrics_rejects_bad_signals():
    (t, p, q, r, e_z, e_psi), _ = _record()
    bad = e_z.copy()
    bad[10] = np.nan
    with pytest.raises(SignalError, match="e is not finite at sample 10"):
        compute_metrics(t, p, q, r, bad, e_psi)
    with pytest.raises(SignalError, match="t has 6001 samples but x has 3"):
        compute_metrics(t, p, q[:3], r, e_z, e_psi)
    with pytest.raises(SignalError, match=r"steady window 10\.0 s is longer"):
        compute_metrics(t[:500], p[:500], q[:500], r[:500], e_z[:500], e_psi[:500])


def test_options_defaults_and_validation():
    opt = ScoringOptions()
    assert (opt.t0, opt.steady_window, opt.band_fraction, opt.band_floor) == (0.0, 10.0, 0.05, 1e-6)
    assert (opt.band_basis, opt.oscillation_mode, opt.yaw_itae_unit) == ("max", "crossings", "rad")
    assert opt.window_end() is None
    assert ScoringOptions(t_end=100.0).window_end() == 100.0
    assert config_from_mapping(ScoringOptions, {"steady_window": 5}).steady_window == 5.0
    with pytest.raises(ConfigError, match=r"band_fraction = 0\.9 is outside"):
        ScoringOptions(band_fraction=0.9)
    with pytest.raises(ConfigError, match="oscillation_mode = 'no_such_mode' is not one of"):
        ScoringOptions(oscillation_mode="no_such_mode")
    with pytest.raises(ConfigError, match="yaw_itae_unit = 'no_such_unit' is not one of"):
        ScoringOptions(yaw_itae_unit="no_such_unit")
    with pytest.raises(ConfigError, match="leaves less than steady_window"):
        ScoringOptions(t0=50.0, t_end=55.0)


@pytest.mark.parametrize(
    ("angle", "wrapped"),
    [(0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi), (-0.5, -0.5)],
)
def test_wrap_angle(angle, wrapped):
    assert float(wrap_angle(angle)) == pytest.approx(wrapped, abs=1e-12)


def test_yaw_error_on_a_720_degree_ramp():
    ref = np.deg2rad(720.0) * T / 60.0  # 0 -> 720 deg, unwrapped
    lag = 0.1 + 0.05 * np.sin(T)
    measured = wrap_angle(ref - lag)  # a wrapped heading sensor
    for method in ("unwrap", "wrap"):
        err = yaw_error(ref, measured, method=method)
        np.testing.assert_allclose(err, lag, atol=1e-12)
        assert np.max(np.abs(np.diff(err))) < 0.01  # no 2 pi jumps
    np.testing.assert_allclose(yaw_error(wrap_angle(ref), measured), lag, atol=1e-12)
    big_lag = np.linspace(0.0, 4.0, T.size)  # falls more than half a turn behind
    unwrapped = yaw_error(ref, wrap_angle(ref - big_lag))
    np.testing.assert_allclose(unwrapped, big_lag, atol=1e-9)
    wrapped = yaw_error(ref, wrap_angle(ref - big_lag), method="wrap")
    assert np.max(np.abs(np.diff(wrapped))) > 6.0  # the pointwise wrap jumps by 2 pi


def test_yaw_error_initial_offset_of_whole_turns_is_removed():
    psi = np.linspace(0.0, 1.0, 50)
    np.testing.assert_allclose(yaw_error(psi + 0.2, psi + 2 * np.pi), 0.2, atol=1e-12)


def test_yaw_error_rejects_bad_input():
    with pytest.raises(SignalError, match="must be 1-D of equal length"):
        yaw_error(np.zeros(3), np.zeros(4))
    with pytest.raises(SignalError, match="yaw error method 'no_such_method' is not one of"):
        yaw_error(np.zeros(3), np.zeros(3), method="no_such_method")


TARGETS_OK = """
source: test
targets:
  p_vibration: {value: 6, unit: "1"}
  q_vibration: {value: 4, unit: "1"}
  r_vibration: {value: 2, unit: "1"}
  p_ts: {value: 5, unit: s}
  q_ts: {value: 5, unit: s}
  r_ts: {value: 5, unit: s}
  z_itae: {value: 5, unit: "m*s^2"}
  psi_itae: {value: 5, unit: "rad*s^2"}
"""


@pytest.mark.parametrize(
    ("text", "match"),
    [
        pytest.param(TARGETS_OK.replace("source: test", ""), "'source:' string", id="no-source"),
        pytest.param(TARGETS_OK.replace("  r_ts: {value: 5, unit: s}\n", ""), "missing", id="miss"),
        pytest.param(
            TARGETS_OK.replace("value: 4,", "value: 0,"), "q_vibration' must be > 0", id="0"
        ),
        pytest.param(TARGETS_OK.replace("value: 2,", "value: -2,"), "r_vibration = -2", id="neg"),
        pytest.param(TARGETS_OK.replace('unit: "m*s^2"', "unit: m"), "has unit 'm'", id="unit"),
        pytest.param(TARGETS_OK.replace("{value: 5, unit: s}", "5", 1), "p_ts' must be", id="bare"),
        pytest.param("source: x\ntargets: [1, 2]\n", "'targets' must be a mapping", id="list"),
        pytest.param("targets: {a: [\n", "malformed YAML", id="yaml"),
    ],
)
def test_load_targets_errors(tmp_path, text, match):
    path = tmp_path / "targets.yaml"
    path.write_text(text)
    with pytest.raises(ScoringFileError, match=match) as info:
        load_targets(path)
    assert str(path) in str(info.value)


def test_load_targets_from_a_file_and_missing_file(tmp_path):
    path = tmp_path / "targets.yaml"
    path.write_text(TARGETS_OK + "  extra: {value: 1, unit: s}\n")  # not in the set: ignored
    assert load_targets(path) == load_targets()
    with pytest.raises(ScoringFileError, match=r"no_such_file\.yaml: cannot read"):
        load_targets(tmp_path / "no_such_file.yaml")


def test_load_table4_errors(tmp_path):
    path = tmp_path / "t4.yaml"
    path.write_text("source: x\ncontrollers: {}\n")
    with pytest.raises(ScoringFileError, match="non-empty 'controllers:'"):
        load_paper_table4(path)
    path.write_text("source: x\ncontrollers: {A: {fitness: 1.0, metrics: {p_ts: 1}}}\n")
    with pytest.raises(ScoringFileError, match=r"'controllers\.A\.metrics' is missing"):
        load_paper_table4(path)
    path.write_text("source: x\ncontrollers: {A: {fitness: high}}\n")
    with pytest.raises(ScoringFileError, match=r"'controllers\.A\.fitness' must be a number"):
        load_paper_table4(path)
