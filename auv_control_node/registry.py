"""Controller types by name: the :class:`Controller` protocol, config classes and a factory.

The controller node builds its core with ``make_controller(type_name, params, period)``, where
``params`` is one axis's parameter mapping (e.g. the ``heading`` section of
``params/sifoflc.yaml``, see :mod:`auv_control_node.paramfile`) and ``period`` the control period.

Swapping the controller type during a run (at a tick boundary)
-------------------------------------------------------------
Every controller supports the same two bumpless-transfer mechanisms:

1. **Shadow (tracking) mode** - recommended: build the incoming controller early and call its
   ``step(e)`` with the same error every tick while its output is not used. All filter states are
   then warm; at the swap tick the node publishes the incoming ``step(e)`` result, which is exactly
   what the new law commands for the real error history (no cold-start kick).
2. **Priming**: ``prime(e0, e_dot0)`` at the swap tick sets the state as if the error had followed
   the line e0 + e_dot0 (t - t0) (derivative filters: ramp steady state; integral: empty) and
   returns the command of the new law there; the following ``step`` continues from that state.

Either way the swap itself is atomic: between two ticks the node replaces the active core; the
outgoing core can keep running as the new shadow. Outputs are u = the paper's control law [rad];
the node maps u to the fin sign convention of :mod:`auv_contract.interface`.

Adding a type
-------------
A type is one :class:`ControllerType` entry of :data:`REGISTRY`: name, display name, config and
core classes, and its small-signal model as :class:`LinearTerm` branches of the kinds in
:data:`LINEAR_KINDS`. :mod:`auv_control_node.linear` realises the branches as state space
(``controller_ss``), discretised as the cores run them; a type built from the existing kinds needs
nothing there, and a new branch kind or discretisation is added there (``_term_ss``), next to this
vocabulary, so the studies that use the models (``auv_studies.linear``) do not change.
Everything else (nodes, parameter files, tuner, studies, results page) takes the list of types
from here. So a new type is its core module, its entry here, its parameter files
(``params/<name>.yaml``, ``params/<name>_cascade.yaml``) and its search ranges in
``tuner/data/project_ranges.yaml`` (the paper's Table A1 file and ``cascade_ranges.yaml`` hold the
paper's three types only). The parametrised tests then run it everywhere: a swap mission into and
out of every other type, the linear stability of its working set at 10-100 Hz, and more.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from auv_contract.errors import ConfigError
from auv_contract.paramspec import config_from_mapping
from auv_control_node.fopid import Fopid, FopidConfig
from auv_control_node.fuzzy import Partition, siflc
from auv_control_node.sifoflc import Sifoflc, SifoflcConfig
from auv_control_node.ts_flc import TsFlc, TsFlcConfig

LINEAR_KINDS = ("gain", "fractional", "difference")


@dataclass(frozen=True)
class LinearTerm:
    """One parallel branch of a core's small-signal model u = sum of branches acting on e.

    Attributes:
        kind: ``gain`` (u = gain e), ``fractional`` (u = gain D^order e, the core's Oustaloup
            operator) or ``difference`` (u = gain (e[n] - e[n-1]) / h).
        gain: Branch gain [rad per unit of e and of its derivative].
        order: ``fractional``: operator order (negative: integral) [-].
        int_order: ``fractional``: 0 = direct Oustaloup form, -1 = exact integrator s^-1 times
            the filter of order ``order + 1``.
        band: ``fractional``: Oustaloup (N, wb [rad/s], wh [rad/s]).
    """

    kind: str
    gain: float
    order: float = 0.0
    int_order: int = 0
    band: tuple[int, float, float] = (4, 1e-3, 1e3)


def siflc_slope(cfg: Any) -> float:
    """Slope du0/dd_n of a config's single-input fuzzy map at 0 (central difference) [-]."""
    part = Partition(tuple(cfg.breakpoints), cfg.end_sets)
    eps = 1e-6
    return (siflc(eps, part, cfg.singletons) - siflc(-eps, part, cfg.singletons)) / (2.0 * eps)


def _band(cfg: Any) -> tuple[int, float, float]:
    if cfg.oustaloup_form != "direct":
        raise ValueError("only the direct Oustaloup form is modelled")
    return (cfg.oustaloup_n, cfg.oustaloup_wb, cfg.oustaloup_wh)


def _sifoflc_linear(cfg: SifoflcConfig) -> tuple[LinearTerm, ...]:
    """u = k (D^alpha e + lam e), k = r u0'(0) k_d / sqrt(1 + lam^2) (paper Eq. 9)."""
    k = cfg.r * siflc_slope(cfg) * cfg.input_gain / math.sqrt(1.0 + cfg.lam**2)
    return (
        LinearTerm("fractional", k, cfg.alpha, band=_band(cfg)),
        LinearTerm("gain", k * cfg.lam),
    )


def _fopid_linear(cfg: FopidConfig) -> tuple[LinearTerm, ...]:
    """u = Ki D^-lambda e + Kd D^mu e + Kp e."""
    band, m = _band(cfg), -1 if cfg.integrator == "exact" else 0
    return (
        LinearTerm("fractional", cfg.ki, -cfg.lam, m, band),
        LinearTerm("fractional", cfg.kd, cfg.mu, band=band),
        LinearTerm("gain", cfg.kp),
    )


def _ts_flc_linear(cfg: TsFlcConfig) -> tuple[LinearTerm, ...]:
    """Central region: u = r u0'(0) (k_edot e_dot + k_e e), e_dot by backward difference."""
    k = cfg.r * siflc_slope(cfg)
    return (LinearTerm("difference", k * cfg.k_edot), LinearTerm("gain", k * cfg.k_e))


@dataclass(frozen=True)
class ControllerType:
    """One registered controller type.

    Attributes:
        name: The ``controller_type`` value and parameter-file key, e.g. ``"ts_flc"``.
        display_name: Name in tables and figures (the paper's), e.g. ``"T-S FLC"``.
        config: The frozen config dataclass.
        core: The core class, ``core(config, period)`` satisfies :class:`Controller`.
        linear: Small-signal model of a config as parallel :class:`LinearTerm` branches.
    """

    name: str
    display_name: str
    config: type
    core: type
    linear: Callable[[Any], tuple[LinearTerm, ...]]


REGISTRY: dict[str, ControllerType] = {
    t.name: t
    for t in (
        ControllerType("sifoflc", "SIFOFLC", SifoflcConfig, Sifoflc, _sifoflc_linear),
        ControllerType("fopid", "FOPID", FopidConfig, Fopid, _fopid_linear),
        ControllerType("ts_flc", "T-S FLC", TsFlcConfig, TsFlc, _ts_flc_linear),
    )
}
"""The controller types by name, in display order."""

CONTROLLER_TYPES = tuple(REGISTRY)
"""Known controller type names (the ``controller_type`` parameter)."""

PERIOD_RANGE = (1e-4, 1.0)
"""Accepted control periods [s]."""


@runtime_checkable
class Controller(Protocol):
    """What the controller node needs from a core (all plain floats; no ROS types)."""

    config: Any
    """The frozen config the core was built from (``config_class(type_name)`` instance)."""
    period: float
    """Control period h [s]; call :meth:`step` exactly once per period."""

    @property
    def output(self) -> float:
        """Last command u [rad] (the value held when an input is rejected)."""
        ...

    @property
    def rejected(self) -> int:
        """Number of non-finite inputs rejected (output held) since construction."""
        ...

    def step(self, e: float, e_dot: float | None = None) -> float:
        """Advance one period with error ``e`` (optional measured rate) and return u [rad]."""
        ...

    def reset(self) -> None:
        """Forget all history (the next step applies the start-up convention)."""
        ...

    def prime(self, e0: float, e_dot0: float = 0.0) -> float:
        """Initialise for a bumpless swap at error e0, rate e_dot0; return the command there."""
        ...


def controller_type(type_name: str) -> ControllerType:
    """The registry entry of ``type_name``.

    Raises:
        ConfigError: unknown type name.
    """
    if type_name not in REGISTRY:
        raise ConfigError(
            f"unknown controller type {type_name!r}; known: {', '.join(CONTROLLER_TYPES)}"
        )
    return REGISTRY[type_name]


def display_name(type_name: str) -> str:
    """The display name of ``type_name`` (e.g. ``"T-S FLC"``)."""
    return controller_type(type_name).display_name


def config_class(type_name: str) -> type:
    """The frozen config dataclass of ``type_name`` (e.g. :class:`SifoflcConfig`)."""
    return controller_type(type_name).config


def linear_terms(type_name: str, params: Mapping[str, Any] | object) -> tuple[LinearTerm, ...]:
    """The small-signal model of a core of ``type_name`` with ``params`` (mapping or config).

    Raises:
        ConfigError: unknown type or bad parameters.
        ValueError: the configuration has no linear model here (e.g. a split Oustaloup form).
    """
    return controller_type(type_name).linear(make_config(type_name, params))


def make_config(type_name: str, params: Mapping[str, Any] | object, *, source: str = "") -> Any:
    """A validated config of ``type_name`` from a parameter mapping (or a config instance)."""
    cls = config_class(type_name)
    if isinstance(params, cls):
        return params
    if not isinstance(params, Mapping):
        raise ConfigError(f"parameters for {type_name!r} must be a mapping, got {params!r}")
    return config_from_mapping(cls, params, source=source or type_name)


def make_controller(
    type_name: str, params: Mapping[str, Any] | object, period: float, *, source: str = ""
) -> Controller:
    """Build a controller core.

    Args:
        type_name: One of :data:`CONTROLLER_TYPES`.
        params: The axis parameters (unknown keys are errors) or a ready config instance.
        period: Control period h [s] (one ``step`` per period).
        source: Where ``params`` came from (file or node name) for error messages.

    Raises:
        ConfigError: Unknown type name, unknown or out-of-range parameter, or bad period.
    """
    cfg = make_config(type_name, params, source=source)
    lo, hi = PERIOD_RANGE
    if isinstance(period, bool) or not isinstance(period, int | float):
        raise ConfigError(f"control period = {period!r}: expected a number of seconds")
    if not (math.isfinite(period) and lo <= period <= hi):
        raise ConfigError(f"control period = {period!r} s is outside [{lo}, {hi}]")
    return REGISTRY[type_name].core(cfg, float(period))
