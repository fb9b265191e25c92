"""Robustness of the working cascade sets: constant currents and coefficient uncertainty.

    python -m auv_studies.robustness [--samples 10] [--seed 1] [--end-time 300]

Prints, per controller set, the distribution (min / median / mean / p90 / max) over the cases of
the Eq. 12 fitness, the RMS depth and yaw errors over the last 200 s and the stern saturation.
The cases are the product's (:mod:`tuner.robustness`); the results page of ``auv-tuner
reproduce`` shows their min / median / max.
"""

from __future__ import annotations

import argparse
import time

from auv_control_node.paramfile import packaged_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_sim_node.vehicle import load_vehicle
from tuner.mission import MissionSpec, axis_setup_from_files
from tuner.robustness import current_cases, distribution, run_case, uncertainty_cases


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m auv_studies.robustness", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--samples", type=int, default=10, help="Monte Carlo vehicles per spread")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--end-time", type=float, default=300.0)
    ap.add_argument("--speeds", default="0.1,0.3", help="current speeds [m/s]")
    ap.add_argument("--directions", default="0,90,180,270", help="current 'from' bearings [deg]")
    ap.add_argument(
        "--vertical", default="-0.1,-0.05,0.05,0.1", help="vertical currents [m/s, down > 0]"
    )
    args = ap.parse_args(argv)
    vehicle = load_vehicle()
    t0 = time.perf_counter()
    print(
        f"spiral dive {args.end_time:.0f} s, 20 Hz; currents {args.speeds} m/s from "
        f"{args.directions} deg; vertical {args.vertical} m/s; "
        f"coefficients +-10 % and +-20 %, {args.samples} vehicles each, "
        f"seed {args.seed}"
    )
    for name in CONTROLLER_TYPES:
        f = packaged_param_file(name).with_name(f"{name}_cascade.yaml")
        base = MissionSpec(
            heading=axis_setup_from_files(f), depth=axis_setup_from_files(f), end_time=args.end_time
        )
        groups = {
            "currents": current_cases(
                base,
                [float(x) for x in args.speeds.split(",")],
                [float(x) for x in args.directions.split(",")],
            ),
            "vertical": current_cases(base, [], [], [float(x) for x in args.vertical.split(",")]),
            "+-10 %": uncertainty_cases(base, vehicle, [0.1], args.samples, args.seed),
            "+-20 %": uncertainty_cases(base, vehicle, [0.2], args.samples, args.seed + 1),
        }
        print(f"\n{name} (working cascade set)")
        print(
            f"  {'group':9} {'n':>3} {'div':>3}  {'quantity':16} {'min':>8} {'median':>8} "
            f"{'mean':>8} {'p90':>8} {'max':>8}"
        )
        for group, cases in groups.items():
            results = [run_case(spec, label) for label, spec in cases]
            ok = [r.summary for r in results if r.summary is not None]
            div = sum(r.diverged for r in results)
            rows = {
                "fitness": [s.fitness for s in ok],
                "depth RMS [m]": [s.rms_depth_error_last200_m for s in ok],
                "yaw RMS [deg]": [s.rms_yaw_error_last200_deg for s in ok],
                "stern sat [%]": [s.stern_saturated_pct for s in ok],
            }
            for i, (label, values) in enumerate(rows.items()):
                d = distribution(values)
                head = f"{group:9} {len(results):3d} {div:3d}" if i == 0 else " " * 17
                print(
                    f"  {head}  {label:16} {d['min']:8.3f} {d['median']:8.3f} {d['mean']:8.3f}"
                    f" {d['p90']:8.3f} {d['max']:8.3f}"
                )
    print(f"\n(total wall time {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
