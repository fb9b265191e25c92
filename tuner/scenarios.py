"""Off-nominal scenarios as data: ballast, current, fins, sensors, initial state, coefficients.

A scenario names conditions the paper ignores in the terms the simulator already takes, so the
plain loop (:func:`tuner.mission.run_mission`) and the graph (the simulator node's parameters)
fly the same thing. A scenario file holds a set of them (YAML, read with the project's strict
reader: a repeated key is an error)::

    source: where the conditions come from
    note: optional
    scenarios:
      <name>:                      # letters, digits, '_' and '-'
        note: optional
        physics:                   # auv_sim_node.plant.PhysicsConfig fields (not dt)
          ballast: thesis          # neutral | thesis (B - W = +7 N)
          fin_time_constant: 0.1   # [s]
          fin_rate_limit: 0.35     # [rad/s]
          initial_depth: 2.0       # [m]; also initial, initial_yaw [rad], fin_limit [rad],
          current_ned: [0.2, 0.0, 0.0]   # [m/s] (or the 'current' shorthand below)
        current: {speed: 0.3, from_deg: 45.0, down: 0.0}   # [m/s, deg (compass, 'from'), m/s]
        sensors:                   # auv_sim_node.sensors.SensorConfig fields, seed included
          depth_noise: 0.03        # [m]
          yaw_noise: 0.0087        # [rad]
          seed: 11
        coefficients:              # of tuner.robustness.HYDRODYNAMIC only
          draw: {spread: 0.2, seed: 101}   # each coefficient x U(1 - spread, 1 + spread)
          scale: {Zuuds: 0.8}              # then these factors (after the draw)

Coefficients are applied to the packaged vehicle file (``auv_sim_node/data/
remus100_prestero.yaml``) and the result is parsed with the vehicle file's own loader, so every
drawn or scaled value is checked against the file's ``bounds:`` (an error names the scenario
file, the scenario and the coefficient); the graph flies the same values from a written copy
(``vehicle_file``). Draws use ``numpy.random.default_rng(seed)`` exactly as
:func:`tuner.robustness.coefficient_factors`. Packaged sets (``tuner/data/scenarios/``):
``training`` (what a robust tuning is scored on) and ``held_out`` (other draws, other current
directions, other noise seeds: what a tuning is judged on), plus ``nominal``.

A reference (``--scenario REF``) is a packaged set name, a file, either with ``:NAME`` to pick
one scenario (``training:ballast_thesis``), or the bare name of a scenario of a packaged set.
Errors are :class:`ScenarioError` (a :class:`~auv_contract.errors.ConfigError` under
:class:`~tuner.errors.TunerError`) and name the file and the key.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib.resources
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_contract.errors import ConfigError
from auv_contract.paramspec import config_from_mapping, fields_of
from auv_contract.yamlfile import YamlFileError, parse_yaml
from auv_sim_node.errors import VehicleFileError
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.sensors import SENSOR_PREFIX, SensorConfig
from auv_sim_node.vehicle import PACKAGED_FILE, VehicleParams, parse_vehicle
from tuner.errors import TunerError
from tuner.robustness import HYDRODYNAMIC, coefficient_factors, current_ned

PACKAGED_SETS = ("nominal", "training", "held_out")
"""The scenario sets shipped in ``tuner/data/scenarios/<name>.yaml``."""
PHYSICS_KEYS = tuple(f.name for f in fields_of(PhysicsConfig) if f.name != "dt")
"""The :class:`PhysicsConfig` fields a scenario may set (the RK4 step is the run's, not a
condition)."""
SCENARIO_KEYS = ("note", "physics", "current", "sensors", "coefficients")
_NAME = re.compile(r"[A-Za-z0-9_-]+\Z")
SIM_NODE = "auv_sim"
"""The simulator's node name in the default graph."""


class ScenarioError(TunerError, ConfigError):
    """A scenario file or reference that cannot be used (the message names file and key)."""


@dataclass(frozen=True)
class Scenario:
    """One off-nominal condition (module docstring); empty fields mean nominal."""

    name: str
    note: str = ""
    physics: tuple[tuple[str, Any], ...] = ()
    """Changes to :class:`PhysicsConfig` as ``(field, value)`` pairs, in file order."""
    sensors: SensorConfig | None = None
    """The sensor model (``None``: the true state)."""
    factors: tuple[tuple[str, float], ...] = ()
    """Coefficient factors ``(name, factor)`` applied to the packaged vehicle file [-]."""
    source: str = ""
    """The file the scenario was read from."""

    @property
    def nominal(self) -> bool:
        """No condition differs from the nominal run."""
        return not self.physics and self.sensors is None and not self.factors

    def physics_config(self, base: PhysicsConfig | None = None) -> PhysicsConfig:
        """``base`` (default ``PhysicsConfig()``) with the scenario's physics."""
        return dataclasses.replace(base or PhysicsConfig(), **dict(self.physics))

    def vehicle_text(self) -> str | None:
        """The vehicle file (YAML text) with the factors applied; ``None`` without factors."""
        if not self.factors:
            return None
        return scaled_vehicle_text(dict(self.factors))

    def vehicle(self) -> VehicleParams | None:
        """The vehicle with the factors applied (bounds checked); ``None`` without factors."""
        return _vehicle_of(self.factors, f"{self.source}: scenarios.{self.name}.coefficients")

    def apply(self, spec: Any) -> Any:
        """A :class:`tuner.mission.MissionSpec` flown in this scenario.

        Raises:
            ScenarioError: the scenario changes coefficients and ``spec`` has its own vehicle
                (the factors apply to the packaged file).
        """
        if self.nominal:
            return spec
        if self.factors and spec.vehicle is not None:
            raise ScenarioError(
                f"{self.source}: scenarios.{self.name}: coefficients apply to the packaged "
                "vehicle file; the mission has its own vehicle"
            )
        return dataclasses.replace(
            spec,
            physics=self.physics_config(spec.physics),
            sensors=self.sensors if self.sensors is not None else spec.sensors,
            vehicle=self.vehicle() if self.factors else spec.vehicle,
        )

    def overrides(self, folder: Path | None = None, *, sim: str = SIM_NODE) -> dict[str, Any]:
        """Graph overrides of the simulator node for this scenario.

        With coefficients the changed vehicle file is written to ``<folder>/vehicle_<name>.yaml``
        and named in ``<sim>.vehicle_file``.

        Raises:
            ScenarioError: coefficients and no ``folder``.
        """
        out: dict[str, Any] = {}
        for key, value in self.physics:
            out[f"{sim}.{key}"] = list(value) if isinstance(value, tuple) else value
        if self.sensors is not None:
            for key, value in self.sensors.changes().items():
                plain = list(value) if isinstance(value, tuple) else value
                out[f"{sim}.{SENSOR_PREFIX}{key}"] = plain
        text = self.vehicle_text()
        if text is not None:
            if folder is None:
                raise ScenarioError(f"scenario {self.name!r}: a folder for its vehicle file")
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / f"vehicle_{self.name}.yaml"
            path.write_text(text, encoding="utf-8")
            out[f"{sim}.vehicle_file"] = str(path.resolve())
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain data (results headers, bag metadata): everything the run depends on."""
        return {
            "name": self.name,
            "physics": {k: list(v) if isinstance(v, tuple) else v for k, v in self.physics},
            "sensors": self.sensors.changes() if self.sensors is not None else {},
            "coefficients": dict(self.factors),
        }

    def digest(self) -> str:
        """SHA-256 (first 16 hex digits) of :meth:`to_dict` as canonical JSON."""
        text = json.dumps(_plain(self.to_dict()), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def bag_metadata(self) -> dict[str, str]:
        """The string pairs a bag of this scenario's run records (``auv_bag/run``)."""
        return {
            "scenario": self.name,
            "scenario_source": self.source,
            "scenario_digest": self.digest(),
            "scenario_spec": json.dumps(_plain(self.to_dict()), sort_keys=True),
        }


NOMINAL = Scenario("nominal", "no off-nominal condition", source="(built in)")
"""The nominal run as a scenario."""


@dataclass(frozen=True)
class ScenarioSet:
    """The scenarios of one file, in file order."""

    name: str
    source: str
    """The file it was read from."""
    scenarios: tuple[Scenario, ...]

    @property
    def names(self) -> tuple[str, ...]:
        """Scenario names in file order."""
        return tuple(s.name for s in self.scenarios)

    def get(self, name: str) -> Scenario:
        """The scenario called ``name``.

        Raises:
            ScenarioError: no such scenario.
        """
        for s in self.scenarios:
            if s.name == name:
                return s
        raise ScenarioError(f"{self.source}: no scenario {name!r}; it has: {', '.join(self.names)}")

    def digest(self) -> str:
        """SHA-256 (16 hex digits) of every scenario's :meth:`Scenario.to_dict`, in order."""
        text = json.dumps([_plain(s.to_dict()) for s in self.scenarios], sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _plain(value: Any) -> Any:
    return json.loads(json.dumps(value, default=float))


# -- vehicle files ---------------------------------------------------------------------------------
@functools.cache
def _packaged_vehicle_text() -> str:
    ref = importlib.resources.files("auv_sim_node") / "data" / PACKAGED_FILE
    return ref.read_text(encoding="utf-8")


def scaled_vehicle_text(factors: Mapping[str, float]) -> str:
    """The packaged vehicle file with each named coefficient's value multiplied by its factor.

    Every entry keeps its unit, bounds, source and note; the note of a changed entry says so.
    The values are written with ``repr`` precision, so the file parses back to the exact floats.
    """
    doc = parse_yaml(_packaged_vehicle_text(), where=PACKAGED_FILE)
    for name, factor in factors.items():
        entry = doc[name]
        entry["value"] = float(entry["value"]) * float(factor)
        entry["note"] = f"scaled by {float(factor)!r} from the packaged value (scenario)"
    head = (
        f"# {PACKAGED_FILE} with coefficients scaled by an off-nominal scenario "
        "(tuner.scenarios). Format, bounds: the packaged file.\n"
    )
    return head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=False)


@functools.cache
def _vehicle_of(factors: tuple[tuple[str, float], ...], where: str) -> VehicleParams | None:
    if not factors:
        return None
    try:
        return parse_vehicle(scaled_vehicle_text(dict(factors)), where=where)
    except VehicleFileError as err:
        raise ScenarioError(str(err)) from err


# -- parsing ---------------------------------------------------------------------------------------
def _mapping(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ScenarioError(f"{where}: expected a mapping, got {value!r}")
    return value


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ScenarioError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def _physics(body: Mapping[str, Any], where: str) -> tuple[tuple[str, Any], ...]:
    given = dict(_mapping(body.get("physics", {}), f"{where}.physics"))
    unknown = sorted(set(given) - set(PHYSICS_KEYS))
    if unknown:
        raise ScenarioError(
            f"{where}.physics: unknown key(s) {', '.join(unknown)}; "
            f"known: {', '.join(PHYSICS_KEYS)}"
        )
    if "current" in body:
        if "current_ned" in given:
            raise ScenarioError(f"{where}: give current or physics.current_ned, not both")
        cur = _mapping(body["current"], f"{where}.current")
        extra = sorted(set(cur) - {"speed", "from_deg", "down"})
        if extra or "speed" not in cur or "from_deg" not in cur:
            raise ScenarioError(
                f"{where}.current: expected {{speed, from_deg[, down]}}, got {dict(cur)!r}"
            )
        n, e, _ = current_ned(
            _number(cur["speed"], f"{where}.current.speed"),
            _number(cur["from_deg"], f"{where}.current.from_deg"),
        )
        given["current_ned"] = (n, e, _number(cur.get("down", 0.0), f"{where}.current.down"))
    given = {k: tuple(v) if isinstance(v, list) else v for k, v in given.items()}
    try:
        cfg = config_from_mapping(PhysicsConfig, given, source=f"{where}.physics")
    except ConfigError as err:
        raise ScenarioError(str(err)) from err
    return tuple((k, getattr(cfg, k)) for k in given)


def _sensors(body: Mapping[str, Any], where: str) -> SensorConfig | None:
    if "sensors" not in body:
        return None
    given = dict(_mapping(body["sensors"], f"{where}.sensors"))
    given = {k: tuple(v) if isinstance(v, list) else v for k, v in given.items()}
    try:
        cfg = config_from_mapping(SensorConfig, given, source=f"{where}.sensors")
    except ConfigError as err:
        raise ScenarioError(str(err)) from err
    return cfg if cfg.enabled else None


def _factors(body: Mapping[str, Any], where: str) -> tuple[tuple[str, float], ...]:
    if "coefficients" not in body:
        return ()
    where = f"{where}.coefficients"
    coef = _mapping(body["coefficients"], where)
    extra = sorted(set(coef) - {"draw", "scale"})
    if extra or not coef:
        raise ScenarioError(f"{where}: expected draw and/or scale, got {sorted(coef)}")
    factors = dict.fromkeys(HYDRODYNAMIC, 1.0)
    if "draw" in coef:
        draw = _mapping(coef["draw"], f"{where}.draw")
        if set(draw) != {"spread", "seed"}:
            raise ScenarioError(f"{where}.draw: expected {{spread, seed}}, got {dict(draw)!r}")
        seed = draw["seed"]
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ScenarioError(f"{where}.draw.seed: expected an integer >= 0, got {seed!r}")
        spread = _number(draw["spread"], f"{where}.draw.spread")
        try:
            factors.update(coefficient_factors(spread, np.random.default_rng(seed)))
        except ValueError as err:
            raise ScenarioError(f"{where}.draw: {err}") from err
    for name, factor in _mapping(coef.get("scale", {}), f"{where}.scale").items():
        if name not in HYDRODYNAMIC:
            raise ScenarioError(
                f"{where}.scale.{name}: not a hydrodynamic coefficient ({', '.join(HYDRODYNAMIC)})"
            )
        factors[name] *= _number(factor, f"{where}.scale.{name}")
    return tuple((k, v) for k, v in factors.items() if v != 1.0)


def parse_scenarios(text: str, *, where: str, name: str = "") -> ScenarioSet:
    """A :class:`ScenarioSet` from the YAML text of a scenario file (``where`` names it).

    Raises:
        ScenarioError: malformed YAML, a repeated key, an unknown key or a bad value (naming
            ``where`` and the key), or a drawn/scaled coefficient outside the vehicle file's bounds.
    """
    try:
        doc = parse_yaml(text, where=where)
    except YamlFileError as err:
        raise ScenarioError(str(err)) from err
    doc = _mapping(doc, where)
    if not isinstance(doc.get("source"), str) or not doc["source"].strip():
        raise ScenarioError(f"{where}: expected a 'source:' string")
    extra = sorted(set(doc) - {"source", "note", "scenarios"})
    if extra:
        raise ScenarioError(f"{where}: unknown key(s) {', '.join(map(str, extra))}")
    body = _mapping(doc.get("scenarios"), f"{where}: scenarios")
    if not body:
        raise ScenarioError(f"{where}: scenarios: expected at least one scenario")
    out = []
    for key, entry in body.items():
        here = f"{where}: scenarios.{key}"
        if not isinstance(key, str) or not _NAME.match(key):
            raise ScenarioError(f"{here}: a name of letters, digits, '_' and '-'")
        entry = _mapping(entry if entry is not None else {}, here)
        unknown = sorted(set(entry) - set(SCENARIO_KEYS))
        if unknown:
            raise ScenarioError(
                f"{here}: unknown key(s) {', '.join(map(str, unknown))}; "
                f"known: {', '.join(SCENARIO_KEYS)}"
            )
        note = entry.get("note", "")
        scenario = Scenario(key, str(note), _physics(entry, here), _sensors(entry, here),
                            _factors(entry, here), where)  # fmt: skip
        scenario.vehicle()  # the bounds of the vehicle file, now (names the file and key)
        out.append(scenario)
    return ScenarioSet(name or Path(where).stem, where, tuple(out))


def packaged_set_path(name: str) -> Path:
    """The file of a packaged scenario set."""
    return Path(str(importlib.resources.files("tuner") / "data" / "scenarios" / f"{name}.yaml"))


def load_scenario_set(ref: str | Path) -> ScenarioSet:
    """A packaged set by name (:data:`PACKAGED_SETS`) or a scenario file.

    Raises:
        ScenarioError: neither a packaged set nor a readable file, or a bad file.
    """
    text_ref = str(ref)
    if text_ref in PACKAGED_SETS:
        path, name = packaged_set_path(text_ref), text_ref
        where = f"tuner/data/scenarios/{text_ref}.yaml"
    else:
        path, name, where = Path(text_ref), Path(text_ref).stem, text_ref
        if not path.is_file():
            raise ScenarioError(
                f"{text_ref}: neither a packaged scenario set ({', '.join(PACKAGED_SETS)}) nor a "
                "scenario file"
            )
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError(f"{where}: cannot read ({err})") from err
    return parse_scenarios(text, where=where, name=name)


def resolve(ref: str | Path) -> tuple[Scenario, ...]:
    """The scenarios a reference names (module docstring): ``SET``, ``SET:NAME`` or ``NAME``.

    Raises:
        ScenarioError: nothing matches (the message lists the packaged sets).
    """
    text = str(ref)
    if text in PACKAGED_SETS or Path(text).is_file():
        return load_scenario_set(text).scenarios
    head, sep, tail = text.rpartition(":")
    if sep and head and (head in PACKAGED_SETS or Path(head).is_file()):
        return (load_scenario_set(head).get(tail),)
    packaged = (s for name in PACKAGED_SETS for s in load_scenario_set(name).scenarios)
    found = [s for s in packaged if s.name == text]
    if found:
        return (found[0],)
    raise ScenarioError(
        f"scenario {text!r}: not a packaged set ({', '.join(PACKAGED_SETS)}), a scenario file, "
        "SET:NAME, or the name of a packaged scenario"
    )


def resolve_one(ref: str | Path) -> Scenario:
    """The one scenario ``ref`` names (a run flies one).

    Raises:
        ScenarioError: the reference names a set of several (say which with ``:NAME``).
    """
    found = resolve(ref)
    if len(found) != 1:
        names = ", ".join(s.name for s in found)
        raise ScenarioError(f"{ref}: names {len(found)} scenarios ({names}); pick one: {ref}:NAME")
    return found[0]


RECORDER_NODE = "recorder"
"""The recorder's node name in the default graph."""


def scenario_run_overrides(
    scenario: Scenario, folder: Path, *, sim: str = SIM_NODE, recorder: str = RECORDER_NODE
) -> dict[str, Any]:
    """Graph overrides that fly ``scenario`` (:meth:`Scenario.overrides`, vehicle file in
    ``folder``) and record it: the recorder's ``run_metadata`` holds
    :meth:`Scenario.bag_metadata` (the bag's ``auv_bag/run`` record)."""
    out = scenario.overrides(folder, sim=sim)
    out[f"{recorder}.run_metadata"] = json.dumps(scenario.bag_metadata(), sort_keys=True)
    return out
