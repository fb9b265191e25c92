"""The graph description: which nodes a graph has, how to start them, and which one ends it.

A description is a YAML file (``auv_launch/graphs/spiral_dive.yaml`` is the default graph)::

    name: spiral_dive                 # optional; default: the file's stem
    description: free text            # optional
    local_only: true                  # default true: DDS on loopback only (see launch());
                                      #   false for a graph that must reach other hosts
    nodes:                            # node name -> entry; the order is the start order
      auv_sim:                        # the ROS node name (remapped with -r __node:=auv_sim)
        class: auv_sim_node.ros.node:SimNode   # required: "module:Class" (composed mode)
        module: auv_sim_node          # process mode: python -m <module>; default: the class module
        script: responder.py          # or: python <script> (relative to this file); composed
                                      #   mode then loads the class's module from this file
        cmd: [my_autopilot, --fast]   # or: any executable (a foreign node, C++ or Python), instead
                                      #   of class/module/script; process mode only. ${python} is
                                      #   the launcher's interpreter, ${graph_dir} this folder
        args: []                      # extra arguments before --ros-args
        param_files: [pkg://auv_sim_node/params/sim.yaml]   # relative to this file, or pkg://
        parameters: {end_time: 60.0}  # inline overrides (-p name:=value), scalars or lists
        remap: {odom: /truth/odom}    # -r from:=to
        namespace: /remus1            # the node's namespace (-r __ns:=/remus1); default: root
        ends_graph: true              # exactly one node: its finish ends the graph
        required: true                # default true: if it dies, the graph stops (node_died)
        drains: false                 # true: after the end node finishes, wait for this node to
                                      # stop by itself (a recorder draining the last tick)

String parameter values and ``args`` may contain ``${run_dir}``: :func:`auv_launch.launch`
replaces it with the run folder (e.g. ``output: ${run_dir}/run.mcap`` for the recorder) and refuses
to run such a graph without one. ``cmd`` entries may contain ``${python}`` and ``${graph_dir}``.
Any other ``${...}`` there (a typo such as ``${rundir}``) is a :class:`GraphError`, in the file and
in overrides alike, so that it never becomes a literal folder name.

Loading is strict: unknown keys, a missing ``class``, a malformed ``module:Class``, an unreadable or
malformed parameter file and malformed YAML (duplicate keys included) raise :class:`GraphError`
naming the file and the key. Classes are not imported here (that is composed mode's job), so a
description can be checked without rclpy.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from auv_contract.yamlfile import YamlFileError, parse_yaml, read_text_file
from auv_launch.errors import GraphError
from auv_launch.params import (
    ParamValue,
    check_param_file,
    check_param_name,
    check_param_value,
    format_param_value,
    resolve_path,
)

_TOP_KEYS = frozenset({"name", "description", "local_only", "nodes"})
_NODE_KEYS = frozenset(
    {
        "class",
        "cmd",
        "module",
        "script",
        "args",
        "param_files",
        "parameters",
        "remap",
        "namespace",
        "ends_graph",
        "required",
        "drains",
        "group",
    }
)
RUN_DIR = "${run_dir}"
"""Placeholder for the run folder in string parameter values and ``args``."""
PYTHON = "${python}"
"""Placeholder in ``cmd``: the launcher's Python interpreter (the one with this project)."""
GRAPH_DIR = "${graph_dir}"
"""Placeholder in ``cmd``: the folder of the description file."""
_PLACEHOLDER = re.compile(r"\$\{[^}]*\}?")
_NODE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_DOTTED = r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*"
_CLASS_REF = re.compile(rf"{_DOTTED}:[A-Za-z_][A-Za-z0-9_]*\Z")
_MODULE = re.compile(rf"{_DOTTED}\Z")
_NAMESPACE = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+/?\Z")


@dataclass(frozen=True, kw_only=True)
class NodeSpec:
    """One node of a graph, enough to start it as a process or to build it in-process."""

    name: str
    """ROS node name [-r __node:=name]; also the key of overrides (``name.param``)."""
    cls: str = ""
    """``"module:Class"`` of the node class (composed mode); empty for a :attr:`cmd` node."""
    cmd: tuple[str, ...] = ()
    """An external executable and its first arguments (process mode only): a foreign node."""
    module: str | None = None
    """Process mode runs ``python -m <module>``; ``None``: the class's module."""
    script: Path | None = None
    """Process mode runs ``python <script>`` instead of ``-m`` (absolute path)."""
    args: tuple[str, ...] = ()
    """Extra command-line arguments before ``--ros-args`` (process mode only)."""
    param_files: tuple[Path, ...] = ()
    """ROS parameter files, resolved to absolute paths, applied in order."""
    parameters: Mapping[str, ParamValue] = field(default_factory=lambda: MappingProxyType({}))
    """Inline parameter overrides; applied after the files (``-p`` wins)."""
    remap: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    """Topic/service remappings ``from -> to``."""
    namespace: str = ""
    """The node's namespace (``-r __ns:=/remus1``); empty: the root namespace."""
    ends_graph: bool = False
    """This node's finish (process exit / ``done`` / state finished|fault) ends the graph."""
    required: bool = True
    """If it dies before the end node finishes, the graph stops with status ``node_died``."""
    drains: bool = False
    """After the end node finishes, the graph waits for this node to stop by itself."""
    group: str | None = None
    """Process mode: the nodes of one group share one process (composed there, on an in-process
    bus, :mod:`auv_launch.groups`); ``None``: a process of its own."""

    @property
    def class_module(self) -> str:
        """The module part of :attr:`cls`."""
        return self.cls.partition(":")[0]

    @property
    def class_name(self) -> str:
        """The class part of :attr:`cls`."""
        return self.cls.partition(":")[2]

    def ros_args(self) -> list[str]:
        """``--ros-args -r __node:=name --params-file f ... -p k:=v ... -r from:=to ...``."""
        out = ["--ros-args", "-r", f"__node:={self.name}"]
        if self.namespace:
            out += ["-r", f"__ns:={self.namespace}"]
        for path in self.param_files:
            out += ["--params-file", str(path)]
        for key, value in self.parameters.items():
            out += ["-p", f"{key}:={format_param_value(value)}"]
        for src, dst in self.remap.items():
            out += ["-r", f"{src}:={dst}"]
        return out

    def command(self, python: str) -> list[str]:
        """The process-mode argv with interpreter ``python``: entry point, args, ROS args."""
        if self.cmd:
            cmd = [a.replace(PYTHON, python) for a in self.cmd]
            return [*cmd, *self.args, *self.ros_args()]
        entry = (
            [str(self.script)]
            if self.script is not None
            else ["-m", self.module or self.class_module]
        )
        return [python, *entry, *self.args, *self.ros_args()]

    def with_parameters(self, values: Mapping[str, ParamValue]) -> NodeSpec:
        """A copy with ``values`` merged over the inline parameters."""
        return dataclasses.replace(self, parameters=MappingProxyType({**self.parameters, **values}))


@dataclass(frozen=True, kw_only=True)
class GraphDescription:
    """A validated graph: its nodes in start order and where it came from."""

    name: str
    nodes: tuple[NodeSpec, ...]
    source: Path | None = None
    """The YAML file it was loaded from (``None`` if built in code)."""
    text: str = ""
    """The ``description:`` text."""
    local_only: bool = True
    """DDS on the loopback interface only (:func:`auv_launch.processes.discovery_env`)."""

    def __post_init__(self) -> None:
        where = str(self.source) if self.source else self.name
        if not self.nodes:
            raise GraphError(f"{where}: 'nodes' is empty, expected at least one node")
        names = [n.name for n in self.nodes]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise GraphError(f"{where}: duplicate node name(s) {', '.join(dup)}")
        ends = [n.name for n in self.nodes if n.ends_graph]
        if len(ends) != 1:
            raise GraphError(
                f"{where}: exactly one node must have 'ends_graph: true' "
                f"(found {len(ends)}: {', '.join(ends) or 'none'})"
            )

    @property
    def end_node(self) -> NodeSpec:
        """The node whose finish ends the graph (the simulator)."""
        return next(n for n in self.nodes if n.ends_graph)

    def node(self, name: str) -> NodeSpec:
        """The node called ``name``; :class:`GraphError` if there is none."""
        for n in self.nodes:
            if n.name == name:
                return n
        raise GraphError(
            f"{self._where()}: no node '{name}' (nodes: {', '.join(n.name for n in self.nodes)})"
        )

    def with_overrides(self, overrides: Mapping[str, Any] | None) -> GraphDescription:
        """A copy with parameter overrides applied.

        Args:
            overrides: ``{"node.param": value}`` and/or ``{"node": {"param": value}}``; the node
                name is everything before the first dot (parameter names may contain dots).
        """
        if not overrides:
            return self
        per_node: dict[str, dict[str, ParamValue]] = {}
        for key, value in overrides.items():
            if isinstance(value, Mapping):
                node, items = key, value.items()
            else:
                node, _, param = key.partition(".")
                if not param:
                    raise GraphError(f"override '{key}': expected 'node.param'")
                items = [(param, value)]
            self.node(node)
            for param, v in items:
                where = f"override {node}.{param}"
                value = check_param_value(v, where)
                check_placeholders(value, (RUN_DIR,), where)
                per_node.setdefault(node, {})[check_param_name(param, where)] = value
        nodes = tuple(
            n.with_parameters(per_node[n.name]) if n.name in per_node else n for n in self.nodes
        )
        return dataclasses.replace(self, nodes=nodes)

    def with_param_files(self, name: str, files: Iterable[str | Path]) -> GraphDescription:
        """A copy in which node ``name`` loads ``files`` (absolute or cwd-relative) instead, each
        checked like a description's own (:func:`auv_launch.params.check_param_file`: the
        strict YAML reader, then the ``<node>: ros__parameters:`` shape)."""
        self.node(name)
        paths = tuple(Path(f).resolve() for f in files)
        for path in paths:
            if not path.is_file():
                raise GraphError(f"{self._where()}: {name}: parameter file {path} does not exist")
            check_param_file(path, f"{self._where()}: {name}")
        nodes = tuple(
            dataclasses.replace(n, param_files=paths) if n.name == name else n for n in self.nodes
        )
        return dataclasses.replace(self, nodes=nodes)

    def with_node(self, node: NodeSpec) -> GraphDescription:
        """A copy with ``node`` started last (its name must be new; it must not end the graph).

        Raises:
            GraphError: duplicate name, or a second node with ``ends_graph``.
        """
        return dataclasses.replace(self, nodes=(*self.nodes, node))

    def without(self, names: Iterable[str]) -> GraphDescription:
        """A copy without the named nodes (which must exist and must not end the graph)."""
        drop = set(names)
        for name in drop:
            if self.node(name).ends_graph:
                raise GraphError(f"{self._where()}: cannot drop '{name}', it ends the graph")
        return dataclasses.replace(self, nodes=tuple(n for n in self.nodes if n.name not in drop))

    def placeholders_in_use(self) -> list[str]:
        """``node.key`` of every parameter value or argument containing ``${run_dir}``."""
        used = [f"{n.name}.args" for n in self.nodes if any(RUN_DIR in a for a in n.args)]
        return used + [
            f"{n.name}.{k}"
            for n in self.nodes
            for k, v in n.parameters.items()
            if isinstance(v, str) and RUN_DIR in v
        ]

    def with_run_dir(self, run_dir: Path) -> GraphDescription:
        """A copy with ``${run_dir}`` replaced by ``run_dir`` in string parameters and args."""

        def sub(value: Any) -> Any:
            return value.replace(RUN_DIR, str(run_dir)) if isinstance(value, str) else value

        nodes = tuple(
            dataclasses.replace(
                n,
                args=tuple(sub(a) for a in n.args),
                parameters=MappingProxyType({k: sub(v) for k, v in n.parameters.items()}),
            )
            for n in self.nodes
        )
        return dataclasses.replace(self, nodes=nodes)

    def _where(self) -> str:
        return str(self.source) if self.source else self.name


def check_placeholders(value: Any, known: tuple[str, ...], where: str) -> None:
    """:class:`GraphError` if a string (or list of strings) ``value`` has a ``${...}`` other than
    ``known``."""
    items = value if isinstance(value, tuple | list) else (value,)
    for item in items:
        if not isinstance(item, str):
            continue
        for found in _PLACEHOLDER.findall(item):
            if found not in known:
                raise GraphError(
                    f"{where} = {item!r}: unknown placeholder {found!r} "
                    f"(known here: {', '.join(known)})"
                )


# -- loading -----------------------------------------------------------------------------------
def load_description(path: str | Path, *, check_files: bool = True) -> GraphDescription:
    """Read and validate a graph description file.

    Args:
        path: The YAML file.
        check_files: Check that parameter files and scripts exist and parse (``False`` lets a
            description be inspected before the files it names are written).

    Raises:
        GraphError: unreadable or malformed file, or any invalid entry (the message names the
            file and key).
    """
    path = Path(path).resolve()
    try:
        text = read_text_file(path, what="graph description")
        data = parse_yaml(text, where=str(path))
    except YamlFileError as err:
        raise GraphError(str(err)) from err
    return parse_description(data, source=path, check_files=check_files)


def parse_description(
    data: Any, *, source: Path | None = None, base_dir: Path | None = None, check_files: bool = True
) -> GraphDescription:
    """Validate an already-parsed description mapping (see :func:`load_description`).

    Args:
        data: The parsed YAML.
        source: The file it came from, for messages and as the base of relative paths.
        base_dir: Base of relative paths if ``source`` is ``None`` (default: the current dir).
        check_files: See :func:`load_description`.
    """
    where = str(source) if source is not None else "<graph description>"
    base = base_dir or (source.parent if source is not None else Path.cwd())
    if not isinstance(data, Mapping):
        raise GraphError(f"{where}: expected a mapping with 'nodes', got {type(data).__name__}")
    _no_unknown(data, _TOP_KEYS, where, "")
    nodes = data.get("nodes")
    if not isinstance(nodes, Mapping):
        raise GraphError(f"{where}: 'nodes' is missing or not a mapping of node name -> entry")
    name = data.get("name", source.stem if source is not None else "graph")
    text = data.get("description", "")
    if not isinstance(name, str) or not isinstance(text, str):
        raise GraphError(f"{where}: 'name' and 'description' must be strings")
    specs = tuple(_node(str(k), v, where, base, check_files) for k, v in nodes.items())
    local_only = _bool(data.get("local_only", True), where, "local_only")
    return GraphDescription(name=name, nodes=specs, source=source, text=text, local_only=local_only)


def _node(name: str, entry: Any, where: str, base: Path, check_files: bool) -> NodeSpec:
    key = f"nodes.{name}"
    if not _NODE_NAME.match(name):
        raise GraphError(f"{where}: '{key}': node names are letters, digits and '_'")
    if not isinstance(entry, Mapping):
        raise GraphError(f"{where}: '{key}' must be a mapping, got {type(entry).__name__}")
    _no_unknown(entry, _NODE_KEYS, where, key)
    cmd: tuple[str, ...] = ()
    if "cmd" in entry:
        if clash := [k for k in ("class", "module", "script") if k in entry]:
            raise GraphError(f"{where}: '{key}' has 'cmd' and {clash[0]!r}; give one")
        items = _list(entry["cmd"], where, f"{key}.cmd")
        for i, a in enumerate(items):
            check_placeholders(a, (PYTHON, GRAPH_DIR), f"{where}: '{key}.cmd[{i}]'")
        cmd = tuple(
            _string(a, where, f"{key}.cmd[{i}]").replace(GRAPH_DIR, str(base))
            for i, a in enumerate(items)
        )
        if not cmd:
            raise GraphError(f"{where}: '{key}.cmd' is empty, expected [executable, args...]")
        cls = ""
    elif "class" not in entry:
        raise GraphError(f"{where}: '{key}' has no 'class' (expected 'module:Class') nor 'cmd'")
    else:
        cls = entry["class"]
    if not cmd and (not isinstance(cls, str) or not _CLASS_REF.match(cls)):
        raise GraphError(f"{where}: '{key}.class' = {cls!r}, expected 'module:Class'")
    module = entry.get("module")
    if module is not None and (not isinstance(module, str) or not _MODULE.match(module)):
        raise GraphError(f"{where}: '{key}.module' = {module!r}, expected a dotted module name")
    script = None
    if entry.get("script") is not None:
        if module is not None:
            raise GraphError(f"{where}: '{key}' has both 'module' and 'script'; give one")
        script = resolve_path(_string(entry["script"], where, f"{key}.script"), base)
        if check_files and not script.is_file():
            raise GraphError(f"{where}: '{key}.script': no such file {script}")
    args = tuple(
        _string(a, where, f"{key}.args[{i}]")
        for i, a in enumerate(_list(entry.get("args", []), where, f"{key}.args"))
    )
    for i, a in enumerate(args):
        check_placeholders(a, (RUN_DIR,), f"{where}: '{key}.args[{i}]'")
    files = []
    for i, ref in enumerate(_list(entry.get("param_files", []), where, f"{key}.param_files")):
        k = f"{key}.param_files[{i}]"
        path = resolve_path(_string(ref, where, k), base, where=f"{where}: '{k}'")
        if check_files:
            check_param_file(path, f"{where}: '{k}'")
        files.append(path)
    params = entry.get("parameters", {}) or {}
    if not isinstance(params, Mapping):
        raise GraphError(f"{where}: '{key}.parameters' must be a mapping of name -> value")
    parameters = {
        check_param_name(str(p), f"{where}: '{key}.parameters.{p}'"): check_param_value(
            v, f"{where}: '{key}.parameters.{p}'"
        )
        for p, v in params.items()
    }
    for p, v in parameters.items():
        check_placeholders(v, (RUN_DIR,), f"{where}: '{key}.parameters.{p}'")
    remap = entry.get("remap", {}) or {}
    if not isinstance(remap, Mapping):
        raise GraphError(f"{where}: '{key}.remap' must be a mapping of from -> to")
    remaps = {
        _string(s, where, f"{key}.remap"): _string(d, where, f"{key}.remap.{s}")
        for s, d in remap.items()
    }
    return NodeSpec(
        name=name,
        cls=cls,
        cmd=cmd,
        module=module,
        script=script,
        args=args,
        param_files=tuple(files),
        parameters=MappingProxyType(parameters),
        remap=MappingProxyType(remaps),
        namespace=_namespace(entry.get("namespace"), where, key),
        ends_graph=_bool(entry.get("ends_graph", False), where, f"{key}.ends_graph"),
        required=_bool(entry.get("required", True), where, f"{key}.required"),
        drains=_bool(entry.get("drains", False), where, f"{key}.drains"),
        group=_group(entry.get("group"), cmd, where, key),
    )


# -- small validators --------------------------------------------------------------------------
def _namespace(value: Any, where: str, key: str) -> str:
    if value is None:
        return ""
    if not isinstance(value, str) or not _NAMESPACE.match(value):
        raise GraphError(
            f"{where}: '{key}.namespace' = {value!r}: expected an absolute ROS namespace "
            "such as /remus1"
        )
    return value.rstrip("/")


def _group(value: Any, cmd: tuple[str, ...], where: str, key: str) -> str | None:
    if value is None:
        return None
    if not isinstance(value, str) or not _NODE_NAME.match(value):
        raise GraphError(f"{where}: '{key}.group' = {value!r}: letters, digits and '_'")
    if cmd:
        raise GraphError(f"{where}: '{key}' runs an external 'cmd': it cannot join a group")
    return value


def _no_unknown(mapping: Mapping, allowed: frozenset[str], where: str, key: str) -> None:
    unknown = sorted(str(k) for k in mapping if k not in allowed)
    if unknown:
        at = f"'{key}'" if key else "top level"
        raise GraphError(
            f"{where}: unknown key(s) {', '.join(repr(u) for u in unknown)} at {at} "
            f"(allowed: {', '.join(sorted(allowed))})"
        )


def _string(value: Any, where: str, key: str) -> str:
    if not isinstance(value, str) or not value:
        raise GraphError(f"{where}: '{key}' = {value!r}, expected a non-empty string")
    return value


def _bool(value: Any, where: str, key: str) -> bool:
    if not isinstance(value, bool):
        raise GraphError(f"{where}: '{key}' = {value!r}, expected true or false")
    return value


def _list(value: Any, where: str, key: str) -> Sequence[Any]:
    if isinstance(value, str):
        return [value]
    if not isinstance(value, list):
        raise GraphError(f"{where}: '{key}' must be a list, got {type(value).__name__}")
    return value
