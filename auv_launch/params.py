"""ROS parameter plumbing of the launcher: values, overrides, parameter files, strict YAML.

* :func:`format_param_value`: a value as the YAML text rcl parses after ``-p name:=`` (strings
  are single-quoted so that ``'1.0'`` stays a string; lists are flow sequences).
* :func:`parse_override`: the CLI's ``node.param:=value`` (value typed by YAML, as ``ros2 run -p``).
* :func:`resolve_path` / :func:`check_param_file`: ``pkg://<package>/<path>`` or relative paths,
  and a parameter file that rcl will accept (``/**:`` or ``<node>:`` -> ``ros__parameters:``).
"""

from __future__ import annotations

import importlib.resources
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Union

from auv_contract.yamlfile import YamlFileError, parse_yaml
from auv_launch.errors import GraphError

Scalar = Union[bool, int, float, str]  # noqa: UP007 (a runtime alias)
ParamValue = Union[Scalar, tuple[Scalar, ...]]  # noqa: UP007
"""A ROS parameter value: a scalar or a non-empty homogeneous list (stored as a tuple)."""

PKG_SCHEME = "pkg://"
_PARAM_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*\Z")


def resolve_path(ref: str, base: Path, *, where: str = "") -> Path:
    """A parameter-file or script reference as an absolute path.

    ``pkg://<package>/<path>`` is resolved with :func:`importlib.resources.files`; any other
    relative path is relative to ``base`` (the description file's folder).
    """
    if ref.startswith(PKG_SCHEME):
        pkg, _, rel = ref[len(PKG_SCHEME) :].partition("/")
        if not pkg or not rel:
            raise GraphError(f"{where}: {ref!r}: expected pkg://<package>/<path>")
        try:
            root = importlib.resources.files(pkg)
        except (ModuleNotFoundError, TypeError) as err:
            raise GraphError(f"{where}: {ref!r}: no package '{pkg}'") from err
        return Path(str(root.joinpath(rel))).resolve()
    path = Path(ref).expanduser()
    return (path if path.is_absolute() else base / path).resolve()


def check_param_file(path: Path, where: str) -> None:
    """Check that ``path`` is a readable ROS parameter file (``<node>: {ros__parameters: ...}``)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        why = err.strerror if isinstance(err, OSError) else f"byte {err.start} is not UTF-8"
        raise GraphError(f"{where}: cannot read parameter file {path}: {why}") from err
    try:
        data = parse_yaml(text, where=str(path))
    except YamlFileError as err:
        raise GraphError(f"{where}: malformed parameter file {err}") from err
    if not _has_ros_parameters(data):
        raise GraphError(
            f"{where}: {path} is not a ROS parameter file (expected "
            f"'/**:' or '<node>:' -> 'ros__parameters:' -> name: value)"
        )


def _has_ros_parameters(data: Any) -> bool:
    if not isinstance(data, Mapping) or not data:
        return False
    return all(
        isinstance(v, Mapping) and ("ros__parameters" in v or _has_ros_parameters(v))
        for v in data.values()
    )


def parse_override(text: str) -> tuple[str, ParamValue]:
    """``"node.param:=value"`` (the CLI's ``-p``) as ``("node.param", value)``; YAML-typed value."""
    key, sep, raw = text.partition(":=")
    node, dot, param = key.partition(".")
    if not sep or not dot or not node or not param:
        raise GraphError(f"override {text!r}: expected node.param:=value")
    try:
        value = parse_yaml(raw, where=f"override {text!r}") if raw.strip() else ""
    except YamlFileError as err:
        raise GraphError(str(err)) from err
    return key, check_param_value(value, f"override {key}")


def format_param_value(value: ParamValue) -> str:
    """A parameter value as the YAML text rcl parses after ``-p name:=`` (type-preserving)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"  # quoted: '1.0' stays a string
    return "[" + ", ".join(format_param_value(v) for v in value) + "]"


def check_param_name(name: str, where: str) -> str:
    """``name`` if it is a valid (possibly dotted) parameter name, else :class:`GraphError`."""
    if not _PARAM_NAME.match(name):
        raise GraphError(f"{where}: {name!r} is not a valid parameter name")
    return name


def check_param_value(value: Any, where: str) -> ParamValue:
    """``value`` as a :data:`ParamValue` (lists become tuples, int/float lists floats)."""
    if isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, list | tuple) and value:
        kinds = {bool if isinstance(v, bool) else type(v) for v in value}
        if kinds <= {int, float} and kinds:
            return tuple(float(v) for v in value) if float in kinds else tuple(value)
        if len(kinds) == 1 and kinds <= {bool, str}:
            return tuple(value)
    raise GraphError(
        f"{where}: {value!r} is not a ROS parameter value (expected a bool, int, "
        f"float, string or a non-empty list of one of them)"
    )
