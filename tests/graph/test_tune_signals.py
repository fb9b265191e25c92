"""Killing ``auv-tuner tune`` takes everything it started with it, and Ctrl-C ends it cleanly.

The tuner runs as ``python -m tuner tune`` with a marker in its environment; every process it
starts (pool workers, the multiprocessing resource tracker, graph nodes) inherits the
environment, so a scan of ``/proc/<pid>/environ`` finds them whatever their parent is now.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path

import pytest
from conftest import wait_for

pytestmark = [
    pytest.mark.graph,
    pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc scan"),
]

ROOT = Path(__file__).resolve().parents[2]
DEADLINE = 3.0  # wall [s] from the signal until nothing of the tuner is left


def marked(marker: str) -> list[int]:
    """Pids of live processes whose environment holds ``TUNE_TEST_MARK=<marker>``."""
    needle = f"TUNE_TEST_MARK={marker}".encode()
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            env = (entry / "environ").read_bytes()
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if needle in env.split(b"\0") and state != "Z":
            found.append(int(entry.name))
    return found


def start_tuner(
    tmp_path: Path, marker: str, *args: str, group: bool = False
) -> subprocess.Popen[bytes]:
    env = {**os.environ, "TUNE_TEST_MARK": marker, "PYTHONPATH": str(ROOT)}
    argv = [sys.executable, "-m", "tuner", "tune", "--controller", "ts_flc", "--particles", "2",
            "--generations", "1", "--workers", "2", "--end-time", "60", "--out", str(tmp_path),
            "--no-progress", *args]  # fmt: skip
    return subprocess.Popen(argv, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, process_group=0 if group else None)  # fmt: skip


def graphs_running(tmp_path: Path) -> bool:
    return len(list(tmp_path.glob("*_runs/*/a1/launcher.log"))) >= 2


def read_to_end(stream, out: list[bytes]) -> threading.Thread:
    thread = threading.Thread(target=lambda: out.append(stream.read()), daemon=True)
    thread.start()
    return thread


@pytest.mark.parametrize(
    ("sig", "mode"),
    [
        (signal.SIGKILL, "composed"),
        (signal.SIGKILL, "process"),
        (signal.SIGTERM, "composed"),
        (signal.SIGINT, "process"),
        (signal.SIGINT, "composed-group"),
    ],
    ids=["sigkill-composed", "sigkill-process", "sigterm-composed", "sigint-process",
         "ctrl-c-to-the-group"],
)  # fmt: skip
def test_killing_the_tuner_leaves_nothing_behind(tmp_path: Path, sig: signal.Signals, mode: str):
    marker, group = uuid.uuid4().hex, mode.endswith("-group")  # group: a terminal's Ctrl-C
    proc = start_tuner(tmp_path, marker, "--mode", mode.removesuffix("-group"), group=group)
    out: list[bytes] = []
    err: list[bytes] = []
    readers = [read_to_end(proc.stdout, out), read_to_end(proc.stderr, err)]
    try:
        assert wait_for(lambda: graphs_running(tmp_path), timeout=120.0), "no graph started"
        time.sleep(0.5)  # the graphs are past their start-up
        before = marked(marker)
        assert len(before) >= 4, before  # tuner, 2 workers, resource tracker (+ nodes)
        t0 = time.monotonic()
        if group:
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        gone = wait_for(lambda: not marked(marker), timeout=DEADLINE)
        left = marked(marker)
        for reader in readers:  # every holder of the tuner's stdout/stderr is gone: EOF
            reader.join(timeout=max(0.1, DEADLINE + 0.5 - (time.monotonic() - t0)))
        assert gone, f"still alive {DEADLINE} s after {sig.name}: {left} of {before}"
        assert not any(r.is_alive() for r in readers), "a reader of the tuner's output hangs"
        code = proc.wait(timeout=1.0)
    finally:
        for pid in marked(marker):
            os.kill(pid, signal.SIGKILL)
        proc.kill()
    text = err[0].decode() if err else ""
    if sig == signal.SIGKILL:
        assert code == -signal.SIGKILL
    else:
        assert code == 130, text
        assert "Traceback" not in text, text
        assert text.strip().splitlines()[-1].startswith("interrupted after "), text
        assert text.strip().endswith("; resume with --resume"), text
