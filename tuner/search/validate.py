"""What a tuning's best does where it was not tuned: the held-out scenarios and the graph.

After a tuning (:func:`tuner.search.tune.tune` with ``held_out``) its best position is evaluated
three more times with the tuning's own objective, each an ordinary evaluation
(:func:`tuner.search.evaluate.evaluate`):

* **nominal, plain loop**: the nominal run alone (:func:`tuner.mission.run_mission`);
* **nominal, recorded graph**: the same as a composed graph recorded to a bag and scored from it
  (the tuner's graph path); it must give the plain loop's score (both are the same cores on the
  same tick order: the difference is printed, to the last bit);
* **held-out scenarios, plain loop**: every scenario of ``held_out`` (default the packaged
  ``held_out`` set: other coefficient draws, other current directions, other noise seeds),
  each scored, feasibility and violated constraints named, and the set's aggregate with the
  tuning's own aggregate.

:func:`format_validation` prints them side by side (nominal first, then each held-out scenario):
score, feasibility, the paper's Eq. 12, depth and yaw RMS (last 200 s), fins at their limit.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tuner.search.evaluate import EvaluationOptions, evaluate, make_task
from tuner.search.results import EvaluationRecord
from tuner.search.space import SearchSpace

HELD_OUT = "held_out"
"""The packaged held-out scenario set (``tuner/data/scenarios/held_out.yaml``)."""


@dataclass(frozen=True)
class Validation:
    """The best of a tuning away from its training (module docstring)."""

    nominal: EvaluationRecord
    """Nominal run, plain loop."""
    graph: EvaluationRecord | None
    """Nominal run, recorded graph (``None`` if not asked for)."""
    held_out: EvaluationRecord
    """Every held-out scenario, plain loop (``summary["scenarios"]`` holds each)."""
    held_out_ref: str
    objective: str

    @property
    def graph_difference(self) -> float:
        """|graph - plain loop| of the nominal score (NaN without a graph run)."""
        if self.graph is None:
            return math.nan
        return abs(self.graph.fitness - self.nominal.fitness)

    def as_dict(self) -> dict[str, Any]:
        """Plain data (the ``<stem>_validation.json`` file)."""
        return {
            "objective": self.objective,
            "held_out": self.held_out_ref,
            "nominal": dataclasses.asdict(self.nominal),
            "graph": dataclasses.asdict(self.graph) if self.graph is not None else None,
            "held_out_runs": dataclasses.asdict(self.held_out),
            "graph_difference": self.graph_difference if self.graph is not None else None,
        }


def _robust(evaluation: EvaluationOptions, scenarios: str, engine: str) -> EvaluationOptions:
    """``evaluation`` flown on ``scenarios`` with ``engine``; the objective is kept, and the
    per-scenario report is always made (a nominal eq12 evaluation asks for it by name)."""
    objective = evaluation.objective
    return dataclasses.replace(evaluation, scenarios=scenarios, engine=engine,
                               objective=objective, retries=1)  # fmt: skip


def validate(
    space: SearchSpace,
    position: tuple[float, ...],
    evaluation: EvaluationOptions,
    run_dir: str | Path,
    *,
    held_out: str = HELD_OUT,
    graph: bool = True,
) -> Validation:
    """Evaluate ``position`` nominally (plain loop and, with ``graph``, a recorded graph) and on
    every scenario of ``held_out`` (plain loop), with ``evaluation``'s objective and aggregate.

    Runs go to ``<run_dir>/nominal``, ``<run_dir>/graph``, ``<run_dir>/held_out``.
    """
    folder = Path(run_dir)

    def one(options: EvaluationOptions, name: str) -> EvaluationRecord:
        task = make_task(0, 0, position, space, options, folder)
        task = dataclasses.replace(task, run_dir=str(folder / name))
        return evaluate(task)[-1]

    nominal_opts = _robust(evaluation, "nominal", "mission")
    nominal = one(nominal_opts, "nominal")
    on_graph = None
    if graph:
        graph_opts = dataclasses.replace(nominal_opts, engine="graph", mode="composed")
        on_graph = one(graph_opts, "graph")
    held = one(_robust(evaluation, held_out, "mission"), "held_out")
    return Validation(nominal, on_graph, held, held_out, evaluation.objective)


def _row(name: str, entry: dict[str, Any]) -> str:
    def num(key: str, fmt: str) -> str:
        v = entry.get(key)
        return format(v, fmt) if isinstance(v, int | float) and math.isfinite(v) else "-"

    viol = ", ".join(entry.get("violations") or []) or "-"
    relay = ", ".join(entry.get("relay") or []) or "-"
    return (
        f"{name:26s} {num('score', '9.4f')} {'yes' if entry.get('feasible') else 'no':>8s} "
        f"{num('eq12', '7.3f')} {num('rms_depth_error_last200_m', '10.3g')} "
        f"{num('rms_yaw_error_last200_deg', '9.3g')} {num('stern_saturated_pct', '6.1f')} "
        f"{num('rudder_saturated_pct', '6.1f')}  {relay:13s} {viol}"
    )


def format_scenarios(summary: dict[str, Any], title: str) -> list[str]:
    """The per-scenario rows of a robust record's ``summary`` (empty for a paper evaluation)."""
    scenarios = summary.get("scenarios", {})
    if not scenarios:
        return []
    head = (
        f"{'scenario':26s} {'score':>9s} {'feasible':>8s} {'Eq. 12':>7s} {'depth RMS':>10s} "
        f"{'yaw RMS':>9s} {'sat S':>6s} {'sat R':>6s}  {'relay':13s} violated constraints"
    )
    return [title, head, *(_row(name, e) for name, e in scenarios.items())]


def format_validation(v: Validation) -> str:
    """The side-by-side table of a :class:`Validation` (module docstring)."""
    head = (
        f"{'scenario':26s} {'score':>9s} {'feasible':>8s} {'Eq. 12':>7s} {'depth RMS':>10s} "
        f"{'yaw RMS':>9s} {'sat S':>6s} {'sat R':>6s}  {'relay':13s} violated constraints"
    )
    units = f"{'':26s} {v.objective:>9s} {'':>8s} {'':>7s} {'[m]':>10s} {'[deg]':>9s} "
    units += f"{'[%]':>6s} {'[%]':>6s}"
    lines = [
        f"The best away from its training: objective {v.objective}; nominal (plain loop"
        + (" and recorded graph" if v.graph is not None else "")
        + f") and the held-out scenarios ({v.held_out_ref}), side by side",
        head,
        units,
    ]
    rows = [("nominal (plain loop)", v.nominal), ("nominal (recorded graph)", v.graph)]
    for label, rec in rows:
        if rec is None:
            continue
        entry = next(iter(rec.summary.get("scenarios", {}).values()), {})
        lines.append(_row(label, entry) if rec.ok else f"{label:26s} {rec.status}: {rec.message}")
    held = v.held_out.summary.get("scenarios", {})
    for name, entry in held.items():
        lines.append(_row(name, entry))
    if held:
        aggregate = v.held_out.summary.get("aggregate", "")
        feasible = sum(1 for e in held.values() if e.get("feasible"))
        relays = sum(1 for e in held.values() if e.get("relay"))
        lines.append(
            f"{'held-out ' + aggregate:26s} {v.held_out.fitness:9.4f} "
            f"{f'{feasible}/{len(held)}':>8s}   relay cycles in {relays} of {len(held)}"
        )
    if v.graph is not None:
        lines.append(
            f"graph vs plain loop, nominal score: {v.graph.fitness!r} vs {v.nominal.fitness!r} "
            f"(|difference| {v.graph_difference:.3g})"
        )
    return "\n".join(lines)
