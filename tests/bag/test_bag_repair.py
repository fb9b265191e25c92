"""auv_bag.repair: a killed writer's bag (cut at any byte, or with a damaged chunk) rewritten
into a finished file that rosbags reads, with what was lost reported; the source untouched."""

from __future__ import annotations

import json
import struct
import warnings
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mission_bags import joint_bytes
from rosbags.highlevel import AnyReader

from auv_bag import BagError, BagWriter, TruncatedBagWarning, open_bag, repair
from auv_bag.chunks import read_chunk
from auv_contract.convert import odometry_ned_bytes
from auv_contract.interface import CLOCK, ODOM_NED, REFERENCE
from tuner import cli

TICK_NS = 50_000_000
TICKS = 200  # 10 s: ten flushed chunks


def _state(k: int) -> tuple[float, ...]:
    return (0.1 * k, 0.0, 0.02 * k, 0.0, 0.0, 0.001 * k, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("repair") / "run.mcap"
    with BagWriter(path, flush_every_ns=1_000_000_000) as w:
        for name, topic in (("/odom_ned", ODOM_NED), ("/guidance/reference", REFERENCE)):
            w.add_topic(name, topic.msg_type, topic.qos)
        w.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
        for k in range(TICKS):
            t = k * TICK_NS
            w.write("/odom_ned", t, odometry_ned_bytes(_state(k), t))
            w.write("/guidance/reference", t, joint_bytes(["depth", "yaw"], [0.1 * k, 0.0], t))
            w.write("/clock", t, b"\0\1\0\0" + struct.pack("<iI", *divmod(t, 1_000_000_000)))
        w.add_metadata("auv_bag/expected", {"tick_ns": str(TICK_NS), "/odom_ned": str(TICKS)})
    return path


def _rosbags(path: Path) -> list[tuple[str, int, bytes]]:
    with AnyReader([path]) as reader:
        out = [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]
        for c, _, raw in reader.messages(connections=[reader.connections[0]]):
            reader.deserialize(raw, c.msgtype)  # the schemas came along: it decodes
    return out


def _original(path: Path) -> list[tuple[str, int, bytes]]:
    return [(m.topic, m.log_time_ns, m.data) for m in open_bag(path).messages()]


def _complete_chunks(path: Path, size: int) -> int:
    """Messages of the chunks whose record lies wholly within the first ``size`` bytes."""
    with path.open("rb") as f:
        indexes = make_reader(f).get_summary().chunk_indexes
        channels = {1: "a", 2: "b", 3: "c"}
        return sum(
            len(read_chunk(f, path, i, channels))
            for i in indexes
            if i.chunk_start_offset + i.chunk_length <= size
        )


@pytest.mark.parametrize("fraction", [0.15, 0.5, 0.77, 0.93, 0.999])
def test_a_bag_cut_at_any_byte_is_repaired_into_one_rosbags_reads(tmp_path, bag, fraction):
    data = bag.read_bytes()
    cut = tmp_path / "cut.mcap"
    size = int(len(data) * fraction)
    cut.write_bytes(data[:size])
    before = cut.read_bytes()
    report = repair(cut, tmp_path / "fixed.mcap")
    assert cut.read_bytes() == before  # the source is never written
    original = _original(bag)
    kept = _complete_chunks(bag, size)
    assert kept > 0
    got = _rosbags(tmp_path / "fixed.mcap")
    assert got == original[:kept]  # every message of every complete chunk, bytes and times
    assert report.messages == kept and not report.finished
    assert report.last_log_time_ns == got[-1][1]
    assert report.lost and ("truncated chunk at byte" in report.lost[0] or "no footer" in
                            report.lost[0] or "inside a record" in report.lost[0])  # fmt: skip
    fixed = open_bag(tmp_path / "fixed.mcap")
    assert not fixed.truncated
    assert {t.name: t.offered_qos_profiles for t in fixed.topics} == {
        t.name: t.offered_qos_profiles for t in open_bag(bag).topics
    }  # channel metadata kept


def test_a_cut_inside_a_chunk_reports_its_log_time_span(tmp_path, bag):
    with bag.open("rb") as f:
        chunk = make_reader(f).get_summary().chunk_indexes[4]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(bag.read_bytes()[: chunk.chunk_start_offset + chunk.chunk_length // 2])
    report = repair(cut, tmp_path / "fixed.mcap")
    assert report.lost == (
        f"truncated chunk at byte {chunk.chunk_start_offset} (log time 4.000 .. 4.950 s): "
        "not readable",
    )
    assert report.last_log_time_ns == round(3.95e9)


def test_a_damaged_chunk_is_skipped_and_named_and_the_rest_recovered(tmp_path, bag):
    with bag.open("rb") as f:
        chunk = make_reader(f).get_summary().chunk_indexes[2]
    data = bytearray(bag.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length - 20] ^= 0xFF  # inside the zstd data
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(BagError, match="corrupt"):
        list(open_bag(bad).messages())  # the reader refuses it
    report = repair(bad, tmp_path / "fixed.mcap")
    assert report.finished and len(report.lost) == 1
    assert report.lost[0].startswith(
        f"damaged chunk at byte {chunk.chunk_start_offset} (log time 2.000 .. 2.950 s) skipped"
    )
    original = _original(bag)
    assert _rosbags(tmp_path / "fixed.mcap") == [m for m in original if not 2e9 <= m[1] < 3e9]


def test_a_finished_bag_is_copied_whole_with_its_metadata(tmp_path, bag):
    report = repair(bag, tmp_path / "copy.mcap")
    assert report.finished and report.lost == () and report.messages == 3 * TICKS
    copy = open_bag(tmp_path / "copy.mcap")
    assert copy.metadata_record("auv_bag/expected") == open_bag(bag).metadata_record(
        "auv_bag/expected"
    )
    assert _rosbags(tmp_path / "copy.mcap") == _original(bag)


def test_repair_never_overwrites(tmp_path, bag):
    target = tmp_path / "exists.mcap"
    target.write_bytes(b"keep")
    with pytest.raises(BagError, match="exists; repair never overwrites"):
        repair(bag, target)
    with pytest.raises(BagError, match="exists"):
        repair(bag, bag)
    assert target.read_bytes() == b"keep"
    with pytest.raises(BagError, match="not an MCAP file"):
        repair(target, tmp_path / "x.mcap")


def test_cli_bag_repair(tmp_path, bag, capsys):
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(bag.read_bytes()[: len(bag.read_bytes()) // 2])
    assert cli.main(["bag", "repair", str(cut), str(tmp_path / "fixed.mcap"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["messages"] > 0 and report["lost"]
    assert cli.main(["bag", "repair", str(cut), str(tmp_path / "fixed.mcap")]) == 2
    assert "exists" in capsys.readouterr().err
    with warnings.catch_warnings():
        warnings.simplefilter("error", TruncatedBagWarning)  # the repaired file is finished
        assert open_bag(tmp_path / "fixed.mcap").message_count == report["messages"]
