"""The metric set as data (auv_score.metric_set): a new metric needs no paper value."""

from __future__ import annotations

import math
import shutil
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest

from auv_score import (
    Metrics,
    ScoringFileError,
    ScoringOptions,
    compute_report,
    default_metric_set,
    fitness,
    load_metric_set,
    load_paper_table4,
    load_targets,
    settling_time,
)

DATA = Path(str(files("auv_score") / "data"))
NEW_METRIC = """  - name: z_ts
    paper: false
    unit: s
    kind: settling_time
    signal: e_z
    target: {value: 20, source: "test: a settling time of the depth error"}
    definition: tests/score/test_metric_set.py
"""


def copied_set(tmp_path: Path, extra: str = NEW_METRIC, edit=lambda text: text) -> Path:
    """A copy of the packaged metric file (and its Table A2 file) with ``extra`` appended."""
    shutil.copy(DATA / "table_a2_targets.yaml", tmp_path / "table_a2_targets.yaml")
    path = tmp_path / "metrics.yaml"
    path.write_text(edit((DATA / "metrics.yaml").read_text()) + extra)
    return path


def _record():
    t = np.linspace(0.0, 60.0, 6001)
    p = 1.0 - np.exp(-0.2 * t) * np.cos(t)
    q = 0.1 * np.exp(-0.5 * t) * np.sin(2.0 * t)
    r = np.full_like(t, 0.3)
    e_z = np.exp(-t / 2.0) * np.cos(t)
    return t, p, q, r, e_z, 0.01 * np.exp(-t / 2.0)


def test_the_packaged_set_is_the_papers_eq12():
    ms = default_metric_set()
    assert ms.names == ms.paper_names  # every packaged metric is one of the paper's terms
    assert load_metric_set() is ms and ms.targets() == load_targets()
    assert set(load_paper_table4()["SIFOFLC"].metrics) == set(ms.names)
    assert ms.version == load_metric_set(DATA / "metrics.yaml").version  # content, not path


def test_a_new_metric_flows_through_scoring_without_a_paper_value(tmp_path: Path):
    path = copied_set(tmp_path)
    ms = load_metric_set(path)
    base = default_metric_set()
    assert ms.names == (*base.names, "z_ts") and ms.paper_names == base.names
    assert ms.version != base.version and ms.version.startswith(f"m{len(ms.names)}-")
    signals = _record()
    report = compute_report(*signals, ScoringOptions(metric_file=str(path)))
    m = report.metrics
    assert m.metric_set.names == ms.names
    assert m["z_ts"] == settling_time(signals[0], signals[4]).time > 0.0
    plain = compute_report(*signals).metrics
    assert {k: m[k] for k in plain} == dict(plain)  # the paper's terms are unchanged
    targets = load_targets(metric_set=ms)
    assert targets["z_ts"] == 20.0
    assert fitness(m, targets) == pytest.approx(
        fitness(plain, load_targets()) + math.log1p(m["z_ts"] / 20.0), rel=1e-12
    )
    rows = load_paper_table4(metric_set=ms)  # Table 4 simply lacks the new metric
    for row in rows.values():
        assert "z_ts" not in row.metrics
        assert round(fitness(row.metrics, targets), 2) == row.fitness


def test_a_summary_carries_the_new_metric(tmp_path: Path):
    from auv_score.summary import summarize
    from tuner.mission import MissionSpec, run_mission

    path = copied_set(tmp_path)
    run = run_mission(MissionSpec(end_time=30.0)).to_run()
    summary = summarize(run, options=ScoringOptions(metric_file=str(path)))
    ms = load_metric_set(path)
    assert tuple(summary.metrics) == ms.names
    assert summary.fitness == fitness(Metrics(summary.metrics, ms), ms.targets())
    assert summary.fitness > summarize(run).fitness  # one more positive term


def test_the_version_follows_the_content(tmp_path: Path):
    a = load_metric_set(copied_set(tmp_path))
    b = load_metric_set(copied_set(tmp_path, NEW_METRIC.replace("value: 20", "value: 25")))
    c = load_metric_set(copied_set(tmp_path, NEW_METRIC.replace("tests/score", "elsewhere")))
    assert a.version != b.version  # a target is part of the set
    assert a.version == c.version  # a definition reference is documentation only


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (NEW_METRIC.replace("settling_time", "no_such_kind"),
         "'metrics.z_ts.kind' 'no_such_kind' is not one of"),
        (NEW_METRIC.replace("e_z", "no_such_signal"),
         "'metrics.z_ts.signal' 'no_such_signal' is not one of"),
        (NEW_METRIC.replace("unit: s", "unit: m"), "'metrics.z_ts' has unit 'm', expected 's'"),
        (NEW_METRIC.replace("paper: false", "paper: true"), "paper metric: its target is in"),
        (NEW_METRIC.replace("    target: {value: 20, source: \"test: a settling time of the "
                            "depth error\"}\n", ""), r"'metrics.z_ts.target' must be \{value"),
        (NEW_METRIC.replace("value: 20", "value: 0"), r"'metrics.z_ts.target.z_ts' must be > 0"),
        (NEW_METRIC.replace("name: z_ts", "name: p_ts"), "metric 'p_ts' is listed twice"),
        (NEW_METRIC.replace("    paper: false\n", ""), "'metrics.z_ts.paper' must be true or"),
        (NEW_METRIC + "    no_such_key: 2\n", r"unknown keys \['no_such_key'\]"),
    ],
)  # fmt: skip
def test_metric_file_errors(tmp_path: Path, extra: str, match: str):
    path = copied_set(tmp_path, extra)
    with pytest.raises(ScoringFileError, match=match) as info:
        load_metric_set(path)
    assert str(path) in str(info.value)


def test_a_paper_metric_needs_its_table_a2_entry(tmp_path: Path):
    path = copied_set(tmp_path, "", edit=lambda t: t.replace("name: r_ts", "name: r_ts2"))
    with pytest.raises(ScoringFileError, match=r"table_a2_targets\.yaml: 'targets' is missing"):
        load_metric_set(path)
    (tmp_path / "table_a2_targets.yaml").unlink()
    with pytest.raises(ScoringFileError, match=r"table_a2_targets\.yaml: cannot read"):
        load_metric_set(path)


def test_a_duplicate_key_in_the_metric_file_is_refused(tmp_path: Path):
    path = copied_set(tmp_path, NEW_METRIC.replace("    unit: s\n", "    unit: s\n    unit: s\n"))
    with pytest.raises(ScoringFileError, match=r"metrics\.yaml: duplicate key 'unit'"):
        load_metric_set(path)
