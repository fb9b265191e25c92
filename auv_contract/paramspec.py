"""Typed, documented, range-checked configuration records (pure Python, no rclpy).

A configuration is a frozen dataclass whose fields are made with :func:`param`. The field metadata
(description, unit, range, choices) is the single source for three things:

* validation: ``__post_init__`` calls :func:`check_ranges`, so an out-of-range value can never exist
  in a config object, whether it came from code, a YAML file, ``-p`` or a runtime parameter set;
* ROS parameter descriptors (``auv_contract.ros.declare`` builds them from :func:`fields_of`);
* documentation (the README tables are generated from the same metadata).

Example::

    @dataclass(frozen=True, kw_only=True)
    class SimConfig:
        dt: float = param(0.01, "RK4 step", unit="s", lo=1e-4, hi=0.05)
        def __post_init__(self) -> None:
            check_ranges(self)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar, get_type_hints

from auv_contract.errors import ConfigError

T = TypeVar("T")

_META_KEY = "paramspec"


@dataclass(frozen=True)
class ParamInfo:
    """What one configuration field means and accepts."""

    name: str
    default: Any
    description: str
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    choices: tuple[str, ...] | None = None
    length: int | None = None  # fixed length for tuple-valued fields
    kind: type = float  # float | int | bool | str | tuple (of floats)
    read_only: bool = False
    placeholder: bool = False
    """The default only fills the field; it is no usable value (a gain of 0): a user of the
    config must give the field (see :func:`placeholder_fields`)."""

    def describe(self) -> str:
        """A one-line human description with unit and range, for descriptors and tables."""
        parts = [self.description]
        if self.unit:
            parts.append(f"[{self.unit}]")
        if self.lo is not None or self.hi is not None:
            parts.append(f"range [{self.lo}, {self.hi}]")
        if self.choices:
            parts.append("one of: " + " | ".join(self.choices))
        return " ".join(parts)


def param(
    default: Any,
    description: str,
    *,
    unit: str = "",
    lo: float | None = None,
    hi: float | None = None,
    choices: Sequence[str] | None = None,
    length: int | None = None,
    read_only: bool = False,
    placeholder: bool = False,
) -> Any:
    """A dataclass field carrying its description, unit and valid range.

    Args:
        default: Default value (immutable: use a tuple for vectors).
        description: What the value means, one sentence.
        unit: SI unit, e.g. ``"s"``, ``"rad"``, ``"m/s"``.
        lo: Inclusive lower bound for numbers (each element for tuples).
        hi: Inclusive upper bound for numbers (each element for tuples).
        choices: Allowed strings for a string field.
        length: Required length for a tuple field.
        read_only: The value cannot change after start-up (ROS read-only parameter).
        placeholder: The default is no usable value, only a filler (e.g. a controller gain):
            the field must be given before the config is used (:func:`placeholder_fields`).
    """
    meta = {
        _META_KEY: {
            "description": description,
            "unit": unit,
            "lo": lo,
            "hi": hi,
            "choices": tuple(choices) if choices is not None else None,
            "length": length,
            "read_only": read_only,
            "placeholder": placeholder,
        }
    }
    return dataclasses.field(default=default, metadata=meta)


def _kind_of(annotation: Any) -> type:
    text = str(annotation)
    if text.startswith("tuple") or "tuple[" in text:
        return tuple
    for kind in (bool, int, float, str):
        if annotation is kind or text == kind.__name__:
            return kind
    raise TypeError(f"unsupported config field type {annotation!r}")


def fields_of(cls_or_obj: Any) -> list[ParamInfo]:
    """The :class:`ParamInfo` of every :func:`param` field of a config class or instance."""
    cls = cls_or_obj if isinstance(cls_or_obj, type) else type(cls_or_obj)
    hints = get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        meta = f.metadata.get(_META_KEY)
        if meta is None:
            continue
        out.append(ParamInfo(name=f.name, default=f.default, kind=_kind_of(hints[f.name]), **meta))
    return out


def placeholder_fields(cls_or_obj: Any) -> tuple[str, ...]:
    """The fields of a config class whose defaults are placeholders (``param(placeholder=True)``):
    they must be given, from a file or an explicit set, before the config may be used."""
    return tuple(info.name for info in fields_of(cls_or_obj) if info.placeholder)


def _coerce(info: ParamInfo, value: Any, where: str) -> Any:
    """Convert a YAML/ROS value to the field's type, or raise :class:`ConfigError`."""
    kind = info.kind
    if kind is bool:
        if isinstance(value, bool):
            return value
        raise ConfigError(f"{where}{info.name} = {value!r}: expected true or false")
    if kind is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}{info.name} = {value!r}: expected a string")
        if info.choices is not None and value not in info.choices:
            raise ConfigError(
                f"{where}{info.name} = {value!r} is not one of: {', '.join(info.choices)}"
            )
        return value
    if kind is tuple:
        if isinstance(value, str | bytes) or not isinstance(value, Sequence):
            raise ConfigError(f"{where}{info.name} = {value!r}: expected a list of numbers")
        items = tuple(_number(info, v, where, float) for v in value)
        if info.length is not None and len(items) != info.length:
            raise ConfigError(
                f"{where}{info.name} has {len(items)} elements, expected {info.length}"
            )
        return items
    return _number(info, value, where, kind)


def _number(info: ParamInfo, value: Any, where: str, kind: type) -> Any:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where}{info.name} = {value!r}: expected a number")
    if kind is int:
        if isinstance(value, float) and not value.is_integer():
            raise ConfigError(f"{where}{info.name} = {value!r}: expected a whole number")
        value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{where}{info.name} = {value!r}: expected a finite number")
    if info.lo is not None and value < info.lo:
        raise ConfigError(
            f"{where}{info.name} = {value!r}{_u(info)} is outside [{info.lo}, {info.hi}]"
        )
    if info.hi is not None and value > info.hi:
        raise ConfigError(
            f"{where}{info.name} = {value!r}{_u(info)} is outside [{info.lo}, {info.hi}]"
        )
    return value


def _u(info: ParamInfo) -> str:
    return f" {info.unit}" if info.unit else ""


def check_ranges(cfg: Any) -> None:
    """Validate (and normalise the types of) every :func:`param` field of a frozen config.

    Call it from ``__post_init__``. Ints given for float fields become floats; lists become tuples.

    Raises:
        ConfigError: naming the field, the value and what was expected.
    """
    for info in fields_of(cfg):
        value = getattr(cfg, info.name)
        fixed = _coerce(info, value, "")
        if fixed is not value:
            object.__setattr__(cfg, info.name, fixed)


def config_from_mapping(cls: type[T], values: Mapping[str, Any], *, source: str = "") -> T:
    """Build a config from a plain mapping, refusing unknown keys.

    Args:
        cls: The config dataclass.
        values: Field values, e.g. from a ROS parameter YAML file's ``ros__parameters``.
        source: Where the values came from (a file name), used in error messages.
    """
    where = f"{source}: " if source else ""
    known = {info.name for info in fields_of(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ConfigError(
            f"{where}unknown parameter(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}"
        )
    try:
        return cls(**dict(values))
    except ConfigError as err:
        raise ConfigError(f"{where}{err}") from err


def as_dict(cfg: Any) -> dict[str, Any]:
    """The :func:`param` fields of a config as a plain dict (tuples kept)."""
    return {info.name: getattr(cfg, info.name) for info in fields_of(cfg)}
