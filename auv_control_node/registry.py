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
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

from auv_contract.errors import ConfigError
from auv_contract.paramspec import config_from_mapping
from auv_control_node.fopid import Fopid, FopidConfig
from auv_control_node.sifoflc import Sifoflc, SifoflcConfig
from auv_control_node.ts_flc import TsFlc, TsFlcConfig

CONTROLLER_TYPES = ("sifoflc", "fopid", "ts_flc")
"""Known controller type names (the ``controller_type`` parameter)."""

_CLASSES: dict[str, tuple[type, type]] = {
    "sifoflc": (SifoflcConfig, Sifoflc),
    "fopid": (FopidConfig, Fopid),
    "ts_flc": (TsFlcConfig, TsFlc),
}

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


def _check_type(type_name: str) -> None:
    if type_name not in _CLASSES:
        raise ConfigError(
            f"unknown controller type {type_name!r}; known: {', '.join(CONTROLLER_TYPES)}"
        )


def config_class(type_name: str) -> type:
    """The frozen config dataclass of ``type_name`` (e.g. :class:`SifoflcConfig`)."""
    _check_type(type_name)
    return _CLASSES[type_name][0]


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
    return _CLASSES[type_name][1](cfg, float(period))
