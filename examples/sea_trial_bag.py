"""Write a sea-trial-style bag with another tool: the ``rosbags`` writer, wall-clock stamps.

A vehicle's own logger writes what the vehicle saw and did, stamped on the wall clock, and no
``/clock``. This script makes such a bag from a recorded run of the project (any bag with
``/odom_ned``, ``/guidance/reference`` and the fin commands): those topics and ``/fins/state``,
every header stamp and log time moved onto ``--epoch`` (a whole number of seconds, so the 20 Hz
ticks stay multiples of the controllers' 50 ms period), written by ``rosbags.rosbag2.Writer``
as a rosbag2 directory (MCAP storage, metadata version 9; ``--storage sqlite3`` for ``.db3``),
each topic with the QoS offers of the run.

    python examples/sea_trial_bag.py RUN.mcap OUT_DIR [--epoch 1700000000] [--storage mcap]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from auv_bag import open_bag
from auv_bag.replay import restamp
from auv_contract.cdr import decode_time

TOPICS = (
    "/odom_ned",
    "/guidance/reference",
    "/fins/rudder_cmd",
    "/fins/stern_cmd",
    "/fins/state",
)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path, help="a recorded run (.mcap)")
    p.add_argument("out", type=Path, help="the new bag directory (must not exist)")
    p.add_argument("--epoch", type=int, default=1_700_000_000, help="first stamp [s]")
    p.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    args = p.parse_args()
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.metadata import parse_qos
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    source = open_bag(args.run)
    topics = {t.name: t for t in source.topics}
    shift = args.epoch * 1_000_000_000
    plugin = StoragePlugin.MCAP if args.storage == "mcap" else StoragePlugin.SQLITE3
    counts = dict.fromkeys(TOPICS, 0)
    with Writer(args.out, version=9, storage_plugin=plugin) as writer:
        conns = {  # each with the QoS offers the run recorded
            t: writer.add_connection(
                t, topics[t].msg_type, typestore=ts,
                offered_qos_profiles=parse_qos(topics[t].offered_qos_profiles),
            )
            for t in TOPICS
        }  # fmt: skip
        for topic, log_time, _, _, data in source.payloads(list(TOPICS)):
            stamp = decode_time(data)
            writer.write(conns[topic], log_time + shift, restamp(bytes(data), stamp + shift))
            counts[topic] += 1
    print(f"wrote {args.out} ({args.storage}, rosbags writer, stamps from {args.epoch} s):")
    for topic, n in counts.items():
        print(f"  {topic:22} {n}")


if __name__ == "__main__":
    main()
