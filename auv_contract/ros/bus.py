"""Raw-CDR endpoints of the contract topics, with an in-process bus for composed graphs.

Every node of the project publishes and subscribes its per-tick topics through :class:`Outlet`
and :class:`Inlet`: serialized CDR bytes in and out (the codecs of :mod:`auv_contract.convert`),
never a message object on the hot path.

* **Alone** (a node in its own process, or a context without a bus) an outlet is a DDS publisher
  (``publish`` of bytes) and an inlet a raw DDS subscription: exactly what ``ros2 topic echo``,
  rviz, rosbag2 and foreign nodes see.
* **On a bus** (:func:`attach_bus`: the composed launcher gives the nodes of one graph one
  :class:`LocalBus`) a message goes from an outlet to the inlets of the same topic in this
  process without DDS and without an executor wake-up per message. It still goes to DDS whenever
  a subscriber outside the bus is matched (a live view, ``ros2 topic echo``, a foreign node), so
  the world sees the same stream. An inlet also takes DDS messages once a publisher that is not on
  the bus appears on its topic (a foreign node in this process or another one, checked every
  :meth:`LocalBus.refresh`), through one DDS subscription per topic and process that the bus
  fans out (:meth:`LocalBus.bridge`: a process group of :mod:`auv_launch.groups` takes each
  message of another process once); echoes of the bus's own messages that went out on DDS are
  dropped.

Delivery on the bus: an ``immediate`` inlet (the recorder) is called inside ``publish``, so it
sees every publisher's messages in publish order; the others are queued and called in FIFO
order by the first ``publish`` that finds the bus idle (no recursion: a callback that publishes
only queues). A ``late`` inlet is called after the topic's other inlets (guidance's odometry: it
publishes the next tick's reference ahead, so the controllers answer the tick first and the
reference's DDS write to another process is off the tick's critical path). That drain yields
back to the executor after ``budget`` wall seconds (the spin loop drains the rest between
executor turns), so timers, parameter services and stop requests are served during a run that
never leaves the bus.
"""

from __future__ import annotations

import copy
import functools
import time
from collections import deque
from collections.abc import Callable
from typing import Any

from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message

from auv_contract.interface import Topic
from auv_contract.ros.qos import msg_class, qos_profile

Source = tuple[str, str]
"""``(node name, namespace)`` of the publisher of a bus message."""
RawCallback = Callable[[bytes], None]
SourcedCallback = Callable[[bytes, Source | None], None]

DRAIN_BUDGET = 0.02
"""Longest uninterrupted drain of the bus queue [s wall] before the executor gets a turn."""
_ECHOES = 64  # recent DDS-published payloads per topic remembered to drop their echoes


_Subscriber = tuple[Callable[..., None], bool]  # (callback, whether it takes the source)


class LocalBus:
    """Delivery between the outlets and inlets of one process (see the module docstring).

    Args:
        budget: Longest drain before yielding to the executor [s wall].
    """

    def __init__(self, budget: float = DRAIN_BUDGET) -> None:
        self.budget = budget
        self.epoch = 0  # bumped by refresh(): outlets and inlets look at the DDS graph again
        self.delivered = 0  # messages handed to queued inlets
        self._queued: dict[str, list[_Subscriber]] = {}
        self._immediate: dict[str, list[_Subscriber]] = {}
        self._inlets: list[Inlet] = []
        self._outlets: dict[str, list[Outlet]] = {}
        self._echo: dict[str, deque[bytes]] = {}
        self._bridges: dict[str, Any] = {}  # topic -> the process's DDS subscription
        self._queue: deque[tuple[list[_Subscriber], bytes, Source | None]] = deque()
        self._draining = False
        self._resumable = False
        self._host: Node | None = None

    # -- registration ---------------------------------------------------------------------------
    def resumed_by_loop(self) -> None:
        """The spin loop calls :meth:`drain` between executor turns while :attr:`pending`: from
        now on a drain stops after its budget. (Not a timer or guard condition: rclpy 7.1's
        EventsExecutor has no guard conditions, and its timer thread wakes up late.)"""
        self._resumable = True

    def add_outlet(self, outlet: Outlet) -> None:
        self._outlets.setdefault(outlet.topic_name, []).append(outlet)

    def add_inlet(self, inlet: Inlet, callback: Callable[..., None], *, sourced: bool) -> None:
        table = self._immediate if inlet.immediate else self._queued
        subs = table.setdefault(inlet.topic_name, [])
        # a late inlet goes last, any other before the topic's late ones (registration order)
        early = sum(
            1
            for i in self._inlets
            if i.topic_name == inlet.topic_name and i.immediate == inlet.immediate and not i.late
        )
        subs.insert(len(subs) if inlet.late else early, (callback, sourced))
        self._inlets.append(inlet)
        self._inlets.sort(key=lambda i: i.late)  # stable: the same order for DDS deliveries

    def outlets(self, topic_name: str) -> list[Outlet]:
        """The outlets on ``topic_name`` in this process."""
        return self._outlets.get(topic_name, [])

    def inlet_count(self, topic_name: str) -> int:
        """Inlets on ``topic_name`` in this process."""
        return len(self._queued.get(topic_name, ())) + len(self._immediate.get(topic_name, ()))

    def dds_readers(self, topic_name: str) -> int:
        """DDS subscriptions of this process on ``topic_name`` for foreign publishers (0 or 1)."""
        return int(topic_name in self._bridges)

    def host(self, node: Node) -> None:
        """The node that holds the bridges' DDS subscriptions (the launcher's own node: it is
        spun as long as the bus lives, while a member node leaves the executor when it is done).
        No bridge opens before the bus has its host."""
        self._host = node

    @property
    def hosted(self) -> bool:
        """Whether the bus has its host node (bridges can open)."""
        return self._host is not None

    def bridge(self, inlet: Inlet) -> Any:
        """The one DDS subscription of ``inlet``'s topic in this process, opened on the host node
        by the first inlet that takes foreign messages (with the deepest queue of the topic's
        inlets): it hands each message that is not an echo of this bus to every inlet of the
        topic that takes DDS messages, as a bus message without a source (one DDS delivery per
        process)."""
        name = inlet.topic_name
        sub = self._bridges.get(name)
        if sub is None:
            profile = copy.copy(inlet.profile)
            profile.depth = max(i.profile.depth for i in self._inlets if i.topic_name == name)
            sub = self._host.create_subscription(
                msg_class(inlet.topic), name, functools.partial(self._from_dds, name), profile,
                raw=True,
            )  # fmt: skip
            self._bridges[name] = sub
        return sub

    def _from_dds(self, topic_name: str, data: bytes) -> None:
        if self.is_echo(topic_name, data):
            return
        queued: list[_Subscriber] = []
        for inlet in self._inlets:
            if inlet.topic_name != topic_name or inlet.dds is None:
                continue
            entry = (inlet.callback, inlet.sourced)
            if inlet.immediate and inlet.sourced:
                inlet.callback(data, None)
            elif inlet.immediate:
                inlet.callback(data)
            else:
                queued.append(entry)
        if queued:
            self._queue.append((queued, data, None))
            if not self._draining:
                self.drain()

    def refresh(self) -> None:
        """Look at the DDS graph again (the composed launcher calls it every 50 ms wall): outlets
        re-count their outside subscribers, inlets open a DDS subscription for a foreign
        publisher."""
        self.epoch += 1
        for inlet in self._inlets:
            inlet.watch()

    # -- delivery -------------------------------------------------------------------------------
    def publish(self, topic_name: str, data: bytes, source: Source, *, to_dds: bool) -> None:
        """Hand ``data`` to the inlets of ``topic_name`` (``to_dds``: it also went out on DDS,
        remember it to drop the echo)."""
        if to_dds:
            self._echo.setdefault(topic_name, deque(maxlen=_ECHOES)).append(data)
        for callback, sourced in self._immediate.get(topic_name, ()):
            if sourced:
                callback(data, source)
            else:
                callback(data)
        subs = self._queued.get(topic_name)
        if subs:
            self._queue.append((subs, data, source))
            if not self._draining:
                self.drain()

    def is_echo(self, topic_name: str, data: bytes) -> bool:
        """Whether ``data`` taken from DDS is a message this bus published itself."""
        recent = self._echo.get(topic_name)
        return recent is not None and data in recent

    def drain(self) -> None:
        """Deliver queued messages in FIFO order until the queue is empty or the budget is spent
        (with a spin loop that resumes it, see :meth:`resumed_by_loop`)."""
        if self._draining:
            return
        self._draining = True
        queue, deadline = self._queue, time.monotonic() + self.budget
        try:
            while queue:
                subs, data, source = queue.popleft()
                self.delivered += 1
                for callback, sourced in subs:
                    if sourced:
                        callback(data, source)
                    else:
                        callback(data)
                if self._resumable and queue and time.monotonic() > deadline:
                    break
        finally:
            self._draining = False

    @property
    def pending(self) -> int:
        """Messages queued and not yet delivered."""
        return len(self._queue)


_BUSES: dict[int, LocalBus] = {}


def attach_bus(context: Context, bus: LocalBus) -> None:
    """Give the nodes created in ``context`` from now on ``bus`` (the composed launcher)."""
    _BUSES[id(context)] = bus


def detach_bus(context: Context) -> None:
    """Forget the bus of ``context`` (after its nodes are destroyed)."""
    _BUSES.pop(id(context), None)


def bus_of(context: Context) -> LocalBus | None:
    """The bus of ``context``, or ``None`` (a node on its own: DDS only)."""
    return _BUSES.get(id(context))


def _source(node: Node) -> Source:
    return node.get_name(), node.get_namespace()


class Outlet:
    """A raw-CDR publisher of one contract topic (see the module docstring).

    Args:
        node: The publishing node.
        topic: The contract topic (name relative to the node's namespace, type, QoS).
        qos: A QoS profile instead of the topic's.
    """

    def __init__(self, node: Node, topic: Topic, *, qos: QoSProfile | None = None) -> None:
        self.topic = topic
        self.pub = node.create_publisher(msg_class(topic), topic.name, qos or qos_profile(topic))
        self.topic_name = self.pub.topic_name
        self.source = _source(node)
        self.bus = bus_of(node.context)
        self._epoch, self._outside = -1, True
        if self.bus is not None:
            self.bus.add_outlet(self)

    def publish(self, data: bytes | Any, *, sent_ahead: bool = False) -> None:
        """Publish serialized CDR (or a message object, serialized once here); ``sent_ahead``:
        the same bytes already went out on DDS with :meth:`send_ahead`, hand them to the bus
        only."""
        if not isinstance(data, bytes):
            data = serialize_message(data)
        bus = self.bus
        if bus is None:
            if not sent_ahead:
                self.pub.publish(data)
            return
        if bus.epoch != self._epoch:
            self._recount()
        outside = self._outside
        if outside and not sent_ahead:
            self.pub.publish(data)
        bus.publish(self.topic_name, data, self.source, to_dds=outside)

    def send_ahead(self, data: bytes) -> None:
        """Publish ``data`` on DDS now (if a subscriber outside the bus is matched), before this
        process's own work on the tick; :meth:`publish` with ``sent_ahead`` gives the bus the
        same bytes later, in the bus's order (the simulator's odometry: a controllers process
        starts on it while the recorder here takes the tick's other messages)."""
        bus = self.bus
        if bus is None:
            self.pub.publish(data)
            return
        if bus.epoch != self._epoch:
            self._recount()
        if self._outside:
            self.pub.publish(data)

    def _recount(self) -> None:
        """Count again whether a DDS subscriber outside the bus is matched (once per bus
        refresh: the per-message path compares the epoch inline)."""
        bus = self.bus
        self._epoch = bus.epoch
        self._outside = self.pub.get_subscription_count() > bus.dds_readers(self.topic_name)

    def get_subscription_count(self) -> int:
        """Subscribers of this topic: matched on DDS outside the bus, plus inlets on the bus."""
        count = self.pub.get_subscription_count()
        if self.bus is None:
            return count
        name = self.topic_name
        return count - self.bus.dds_readers(name) + self.bus.inlet_count(name)


class Inlet:
    """A raw-CDR subscription to one contract topic (see the module docstring).

    Args:
        node: The subscribing node.
        topic: The contract topic.
        callback: Called with the message bytes (and, with ``sourced``, the bus publisher's
            ``(name, namespace)``, ``None`` for a message from DDS).
        qos: A QoS profile instead of the topic's.
        sourced: Pass the source to the callback.
        immediate: On a bus, called inside the publisher's ``publish`` (in publish order).
        late: On a bus, called after the topic's other inlets (for a message from DDS too).
        foreign: On a bus, whether to take DDS messages from publishers outside the bus
            (``False``: only the bus; the owner counts foreign publishers itself), or a callable
            asked at every :meth:`LocalBus.refresh` until the DDS subscription is open.
    """

    def __init__(
        self,
        node: Node,
        topic: Topic,
        callback: RawCallback | SourcedCallback,
        *,
        qos: QoSProfile | None = None,
        sourced: bool = False,
        immediate: bool = False,
        late: bool = False,
        foreign: bool | Callable[[], bool] = True,
    ) -> None:
        self.topic, self.node, self.immediate, self.foreign = topic, node, immediate, foreign
        self.late = late
        self.callback, self.sourced = callback, sourced
        self.profile = qos or qos_profile(topic)
        self.bus = bus_of(node.context)
        self.dds: Any = None
        self.topic_name = node.resolve_topic_name(topic.name)
        if self.bus is None:
            self.dds = self._subscribe_dds(self._from_dds_alone)
        else:
            self.bus.add_inlet(self, callback, sourced=sourced)
            if not callable(foreign):  # a callable may ask its owner, still being built
                self.watch()

    def _subscribe_dds(self, callback: RawCallback) -> Any:
        return self.node.create_subscription(
            msg_class(self.topic), self.topic.name, callback, self.profile, raw=True
        )

    def _from_dds_alone(self, data: bytes) -> None:
        if self.sourced:
            self.callback(data, None)
        else:
            self.callback(data)

    def watch(self) -> None:
        """On a bus: open the DDS subscription once a publisher outside the bus appears."""
        if self.bus is None or not self.bus.hosted or self.dds is not None:
            return
        if not self._takes_foreign():
            return
        if self._outnumbered() and self.foreign_publishers() > 0:
            self.dds = self.bus.bridge(self)

    def _takes_foreign(self) -> bool:
        return self.foreign() if callable(self.foreign) else self.foreign

    def _outnumbered(self) -> bool:
        """The DDS graph shows more publishers than this bus's outlets (cheap, every refresh)."""
        return self.node.count_publishers(self.topic_name) > len(self.bus.outlets(self.topic_name))

    def receiving(self) -> bool:
        """Whether the messages of the topic's current publishers reach this inlet: always
        alone (its own DDS subscription); on a bus, from the bus's outlets, and from publishers
        outside it once the DDS subscription is open (at the next :meth:`LocalBus.refresh` after
        they appear), unless it takes the bus only."""
        if self.bus is None or self.dds is not None or not self._takes_foreign():
            return True
        return not self._outnumbered()

    def foreign_publishers(self) -> int:
        """DDS publishers of this topic whose node has no outlet on it on this process's bus."""
        ours = set(self.bus_sources())
        infos = self.node.get_publishers_info_by_topic(self.topic_name)
        return sum(1 for i in infos if (i.node_name, i.node_namespace) not in ours)

    def get_publisher_count(self) -> int:
        """Publishers of this topic: matched on DDS, or on a bus all publishers the DDS graph
        shows (outlets on the bus have a DDS publisher too)."""
        if self.bus is None:
            return self.dds.get_publisher_count()
        return self.node.count_publishers(self.topic_name)

    def matched_publishers(self) -> int:
        """DDS publishers that can deliver to this inlet: matched to its DDS subscription (on a
        bus, the process's bridge of the topic), else the DDS graph's count. The matched count
        is read from the subscription, not the graph cache (0.7 us against 4 us a call)."""
        if self.dds is not None:
            return self.dds.get_publisher_count()
        return self.node.count_publishers(self.topic_name)

    def bus_sources(self) -> list[Source]:
        """``(name, namespace)`` of the outlets of this topic on the bus."""
        return [o.source for o in self.bus.outlets(self.topic_name)] if self.bus else []
