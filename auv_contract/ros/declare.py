"""Declare a :mod:`auv_contract.paramspec` config as ROS parameters, validated and applied safely.

Every field becomes a parameter (optionally under a prefix such as ``heading.``) with a descriptor
built from the field metadata: description with unit, numeric range, read-only flag. YAML files
(``--params-file``), ``-p`` overrides and runtime ``set_parameters`` calls all go through the same
check: a candidate config is built from the current values plus the change, and a
:class:`~auv_contract.errors.ConfigError` rejects the whole request with its message as the reason,
leaving the old values in force. Accepted changes are not applied immediately: the node picks them
up with :meth:`ConfigParameters.take_pending` at its next tick boundary.

Float fields are declared with dynamic typing so that ``r: 100`` in a YAML file (an integer) is
accepted for a float parameter, as users expect; the check then converts and range-checks it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, Generic, TypeVar

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_contract.errors import ConfigError
from auv_contract.paramspec import ParamInfo, as_dict, config_from_mapping, fields_of
from auv_contract.vehicles import VEHICLES_PARAM, VehicleNaming, check_vehicle_names

C = TypeVar("C")
V = TypeVar("V", bound=VehicleNaming)

_BIG = 1e300


def descriptor_for(info: ParamInfo) -> ParameterDescriptor:
    """The ROS parameter descriptor of one config field."""
    desc = ParameterDescriptor(description=info.describe(), read_only=info.read_only)
    if info.kind in (float, tuple):
        desc.dynamic_typing = True
    if info.kind is float and (info.lo is not None or info.hi is not None):
        lo = -_BIG if info.lo is None else float(info.lo)
        hi = _BIG if info.hi is None else float(info.hi)
        desc.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]
    elif info.kind is int and (info.lo is not None or info.hi is not None):
        lo = -(2**62) if info.lo is None else int(info.lo)
        hi = 2**62 if info.hi is None else int(info.hi)
        desc.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=1)]
    if info.choices:
        desc.additional_constraints = "one of: " + ", ".join(info.choices)
    return desc


def _ros_value(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


class ConfigParameters(Generic[C]):
    """One config dataclass bound to a node's parameters.

    Args:
        node: The node that owns the parameters.
        cls: The frozen config dataclass (fields made with ``paramspec.param``).
        prefix: Parameter name prefix, e.g. ``"heading."``; empty for top-level names.
        defaults: Overrides of the dataclass defaults (e.g. from a named parameter set).
        check: Extra validation of a candidate config (raise ConfigError to reject).

    Raises:
        ConfigError: if the values given at start-up (YAML, ``-p``) are invalid.
    """

    def __init__(
        self,
        node: Node,
        cls: type[C],
        *,
        prefix: str = "",
        defaults: dict[str, Any] | None = None,
        check: Callable[[C], None] | None = None,
    ) -> None:
        self._node, self._cls, self._prefix, self._check = node, cls, prefix, check
        self._infos = {info.name: info for info in fields_of(cls)}
        base = {name: info.default for name, info in self._infos.items()}
        base.update(defaults or {})
        values = {}
        for name, info in self._infos.items():
            try:
                param = node.declare_parameter(
                    prefix + name, _ros_value(base[name]), descriptor_for(info)
                )
            except (InvalidParameterValueException, InvalidParameterTypeException) as err:
                raise ConfigError(f"{node.get_name()}: {prefix}{name}: {err}") from err
            values[name] = param.value
        self.current: C = self._build(values)
        self._pending: C | None = None
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._post_set)

    def _build(self, values: dict[str, Any]) -> C:
        cfg = config_from_mapping(self._cls, values, source=f"{self._node.get_name()}")
        if self._check is not None:
            self._check(cfg)
        return cfg

    def _mine(self, params: list[Parameter]) -> dict[str, Any]:
        out = {}
        for p in params:
            if p.name.startswith(self._prefix) and p.name[len(self._prefix) :] in self._infos:
                out[p.name[len(self._prefix) :]] = p.value
        return out

    def _candidate(self, params: list[Parameter]) -> C | None:
        changes = self._mine(params)
        if not changes:
            return None
        base = as_dict(self._pending if self._pending is not None else self.current)
        return self._build({**base, **changes})

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        try:
            self._candidate(params)
        except ConfigError as err:
            return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    def _post_set(self, params: list[Parameter]) -> None:
        try:
            candidate = self._candidate(params)
        except ConfigError:  # cannot happen: _on_set accepted the same change
            return
        if candidate is not None:
            self._pending = candidate

    def take_pending(self) -> C | None:
        """The accepted new config, once (``None`` if nothing changed since the last call)."""
        pending, self._pending = self._pending, None
        if pending is not None:
            self.current = pending
        return pending

    def changed_fields(self, old: C, new: C) -> list[str]:
        """Names of fields that differ between two configs of this binding."""
        return [
            f.name
            for f in dataclasses.fields(self._cls)
            if getattr(old, f.name) != getattr(new, f.name)
        ]


def warn_undeclared_overrides(node: Node, *, ignore: tuple[str, ...] = ()) -> list[str]:
    """Log (and return) parameter overrides given to ``node`` that it never declared.

    A typo in a parameter file would otherwise be ignored silently by rclpy. Names starting with
    one of ``ignore`` are expected (e.g. another node's section of a shared file) and not reported.
    """
    overrides = getattr(node, "_parameter_overrides", {}) or {}
    unknown = sorted(
        name for name in overrides if not node.has_parameter(name) and not name.startswith(ignore)
    )
    if unknown:
        node.get_logger().warning(
            "ignoring unknown parameter(s) from the command line or parameter file: "
            + ", ".join(unknown)
        )
    return unknown


def declare_vehicles(
    node: Node, description: str, cls: type[V] = VehicleNaming
) -> tuple[tuple[str, V], ...]:
    """Declare the ``vehicles`` parameter (read only, a string list, default empty) and each
    listed vehicle's ``<vehicle>.*`` parameters of ``cls``; ``(name, its config)`` per vehicle.

    Raises:
        ConfigError: a malformed or repeated vehicle name, or an invalid ``<vehicle>.*`` value.
    """
    descriptor = ParameterDescriptor(description=description, read_only=True, dynamic_typing=True)
    names = node.declare_parameter(VEHICLES_PARAM, [], descriptor).value or []
    return tuple(
        (name, ConfigParameters(node, cls, prefix=f"{name}.").current)
        for name in check_vehicle_names(list(names))
    )
