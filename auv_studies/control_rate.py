"""Control-rate study: the paper's Table 3 gains and the working cascade gains at 10/20/50/100 Hz.

Every run is the 300 s spiral through ``tuner.mission.run_mission`` (the graph's tick loop) with
``tick_period = control_period`` and the RK4 step dt = 0.01 s (it divides every tick). For each
set and rate the script prints the mission metrics (see :mod:`auv_studies.missions`) and the
linear stability of the same controllers at that rate (:mod:`auv_studies.linear`: spectral radius
of the depth and heading loops, and for the working sets the modulus margin at the fin). The
``wall`` column is the run time of the pure loop; the lockstep ROS graph needs a message round
trip per tick, so its wall time grows with the tick rate (ticks per mission = 300 s x rate).

Run from the repository root: ``python -m auv_studies.control_rate`` (about 25-40 s on a shared
2-core VM); it prints its tables (``docs/stability_output/study_control_rate.txt`` holds the run
quoted in ``docs/stability.md``).

The rate question beyond 100 Hz: ``--rates 20 50 100 200 1000 --plants exact zuuds0
--sets paper working aided`` adds the variant plant without the stern plane's lift (Z_uuds = 0,
where the paper's direct depth laws are linearly stable), the aided sets
(``params/aids.yaml``), and per set and plant the lowest rate whose fitness stays within 5 % of
its value at the highest rate (``--skip-linear`` leaves out the linear table). ``--sets tuned
tuned_aided`` runs the tuned bests of ``python -m auv_studies.tuning`` (without / with the aids,
from ``docs/stability_output/study_tuning_params/`` under the current directory).
"""

from __future__ import annotations

import argparse
import dataclasses
import time

from auv_control_node.linear import controller_ss
from auv_control_node.paramfile import load_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_sim_node.vehicle import load_vehicle
from auv_studies import missions as cl
from auv_studies.linear.cruise import CruiseModel, cruise_model
from auv_studies.linear.loops import cascade_robustness, direct_robustness, heading_robustness

PLANTS = {
    "exact": load_vehicle,
    "zuuds0": lambda: dataclasses.replace(load_vehicle(), Zuuds=0.0),
}
"""Vehicle variants: Prestero's coefficients, and without the stern plane's heave force."""
SETS = {
    "paper": cl.paper_set,
    "working": cl.working_set,
    "aided": cl.aided_set,
    "tuned": lambda t: cl.tuned_best_set(t, "none"),
    "tuned_aided": lambda t: cl.tuned_best_set(t, "aids"),
}


def linear_rows(model: CruiseModel, rates: list[int]) -> list[str]:
    """One line per set and rate with the linear loop figures."""
    rows = [
        "set               Hz  depth_rho  depth_mm  heading_rho  heading_mm  (mm: min |1 + L|, "
        "'-' if unstable)"
    ]
    for kind in ("paper", "working"):
        for type_name in CONTROLLER_TYPES:
            if kind == "paper":
                params = load_param_file(cl.param_file(type_name))
            else:
                params = load_param_file(cl.param_file(f"{type_name}_cascade"))
            for rate in rates:
                h = 1.0 / rate
                ch = controller_ss(type_name, params["heading"][type_name], h)
                rh = heading_robustness(model, ch)
                if kind == "paper":
                    cd = controller_ss(type_name, params["depth"][type_name], h)
                    rd = direct_robustness(model, cd)
                else:
                    co = controller_ss(type_name, params["cascade_depth"][type_name], h)
                    ci = controller_ss(type_name, params["cascade_pitch"][type_name], h)
                    rd = cascade_robustness(model, co, ci)
                mm_d = f"{rd.modulus_margin:8.3f}" if rd.stable else f"{'-':>8}"
                mm_h = f"{rh.modulus_margin:10.3f}" if rh.stable else f"{'-':>10}"
                rows.append(
                    f"{kind + ' ' + type_name:17} {rate:3d}  {rd.measure:9.5f}  {mm_d}  "
                    f"{rh.measure:11.5f}  {mm_h}"
                )
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m auv_studies.control_rate", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--end-time", type=float, default=300.0, help="mission length [s]")
    parser.add_argument(
        "--rates", type=int, nargs="+", default=list(cl.RATES_HZ), help="control rates [Hz]"
    )
    parser.add_argument(
        "--plants", nargs="+", default=["exact"], choices=sorted(PLANTS), help="vehicle variants"
    )
    parser.add_argument(
        "--sets", nargs="+", default=["paper", "working"], choices=sorted(SETS), help="sets"
    )
    parser.add_argument("--skip-linear", action="store_true", help="no linear-loop table")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    print(
        f"== Spiral missions, {args.end_time:.0f} s, tick = control period, dt = 0.01 s; "
        "paper sets: direct depth structure; working sets: cascade =="
    )
    print(cl.TABLE_LEGEND)
    sets = [SETS[kind](t) for kind in args.sets for t in CONTROLLER_TYPES]
    for plant in args.plants:
        vehicle = PLANTS[plant]()
        print(f"-- plant: {plant} --")
        results = cl.run_table(sets, args.rates, end_time=args.end_time, vehicle=vehicle)
        print(cl.format_table(results))
        lowest = cl.lowest_rate_within(results, 0.05)
        top = max(args.rates)
        print(f"lowest rate with fitness within 5 % of its {top} Hz value ({plant}): "
              + ", ".join(f"{n} {v:g} Hz" for n, v in lowest.items()))  # fmt: skip
        print()
    if not args.skip_linear:
        print("== Linear loops at the same rates (spectral radius: stable < 1) ==")
        print("\n".join(linear_rows(cruise_model(), args.rates)))
        print()
    print(
        "ticks per mission: " + ", ".join(f"{r} Hz: {round(args.end_time * r)}" for r in args.rates)
    )
    print(f"(total wall time {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
