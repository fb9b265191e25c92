"""Load and validate the controllers' ROS parameter files (``auv_control_node/params/*.yaml``).

File shape (one file serves both controller nodes; ROS turns nested maps into dotted names such
as ``heading.sifoflc.alpha``)::

    /**:
      ros__parameters:
        controller_type: sifoflc          # the active type
        heading:                          # stage: heading | depth | cascade_depth | cascade_pitch
          sifoflc: {alpha: 1.08, r: 131.02}
        depth:
          sifoflc: {alpha: 1.21, r: -102.50}

Parameters are grouped by stage and controller type so that a node can hold every type at once and
swap between them at runtime. Run settings of the node (``control_period``, ``structure``, ...) may
stand beside ``controller_type``; they are checked by the node itself. Each type section is
validated by building the controller's config (unknown keys and out-of-range values are errors).
Float fields must be written as floats (``0.0``, not ``0``), so that every ROS tool types them as
doubles.
"""

from __future__ import annotations

import copy
import dataclasses
import importlib.resources
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from auv_contract.errors import ConfigError
from auv_contract.paramspec import config_from_mapping, fields_of
from auv_contract.yamlfile import parse_yaml, read_text_file
from auv_control_node.aids import IntegralConfig
from auv_control_node.axis import INTEGRAL, AxisConfig
from auv_control_node.registry import CONTROLLER_TYPES, config_class, make_config

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

AXES = ("heading", "depth", "cascade_depth", "cascade_pitch")
"""Stage sections of a controller parameter file (axes and the two cascade stages)."""

RUN_KEYS = (
    *(f.name for f in dataclasses.fields(AxisConfig) if f.name != "controller_type"),
    "use_sim_time",
)
"""Scalar run settings allowed beside ``controller_type``: the fields of :class:`AxisConfig` and
ROS's ``use_sim_time`` (validated by the node)."""


def packaged_param_file(type_name: str) -> Traversable:
    """The parameter file shipped for ``type_name`` (paper Table 3 values)."""
    config_class(type_name)  # unknown names raise ConfigError
    return importlib.resources.files("auv_control_node") / "params" / f"{type_name}.yaml"


def _check_section(path: str, axis: str, section: object) -> None:
    where = f"{path}: {axis}"
    if not isinstance(section, Mapping):
        raise ConfigError(f"{where}: expected a mapping of controller types, got {section!r}")
    for type_name, values in section.items():
        if type_name == INTEGRAL and isinstance(values, Mapping):
            config_from_mapping(IntegralConfig, values, source=f"{where}.{INTEGRAL}")
            continue
        if type_name not in CONTROLLER_TYPES:
            raise ConfigError(
                f"{where}: unknown controller type {type_name!r}; "
                f"known: {', '.join(CONTROLLER_TYPES)} (and {INTEGRAL!r}, the integral path)"
            )
        if not isinstance(values, Mapping):
            raise ConfigError(
                f"{where}.{type_name}: expected a mapping of parameters, got {values!r}"
            )
        kinds = {info.name: info.kind for info in fields_of(config_class(type_name))}
        for key, value in values.items():
            if kinds.get(key) is float and isinstance(value, int) and not isinstance(value, bool):
                raise ConfigError(
                    f"{where}.{type_name}.{key} = {value!r}: write {float(value)!r} (ROS double)"
                )
        make_config(type_name, values, source=f"{where}.{type_name}")


def validate_params(params: Mapping[str, Any], *, source: str = "<params>") -> dict[str, Any]:
    """Check a ``ros__parameters`` mapping and return a deep copy of it.

    ``controller_type`` may be left out: an overlay (such as ``params/aids.yaml``) is loaded after
    a file that names it.

    Raises:
        ConfigError: naming ``source`` and the offending key.
    """
    type_name = params.get("controller_type")
    if "controller_type" in params and type_name not in CONTROLLER_TYPES:  # overlays may omit it
        raise ConfigError(
            f"{source}: controller_type = {type_name!r}; expected one of: "
            f"{', '.join(CONTROLLER_TYPES)}"
        )
    for key, value in params.items():
        if isinstance(value, Mapping) and key not in AXES:
            raise ConfigError(f"{source}: unknown section {key!r}; expected {', '.join(AXES)}")
        if not isinstance(value, Mapping) and key not in (*RUN_KEYS, "controller_type"):
            raise ConfigError(f"{source}: unknown setting {key!r}; expected {', '.join(RUN_KEYS)}")
    axes = [key for key in params if key in AXES]
    if not axes and not any(key in RUN_KEYS for key in params):  # an overlay of run settings
        raise ConfigError(
            f"{source}: no stage section; expected {' and/or '.join(AXES)} or a run setting"
        )
    for axis in axes:
        _check_section(source, axis, params[axis])
    return copy.deepcopy(dict(params))


def load_param_file(path: str | Path | Traversable) -> dict[str, Any]:
    """Parse a controller parameter file and return its ``ros__parameters`` mapping.

    Raises:
        ConfigError: the file cannot be read, is not YAML, lacks ``<node>: ros__parameters:``, or
            holds an invalid controller type or axis parameter (the message names the file).
    """
    name = str(path)
    text = read_text_file(path, where=name, what="parameter file")  # YamlFileError: a ConfigError
    doc = parse_yaml(text, where=name)
    if not isinstance(doc, Mapping) or len(doc) != 1:
        raise ConfigError(f"{name}: expected exactly one node entry such as '/**:'")
    ((node, body),) = doc.items()
    if not isinstance(body, Mapping) or not isinstance(body.get("ros__parameters"), Mapping):
        raise ConfigError(f"{name}: {node!r} has no 'ros__parameters:' mapping")
    return validate_params(body["ros__parameters"], source=name)


def axis_config(params: Mapping[str, Any], axis: str, type_name: str | None = None) -> Any:
    """The validated config of one stage and type (default: the active ``controller_type``)."""
    type_name = type_name or params["controller_type"]
    section = params.get(axis, {}) if axis in AXES else {}
    if type_name not in section:
        available = ", ".join(f"{a}.{t}" for a in AXES for t in params.get(a, {}))
        raise ConfigError(
            f"{axis}.{type_name} is not in the parameters; available: {available or 'none'}"
        )
    return make_config(type_name, section[type_name], source=f"{axis}.{type_name}")


def flatten(params: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested parameters as ROS dotted names, e.g. ``{"heading.sifoflc.alpha": 1.08}``."""
    out: dict[str, Any] = {}
    for key, value in params.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, prefix=f"{name}."))
        else:
            out[name] = value
    return out
