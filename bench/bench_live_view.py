"""Messages per second per channel of the live view during the main job, seen by a real client.

Runs ``auv-tuner run --live PORT --mode M`` (the main job: 300 s spiral dive, SIFOFLC working set,
recorded) as a subprocess, connects a Foxglove WebSocket client (``tests/graph/foxglove_client.py``,
built on ``websockets``) as soon as the server answers, subscribes to every channel and counts
what arrives: messages, wall seconds between the first and the last message, messages and bytes
per wall second, and the sim time covered. A run without ``--live`` gives the wall time the view
costs the job.

    python bench/bench_live_view.py [--modes process,composed] [--end-time 300] [--no-baseline]
"""

from __future__ import annotations

import argparse
import re
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "graph"))
from foxglove_client import FoxgloveClient

from auv_view.live import CHANNELS

WALL = re.compile(r"(\d+\.\d+) s wall\)")


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _run(mode: str, end_time: float, out: Path, live: bool) -> tuple[float, FoxgloveClient | None]:
    port = _free_port()
    cmd = [sys.executable, "-m", "tuner", "run", "--mode", mode, "--end-time", str(end_time)]
    cmd += ["--out", str(out), "--no-plots", "--no-progress"]
    cmd += ["--name", f"{mode}_{'live' if live else 'plain'}"]
    if live:
        cmd += ["--live", str(port)]
    print("$", " ".join(cmd[1:]), flush=True)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    client = None
    if live:
        deadline = time.monotonic() + 60.0
        while client is None and proc.poll() is None and time.monotonic() < deadline:
            try:
                client = FoxgloveClient(f"ws://127.0.0.1:{port}", timeout=1.0)
            except OSError:
                time.sleep(0.02)
        while client is not None and len(client.channels) < len(CHANNELS):
            time.sleep(0.005)
        if client is not None:
            client.subscribe(list(CHANNELS))
    out_text, err = proc.communicate(timeout=600)
    if client is not None:
        client.close()
    if proc.returncode != 0:
        raise SystemExit(f"run failed ({proc.returncode}):\n{err[-2000:]}")
    wall = WALL.search(out_text)
    return (float(wall.group(1)) if wall else float("nan")), client


def _table(mode: str, wall: float, client: FoxgloveClient) -> str:
    rows = [
        f"{mode} mode, job wall time {wall:.2f} s (launcher)",
        "| channel | schema | messages | wall span [s] | msgs/s | kB/s | sim time covered [s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for topic, schema in CHANNELS.items():
        msgs, arrivals = client.messages.get(topic, []), client.arrivals.get(topic, [])
        if len(msgs) < 2:
            rows.append(f"| `{topic}` | {schema} | {len(msgs)} | - | - | - | - |")
            continue
        span = arrivals[-1] - arrivals[0]
        size = sum(len(p) for _, p in msgs)
        sim = (msgs[-1][0] - msgs[0][0]) * 1e-9
        rows.append(
            f"| `{topic}` | {schema} | {len(msgs)} | {span:.2f} | {(len(msgs) - 1) / span:.1f} | "
            f"{size / span / 1000:.1f} | {msgs[0][0] * 1e-9:.2f} .. {msgs[-1][0] * 1e-9:.2f} "
            f"({sim:.1f}) |"
        )
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--modes", default="process,composed")
    ap.add_argument("--end-time", type=float, default=300.0)
    ap.add_argument("--no-baseline", action="store_true", help="skip the runs without --live")
    args = ap.parse_args()
    report = []
    with tempfile.TemporaryDirectory() as tmp:
        for mode in args.modes.split(","):
            base = None if args.no_baseline else _run(mode, args.end_time, Path(tmp), False)[0]
            wall, client = _run(mode, args.end_time, Path(tmp), True)
            assert client is not None, "the live view never answered"
            text = _table(mode, wall, client)
            if base is not None:
                text += f"\nwithout --live: {base:.2f} s wall ({wall / base:.2f}x with it)"
            report.append(text)
            print(text, flush=True)
    print("\n\n".join(report))


if __name__ == "__main__":
    main()
