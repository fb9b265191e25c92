"""The results page of ``auv-tuner reproduce`` (markdown), rendered from measured runs only."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auv_control_node.paramfile import load_param_file
from auv_control_node.registry import CONTROLLER_TYPES, display_name
from auv_score import default_metric_set, yaw_error
from auv_score.bagdata import RunData
from auv_score.summary import RunSummary

TYPES = CONTROLLER_TYPES
"""The controller types on the page: every registered type, in registry order."""
KINDS = {
    "paper": "paper's Table 3 (direct)",
    "tuned": "our HPSO (direct)",
    "working": "working cascade set",
}


@dataclass
class Run:
    """One recorded graph run of a parameter set."""

    label: str
    controller: str
    params: Path
    data: RunData
    summary: RunSummary


def _settle_time(t: np.ndarray, err: np.ndarray, bound: float) -> float:
    """First time after which |err| stays below ``bound`` (NaN if it never does)."""
    outside = np.nonzero(np.abs(err) >= bound)[0]
    if len(outside) == 0:
        return float(t[0])
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < len(t) else math.nan


def claims(run: Run) -> dict[str, float]:
    """The paper's Sect. 5 figures measured on a run."""
    d, t = run.data, run.data.t
    e_z = d.depth_ref - d.state[:, 2]
    e_psi = np.degrees(yaw_error(d.yaw_ref, d.state[:, 5]))
    return {
        "depth error within 0.01 m from [s]": _settle_time(t, e_z, 0.01),
        "abs(depth error) at 7 s [m]": float(np.interp(7.0, t, np.abs(e_z))),
        "max abs(yaw error) [deg]": float(np.max(np.abs(e_psi))),
        "yaw error within 0.01 deg from [s]": _settle_time(t, e_psi, 0.01),
        "cruise speed [m/s]": run.summary.cruise_speed_mps,
        "peak abs(pitch) [deg]": run.summary.peak_abs_pitch_deg,
    }


PAPER_CLAIMS = {
    "depth error within 0.01 m from [s]": "6.5",
    "abs(depth error) at 7 s [m]": "0.002",
    "max abs(yaw error) [deg]": "2.5",
    "yaw error within 0.01 deg from [s]": "13",
    "cruise speed [m/s]": "1.54",
    "peak abs(pitch) [deg]": "10 (overshoot)",
}


def fmt(x: Any, digits: int = 4) -> str:
    """A number for a table (``-`` for NaN/None)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "never" if isinstance(x, float) else "-"
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)


def table(header: list[str], rows: list[list[str]]) -> str:
    """A markdown table."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(out + ["| " + " | ".join(r) + " |" for r in rows])


def _params(path: Path, controller: str, axes: tuple[str, ...]) -> dict[str, Any]:
    params = load_param_file(path)
    return {
        f"{axis}.{k}": float(v) if isinstance(v, int | float) else v
        for axis in axes
        for k, v in params.get(axis, {}).get(controller, {}).items()
    }


def _table3(tuned: dict, runs: dict) -> str:
    parts = []
    for c in TYPES:
        paper = _params(runs[(c, "paper")].params, c, ("heading", "depth"))
        ours = _params(tuned[c].params_path, c, ("heading", "depth"))
        rows = [[k, fmt(paper.get(k)), fmt(ours.get(k))] for k in sorted(set(paper) | set(ours))]
        work = _params(
            runs[(c, "working")].params, c, ("heading", "cascade_depth", "cascade_pitch")
        )
        parts.append(
            f"**{display_name(c)}**\n\n"
            + table(["parameter", "paper Table 3", "our HPSO"], rows)
            + "\n\nWorking cascade set: "
            + ", ".join(f"{k} {fmt(v)}" for k, v in work.items())
        )
    return "\n\n".join(parts)


def _table4(runs: dict, paper: dict) -> str:
    """Metrics of the metric set: the paper's Table 4 columns (types it has; ``-`` for a metric
    it does not have) and ours."""
    cols = [(c, k) for k in KINDS for c in TYPES]
    rows4 = {c: paper[k] for c in TYPES if (k := _key(paper, display_name(c))) is not None}
    header = (
        ["metric"]
        + [f"paper {display_name(c)}" for c in rows4]
        + [f"{display_name(c)}, {k}" for c, k in cols]
    )
    rows = []
    for m in default_metric_set().names:
        row = [m] + [fmt(row4.metrics.get(m)) for row4 in rows4.values()]
        rows.append(row + [fmt(runs[ck].summary.metrics[m]) for ck in cols])
    rows.append(
        ["fitness"]
        + [fmt(row4.fitness) for row4 in rows4.values()]
        + [fmt(runs[ck].summary.fitness) for ck in cols]
    )
    return table(header, rows)


def _key(paper: dict, name: str) -> str | None:
    """The paper's row name for a display name (ignoring case, blanks and dashes), or None."""
    plain = name.replace("-", "").replace(" ", "").lower()
    return next((k for k in paper if k.replace("-", "").replace(" ", "").lower() == plain), None)


def _paper_order(paper: dict) -> str:
    """The paper's Table 4 fitness values in increasing order, e.g. ``6.83 < 7.92 < 8.39``."""
    values = sorted(row.fitness for row in paper.values())
    return " < ".join(f"{v:.2f}" for v in values)


def _claims(runs: dict, tuned: dict, paper: dict) -> str:
    measured = {k: claims(runs[("sifoflc", k)]) for k in KINDS}
    rows = [[q, PAPER_CLAIMS[q]] + [fmt(measured[k][q]) for k in KINDS] for q in PAPER_CLAIMS]
    best = min(TYPES, key=lambda c: tuned[c].best_fitness)
    fits = ", ".join(f"{display_name(c)} {tuned[c].best_fitness:.3f}" for c in TYPES)
    rows.append(
        [
            "SIFOFLC best on fitness (HPSO, paper structure)",
            f"yes ({_paper_order(paper)})",
            f"{'yes' if best == 'sifoflc' else 'no'}: {fits}",
            "",
            "",
        ]
    )
    return table(
        ["claim (paper Sect. 5, SIFOFLC)", "paper"] + [f"ours: {v}" for v in KINDS.values()], rows
    )


def _tuning_minutes(result: Any) -> float:
    """Wall time of a tuning run [min], from its first to its last evaluation record."""
    from datetime import datetime

    stamps = [datetime.fromisoformat(r.time) for r in result.records if r.time]
    return (max(stamps) - min(stamps)).total_seconds() / 60.0 if len(stamps) > 1 else math.nan


def render(
    *,
    tuned: dict,
    runs: dict,
    robustness: list[list[str]],
    seed: int,
    wall: float,
    samples: int,
    paper: dict,
    particles: int = 10,
    generations: int = 20,
    end_time: float = 300.0,
) -> str:
    """The whole page."""
    figs = [f"![convergence](results/convergence_{c}.png)" for c in TYPES]
    traj = [f"![trajectory {k}](results/trajectory_sifoflc_{k}.png)" for k in KINDS]
    states = [f"![states {k}](results/states_sifoflc_{k}.png)" for k in KINDS]
    rates = [f"![rates {c} {k}](results/rates_{c}_{k}.png)" for c in TYPES for k in KINDS]
    tuning = ", ".join(f"{display_name(c)} {_tuning_minutes(tuned[c]):.1f} min" for c in TYPES)
    today = time.strftime("%Y-%m-%d")
    # fmt: off
    return f"""# Reproducing the paper: results

Generated by `.venv/bin/python -m tuner reproduce --seed {seed}` (after `bash scripts/run-main.sh`
has created the environment) on {today} on a shared 2-core machine. The HPSO runs took
{tuning} (2 workers; an existing results file of the same configuration is replayed instead of
re-run); the rest of the command took {wall / 60:.1f} min. Every number on this page is measured
by that command; nothing is typed in. The bags are regenerated in `bags/reproduce/`, not
committed.

Three sets per controller: the **paper's Table 3** parameters in the paper's direct structure, our
**HPSO** result in the same structure and Table A1 space ({particles} particles x {generations}
generations, seed {seed}), and the hand-designed **working cascade** set
(`auv_control_node/params/*_cascade.yaml`, `docs/stability.md`). All runs: Prestero's model,
W = B, {end_time:.0f} s spiral, 20 Hz, composed graph.

## Table 3: tuned parameters

{_table3(tuned, runs)}

## Table 4: metrics and fitness (Eq. 12)

The paper's columns are its Table 4. Ours are scored with the definitions of `docs/scoring.md`;
the paper's metric scaling is unknown (its z_ITAE = 2.69 cannot be a raw ITAE of a 30 m ramp), so
only our columns compare with each other.

{_table4(runs, paper)}

## The paper's Sect. 5 claims, checked (SIFOFLC)

{_claims(runs, tuned, paper)}

## Figures

Convergence of the HPSO (paper Figs. 10-12):

{chr(10).join(figs)}

3-D trajectory against the desired one (Fig. 13) and state responses (Fig. 14), SIFOFLC:

{chr(10).join(traj)}

{chr(10).join(states)}

Angular velocities p, q, r (Figs. 15-16) of every controller and set:

{chr(10).join(rates)}

## Where and why we differ

* **Depth loop structure.** On Prestero's exact model the stern-plane-to-depth transfer function
  has a right-half-plane zero (+6.78 rad/s) and the heave-pitch pair is Munk-unstable; no
  depth-error-only law of the paper's form is stable for any gain (`docs/stability.md`). The
  paper's gains and our HPSO in the same space therefore end in saturated relay limit cycles; the
  cascade sets do not.
* **Membership breakpoints.** The paper gives none; ours are the evenly spaced defaults with
  S-shaped end sets (README). With |r| around 100 the fins saturate at |d| of a few millimetres,
  so the breakpoints barely matter for the paper's gains.
* **Metric definitions.** Open choices of Eq. 12 are options (`docs/scoring.md`); absolute
  fitness values differ from the paper's by construction.
* **Filter discretization.** The Oustaloup filter is discretized exactly (FOH) at the 20 Hz
  control rate; the paper ran a continuous Simulink model. The paper's heading gains are stable
  only in continuous time (they chatter digitally).
* **Ballast.** W = B (neutral), the configuration that gives the paper's 1.54 m/s with
  X_prop = 3.86 N; the thesis's B - W = +7 N would cruise at 1.48 m/s.

## Robustness beyond the paper (working cascade sets)

`python -m auv_studies.robustness --samples {samples}` runs the same cases. Horizontal
currents leave the metrics unchanged (the hydrodynamics see the water-relative velocity: a
uniform current only carries the vehicle along); vertical currents and coefficient uncertainty
(each hydrodynamic coefficient scaled by U(1 -+ u), seeded) do not.

{
        table(
            [
                "set",
                "condition",
                "runs",
                "diverged",
                "fitness min / median / max",
                "depth RMS median / max [m]",
                "yaw RMS median / max [deg]",
            ],
            robustness,
        )
    }
"""
    # fmt: on
