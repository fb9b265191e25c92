"""The structural aids (beyond the paper) on every type's working cascade set, side by side.

For each controller type: its working set alone, with the reference feed-forward, with the
integral paths, and with both (``auv_control_node/params/aids.yaml``: feed-forward gain from the
nonlinear steady spiral, hand-set integral gains), each a 300 s spiral in the plain loop
(``tuner.mission.run_mission``, bit-identical to the graph: ``tests/graph/test_determinism.py``).
Figures over the last 200 s as the main job prints them, and the Eq. 12 fitness. Prints a
markdown table (``python -m auv_studies --run aids`` saves it as
``docs/stability_output/study_aids.txt``).

    python -m auv_studies.aids
"""

from __future__ import annotations

import argparse
import dataclasses
from importlib import resources
from pathlib import Path

from auv_control_node.axis import INTEGRAL
from auv_control_node.paramfile import load_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_score.summary import summarize
from tuner.mission import AxisSetup, MissionSpec, axis_setup_from_files, run_mission

PARAMS = Path(str(resources.files("auv_control_node") / "params"))
AIDS = PARAMS / "aids.yaml"


def _without(setup: AxisSetup, *, ff: bool, integral: bool) -> AxisSetup:
    """``setup`` (loaded with the aids) with the feed-forward and/or the integrals taken out."""
    params = {s: {k: v for k, v in d.items() if integral or k != INTEGRAL}
              for s, d in setup.params.items()}  # fmt: skip
    cfg = dataclasses.replace(setup.cfg, feedforward=ff)
    return AxisSetup(cfg, params)


def main(argv: list[str] | None = None) -> None:
    argparse.ArgumentParser(
        prog="python -m auv_studies.aids", description=__doc__.splitlines()[0]
    ).parse_args(argv)
    aids = load_param_file(AIDS)
    print(f"aids: {AIDS.name} (feed-forward gain {aids['yaw_rate_ff_gain']} rad/(rad/s))")
    print("| type | aids | depth RMS [m] | yaw RMS [deg] | peak pitch [deg] | stern at limit [%]"
          " | fitness |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for t in CONTROLLER_TYPES:
        files = (PARAMS / f"{t}_cascade.yaml", AIDS)
        for label, ff, integral in (("none", False, False), ("feed-forward", True, False),
                                    ("integral", False, True), ("both", True, True)):  # fmt: skip
            axes = {
                axis: _without(axis_setup_from_files(*files), ff=ff, integral=integral)
                for axis in ("heading", "depth")
            }
            s = summarize(run_mission(MissionSpec(**axes)).to_run())
            print(f"| {t} | {label} | {s.rms_depth_error_last200_m:.4f} | "
                  f"{s.rms_yaw_error_last200_deg:.4f} | {s.peak_abs_pitch_deg:.2f} | "
                  f"{s.stern_saturated_pct:.2f} | {s.fitness:.3f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
