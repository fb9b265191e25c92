"""Sensors that lie, in the graph: the odometry carries the measured state, odom/truth and
odom_ned/truth the true one; the bag holds both, the scorer reads the truth, and the run equals
the plain loop with the same sensor seed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from graph_helpers import RESPONDER_SOURCES, Responder, odom_state, spin_until
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter

from auv_bag import open_bag
from auv_contract.interface import ODOM_NED_TRUTH
from auv_contract.ros.qos import msg_class, qos_profile
from auv_launch import load_description
from auv_launch.launch import launch
from auv_score.bagdata import load_run
from auv_score.summary import summarize
from auv_sim_node.ros.node import SimNode
from auv_sim_node.sensors import SensorConfig
from auv_studies.missions import param_file
from auv_studies.sensor_runs import sensor_overrides
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission

pytestmark = pytest.mark.graph

GRAPH = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs" / "spiral_dive.yaml"
END = 20.0
SENSORS = SensorConfig(depth_noise=0.03, yaw_noise=math.radians(0.5), latency_ticks=1, seed=7)


def test_noisy_run_records_truth_and_measurement_and_equals_the_plain_loop(ros_domain, tmp_path):
    result = launch(
        load_description(GRAPH),
        mode="process",
        run_dir=tmp_path,
        overrides={"auv_sim.end_time": END, **sensor_overrides(SENSORS)},
        timeout=120,
    )
    assert result.ok, result.message
    bag_path = tmp_path / "spiral_dive.mcap"
    counts = {t.name: t.message_count for t in open_bag(bag_path).topics}
    ticks = round(END / 0.05) + 1
    for topic in ("/odom", "/odom_ned", "/odom/truth", "/odom_ned/truth"):
        assert counts[topic] == ticks, topic

    f = param_file("sifoflc_cascade")  # the graph's default set
    spec = MissionSpec(heading=axis_setup_from_files(f), depth=axis_setup_from_files(f),
                       end_time=END, sensors=SENSORS)  # fmt: skip
    ref = run_mission(spec)
    truth = load_run(bag_path)  # the scorer's default: the truth twin when the bag has it
    seen = load_run(bag_path, truth=False)
    assert truth.odom_topic == "/odom_ned/truth" and seen.odom_topic == "/odom_ned"
    lin = [0, 1, 2, 6, 7, 8, 9, 10, 11]
    assert np.array_equal(truth.state[:, lin], ref.state[:, lin])
    assert np.allclose(truth.state[:, 3:6], ref.state[:, 3:6], atol=1e-12, rtol=0)
    assert np.array_equal(seen.state[:, lin], ref.measured[:, lin])
    assert np.allclose(seen.state[:, 3:6], ref.measured[:, 3:6], atol=1e-12, rtol=0)
    assert np.array_equal(truth.stern[:-1], ref.stern[:-1])
    assert np.array_equal(truth.rudder[:-1], ref.rudder[:-1])
    # the measurement is noisy and one tick late; the truth is not
    err = seen.state[1:, 2] - truth.state[:-1, 2]
    assert 0.02 < float(np.std(err)) < 0.04
    assert summarize(truth).fitness == pytest.approx(summarize(ref.to_run()).fitness, rel=1e-9)
    enu = load_run(bag_path, odom_topic="/odom", frame="enu")
    assert enu.odom_topic == "/odom/truth"
    assert np.allclose(enu.state, truth.state, atol=1e-9, rtol=0)


class LateResponder(Responder):
    """Keeps every odometry message (re-sends too) and leaves tick 3 unanswered once, so the
    simulator re-sends it; records the truth topic beside it."""

    def __init__(self, **kw: object) -> None:
        super().__init__(**kw)
        self.every: list[object] = []
        self.truth: list[object] = []
        self._held = False
        self.create_subscription(msg_class(ODOM_NED_TRUTH), ODOM_NED_TRUTH.name,
                                 self.truth.append, qos_profile(ODOM_NED_TRUTH))  # fmt: skip

    def _on_odom(self, msg: object) -> None:
        self.every.append(msg)
        if msg.header.stamp.nanosec == 150_000_000 and not self._held:
            self._held = True
            return
        super()._on_odom(msg)


def test_a_resent_tick_repeats_its_measurement_and_options_are_read_only(ros_context):
    params = {**RESPONDER_SOURCES, "end_time": 0.5, "resend_after": 0.05,
              **{k.partition(".")[2]: v for k, v in sensor_overrides(SENSORS).items()}}  # fmt: skip
    overrides = [Parameter(k, value=v) for k, v in params.items()]
    sim = SimNode(context=ros_context, parameter_overrides=overrides)
    resp = LateResponder(context=ros_context)
    ex = EventsExecutor(context=ros_context)
    ex.add_node(sim)
    ex.add_node(resp)
    try:
        assert spin_until(ex, lambda: sim.state == "finished", 20.0)
        spin_until(ex, lambda: False, 0.1)
        refused = sim.set_parameters([Parameter("sensors.depth_noise", value=0.5)])[0]
        assert not refused.successful
    finally:
        ex.shutdown(timeout_sec=0.1)
    tick3 = [odom_state(m) for m in resp.every if m.header.stamp.nanosec == 150_000_000]
    assert len(tick3) >= 2 and all(s == tick3[0] for s in tick3)  # the same draw, re-sent
    assert len({m.header.stamp.nanosec for m in resp.odom_ned}) == 11
    truth = {m.header.stamp.nanosec: odom_state(m) for m in resp.truth}
    assert len(truth) == 11 and truth[150_000_000] != tick3[0]  # truth beside the measurement
