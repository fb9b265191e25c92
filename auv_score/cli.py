"""``auv-score BAG...`` / ``python -m auv_score``: argparse only; the work is in
:mod:`auv_score.command`.

The scoring options are generated from :class:`~auv_score.fitness.ScoringOptions`: one
``--<field>`` option per field, its help from the field's description, unit, range and choices
(:func:`auv_contract.nodecli.add_config_options`), so every field, and any field added later, is
an option. ``auv-tuner score`` is this parser and this function (:func:`add_arguments`,
:func:`run`) under the tuner's command.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence

from auv_contract.errors import ConfigError
from auv_contract.nodecli import (
    ArgumentParser,
    add_config_options,
    config_from_options,
    run_command,
)
from auv_score.command import score
from auv_score.fitness import ScoringOptions
from auv_score.replay import DEFAULT_THRESHOLD_DEG

PROG = "auv-score"
_NAMESPACE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*\Z")
DESCRIPTION = "score rosbag2 bags (MCAP or sqlite3) with the paper's Eq. 12"
SCORING_GROUP = "scoring options (ScoringOptions)"
SCORING_NOTE = (
    "Times (t0, t_end and the profile) count from each bag's first odometry stamp (t0 = 0: that "
    "stamp, inclusive) unless --absolute-time."
)


def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the score command's arguments to ``parser`` (``auv-score`` or ``auv-tuner score``)."""
    parser.add_argument("bags", nargs="+", metavar="BAG")
    parser.add_argument(
        "--namespace",
        default="",
        metavar="NS",
        help="the vehicle to score in a bag of several (one simulator hosting vehicles, e.g. "
        "/remus2): put before the default odometry, reference and fins topic names "
        "(/remus2/odom_ned, ...); topics given with --*-topic are taken as they are",
    )
    parser.add_argument(
        "--odom-topic", default=None, help="odometry topic (default <namespace>/odom_ned)"
    )
    parser.add_argument(
        "--frame",
        choices=("ned", "enu"),
        default=None,
        help="frame convention of the odometry topic; default: what its frame ids say (REP-105 "
        "map/odom -> base_link: enu; odom_ned -> base_link_fsd: ned, any prefix). A --frame "
        "that contradicts the frame ids, or frame ids of no known convention without --frame, "
        "is an error",
    )
    parser.add_argument(
        "--reference-topic",
        default=None,
        help="references (JointState depth, yaw) at any rate, interpolated onto the odometry "
        "stamps; absent: the profile (default <namespace>/guidance/reference)",
    )
    parser.add_argument(
        "--no-reference-topic",
        action="store_true",
        help="ignore references in the bag; use the profile",
    )
    parser.add_argument(
        "--fins-topic",
        default=None,
        help="applied fins (JointState rudder, stern_plane), optional (default "
        "<namespace>/fins/state)",
    )
    parser.add_argument(
        "--profile",
        metavar="FILE",
        help="reference profile for bags without references: a guidance parameter file "
        "(default: the paper's mission, as guidance_node/params/guidance.yaml)",
    )
    parser.add_argument(
        "--absolute-time",
        action="store_true",
        help="--t0, --t-end and the profile in the bag's own clock instead of from its first "
        "odometry stamp",
    )
    parser.add_argument("--json", action="store_true")
    parser.add_argument(
        "--allow-gaps",
        action="store_true",
        help="exit 0 for bags whose odometry has gaps (ticks the recorder lost; listed as gap "
        "lines either way)",
    )
    parser.add_argument(
        "--allow-unfinished",
        action="store_true",
        help="exit 0 for bags whose run did not finish (fault, stopped recording, dead node, "
        "timeout; listed as unfinished lines either way)",
    )
    parser.add_argument(
        "--plot",
        metavar="DIR",
        help="also write each bag's figures (trajectory, states, rates, fins, tracking errors "
        "vs time) to DIR as <bag stem>_<figure>.png",
    )
    parser.add_argument(
        "--replay-threshold",
        type=float,
        default=DEFAULT_THRESHOLD_DEG,
        metavar="DEG",
        help="replay bags (auv-tuner replay): the command difference counted in the time above "
        f"it [deg] (default {DEFAULT_THRESHOLD_DEG:g})",
    )
    add_config_options(parser, ScoringOptions, title=SCORING_GROUP, description=SCORING_NOTE)
    return parser


def namespaced(namespace: str, topic: str) -> str:
    """``topic`` (absolute) under ``namespace`` (``"/remus2"``, ``"remus2"``; empty: as is).

    Raises:
        ConfigError: a namespace that is not a ROS namespace.
    """
    ns = namespace.strip("/")
    if not ns:
        return topic
    if not _NAMESPACE.match(ns):
        raise ConfigError(f"--namespace {namespace!r} is not a ROS namespace (e.g. /remus2)")
    return f"/{ns}{topic}"


def run(args: argparse.Namespace) -> int:
    """Score the bags of parsed arguments (from :func:`add_arguments`); returns the exit code."""
    try:
        options = config_from_options(ScoringOptions, args)
        odom, reference, fins = (
            given if given is not None else namespaced(args.namespace, default)
            for given, default in (
                (args.odom_topic, "/odom_ned"),
                (args.reference_topic, "/guidance/reference"),
                (args.fins_topic, "/fins/state"),
            )
        )
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return score(
        bags=args.bags, odom_topic=odom, frame=args.frame,
        reference_topic=None if args.no_reference_topic else reference,
        fins_topic=fins, profile=args.profile, options=options,
        absolute_time=args.absolute_time, as_json=args.json, plot=args.plot,
        allow_gaps=args.allow_gaps, allow_unfinished=args.allow_unfinished,
        replay_threshold=args.replay_threshold,
    )  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-score``; returns the exit code."""
    parser = ArgumentParser(prog=PROG, description=DESCRIPTION)
    args = add_arguments(parser).parse_args(argv)
    return run_command(lambda: run(args))


if __name__ == "__main__":
    sys.exit(main())
