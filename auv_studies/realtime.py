"""Software-in-the-loop timing: the same working sets in lockstep and in real time, side by side.

For each controller type's working cascade set, the default spiral-dive graph (process mode, one
process per node, recorded) runs once in lockstep and once in real time (``auv_sim.time_mode:
realtime`` at ``--factor`` x real time, every other node on ``use_sim_time``). Both are scored
from their bags: depth and yaw RMS over the last 200 s (or the second half of a shorter run),
stern and rudder time at the limit, and fin reversals per second (sign changes of the applied fin
rate larger than 0.01 deg per tick: saturation chatter shows up here). The criterion:
real-time RMS within 20 % of lockstep, no chatter.

    python -m auv_studies.realtime [--end-time 300] [--factor 5] [--types sifoflc,fopid,ts_flc]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from auv_control_node.paramfile import packaged_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_launch.launch import launch
from auv_score.bagdata import RunData, load_run
from auv_score.fitness import yaw_error
from tuner.spiral_graph import spiral_dive_graph

CHATTER_STEP = math.radians(0.01)
"""Fin steps smaller than this [rad per tick] do not count as a reversal."""


def reversals_per_s(angle: np.ndarray, t: np.ndarray) -> float:
    """Sign changes of the fin's tick-to-tick step, per second of sim time."""
    steps = np.diff(angle[np.isfinite(angle)])
    signs = np.sign(steps[np.abs(steps) > CHATTER_STEP])
    return float(np.count_nonzero(np.diff(signs))) / max(float(t[-1] - t[0]), 1e-9)


def figures(run: RunData, limit: float = math.radians(13.8)) -> dict[str, float]:
    """RMS, saturation and reversal figures of one run (definitions in the module docstring)."""
    t = run.t
    late = t >= t[-1] - min(200.0, t[-1] / 2)
    e_z = run.depth_ref - run.state[:, 2]
    e_psi = yaw_error(run.yaw_ref, run.state[:, 5])
    sat = {
        name: 100.0 * float(np.mean(np.abs(fin[np.isfinite(fin)]) >= limit - 1e-9))
        for name, fin in (("stern", run.stern), ("rudder", run.rudder))
    }
    return {
        "depth_rms_m": float(np.sqrt(np.mean(e_z[late] ** 2))),
        "yaw_rms_deg": math.degrees(float(np.sqrt(np.mean(e_psi[late] ** 2)))),
        "stern_sat_pct": sat["stern"],
        "rudder_sat_pct": sat["rudder"],
        "stern_rev_per_s": reversals_per_s(run.stern, t),
        "rudder_rev_per_s": reversals_per_s(run.rudder, t),
    }


def run_graph(controller: str, *, realtime: bool, factor: float, end_time: float) -> RunData:
    """One recorded spiral dive in process mode, lockstep or real time."""
    param_file = Path(str(packaged_param_file(controller))).with_name(f"{controller}_cascade.yaml")
    desc, overrides = spiral_dive_graph(controller, param_file, end_time)
    if realtime:
        overrides |= {"auv_sim.time_mode": "realtime", "auv_sim.real_time_factor": factor}
        for node in ("guidance", "heading_controller", "depth_controller"):
            overrides[f"{node}.use_sim_time"] = True
    with tempfile.TemporaryDirectory() as tmp:
        result = launch(desc, overrides=overrides, run_dir=tmp)
        if not result.ok:
            raise SystemExit(f"{controller} {'realtime' if realtime else 'lockstep'}: {result}")
        return load_run(Path(tmp) / "spiral_dive.mcap")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(
        prog="python -m auv_studies.realtime", description=__doc__.splitlines()[0]
    )
    p.add_argument("--end-time", type=float, default=300.0)
    p.add_argument("--factor", type=float, default=5.0, help="real-time factor of the sim")
    p.add_argument("--types", default=",".join(CONTROLLER_TYPES))
    args = p.parse_args(argv)
    print(
        f"{args.end_time:.0f} s spiral, process mode, realtime at {args.factor}x; load average "
        f"{' '.join(f'{v:.2f}' for v in os.getloadavg())}"
    )
    keys = (
        "depth_rms_m",
        "yaw_rms_deg",
        "stern_sat_pct",
        "rudder_sat_pct",
        "stern_rev_per_s",
        "rudder_rev_per_s",
    )
    print(f"| set | mode | {' | '.join(keys)} |")
    print("|---|---|" + "---|" * len(keys))
    for controller in args.types.split(","):
        rows = {}
        for realtime in (False, True):
            run = run_graph(
                controller, realtime=realtime, factor=args.factor, end_time=args.end_time
            )
            rows[realtime] = figures(run)
            mode = f"realtime {args.factor:g}x" if realtime else "lockstep"
            print(
                f"| {controller} | {mode} | "
                + " | ".join(f"{rows[realtime][k]:.4g}" for k in keys)
                + " |",
                flush=True,
            )
        ratio = {
            k: rows[True][k] / rows[False][k]
            for k in ("depth_rms_m", "yaw_rms_deg")
            if rows[False][k] > 0
        }
        print(
            f"| {controller} | realtime / lockstep | "
            + " | ".join(f"{ratio[k]:.3f}" if k in ratio else "" for k in keys)
            + " |"
        )


if __name__ == "__main__":
    main()
