"""The one YAML reader of the project: ``yaml.safe_load`` semantics, duplicate keys rejected.

``yaml.safe_load`` keeps the last of two equal keys in a mapping, so a duplicated gain in a
parameter file silently wins. Every file the project reads (vehicle, parameter, graph, range,
target and bag metadata files) goes through :func:`parse_yaml` / :func:`read_yaml`, which refuse
that with a message naming the file, the key and the line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from auv_contract.errors import ConfigError

__all__ = ["YamlFileError", "parse_yaml", "read_text_file", "read_yaml"]


class YamlFileError(ConfigError):
    """A YAML file cannot be read, is not valid YAML, or repeats a key in a mapping."""


class _StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that rejects duplicate mapping keys."""


def _construct_mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, str | int | float | bool | None):
            continue  # SafeLoader reports unhashable keys itself
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def one_line(err: BaseException) -> str:
    """An exception message on one line (YAML errors span several)."""
    return " ".join(str(err).split())


def parse_yaml(text: str, *, where: str = "<string>") -> Any:
    """Parse YAML text like ``yaml.safe_load``, but a repeated mapping key is an error.

    Args:
        text: The YAML document.
        where: Names the source in error messages (a file path).

    Raises:
        YamlFileError: ``"{where}: duplicate key 'kp' ..."`` or ``"{where}: malformed YAML: ..."``.
    """
    try:
        return yaml.load(text, Loader=_StrictLoader)  # a SafeLoader subclass
    except yaml.constructor.ConstructorError as err:
        if err.problem and err.problem.startswith("duplicate key"):
            mark = err.problem_mark
            line = f" (line {mark.line + 1})" if mark is not None else ""
            raise YamlFileError(f"{where}: {err.problem}{line}") from err
        raise YamlFileError(f"{where}: malformed YAML: {one_line(err)}") from err
    except yaml.YAMLError as err:
        raise YamlFileError(f"{where}: malformed YAML: {one_line(err)}") from err


def read_text_file(path: Any, *, where: str | None = None, what: str = "") -> str:
    """The text of a file that should be UTF-8 text (a path or an ``importlib.resources``
    traversable); ``what`` names the kind of file in the messages (``"parameter file"``).

    Raises:
        YamlFileError: The file cannot be read (named with the OS reason) or is not UTF-8 text
            (a binary file: the byte offset of the first bad byte is named).
    """
    name = where if where is not None else str(path)
    source = Path(path) if isinstance(path, str) else path
    try:
        return source.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise YamlFileError(
            f"{name}: not a text {what or 'file'} (byte {err.start} is not UTF-8: {err.reason})"
        ) from err
    except OSError as err:
        kind = f" {what}" if what else ""
        raise YamlFileError(f"{name}: cannot read{kind} ({err.strerror or err})") from err


def read_yaml(path: str | Path, *, where: str | None = None) -> Any:
    """Read and parse a YAML file with :func:`parse_yaml`.

    Raises:
        YamlFileError: The file cannot be read (named with the OS reason), is not UTF-8 text, or
            as in :func:`parse_yaml`.
    """
    name = where if where is not None else str(path)
    return parse_yaml(read_text_file(path, where=name), where=name)
