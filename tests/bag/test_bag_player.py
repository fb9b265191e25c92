"""The player's pure part: the play plan (QoS, skipped types, bad input), the events of a pass
(order, generated /clock), the pacer; and the replay's ticks of a bag written by rosbags."""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import pytest
from foreign_bags import EPOCH_NS, PING_DEF, foreign_log_times, write_foreign_bag

from auv_bag import BagError, BagWriter, open_bag
from auv_bag.player import (
    CLOCK_INDEX,
    DEFAULT_QOS,
    KEEP_ALL_DEPTH,
    Pacer,
    PlayOptions,
    parse_remap,
    plan_playback,
    play_events,
    recorded_qos,
)
from auv_bag.replay import replay_ticks, restamp
from auv_contract import convert
from auv_contract.cdr import decode_time, time_bytes
from auv_contract.interface import Qos

ROOT = Path(__file__).resolve().parents[2]


def _all_installed(_: str) -> bool:
    return True


def _installed(msg_type: str) -> bool:
    return not msg_type.startswith("acme_msgs/")


@pytest.fixture(scope="module")
def foreign(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    path = tmp_path_factory.mktemp("foreign") / "trial"
    return path, write_foreign_bag(path)


def test_recorded_qos_reads_names_numbers_and_disagreements():
    v9 = "- history: keep_last\n  depth: 5\n  reliability: best_effort\n  durability: volatile\n"
    assert recorded_qos(v9) == (Qos("best_effort", "volatile", 5), "recorded")
    v8 = "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n"
    assert recorded_qos(v8)[0] == Qos("reliable", "transient_local", 1)
    keep_all = "- history: keep_all\n  depth: 0\n  reliability: reliable\n  durability: volatile\n"
    assert recorded_qos(keep_all)[0].depth == KEEP_ALL_DEPTH
    two = v9 + "- history: keep_last\n  depth: 20\n  reliability: reliable\n"
    qos, note = recorded_qos(two)  # no durability in the second offer: the default
    assert qos == Qos("reliable", "volatile", 20) and "reliability" in note
    assert recorded_qos("") == (DEFAULT_QOS, "none recorded: default")
    assert recorded_qos("[]")[0] == DEFAULT_QOS


def test_plan_uses_the_recorded_qos_and_skips_types_not_installed(foreign):
    path, _ = foreign
    plan = plan_playback(open_bag(path), PlayOptions(), installed=_installed)
    by_name = {t.name: t for t in plan.topics}
    assert sorted(by_name) == ["/heartbeat", "/note", "/sonar/range"]
    assert by_name["/sonar/range"].qos == Qos("reliable", "volatile", 5)
    assert by_name["/heartbeat"].qos == Qos("best_effort", "volatile", 1)
    assert by_name["/note"].qos == Qos("reliable", "transient_local", 3)
    assert plan.skipped == (("/acme/ping", "acme_msgs/msg/Ping", "not installed"),)
    assert plan.start_ns == EPOCH_NS and plan.end_ns == foreign_log_times()[-1]


def test_events_are_every_message_in_log_time_order_with_the_clock(foreign):
    path, written = foreign
    reader = open_bag(path)
    plan = plan_playback(reader, PlayOptions(clock=0), installed=_installed)
    events = list(play_events(reader, plan))
    times = [t for t, _, _ in events]
    assert times == sorted(times)
    clock = [(t, bytes(d)) for t, i, d in events if i == CLOCK_INDEX]
    assert clock == [(t, time_bytes(t)) for t in foreign_log_times()]
    for topic in ("/sonar/range", "/note", "/heartbeat"):
        k = next(n for n, t in enumerate(plan.topics) if t.name == topic)
        assert [(t, bytes(d)) for t, i, d in events if i == k] == written[topic]


def test_clock_at_a_rate_steps_by_rate_over_hz_of_bag_time(foreign):
    path, _ = foreign
    reader = open_bag(path)
    plan = plan_playback(reader, PlayOptions(clock=10.0, rate=2.0), installed=_installed)
    ticks = [t for t, i, _ in play_events(reader, plan) if i == CLOCK_INDEX]
    assert ticks[0] == plan.start_ns
    assert {b - a for a, b in itertools.pairwise(ticks)} == {200_000_000}
    assert ticks[-1] >= plan.end_ns - 200_000_000


def test_start_offset_and_topics_select_the_messages(foreign):
    path, written = foreign
    reader = open_bag(path)
    opts = PlayOptions(start_offset=0.5, topics=("/sonar/range",))
    plan = plan_playback(reader, opts, installed=_installed)
    got = [(t, bytes(d)) for t, _, d in play_events(reader, plan)]
    assert got == [m for m in written["/sonar/range"] if m[0] >= EPOCH_NS + 500_000_000]


def test_remap_renames_a_topic(foreign):
    path, _ = foreign
    opts = PlayOptions(remaps=(parse_remap("sonar/range:=/vehicle/range"),))
    plan = plan_playback(open_bag(path), opts, installed=_installed)
    assert {t.name: t.out for t in plan.topics}["/sonar/range"] == "/vehicle/range"


@pytest.mark.parametrize(
    ("options", "match"),
    [
        (lambda: PlayOptions(topics=("/nope",)), "no topic '/nope'"),
        (lambda: PlayOptions(remaps=(("/nope", "/x"),)), "cannot remap '/nope'"),
        (
            lambda: PlayOptions(remaps=(("/note", "/x"), ("/sonar/range", "/x"))),
            "/sonar/range and /note would both be published on /x",
        ),
        (lambda: PlayOptions(remaps=(("/note", "/sonar/range"),)), "both be published"),
        (lambda: PlayOptions(start_offset=60.0), "past the bag's end"),
        (lambda: PlayOptions(rate=0.0), "rate = 0.0"),
        (lambda: PlayOptions(rate=-1.0), "rate = -1.0"),
        (lambda: PlayOptions(read_ahead=0), "read-ahead = 0"),
        (lambda: PlayOptions(remaps=(parse_remap("a:=b"), parse_remap("a:=c"))), "twice"),
    ],
)
def test_bad_options_are_bag_errors(foreign, options, match):
    path, _ = foreign
    with pytest.raises(BagError, match=match):
        plan_playback(open_bag(path), options(), installed=_installed)


def test_a_remap_is_old_then_new():
    assert parse_remap("odom:=/a/odom") == ("/odom", "/a/odom")
    for bad in ("odom", ":=x", "a:=", "a:=b:=c"):
        with pytest.raises(BagError, match="OLD:=NEW"):
            parse_remap(bad)


def _own_bag(path: Path, *, clock: bool) -> Path:
    with BagWriter(path) as w:
        w.add_topic("/fins/state", "sensor_msgs/msg/JointState")
        if clock:
            w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        for t in range(0, 250_000_000, 50_000_000):
            w.write("/fins/state", t, convert.fin_state_bytes(0.0, 0.0, t))
            if clock:
                w.write("/clock", t, time_bytes(t))
    return path


def test_a_generated_clock_may_not_double_the_bags_own(tmp_path):
    reader = open_bag(_own_bag(tmp_path / "a.mcap", clock=True))
    with pytest.raises(BagError, match="--clock would publish a second one"):
        plan_playback(reader, PlayOptions(clock=0), installed=_all_installed)
    plan = plan_playback(reader, PlayOptions(), installed=_all_installed)  # its own: fine
    assert [t.out for t in plan.topics] == ["/fins/state", "/clock"]


def test_nothing_installed_is_an_error(foreign):
    path, _ = foreign
    with pytest.raises(BagError, match="nothing to play"):
        plan_playback(open_bag(path), PlayOptions(), installed=lambda _: False)


def _layout_bag(path: Path) -> Path:
    """A bag whose std_msgs/msg/String has another layout than the installed one."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(
            "/note", "std_msgs/msg/String", msgdef="int32 data\n", rihs01="RIHS01_" + "1" * 64
        )
        writer.write(conn, EPOCH_NS, b"\x00\x01\x00\x00\x07\x00\x00\x00")
        ok = writer.add_connection("/ping", "acme_msgs/msg/Ping", msgdef=PING_DEF,
                                   rihs01="RIHS01_" + "0" * 64)  # fmt: skip
        writer.write(ok, EPOCH_NS, b"\x00\x01\x00\x00\x01\x00\x00\x00\x01\x00\x00\x00\x00")
    return path


def test_a_recorded_layout_unlike_the_installed_type_is_an_error(tmp_path):
    reader = open_bag(_layout_bag(tmp_path / "old"))
    with pytest.raises(BagError, match="/note is std_msgs/msg/String with a field layout"):
        plan_playback(reader, PlayOptions(), installed=_installed)


def test_the_pacer_holds_bag_time_while_paused():
    p = Pacer(2.0, 1_000_000_000, now=100.0)
    assert p.due(3_000_000_000) == pytest.approx(101.0)
    assert p.pause(100.5) and not p.pause(100.6)
    assert p.bag_time(107.0) == 2_000_000_000
    assert p.resume(110.5) and not p.resume(111.0)
    assert p.due(3_000_000_000) == pytest.approx(111.0)
    p.restart(0, 200.0)
    assert p.due(1_000_000_000) == pytest.approx(200.5)


def test_a_sqlite3_bag_of_rosbags_plays_in_order(tmp_path):
    written = write_foreign_bag(tmp_path / "db", storage="sqlite3")
    reader = open_bag(tmp_path / "db")
    plan = plan_playback(reader, PlayOptions(topics=("/sonar/range",)), installed=_installed)
    assert [(t, bytes(d)) for t, _, d in play_events(reader, plan)] == written["/sonar/range"]


def test_restamp_sets_the_header_stamp():
    data = convert.reference_bytes(1.0, 2.0, 0.1, 0.2, 50_000_000)
    moved = restamp(data, 1_700_000_000_150_000_000)
    assert decode_time(moved) == 1_700_000_000_150_000_000
    assert moved[12:] == data[12:]


def test_replay_ticks_hold_references_at_another_rate(tmp_path):
    path = tmp_path / "slow_refs.mcap"
    with BagWriter(path) as w:
        w.add_topic("/odom_ned", "nav_msgs/msg/Odometry")
        w.add_topic("/guidance/reference", "sensor_msgs/msg/JointState")
        for k in range(6):
            t = k * 50_000_000
            ned = convert.odometry_pair_bytes((0.0,) * 12, t)[0]
            w.write("/odom_ned", t, ned)
            if k % 3 == 0:
                w.write("/guidance/reference", t, convert.reference_bytes(k, 0.0, 0.0, 0.0, t))
    ticks = replay_ticks(open_bag(path))
    assert [t.stamp_ns for t in ticks] == [k * 50_000_000 for k in range(6)]
    assert [t.restamped for t in ticks] == [False, True, True, False, True, True]
    assert [decode_time(t.references[0]) for t in ticks] == [t.stamp_ns for t in ticks]
    assert [convert.decode_reference(t.references[0])[1]["depth"][0] for t in ticks] == [
        0.0, 0.0, 0.0, 3.0, 3.0, 3.0,
    ]  # fmt: skip
    assert all(t.required == {"rudder", "stern"} for t in ticks)  # no recorded commands


def test_replay_of_a_bag_without_odometry_names_its_topics(foreign):
    path, _ = foreign
    with pytest.raises(BagError, match="no /odom_ned messages to replay"):
        replay_ticks(open_bag(path))


def _play(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "auv_bag.ros.player_node", *args],
        capture_output=True, text=True, timeout=60, cwd=ROOT,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--topics", "/nope"], "no topic '/nope' in the bag"),
        (["--remap", "/note:=/x", "/sonar/range:=/x"], "remaps collide"),
        (["--remap", "/note:=/sonar/range"], "would both be published on /sonar/range"),
        (["--rate", "0"], "argument -r/--rate: '0' must be > 0"),
        (["--rate", "-2"], "must be > 0"),
        (["--remap", "oops"], "expected OLD:=NEW"),
    ],
)
def test_bad_play_input_is_one_error_line(foreign, args, match):
    path, _ = foreign
    res = _play(str(path), *args)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert lines[0].startswith("error: ") and match in lines[0]


def test_a_bag_of_an_unknown_type_layout_is_one_error_line(tmp_path):
    for bag, match in (
        (_layout_bag(tmp_path / "old"), "with a field layout that differs"),
        (tmp_path / "nope.mcap", "no such bag file or directory"),
    ):
        res = _play(str(bag))
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1, res.stderr
        assert lines[0].startswith("error: ") and match in lines[0]
    (tmp_path / "junk.mcap").write_bytes(b"not a bag at all")
    res = _play(str(tmp_path / "junk.mcap"))
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1, res.stderr
