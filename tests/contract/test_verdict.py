"""The run's verdict carried with its bag: records, the launcher's file, which one counts."""

from __future__ import annotations

import pytest

from auv_contract.verdict import (
    Verdict,
    VerdictError,
    combine,
    read_sidecar,
    sidecar_path,
    write_sidecar,
)

FINISHED = Verdict("finished", "finished at t = 300.000 s", 300.0, "recorder: sim/status")
FAULT = Verdict("fault", "timeout: no recorder/ack for tick 123", 6.15, "recorder: sim/status")
STOPPED = Verdict("stopped", "the recorder finished the bag at t = 6.150 s", 6.15, "recorder")
LAUNCHER_FAULT = Verdict("fault", "end node 'auv_sim' reported a fault (exit 3)", None, "launcher")


def test_a_record_round_trips_and_a_bad_one_is_named():
    assert Verdict.from_mapping(FAULT.as_record(), where="r") == FAULT
    assert Verdict.from_mapping(LAUNCHER_FAULT.as_dict(), where="r") == LAUNCHER_FAULT
    with pytest.raises(VerdictError, match=r"bag\.mcap: auv_bag/verdict: not a verdict"):
        Verdict.from_mapping({"state": "fault"}, where="bag.mcap: auv_bag/verdict")
    with pytest.raises(VerdictError, match="verdict state 'fine'"):
        Verdict("fine", "", None, "x")
    assert str(FAULT) == (
        "fault at t = 6.150 s: timeout: no recorder/ack for tick 123 (recorder: sim/status)"
    )


def test_the_launchers_file_sits_beside_the_bag(tmp_path):
    bag = tmp_path / "spiral_dive.mcap"
    assert read_sidecar(bag) is None
    assert write_sidecar(bag, LAUNCHER_FAULT) == sidecar_path(bag)
    assert sidecar_path(bag).name == "spiral_dive.mcap.verdict.json"
    assert read_sidecar(bag) == LAUNCHER_FAULT
    sidecar_path(bag).write_bytes(b"\xff\x00 not json")
    with pytest.raises(VerdictError, match="not a verdict file"):
        read_sidecar(bag)


def test_what_is_not_finished_wins_and_two_such_are_merged():
    assert combine(None, None) is None
    assert combine(FINISHED, None) is FINISHED
    assert combine(None, LAUNCHER_FAULT) is LAUNCHER_FAULT
    assert combine(FINISHED, LAUNCHER_FAULT) is LAUNCHER_FAULT  # the launcher saw more
    assert combine(FAULT, FINISHED) is FAULT
    merged = combine(STOPPED, LAUNCHER_FAULT)  # the recorder missed the fault, the launcher not
    assert merged is not None and merged.state == "fault" and merged.t == 6.15
    assert "the recorder finished the bag" in merged.reason and "launcher: end node" in (
        merged.reason
    )
    assert combine(FAULT, LAUNCHER_FAULT).reason.startswith("timeout: no recorder/ack")
