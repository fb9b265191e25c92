"""Heading and depth controller nodes: odometry and references in, one fin command per control tick.

Thin by design: the law is :class:`auv_control_node.axis.AxisController`. This module translates
messages, parameters and time.

Parameters: the run settings of :class:`~auv_control_node.axis.AxisConfig` (``controller_type``,
``control_period``, ``structure``, ...) and, for every stage of the axis and every controller type,
``<stage>.<type>.<field>`` (e.g. ``heading.sifoflc.alpha``, ``depth.fopid.kp``,
``cascade_pitch.ts_flc.r``), so one parameter file can hold every type and a runtime swap of
``controller_type`` finds its parameters already declared. Changes are validated when set (a bad
value is refused with a reason, the old one kept; so is a change that would leave the axis
uncontrolled or unstable, :mod:`auv_control_node.safety`, unless ``unsafe_gains``) and applied at
the next control tick, bumplessly.

No placeholder gains: the node starts only if its active type is complete, i.e. every
placeholder field of that type (:func:`auv_control_node.swap.missing_fields`: the gains, whose
code defaults are zeros and r = 1) was given for every stage of the axis, from a
``--params-file`` or an override; otherwise it ends at start-up with ``error: ...`` naming the
fields and the file to load (exit code 2). Swaps: ``controller_type`` may only name a type that
is complete in the same sense (files, overrides, earlier runtime sets, or the same set call);
any other swap is refused with a reason that names the fields and the file. A node meant to swap
is started with the parameter file of every type it may swap to (``--params-file`` repeated; the
last one sets ``controller_type``). The swap itself is a bumpless transfer
(``swap_blend_time``) in the law.

Timing, event-driven in every time mode of the simulator (lockstep or real time): the node answers
each odometry tick whose stamp is a multiple of ``control_period`` once both the odometry and the
reference of that stamp are in, with a command stamped like the tick. A repeated tick gets the same
command again (the law is not stepped twice). No timer races the simulator's clock: the tick
period and the time mode are the simulator's alone. So ``control_period`` is checked against the
tick where both are known, here: the first two odometry stamps give the tick, and a period that
is not a whole multiple of it (0.07 s on a 0.05 s tick would never answer tick 1, and the
simulator would time out) logs ``error: ...`` and stops the node with ``exit_code`` 2, which the
launcher reports as the node's death.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_contract import convert
from auv_contract.cdr import decode_odometry
from auv_contract.errors import ConfigError
from auv_contract.frames import euler_from_quat
from auv_contract.interface import (
    FIN_RUDDER,
    FIN_STERN,
    ODOM_NED,
    REF_DEPTH,
    REF_YAW,
    REFERENCE,
    RUDDER_CMD,
    STERN_CMD,
)
from auv_contract.nodecli import NodeUsage, command_line, param_group, render_usage
from auv_contract.ros.bus import Inlet, Outlet
from auv_contract.ros.declare import ConfigParameters, warn_undeclared_overrides
from auv_contract.ros.spin import run_nodes
from auv_control_node.aids import IntegralConfig
from auv_control_node.axis import (
    ALL_STAGES,
    INTEGRAL,
    STAGES,
    AxisConfig,
    AxisController,
    Measurement,
)
from auv_control_node.registry import CONTROLLER_TYPES, config_class
from auv_control_node.safety import OVERRIDE, review
from auv_control_node.swap import missing_fields, refusal


def measurement(data: bytes) -> tuple[int, Measurement]:
    """(stamp [ns], yaw/depth/pitch/forward speed/roll/body rates q, r) of a serialized ``odom_ned``
    Odometry (the last one is remembered: both controllers of a composed graph get the same
    bytes)."""
    if data is _LAST[0]:
        return _LAST[1]
    stamp, pose, twist = decode_odometry(data)
    phi, theta, psi = euler_from_quat(pose[3:7])
    out = stamp, Measurement(psi=psi, z=pose[2], theta=theta, u=twist[0], phi=phi, q=twist[4],
                             r=twist[5])  # fmt: skip
    _LAST[:] = data, out
    return out


_LAST: list = [None, None]  # (bytes, measurement of them)


class ControllerNode(Node):
    """One axis controller (see the module docstring)."""

    def __init__(self, node_name: str, axis: str, **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self.axis = axis
        self._axis_cfg = ConfigParameters(self, AxisConfig)
        structure = self._axis_cfg.current.structure if axis == "depth" else "direct"
        self._params = {
            (stage, t): ConfigParameters(self, config_class(t), prefix=f"{stage}.{t}.")
            for stage in STAGES[(axis, structure)]
            for t in CONTROLLER_TYPES
        }
        self._integrals = {
            stage: ConfigParameters(self, IntegralConfig, prefix=f"{stage}.{INTEGRAL}.")
            for stage in STAGES[(axis, structure)]
        }
        used = {stage for stage, _ in self._params}  # every parameter declared before the check
        warn_undeclared_overrides(self, ignore=tuple(f"{s}." for s in ALL_STAGES if s not in used))
        given: dict[str, dict[str, Any]] = {}
        for (stage, t), binding in self._params.items():
            given.setdefault(stage, {})[t] = binding.current
        for stage, binding in self._integrals.items():
            given.setdefault(stage, {})[INTEGRAL] = binding.current
        self.law = AxisController(axis, self._axis_cfg.current, given)
        self._watch_loaded()
        self._period_ns = round(self._axis_cfg.current.control_period * 1e9)
        topic, self._joint = (
            (RUDDER_CMD, FIN_RUDDER) if axis == "heading" else (STERN_CMD, FIN_STERN)
        )
        self._pub = Outlet(self, topic)  # raw CDR (on the composed graph's bus)
        self._encoder = convert.fin_command_codec(self._joint)
        self._odom: dict[int, Measurement] = {}
        self._refs: dict[int, tuple[float, float, float, float]] = {}
        self._answered: tuple[int, float] | None = None
        self._first_stamp: int | None = None
        self._tick_ok = False  # until the second odometry stamp showed a tick that fits
        self.done, self.exit_code = False, 0
        self.commands = 0
        self.swaps: list[tuple[int, str, str]] = []  # (stamp [ns], from, to) of applied swaps
        # raw CDR in, decoded by auv_contract.convert (the per-tick hot path)
        self._inlets = (Inlet(self, ODOM_NED, self._on_odom), Inlet(self, REFERENCE, self._on_ref))
        self.get_logger().info(
            f"{axis}: {self.law.active_type}, period {self._axis_cfg.current.control_period} s"
        )

    # -- inputs --------------------------------------------------------------------------------
    def _on_odom(self, data: bytes) -> None:
        stamp, meas = measurement(data)
        if not self._tick_ok and (self.done or not self._check_tick(stamp)):
            return
        if stamp % self._period_ns:
            return  # not a control tick of this node
        if self._answered is not None and self._answered[0] == stamp:
            self._publish(stamp, self._answered[1])  # a repeated tick: same answer, no step
            return
        self._odom[stamp] = meas
        self._try(stamp)

    def _check_tick(self, stamp: int) -> bool:
        """Whether to go on: at the second odometry stamp, the tick it shows must be a multiple
        of ``control_period`` or divide it (a tick missed by a late joiner is not a refusal)."""
        if self._first_stamp is None or stamp <= self._first_stamp:
            self._first_stamp = stamp if self._first_stamp is None else self._first_stamp
            return True
        tick, self._tick_ok = stamp - self._first_stamp, True
        if self._period_ns % tick == 0 or tick % self._period_ns == 0:
            return True
        period = self._axis_cfg.current.control_period
        self.get_logger().error(
            f"error: control_period = {period} s is not a whole multiple of the simulator's tick "
            f"({tick / 1e9:g} s, from the odometry stamps)"
        )
        self.done, self.exit_code, self._tick_ok = True, 2, False
        return False

    def _on_ref(self, data: bytes) -> None:
        stamp, values = convert.decode_reference(data)
        ref = (  # positions and rates (the rates feed the optional feed-forward)
            *values.get(REF_DEPTH, (float("nan"), 0.0)),
            *values.get(REF_YAW, (float("nan"), 0.0)),
        )
        self._refs.setdefault(stamp, ref)
        self._try(stamp)

    def _try(self, stamp: int) -> None:
        if stamp in self._odom and stamp in self._refs:
            meas, ref = self._odom.pop(stamp), self._refs.pop(stamp)
            depth_ref, depth_rate, yaw_ref, yaw_rate = ref
            if self._odom or self._refs:  # usually empty or the next tick's references only
                self._prune(stamp)
            if self._changed:  # the per-tick path: nothing was set since the last tick
                self._apply_pending(stamp)
            angle = self.law.step(
                meas, depth_ref, yaw_ref, depth_rate=depth_rate, yaw_rate=yaw_rate
            )
            self._answered = (stamp, angle)
            self._publish(stamp, angle)

    def _prune(self, stamp: int) -> None:
        for buf in (self._odom, self._refs):
            if buf:  # usually empty or the next tick's references only
                for old in [k for k in buf if k < stamp]:
                    del buf[old]

    def _publish(self, stamp_ns: int, angle: float) -> None:
        self.commands += 1
        self._pub.publish(self._encoder.encode(stamp_ns, (float(angle),)))

    # -- parameters ----------------------------------------------------------------------------
    def _watch_loaded(self) -> None:
        """Note the stage parameters given at start-up; refuse to start on, or swap to, a type
        with placeholder gains.

        Raises:
            ConfigError: The active type is not complete (the node does not start).
        """
        self._structure = self._axis_cfg.current.structure  # names the file in a refusal
        self._loaded = {  # names given by a file or an override (not code defaults)
            name for name in (getattr(self, "_parameter_overrides", {}) or {}) if "." in name
        }
        self._changed = False  # a parameter was set since the last _apply_pending
        active = self.law.active_type
        missing = missing_fields(self.law.stages, active, self._loaded)
        if missing:
            what = f"{self.get_name()}: starting with controller_type = {active!r}"
            raise ConfigError(refusal(active, missing, structure=self._structure, what=what))
        self.add_on_set_parameters_callback(self._check_swap)
        self.add_post_set_parameters_callback(self._note_loaded)

    def _check_swap(self, params: list[Parameter]) -> SetParametersResult:
        """Refuse ``controller_type`` naming a type that is not complete (placeholder gains),
        and any change that leaves the axis uncontrolled or unstable
        (:mod:`auv_control_node.safety`)."""
        for p in params:
            if p.name == "controller_type" and p.value in CONTROLLER_TYPES:
                given = self._loaded | {q.name for q in params}
                missing = missing_fields(self.law.stages, p.value, given)
                if missing and p.value != self.get_parameter("controller_type").value:
                    reason = refusal(p.value, missing, structure=self._structure)
                    return SetParametersResult(successful=False, reason=reason)
        return self._check_safety(params)

    def _check_safety(self, params: list[Parameter]) -> SetParametersResult:
        values = {n: p.value for n, p in self.get_parameters_by_prefix("").items()}
        verdict = review(self.law, {p.name: p.value for p in params}, values)
        if verdict.overridden:
            self.get_logger().warning(f"{OVERRIDE} override, applied anyway: {verdict.reason}")
        return SetParametersResult(successful=verdict.accepted, reason=verdict.reason)

    def _note_loaded(self, params: list[Parameter]) -> None:
        self._loaded.update(p.name for p in params if "." in p.name)
        self._changed = True  # after the bindings' own callbacks: their pending configs are set

    def _apply_pending(self, stamp: int) -> None:
        self._changed = False
        cfg = self._axis_cfg.take_pending()
        if cfg is not None:
            old = self.law.active_type
            self.law.set_run_config(cfg)
            if cfg.controller_type != old:
                self.swaps.append((stamp, old, cfg.controller_type))
                self.get_logger().info(
                    f"swapped {old} -> {cfg.controller_type} at t = {stamp * 1e-9:.3f} s "
                    f"(blend {cfg.swap_blend_time} s)"
                )
        for (stage, t), binding in self._params.items():
            new = binding.take_pending()
            if new is not None:
                self.law.retune(stage, t, new)
                self.get_logger().info(f"retuned {stage}.{t}")
        for stage, binding in self._integrals.items():
            new = binding.take_pending()
            if new is not None:
                self.law.retune(stage, INTEGRAL, new)
                self.get_logger().info(f"retuned {stage}.{INTEGRAL}")


class HeadingControllerNode(ControllerNode):
    """Yaw error -> rudder (node name ``heading_controller``)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("heading_controller", "heading", **node_kwargs)


class DepthControllerNode(ControllerNode):
    """Depth error -> stern plane (node name ``depth_controller``)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("depth_controller", "depth", **node_kwargs)


NODES = {"heading": HeadingControllerNode, "depth": DepthControllerNode}


_AXIS_SUMMARY: dict[str | None, str] = {
    None: "The heading and depth controllers (SIFOFLC, FOPID or T-S FLC, swappable at runtime), "
    "one node per axis: heading steers yaw with the rudder, depth steers depth with the stern "
    "plane (directly, or in cascade through a pitch command). Each answers every control tick of "
    "the simulator's odometry, once the references of that stamp are in, with one fin command "
    "stamped like the tick. Give the axis first: auv-controller heading --help (or depth) shows "
    "that node alone.",
    "heading": "Yaw error -> rudder: answers each odometry tick that is a control tick (a "
    "multiple of control_period) once the references of that stamp are in, with a rudder "
    "command stamped like the tick (event-driven in every time mode of the simulator).",
    "depth": "Depth error -> stern plane (structure direct, the paper's) or depth error -> pitch "
    "command -> stern plane (structure cascade): answers each control tick once the references "
    "of that stamp are in, with a stern-plane command stamped like the tick.",
}
_NODE_NAMES = {"heading": "heading_controller", "depth": "depth_controller"}


def usage(axis: str | None = None) -> str:
    """The ``auv-controller [heading|depth] --help`` text (parameters from the config classes)."""
    axes = (axis,) if axis else tuple(NODES)
    layouts = [(ax, structure, st) for (ax, structure), st in STAGES.items() if ax in axes]
    stages = [s for s in ALL_STAGES if any(s in st for _, _, st in layouts)]
    pattern = f"{stages[0]}." if len(stages) == 1 else "<stage>."
    groups = [
        param_group("axis (AxisConfig)", AxisConfig),
    ]
    for t in CONTROLLER_TYPES:
        cls = config_class(t)
        groups.append(param_group(f"{t} ({cls.__name__})", cls, prefix=f"{pattern}{t}."))
    groups.append(
        param_group(
            "integral path, beyond the paper (IntegralConfig; off while ki = 0)",
            IntegralConfig,
            prefix=f"{pattern}{INTEGRAL}.",
        )
    )
    notes = [
        "Every controller type's parameters are declared for every stage of the axis, so one "
        "file holds them all and a runtime swap of controller_type (ros2 param set /<node> "
        "controller_type fopid) finds them in place; changes are validated when set and applied "
        "at the next control tick.",
        "No placeholder gains: the active type, and any type swapped to, must have every gain "
        "field (SIFOFLC alpha, r; FOPID kp, ki, kd, lam, mu; T-S FLC r) given for every stage, "
        "from a --params-file or -p; else the node exits 2 at start-up (the swap is refused) "
        "naming the fields and the file to load.",
    ]
    if len(stages) > 1:
        where = "; ".join(f"{', '.join(st)} ({ax} axis, structure {s})" for ax, s, st in layouts)
        notes.append(f"<stage> is {where}.")
    return render_usage(
        NodeUsage(
            prog="auv-controller" + (f" {axis}" if axis else ""),
            synopsis="" if axis else "heading|depth",
            node_name=_NODE_NAMES[axis] if axis else " | ".join(_NODE_NAMES.values()),
            summary=_AXIS_SUMMARY[axis],
            publishes=tuple(RUDDER_CMD if a == "heading" else STERN_CMD for a in axes),
            subscribes=(ODOM_NED, REFERENCE),
            groups=tuple(groups),
            notes=tuple(notes),
            examples=(
                "auv-controller depth --ros-args --params-file "
                "auv_control_node/params/sifoflc_cascade.yaml",
                "ros2 run auv_control_node auv-controller heading --ros-args --params-file "
                "auv_control_node/params/fopid_cascade.yaml --params-file "
                "auv_control_node/params/sifoflc_cascade.yaml -p controller_type:=fopid",
            ),
        )
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: ``auv-controller heading|depth [--ros-args ...]`` (``python -m
    auv_control_node``); ``--help`` without ROS."""
    cmd = command_line(
        list(sys.argv if argv is None else argv),
        usage,
        prog="auv-controller",
        choices=tuple(NODES),
        choice_name="axis",
    )
    if isinstance(cmd, int):
        return cmd
    return run_nodes([NODES[str(cmd.choice)]], cmd.argv)


if __name__ == "__main__":
    sys.exit(main())
