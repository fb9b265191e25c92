"""``auv-tuner`` / ``python -m tuner``: argparse only; the work is in :mod:`tuner.commands`.

``auv-tuner score`` is ``auv-score`` (:mod:`auv_score.cli`): the same arguments and the same
function.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import PurePath

from auv_contract.nodecli import ArgumentParser, run_command
from auv_contract.paramspec import fields_of
from auv_control_node.registry import CONTROLLER_TYPES
from auv_score.cli import DESCRIPTION as SCORE_DESCRIPTION
from auv_score.cli import PROG as SCORE_PROG
from auv_score.cli import add_arguments as add_score_arguments
from auv_score.cli import run as run_score
from auv_score.fitness import ScoringOptions
from auv_sim_node.run_config import SimRunConfig

MIN_END_TIME = ScoringOptions().steady_window
"""Shortest mission that can be scored [s]: the Eq. 12 steady value needs a window of T_w."""
MAX_END_TIME = next(i.hi for i in fields_of(SimRunConfig) if i.name == "end_time")
"""Longest mission the simulator runs [s] (its ``end_time`` range)."""


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value) or not value > 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return value


def _name(text: str) -> str:
    """A run or results name: one path component, so that it stays inside ``--out``."""
    if not text or text in (".", "..") or PurePath(text).name != text or "\\" in text:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a name (no '/', no '..': the folder is --out)"
        )
    if "\x00" in text or text.startswith("-"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a name")
    return text


def _end_time(text: str) -> float:
    value = _positive(text)
    if value > MAX_END_TIME:
        raise argparse.ArgumentTypeError(
            f"{text} s is longer than the simulator's end_time range allows ({MAX_END_TIME:g} s)"
        )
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
        help="controller parameter file, loaded alone (default: the shipped robust set "
        "auv_control_node/params/<controller>_robust.yaml over the graph's own files)",
    )
    group.add_argument(
        "--paper", action="store_true", help="the paper's Table 3 parameters and direct structure"
    )
    group.add_argument(
        "--working",
        action="store_true",
        help="the hand-designed working cascade set (auv_control_node/params/<type>_cascade.yaml)",
    )
    run.add_argument("--out", default="bags", help="folder for the run folder (default: bags)")
    run.add_argument(
        "--name",
        type=_name,
        help="run folder name in --out (default: <controller>_<params>_<time>)",
    )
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
    run.add_argument(
        "--scenario",
        metavar="NAME|FILE",
        help="fly an off-nominal scenario (tuner/data/scenarios: e.g. held_out:ballast_thesis, "
        "noise, or FILE[:NAME]); the bag's auv_bag/run metadata record names it",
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

    score = sub.add_parser("score", help=f"{SCORE_DESCRIPTION} (as {SCORE_PROG})")
    add_score_arguments(score)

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

    rp = sub.add_parser(
        "replay",
        help="replay a bag's odometry and references through controller nodes (open loop, "
        "lockstep) into a new bag beside its recorded commands, and compare the commands",
    )
    rp.add_argument("bag", metavar="BAG", help="the bag to replay (.mcap, .db3 or a directory)")
    rp.add_argument("--controller", choices=CONTROLLER_TYPES, default="sifoflc")
    pick = rp.add_mutually_exclusive_group()
    pick.add_argument(
        "--params", metavar="FILE", help="controller parameter file (default: the working set)"
    )
    pick.add_argument("--paper", action="store_true", help="the paper's Table 3 parameters")
    pick.add_argument(
        "--graph",
        metavar="FILE",
        help="replay through the nodes of this graph description instead (every node but its "
        "end node, guidance, recorder and live view; or those of --node)",
    )
    rp.add_argument("--node", action="append", default=[], metavar="NAME",
                    help="with --graph: the controller nodes to keep (repeatable)")  # fmt: skip
    rp.add_argument(
        "--fins", choices=("both", "rudder", "stern"), default="both",
        help="the commands to replay and wait for (default both)",
    )  # fmt: skip
    rp.add_argument("--out", metavar="FILE", help="the new bag (default: BAG's stem.replay_X.mcap)")
    rp.add_argument("--overwrite", action="store_true", help="replace an existing --out")
    rp.add_argument("--mode", choices=("composed", "process"), default="composed")
    rp.add_argument("--timeout", type=_positive, metavar="S", help="wall-clock limit [s]")
    rp.add_argument("--domain-id", type=int, metavar="N", help="ROS_DOMAIN_ID (default: free)")
    rp.add_argument(
        "--threshold", type=_positive, default=0.1, metavar="DEG",
        help="command difference counted in the time above it [deg] (default 0.1)",
    )  # fmt: skip
    rp.add_argument("--json", action="store_true")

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
    tune.add_argument(
        "--name",
        type=_name,
        help="results file stem in --out (default <controller>_<structure>_seed<n>)",
    )
    tune.add_argument("--resume", action="store_true", help="continue an interrupted run")
    tune.add_argument("--keep-bags", action="store_true", help="keep the bags of every run")
    tune.add_argument("--end-time", type=_end_time, default=300.0)
    tune.add_argument("--mode", choices=("composed", "process"), default="composed")
    tune.add_argument(
        "--engine",
        choices=("graph", "mission"),
        default="graph",
        help="graph: every evaluation a recorded graph (default); mission: the plain loop "
        "tuner.mission, bit-identical to the graph and about 12x faster",
    )
    tune.add_argument(
        "--scenario",
        metavar="NAME|FILE",
        help="robust tuning: score every particle in each scenario of this set (tuner/data/"
        "scenarios: training, or FILE) and aggregate (default: the nominal run only)",
    )
    tune.add_argument(
        "--held-out",
        metavar="NAME|FILE",
        default="held_out",
        help="re-run the best on these scenarios and nominally in the plain loop and the "
        "recorded graph (default: held_out)",
    )
    tune.add_argument("--no-validate", action="store_true", help="skip the held-out re-runs")
    tune.add_argument(
        "--objective",
        default="eq12",
        help="objective of each run (auv_score/data/objectives.yaml: eq12 (default, the "
        "paper's), eq12_constrained, tracking)",
    )
    tune.add_argument(
        "--aggregate",
        choices=("worst", "mean", "cvar"),
        default="mean",
        help="how the scenarios' scores combine (default mean; cvar: the mean of the worst "
        "--cvar-fraction; worst)",
    )
    tune.add_argument("--cvar-fraction", type=_positive, default=0.25, metavar="F")
    tune.add_argument(
        "--aids",
        action="store_true",
        help="also search the structural aids (integral gains, yaw-rate feed-forward gain; "
        "cascade only), with the pitch feed-forward from the speed through the water",
    )
    tune.add_argument(
        "--robust-ranges",
        action="store_true",
        help="widen the box as tuner/data/robust_ranges.yaml says (SIFOFLC heading r from 0.3)",
    )
    tune.add_argument(
        "--filters",
        action="store_true",
        help="also search the measurement filters' time constants (yaw, depth, pitch; "
        "tuner/data/filter_ranges.yaml)",
    )
    tune.add_argument(
        "--damping",
        action="store_true",
        help="also search the gyro rate damping of both axes (yaw_rate_damping, "
        "pitch_rate_damping; tuner/data/damping_ranges.yaml)",
    )
    tune.add_argument(
        "--gain-check",
        action="store_true",
        help="refuse, unflown, every particle the controller nodes' runtime gain check would "
        "refuse (auv_control_node.safety): a tuning then never ends on a set a node rejects",
    )
    tune.add_argument(
        "--start-from",
        action="append",
        default=[],
        metavar="FILE",
        help="a controller parameter file whose values start one particle (a warm start; "
        "repeatable, at most one per particle; loaded after the graph's own controller files)",
    )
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
    """Entry point; returns the exit code (:func:`~auv_contract.nodecli.run_command`: a project
    error is one ``error:`` line, exit 2; anything else is a bug with its traceback)."""
    args = _parser().parse_args(argv)
    return run_command(lambda: _dispatch(args))


def _dispatch(args: argparse.Namespace) -> int:
    from tuner import commands

    if args.command == "run":
        return commands.run(
            controller=args.controller, params=args.params, paper=args.paper,
            working=args.working, out=args.out, mode=args.mode, end_time=args.end_time,
            name=args.name, plots=not args.no_plots, as_json=args.json,
            progress=not args.no_progress, live=args.live, scenario=args.scenario,
        )  # fmt: skip
    if args.command == "bag":
        return commands.bag_repair(source=args.source, output=args.output, as_json=args.json)
    if args.command == "replay":
        from tuner.replay import replay

        return replay(
            bag=args.bag, controller=args.controller, params=args.params, paper=args.paper,
            graph=args.graph, nodes=args.node, fins=args.fins, output=args.out,
            overwrite=args.overwrite, mode=args.mode, timeout=args.timeout,
            domain_id=args.domain_id, threshold_deg=args.threshold, as_json=args.json,
        )  # fmt: skip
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
            mode=args.mode, progress=not args.no_progress, engine=args.engine,
            scenario=args.scenario, held_out=None if args.no_validate else args.held_out,
            objective=args.objective, aggregate=args.aggregate,
            cvar_fraction=args.cvar_fraction, aids=args.aids, robust_ranges=args.robust_ranges,
            filters=args.filters, damping=args.damping, gain_check=args.gain_check,
            initial=args.start_from,
        )  # fmt: skip
    return run_score(args)


if __name__ == "__main__":
    sys.exit(main())
