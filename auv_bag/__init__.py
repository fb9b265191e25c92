"""rosbag2-compatible MCAP bags without rclpy: schema closure, writer, reader.

* :func:`message_definition` / :func:`type_hash`: the ``ros2msg`` schema text (as rosbag2 builds
  it) and the RIHS01 hash of an installed interface type.
* :class:`BagWriter`: CDR bytes in, a bag that ``ros2 bag``, rosbags, mcap-ros2 and Foxglove read
  (profile ``ros2``, QoS and hash per channel, v9 ``rosbag2`` metadata, optional directory layout),
  flushed every simulated second so a killed writer loses at most that.
* :func:`open_bag` / :class:`BagReader`: bare files and bag directories (MCAP, or rosbag2's
  sqlite3 storage), raw or decoded messages, per-topic :class:`MessageTable` s for columnar reads,
  chunk CRCs checked (a damaged chunk is a :class:`BagError` naming its log-time span), truncated
  files recovered by a forward scan (``truncated=True``).
* :func:`repair`: a killed writer's file rewritten, every readable message, into a finished file
  that any reader opens (``rosbags`` too), with a :class:`RepairReport` of what was lost.
"""

from __future__ import annotations

from auv_bag.columns import MessageTable
from auv_bag.errors import BagError, TruncatedBagWarning
from auv_bag.reader import BagMessage, BagReader, TopicInfo, open_bag
from auv_bag.recovery import RepairReport, repair
from auv_bag.schema import message_definition, type_hash
from auv_bag.writer import BagWriter, qos_profiles_yaml

__all__ = [
    "BagError",
    "BagMessage",
    "BagReader",
    "BagWriter",
    "MessageTable",
    "RepairReport",
    "TopicInfo",
    "TruncatedBagWarning",
    "message_definition",
    "open_bag",
    "qos_profiles_yaml",
    "repair",
    "type_hash",
]
