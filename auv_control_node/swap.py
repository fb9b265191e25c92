"""Controller swaps: bumpless transfer per stage and the rule for which types may be swapped to.

Bumpless transfer (pure; :class:`auv_control_node.axis.AxisController` runs one
:class:`StageTransfer` per stage). At the swap tick t_s both the outgoing and the incoming core
are stepped with the tick's error. Let u_out be the command the outgoing controller applies at
t_s (its law plus any transfer still running, i.e. what the stage would have sent without the
swap), u_in(t) the incoming law's output and s = (t - t_s) / tau. The stage then commands

    u(t) = sat(u_in(t) + o(t)),   o(t) = (o0 (1 + s) + r0 tau s) exp(-s)          [rad]
    o0 = u_out - u_in(t_s),       r0 = (slope of u_out) - (slope of u_in) at t_s

so u(t_s) = u_out exactly (the swap itself moves nothing), the command's slope goes on through
the swap, and the difference between the two laws decays as a critically damped second-order
response with time constant tau (``swap_blend_time``): of o0, 74 % is left at tau, 20 % at
3 tau, 4 % at 5 tau. The slopes are backward differences: the outgoing command's over the tick
before the swap, the incoming law's over the tick after it (so r0 enters one tick late, as the
exact first step of the filter); the r0 part is capped at :data:`RATE_PEAK`. In the cascade the
outer stage's output (the pitch command) and the inner stage's (the stern plane) are each
blended this way; the inner stage sees the blended pitch command.

Why second order with the slope, and not the plain o0 exp(-s): exp(-s) starts with the slope
-o0/tau, a kink in the pitch command at t_s, and the inner stages differentiate their error with
order 1.4 (SIFOFLC alpha, FOPID mu of the cascade sets). The response of D^1.4 to a kink grows
like t^-0.4, so the kink came out as a 4 deg stern step on the tick after a FOPID -> SIFOFLC swap
(8 deg with tau = 1 s; ``python -m auv_studies.swaps``). (1 + s) exp(-s) starts flat; matching the
slope also removes the kink of a law whose own slope differs (an integrating FOPID starts
ramping the pitch command at Ki e = 0.4 deg/s on the error a FLC leaves: 1.2-1.3 deg of stern on
the next tick without the r0 term).

Integral action is different. A FOPID with Ki != 0 that ran in shadow has integrated the error
left by the *other* law (a SIFOFLC or T-S FLC has no integral action, so the spiral leaves a
steady depth error of ~0.07 m): after 100 s its integral term alone asks for the pitch limit.
Blending its output would only postpone that: after a few tau the wound-up integrator takes over
(pitch command at the limit, stern plane saturated). For such a core the transfer is the classic
back-calculation instead (Astrom and Hagglund, *Advanced PID Control*, 2006, Sect. 3.5):
:meth:`auv_control_node.fopid.Fopid.track` sets the integral state so that the incoming law's
own output at t_s equals u_out; from there its integral action moves the trim only as fast as the
error asks (the state is what a history that had produced u_out would have left). Then o0 = 0 and
only the slope term r0 remains. Laws without integrator state (SIFOFLC, T-S FLC, FOPID with
Ki = 0) have nothing that could absorb the difference, so they get the full blend.

Choice of tau (default :data:`BLEND_TIME_DEFAULT` = 2 s): the o0 part changes fastest at s = 1,
by o0 h / (e tau) per tick; for the largest possible difference, two fin limits (27.6 deg), that
is 0.25 deg per 0.05 s tick at tau = 2 s, and 1 deg per tick needs tau >= 0.5 s. A slow blend is a
decaying bias the incoming law has to live with, so tau should not exceed the pitch loop's
few-second settling by much. In the study every ordered pair of the cascade sets swaps mid-dive
with at most 0.044 deg of stern change per tick in the 10 s after the swap at tau = 2 s (0.17 deg
at 1 s; 0.002 deg per tick before the swap), no saturation, and the pitch peak at 4.0-4.2 deg
against 4.0 deg before the swap. ``swap_blend_time = 0`` switches the transfer off (the incoming
law's output is used from the swap tick on, no integrator initialisation): the hard switch of the
code before the transfer, kept for comparisons.

Which types may be started or swapped to: only *complete* ones, whose placeholder fields
(:func:`auv_contract.paramspec.placeholder_fields`: SIFOFLC ``alpha``, ``r``; FOPID ``kp``,
``ki``, ``kd``, ``lam``, ``mu``; T-S FLC ``r``) were all given for every stage of the axis, from a
parameter file, an override or an explicit runtime set (:func:`missing_fields`). Their code
defaults are not a usable set for any type: FOPID gains are zero, SIFOFLC and T-S FLC have r = +1
(the heading sign pattern; unstable on a depth stage), so a type with one of them left at its
default would run placeholder gains; it is refused with :func:`refusal` as the reason. The other
fields (breakpoints, singletons, Oustaloup band, fin limit, ...) have real defaults: the paper's
or this project's documented choices.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable, Mapping, Sequence
from typing import Protocol, runtime_checkable

from auv_contract.paramspec import placeholder_fields
from auv_control_node.registry import config_class

BLEND_TIME_DEFAULT = 2.0
"""Default time constant of the swap blend [s] (module docstring)."""

RATE_PEAK = math.radians(2.0)
"""Cap of the slope-continuing part of the offset: its peak |r0| tau / e <= this [rad], so a
chattering outgoing law (the paper's direct sets) cannot carry its slope into the blend."""

NEGLIGIBLE = 1e-12
"""A blend offset below this [rad] is dropped, so the stage runs its pure law again."""


@runtime_checkable
class Tracking(Protocol):
    """A core that can take over a command through its own state (back-calculation)."""

    @property
    def can_track(self) -> bool:
        """Whether :meth:`track` can act with this core's parameters."""
        ...

    def track(self, u_target: float) -> float:
        """Set the state so that this tick's command is ``u_target``; return the new command."""
        ...


class StageTransfer:
    """The bumpless transfer of one stage (module docstring).

    The offset o (incoming law -> stage command) is the free response of a critically damped
    second-order filter with time constant tau, o(t) = (o0 + (o0/tau + r0) t) exp(-t/tau),
    updated exactly once per period. It starts at the swap tick with o0 = u_out - u_in and, one
    tick later when the incoming law's slope is known, the rate r0 that continues the outgoing
    command's slope (capped, :data:`RATE_PEAK`).

    Args:
        period: Control period h [s] (one :meth:`apply` or :meth:`start` per step).
        tau: Blend time constant [s]; 0 disables the transfer.
    """

    def __init__(self, period: float, tau: float) -> None:
        self.period = float(period)
        self.offset = 0.0
        self.rate = 0.0
        self.tau = 0.0
        self._a = self._decay = 0.0
        self._last: float | None = None  # the stage's last command
        self._match: tuple[float, float] | None = None  # (outgoing slope, u_in) at the swap
        self.set_time_constant(tau)

    def set_time_constant(self, tau: float) -> None:
        """Change tau [s] (a blend in progress continues with the new time constant)."""
        self.tau = float(tau)
        self._a = 1.0 / self.tau if self.tau > 0.0 else 0.0
        self._decay = math.exp(-self.period * self._a) if self.tau > 0.0 else 0.0

    @property
    def enabled(self) -> bool:
        """tau > 0."""
        return self.tau > 0.0

    def start(
        self, u_out: float, out_limit: float, u_in: float, incoming: object, limit: float
    ) -> float:
        """Begin a transfer at the swap tick and return the stage's command there.

        Args:
            u_out: The outgoing law's output at this tick [rad]; the outgoing command is that
                plus any transfer still running (what the stage would send without the swap).
            out_limit: The outgoing stage's output limit [rad].
            u_in: The incoming law's output at this tick [rad].
            incoming: The incoming core (a :class:`Tracking` core with ``can_track`` takes the
                command through its integral state instead of a blend).
            limit: The incoming stage's output limit [rad].
        """
        last = self._last
        u_out = self.apply(u_out, out_limit)
        self._last = last
        if not self.enabled:
            self.offset, self.rate, self._match, self._last = 0.0, 0.0, None, u_in
            return u_in
        target = min(max(u_out, -limit), limit)
        if isinstance(incoming, Tracking) and incoming.can_track:
            u_in = incoming.track(target)
        self.offset, self.rate = target - u_in, 0.0
        if last is not None:  # the outgoing slope is known: continue it on the next tick
            self._match = ((target - last) / self.period, u_in)
        self._last = u = min(max(u_in + self.offset, -limit), limit)
        return u

    def apply(self, u_in: float, limit: float) -> float:
        """This step's command from the incoming law's output (the offset advanced one period)."""
        if self._match is not None:  # the tick after a swap: continue the outgoing slope
            slope_out, u_in_swap = self._match
            self._match = None
            cap = RATE_PEAK * math.e * self._a
            self.rate = min(max(slope_out - (u_in - u_in_swap) / self.period, -cap), cap)
        o, r = self.offset, self.rate
        if o == 0.0 and r == 0.0:
            self._last = u_in
            return u_in
        a, h, decay = self._a, self.period, self._decay
        b = r + a * o  # o(t) = (o + b t) exp(-a t)
        self.offset, self.rate = (o + b * h) * decay, (r - a * h * b) * decay
        if abs(self.offset) < NEGLIGIBLE and abs(self.rate) * h < NEGLIGIBLE:
            self.offset = self.rate = 0.0
        self._last = u = min(max(u_in + self.offset, -limit), limit)
        return u


def missing_fields(
    stages: Iterable[str], type_name: str, given: Collection[str]
) -> dict[str, tuple[str, ...]]:
    """Per stage, the placeholder fields of ``type_name`` that are not among the ``given``
    parameter names (``<stage>.<type>.<field>``); empty: the type is complete on ``stages``."""
    required = placeholder_fields(config_class(type_name))
    missing = {
        stage: tuple(f for f in required if f"{stage}.{type_name}.{f}" not in given)
        for stage in stages
    }
    return {stage: fields for stage, fields in missing.items() if fields}


def refusal(
    type_name: str,
    missing: Mapping[str, Sequence[str]],
    *,
    structure: str = "cascade",
    what: str = "",
) -> str:
    """The reason ``type_name`` cannot run: its ``missing`` fields per stage
    (:func:`missing_fields`) were never given.

    ``structure`` picks the shipped file named in the hint (``<type>_cascade.yaml`` or the
    paper's ``<type>.yaml`` for ``direct``); ``what`` says what was refused (default: the
    ``controller_type`` setting).
    """
    suffix = "_cascade" if structure == "cascade" else ""
    names = "; ".join(f"{stage}.{type_name}.{{{', '.join(f)}}}" for stage, f in missing.items())
    first = next(iter(missing))
    return (
        f"{what or f'controller_type = {type_name!r}'} refused: {names} never given (their "
        f"code defaults are placeholders: zero FOPID gains, r = 1, not a set); load the type's "
        f"file, e.g. --params-file auv_control_node/params/{type_name}{suffix}.yaml (several "
        f"--params-file are allowed; the last one sets controller_type), or set each of them "
        f"(e.g. {first}.{type_name}.{missing[first][0]}) first"
    )
