"""``auv-tuner`` / ``python -m tuner``: argparse only; the work is in :mod:`tuner.commands`."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from auv_contract.errors import ConfigError
from auv_contract.nodecli import ArgumentParser
from auv_control_node.registry import CONTROLLER_TYPES
from tuner.scoring.fitness import BAND_BASES, OSCILLATION_MODES, ScoringOptions

MIN_END_TIME = ScoringOptions().steady_window
"""Shortest mission that can be scored [s]: the Eq. 12 steady value needs a window of T_w."""


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0")
    return value


def _end_time(text: str) -> float:
    value = _positive(text)
    if value < MIN_END_TIME:
        raise argparse.ArgumentTypeError(
            f"{text} s is shorter than the {MIN_END_TIME:g} s steady window the Eq. 12 metrics "
            f"need at the end of the record (ScoringOptions.steady_window); use at least "
            f"{MIN_END_TIME:g}"
        )
    return value


def _count(minimum: int) -> Callable[[str], int]:
    def check(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{text!r} must be >= {minimum}")
        return value

    return check


def _port(text: str) -> int:
    if not text.isdigit() or not 1 <= int(text) <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a TCP port (1-65535)")
    return int(text)


def _parser() -> argparse.ArgumentParser:
    top = ArgumentParser(prog="auv-tuner", description=__doc__.split(":")[0])
    sub = top.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run the spiral dive as a ROS graph, record, summarize, plot")
    run.add_argument("--controller", choices=CONTROLLER_TYPES, default="sifoflc")
    group = run.add_mutually_exclusive_group()
    group.add_argument(
        "--params",
        metavar="FILE",
        help="controller parameter file (default: the working cascade set)",
    )
    group.add_argument(
        "--paper", action="store_true", help="the paper's Table 3 parameters and direct structure"
    )
    run.add_argument("--out", default="bags", help="folder for the run folder (default: bags)")
    run.add_argument("--name", help="run folder name (default: <controller>_<params>_<time>)")
    run.add_argument(
        "--mode",
        choices=("process", "composed"),
        default="process",
        help="one process per node (default) or all nodes in one process",
    )
    run.add_argument(
        "--end-time",
        type=_end_time,
        default=300.0,
        metavar="S",
        help="sim time to run [s] (default 300)",
    )
    run.add_argument("--no-plots", action="store_true")
    run.add_argument("--no-progress", action="store_true")
    run.add_argument("--json", action="store_true", help="print the result as JSON")
    run.add_argument(
        "--live",
        nargs="?",
        const=8765,
        type=_port,
        metavar="PORT",
        help="add the live view for Foxglove (WebSocket on 127.0.0.1:PORT, default 8765)",
    )

    score = sub.add_parser("score", help="score rosbag2 MCAP bags with the paper's Eq. 12")
    score.add_argument("bags", nargs="+", metavar="BAG")
    score.add_argument("--odom-topic", default="/odom_ned")
    score.add_argument(
        "--frame",
        choices=("ned", "enu"),
        default="ned",
        help="frame convention of the odometry topic (default ned)",
    )
    score.add_argument(
        "--reference-topic",
        default="/guidance/reference",
        help="references (JointState depth, yaw) at any rate, interpolated onto the odometry "
        "stamps; absent: the profile",
    )
    score.add_argument(
        "--no-reference-topic",
        action="store_true",
        help="ignore references in the bag; use the profile",
    )
    score.add_argument(
        "--fins-topic",
        default="/fins/state",
        help="applied fins (JointState rudder, stern_plane), optional (default /fins/state)",
    )
    score.add_argument(
        "--profile",
        metavar="FILE",
        help="reference profile for bags without references: a guidance parameter file "
        "(default: the paper's mission, as guidance_node/params/guidance.yaml)",
    )
    score.add_argument(
        "--t0",
        type=float,
        help="manoeuvre start [s] from the first odometry stamp (default 0: that stamp, inclusive)",
    )
    score.add_argument(
        "--t-end", type=float, help="end of the scoring window [s] (default: end of the record)"
    )
    score.add_argument(
        "--absolute-time",
        action="store_true",
        help="--t0, --t-end and the profile in the bag's own clock instead of from its first "
        "odometry stamp",
    )
    score.add_argument("--steady-window", type=float)
    score.add_argument("--band-fraction", type=float)
    score.add_argument("--band-basis", choices=BAND_BASES)
    score.add_argument("--oscillation-mode", choices=OSCILLATION_MODES)
    score.add_argument("--itae-horizon", type=float)
    score.add_argument("--yaw-itae-unit", choices=("rad", "deg"))
    score.add_argument("--json", action="store_true")
    score.add_argument(
        "--allow-gaps",
        action="store_true",
        help="exit 0 for bags whose odometry has gaps (ticks the recorder lost; listed as gap "
        "lines either way)",
    )
    score.add_argument(
        "--plot",
        metavar="DIR",
        help="also write each bag's figures (trajectory, states, rates, fins, tracking errors "
        "vs time) to DIR as <bag stem>_<figure>.png",
    )

    bag = sub.add_parser("bag", help="bag tools: repair a killed recorder's bag")
    bag_sub = bag.add_subparsers(dest="bag_command", required=True)
    fix = bag_sub.add_parser(
        "repair",
        help="rewrite every readable message of a truncated or damaged .mcap into a new finished "
        "file (rosbags and ros2 bag read it) and report what was lost; never overwrites",
    )
    fix.add_argument("source", metavar="IN", help="the damaged or truncated .mcap file")
    fix.add_argument("output", metavar="OUT", help="the new .mcap file (must not exist)")
    fix.add_argument("--json", action="store_true")

    tune = sub.add_parser("tune", help="tune a controller with the paper's HPSO over graph runs")
    tune.add_argument("--controller", choices=CONTROLLER_TYPES, default="sifoflc")
    tune.add_argument(
        "--structure",
        choices=("direct", "cascade"),
        default="direct",
        help="depth loop: direct (paper, Table A1 space) or cascade",
    )
    tune.add_argument("--seed", type=int, default=1)
    tune.add_argument("--workers", type=_count(1), default=2)
    tune.add_argument("--generations", type=_count(0), default=20)
    tune.add_argument("--particles", type=_count(1), default=10)
    tune.add_argument("--backend", choices=("local", "dask", "inline"), default="local")
    tune.add_argument("--address", help="Dask scheduler address (default: a local cluster)")
    tune.add_argument("--out", default="bags/tuning")
    tune.add_argument("--name", help="results file stem (default <controller>_<structure>_seed<n>)")
    tune.add_argument("--resume", action="store_true", help="continue an interrupted run")
    tune.add_argument("--keep-bags", action="store_true", help="keep the bags of every run")
    tune.add_argument("--end-time", type=_end_time, default=300.0)
    tune.add_argument("--mode", choices=("composed", "process"), default="composed")
    tune.add_argument("--no-progress", action="store_true")

    rep = sub.add_parser(
        "reproduce",
        help="regenerate docs/results.md and its figures",
        description="Regenerate the paper-reproduction page docs/results.md and its figures. "
        "The page ends with a link to the studies page docs/studies.md; the studies beyond the "
        "paper are not rerun here: python -m auv_studies reruns them and writes that page.",
    )
    rep.add_argument("--seed", type=int, default=1)
    rep.add_argument("--workers", type=_count(1), default=2)
    rep.add_argument(
        "--samples", type=_count(1), default=10, help="Monte Carlo vehicles per spread"
    )
    rep.add_argument("--out", default="docs/results", help="figure folder (page: its parent)")
    rep.add_argument("--work", default="bags/reproduce", help="results files and bags")
    rep.add_argument(
        "--quick",
        action="store_true",
        help="a smoke test: 2 particles x 1 generation, 20 s missions, 1 sample",
    )
    return top


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    args = _parser().parse_args(argv)
    from tuner import commands

    if args.command == "run":
        return commands.run(
            controller=args.controller, params=args.params, paper=args.paper, out=args.out,
            mode=args.mode, end_time=args.end_time, name=args.name, plots=not args.no_plots,
            as_json=args.json, progress=not args.no_progress, live=args.live,
        )  # fmt: skip
    if args.command == "bag":
        return commands.bag_repair(source=args.source, output=args.output, as_json=args.json)
    if args.command == "reproduce":
        from tuner.reproduce import reproduce

        quick = {"generations": 1, "particles": 2, "end_time": 20.0, "samples": 1}
        return reproduce(
            out=args.out, work=args.work, seed=args.seed, workers=args.workers,
            **(quick if args.quick else {"samples": args.samples}),
        )  # fmt: skip
    if args.command == "tune":
        return commands.tune(
            controller=args.controller, structure=args.structure, seed=args.seed,
            workers=args.workers, generations=args.generations, particles=args.particles,
            backend=args.backend, address=args.address, out=args.out, name=args.name,
            resume=args.resume, keep_bags=args.keep_bags, end_time=args.end_time,
            mode=args.mode, progress=not args.no_progress,
        )  # fmt: skip
    try:
        options = commands.scoring_options(
            t0=args.t0, t_end=args.t_end, steady_window=args.steady_window,
            band_fraction=args.band_fraction, band_basis=args.band_basis,
            oscillation_mode=args.oscillation_mode, itae_horizon=args.itae_horizon,
            yaw_itae_unit=args.yaw_itae_unit,
        )  # fmt: skip
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return commands.score(
        bags=args.bags, odom_topic=args.odom_topic, frame=args.frame,
        reference_topic=None if args.no_reference_topic else args.reference_topic,
        fins_topic=args.fins_topic, profile=args.profile, options=options,
        absolute_time=args.absolute_time, as_json=args.json, plot=args.plot,
        allow_gaps=args.allow_gaps,
    )  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
