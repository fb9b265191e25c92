"""The lockstep handshake bookkeeping and the run settings (pure)."""

from __future__ import annotations

import pytest

from auv_contract.convert import decode_fin_command, fin_command, fin_command_value, time_msg
from auv_contract.errors import ConfigError
from auv_sim_node.lockstep import UNKNOWN_NODE, Lockstep, realtime_verdict, source_matches
from auv_sim_node.run_config import SimRunConfig


def test_tick_waits_for_every_required_input():
    lock = Lockstep(SimRunConfig(tick_period=0.05))
    assert lock.required() == ("rudder", "stern")
    assert lock.offer("rudder", 0, 0.1) == "accepted"
    assert not lock.ready()
    assert lock.missing() == ("stern",)
    assert lock.offer("stern", 0, 0.2) == "accepted"
    assert lock.ready()
    assert lock.take() == {"rudder": 0.1, "stern": 0.2}
    assert lock.tick == 1
    assert lock.t_ns == 50_000_000


def test_stale_and_future_stamps_are_not_answers():
    lock = Lockstep(SimRunConfig(tick_period=0.05))
    lock.offer("rudder", 0, 0.0)
    lock.offer("stern", 0, 0.0)
    lock.take()
    assert lock.offer("rudder", 0, 9.0) == "stale"  # a duplicate of tick 0
    assert lock.offer("rudder", 100_000_000, 9.0) == "future"
    assert lock.protocol_errors == 1
    assert lock.missing() == ("rudder", "stern")
    assert lock.offer("rudder", 50_000_000, 1.0) == "accepted"
    assert lock.offer("rudder", 50_000_000, 2.0) == "stale"  # second answer of the same tick


def test_slower_controller_required_only_at_its_ticks():
    lock = Lockstep(SimRunConfig(tick_period=0.05, stern_period=0.1))
    seen = []
    for _ in range(4):
        seen.append(lock.required())
        for name in lock.required():
            lock.offer(name, lock.t_ns, 0.0)
        lock.take()
    assert seen == [("rudder", "stern"), ("rudder",), ("rudder", "stern"), ("rudder",)]


def test_not_waited_inputs_are_never_required():
    lock = Lockstep(SimRunConfig(wait_rudder=False, wait_stern=False))
    assert lock.required() == ()
    assert lock.ready()


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"stern_period": 0.07}, "stern_period = 0.07 s is not a whole multiple"),
        ({"tick_period": 2.0}, r"tick_period = 2.0 s is outside \[0.001, 1.0\]"),
        ({"time_mode": "fast"}, "time_mode = 'fast' is not one of: lockstep, paced, realtime"),
        ({"end_time": float("nan")}, "end_time = nan: expected a finite number"),
    ],
)
def test_bad_run_settings_are_refused(kw, match):
    with pytest.raises(ConfigError, match=match):
        SimRunConfig(**kw)


def test_paced_answers_take_any_stamp_and_holds_keep_the_last_command():
    lock = Lockstep(SimRunConfig(tick_period=0.05, stern_period=0.1))
    assert lock.required() == ("rudder", "stern")
    assert lock.offer_any("rudder", 0.1) == "accepted"
    assert lock.offer_any("rudder", 0.2) == "unexpected"  # one answer per tick
    assert not lock.ready()
    lock.hold_missing({"rudder": 0.0, "stern": -0.3})
    assert lock.ready() and lock.holds == 1
    assert lock.take() == {"rudder": 0.1, "stern": -0.3}
    assert lock.required() == ("rudder",)  # stern only every other tick
    assert lock.offer_any("stern", 0.5) == "unexpected"


def test_stale_answers_are_counted():
    lock = Lockstep(SimRunConfig(tick_period=0.05))
    lock.offer("rudder", 0, 0.0)
    assert lock.offer("rudder", 0, 1.0) == "stale"  # a second answer of the tick
    lock.offer("stern", 0, 0.0)
    lock.take()
    assert lock.offer("stern", 0, 0.0) == "stale"
    assert lock.stale == 2


@pytest.mark.parametrize(
    ("stamp_ticks", "verdict"),
    [(20, "accepted"), (16, "accepted"), (15, "stale"), (0, "stale"), (21, "future")],
)
def test_realtime_verdict_against_sim_time(stamp_ticks, verdict):
    tick = 50_000_000
    assert realtime_verdict(stamp_ticks * tick, 20 * tick, tick, 4) == verdict


def test_realtime_accepts_stamp_zero_only_within_the_age_of_the_run():
    tick = 50_000_000
    assert realtime_verdict(0, 4 * tick, tick, 4) == "accepted"
    assert realtime_verdict(0, 5 * tick, tick, 4) == "stale"


@pytest.mark.parametrize(
    ("source", "name", "namespace", "ok"),
    [
        ("heading_controller", "heading_controller", "/", True),
        ("heading_controller", "heading_controller", "/remus", True),
        ("heading_controller", "rogue", "/", False),
        ("/remus/heading_controller", "heading_controller", "/remus", True),
        ("/remus/heading_controller", "heading_controller", "/", False),
        ("/heading_controller", "heading_controller", "/", True),
        ("", "anyone", "/x", True),
        ("heading_controller", UNKNOWN_NODE, "/", False),
    ],
)
def test_source_matches_by_node_name(source, name, namespace, ok):
    assert source_matches(source, name, namespace) is ok


@pytest.mark.parametrize(
    ("names", "positions", "expected"),
    [
        (["rudder"], [0.1], (7, 0.1)),
        (["stern_plane", "rudder"], [0.2, 0.1], (7, 0.1)),
        ([], [], "empty"),
        (["rudder_typo"], [0.1], "joint"),
        ([], [0.1], "joint"),  # the contract names the joint
        (["rudder"], [0.1, 0.2], "length"),
        (["rudder", "stern_plane"], [0.1], "length"),
    ],
)
def test_fin_command_value_names_each_fault(names, positions, expected):
    assert fin_command_value(7, names, positions, "rudder") == expected


def test_decode_fin_command_refuses_bytes_that_are_not_cdr():
    from rclpy.serialization import serialize_message

    good = serialize_message(fin_command("rudder", 0.25, time_msg(50_000_000)))
    assert decode_fin_command(good, "rudder") == (50_000_000, 0.25)
    assert decode_fin_command(good[:10], "rudder") == "cdr"
    assert decode_fin_command(b"\x07\x07" + good[2:], "rudder") == "cdr"
