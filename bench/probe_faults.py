"""Probe: the hostile tester's faults, tried again on the tree on ``PYTHONPATH`` (before/after).

Each probe runs real graphs (or the command-line tools) several times and prints one line: how
many trials showed the failure, and what the last trial printed. Run it with another tree on
``PYTHONPATH`` for a before/after comparison (only command lines, bags and node classes that
every version has are used).

    PYTHONPATH=. python bench/probe_faults.py [--only stamp,stall,repair,placeholder,spoof,
        gauge,sqlite,inputs]

* ``stamp``: one ``/odom``, ``/odom_ned`` or ``/clock`` message stamped 1e6 s during a 10 s run
  (in-process graph with the recorder): failure = the bag lasts longer than the run, or
  ``auv-score`` refuses it;
* ``stall``: the recorder process stopped (SIGSTOP) for 7 s in a process-mode run (the default
  ``command_timeout`` of 5 s faults it): failure = ``auv-score`` exits 0;
* ``repair``: a finished 300 s bag cut at 72 % (a killed recorder), repaired, scored: failure =
  exit 0 without a truncation line;
* ``placeholder``: a controller started without its type's file; ``run --params`` with a
  duplicated key and with a binary file; a swap guarded by one gain per stage: failure = it runs
  (or the swap is accepted);
* ``spoof``: a node named ``heading_controller`` next to the real one in a process-mode run,
  answering every tick with its own rudder: failure = exit 0;
* ``gauge``: a composed run with an outside rudder publisher that leaves mid-run: failure = the
  final status does not count it;
* ``sqlite``: 16 single-bit flips in the odometry of a sqlite3 copy of a bag: failure = a
  different fitness without an error and without an integrity line;
* ``inputs``: the twelve bad inputs: failure = a traceback or an exit 0.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
GRAPH = ROOT / "auv_launch" / "graphs" / "spiral_dive.yaml"
PY = sys.executable
FAR = 10**15  # 1e6 s [ns]
DUP = (
    "/**:\n  ros__parameters:\n    controller_type: sifoflc\n    structure: cascade\n"
    "    heading:\n      sifoflc:\n        alpha: 0.8\n        alpha: 0.9\n        r: 8.0\n"
    "    cascade_depth:\n      sifoflc: {alpha: 0.6, r: -1.5}\n"
    "    cascade_pitch:\n      sifoflc: {alpha: 1.4, r: -1.2}\n"
)
SPOOFER = """
import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
from nav_msgs.msg import Odometry
rclpy.init(args=[])  # drops the launcher's -r __node:=spoofer: takes the controller's name
node = Node("heading_controller")
pub = node.create_publisher(JointState, "fins/rudder_cmd", 10)
def answer(msg):
    pub.publish(JointState(header=msg.header, name=["rudder"], position=[0.2], velocity=[0.0],
                           effort=[0.0]))
node.create_subscription(Odometry, "odom_ned", answer, 10)
try:
    rclpy.spin(node)
except BaseException:
    pass
"""


NEUTRAL = tempfile.gettempdir()
"""Working folder of every child (``python -m`` puts it first on sys.path: no tree there, so the
children import the tree on PYTHONPATH)."""


def _run(*args: str, timeout: float = 300.0, **kw: Any) -> subprocess.CompletedProcess:
    kw.setdefault("cwd", NEUTRAL)
    return subprocess.run([PY, *args], capture_output=True, text=True, timeout=timeout, **kw)


def _last(text: str) -> str:
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    return lines[-1][:160] if lines else ""


def _report(name: str, trials: int, failed: int, detail: str) -> None:
    print(f"{name:12s} trials {trials:2d}  failures {failed:2d}  | {detail}", flush=True)


def _score(bag: Path, *extra: str) -> tuple[int, str]:
    """``auv-score BAG``'s exit code and output (stdout, then stderr)."""
    res = _run("-m", "auv_score", str(bag), *extra)
    return res.returncode, res.stdout + res.stderr


def _score_json(bag: Path) -> tuple[int, dict]:
    """``auv-score BAG --json``: exit code and the bag's row (``summary`` None on an error)."""
    res = _run("-m", "auv_score", str(bag), "--json")
    try:
        return res.returncode, json.loads(res.stdout)[0]
    except (ValueError, IndexError):
        return res.returncode, {"summary": None}


# -- stamp ----------------------------------------------------------------------------------
def probe_stamp(tmp: Path) -> None:
    import rclpy
    from rclpy.context import Context
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from auv_bag import open_bag
    from auv_bag.ros.recorder_node import RecorderNode
    from auv_contract import convert
    from auv_contract.interface import (
        CLOCK,
        FIN_RUDDER,
        FIN_STERN,
        ODOM,
        ODOM_NED,
        RUDDER_CMD,
        STERN_CMD,
    )
    from auv_contract.ros.qos import msg_class, qos_profile
    from auv_launch.domains import allocate_domain
    from auv_sim_node.ros.node import SimNode
    from guidance_node.ros.node import GuidanceNode

    class Answer(Node):
        def __init__(self, **kw: Any) -> None:
            super().__init__("answer", **kw)
            self.ticks = 0
            self.r = self.create_publisher(msg_class(RUDDER_CMD), RUDDER_CMD.name, 10)
            self.s = self.create_publisher(msg_class(STERN_CMD), STERN_CMD.name, 10)
            self.create_subscription(msg_class(ODOM_NED), ODOM_NED.name, self._on, 10)

        def _on(self, msg: Any) -> None:
            self.ticks += 1
            self.r.publish(convert.fin_command(FIN_RUDDER, 0.0, msg.header.stamp))
            self.s.publish(convert.fin_command(FIN_STERN, 0.0, msg.header.stamp))

    failed, details = 0, []
    topics = {"/odom": ODOM, "/odom_ned": ODOM_NED, "/clock": CLOCK}
    for k, (name, topic) in enumerate(topics.items()):
        ctx, lease = Context(), allocate_domain()
        rclpy.init(context=ctx, domain_id=lease.__enter__().domain_id)
        out = tmp / f"stamp{k}.mcap"
        try:
            sim = SimNode(context=ctx, parameter_overrides=[
                Parameter("end_time", value=10.0), Parameter("min_subscribers", value=4),
                Parameter("wait_recorder", value=True), Parameter("rudder_source", value="answer"),
                Parameter("stern_source", value="answer")])  # fmt: skip
            answer = Answer(context=ctx)
            rec = RecorderNode(
                context=ctx, parameter_overrides=[Parameter("output", value=str(out))]
            )
            rogue = Node("stamp_rogue", context=ctx)
            pub = None  # made mid-run: a second /clock before the first tick may be refused
            nodes = [sim, GuidanceNode(context=ctx), answer, rec, rogue]
            ex = EventsExecutor(context=ctx)
            for n in nodes:
                ex.add_node(n)
            deadline, sent = time.monotonic() + 60.0, False
            while not rec.done and time.monotonic() < deadline:
                if pub is None and answer.ticks >= 10:
                    pub = rogue.create_publisher(msg_class(topic), topic.name, qos_profile(topic))
                if not sent and pub is not None and pub.get_subscription_count():
                    pub.publish(
                        convert.clock_bytes(FAR)
                        if name == "/clock"
                        else convert.odometry_ned_bytes((0.0,) * 12, FAR)
                    )
                    sent = True
                ex.spin_once(timeout_sec=0.01)
            ex.shutdown(timeout_sec=0.1)
            for n in reversed(nodes):
                n.destroy_node()
        finally:
            rclpy.try_shutdown(context=ctx)
            lease.__exit__(None, None, None)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            bag = open_bag(out)
            expected = bag.metadata_record("auv_bag/expected") or {}
        code, _ = _score(out, "--steady-window", "1")
        bad = bag.duration_ns > 11e9 or code != 0
        failed += bad
        details.append(
            f"{name}: bag {bag.duration_ns / 1e9:.2f} s, expected end "
            f"{int(expected.get('end_ns', 0)) / 1e9:.2f} s, score exit {code}"
        )
    _report("stamp", len(topics), failed, "; ".join(details))


# -- stall ----------------------------------------------------------------------------------
def _recorder_pid(marker: str) -> int:
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                args = (entry / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if b"auv_bag" in args and any(marker.encode() in a for a in args):
                return int(entry.name)
    return -1


def probe_stall(tmp: Path, trials: int = 2) -> None:
    failed, detail = 0, ""
    for k in range(trials):
        run = tmp / f"stall{k}"
        proc = subprocess.Popen(
            [PY, "-m", "auv_launch", str(GRAPH), "--run-dir", str(run), "-p",
             "auv_sim.end_time:=300.0"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=NEUTRAL,
        )  # fmt: skip
        bag = run / "spiral_dive.mcap"
        deadline = time.monotonic() + 60.0
        while (not bag.exists() or bag.stat().st_size < 100_000) and time.monotonic() < deadline:
            time.sleep(0.02)
        pid = _recorder_pid(str(run))
        os.kill(pid, signal.SIGSTOP)
        time.sleep(7.0)
        os.kill(pid, signal.SIGCONT)
        proc.communicate(timeout=120)
        code, text = _score(bag)
        failed += code == 0
        said = next((ln for ln in text.splitlines() if ln.startswith("unfinished:")), "")
        detail = (
            f"launch exit {proc.returncode}; score exit {code}; "
            f"{said[:200] if said else 'no verdict line: ' + _last(text)}"
        )
    _report("stall", trials, failed, detail)


# -- repair ---------------------------------------------------------------------------------
def probe_repair(tmp: Path) -> None:
    res = _run("-m", "tuner", "run", "--name", "full", "--out", str(tmp), "--mode", "composed",
               "--no-plots", "--no-progress")  # fmt: skip
    assert res.returncode == 0, res.stderr
    data = (tmp / "full" / "spiral_dive.mcap").read_bytes()
    cut = tmp / "killed.mcap"
    cut.write_bytes(data[: int(len(data) * 0.72)])
    fixed = tmp / "repaired.mcap"
    _run("-m", "tuner", "bag", "repair", str(cut), str(fixed))
    code, text = _score(fixed)
    fitness = next((ln.split()[-1] for ln in text.splitlines() if ln.startswith("fitness")), "?")
    flagged = "truncated" in text
    gap = "gap:" in text
    _report(
        "repair", 1, int(code == 0 and not flagged),
        f"fitness {fitness}, exit {code}, truncation line {'yes' if flagged else 'no'}, "
        f"gap line {'yes' if gap else 'no'}",
    )  # fmt: skip


# -- placeholder ----------------------------------------------------------------------------
def probe_placeholder(tmp: Path) -> None:
    results = []
    proc = subprocess.Popen([PY, "-m", "auv_control_node", "heading"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=NEUTRAL)  # fmt: skip
    try:
        proc.wait(timeout=4.0)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    ran = proc.returncode == 0
    results.append(("start without a file", ran, f"exit {proc.returncode}: {_last(err)}"))
    dup = tmp / "dup.yaml"
    dup.write_text(DUP)
    garbage = tmp / "garbage.yaml"
    garbage.write_bytes(bytes(range(256)) * 16)  # not UTF-8 from byte 128 on
    for label, path in (("run --params duplicated key", dup), ("run --params binary", garbage)):
        res = _run("-m", "tuner", "run", "--params", str(path), "--end-time", "10", "--mode",
                   "composed", "--no-plots", "--no-progress", "--out", str(tmp / "p"))  # fmt: skip
        results.append((label, res.returncode == 0, f"exit {res.returncode}: {_last(res.stderr)}"))
    from auv_launch.domains import allocate_domain

    with allocate_domain() as lease:
        env = {**os.environ, "ROS_DOMAIN_ID": str(lease.domain_id)}
        res = _run("-c", _SWAP_PROBE, timeout=120, env=env)
    accepted = res.stdout.strip().endswith("True")
    results.append(("swap, one gain per stage", accepted, _last(res.stdout or res.stderr)))
    failed = sum(bad for _, bad, _ in results)
    _report("placeholder", len(results), failed, "; ".join(f"{a}: {c}" for a, _, c in results))


_SWAP_PROBE = """
import rclpy
from rclpy.parameter import Parameter
from auv_control_node.paramfile import packaged_param_file
from auv_control_node.ros.node import DepthControllerNode
rclpy.init()
f = str(packaged_param_file("sifoflc").with_name("sifoflc_cascade.yaml"))
node = DepthControllerNode(cli_args=["--ros-args", "--params-file", f])
r = node.set_parameters([Parameter("cascade_depth.fopid.kp", value=0.0),
                         Parameter("cascade_pitch.fopid.kp", value=0.0),
                         Parameter("controller_type", value="fopid")])
print((r[-1].reason or "accepted")[:100], r[-1].successful)
"""


# -- spoof ----------------------------------------------------------------------------------
def probe_spoof(tmp: Path, trials: int = 4) -> None:
    script = tmp / "spoofer.py"
    script.write_text(SPOOFER)
    graph = tmp / "spoofed.yaml"
    graph.write_text(
        GRAPH.read_text()
        + f"  spoofer:\n    cmd: ['${{python}}', '{script}']\n    required: false\n"
    )
    failed, detail = 0, ""
    for k in range(trials):
        run = tmp / f"spoof{k}"
        res = _run("-m", "auv_launch", str(graph), "--run-dir", str(run), "--json",
                   "-p", "auv_sim.end_time:=20.0", "-p", "auv_sim.min_subscribers:=6")  # fmt: skip
        line = next((ln for ln in res.stdout.splitlines() if ln.startswith("{")), "{}")
        message = json.loads(line).get("message", "")
        failed += res.returncode == 0
        detail = f"exit {res.returncode}: {message.splitlines()[0][:120] if message else ''}"
    _report("spoof", trials, failed, detail)


# -- gauge ----------------------------------------------------------------------------------
def probe_gauge(tmp: Path) -> None:
    import rclpy
    from rclpy.context import Context
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node

    from auv_bag import open_bag
    from auv_contract import convert
    from auv_contract.interface import FIN_RUDDER, ODOM, RUDDER_CMD
    from auv_contract.ros.qos import msg_class, qos_profile
    from auv_launch import launch
    from auv_launch.domains import allocate_domain

    lease = allocate_domain()
    domain = lease.__enter__().domain_id
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = Node("visitor", context=ctx)
    pub = node.create_publisher(msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD))
    state = {"n": 0, "gone": False}

    def on_odom(msg: Any) -> None:
        state["n"] += 1
        if not state["gone"]:
            pub.publish(convert.fin_command(FIN_RUDDER, 0.2, msg.header.stamp))
            if state["n"] >= 2000:
                state["gone"] = True
                node.destroy_publisher(pub)

    node.create_subscription(msg_class(ODOM), ODOM.name, on_odom, qos_profile(ODOM))
    ex = EventsExecutor(context=ctx)
    ex.add_node(node)
    box: dict[str, Any] = {}
    overrides = {"auv_sim.end_time": 600.0, "auv_sim.min_subscribers": 6}
    graph = threading.Thread(target=lambda: box.update(r=launch(
        GRAPH, mode="composed", run_dir=tmp / "gauge", overrides=overrides, domain_id=domain,
        timeout=120.0)))  # fmt: skip
    graph.start()
    while graph.is_alive():
        ex.spin_once(timeout_sec=0.01)
    graph.join()
    ex.shutdown(timeout_sec=0.1)
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    lease.__exit__(None, None, None)
    bag = open_bag(tmp / "gauge" / "spiral_dive.mcap")
    final = [bag.decode(m) for m in bag.messages("/sim/status")][-1]
    values = {kv.key: kv.value for kv in final.values if "foreign" in kv.key}
    counted = int(values.get("foreign_publishers_seen", values.get("foreign_publishers", "0")))
    _report("gauge", 1, int(counted < 1), f"left: {state['gone']}; final status {values}")


# -- sqlite ---------------------------------------------------------------------------------
def probe_sqlite(tmp: Path, flips: int = 16) -> None:
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Rosbag2Writer
    from rosbags.typesys import Stores, get_typestore

    from auv_bag import open_bag

    res = _run("-m", "tuner", "run", "--name", "db", "--out", str(tmp), "--mode", "composed",
               "--no-plots", "--no-progress", "--end-time", "60")  # fmt: skip
    assert res.returncode == 0, res.stderr
    source = open_bag(tmp / "db" / "spiral_dive.mcap")
    db = tmp / "run_db3"
    store = get_typestore(Stores.ROS2_JAZZY)
    with Rosbag2Writer(db, version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        conns = {t.name: writer.add_connection(t.name, t.msg_type, typestore=store)
                 for t in source.topics}  # fmt: skip
        for msg in source.messages():
            writer.write(conns[msg.topic], msg.log_time_ns, msg.data)
    base = _score_json(db)[1]["summary"]["fitness"]
    rng = random.Random(7)
    silent = caught = same = 0
    noted = True
    for k in range(flips):
        copy = tmp / f"flip{k}"
        shutil.copytree(db, copy)
        with sqlite3.connect(next(copy.glob("*.db3"))) as con:
            (tid,) = con.execute("SELECT id FROM topics WHERE name = '/odom_ned'").fetchone()
            rows = con.execute(
                "SELECT id, data FROM messages WHERE topic_id = ?", (tid,)
            ).fetchall()
            rowid, data = rows[rng.randrange(len(rows))]
            data = bytearray(data)
            bit = rng.randrange(len(data) * 8)
            data[bit // 8] ^= 1 << (bit % 8)
            con.execute("UPDATE messages SET data = ? WHERE id = ?", (bytes(data), rowid))
        code, row = _score_json(copy)
        if row.get("summary") is None or code != 0:
            caught += 1
            continue
        noted = noted and "cannot be verified" in str(row.get("integrity", ""))
        if row["summary"]["fitness"] != base:
            silent += 1
        else:
            same += 1
    _report(
        "sqlite", flips, 0 if noted else silent,
        f"fitness changed without an error {silent}, error {caught}, unchanged {same}; "
        f"integrity line {'says cannot be verified' if noted else 'absent'}",
    )  # fmt: skip


# -- inputs ---------------------------------------------------------------------------------
def probe_inputs(tmp: Path) -> None:
    import yaml

    binary = tmp / "binary.yaml"
    binary.write_bytes(bytes(range(256)) * 16)
    existing = tmp / "existing"
    existing.write_text("a file\n")
    bag = tmp / "ok"
    _run("-m", "tuner", "run", "--name", "ok", "--out", str(tmp), "--mode", "composed",
         "--no-plots", "--no-progress", "--end-time", "20")  # fmt: skip
    bag = tmp / "ok" / "spiral_dive.mcap"
    vehicle = yaml.safe_load(
        (ROOT / "auv_sim_node" / "data" / "remus100_prestero.yaml").read_text()
    )
    for entry in vehicle.values():
        entry.pop("bounds", None)
    vehicle["Mqq"]["value"] = -1e308
    bare = tmp / "vehicle.yaml"
    bare.write_text(yaml.safe_dump(vehicle))
    cases = [
        ("score --profile <binary>", ["-m", "auv_score", str(bag), "--profile", str(binary)]),
        ("score --plot <file>", ["-m", "auv_score", str(bag), "--plot", str(existing)]),
        ("tune --out <file>", ["-m", "tuner", "tune", "--out", str(existing), "--generations",
                               "0", "--particles", "1", "--end-time", "10"]),
        ("auv-launch <binary>", ["-m", "auv_launch", str(binary)]),
        ("tune --name ../../../x", ["-m", "tuner", "tune", "--name", "../../../x", "--out",
                                    str(tmp / "a" / "b" / "c" / "t"), "--generations", "0",
                                    "--particles", "1", "--end-time", "10", "--workers", "1"]),
        ("auv-launch --timeout -1", ["-m", "auv_launch", str(GRAPH), "--timeout", "-1",
                                     "--run-dir", str(tmp / "l"), "-p",
                                     "auv_sim.end_time:=5.0"]),
        ("run --end-time inf", ["-m", "tuner", "run", "--end-time", "inf", "--out",
                                str(tmp / "r"), "--no-plots", "--no-progress", "--mode",
                                "composed"]),
        ("recorder unknown type", ["-m", "auv_bag", "--ros-args", "-p",
                                   f"output:={tmp / 'u.mcap'}", "-p",
                                   "topics:=[odom, /x:foo_msgs/msg/Nope]"]),
        ("vehicle without bounds", ["-m", "auv_sim_node", "--ros-args", "-p",
                                    f"vehicle_file:={bare}", "-p", "end_time:=1.0"]),
    ]  # fmt: skip
    failed, lines = 0, []
    for label, argv in cases:
        try:
            res = _run(*argv, timeout=20.0)
            code, err = res.returncode, res.stderr
        except subprocess.TimeoutExpired:
            code, err = None, "still running after 20 s (accepted)"
        errors = [ln for ln in err.splitlines() if ln.startswith("error:")]
        good = code == 2 and len(errors) == 1 and "Traceback" not in err
        failed += not good
        kind = "traceback" if "Traceback" in err else f"exit {code}"
        lines.append(f"{label}: {'one error line' if good else kind}")
    escaped = tmp / "a" / "x.jsonl"  # where ../../../x from --out a/b/c/t lands
    note = f"; wrote {escaped.relative_to(tmp)} outside --out" if escaped.exists() else ""
    _report("inputs", len(cases), failed, "; ".join(lines) + note)


PROBES = {
    "stamp": probe_stamp,
    "stall": probe_stall,
    "repair": probe_repair,
    "placeholder": probe_placeholder,
    "spoof": probe_spoof,
    "gauge": probe_gauge,
    "sqlite": probe_sqlite,
    "inputs": probe_inputs,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default=",".join(PROBES), help="comma-separated probe names")
    args = ap.parse_args()
    print(f"PYTHONPATH={os.environ.get('PYTHONPATH', '')}", flush=True)
    for name in args.only.split(","):
        with tempfile.TemporaryDirectory(prefix=f"probe-{name}-") as tmp:
            PROBES[name](Path(tmp))


if __name__ == "__main__":
    main()
