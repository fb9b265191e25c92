"""The command line of a node executable, handled before ROS starts (pure, no rclpy).

A node executable (``auv-sim``, ``auv-controller heading`` ...) takes its own arguments before
``--ros-args`` and hands everything from ``--ros-args`` on to rcl, following rcl's rule: a
``--ros-args`` block runs to the next ``--`` (or the end), and there may be several. Its own
arguments are ``-h``/``--help`` and, for some executables, one positional choice (the controller's
axis). :func:`command_line` splits ``argv`` that way:

* ``--help`` (or ``-h``) among the executable's own arguments, or after ``--ros-args`` (rcl has
  no help flag; ``ros2 run pkg exe --ros-args --help`` is what a ROS user types), prints the
  usage text and returns 0: what the node does, its topics (from :mod:`auv_contract.interface`)
  and its parameters with description, unit, range and default (from the
  :mod:`auv_contract.paramspec` field metadata of the config dataclasses the node declares, so
  the help cannot drift from the declarations).
  Nothing is initialised and no node is created;
* a wrong argument (an unknown option, a missing or unknown choice, an extra argument) prints one
  ``error: ...`` line to stderr and returns 2;
* otherwise it returns a :class:`NodeCommand`: the choice, and the argv for ``rclpy.init`` (the
  program name and the ROS arguments; malformed ROS arguments are rcl's to report).

The executables that are not nodes (``auv-launch``, ``auv-tuner``, ``auv-score``) use argparse
through :class:`ArgumentParser`. :func:`add_config_options` gives such a parser one option per
field of a config dataclass, from the same field metadata and in the same words as a node's
parameter list, and :func:`config_from_options` builds the config from what was given, so a
field added to the class is an option with its help at once. :func:`run_command` runs such a
tool's command: a project error (:class:`~auv_contract.errors.AuvError`) or an OS error on a
user's file is one ``error: ...`` line and exit 2; any other exception is a bug and keeps its
traceback.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NoReturn, TypeVar

from auv_contract.errors import AuvError
from auv_contract.interface import Topic
from auv_contract.paramspec import ParamInfo, config_from_mapping, fields_of
from auv_contract.yamlfile import read_yaml

__all__ = [
    "HELP_FLAGS",
    "ArgumentParser",
    "NodeCommand",
    "NodeUsage",
    "ParamGroup",
    "add_config_options",
    "check_param_files",
    "command_line",
    "config_from_options",
    "param_group",
    "render_usage",
    "run_command",
    "split_ros_args",
]

HELP_FLAGS = ("-h", "--help")
_WIDTH = 100
_INDENT = 6
_ROS_TYPE = {float: "double", int: "integer", bool: "bool", str: "string", tuple: "double[]"}
_METAVAR = {float: "X", int: "N", tuple: "X"}

T = TypeVar("T")


@dataclass(frozen=True)
class ParamGroup:
    """Parameters of one config dataclass, as the node declares them.

    Attributes:
        title: What the group configures, e.g. ``"run settings (SimRunConfig)"``.
        params: The field metadata, in declaration order.
        prefix: Shown before every name, e.g. ``"heading.sifoflc."``; may name a pattern such as
            ``"<stage>.fopid."`` when the text says which stages exist.
    """

    title: str
    params: tuple[ParamInfo, ...]
    prefix: str = ""


def param_group(title: str, cls: type, *, prefix: str = "") -> ParamGroup:
    """The :class:`ParamGroup` of a paramspec config class."""
    return ParamGroup(title, tuple(fields_of(cls)), prefix)


@dataclass(frozen=True)
class NodeUsage:
    """Everything ``--help`` says about one node executable.

    Attributes:
        prog: Executable name, e.g. ``"auv-sim"``.
        synopsis: Arguments after ``prog`` in the usage line, e.g. ``"heading|depth"``.
        node_name: Default ROS node name (``-r __node:=`` renames it).
        summary: What the node does, a short paragraph.
        publishes: Topics the node publishes.
        subscribes: Topics the node subscribes to.
        groups: Its parameters, one group per config dataclass.
        notes: Further paragraphs (timing, exit codes ...).
        examples: Command lines shown at the end.
    """

    prog: str
    summary: str
    node_name: str = ""
    synopsis: str = ""
    publishes: tuple[Topic, ...] = ()
    subscribes: tuple[Topic, ...] = ()
    groups: tuple[ParamGroup, ...] = ()
    notes: tuple[str, ...] = ()
    examples: tuple[str, ...] = ()


def _wrap(text: str, indent: int) -> list[str]:
    pad = " " * indent
    return textwrap.wrap(
        text, width=_WIDTH, initial_indent=pad, subsequent_indent=pad, break_on_hyphens=False
    )


def _value(value: Any) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = format(value, ".6g")
        return text if any(c in text for c in ".enai") else text + ".0"
    if isinstance(value, str):
        return repr(value)
    return str(value)


def _default(info: ParamInfo) -> str:
    return _value(info.default)


def _ros_type(info: ParamInfo) -> str:
    if info.kind is tuple and info.default and all(isinstance(v, str) for v in info.default):
        return "string[]"
    return _ROS_TYPE[info.kind]


def _describe(info: ParamInfo) -> str:
    parts = [info.description.rstrip(".") + (f" [{info.unit}]" if info.unit else "")]
    if info.lo is not None or info.hi is not None:
        lo = "-inf" if info.lo is None else _value(info.lo)
        hi = "inf" if info.hi is None else _value(info.hi)
        parts.append(f"range [{lo}, {hi}]")
    if info.choices:
        parts.append("one of: " + " | ".join(info.choices))
    if info.length is not None:
        parts.append(f"{info.length} values")
    return "; ".join(parts)


def _param_lines(prefix: str, info: ParamInfo) -> list[str]:
    ro = ", read-only" if info.read_only else ""
    head = f"  {prefix}{info.name} ({_ros_type(info)}, default {_default(info)}{ro})"
    return [head, *_wrap(_describe(info), _INDENT)]


def _topic_lines(topics: Sequence[Topic]) -> list[str]:
    out = []
    for t in topics:
        out.append(f"  {t.name} [{t.msg_type}]")
        out += _wrap(t.doc, _INDENT)
    return out


def render_usage(usage: NodeUsage) -> str:
    """The ``--help`` text of a node executable (plain text, lines of at most about 100)."""
    synopsis = f" {usage.synopsis}" if usage.synopsis else ""
    lines = [f"usage: {usage.prog}{synopsis} [-h] [--ros-args ROS_ARGS...]", ""]
    lines += _wrap(usage.summary, 0)
    lines += [
        "",
        "options:",
        "  -h, --help   show this help and exit (before --ros-args; nothing is started)",
        "  --ros-args   ROS arguments from here on: -p NAME:=VALUE, --params-file FILE,",
        "               -r FROM:=TO (e.g. -r __ns:=/remus), --log-level LEVEL, ...",
    ]
    if usage.node_name:
        lines += ["", f"node name: {usage.node_name} (rename with --ros-args -r __node:=NAME)"]
    for title, topics in (("publishes", usage.publishes), ("subscribes", usage.subscribes)):
        if topics:
            lines += ["", f"{title}:", *_topic_lines(topics)]
    for group in usage.groups:
        lines += ["", f"parameters, {group.title}:"]
        for info in group.params:
            lines += _param_lines(group.prefix, info)
    for note in usage.notes:
        lines += ["", *_wrap(note, 0)]
    if usage.examples:
        lines += ["", "examples:", *(f"  {e}" for e in usage.examples)]
    return "\n".join(lines) + "\n"


def split_ros_args(argv: Sequence[str]) -> tuple[list[str], list[str]]:
    """Split arguments (without the program name) into (own arguments, ROS arguments).

    rcl's rule: ``--ros-args`` opens a block of ROS arguments that a lone ``--`` closes; several
    blocks may appear. The ROS list keeps the ``--ros-args`` and ``--`` markers, in order.
    """
    own: list[str] = []
    ros: list[str] = []
    in_ros = False
    for arg in argv:
        if arg == "--ros-args":
            in_ros = True
            ros.append(arg)
        elif in_ros:
            ros.append(arg)
            if arg == "--":
                in_ros = False
        else:
            own.append(arg)
    return own, ros


def check_param_files(argv: Sequence[str]) -> list[str]:
    """Read every ``--params-file FILE`` of the ROS arguments in ``argv`` with the project's
    strict YAML reader (:func:`auv_contract.yamlfile.read_yaml`: UTF-8 text, valid YAML, no
    key given twice) before rcl parses it (rcl's parser keeps the last of two equal keys), and
    return the files in order.

    Raises:
        YamlFileError: A file that cannot be read, is not text, is not YAML or repeats a key.
    """
    _, ros = split_ros_args(argv)
    files = [ros[k + 1] for k, arg in enumerate(ros[:-1]) if arg == "--params-file"]
    for name in files:
        read_yaml(name, where=f"--params-file {name}")
    return files


@dataclass(frozen=True)
class NodeCommand:
    """A command line that is to start the node.

    Attributes:
        argv: For ``rclpy.init(args=...)``: the program name and the ROS arguments.
        choice: The positional choice (e.g. the axis), if the executable takes one.
    """

    argv: list[str]
    choice: str | None = None


def command_line(
    argv: Sequence[str],
    usage: Callable[[str | None], str],
    *,
    prog: str,
    choices: Sequence[str] | None = None,
    choice_name: str = "argument",
    out: Any = None,
    err: Any = None,
) -> NodeCommand | int:
    """Handle a node executable's own arguments (see the module docstring).

    Args:
        argv: The full argument vector, program name first (``sys.argv``).
        usage: Renders the help text for a choice (``None`` when none was given).
        prog: The executable's name for messages.
        choices: Allowed values of the one positional argument; ``None``: the
            executable takes no positional argument.
        choice_name: What the positional argument is, for messages (e.g. ``"axis"``).
        out: Stream for the help text (default ``sys.stdout``).
        err: Stream for the error line (default ``sys.stderr``).

    Returns:
        A :class:`NodeCommand` to run, or an exit code: 0 after ``--help``, 2 after an error.
    """
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    own, ros = split_ros_args(argv[1:])
    # rcl has no help of its own: "--ros-args --help" would end in UnknownROSArgsError
    wants_help = any(a in HELP_FLAGS for a in own) or any(a in HELP_FLAGS for a in ros)
    positional = [a for a in own if not a.startswith("-") or a == "-"]
    options = [a for a in own if a not in positional and a not in HELP_FLAGS]
    choice = positional[0] if positional and choices is not None else None

    def fail(message: str) -> int:
        print(f"error: {message} (see {prog} --help)", file=err)
        return 2

    if options:
        return fail(f"unknown option {options[0]!r}; ROS arguments go after --ros-args")
    if choices is not None and choice is not None and choice not in choices:
        return fail(f"unknown {choice_name} {choice!r}; expected one of: {', '.join(choices)}")
    extra = positional[1:] if choices is not None else positional
    if extra:
        return fail(f"unexpected argument {extra[0]!r}; ROS arguments go after --ros-args")
    if wants_help:
        out.write(usage(choice))
        return 0
    if choices is not None and choice is None:
        return fail(f"missing {choice_name}: one of {', '.join(choices)}")
    return NodeCommand([argv[0] if argv else prog, *ros], choice)


class ArgumentParser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` whose usage errors are one ``error: ...`` line (exit 2).

    For the non-node executables (``auv-launch``, ``auv-tuner``); subparsers inherit it.
    """

    def error(self, message: str) -> NoReturn:
        """Print ``error: <message> (see <prog> --help)`` to stderr and exit with code 2."""
        self.exit(2, f"error: {message} (see {self.prog} --help)\n")


def _option(info: ParamInfo) -> str:
    return "--" + info.name.replace("_", "-")


def add_config_options(
    parser: argparse.ArgumentParser, cls: type, *, title: str, description: str | None = None
) -> argparse._ArgumentGroup:
    """Add one ``--<field-name>`` option (underscores as dashes) per paramspec field of config
    class ``cls``, in declaration order, as an argument group.

    Each option's help is what a node's ``--help`` says of the parameter (description, unit,
    range, choices) and its default. A string field with choices takes one of them; numbers are
    parsed as numbers (metavar ``X``, integers ``N``); any other string is ``FILE`` when the field
    name ends in ``file``, else ``TEXT``; a ``bool`` field is ``--name`` / ``--no-name``; a tuple
    field takes its numbers as separate arguments. Every option defaults to ``None`` (not given):
    :func:`config_from_options` leaves those fields at the class defaults and range-checks the
    rest with the class's own checks.

    Args:
        parser: The parser (or subparser) to extend.
        cls: A paramspec config dataclass.
        title: The group's heading in ``--help``, e.g. ``"scoring options (ScoringOptions)"``.
        description: A paragraph under the heading.

    Returns:
        The argument group.
    """
    group = parser.add_argument_group(title, description)
    for info in fields_of(cls):
        help_text = f"{_describe(info)}; default {_default(info)}".replace("%", "%%")
        kwargs: dict[str, Any] = {"dest": info.name, "default": None, "help": help_text}
        if info.kind is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
        elif info.choices:
            kwargs["choices"] = info.choices
        elif info.kind is str:
            kwargs["metavar"] = "FILE" if info.name.endswith("file") else "TEXT"
        else:
            kwargs["type"] = int if info.kind is int else float
            kwargs["metavar"] = _METAVAR[info.kind]
            if info.kind is tuple:
                kwargs["nargs"] = info.length if info.length is not None else "+"
        group.add_argument(_option(info), **kwargs)
    return group


def config_from_options(cls: type[T], args: argparse.Namespace) -> T:
    """The config of class ``cls`` from options added by :func:`add_config_options`: the fields
    given on the command line, the class defaults for the rest.

    Raises:
        ConfigError: A value is out of range or inconsistent (the config class's own checks).
    """
    values = {
        info.name: getattr(args, info.name)
        for info in fields_of(cls)
        if getattr(args, info.name, None) is not None
    }
    return config_from_mapping(cls, values)


def run_command(command: Callable[[], int]) -> int:
    """Run a command-line tool's command and return its exit code.

    A project error (:class:`~auv_contract.errors.AuvError`: the user's input, file, bag or graph)
    or an :class:`OSError` (a file that cannot be read or written) prints ``error: <message>`` on
    stderr and returns 2. Any other exception is a bug in the code and propagates with its
    traceback, so it never looks like a user's mistake.
    """
    try:
        return command()
    except (AuvError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
