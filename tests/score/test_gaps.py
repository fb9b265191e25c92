"""Bags that lack ticks: found with or without the recorder's metadata, refused by score/tune."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from mission_bags import TICK_NS

from auv_bag import BagWriter, open_bag
from auv_contract.convert import odometry_ned_bytes
from auv_contract.interface import ODOM_NED
from auv_score.bagdata import Gap, find_gaps, load_run
from tuner import cli
from tuner.search.evaluate import EvaluationOptions, _check_run

TICKS = 401  # the 20 s mission, ticks 0 .. 400


def write_odometry(
    path: Path, rec, *, drop: range | None = None, expected: dict[str, str] | None = None
) -> Path:
    """The mission's odometry, without the ticks in ``drop``, optionally with the recorder's
    ``auv_bag/expected`` record."""
    with BagWriter(path) as writer:
        writer.add_topic("/odom_ned", ODOM_NED.msg_type, ODOM_NED.qos)
        for k, state in enumerate(rec.state):
            if drop is None or k not in drop:
                writer.write("/odom_ned", k * TICK_NS, odometry_ned_bytes(state, k * TICK_NS))
        if expected is not None:
            writer.add_metadata("auv_bag/expected", expected)
    return path


def _expected(end_tick: int = TICKS - 1) -> dict[str, str]:
    return {"tick_ns": str(TICK_NS), "start_ns": "0", "end_ns": str(end_tick * TICK_NS),
            "source": "sim/status (finished)", "/odom_ned": str(end_tick + 1)}  # fmt: skip


def test_a_complete_bag_has_no_gaps(tmp_path, mission):
    path = write_odometry(tmp_path / "full.mcap", mission, expected=_expected())
    assert open_bag(path).metadata_record("auv_bag/expected") == _expected()
    assert load_run(path, reference_topic=None, fins_topic=None).gaps == ()


@pytest.mark.parametrize("with_metadata", [True, False])
def test_a_gap_in_the_middle_is_found_with_or_without_the_metadata(
    tmp_path,
    mission,
    with_metadata,
):
    path = write_odometry(
        tmp_path / "gap.mcap",
        mission,
        drop=range(120, 200),
        expected=_expected() if with_metadata else None,
    )
    run = load_run(path, reference_topic=None, fins_topic=None)
    assert run.gaps == (Gap("/odom_ned", 6.0, 9.95, 80),)
    assert str(run.gaps[0]) == "/odom_ned missing 6.00 .. 9.95 s (80 ticks)"


def test_a_lost_tail_or_head_needs_the_metadata(tmp_path, mission):
    path = write_odometry(tmp_path / "tail.mcap", mission, drop=range(300, TICKS),
                          expected=_expected())  # fmt: skip
    assert load_run(path, reference_topic=None, fins_topic=None).gaps == (
        Gap("/odom_ned", 15.0, 20.0, 101),
    )
    stamps = np.arange(10, 50, dtype=np.int64) * TICK_NS
    assert find_gaps(stamps, "/x", tick_ns=TICK_NS, start_ns=0, end_ns=49 * TICK_NS) == (
        Gap("/x", 0.0, 0.45, 10),
    )
    assert find_gaps(stamps, "/x") == ()  # evenly spaced: nothing to see without the metadata


def test_score_prints_the_gap_and_exits_non_zero_unless_allowed(tmp_path, mission, capsys):
    path = write_odometry(tmp_path / "gap.mcap", mission, drop=range(120, 200),
                          expected=_expected())  # fmt: skip
    args = ["score", str(path), "--no-reference-topic"]
    assert cli.main(args) == 2
    out = capsys.readouterr()
    assert "gap: /odom_ned missing 6.00 .. 9.95 s (80 ticks)" in out.out
    assert "--allow-gaps" in out.err
    assert cli.main([*args, "--allow-gaps"]) == 0
    capsys.readouterr()
    assert cli.main([*args, "--json", "--allow-gaps"]) == 0
    row = json.loads(capsys.readouterr().out)[0]
    assert row["gaps"] == [{"topic": "/odom_ned", "start_s": 6.0, "end_s": 9.95, "ticks": 80}]


def test_the_tuner_fails_a_run_with_gaps(tmp_path, mission):
    path = write_odometry(tmp_path / "gap.mcap", mission, drop=range(120, 200),
                          expected=_expected())  # fmt: skip
    run = load_run(path, reference_topic=None, fins_topic=None)
    run.depth_ref[:] = run.state[:, 2]  # no divergence: only the gap counts
    status, message = _check_run(run, EvaluationOptions(end_time=20.0))
    assert status == "failed"
    assert message == "bag has gaps: /odom_ned missing 6.00 .. 9.95 s (80 ticks)"
