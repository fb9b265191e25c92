"""A bag played onto the live view: what a Foxglove client receives while ``auv-play`` plays.

Starts the live-view node (``python -m auv_view``, port ``--port``) on its own ROS domain,
connects a Foxglove WebSocket client (``tests/graph/foxglove_client.py``), subscribes to every
channel, plays the bag with ``auv-play BAG --clock --rate R --delay 1`` and prints, per channel,
the messages received and the span of their log times (the bag's stamps), then stops the view
with SIGINT.

    python bench/probe_play_view.py BAG [--rate 5] [--port 8790] [--domain-id 94]
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "graph"))
from foxglove_client import connect_when_up

from auv_view.live import CHANNELS

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("bag")
    p.add_argument("--rate", type=float, default=5.0)
    p.add_argument("--port", type=int, default=8790)
    p.add_argument("--domain-id", type=int, default=94)
    args = p.parse_args()
    bag = str(Path(args.bag).resolve())
    env = {**os.environ, "ROS_DOMAIN_ID": str(args.domain_id),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}  # fmt: skip
    view = subprocess.Popen(
        [sys.executable, "-m", "auv_view", "--ros-args", "-p", f"port:={args.port}"],
        env=env, cwd=ROOT, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    client = None
    try:
        client = connect_when_up(
            f"ws://127.0.0.1:{args.port}", lambda: view.poll() is None, channels=len(CHANNELS)
        )
        if client is None:
            raise SystemExit("the live view never answered")
        client.subscribe(list(CHANNELS))
        cmd = ["auv-play", args.bag, "--clock", "--rate", f"{args.rate:g}", "--delay", "3",
               "--no-progress"]  # fmt: skip
        print("$", " ".join(cmd), flush=True)
        play = subprocess.run(
            [sys.executable, "-m", "auv_bag.ros.player_node", bag, *cmd[2:]],
            env=env, cwd=ROOT, capture_output=True, text=True, timeout=3600,
        )  # fmt: skip
        print(play.stderr.strip())
        time.sleep(0.5)  # the last frames in flight to the client
        print("| channel | messages | log times [s] |")
        print("|---|---|---|")
        for topic in CHANNELS:
            got = client.received(topic)
            span = f"{got[0][0] * 1e-9:.3f} .. {got[-1][0] * 1e-9:.3f}" if got else "-"
            print(f"| `{topic}` | {len(got)} | {span} |")
    finally:
        if client is not None:
            client.close()
        view.send_signal(signal.SIGINT)
        view.wait(timeout=10)


if __name__ == "__main__":
    main()
