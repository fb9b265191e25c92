"""rosbag2-style ``ros2msg`` schema text and RIHS01 type hashes from the installed interfaces.

The schema text is built the way rosbag2 (Jazzy) builds it in ``LocalMessageDefinitionSource``:
the root ``.msg`` file verbatim (no delimiter before it), then, depth-first and each type once, the
dependencies of every file in lexicographic order, each preceded by ``"\\n" + "=" * 80 + "\\n" +
"MSG: <name>\\n"`` where ``<name>`` is spelled as in the field (``geometry_msgs/Pose``; a bare
``Pose`` inside ``geometry_msgs`` becomes ``geometry_msgs/Pose``). rosbags, mcap-ros2-support and
Foxglove all need this closure to decode a message; ``ros2 bag play`` does not use it.

Interface files are looked up in ``<prefix>/share/<pkg>/<msg>/`` of the installed ROS wheels. The
wheels do not set ``AMENT_PREFIX_PATH``, so the prefixes searched are: ``AMENT_PREFIX_PATH`` (if
set), ``sys.prefix``, the prefixes that own the ``site-packages`` directories on ``sys.path``,
``sys.base_prefix`` and the user base. The first prefix holding ``share/<pkg>/`` owns the package
(as ``ament_index`` would decide).
"""

from __future__ import annotations

import functools
import json
import os
import re
import site
import sys
from pathlib import Path

from auv_bag.errors import BagError

__all__ = [
    "SCHEMA_ENCODING",
    "clear_cache",
    "find_interface_file",
    "flat_fields",
    "message_definition",
    "normalize_type",
    "type_hash",
]

SCHEMA_ENCODING = "ros2msg"
"""MCAP schema encoding of :func:`message_definition` text."""

_DELIMITER = "=" * 80 + "\n"
_MAX_DEPTH = 50  # rosbag2's ROSBAG2_CPP_LOCAL_MESSAGE_DEFINITION_SOURCE_MAX_RECURSION_DEPTH
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_NAME = r"[a-zA-Z][a-zA-Z0-9_]*"
_TYPE_NAME = re.compile(rf"^({_NAME})/(?:({_NAME})/)?({_NAME})$")
_PRIMITIVES = frozenset(
    {"bool", "byte", "char", "float32", "float64", "string"}
    | {f"{sign}int{bits}" for sign in ("", "u") for bits in (8, 16, 32, 64)}
)


def _split(msg_type: str) -> tuple[str, str, str]:
    """``"pkg/msg/Type"`` or ``"pkg/Type"`` -> ``(pkg, namespace, Type)``."""
    match = _TYPE_NAME.match(msg_type)
    if match is None:
        raise BagError(
            f"invalid message type {msg_type!r}: expected 'package/msg/Type' or 'package/Type'"
        )
    package, namespace, name = match.groups()
    return package, namespace or "msg", name


def normalize_type(msg_type: str) -> str:
    """``"pkg/Type"`` or ``"pkg/msg/Type"`` -> ``"pkg/msg/Type"`` (the name bags store).

    Raises:
        BagError: Not a valid interface name.
    """
    return "/".join(_split(msg_type))


@functools.cache
def _share_dirs() -> tuple[Path, ...]:
    """Candidate ``<prefix>/share`` directories, in search order, existing ones only."""
    prefixes: list[Path] = [
        Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p
    ]
    prefixes.append(Path(sys.prefix))
    for entry in [*sys.path, *site.getsitepackages(), site.getusersitepackages()]:
        path = Path(entry)
        if path.name in ("site-packages", "dist-packages") and len(path.parents) > 2:
            # <prefix>/lib/pythonX.Y/site-packages (POSIX) or <prefix>/Lib/site-packages (Windows)
            up = 3 if path.parent.name.startswith("python") else 2
            prefixes.append(path.parents[up - 1])
    prefixes += [Path(sys.base_prefix), Path(site.getuserbase())]
    seen: dict[Path, None] = {}
    for prefix in prefixes:
        share = prefix / "share"
        if share.is_dir():
            seen.setdefault(share.resolve(), None)
    return tuple(seen)


@functools.cache
def find_interface_file(msg_type: str, suffix: str = ".msg") -> Path | None:
    """The installed interface file of a type, or ``None`` if its package or file is missing.

    Args:
        msg_type: ``"pkg/msg/Type"`` or ``"pkg/Type"`` (namespace ``msg``).
        suffix: File extension: ``".msg"``, ``".json"`` (type description and hashes) or ``".idl"``.

    Raises:
        BagError: The name is not a valid interface name.
    """
    package, namespace, name = _split(msg_type)
    for share in _share_dirs():
        if (share / package).is_dir():  # first prefix that has the package owns it
            path = share / package / namespace / f"{name}{suffix}"
            return path if path.is_file() else None
    return None


@functools.cache
def _spec(msg_type: str) -> tuple[str, tuple[str, ...]]:
    """``(verbatim .msg text, sorted dependency names)`` of one type."""
    path = find_interface_file(msg_type, ".msg")
    if path is None:
        raise BagError(
            f"unknown message type {msg_type!r}: no {msg_type.rsplit('/', 1)[-1]}.msg found under "
            f"{[str(d) for d in _share_dirs()]} (is its interface package installed?)"
        )
    text = path.read_bytes().decode("utf-8")
    package = _split(msg_type)[0]
    deps = set()
    for match in _FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVES:
            continue
        deps.add(field_type if "/" in field_type else f"{package}/{field_type}")
    return text, tuple(sorted(deps))


@functools.cache
def message_definition(msg_type: str) -> str:
    """The complete ``ros2msg`` definition of a type, as rosbag2 writes it into an MCAP schema.

    Args:
        msg_type: Interface name, e.g. ``"nav_msgs/msg/Odometry"``.

    Returns:
        The root ``.msg`` text followed by every dependency (depth-first, each once, lexicographic
        per file), each after an 80-``=`` delimiter line and a ``MSG: <pkg>/<Type>`` line.

    Raises:
        BagError: The type (or one of its dependencies) is not installed or not a valid name.
    """
    seen: set[str] = set()

    def append(name: str, depth: int) -> list[str]:
        if depth <= 0:
            raise BagError(f"reached the maximum recursion depth resolving {msg_type!r}")
        text, deps = _spec(name)
        parts = [text]
        for dep in deps:
            if dep not in seen:
                seen.add(dep)
                parts += ["\n", _DELIMITER, f"MSG: {dep}\n", *append(dep, depth - 1)]
        return parts

    _spec(msg_type)  # an unknown root type raises here, with its own name
    try:
        return "".join(append(msg_type, _MAX_DEPTH))
    except BagError as err:
        raise BagError(f"cannot build the definition of {msg_type!r}: {err}") from err


_ARRAY = re.compile(r"^([^\[]+)(\[[^\]]*\])?$")
_SECTION = re.compile(r"\n?={80}\nMSG: *(\S+) *\n")


def _fields(text: str) -> list[tuple[str, str]]:
    """``(type, array suffix)`` of each field of one ``.msg`` text (comments, constants dropped)."""
    out = []
    for line in text.splitlines():
        tokens = line.split("#", 1)[0].split()
        if len(tokens) < 2 or "=" in tokens[1] or (len(tokens) > 2 and tokens[2][0] == "="):
            continue  # blank, comment or constant (TYPE NAME=VALUE)
        match = _ARRAY.match(tokens[0])
        if match is None:
            raise ValueError(f"bad field type {tokens[0]!r}")
        out.append((match.group(1), match.group(2) or ""))
    return out


def flat_fields(definition: str, msg_type: str) -> tuple[str, ...] | None:
    """The leaf field types of a ``ros2msg`` schema in CDR order, e.g. ``("int32", "uint32",
    "string", "float64[36]", ...)``; nested messages are expanded (arrays of them as
    ``"(<leaf types>)[]"``), so two schemas with equal results have the same CDR layout.

    Args:
        definition: Schema text as a bag stores it (root ``.msg`` text, then ``MSG:`` sections).
        msg_type: The root type, e.g. ``"nav_msgs/msg/Odometry"`` (resolves bare type names).

    Returns:
        The flattened types, or ``None`` if the text does not parse or lacks a dependency.
    """
    parts = _SECTION.split(definition)
    sections = {"/".join(_split(msg_type)[::2]): parts[0]}
    try:
        for name, text in zip(parts[1::2], parts[2::2], strict=True):
            sections["/".join(_split(name)[::2])] = text
        return tuple(_flatten(sections, "/".join(_split(msg_type)[::2]), 0))
    except (BagError, ValueError, KeyError):
        return None


def _flatten(sections: dict[str, str], key: str, depth: int) -> list[str]:
    if depth > _MAX_DEPTH:
        raise ValueError(f"recursion deeper than {_MAX_DEPTH} resolving {key}")
    package = key.split("/", 1)[0]
    out: list[str] = []
    for field_type, array in _fields(sections[key]):
        base = field_type.split("<=", 1)[0] if field_type.startswith("string<=") else field_type
        if base in _PRIMITIVES or field_type.startswith(("string<=", "wstring")):
            out.append(field_type + array)
            continue
        name = "std_msgs/Header" if field_type == "Header" else field_type
        pkg, _, typ = _split(name if "/" in name else f"{package}/{name}")
        inner = _flatten(sections, f"{pkg}/{typ}", depth + 1)
        if array:
            out.append(f"({','.join(inner)}){array}")
        else:
            out += inner
    return out


@functools.cache
def type_hash(msg_type: str) -> str:
    """The RIHS01 type-description hash of a type, from ``share/<pkg>/msg/<Type>.json``.

    Args:
        msg_type: Interface name, e.g. ``"nav_msgs/msg/Odometry"``.

    Returns:
        ``"RIHS01_<64 hex>"``, or ``""`` when the package ships no (readable) ``.json`` for it
        (rosbag2 writes ``""`` then too; readers skip the check).

    Raises:
        BagError: The type is unknown (no ``.msg``) or not a valid name.
    """
    package, namespace, name = _split(msg_type)
    if find_interface_file(msg_type, ".msg") is None:
        _spec(msg_type)  # raises the "unknown message type" error
    path = find_interface_file(msg_type, ".json")
    if path is None:
        return ""
    full_name = f"{package}/{namespace}/{name}"
    try:
        hashes = json.loads(path.read_text(encoding="utf-8"))["type_hashes"]
        found = [h["hash_string"] for h in hashes if h.get("type_name") == full_name]
    except (OSError, ValueError, KeyError, TypeError):
        return ""
    return found[0] if found and str(found[0]).startswith("RIHS01_") else ""


def clear_cache() -> None:
    """Forget found files, definitions and hashes (after installing packages or changing
    ``AMENT_PREFIX_PATH``)."""
    for cached in (_share_dirs, find_interface_file, _spec, message_definition, type_hash):
        cached.cache_clear()
