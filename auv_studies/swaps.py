"""Swap study: every ordered pair of controller types swapped mid-dive, fin and pitch figures.

Every run is the 300 s spiral through ``tuner.mission.run_mission`` (the graph's tick loop over
the pure cores, bit-identical to the lockstep graph) with both controller nodes given all three
shipped cascade files (``auv_control_node/params/<type>_cascade.yaml``), starting with type A.
At ``t_swap`` (default 100 s, mid-dive) both axes swap ``controller_type`` A -> B at the tick
boundary, as ``ros2 param set /depth_controller controller_type B`` does on the nodes.

Per pair and axis (rudder: heading, stern: depth) the script prints the fin jump at the swap tick
|fin(t_swap) - fin(t_swap - h)| [deg], the largest tick-to-tick fin change and max |fin| in the
10 s after the swap [deg], the time at the fin limit in those 10 s [s], the peak |pitch| in those
10 s and the peak |pitch| over the 10 s before the swap [deg], and max |depth error| after the swap
[m]. A fin counts as at the limit within 1e-6 rad of 13.8 deg.

Run: ``python -m auv_studies.swaps`` (about 10 s per ``--blend-time``
value on a shared 2-core VM). ``--blend-time`` sets ``swap_blend_time`` [s] (repeatable; omit it
for the code default or for code without that parameter; ``--blend-time 0`` is the hard switch and
prints the same table as the code before the bumpless transfer, commit de9fa90);
``--swap-init prime`` primes the incoming cores at the swap instead of running them in shadow.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
import time
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np

import tuner.mission as mission
from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_control_node.axis import AxisController
from auv_control_node.registry import CONTROLLER_TYPES
from auv_sim_node.plant import PhysicsConfig
from tuner.mission import MissionRecord, MissionSpec, axis_setup_from_files

WINDOW = 10.0
"""Length of the window after the swap [s]."""
SAT_TOL = 1e-6


def cascade_files(first: str) -> list[Path]:
    """The three shipped cascade files, the one of ``first`` last (it sets controller_type)."""
    root = resources.files("auv_control_node") / "params"
    order = [t for t in CONTROLLER_TYPES if t != first] + [first]
    return [Path(str(root / f"{t}_cascade.yaml")) for t in order]


def run_swap(
    first: str, second: str, *, t_swap: float, end_time: float, run: Mapping[str, Any]
) -> MissionRecord:
    """The spiral with both axes swapping ``first`` -> ``second`` at ``t_swap`` [s]."""
    files = cascade_files(first)
    heading = axis_setup_from_files(*files, **run)
    depth = axis_setup_from_files(*files, **run)
    spec = MissionSpec(
        physics=PhysicsConfig(dt=0.01), heading=heading, depth=depth, end_time=end_time
    )

    class SwapAt(AxisController):
        """The pure axis law with one ``controller_type`` change before the step at t_swap."""

        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self._steps = 0
            self._swap_step = round(t_swap / self.cfg.control_period)

        def step(self, *args: Any, **kwargs: Any) -> float:
            if self._steps == self._swap_step:  # the node applies a swap before the tick's step
                self.set_run_config(dataclasses.replace(self.cfg, controller_type=second))
            self._steps += 1
            return super().step(*args, **kwargs)

    with mock.patch.object(mission, "AxisController", SwapAt):
        return mission.run_mission(spec)


def swap_figures(rec: MissionRecord, t_swap: float, window: float = WINDOW) -> dict[str, float]:
    """Fin and pitch figures around the swap (module docstring)."""
    k = int(np.argmin(np.abs(rec.t - t_swap)))
    n = round(window / float(rec.t[1] - rec.t[0]))
    after, before = slice(k, k + n + 1), slice(max(k - n, 0), k)
    out: dict[str, float] = {}
    for name, fin in (("rudder", rec.rudder), ("stern", rec.stern)):
        deg = np.degrees(fin)
        out[f"{name}_jump"] = abs(float(deg[k] - deg[k - 1]))
        out[f"{name}_step"] = float(np.max(np.abs(np.diff(deg[k - 1 : k + n + 1]))))
        out[f"{name}_max"] = float(np.max(np.abs(deg[after])))
        at_lim = np.abs(fin[after]) >= FIN_LIMIT_DEFAULT - SAT_TOL
        out[f"{name}_sat"] = float(np.count_nonzero(at_lim)) * float(rec.t[1] - rec.t[0])
    theta = np.degrees(rec.state[:, 4])
    out["pitch_after"] = float(np.max(np.abs(theta[after])))
    out["pitch_before"] = float(np.max(np.abs(theta[before])))
    ez = rec.depth_ref - rec.state[:, 2]
    out["depth_err"] = float(np.max(np.abs(ez[k:])))
    return out


HEADER = (
    "swap               fin     jump_deg  max_step  max|fin|  t_sat_s  "
    "pitch_pk_before  pitch_pk_after  max|e_z|_m"
)


def rows(fig: Mapping[str, float], label: str) -> list[str]:
    """Two table lines (rudder, stern) of one run."""
    out = []
    for name in ("rudder", "stern"):
        out.append(
            f"{label:18} {name:6} {fig[f'{name}_jump']:9.3f} {fig[f'{name}_step']:9.3f} "
            f"{fig[f'{name}_max']:9.3f} {fig[f'{name}_sat']:8.2f} "
            f"{fig['pitch_before']:16.2f} {fig['pitch_after']:15.2f} {fig['depth_err']:11.3f}"
        )
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m auv_studies.swaps", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--t-swap", type=float, default=100.0, help="swap time [s]")
    parser.add_argument("--end-time", type=float, default=300.0, help="mission length [s]")
    parser.add_argument(
        "--blend-time",
        type=float,
        action="append",
        help="swap_blend_time [s] (repeatable; omit for the code default)",
    )
    parser.add_argument("--swap-init", choices=("shadow", "prime"), help="swap_init")
    args = parser.parse_args(argv)
    pairs = list(itertools.permutations(CONTROLLER_TYPES, 2))
    for blend in args.blend_time or [math.nan]:
        run: dict[str, Any] = {} if math.isnan(blend) else {"swap_blend_time": blend}
        if args.swap_init:
            run["swap_init"] = args.swap_init
        print(f"\nswap at t = {args.t_swap} s, {run or 'code defaults'}")
        print(HEADER)
        start = time.perf_counter()
        for first, second in pairs:
            rec = run_swap(first, second, t_swap=args.t_swap, end_time=args.end_time, run=run)
            label = f"{first}->{second}" + (" DIVERGED" if rec.diverged else "")
            print("\n".join(rows(swap_figures(rec, args.t_swap), label)), flush=True)
        print(f"({time.perf_counter() - start:.1f} s wall)")


if __name__ == "__main__":
    main()
