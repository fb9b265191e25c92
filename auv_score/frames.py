"""Which frame convention an odometry topic is in, read from its frame ids (pure).

A ``nav_msgs/Odometry`` names its world frame (``header.frame_id``) and its body frame
(``child_frame_id``). REP-105 world frames (``map``, ``odom``, ``earth``, ``world``) are ENU
(REP-103) and its body frames (``base_link``, ``base_footprint``) forward-left-up; the marine
twins (REP-156 draft, as this project and MAVROS name them: ``odom_ned``, ``map_ned``,
``base_link_fsd``, ``base_link_frd``) are NED and forward-starboard-down. A frame prefix
(``remus1/``, ``auv/``; anything up to the last ``/``) does not change the convention.

:func:`odometry_frame` decides the convention of a topic from its frame ids and checks it
against the one a caller states (``auv-score --frame``): a contradiction, a world frame of one
convention with a body frame of the other, or names of no known convention without a stated
one are errors that say which option to give, so an ENU bag is never scored as NED.
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_score.errors import ScoreError

FRAMES = ("ned", "enu")
"""The conventions a run can be read in."""
ENU_WORLD = frozenset({"map", "odom", "earth", "world"})
"""REP-105 world frames (ENU)."""
ENU_BODY = frozenset({"base_link", "base_footprint"})
"""REP-105 body frames (forward-left-up)."""
NED_WORLD = frozenset({"odom_ned", "map_ned", "earth_ned", "world_ned"})
"""Marine world frames (NED)."""
NED_BODY = frozenset({"base_link_fsd", "base_link_frd"})
"""Marine body frames (forward-starboard-down, also called forward-right-down)."""


@dataclass(frozen=True)
class FrameDecision:
    """The convention an odometry topic is read in, and why.

    Attributes:
        frame: ``ned`` or ``enu``.
        detected: What the frame ids say (``ned``, ``enu``) or ``""`` (no known convention).
        note: One sentence for the output: the frame ids and how the convention was decided.
    """

    frame: str
    detected: str
    note: str


def _base(frame_id: str) -> str:
    return frame_id.rsplit("/", 1)[-1]


def convention(frame_id: str, child_frame_id: str) -> str:
    """``ned``, ``enu`` or ``""`` (unknown or mixed) from an odometry's two frame ids."""
    world, body = _base(frame_id), _base(child_frame_id)
    if world in ENU_WORLD and body in ENU_BODY:
        return "enu"
    if world in NED_WORLD and body in NED_BODY:
        return "ned"
    return ""


def odometry_frame(
    frame_id: str, child_frame_id: str, stated: str | None, *, topic: str, where: str = ""
) -> FrameDecision:
    """The convention to read ``topic`` in, from its frame ids and the one ``stated``
    (``None``: not given); ``where`` (the bag) starts an error message.

    Raises:
        ScoreError: ``stated`` contradicts the frame ids; or, with nothing stated, the frame ids
            are of no known convention (or mix them). The message names the option to give.
    """
    if stated is not None and stated not in FRAMES:
        raise ScoreError(f"frame = {stated!r}: expected one of {', '.join(FRAMES)}")
    frames = f"{frame_id or '(empty)'} -> {child_frame_id or '(empty)'}"
    found = convention(frame_id, child_frame_id)
    if found and stated is not None and stated != found:
        raise ScoreError(
            f"{where}{topic}: --frame {stated} contradicts its frame ids {frames}, which are "
            f"{found.upper()} ({_why(found)}): give --frame {found} (or leave --frame out)"
        )
    if found:
        how = "as stated" if stated is not None else "from the frame ids"
        return FrameDecision(found, found, f"{topic}: {found.upper()} {how} ({frames})")
    if stated is None:
        raise ScoreError(
            f"{where}{topic}: frame ids {frames} are of no known convention (REP-105 ENU: "
            f"{'/'.join(sorted(ENU_WORLD))} -> {'/'.join(sorted(ENU_BODY))}; NED: "
            f"{'/'.join(sorted(NED_WORLD))} -> {'/'.join(sorted(NED_BODY))}): give --frame enu "
            "or --frame ned"
        )
    return FrameDecision(
        stated, "", f"{topic}: {stated.upper()} as stated (frame ids {frames} say nothing)"
    )


def _why(found: str) -> str:
    return "REP-105 world and body frames" if found == "enu" else "the marine NED twins"
