"""The HPSO search space: one bounded dimension per tuned controller parameter (pure).

A dimension is named by its graph override key, ``<node>.<stage>.<type>.<field>`` (e.g.
``heading_controller.heading.sifoflc.alpha``), so a particle's position turns into
:func:`auv_launch.launch` overrides without any translation table. The ranges come from data
files, never from code literals:

* direct structure (the paper's): Appendix A, Table A1 (``tuner/data/table_a1_ranges.yaml``) -
  SIFOFLC 4 dimensions (alpha, r per axis), FOPID 10 (kp, ki, kd, lam, mu per axis), T-S FLC 2 (r);
* cascade structure: the heading axis from Table A1 and the two depth stages (``cascade_depth``:
  depth error -> pitch command, ``cascade_pitch``: pitch error -> stern plane) from
  ``tuner/data/cascade_ranges.yaml`` (this project's ranges, reasons in the file);
* a controller type the paper does not have: every stage from ``tuner/data/project_ranges.yaml``
  (the project's own ranges), so a new type never writes into a transcription of the paper.
* a robust tuning's wider box (``robust_ranges=True``): the ranges of
  ``tuner/data/robust_ranges.yaml`` replace those of the same fields (the SIFOFLC heading r down
  to 0.3 rad, reasons in the file);
* the structural aids (``aids=True``, cascade only; ``tuner/data/aids_ranges.yaml``): the
  integral paths' ``ki`` of the heading stage and the cascade's depth stage
  (``<node>.<stage>.integral.ki``) and the heading node's ``yaw_rate_ff_gain``
  (``<node>.<field>``: a run setting, no stage), with the feed-forward on for both nodes from the
  speed through the water of ``auv_control_node/params/aids_water.yaml`` (fixed overrides);
* the measurement filters (``filters=True``; ``tuner/data/filter_ranges.yaml``): the time
  constants of the low-passes on the yaw error (heading node) and on the depth and pitch errors
  (depth node), run settings of each node (``<node>.<field>``);
* the gyro rate damping (``damping=True``; ``tuner/data/damping_ranges.yaml``): the heading
  node's ``yaw_rate_damping`` and the depth node's ``pitch_rate_damping`` (run settings).

Dimension order: heading first, then the depth stages (outer before inner), fields in file order;
then the aids (heading integral, depth integral, run settings), the filters (heading, depth), the
damping last (heading, depth).
Every range is checked against the controller config's own limits (paramspec ``lo``/``hi``), so
every point of the box builds a valid controller.
"""

from __future__ import annotations

import importlib.resources
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_contract.errors import ConfigError
from auv_contract.paramspec import fields_of
from auv_contract.yamlfile import YamlFileError, parse_yaml
from auv_control_node.aids import IntegralConfig
from auv_control_node.axis import INTEGRAL, AxisConfig
from auv_control_node.paramfile import load_param_file
from auv_control_node.registry import CONTROLLER_TYPES, config_class
from tuner.errors import TunerError

TABLE_A1_FILE = "table_a1_ranges.yaml"
CASCADE_FILE = "cascade_ranges.yaml"
PROJECT_FILE = "project_ranges.yaml"
AIDS_FILE = "aids_ranges.yaml"
ROBUST_FILE = "robust_ranges.yaml"
FILTER_FILE = "filter_ranges.yaml"
DAMPING_FILE = "damping_ranges.yaml"
AIDS_SETTINGS = ("feedforward", "feedforward_speed")
"""Run settings of ``auv_control_node/params/aids_water.yaml`` an aids search fixes (both nodes)."""
PAPER_FILES = {
    "heading": TABLE_A1_FILE,
    "depth": TABLE_A1_FILE,
    "cascade_depth": CASCADE_FILE,
    "cascade_pitch": CASCADE_FILE,
}
"""The range file of each stage for the paper's controller types."""
STRUCTURES = ("direct", "cascade")
HEADING_NODE, DEPTH_NODE = "heading_controller", "depth_controller"
"""Controller node names of the default graph (``auv_launch/graphs/spiral_dive.yaml``)."""


class SearchSpaceError(TunerError, ConfigError):
    """Unknown controller type or structure, or a malformed / out-of-limits range file."""


@dataclass(frozen=True)
class Dimension:
    """One tuned parameter: its override key, bounds and where they come from."""

    name: str
    """Graph override key ``<node>.<stage>.<type>.<field>``."""
    lo: float
    hi: float
    node: str
    stage: str
    """``heading`` | ``depth`` | ``cascade_depth`` | ``cascade_pitch``; empty for a run setting
    of the node (an aid such as ``yaw_rate_ff_gain``)."""
    type_name: str
    """The controller type, ``integral`` (an integral path) or empty (a run setting)."""
    field: str
    unit: str
    source: str
    """The range file the bounds were read from."""

    @property
    def span(self) -> float:
        """``hi - lo`` (the Appendix A normalisation of the neighbourhood distance)."""
        return self.hi - self.lo


@dataclass(frozen=True)
class SearchSpace:
    """The tuned dimensions of one controller type and structure, plus the fixed overrides."""

    controller_type: str
    structure: str
    dimensions: tuple[Dimension, ...]
    fixed: tuple[tuple[str, Any], ...]
    """Overrides every evaluation gets (controller types, structure), as ``(key, value)`` pairs."""

    @property
    def names(self) -> tuple[str, ...]:
        """Dimension names (override keys) in position order."""
        return tuple(d.name for d in self.dimensions)

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds xmin, shape (D,)."""
        return np.array([d.lo for d in self.dimensions])

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds xmax, shape (D,)."""
        return np.array([d.hi for d in self.dimensions])

    def __len__(self) -> int:
        return len(self.dimensions)

    def values(self, position: Sequence[float]) -> dict[str, float]:
        """``{override key: value}`` of a position (plain floats)."""
        if len(position) != len(self.dimensions):
            raise SearchSpaceError(
                f"position has {len(position)} values, the space has {len(self.dimensions)}"
            )
        return {d.name: float(x) for d, x in zip(self.dimensions, position, strict=True)}

    def overrides(self, position: Sequence[float]) -> dict[str, Any]:
        """Graph overrides of one evaluation: the fixed ones and the position's values."""
        return {**dict(self.fixed), **self.values(position)}

    def ros_parameters(self, position: Sequence[float]) -> dict[str, Any]:
        """The ``ros__parameters`` mapping of a controller parameter file for ``position``.

        Layout as ``auv_control_node/params/sifoflc.yaml`` (``controller_type``, then
        ``{stage: {type: {field: value}}}``), plus the ``structure`` (stated for the direct one
        too, so that the file means the same loaded alone or over a working cascade set).
        """
        params: dict[str, Any] = {"controller_type": self.controller_type}
        params["structure"] = self.structure
        for key, value in self.fixed:  # the aids' run settings (the same on both nodes)
            name = key.partition(".")[2]
            if name in AIDS_SETTINGS:
                params[name] = value
        for d, x in zip(self.dimensions, position, strict=True):
            if not d.stage:
                params[d.field] = float(x)
                continue
            params.setdefault(d.stage, {}).setdefault(d.type_name, {})[d.field] = float(x)
        return params

    def position_of(self, laws: Mapping[str, Any]) -> np.ndarray:
        """The position of the values the controllers fly (``{node: AxisController}``, e.g. from
        a parameter file): a warm start of the search. A value outside the box is kept (the
        optimizer clips it); a node not given leaves NaN (a uniform draw)."""
        out = np.full(len(self.dimensions), np.nan)
        for i, d in enumerate(self.dimensions):
            law = laws.get(d.node)
            if law is None:
                continue
            if not d.stage:
                out[i] = float(getattr(law.cfg, d.field))
            elif d.type_name == INTEGRAL:
                integ = law.integral_config(d.stage)
                out[i] = float(getattr(integ, d.field)) if integ is not None else 0.0
            else:
                out[i] = float(getattr(law.config_of(d.stage, d.type_name), d.field))
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain data (results file header)."""
        return {
            "controller_type": self.controller_type,
            "structure": self.structure,
            "dimensions": [
                {"name": d.name, "lo": d.lo, "hi": d.hi, "unit": d.unit, "source": d.source}
                for d in self.dimensions
            ],
            "fixed": dict(self.fixed),
        }


def load_ranges(file_name: str) -> dict[str, Any]:
    """A packaged range file (``tuner/data/<file_name>``) as ``{type: {stage: {field: [lo, hi]}}}``.

    Raises:
        SearchSpaceError: the file is missing, not YAML, or lacks a ``source:``.
    """
    ref = importlib.resources.files("tuner") / "data" / file_name
    try:
        doc = parse_yaml(ref.read_text(encoding="utf-8"), where=file_name)
    except OSError as err:
        raise SearchSpaceError(f"{file_name}: cannot read range file ({err})") from err
    except YamlFileError as err:
        raise SearchSpaceError(str(err)) from err
    if not isinstance(doc, Mapping) or not doc.get("source"):
        raise SearchSpaceError(f"{file_name}: expected a mapping with a 'source:' entry")
    return {k: v for k, v in doc.items() if k not in ("source", "note")}


def range_file(type_name: str, stage: str) -> str:
    """The range file that holds ``type_name``'s ``stage``: the paper's files (Table A1, and the
    cascade file for the cascade stages) for the paper's types, :data:`PROJECT_FILE` for a type
    the paper does not have.

    Raises:
        SearchSpaceError: the type is in both the paper's file and the project's.
    """
    paper, project = load_ranges(TABLE_A1_FILE), load_ranges(PROJECT_FILE)
    if type_name in paper and type_name in project:
        raise SearchSpaceError(
            f"{PROJECT_FILE}: {type_name!r} is a paper type (in {TABLE_A1_FILE}); its ranges "
            f"belong there"
        )
    return PAPER_FILES[stage] if type_name in paper else PROJECT_FILE


def dimensions_from(
    ranges: Mapping[str, Any],
    file_name: str,
    type_name: str,
    stage: str,
    node: str,
    *,
    config: type | None = None,
) -> list[Dimension]:
    """The dimensions of one stage from a range mapping ``{type: {stage: {field: [lo, hi]}}}``.

    ``config``: the config class the fields belong to (default: the type's).

    Raises:
        SearchSpaceError: the section is missing, a field is not a float field of the type's
            config, or a range is malformed, empty or beyond the config's own limits.
    """
    where = f"{file_name}: {type_name}.{stage}"
    section = ranges.get(type_name, {}).get(stage) if isinstance(ranges, Mapping) else None
    if not isinstance(section, Mapping) or not section:
        raise SearchSpaceError(f"{where}: missing (expected {{field: [lo, hi]}})")
    infos = {info.name: info for info in fields_of(config or config_class(type_name))}
    out = []
    for name, bounds in section.items():
        info = infos.get(name)
        if info is None or info.kind is not float:
            raise SearchSpaceError(f"{where}.{name}: not a float field of the {type_name} config")
        if (
            not isinstance(bounds, Sequence)
            or len(bounds) != 2
            or not all(isinstance(b, int | float) and not isinstance(b, bool) for b in bounds)
        ):
            raise SearchSpaceError(f"{where}.{name} = {bounds!r}: expected [lo, hi]")
        lo, hi = float(bounds[0]), float(bounds[1])
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise SearchSpaceError(f"{where}.{name} = [{lo}, {hi}]: expected finite lo < hi")
        if (info.lo is not None and lo < info.lo) or (info.hi is not None and hi > info.hi):
            raise SearchSpaceError(
                f"{where}.{name} = [{lo}, {hi}] exceeds the config limits [{info.lo}, {info.hi}]"
            )
        out.append(
            Dimension(
                name=".".join(p for p in (node, stage, type_name, name) if p),
                lo=lo,
                hi=hi,
                node=node,
                stage=stage,
                type_name=type_name,
                field=name,
                unit=info.unit,
                source=file_name,
            )
        )
    return out


def build_space(
    controller_type: str,
    *,
    structure: str = "direct",
    heading_node: str = HEADING_NODE,
    depth_node: str = DEPTH_NODE,
    aids: bool = False,
    robust_ranges: bool = False,
    filters: bool = False,
    damping: bool = False,
) -> SearchSpace:
    """The search space of ``controller_type`` (``sifoflc`` | ``fopid`` | ``ts_flc``).

    Args:
        controller_type: The controller type used on both axes (and both cascade stages).
        structure: ``direct`` (the paper's depth loop) or ``cascade``.
        heading_node: Name of the heading controller node in the graph.
        depth_node: Name of the depth controller node in the graph.
        aids: Also search the structural aids (cascade only; module docstring).
        robust_ranges: Replace the ranges ``tuner/data/robust_ranges.yaml`` names (a robust
            tuning's wider box; module docstring).
        filters: Also search the measurement filters' time constants (module docstring).
        damping: Also search the gyro rate damping (module docstring).

    Raises:
        SearchSpaceError: unknown type or structure, aids with the direct structure, or a bad
            range file.
    """
    if controller_type not in CONTROLLER_TYPES:
        raise SearchSpaceError(
            f"controller type {controller_type!r}; expected one of: {', '.join(CONTROLLER_TYPES)}"
        )
    if structure not in STRUCTURES:
        raise SearchSpaceError(f"structure {structure!r}; expected one of: {', '.join(STRUCTURES)}")
    depth = ("depth",) if structure == "direct" else ("cascade_depth", "cascade_pitch")
    dims = []
    for stage, node in (("heading", heading_node), *((s, depth_node) for s in depth)):
        file_name = range_file(controller_type, stage)
        dims += dimensions_from(load_ranges(file_name), file_name, controller_type, stage, node)
    fixed = (
        (f"{heading_node}.controller_type", controller_type),
        (f"{depth_node}.controller_type", controller_type),
        (f"{depth_node}.structure", structure),
    )
    if robust_ranges:
        dims = widened(dims, controller_type)
    if aids:
        if structure != "cascade":
            raise SearchSpaceError("the aids are searched in the cascade structure only")
        dims += aid_dimensions(heading_node, depth_node)
        fixed += aid_settings(heading_node, depth_node)
    if filters:
        dims += filter_dimensions(heading_node, depth_node, structure)
    if damping:
        dims += damping_dimensions(heading_node, depth_node)
    return SearchSpace(controller_type, structure, tuple(dims), fixed)


def filter_dimensions(heading_node: str, depth_node: str, structure: str) -> list[Dimension]:
    """The measurement filters' dimensions (``tuner/data/filter_ranges.yaml``): each node's run
    settings (the direct depth loop measures no pitch: its pitch filter is left out)."""
    drop = ("pitch_filter_tau",) if structure == "direct" else ()
    return run_setting_dimensions(FILTER_FILE, heading_node, depth_node, drop_depth=drop)


def damping_dimensions(heading_node: str, depth_node: str) -> list[Dimension]:
    """The gyro rate damping's dimensions (``tuner/data/damping_ranges.yaml``): each node's run
    setting."""
    return run_setting_dimensions(DAMPING_FILE, heading_node, depth_node)


def run_setting_dimensions(
    file_name: str, heading_node: str, depth_node: str, drop_depth: Sequence[str] = ()
) -> list[Dimension]:
    """The dimensions of a range file whose ``heading`` and ``depth`` sections hold run settings
    (:class:`~auv_control_node.axis.AxisConfig` fields) of each node; ``drop_depth``: fields of
    the depth section left out."""
    ranges = load_ranges(file_name)
    dims = []
    for axis, node in (("heading", heading_node), ("depth", depth_node)):
        section = dict(ranges.get(axis) or {})
        for name in drop_depth if axis == "depth" else ():
            section.pop(name, None)
        dims += dimensions_from({"": {"": section}}, file_name, "", "", node, config=AxisConfig)
    return dims


def widened(dims: list[Dimension], controller_type: str) -> list[Dimension]:
    """``dims`` with the ranges of ``tuner/data/robust_ranges.yaml`` for ``controller_type``
    (checked like any range file); the other dimensions as they are."""
    ranges = load_ranges(ROBUST_FILE)
    out = []
    for d in dims:
        section = ranges.get(controller_type, {}).get(d.stage, {})
        if d.field in section:
            wide = {controller_type: {d.stage: {d.field: section[d.field]}}}
            (d,) = dimensions_from(wide, ROBUST_FILE, controller_type, d.stage, d.node)
        out.append(d)
    return out


def aid_dimensions(heading_node: str, depth_node: str) -> list[Dimension]:
    """The aids' dimensions (``tuner/data/aids_ranges.yaml``): the integral paths, then the
    heading node's run settings."""
    ranges = load_ranges(AIDS_FILE)
    dims = []
    for stage, node in (("heading", heading_node), ("cascade_depth", depth_node)):
        section = {INTEGRAL: {stage: ranges.get(stage, {}).get(INTEGRAL)}}
        dims += dimensions_from(section, AIDS_FILE, INTEGRAL, stage, node, config=IntegralConfig)
    run = {"": {"": ranges.get("run")}}
    return dims + dimensions_from(run, AIDS_FILE, "", "", heading_node, config=AxisConfig)


def aid_settings(heading_node: str, depth_node: str) -> tuple[tuple[str, Any], ...]:
    """The fixed overrides of an aids search: :data:`AIDS_SETTINGS` of ``aids_water.yaml`` on
    both nodes."""
    water = load_param_file(importlib.resources.files("auv_control_node") / "params"
                            / "aids_water.yaml")  # fmt: skip
    return tuple(
        (f"{node}.{name}", water[name])
        for node in (heading_node, depth_node)
        for name in AIDS_SETTINGS
    )
