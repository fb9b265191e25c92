"""The vehicle coefficient file: contents, thesis identities, and every loader error path."""

from __future__ import annotations

import dataclasses
import math
from importlib import resources
from pathlib import Path

import pytest
import yaml

from auv_contract.errors import ConfigError
from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.errors import VehicleFileError
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig
from auv_sim_node.simulator import VehicleSimulator
from auv_sim_node.trim import trim_level
from auv_sim_node.vehicle import (
    VehicleParams,
    field_units,
    load_vehicle,
    parse_vehicle,
    with_ballast,
)


@pytest.fixture(scope="module")
def raw() -> dict:
    text = resources.files("auv_sim_node").joinpath("data", "remus100_prestero.yaml").read_text()
    return yaml.safe_load(text)


@pytest.fixture(scope="module")
def vehicle() -> VehicleParams:
    return load_vehicle()


def _write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "vehicle.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_packaged_file_has_one_entry_per_field_with_source(raw: dict):
    assert set(raw) == set(field_units())
    for name, entry in raw.items():
        assert entry["unit"] == field_units()[name]
        assert entry["source"], name


def test_explicit_path_equals_packaged(vehicle: VehicleParams):
    path = resources.files("auv_sim_node").joinpath("data", "remus100_prestero.yaml")
    assert load_vehicle(str(path)) == vehicle
    assert load_vehicle(Path(str(path))) == vehicle


def test_mass_is_weight_over_g(vehicle: VehicleParams):
    assert vehicle.m == pytest.approx(30.479, abs=1e-3)  # Prestero: 30.48 kg


def test_added_mass_cross_terms_follow_the_thesis_identities(vehicle: VehicleParams):
    v = vehicle
    assert (v.Xwq, v.Xqq, v.Xvr, v.Xrr) == (v.Zwd, v.Zqd, -v.Yvd, -v.Yrd)
    assert (v.Ywp, v.Ypq, v.Zvp, v.Zrp) == (-v.Zwd, -v.Zqd, v.Yvd, v.Yrd)


def test_fin_coefficients_follow_from_the_fin_geometry(vehicle: VehicleParams):
    v = vehicle
    assert -v.x_fin * v.Zuuds == pytest.approx(v.Muuds, abs=0.01)  # 0.638 * 9.64 = 6.15
    assert v.x_fin * v.Yuudr == pytest.approx(v.Nuudr, abs=0.01)
    assert 0.902 * 0.5 * v.rho * v.cL_alpha * v.fin_area == pytest.approx(-v.Zuuds, abs=0.01)
    assert math.degrees(v.fin_limit_thesis) == pytest.approx(13.6, abs=1e-3)


@pytest.mark.parametrize("scale", [0.5, 2.0])
def test_thrust_comes_from_the_file(tmp_path: Path, raw: dict, scale: float):
    # An edited copy of the file moves the trim speed as u ~ sqrt(X_prop): no other source.
    data = {**raw, "X_prop": {**raw["X_prop"], "value": raw["X_prop"]["value"] * scale}}
    edited = load_vehicle(_write(tmp_path, data))
    cfg = PhysicsConfig()
    u0 = trim_level(ConfiguredVehicle(load_vehicle(), cfg)).u
    assert trim_level(ConfiguredVehicle(edited, cfg)).u == pytest.approx(
        u0 * math.sqrt(scale), rel=1e-9
    )
    u_start = VehicleSimulator(edited, cfg).state[STATE_INDEX["u"]]
    assert u_start == pytest.approx(u0 * math.sqrt(scale), rel=1e-12)


def test_ballast_modes(vehicle: VehicleParams):
    assert with_ballast(vehicle, "neutral").B == vehicle.W
    assert with_ballast(vehicle, "thesis") == vehicle
    with pytest.raises(ConfigError, match="ballast = 'heavy' is not one of: neutral, thesis"):
        with_ballast(vehicle, "heavy")


def test_params_are_frozen(vehicle: VehicleParams):
    with pytest.raises(dataclasses.FrozenInstanceError):
        vehicle.W = 1.0  # type: ignore[misc]


# ---- error paths ------------------------------------------------------------------------------
def test_missing_file(tmp_path: Path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(VehicleFileError, match=r"nope\.yaml: no such vehicle file"):
        load_vehicle(path)


def test_directory_instead_of_file(tmp_path: Path):
    with pytest.raises(VehicleFileError, match="is a directory, expected a vehicle YAML file"):
        load_vehicle(tmp_path)


def test_malformed_yaml(tmp_path: Path):
    path = tmp_path / "bad.yaml"
    path.write_text("Xuu: {value: -1.62, unit: kg/m\n")
    with pytest.raises(VehicleFileError, match=r"bad\.yaml: malformed YAML"):
        load_vehicle(path)


def test_top_level_not_a_mapping():
    with pytest.raises(VehicleFileError, match=r"f\.yaml: expected a mapping .* got list"):
        parse_vehicle("- 1\n- 2\n", where="f.yaml")


def test_missing_key(tmp_path: Path, raw: dict):
    data = {k: v for k, v in raw.items() if k not in ("Xuu", "Mqq")}
    with pytest.raises(VehicleFileError, match=r"vehicle\.yaml: missing key\(s\) 'Xuu', 'Mqq'"):
        load_vehicle(_write(tmp_path, data))


def test_unknown_key(tmp_path: Path, raw: dict):
    data = {**raw, "Xuuu": raw["Xuu"]}
    with pytest.raises(VehicleFileError, match=r"unknown key\(s\) 'Xuuu'"):
        load_vehicle(_write(tmp_path, data))


def test_wrong_unit(tmp_path: Path, raw: dict):
    data = {**raw, "Xuu": {**raw["Xuu"], "unit": "kg"}}
    msg = r"vehicle\.yaml: 'Xuu' has unit 'kg', expected 'kg/m'"
    with pytest.raises(VehicleFileError, match=msg):
        load_vehicle(_write(tmp_path, data))


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_value(tmp_path: Path, raw: dict, bad: float):
    data = {**raw, "Zww": {**raw["Zww"], "value": bad}}
    with pytest.raises(VehicleFileError, match=r"'Zww' value .* is not a finite number"):
        load_vehicle(_write(tmp_path, data))


def test_nan_spelled_in_yaml(raw: dict):
    text = yaml.safe_dump({**raw, "Xuu": {**raw["Xuu"], "value": "__NAN__"}})
    text = text.replace("__NAN__", ".nan")  # YAML's own spelling of NaN, not a string
    with pytest.raises(VehicleFileError, match=r"x\.yaml: 'Xuu' value nan is not a finite number"):
        parse_vehicle(text, where="x.yaml")


@pytest.mark.parametrize("bad", ["-1.62", True, None, [1.0]])
def test_non_number_value(tmp_path: Path, raw: dict, bad: object):
    data = {**raw, "Xuu": {**raw["Xuu"], "value": bad}}
    with pytest.raises(VehicleFileError, match=r"'Xuu' value .* is not a number"):
        load_vehicle(_write(tmp_path, data))


def test_entry_not_a_mapping(tmp_path: Path, raw: dict):
    data = {**raw, "Xuu": -1.62}
    with pytest.raises(VehicleFileError, match="'Xuu' must be a mapping with value, unit and"):
        load_vehicle(_write(tmp_path, data))


@pytest.mark.parametrize("key", ["value", "unit", "source"])
def test_entry_missing_field(tmp_path: Path, raw: dict, key: str):
    entry = {k: v for k, v in raw["Xuu"].items() if k != key}
    with pytest.raises(VehicleFileError, match=f"'Xuu' has no '{key}'"):
        load_vehicle(_write(tmp_path, {**raw, "Xuu": entry}))


def test_entry_unknown_field(tmp_path: Path, raw: dict):
    data = {**raw, "Xuu": {**raw["Xuu"], "valu": 1.0}}
    with pytest.raises(VehicleFileError, match="'Xuu' has unknown field"):
        load_vehicle(_write(tmp_path, data))


@pytest.mark.parametrize("name", ["W", "Ixx", "g"])
def test_non_positive_physical_value(tmp_path: Path, raw: dict, name: str):
    unbounded = {k: v for k, v in raw[name].items() if k != "bounds"}  # the sign check alone
    data = {**raw, name: {**unbounded, "value": 0.0}}
    with pytest.raises(VehicleFileError, match=f"'{name}' = 0.0 must be positive"):
        load_vehicle(_write(tmp_path, data))


def _bounded(raw: dict) -> list[str]:
    return [name for name, entry in raw.items() if "bounds" in entry]


def test_packaged_values_lie_within_their_bounds(raw: dict):
    assert _bounded(raw)  # the mechanism is in use
    for name in _bounded(raw):
        lo, hi = raw[name]["bounds"]
        assert lo <= raw[name]["value"] <= hi, name


@pytest.mark.parametrize("side", ["below", "above"])
def test_value_outside_its_bounds_is_refused(tmp_path: Path, raw: dict, side: str):
    for name in _bounded(raw):
        lo, hi = raw[name]["bounds"]
        span = max(hi - lo, 1.0)
        bad = lo - span if side == "below" else hi + span
        path = _write(tmp_path, {**raw, name: {**raw[name], "value": bad}})
        with pytest.raises(VehicleFileError) as err:
            load_vehicle(path)
        assert str(err.value) == (
            f"{path}: {name!r} value {bad!r} is outside its bounds [{float(lo)!r}, {float(hi)!r}]"
        )


def test_finite_but_absurd_coefficient_is_refused_at_load(tmp_path: Path, raw: dict):
    # the hostile tester's file: finite, so it passed the finite check, and NaN from tick 1
    data = {**raw, "Mqq": {**raw["Mqq"], "value": 1e308}}
    with pytest.raises(VehicleFileError, match=r"'Mqq' value 1e\+308 is outside its bounds \["):
        load_vehicle(_write(tmp_path, data))


def test_values_at_the_bounds_are_accepted(tmp_path: Path, raw: dict):
    lo, hi = raw["Mqq"]["bounds"]
    for edge in (lo, hi):
        data = {**raw, "Mqq": {**raw["Mqq"], "value": edge}}
        assert load_vehicle(_write(tmp_path, data)).Mqq == edge


@pytest.mark.parametrize("bad", [[1.0], [2.0, 1.0], ["a", 1.0], [math.nan, 1.0], 5.0, [True, 2]])
def test_malformed_bounds_are_refused(tmp_path: Path, raw: dict, bad: object):
    data = {**raw, "Xuu": {**raw["Xuu"], "bounds": bad}}
    with pytest.raises(VehicleFileError, match=r"'Xuu' bounds .* must be \[lo, hi\]"):
        load_vehicle(_write(tmp_path, data))
