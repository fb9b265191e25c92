"""Quiet warm starts of the robust tunings: a grid over each axis's gains and error filters
that the runtime gain check accepts and that keeps the fin off its limit in sensor noise.

    python -m auv_studies.quiet_starts            # writes tuner/data/starts/<type>_quiet.yaml

Why: under 3-5 cm of depth noise and 0.5-1 deg of heading noise every set a robust tuning without
measurement filters found puts a fin at its limit most of the run, and most of the robust search
box (Table A1 with the cascade, aids, robust and filter ranges) is refused by the controller
nodes' gain check (:mod:`auv_control_node.safety`): a uniform swarm rarely starts where a set is
both accepted and quiet. This study finds such a set per type on the TRAINING scenarios only
(``nominal`` and ``noise`` of ``tuner/data/scenarios/training.yaml``; the held-out set stays
unseen) and writes it as a start for ``auv-tuner tune --start-from``. The packaged starts and
``docs/stability_output/study_quiet_starts.txt`` were written when the filters acted on the
measurements and the training noise had no gyro noise; a rerun now filters the errors (no lag
behind the ramps) and measures in the training set's gyro noise too.

Method (plain loop, 300 s; :data:`DEPTH_GRID`, :data:`HEADING_GRID`): every stack is the graph's
controller files, then ``auv_control_node/params/aids_water.yaml`` (feed-forward from the speed
through the water, integral paths), then the candidate. The depth stages are swept first with
the heading of :data:`HEADING_BASE`, then the heading with the chosen depth. A candidate counts
only if the gain check accepts its axis at the cruise; it is ranked by (the number of its fin's
constraints violated in the ``noise`` run, its fin's time at the limit there, its axis's error
RMS over the whole nominal run), lowest first.
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_control_node.safety import check_law
from auv_score.objectives import score_run
from auv_studies.missions import param_file
from tuner.mission import AxisSetup, MissionSpec, axis_setup_from_files, run_mission
from tuner.scenarios import Scenario, resolve

GRAPH_FILES = ("fopid_cascade", "ts_flc_cascade", "sifoflc_cascade")
"""The graph's controller files, in its order (auv_launch/graphs/spiral_dive.yaml)."""
OUT = Path("tuner") / "data" / "starts"
HEADING_BASE = {"sifoflc": {"r": 1.0, "alpha": 0.5}, "fopid": {"kp": 1.0, "ki": 0.0, "kd": 1.0},
                "ts_flc": {"r": 1.0}}  # fmt: skip
"""The heading law while the depth stages are swept (moderate gains)."""
DEPTH_GRID: dict[str, dict[str, Sequence[float]]] = {
    "sifoflc": {"cascade_depth.r": (-0.1, -0.2, -0.5), "cascade_depth.alpha": (0.3, 0.7, 1.0),
                "cascade_pitch.r": (-1.2, -2.4), "cascade_pitch.alpha": (0.7, 1.0),
                "depth_filter_tau": (0.5, 1.0), "pitch_filter_tau": (0.0, 0.05)},
    "fopid": {"cascade_depth.kp": (-0.1, -0.3, -0.8), "cascade_depth.kd": (-0.3, -1.0),
              "cascade_pitch.kp": (-0.6, -1.2), "cascade_pitch.kd": (-0.3, -0.7, -1.4),
              "cascade_pitch.mu": (0.5, 1.0), "depth_filter_tau": (1.0,),
              "pitch_filter_tau": (0.1, 0.3)},
    "ts_flc": {"cascade_depth.r": (-0.1, -0.25, -0.5, -1.0), "cascade_pitch.r": (-0.35, -0.7, -1.4),
               "depth_filter_tau": (0.5, 1.0), "pitch_filter_tau": (0.0, 0.05)},
}  # fmt: skip
"""Values swept per depth field (``<stage>.<field>`` of the type, or an axis run setting)."""
HEADING_GRID: dict[str, dict[str, Sequence[float]]] = {
    "sifoflc": {"heading.r": (0.5, 1.0, 2.0, 4.0), "heading.alpha": (0.2, 0.5, 0.8),
                "heading.integral.ki": (0.0, 0.02), "yaw_filter_tau": (0.2, 0.5, 1.0)},
    "fopid": {"heading.kp": (0.5, 1.0, 2.0), "heading.kd": (0.5, 1.0, 2.0),
              "heading.mu": (0.6, 1.0), "heading.integral.ki": (0.0, 0.02),
              "yaw_filter_tau": (0.2, 0.5, 1.0)},
    "ts_flc": {"heading.r": (0.25, 0.5, 1.0, 2.0, 4.0), "heading.integral.ki": (0.0, 0.02),
               "yaw_filter_tau": (0.2, 0.5, 1.0)},
}  # fmt: skip
FIN = {"heading": "rudder", "depth": "stern"}


@dataclass(frozen=True)
class Candidate:
    """One grid point of one axis and how it did."""

    values: dict[str, float]
    violations: int
    at_limit: float
    """Its fin's share of the steady window at the limit in the noise run [-]."""
    rms: float
    """Its axis's error RMS over the nominal run [m or rad]."""

    @property
    def key(self) -> tuple[float, float, float]:
        """The ranking (lowest first)."""
        return (self.violations, self.at_limit, self.rms)


def overlay(type_name: str, values: Mapping[str, float]) -> dict[str, Any]:
    """``ros__parameters`` of a candidate: ``<stage>.<field>`` into the type's stage sections,
    ``<stage>.integral.<field>`` into the stage's integral path, the rest as run settings."""
    out: dict[str, Any] = {"controller_type": type_name, "structure": "cascade"}
    for key, value in values.items():
        parts = key.split(".")
        if len(parts) == 1:
            out[key] = float(value)
            continue
        stage, section = (parts[0], parts[1]) if len(parts) == 3 else (parts[0], type_name)
        out.setdefault(stage, {}).setdefault(section, {})[parts[-1]] = float(value)
    return out


def setups(type_name: str, params: Mapping[str, Any], tmp: Path) -> tuple[AxisSetup, AxisSetup]:
    """(heading, depth) of the stack: graph files, aids_water.yaml, the candidate."""
    tmp.write_text(yaml.safe_dump({"/**": {"ros__parameters": dict(params)}}), encoding="utf-8")
    files = (*(param_file(f) for f in GRAPH_FILES), param_file("aids_water"), tmp)
    return (axis_setup_from_files(*files, controller_type=type_name),
            axis_setup_from_files(*files, controller_type=type_name))  # fmt: skip


def grid(spec: Mapping[str, Sequence[float]]) -> Iterator[dict[str, float]]:
    """Every combination of the swept values."""
    names = list(spec)
    for combo in itertools.product(*(spec[n] for n in names)):
        yield dict(zip(names, combo, strict=True))


def judge(type_name: str, axis: str, values: Mapping[str, float], fixed: Mapping[str, float],
          noise: Scenario, tmp: Path) -> Candidate | None:  # fmt: skip
    """The grid point ``values`` (the rest at ``fixed``) and its ranking figures; ``None`` when
    the gain check refuses its axis."""
    heading, depth = setups(type_name, overlay(type_name, {**fixed, **values}), tmp)
    setup = heading if axis == "heading" else depth
    if not check_law(setup.law(axis)).safe:
        return None
    spec = MissionSpec(heading=heading, depth=depth)
    fin = FIN[axis]
    noisy = run_mission(noise.apply(spec), shadow=False)
    nominal = run_mission(spec, shadow=False)
    if noisy.diverged or nominal.diverged:
        return None
    res = score_run(noisy.to_run(), "tracking", fin_limit=noise.physics_config().fin_limit)
    bad = sum(1 for v in res.violations if v.startswith(fin))
    if axis == "depth":
        err = nominal.depth_ref - nominal.state[:, 2]
    else:
        err = np.unwrap(nominal.yaw_ref - nominal.state[:, 5])
    return Candidate(dict(values), bad, res.constraints[f"{fin}_at_limit"],
                     float(np.sqrt(np.mean(err**2))))  # fmt: skip


def best_of(type_name: str, axis: str, fixed: Mapping[str, float], spec: Mapping[str, Any],
            noise: Scenario, tmp: Path, log: Any) -> Candidate:  # fmt: skip
    """The best accepted grid point of one axis (the others at ``fixed``)."""
    judged = (judge(type_name, axis, values, fixed, noise, tmp) for values in grid(spec))
    found = [c for c in judged if c is not None]
    if not found:
        raise RuntimeError(f"{type_name} {axis}: the gain check refuses every grid point")
    found.sort(key=lambda c: c.key)
    log.write(f"{type_name} {axis}: {len(found)} of {math.prod(len(v) for v in spec.values())} "
              f"accepted; best {found[0].values} (violations {found[0].violations}, at limit "
              f"{found[0].at_limit:.3f}, nominal RMS {found[0].rms:.4g})\n")  # fmt: skip
    return found[0]


NOTE = """# A quiet warm start of a robust {name} tuning (auv-tuner tune --start-from), written by
# python -m auv_studies.quiet_starts (this project's; the training scenarios only): the grid
# point of each axis the runtime gain check accepts that keeps its fin off its limit in the
# training noise scenario, ranked by violated fin constraints there, then time at the limit,
# then the nominal error RMS; loaded after the graph's controller files and aids_water.yaml.
# depth: {depth}
# heading: {heading}
"""


def write_start(type_name: str, heading: Candidate, depth: Candidate, out: Path) -> Path:
    """The start file of one type: aids_water.yaml's settings, then both axes' best points."""
    from auv_control_node.paramfile import load_param_file
    from auv_control_node.registry import display_name

    params = load_param_file(param_file("aids_water"))
    params.update({"controller_type": type_name, "structure": "cascade"})
    base = {f"heading.{k}": v for k, v in HEADING_BASE[type_name].items()}
    for key, value in overlay(type_name, {**base, **heading.values, **depth.values}).items():
        if isinstance(value, Mapping):
            params.setdefault(key, {}).update(value)
        else:
            params[key] = value
    path = out / f"{type_name}_quiet.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)

    def fig(c: Candidate) -> str:
        return (f"{c.values}; noise: {c.violations} fin constraint(s) violated, at the limit "
                f"{100 * c.at_limit:.2f} %; nominal error RMS {c.rms:.4g}")  # fmt: skip

    body = yaml.safe_dump({"/**": {"ros__parameters": params}}, sort_keys=False)
    path.write_text(NOTE.format(name=display_name(type_name), depth=fig(depth),
                                heading=fig(heading)) + body, encoding="utf-8")  # fmt: skip
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point (see the module docstring)."""
    p = argparse.ArgumentParser(prog="python -m auv_studies.quiet_starts", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--types", nargs="+", default=list(DEPTH_GRID), choices=list(DEPTH_GRID))
    p.add_argument("--out", type=Path, default=OUT)
    args = p.parse_args(argv)
    noise = {s.name: s for s in resolve("training")}["noise"]
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir) / "candidate.yaml"
        for t in args.types:
            base = {f"heading.{k}": v for k, v in HEADING_BASE[t].items()}
            depth = best_of(t, "depth", base, DEPTH_GRID[t], noise, tmp, sys.stdout)
            heading = best_of(t, "heading", {**base, **depth.values}, HEADING_GRID[t], noise,
                              tmp, sys.stdout)  # fmt: skip
            print(write_start(t, heading, depth, args.out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
