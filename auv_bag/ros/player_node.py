"""The bag player: any rosbag2 bag the reader reads, published onto DDS at the recorded pace.

``auv-play BAG [options] [--ros-args ...]`` (``python -m auv_bag.ros.player_node``; the pure part
is :mod:`auv_bag.player`). Each topic goes out under its name (or its ``--remap``) with the
recorded type and the QoS of its ``offered_qos_profiles``, as the recorded CDR bytes (no decode,
no re-encode), in log-time order, each message at ``start + (log time - first log time) / rate``
of the wall clock. ``--clock`` publishes ``/clock`` from the log times (``rosgraph_msgs/Clock``,
reliable so that best-effort and reliable subscribers both match): one per distinct log time, or
``--clock HZ`` that many per wall second.

The node (``player``) offers ``~/pause``, ``~/resume``, ``~/toggle_paused`` and ``~/play_next``
(``std_srvs/srv/Trigger``: one message while paused) and ``~/set_paused``
(``std_srvs/srv/SetBool``); with stdin a terminal the space key toggles the pause and ``s`` plays
the next message. The wait for a due message spins the executor (services are answered) and
sleeps the last 2 ms: at an outside subscriber every message arrived within 5 ms of its due time
(median 0.01-0.05 ms) at rates 1-4 on an idle machine (``bench/bench_player.py``; a machine
busy with other processes stalls it longer). SIGINT and SIGTERM stop the playback within one wait of
the loop (at most 50 ms) and exit 0; reliable messages already published are acknowledged (up to
1 s) before the node goes.
"""

from __future__ import annotations

import argparse
import contextlib
import select
import sys
import time
import warnings
from collections.abc import Sequence
from typing import Any, TextIO

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from std_srvs.srv import SetBool, Trigger

from auv_bag.errors import TruncatedBagWarning
from auv_bag.player import (
    CLOCK_INDEX,
    CLOCK_TOPIC,
    Pacer,
    PlayOptions,
    PlayPlan,
    ReadAhead,
    parse_remap,
    plan_playback,
    play_events,
)
from auv_bag.reader import BagReader, open_bag
from auv_contract.errors import AuvError
from auv_contract.interface import Qos
from auv_contract.nodecli import ArgumentParser, run_command, split_ros_args
from auv_contract.ros.qos import msg_class, qos_profile
from auv_contract.stop import StopRequest

__all__ = ["PlayerNode", "build_parser", "main", "play"]

PROG = "auv-play"
CLOCK_QOS = Qos(reliability="reliable", durability="volatile", depth=100)
"""QoS of the generated ``/clock``: reliable (best-effort subscribers match it too)."""
_MAX_WAIT = 0.05  # longest executor wait of the loop [s wall]: the reaction to a stop or a key
_SLEEP_LAST = 0.002  # the last part of a wait is a plain sleep [s wall]
_ACK_TIMEOUT = 1.0  # wait for reliable subscribers to acknowledge at the end [s wall]
_TTY_PROGRESS = 0.2  # progress line update on a terminal [s wall]


def installed(msg_type: str) -> bool:
    """Whether the Python message class of ``msg_type`` can be imported here."""
    try:
        msg_class(msg_type)
    except (ImportError, AttributeError, ValueError):
        return False
    return True


class PlayerNode(Node):
    """The publishers, the pause services and the pacing state of one playback.

    Attributes:
        pacer: Bag time -> wall time (see :class:`auv_bag.player.Pacer`).
        played: Messages published so far (generated ``/clock`` not counted).
        next_requests: ``~/play_next`` calls not served yet.
    """

    def __init__(self, plan: PlayPlan, *, start_paused: bool = False, **node_kwargs: Any) -> None:
        super().__init__("player", **node_kwargs)
        self.plan = plan
        self.publishers_ = [
            self.create_publisher(msg_class(t.msg_type), t.out, qos_profile(t.qos))
            for t in plan.topics
        ]
        self.clock_pub = (
            self.create_publisher(msg_class("rosgraph_msgs/msg/Clock"), CLOCK_TOPIC,
                                  qos_profile(CLOCK_QOS))
            if plan.options.clock is not None
            else None
        )  # fmt: skip
        self.pacer = Pacer(plan.options.rate, plan.start_ns, time.monotonic())
        if start_paused:  # before the services answer: a play_next finds it paused
            self.pacer.pause(time.monotonic())
        self.played, self.next_requests = 0, 0
        for name, call in (
            ("pause", self._pause), ("resume", self._resume),
            ("toggle_paused", self._toggle), ("play_next", self._play_next),
        ):  # fmt: skip
            self.create_service(Trigger, f"~/{name}", call)
        self.create_service(SetBool, "~/set_paused", self._set_paused)

    def set_paused(self, paused: bool) -> bool:
        """Pause or resume now; ``False`` if it already was so."""
        now = time.monotonic()
        changed = self.pacer.pause(now) if paused else self.pacer.resume(now)
        if changed:
            self.get_logger().info("paused" if paused else "resumed")
        return changed

    def _answer(self, response: Any, changed: bool, what: str) -> Any:
        response.success = changed
        response.message = what if changed else f"already {what}"
        return response

    def _pause(self, _: Any, response: Any) -> Any:
        return self._answer(response, self.set_paused(True), "paused")

    def _resume(self, _: Any, response: Any) -> Any:
        return self._answer(response, self.set_paused(False), "playing")

    def _toggle(self, _: Any, response: Any) -> Any:
        self.set_paused(not self.pacer.paused)
        response.success, response.message = True, "paused" if self.pacer.paused else "playing"
        return response

    def _set_paused(self, request: Any, response: Any) -> Any:
        return self._answer(
            response, self.set_paused(bool(request.data)), "paused" if request.data else "playing"
        )

    def _play_next(self, _: Any, response: Any) -> Any:
        response.success = self.pacer.paused
        if self.pacer.paused:
            self.next_requests += 1
        response.message = "next message queued" if response.success else "not paused"
        return response

    def publish_event(self, index: int, data: bytes) -> None:
        """Publish one event's bytes on its topic (``CLOCK_INDEX``: the generated clock)."""
        if index == CLOCK_INDEX:
            self.clock_pub.publish(data)
            return
        self.publishers_[index].publish(data)
        self.played += 1

    def unmatched(self) -> list[str]:
        """Played topics (and the generated clock) without a matched subscription yet."""
        pubs = [*zip((t.out for t in self.plan.topics), self.publishers_, strict=True)]
        if self.clock_pub is not None:
            pubs.append((CLOCK_TOPIC, self.clock_pub))
        return [name for name, pub in pubs if pub.get_subscription_count() == 0]

    def wait_acked(self) -> None:
        """Give reliable subscribers up to a second to acknowledge what was published."""
        deadline = time.monotonic() + _ACK_TIMEOUT
        for pub in [*self.publishers_, self.clock_pub]:
            left = deadline - time.monotonic()
            if pub is not None and left > 0:
                with contextlib.suppress(RCLError):
                    pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))


class _Keys:
    """Single key presses from a terminal stdin (space, ``s``), without echo; inert otherwise."""

    def __init__(self, enabled: bool) -> None:
        self._saved: Any = None
        self._fd = -1
        if not enabled or not sys.stdin.isatty():
            return
        import termios
        import tty

        self._fd = sys.stdin.fileno()
        self._saved = termios.tcgetattr(self._fd)
        tty.setcbreak(self._fd)

    def read(self) -> str:
        """The keys pressed since the last call (``""`` if none or no terminal)."""
        if self._saved is None:
            return ""
        import os

        keys = ""
        while select.select([self._fd], [], [], 0)[0]:
            keys += os.read(self._fd, 32).decode(errors="replace")
        return keys

    def close(self) -> None:
        if self._saved is not None:
            import termios

            termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved)
            self._saved = None


class _Progress:
    """The progress line on stderr: rewritten on a terminal, a line per 10 % otherwise."""

    def __init__(self, plan: PlayPlan, stream: TextIO, enabled: bool) -> None:
        self._plan, self._stream, self._on = plan, stream, enabled
        self._tty = enabled and stream.isatty()
        self._last_wall, self._last_pct = 0.0, -10.0

    def show(self, node: PlayerNode, now: float, *, force: bool = False) -> None:
        if not self._on:
            return
        plan = self._plan
        t = node.pacer.bag_time(now)
        done = t - plan.start_ns
        pct = 100.0 * done / plan.duration_ns if plan.duration_ns else 100.0
        pct = min(max(pct, 0.0), 100.0)
        if self._tty:
            if not force and now - self._last_wall < _TTY_PROGRESS:
                return
        elif not force and pct - self._last_pct < 10.0:
            return
        self._last_wall, self._last_pct = now, pct
        state = "PAUSED " if node.pacer.paused else "PLAYING"
        line = (
            f"[{state}] bag time {t * 1e-9:.3f} s  {done * 1e-9:8.3f} / "
            f"{plan.duration_ns * 1e-9:.3f} s ({pct:5.1f} %)  {node.played} messages"
        )
        self._stream.write(f"\r{line}" if self._tty else f"{line}\n")
        self._stream.flush()

    def close(self) -> None:
        if self._tty:
            self._stream.write("\n")
            self._stream.flush()


def _wait_until(
    node: PlayerNode, executor: EventsExecutor, due: float | None, stop: StopRequest,
    keys: _Keys, progress: _Progress,
) -> bool:  # fmt: skip
    """Spin until wall time ``due`` (``None``: while paused and no next message is asked for);
    ``False`` on a stop. Services, keys and the progress line are served meanwhile."""
    while not stop.requested and node.context.ok():
        for key in keys.read():
            if key == " ":
                node.set_paused(not node.pacer.paused)
            elif key in "sS" and node.pacer.paused:
                node.next_requests += 1
        now = time.monotonic()
        progress.show(node, now)
        if node.pacer.paused:
            if node.next_requests:
                node.next_requests -= 1
                return True
            executor.spin_once(timeout_sec=_MAX_WAIT)
            continue
        target = node.pacer.due(due) if due is not None else now
        left = target - now
        if left <= 0:
            return True
        if left > _SLEEP_LAST:
            executor.spin_once(timeout_sec=min(left - _SLEEP_LAST, _MAX_WAIT))
        else:
            time.sleep(left)
    return False


def play(
    node: PlayerNode,
    reader: BagReader,
    executor: EventsExecutor,
    stop: StopRequest,
    *,
    delay: float = 0.0,
    wait_for_subscribers: bool = False,
    progress: bool = True,
    keyboard: bool = True,
    stream: TextIO = sys.stderr,
) -> tuple[int, float]:
    """Play ``node.plan`` (every pass with ``loop``) until the end or a stop.

    Returns:
        ``(passes completed, wall time of the playback [s])``.
    """
    plan = node.plan
    keys, line = _Keys(keyboard), _Progress(plan, stream, progress)
    passes, t0 = 0, time.monotonic()
    try:
        waited = time.monotonic()
        while wait_for_subscribers and not stop.requested and (missing := node.unmatched()):
            if time.monotonic() - waited > 5.0:
                node.get_logger().info(f"waiting for subscribers on {', '.join(missing)}")
                waited = time.monotonic()
            executor.spin_once(timeout_sec=_MAX_WAIT)
        end_delay = time.monotonic() + delay
        while not stop.requested and time.monotonic() < end_delay:
            executor.spin_once(timeout_sec=min(_MAX_WAIT, max(0.0, end_delay - time.monotonic())))
        t0 = time.monotonic()
        node.pacer.restart(plan.start_ns, t0)
        while not stop.requested:
            events = ReadAhead(play_events(reader, plan), plan.options.read_ahead)
            try:
                for t, index, data in events:
                    if not _wait_until(node, executor, t, stop, keys, line):
                        return passes, time.monotonic() - t0
                    if node.pacer.paused:  # played by ~/play_next: the pause moves on with it
                        node.pacer.moved_to(t, time.monotonic())
                    node.publish_event(index, data)
            finally:
                events.close()
            passes += 1
            if not plan.options.loop:
                break
            node.pacer.restart(plan.start_ns, time.monotonic())
        line.show(node, time.monotonic(), force=True)
        return passes, time.monotonic() - t0
    finally:
        keys.close()
        line.close()


def _rate(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0 (1 = real time)")
    return value


def _non_negative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 0")
    return value


def _queue_size(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be a whole number >= 1")
    return int(text)


def build_parser() -> argparse.ArgumentParser:
    """The ``auv-play`` argument parser (options named as ``ros2 bag play``'s)."""
    p = ArgumentParser(
        prog=PROG,
        description="Play a rosbag2 bag (MCAP or sqlite3, any writer) onto DDS: each topic with "
        "its recorded type and QoS, the recorded bytes, in log-time order at the recorded pace. "
        "ROS arguments (node name, domain remaps) go after --ros-args.",
        epilog="Services of the node (std_srvs): ~/pause, ~/resume, ~/toggle_paused, ~/play_next "
        "(Trigger), ~/set_paused (SetBool). Keys (stdin a terminal): space pause/resume, s next "
        "message while paused. Exit codes: 0 played or stopped (SIGINT/SIGTERM), 2 bad input.",
    )
    p.add_argument("bag", metavar="BAG", help="a .mcap or .db3 file or a rosbag2 bag directory")
    p.add_argument("-r", "--rate", type=_rate, default=1.0, help="playback rate (default 1)")
    p.add_argument(
        "--start-offset",
        type=_non_negative,
        default=0.0,
        metavar="S",
        help="start S seconds of bag time after the first message (default 0)",
    )
    p.add_argument(
        "--topics", nargs="+", default=[], metavar="TOPIC", help="play only these topics"
    )
    p.add_argument(
        "-m",
        "--remap",
        nargs="+",
        action="extend",
        default=[],
        metavar="OLD:=NEW",
        help="publish topic OLD as NEW (repeatable)",
    )
    p.add_argument("-l", "--loop", action="store_true", help="play again from the start, forever")
    p.add_argument(
        "--read-ahead",
        "--read-ahead-queue-size",
        dest="read_ahead",
        type=_queue_size,
        default=1000,
        metavar="N",
        help="messages read ahead of the publishing loop (default 1000)",
    )
    p.add_argument(
        "--clock",
        nargs="?",
        const=0.0,
        type=_non_negative,
        default=None,
        metavar="HZ",
        help="publish /clock from the log times: one per distinct log time, or HZ per wall second",
    )
    p.add_argument(
        "-d", "--delay", type=_non_negative, default=0.0, metavar="S",
        help="wait S seconds (wall) before the first message",
    )  # fmt: skip
    p.add_argument(
        "-p", "--start-paused", action="store_true", help="start paused (~/resume or space)"
    )
    p.add_argument(
        "--wait-for-subscribers",
        action="store_true",
        help="start once every played topic (and the clock) has a matched subscriber",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    p.add_argument("--disable-keyboard-controls", action="store_true")
    return p


def _options(args: argparse.Namespace) -> PlayOptions:
    return PlayOptions(
        rate=args.rate,
        start_offset=args.start_offset,
        topics=tuple(args.topics),
        remaps=tuple(parse_remap(r) for r in args.remap),
        loop=args.loop,
        read_ahead=args.read_ahead,
        clock=args.clock,
    )


def _describe(plan: PlayPlan) -> list[str]:
    lines = [
        f"playing {plan.bag}: {len(plan.topics)} topic(s), {plan.duration_ns * 1e-9:.3f} s of bag "
        f"time at rate {plan.options.rate:g} ({plan.wall_duration:.3f} s wall)"
    ]
    for t in plan.topics:
        q = t.qos
        target = f" -> {t.out}" if t.out != t.name else ""
        lines.append(
            f"  {t.name}{target} [{t.msg_type}] {t.message_count} messages, {q.reliability}, "
            f"{q.durability}, depth {q.depth} ({t.qos_note})"
        )
    if plan.options.clock is not None:
        rate = f"{plan.options.clock:g} Hz" if plan.options.clock else "every log time"
        lines.append(f"  {CLOCK_TOPIC} [rosgraph_msgs/msg/Clock] generated, {rate}")
    lines += [f"  skipped {n} [{t}]: {why}" for n, t, why in plan.skipped]
    return lines


def _run(args: argparse.Namespace, ros_argv: list[str]) -> int:
    options = _options(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TruncatedBagWarning)
        reader = open_bag(args.bag)
    for warning in caught:  # one line, not a warning's two
        print(f"note: {warning.message}; playing what it holds", file=sys.stderr)
    plan = plan_playback(reader, options, installed=installed)
    for line in _describe(plan):
        print(line, file=sys.stderr)
    stop = StopRequest()
    with stop.handling_signals():
        ctx = Context()
        try:
            rclpy.init(args=ros_argv, context=ctx, signal_handler_options=SignalHandlerOptions.NO)
        except RCLError as err:
            raise AuvError(str(err)) from err
        node = None
        executor = EventsExecutor(context=ctx)
        try:
            node = PlayerNode(plan, start_paused=args.start_paused, context=ctx)
            executor.add_node(node)
            passes, wall = play(
                node, reader, executor, stop, delay=args.delay,
                wait_for_subscribers=args.wait_for_subscribers, progress=not args.no_progress,
                keyboard=not args.disable_keyboard_controls,
            )  # fmt: skip
            how = f"stopped ({stop.reason})" if stop.requested else "finished"
            print(
                f"{how}: {node.played} messages published, {passes} pass(es), {wall:.3f} s wall",
                file=sys.stderr,
            )
            if node.context.ok():
                node.wait_acked()
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            if node is not None:
                executor.remove_node(node)
                node.destroy_node()
            executor.shutdown(timeout_sec=0.1)
            rclpy.try_shutdown(context=ctx)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-play`` (``python -m auv_bag.ros.player_node``); the exit code."""
    args_in = list(sys.argv[1:] if argv is None else argv)
    own, ros = split_ros_args(args_in)
    args = build_parser().parse_args(own)
    return run_command(lambda: _run(args, [PROG, *ros]))


if __name__ == "__main__":
    sys.exit(main())
