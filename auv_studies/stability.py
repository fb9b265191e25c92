"""Are the paper's controller structure and gains stable on Prestero's REMUS-100? What works?

Prints, in order:

1. the cruise trim and the open-loop eigenvalues of both planes (with and without the Munk moment);
2. the transfer functions stern plane -> depth / pitch and rudder -> yaw, the right-half-plane
   zero of z/delta_s and its anatomy (fin lift vs fin moment, nonlinear inverse-response check);
3. the small-signal gains of the paper's Table 3 laws (where the fins saturate);
4. the linear closed loops of the paper's sets at 10/20/50/100 Hz and continuous time (spectral
   radius / max Re) with describing-function limit-cycle predictions;
5. sweeps: can any depth-error-only controller (PD, or the paper's SIFOFLC structure) stabilise
   the depth plane, and with what margin;
6. the robustness of the working cascade sets (modulus margin, fin-effectiveness gain margins);
7. a 300 s spiral-mission table at 20 Hz: paper sets (direct) vs working sets (cascade), the best
   direct SIFOFLC laws found (also at 100 Hz and from an offset start), and the working sets
   started 5 m too deep and 45 deg off heading.

Run from the repository root: ``python -m auv_studies.stability`` (about 40-110 s on a shared
2-core VM; ``--end-time`` shortens the missions of section 7). Its output of the run quoted in
``docs/stability.md`` is ``docs/stability_output/study_stability.txt``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from auv_control_node.linear import controller_ss, has_continuous_model
from auv_control_node.paramfile import load_param_file
from auv_control_node.registry import CONTROLLER_TYPES, siflc_slope
from auv_control_node.sifoflc import SifoflcConfig
from auv_studies import missions as cl
from auv_studies.linear.cruise import (
    CruiseModel,
    cruise_model,
    full_stern_to_depth_zeros,
    munk_check,
    plane_eigenvalues,
    rudder_to_yaw,
    stern_to_depth,
    stern_to_pitch,
    zero_anatomy,
)
from auv_studies.linear.describing import LimitCycle, limit_cycles, sifoflc_distance_at_limit
from auv_studies.linear.loops import (
    cascade_robustness,
    direct_depth_measure,
    direct_robustness,
    fin_loop_response,
    frequency_grid,
    heading_measure,
    heading_robustness,
    lateral_plant,
    longitudinal_plant,
    modulus_margin,
)
from auv_studies.linear.sweeps import direct_pd_sweep, direct_sifoflc_sweep, signed_log_grid

RATES = cl.RATES_HZ
PAPER = {
    "sifoflc": {"heading": {"alpha": 1.08, "r": 131.02}, "depth": {"alpha": 1.21, "r": -102.50}},
    "fopid": {
        "heading": {"kp": 19.88, "ki": 18.69, "kd": 2.96, "lam": 0.10, "mu": 1.11},
        "depth": {"kp": -15.50, "ki": 0.0, "kd": -50.0, "lam": 1.5, "mu": 1.12},
    },
    "ts_flc": {"heading": {"r": 33.20}, "depth": {"r": -140.43}},
}


def _c(z: complex) -> str:
    z = complex(z)
    if abs(z.imag) < 1e-9:
        return f"{z.real:+.4f}"
    return f"{z.real:+.4f}{z.imag:+.4f}j"


def _list(values: np.ndarray) -> str:
    return ", ".join(_c(v) for v in values)


def _paper_params(type_name: str, stage: str) -> dict:
    """Table 3 values as loaded from the packaged file (checked against PAPER where it has them:
    a type the paper does not have is taken from its file as is)."""
    loaded = load_param_file(cl.param_file(type_name))[stage][type_name]
    for key, value in PAPER.get(type_name, {}).get(stage, {}).items():
        assert math.isclose(loaded[key], value), (type_name, stage, key)
    return dict(loaded)


def section_plant(model: CruiseModel) -> None:
    tr = model.trim
    print("== 1. Cruise trim (W = B, X_prop = 3.86 N) and open-loop eigenvalues ==")
    print(
        f"trim: u = {tr.u:.4f} m/s, phi = {math.degrees(tr.phi):.2f} deg, "
        f"theta = {math.degrees(tr.theta):.3f} deg, rudder = {math.degrees(tr.rudder):.3f} deg, "
        f"stern = {math.degrees(tr.stern):.3f} deg (residual {tr.residual:.1e})"
    )
    eig = plane_eigenvalues(model)
    print(f"longitudinal (w, q, z, theta):   {_list(eig['longitudinal'])}  [1/s]")
    print(f"lateral (v, r, psi, p, phi):     {_list(eig['lateral'])}  [1/s]")
    print(f"full 12-state:                   {_list(eig['full'])}  [1/s]")
    dec = plane_eigenvalues(cruise_model(decoupled=True))
    print(f"K_prop = 0 (phi = 0, exact blocks): lon {_list(dec['longitudinal'])}")
    print(f"                                    lat {_list(dec['lateral'])}")
    munk = munk_check()
    print("Munk parts removed (M_uw 24.0 -> -10.6, N_uv -24.0 -> +10.6 kg):")
    print(f"  longitudinal {_list(munk['longitudinal'])}")
    print(f"  lateral      {_list(munk['lateral'])}")
    veh = model.vehicle
    u = model.speed
    print(
        f"pitch stiffness: Munk+lift M_uw U^2 = {veh.Muw * u * u:+.1f} N m/rad (destabilising) "
        f"vs hydrostatic -zg W = {-veh.zg * veh.W:+.2f} N m/rad"
    )
    print()


def section_transfer(model: CruiseModel) -> None:
    print("== 2. Transfer functions at cruise (s-plane, rad/s) ==")
    for name, tf in (
        ("z/delta_s [m/rad]", stern_to_depth(model)),
        ("theta/delta_s", stern_to_pitch(model).minimal()),
        ("psi/delta_r", rudder_to_yaw(model)),
    ):
        print(f"{name:18} gain {tf.gain:+.4f}  zeros [{_list(tf.zeros)}]")
        print(
            f"{'':18} poles [{_list(tf.poles)}]  low-frequency sign {tf.low_frequency_sign():+.0f}"
        )
    full = full_stern_to_depth_zeros(model)
    poles = np.linalg.eigvals(model.a)
    rhp = [z for z in full if z.real > 1e-6 and np.min(np.abs(poles - z)) > 1e-3]
    print(f"coupled 12-state z/delta_s: RHP zeros not cancelled by poles [{_list(np.array(rhp))}]")
    dec = stern_to_depth(cruise_model(decoupled=True))
    print(f"K_prop = 0 (phi = 0): RHP zero {_list(dec.rhp_zeros)}")
    an = zero_anatomy(model)
    print(
        f"anatomy: heave accel {an.heave_accel:+.4f} m/s^2 per rad (fin lift, < 0 = up); "
        f"pitch accel {an.pitch_accel:+.4f} 1/s^2 per rad (< 0 = nose down); "
        f"fin force acts {an.lever_arm:.3f} m aft of the CB"
    )
    num = ", ".join(f"{c:+.4f}" for c in an.numerator)
    print(f"  numerator of z/delta_s: [{num}] (s^2, s, 1) -> RHP zero {an.zero:+.4f} rad/s")
    print(
        f"  nonlinear +2 deg stern step from trim: depth first {an.initial_rise * 1e3:+.3f} mm "
        f"(rises), back through 0 at t = {an.crossing_time:.2f} s, then deeper"
    )
    print()


def section_gains() -> None:
    print("== 3. Small-signal gains of the paper's Table 3 laws (fin limit 13.8 deg) ==")
    lim = math.radians(13.8)
    for stage, unit in (("depth", "m"), ("heading", "rad")):
        p = _paper_params("sifoflc", stage)
        d = sifoflc_distance_at_limit(p)
        cfg = SifoflcConfig(**p)
        slope = siflc_slope(cfg)
        print(
            f"sifoflc {stage:7}: |r| = {abs(p['r']):.2f} rad per unit d, u0 slope {slope:.3f} -> "
            f"fins saturate at |d| = {d:.5f} {unit}; static error sqrt(2) d = "
            f"{math.sqrt(2) * d:.5f} {unit}"
        )
    for stage, unit in (("depth", "m"), ("heading", "rad")):
        p = _paper_params("ts_flc", stage)
        print(
            f"ts_flc  {stage:7}: saturate at |e + e_dot| = {lim / abs(p['r']):.5f} {unit} "
            f"(Kp = Kd = {abs(p['r']):.2f})"
        )
    for stage, unit in (("depth", "m"), ("heading", "rad")):
        p = _paper_params("fopid", stage)
        print(f"fopid   {stage:7}: kp alone saturates at |e| = {lim / abs(p['kp']):.5f} {unit}")
    print()


def _lc_text(cycles: list[LimitCycle], out: str, scale: float, unit: str) -> str:
    if not cycles:
        return "none"
    parts = []
    for c in cycles:
        parts.append(
            f"{c.omega:.3g} rad/s (T {c.period:.3g} s, -L {c.loop_gain:.3g}, "
            f"{out} {c.output_amplitudes[out] * scale:.3g} {unit}, {c.kind})"
        )
    return "; ".join(parts)


def section_paper_loops(model: CruiseModel) -> None:
    print("== 4. Paper Table 3 sets, linear closed loops (direct depth structure) ==")
    print("measure = spectral radius at the rate (stable < 1) or max Re [1/s] (cont., stable < 0)")
    print("DF = describing-function limit cycles of the fin saturation (kind: stable = attracting)")
    print("(a backward difference, as in the T-S FLC, has no continuous-time version)")
    for type_name in CONTROLLER_TYPES:
        pd, ph = _paper_params(type_name, "depth"), _paper_params(type_name, "heading")
        for rate in (None, *RATES):
            if rate is None and not has_continuous_model(type_name, pd):
                continue
            h = None if rate is None else 1.0 / rate
            cd = controller_ss(type_name, pd, h)
            ch = controller_ss(type_name, ph, h)
            md, mh = direct_depth_measure(model, cd), heading_measure(model, ch)
            tag = "cont." if rate is None else f"{rate:3d} Hz"
            margin = ""
            if rate is not None and mh < 1.0:
                rb = heading_robustness(model, ch)
                margin = (
                    f" (mm {rb.modulus_margin:.3f}, fin gain [{rb.gain_low:.2f}, "
                    f"{rb.gain_high:.2f}])"
                )
            print(f"{type_name:7} {tag:7} depth {md:9.4f}  heading {mh:9.4f}{margin}")
            if rate is not None:
                lon = longitudinal_plant(model, h)
                scan = min(
                    direct_depth_measure(model, cd.scaled(float(n)), plant=lon)
                    for n in np.geomspace(1e-5, 1.0, 51)
                )
                print(f"{'':16}depth, gain scaled by n in [1e-5, 1] (saturation): min {scan:.4f}")
                lcd = limit_cycles(lon, "z", cd, -1.0)
                lch = limit_cycles(lateral_plant(model, h), "psi", ch, -1.0)
                print(f"{'':16}DF depth:   {_lc_text(lcd, 'z', 1.0, 'm')}")
                print(f"{'':16}DF heading: {_lc_text(lch, 'psi', 180 / math.pi, 'deg')}")
    print()


def section_sweeps(model: CruiseModel) -> None:
    print("== 5. Can a depth-error-only controller stabilise the depth plane? ==")
    print("PD delta_s = kp e + kd e_dot, kp, kd in 0, +-[1e-3, 1e3] (41 x 41 each sign pattern):")
    for rate in (None, *RATES):
        h = None if rate is None else 1.0 / rate
        res = direct_pd_sweep(model, h, num=41)
        tag = "cont. " if rate is None else f"{rate:3d} Hz"
        kp, kd = res.best_point
        print(
            f"  {tag}: best {res.best:.4f} at kp {kp:+.3g}, kd {kd:+.3g}; "
            f"stable share {res.stable_fraction:.4f} of {res.n_points}"
        )
    alphas_box = np.round(np.arange(0.1, 1.5001, 0.02), 2)
    rs = signed_log_grid(-3, 3, 61, zero=False)
    print("SIFOFLC, paper structure (lam = 1), alpha in the paper's [0.1, 1.5], r = +-[1e-3, 1e3]:")
    for rate in (None, *RATES):
        h = None if rate is None else 1.0 / rate
        res = direct_sifoflc_sweep(model, h, alphas_box, rs)
        a, r = res.best_point
        tag = "cont. " if rate is None else f"{rate:3d} Hz"
        print(
            f"  {tag}: best {res.best:.4f} at alpha {a:.2f}, r {r:+.4g}; "
            f"stable share {res.stable_fraction:.4f} of {res.n_points}"
        )
    alphas_ext = np.round(np.arange(1.5, 1.9801, 0.02), 2)
    rs_neg = -np.geomspace(0.1, 100.0, 61)
    print("SIFOFLC, lam = 1, alpha extended to [1.5, 1.98], r = -[0.1, 100]:")
    for rate in (None, *RATES):
        h = None if rate is None else 1.0 / rate
        res = direct_sifoflc_sweep(model, h, alphas_ext, rs_neg)
        a, r = res.best_point
        tag = "cont. " if rate is None else f"{rate:3d} Hz"
        extra = ""
        if res.best < (1.0 if h else 0.0) and h is not None:
            rb = direct_robustness(model, controller_ss("sifoflc", {"alpha": a, "r": r}, h))
            extra = (
                f"; there: modulus margin {rb.modulus_margin:.3f}, "
                f"fin gain [{rb.gain_low:.2f}, {rb.gain_high:.2f}]"
            )
        print(
            f"  {tag}: best {res.best:.4f} at alpha {a:.2f}, r {r:+.4g}; "
            f"stable share {res.stable_fraction:.4f}{extra}"
        )
    print("SIFOFLC, lam = 1: largest modulus margin over alpha [1.5, 1.98] x r -[0.3, 30]:")
    for rate in RATES:
        best = best_direct_margin(model, 1.0 / rate)
        if best is None:
            print(f"  {rate:3d} Hz: no stable point")
        else:
            print(f"  {rate:3d} Hz: mm {best[0]:.3f} at alpha {best[1]:.2f}, r {best[2]:+.4g}")
    cand = cl.DIRECT_CANDIDATE
    print(f"best-found direct SIFOFLC (alpha {cand['alpha']}, r {cand['r']}, lam 1):")
    for rate in RATES:
        rb = direct_robustness(model, controller_ss("sifoflc", cand, 1.0 / rate))
        print(
            f"  {rate:3d} Hz: spectral radius {rb.measure:.4f}, modulus margin "
            f"{rb.modulus_margin:.3f}, fin gain [{rb.gain_low:.2f}, {rb.gain_high:.2f}]"
        )
    print()


def best_direct_margin(model: CruiseModel, h: float) -> tuple[float, float, float] | None:
    """(modulus margin, alpha, r) of the most robust stable direct SIFOFLC (lam = 1), or None."""
    plant = longitudinal_plant(model, h)
    w = frequency_grid(h, 400)
    best = None
    for alpha in np.round(np.arange(1.5, 1.9801, 0.04), 2):
        for r in -np.geomspace(0.3, 30.0, 25):
            ctrl = controller_ss("sifoflc", {"alpha": float(alpha), "r": float(r)}, h)
            if direct_depth_measure(model, ctrl, plant=plant) >= 1.0:
                continue
            loop = fin_loop_response(plant, w, out="z", ctrl=ctrl, fin_sign=-1.0)
            mm = modulus_margin(loop, w)
            if best is None or mm > best[0]:
                best = (mm, float(alpha), float(r))
    return best


def section_working(model: CruiseModel) -> None:
    print("== 6. Working cascade sets: linear robustness (loop broken at the fin) ==")
    print("rho = spectral radius; mm = min |1 + L|; fin gain = stable range of fin effectiveness")
    for type_name in CONTROLLER_TYPES:
        params = load_param_file(cl.param_file(f"{type_name}_cascade"))
        o = params["cascade_depth"][type_name]
        i = params["cascade_pitch"][type_name]
        hd = params["heading"][type_name]
        for rate in RATES:
            h = 1.0 / rate
            rc = cascade_robustness(
                model, controller_ss(type_name, o, h), controller_ss(type_name, i, h)
            )
            rh = heading_robustness(model, controller_ss(type_name, hd, h))
            print(
                f"{type_name:7} {rate:3d} Hz  depth rho {rc.measure:.5f} "
                f"mm {rc.modulus_margin:.3f} fin gain [{rc.gain_low:.2f}, {rc.gain_high:.2f}] "
                f"| heading rho {rh.measure:.5f} "
                f"mm {rh.modulus_margin:.3f} fin gain [{rh.gain_low:.2f}, {rh.gain_high:.2f}]"
            )
    print()


def section_missions(end_time: float) -> None:
    print(
        f"== 7. Spiral missions at 20 Hz ({end_time:.0f} s, tick = control period, dt = 0.01 s) =="
    )
    print(cl.TABLE_LEGEND)
    results = []
    for type_name in CONTROLLER_TYPES:
        results.append(cl.run_set(cl.paper_set(type_name), 20, end_time=end_time))
    for type_name in CONTROLLER_TYPES:
        results.append(cl.run_set(cl.working_set(type_name), 20, end_time=end_time))
    for rate in (20, 100):
        results.append(cl.run_set(cl.direct_candidate_set(), rate, end_time=end_time))
    results.append(
        cl.run_set(cl.direct_candidate_set(), 100, end_time=end_time, initial_depth=1.0,
                   label="direct* +1m")
    )  # fmt: skip
    best = best_direct_margin(cruise_model(), 0.01)
    if best is not None:
        mm_set = cl.direct_candidate_set(alpha=best[1], r=best[2], name="direct mm-best")
        results.append(cl.run_set(mm_set, 100, end_time=end_time))
        results.append(
            cl.run_set(mm_set, 100, end_time=end_time, initial_depth=0.5, label="mm-best +0.5m")
        )
    for type_name in CONTROLLER_TYPES:
        results.append(
            cl.run_set(
                cl.working_set(type_name),
                20,
                end_time=end_time,
                initial_depth=5.0,
                initial_yaw=math.radians(-45.0),
                label=f"{type_name} +5m-45d",
            )
        )
    print(cl.format_table(results))
    print(
        "direct sifoflc*: alpha 1.84, r -7.51 (lam 1) on depth, working SIFOFLC heading; "
        "direct* +1m: started 1 m too deep; direct mm-best: the largest-margin direct law at "
        "100 Hz of section 5 (mm-best +0.5m: started 0.5 m too deep); '+5m-45d': working set "
        "started 5 m too deep and 45 deg off heading"
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m auv_studies.stability", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--end-time", type=float, default=300.0, help="mission length [s]")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    model = cruise_model()
    section_plant(model)
    section_transfer(model)
    section_gains()
    section_paper_loops(model)
    section_sweeps(model)
    section_working(model)
    section_missions(args.end_time)
    print(f"\n(total wall time {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
