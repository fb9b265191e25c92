"""Scoring a bag at raw speed: load_run + Eq. 12 summary vs a rosbags decode pass, side by side.

Run: ``.venv/bin/python bench/bench_scoring.py BAG [--repeat 3]`` (make a 300 s bag with
``auv-tuner run --mode composed --name benchbag --no-plots``; BAG is then
``bags/benchbag/spiral_dive.mcap``). Timed, in turn and R times (interleaved, so load drifts
of a shared machine hit all), best of R kept:

* ``scoring``: :func:`auv_score.bagdata.load_run` (fixed-layout field decoding) and
  :func:`auv_score.summary.summarize` (metrics, fitness): what ``auv-score`` does in
  process;
* ``scoring, generic decode``: the same with every message decoded from the bag's own schema
  (``generic=True``, the path for unknown layouts);
* ``rosbags``: ``rosbags.highlevel.AnyReader`` reading and deserializing the three topics scoring
  needs (odometry, references, applied fins), no metrics: the floor of scoring with rosbags.

Printed: the times, the ratio rosbags / scoring, the load average before and after, and the
fitness of both scoring paths (they must be equal, bit for bit). Timing depends on the machine
and its load; tests never assert on it.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from auv_score.bagdata import load_run
from auv_score.summary import summarize

TOPICS = ("/odom_ned", "/guidance/reference", "/fins/state")


def _score(bag: Path, *, generic: bool = False) -> float:
    return summarize(load_run(bag, generic=generic)).fitness


def _rosbags(bag: Path) -> int:
    from rosbags.highlevel import AnyReader

    n = 0
    with AnyReader([bag]) as reader:
        connections = [c for c in reader.connections if c.topic in TOPICS]
        for connection, _, raw in reader.messages(connections=connections):
            reader.deserialize(raw, connection.msgtype)
            n += 1
    return n


def _timed(fn: object, *args: object, **kwargs: object) -> tuple[float, object]:
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)  # type: ignore[operator]
    return time.perf_counter() - t0, out


def main() -> None:
    """Run the benchmark and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("bag", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    load_before = os.getloadavg()
    _score(args.bag)  # imports and caches warm, as in a long-lived scorer
    _rosbags(args.bag)
    best = {"scoring": float("inf"), "scoring, generic decode": float("inf"), "rosbags": 1e9}
    results: dict[str, object] = {}
    for _ in range(args.repeat):
        for name, call in (
            ("scoring", lambda: _score(args.bag)),
            ("scoring, generic decode", lambda: _score(args.bag, generic=True)),
            ("rosbags", lambda: _rosbags(args.bag)),
        ):
            seconds, results[name] = _timed(call)
            best[name] = min(best[name], seconds)
    load_after = os.getloadavg()
    print(f"bag: {args.bag} ({args.bag.stat().st_size / 1e6:.2f} MB)")
    print(f"best of {args.repeat}, in turn:")
    for name, seconds in best.items():
        print(f"  {name:26} {seconds * 1e3:8.1f} ms")
    print(f"  rosbags messages decoded   {results['rosbags']}")
    print(f"ratio rosbags / scoring:     {best['rosbags'] / best['scoring']:.2f}x")
    print(f"ratio generic / scoring:     {best['scoring, generic decode'] / best['scoring']:.2f}x")
    print(f"fitness scoring {results['scoring']!r}, generic {results['scoring, generic decode']!r}")
    print(f"load average before {load_before[0]:.2f}, after {load_after[0]:.2f} (1 min)")


if __name__ == "__main__":
    main()
