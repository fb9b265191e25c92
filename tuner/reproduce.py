"""``auv-tuner reproduce``: regenerate the results page (``docs/results.md``) and its figures.

From nothing: HPSO-tune each controller type in the paper's structure (seeded, the paper's
budget), run the paper's Table 3 sets, the tuned sets and the working cascade sets as recorded
graphs, plot them in the manner of Figs. 10-16, check the paper's Sect. 5 claims, run the
robustness study, and write the page. Work files (results files, bags) go under ``bags/`` and are
not committed; an existing results file of the same configuration is replayed, not re-run.

The page ends with a link to the studies page (``docs/studies.md``): the studies beyond the paper
are not part of the product and are not rerun here; ``python -m auv_studies`` (the studies
package, run from the repository root) reruns them and writes that page.
"""

from __future__ import annotations

import shutil
import sys
import time
from pathlib import Path

from auv_control_node.paramfile import packaged_param_file
from auv_control_node.registry import display_name
from auv_launch.launch import launch
from auv_score import load_paper_table4
from auv_score.bagdata import load_run
from auv_score.plots import plot_rates, plot_states, plot_trajectory
from auv_score.summary import summarize
from tuner.errors import TunerError
from tuner.mission import MissionSpec, axis_setup_from_files
from tuner.report.results_page import TYPES, Run, render
from tuner.robustness import current_cases, distribution, run_case, uncertainty_cases
from tuner.spiral_graph import spiral_dive_graph

STUDIES_LINK = (
    "\n## Beyond the paper: the studies\n\n"
    "The studies beyond the paper (structural aids, tuning on equal terms, the control rate, "
    "sensors that lie) are on a page of their own, [studies.md](studies.md), written from their "
    "output files by `python -m auv_studies` (which also reruns them).\n"
)
"""The last section of the results page: where the studies are."""


def _graph_run(
    label: str, controller: str, params: Path, folder: Path, end_time: float, *, tuned: bool
) -> Run:
    # a tuned file holds the tuned fields only: over the graph's files, as it was tuned
    desc, overrides = spiral_dive_graph(controller, params, end_time, over_graph_files=tuned)
    if folder.exists():
        shutil.rmtree(folder)
    result = launch(desc, mode="composed", overrides=overrides, run_dir=folder)
    if not result.ok:
        raise TunerError(f"{label}: {result.message}")
    data = load_run(folder / "spiral_dive.mcap")
    return Run(label, controller, params, data, summarize(data))


def robustness(samples: int, seed: int, end_time: float = 300.0) -> list[list[str]]:
    """Distribution rows of the working sets under currents and coefficient uncertainty."""
    from auv_sim_node.vehicle import load_vehicle

    vehicle, rows = load_vehicle(), []
    for controller in TYPES:
        f = packaged_param_file(controller).with_name(f"{controller}_cascade.yaml")
        base = MissionSpec(
            heading=axis_setup_from_files(f), depth=axis_setup_from_files(f), end_time=end_time
        )
        groups = {
            "horizontal current 0.1/0.3 m/s, 4 directions": current_cases(
                base, [0.1, 0.3], [0, 90, 180, 270]),
            "vertical current -0.1..0.1 m/s": current_cases(base, [], [], [-0.1, -0.05, 0.05, 0.1]),
            f"coefficients +-10 % ({samples})": uncertainty_cases(
                base, vehicle, [0.1], samples, seed),
            f"coefficients +-20 % ({samples})": uncertainty_cases(
                base, vehicle, [0.2], samples, seed + 1),
        }  # fmt: skip
        for group, cases in groups.items():
            res = [run_case(spec, label) for label, spec in cases]
            ok = [r.summary for r in res if r.summary is not None]
            fit = distribution([s.fitness for s in ok])
            dz = distribution([s.rms_depth_error_last200_m for s in ok])
            dy = distribution([s.rms_yaw_error_last200_deg for s in ok])
            rows.append(
                [
                    display_name(controller),
                    group,
                    str(len(res)),
                    str(len(res) - len(ok)),
                    f"{fit['min']:.2f} / {fit['median']:.2f} / {fit['max']:.2f}",
                    f"{dz['median']:.3f} / {dz['max']:.3f}",
                    f"{dy['median']:.3f} / {dy['max']:.3f}",
                ]
            )
    return rows


def reproduce(
    *,
    out: str = "docs/results",
    work: str = "bags/reproduce",
    seed: int = 1,
    workers: int = 2,
    samples: int = 10,
    end_time: float = 300.0,
    generations: int = 20,
    particles: int = 10,
) -> int:
    """Regenerate the results page; returns the exit code. The studies beyond the paper are
    rerun by ``python -m auv_studies``, not here: the page links to their page."""
    from tuner.search.evaluate import EvaluationOptions
    from tuner.search.tune import tune

    out_dir, work_dir = Path(out), Path(work)
    out_dir.mkdir(parents=True, exist_ok=True)
    (work_dir / "tuning").mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    print(
        f"reproduce: {len(TYPES)} HPSO runs of {particles * (generations + 1)} graph evaluations "
        f"(about 3 min each with 2 workers on a 2-core machine; an existing results file is "
        f"replayed), {3 * len(TYPES)} recorded runs, {len(TYPES) * (12 + 2 * samples)} robustness "
        f"missions: expect 12-15 min from nothing (the studies beyond the paper: "
        f"python -m auv_studies)",
        file=sys.stderr,
    )
    tuned = {}
    for controller in TYPES:
        path = work_dir / "tuning" / f"{controller}_direct_seed{seed}.jsonl"
        tuned[controller] = tune(
            controller,
            structure="direct",
            seed=seed,
            workers=workers,
            results_path=path,
            resume=path.exists(),
            end_time=end_time,
            generations=generations,
            particles=particles,
            evaluation=EvaluationOptions(end_time=end_time),
        )
        shutil.copy(tuned[controller].plot_path, out_dir / f"convergence_{controller}.png")
        print(
            f"  tuned {controller}: fitness {tuned[controller].best_fitness:.4f}", file=sys.stderr
        )
    runs: dict[tuple[str, str], Run] = {}
    for controller in TYPES:
        sets = {
            "paper": Path(str(packaged_param_file(controller))),
            "tuned": tuned[controller].params_path,
            "working": Path(str(packaged_param_file(controller))).with_name(
                f"{controller}_cascade.yaml"
            ),
        }
        for kind, params in sets.items():
            runs[(controller, kind)] = _graph_run(
                f"{controller} {kind}",
                controller,
                params,
                work_dir / "runs" / f"{controller}_{kind}",
                end_time,
                tuned=kind == "tuned",
            )
    for (controller, kind), run in runs.items():
        title = f"{display_name(controller)} ({kind} parameters)"
        plot_rates(run.data, out_dir / f"rates_{controller}_{kind}.png", title)
        if controller == "sifoflc":
            plot_trajectory(run.data, out_dir / f"trajectory_sifoflc_{kind}.png", title)
            plot_states(run.data, out_dir / f"states_sifoflc_{kind}.png", title)
    rob = robustness(samples, seed, end_time)
    page = render(
        tuned=tuned,
        runs=runs,
        robustness=rob,
        seed=seed,
        wall=time.monotonic() - t0,
        samples=samples,
        paper=load_paper_table4(),
        particles=particles,
        generations=generations,
        end_time=end_time,
    )
    page += STUDIES_LINK
    (out_dir.parent / "results.md").write_text(page)
    print(
        f"wrote {out_dir.parent / 'results.md'} and {out_dir}/*.png in "
        f"{(time.monotonic() - t0) / 60:.1f} min",
        file=sys.stderr,
    )
    return 0
