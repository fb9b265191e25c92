"""Microseconds per control step: SIFOFLC, T-S FLC and FOPID cores vs scikit-fuzzy and simpful.

Every implementation evaluates the same rule tables (paper Table 2, 7 rules; paper Table 1, 7x7
Toeplitz) with the same input sets (S-shaped ends, triangles inside, peaks -1..1 in steps of 1/3)
on fresh, distinct random inputs, so scikit-fuzzy's result cache never hits (control_algorithms
note Sect. 3). simpful runs zero-order Sugeno with ``operators=["AND_PRODUCT"]`` (its default AND
is min); scikit-fuzzy has no Sugeno, so it runs Mamdani (product AND, max aggregation, centroid on a
201-point universe) with narrow triangles at the singletons - close to, not equal to, the weighted
average. The cores' times include the Oustaloup filter update (4 modes; FOPID has two filters).

Run: ``.venv/bin/python bench/bench_controllers.py [--quick]`` (about 20 s; --quick about 6 s).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import itertools
import statistics
import time
from collections.abc import Callable, Sequence

import numpy as np
import simpful as sf
import skfuzzy as fuzz
from skfuzzy import control as ctrl

from auv_control_node import fuzzy
from auv_control_node.fuzzy import (
    DEFAULT_PEAKS,
    LABELS7,
    Partition,
    siflc,
    toeplitz_table,
    ts_infer,
)
from auv_control_node.registry import make_controller

PEAKS, U0, TABLE = DEFAULT_PEAKS, DEFAULT_PEAKS, toeplitz_table()
PART = Partition(PEAKS, "s_shaped")
CORE = "{} core step (Table 3 depth)"
TABLE3 = {"sifoflc": {"alpha": 1.21, "r": -102.5}, "ts_flc": {"r": -140.43},
          "fopid": {"kp": -15.5, "ki": 0.0, "kd": -50.0, "lam": 1.5, "mu": 1.12}}  # fmt: skip


def _per_call_us(fn: Callable[[float, float], float], inputs: np.ndarray, batches: int) -> float:
    """Median over batches of the wall time per call [us]; each batch uses its own inputs."""
    times = []
    for chunk in np.array_split(inputs, batches):
        pairs = [(float(a), float(b)) for a, b in chunk]
        t0 = time.perf_counter()
        for a, b in pairs:
            fn(a, b)
        times.append((time.perf_counter() - t0) / len(pairs) * 1e6)
    return statistics.median(times)


def _mf(k: int) -> Callable[[float], float]:
    """The k-th input set of PART as a scalar function (for simpful's user-defined MFs)."""
    c = PEAKS
    if k == 0:
        return lambda x: fuzzy.zmf(x, c[0], c[1])
    if k == 6:
        return lambda x: fuzzy.smf(x, c[5], c[6])
    return lambda x: fuzzy.trimf(x, c[k - 1], c[k], c[k + 1])


def simpful_system(two_inputs: bool) -> sf.FuzzySystem:
    """simpful zero-order Sugeno system with product AND for Table 2 or Table 1."""
    fs = sf.FuzzySystem(operators=["AND_PRODUCT"], show_banner=False, verbose=False)
    for name in ("e", "edot") if two_inputs else ("d",):
        sets = [sf.FuzzySet(function=_mf(k), term=LABELS7[k]) for k in range(7)]
        fs.add_linguistic_variable(name, sf.LinguisticVariable(sets, universe_of_discourse=[-2, 2]))
    for k, label in enumerate(LABELS7):
        fs.set_crisp_output_value(label, U0[k])
    if two_inputs:
        rule = "IF (e IS {}) AND (edot IS {}) THEN (u IS {})"
        rules = [rule.format(LABELS7[i], LABELS7[j], LABELS7[TABLE[i][j]])
                 for i, j in itertools.product(range(7), range(7))]  # fmt: skip
    else:
        rules = [f"IF (d IS {label}) THEN (u IS {label})" for label in LABELS7]
    fs.add_rules(rules)
    return fs


def skfuzzy_system(two_inputs: bool) -> ctrl.ControlSystemSimulation:
    """scikit-fuzzy Mamdani system (product AND, centroid) for Table 2 or Table 1."""
    uni = np.linspace(-1.0, 1.0, 201)
    names = ("e", "edot") if two_inputs else ("d",)
    ants = []
    for name in names:
        ant = ctrl.Antecedent(uni, name)
        ant["NL"], ant["PL"] = fuzz.zmf(uni, PEAKS[0], PEAKS[1]), fuzz.smf(uni, PEAKS[5], PEAKS[6])
        for k in range(1, 6):
            ant[LABELS7[k]] = fuzz.trimf(uni, [PEAKS[k - 1], PEAKS[k], PEAKS[k + 1]])
        ants.append(ant)
    out = ctrl.Consequent(np.linspace(-1.2, 1.2, 201), "u")
    for k, label in enumerate(LABELS7):
        out[label] = fuzz.trimf(out.universe, [U0[k] - 0.05, U0[k], U0[k] + 0.05])
    if two_inputs:
        rules = [
            ctrl.Rule(
                ants[0][LABELS7[i]] & ants[1][LABELS7[j]],
                out[LABELS7[TABLE[i][j]]],
                and_func=np.multiply,
            )
            for i, j in itertools.product(range(7), range(7))
        ]
    else:  # fmt: skip
        rules = [ctrl.Rule(ants[0][label], out[label]) for label in LABELS7]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


def _simpful_eval(fs: sf.FuzzySystem, names: Sequence[str]) -> Callable[[float, float], float]:
    def run(a: float, b: float) -> float:
        for name, v in zip(names, (a, b), strict=False):
            fs.set_variable(name, v)
        return fs.Sugeno_inference(["u"])["u"]

    return run


def _skfuzzy_eval(
    sim: ctrl.ControlSystemSimulation, names: Sequence[str]
) -> Callable[[float, float], float]:
    def run(a: float, b: float) -> float:
        for name, v in zip(names, (a, b), strict=False):
            sim.input[name] = v
        sim.compute()
        return sim.output["u"]

    return run


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print a table of us/step and ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a quarter of the evaluations")
    args = parser.parse_args(argv)
    scale = 0.25 if args.quick else 1.0
    rng = np.random.default_rng(20220519)
    rows: list[tuple[str, float, str]] = []

    def bench(label: str, fn: Callable[[float, float], float], n: int, note: str = "") -> None:
        inputs = rng.uniform(-0.9, 0.9, (max(int(n * scale), 20), 2))
        rows.append((label, _per_call_us(fn, inputs, batches=5), note))

    for type_name, params in TABLE3.items():
        core = make_controller(type_name, params, 0.01)
        bench(CORE.format(type_name), lambda a, _b, c=core: c.step(a), 200_000)
    bench("SIFLC inference only (7 rules)", lambda a, _b: siflc(a, PART, U0), 200_000)
    bench("T-S inference only (7x7)", lambda a, b: ts_infer(a, b, PART, PART, TABLE, U0), 200_000)
    bench("numpy.interp SIFLC, scalar", lambda a, _b: np.interp(a, PEAKS, U0), 100_000, "linear")

    checks = {}
    for two in (False, True):
        names = ("e", "edot") if two else ("d",)
        tag = "7x7 T-S" if two else "7-rule SIFLC"
        with contextlib.redirect_stdout(io.StringIO()):  # simpful's one-time "Detected Sugeno"
            sim_fn = _simpful_eval(simpful_system(two), names)
            sim_fn(0.0, 0.0)
        sk_fn = _skfuzzy_eval(skfuzzy_system(two), names)
        bench(f"simpful Sugeno {tag} (AND_PRODUCT)", sim_fn, 3_000 if two else 20_000)
        bench(f"scikit-fuzzy Mamdani {tag} (scalar)", sk_fn, 200 if two else 1_000, "centroid")
        ours = (lambda a, b: ts_infer(a, b, PART, PART, TABLE, U0)) if two else (
            lambda a, _b: siflc(a, PART, U0))  # fmt: skip
        pts = rng.uniform(-0.9, 0.9, (50, 2))
        checks[tag] = (max(abs(sim_fn(a, b) - ours(a, b)) for a, b in pts),
                       max(abs(sk_fn(a, b) - ours(a, b)) for a, b in pts))  # fmt: skip

    by = {label: us for label, us, _ in rows}
    base = by[CORE.format("sifoflc")]
    print(f"{'implementation':48s} {'us/step':>10s} {'x sifoflc':>10s}")
    for label, us, note in rows:
        print(f"{label:48s} {us:10.2f} {us / base:10.1f}  {note}")
    print("\nratios:")
    for num, den in (
        ("simpful Sugeno 7x7 T-S (AND_PRODUCT)", CORE.format("sifoflc")),
        ("scikit-fuzzy Mamdani 7x7 T-S (scalar)", CORE.format("sifoflc")),
        ("simpful Sugeno 7-rule SIFLC (AND_PRODUCT)", "SIFLC inference only (7 rules)"),
        (CORE.format("ts_flc"), CORE.format("sifoflc")),
        (CORE.format("fopid"), CORE.format("sifoflc")),
        ("T-S inference only (7x7)", "SIFLC inference only (7 rules)"),
    ):
        print(f"  {num} / {den} = {by[num] / by[den]:.4g}")
    print("\nagreement with auv_control_node.fuzzy on 50 points (max |difference| of u0):")
    for tag, (d_sim, d_sk) in checks.items():
        print(f"  {tag:13s} simpful {d_sim:.2e}   scikit-fuzzy {d_sk:.2e} (Mamdani centroid)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
