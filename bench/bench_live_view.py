"""Messages per second per channel of the live view during the main job, seen by a real client.

Runs ``auv-tuner run --live PORT --mode M`` (the main job: 300 s spiral dive, SIFOFLC working set,
recorded) as a subprocess, connects a Foxglove WebSocket client (``tests/graph/foxglove_client.py``,
built on ``websockets``) as soon as the server answers, subscribes to every channel and counts
what arrives: messages, wall seconds between the first and the last message, messages and bytes
per wall second, and the sim time covered. A run without ``--live`` gives the wall time the view
costs the job.

    python bench/bench_live_view.py [--modes process,composed] [--end-time 300] [--no-baseline]
    python bench/bench_live_view.py --every-tick [--modes process]

``--every-tick`` sets every rate limit to 0 (the view sends every tick): the same graph as
``run --live`` (``tuner.spiral_graph``), launched from this process with the three rate overrides
(the CLI has no option for them), to show the ceiling and what it costs the lockstep graph.
"""

from __future__ import annotations

import argparse
import re
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "graph"))
from foxglove_client import FoxgloveClient, connect_when_up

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
        client = connect_when_up(
            f"ws://127.0.0.1:{port}", lambda: proc.poll() is None, channels=len(CHANNELS)
        )
        if client is not None:
            client.subscribe(list(CHANNELS))
    out_text, err = proc.communicate(timeout=600)
    if client is not None:
        client.close()
    if proc.returncode != 0:
        raise SystemExit(f"run failed ({proc.returncode}):\n{err[-2000:]}")
    wall = WALL.search(out_text)
    return (float(wall.group(1)) if wall else float("nan")), client


def _run_every_tick(mode: str, end_time: float, out: Path) -> tuple[float, FoxgloveClient]:
    """The ``run --live`` graph with every rate limit 0, launched in this process."""
    import threading

    from auv_launch.domains import allocate_domain
    from auv_launch.launch import launch
    from tuner.commands import default_param_file
    from tuner.spiral_graph import LIVE_VIEW, spiral_dive_graph, with_live_view

    port = _free_port()
    desc, overrides = spiral_dive_graph(
        "sifoflc", default_param_file("sifoflc", paper=False), end_time
    )
    desc, overrides = with_live_view(desc, overrides, port=port)
    for rate in ("transform_rate", "plot_rate", "path_rate"):
        overrides[f"{LIVE_VIEW}.{rate}"] = 0.0
    print(f"$ launch(run --live graph, mode={mode}, {LIVE_VIEW} rates 0)", flush=True)
    result: list = []
    with allocate_domain() as lease:
        job = threading.Thread(
            target=lambda: result.append(
                launch(desc, mode=mode, overrides=overrides, run_dir=out / f"{mode}_every_tick",
                       domain_id=lease.domain_id)
            )
        )  # fmt: skip
        job.start()
        client = connect_when_up(
            f"ws://127.0.0.1:{port}", job.is_alive, timeout=3600.0, channels=len(CHANNELS)
        )
        assert client is not None, "the live view never answered"
        client.subscribe(list(CHANNELS))
        job.join()
    client.close()
    if not result or not result[0].ok:
        raise SystemExit(f"run failed: {result[0].summary if result else 'no result'}")
    return result[0].wall_time, client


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
    ap.add_argument("--every-tick", action="store_true", help="rate limits 0: every tick")
    args = ap.parse_args()
    report = []
    with tempfile.TemporaryDirectory() as tmp:
        for mode in args.modes.split(","):
            if args.every_tick:
                wall, client = _run_every_tick(mode, args.end_time, Path(tmp))
                report.append(_table(f"{mode} (every tick)", wall, client))
                print(report[-1], flush=True)
                continue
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
