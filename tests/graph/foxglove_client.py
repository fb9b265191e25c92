"""A minimal client of the Foxglove WebSocket protocol (``foxglove.websocket.v1``), for tests.

Built on the ``websockets`` library, independent of the Foxglove SDK that serves: it reads the
``serverInfo`` and ``advertise`` JSON messages, subscribes by topic, and collects the binary
``messageData`` frames (opcode 0x01, uint32 subscription id, uint64 log time, payload) and ``time``
frames (opcode 0x02, uint64 time). :func:`protobuf_fields` decodes the protobuf wire format far
enough to read the Foxglove schemas back.
"""

from __future__ import annotations

import json
import struct
import threading
import time
from collections import defaultdict
from collections.abc import Callable
from typing import Any

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA, TIME = 0x01, 0x02


class FoxgloveClient:
    """Connects, records what the server says, subscribes on request (a reader thread)."""

    def __init__(self, url: str, *, timeout: float = 10.0) -> None:
        self.ws = connect(url, subprotocols=[SUBPROTOCOL], open_timeout=timeout, max_size=None)
        self.ws.__enter__()  # the context-manager form (websockets >= 17.1); closed by close()
        self.server_info: dict[str, Any] | None = None
        self.channels: dict[int, dict[str, Any]] = {}
        """Advertised channels by id (``topic``, ``encoding``, ``schemaName``, ``schema``, ...)."""
        self.messages: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
        """(log time [ns], payload) per subscribed topic, in arrival order."""
        self.arrivals: dict[str, list[float]] = defaultdict(list)
        """Wall time [s, monotonic] of each message per topic."""
        self.times: list[int] = []
        self._topic_of_sub: dict[int, str] = {}
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    @property
    def subprotocol(self) -> str | None:
        return self.ws.subprotocol

    def _read(self) -> None:
        try:
            for frame in self.ws:
                if isinstance(frame, str):
                    self._text(json.loads(frame))
                elif frame and frame[0] == MESSAGE_DATA:
                    sub, log_time = struct.unpack_from("<IQ", frame, 1)
                    topic = self._topic_of_sub.get(sub, f"?{sub}")
                    with self._lock:
                        self.messages[topic].append((log_time, bytes(frame[13:])))
                        self.arrivals[topic].append(time.monotonic())
                elif frame and frame[0] == TIME:
                    self.times.append(struct.unpack_from("<Q", frame, 1)[0])
        except ConnectionClosed:
            pass

    def _text(self, msg: dict[str, Any]) -> None:
        op = msg.get("op")
        if op == "serverInfo":
            self.server_info = msg
        elif op == "advertise":
            with self._lock:
                for ch in msg["channels"]:
                    self.channels[ch["id"]] = ch

    def channel(self, topic: str) -> dict[str, Any] | None:
        """The advertised channel of ``topic``, if any."""
        with self._lock:
            return next((c for c in self.channels.values() if c["topic"] == topic), None)

    def subscribe(self, topics: list[str]) -> None:
        """Subscribe to each topic (all must be advertised), one subscription id per topic."""
        subs = []
        for topic in topics:
            ch = self.channel(topic)
            assert ch is not None, f"{topic} not advertised"
            sub_id = len(self._topic_of_sub) + 1
            self._topic_of_sub[sub_id] = topic
            subs.append({"id": sub_id, "channelId": ch["id"]})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def received(self, topic: str) -> list[tuple[int, bytes]]:
        with self._lock:
            return list(self.messages.get(topic, []))

    def close(self) -> None:
        self.ws.close()
        self._reader.join(timeout=5.0)


def connect_when_up(
    url: str, alive: Callable[[], bool], *, timeout: float = 60.0, channels: int = 0
) -> FoxgloveClient | None:
    """A client of the server at ``url`` once it answers (``None`` if ``alive()`` turns false or
    ``timeout`` [s] passes first), after it has advertised ``channels`` channels."""
    deadline = time.monotonic() + timeout
    client = None
    while client is None and alive() and time.monotonic() < deadline:
        try:
            client = FoxgloveClient(url, timeout=1.0)
        except OSError:
            time.sleep(0.02)
    while client is not None and len(client.channels) < channels:
        time.sleep(0.005)
    return client


def frame_transforms(
    payload: bytes,
) -> dict[tuple[str, str], tuple[tuple[float, ...], tuple[float, ...]]]:
    """FrameTransforms payload -> {(parent, child): (translation, rotation)} (proto3: 0 omitted)."""
    out = {}
    for raw in protobuf_fields(payload)[1]:
        f = protobuf_fields(raw)
        tr, rot = protobuf_fields(f[4][0]) if 4 in f else {}, protobuf_fields(f[5][0])
        out[(f[2][0].decode(), f[3][0].decode())] = (
            tuple(tr.get(i, [0.0])[0] for i in (1, 2, 3)),
            tuple(rot.get(i, [0.0])[0] for i in (1, 2, 3, 4)),
        )
    return out


def scene_entities(payload: bytes) -> dict[str, dict[int, list]]:
    """SceneUpdate payload -> {entity id: its fields} (2 frame_id, 5 frame_locked, 8-10 cubes,
    spheres, cylinders, 11 lines)."""
    out = {}
    for raw in protobuf_fields(payload)[2]:
        f = protobuf_fields(raw)
        out[f[3][0].decode()] = f
    return out


def protobuf_fields(data: bytes) -> dict[int, list[Any]]:
    """Field number -> values of one protobuf message: varints as int, 64-bit as float (double),
    32-bit as float, length-delimited as bytes (decode nested messages with another call)."""
    out: dict[int, list[Any]] = defaultdict(list)
    i = 0
    while i < len(data):
        key, i = _varint(data, i)
        field, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _varint(data, i)
        elif wire == 1:
            (value,), i = struct.unpack_from("<d", data, i), i + 8
        elif wire == 5:
            (value,), i = struct.unpack_from("<f", data, i), i + 4
        elif wire == 2:
            n, i = _varint(data, i)
            value, i = data[i : i + n], i + n
        else:
            raise ValueError(f"unsupported wire type {wire}")
        out[field].append(value)
    return out


def _varint(data: bytes, i: int) -> tuple[int, int]:
    shift = value = 0
    while True:
        b = data[i]
        i += 1
        value |= (b & 0x7F) << shift
        if not b & 0x80:
            return value, i
        shift += 7
