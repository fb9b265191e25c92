"""REMUS-100 vehicle parameters (Prestero 2001) and the loader of the vehicle coefficient file.

The numbers live in ``auv_sim_node/data/remus100_prestero.yaml`` (one entry per field: value, unit,
optional physical bounds, source, note); :class:`VehicleParams` declares the unit each field must
carry in that file.
Coefficients are named as in the thesis with the subscripts run together and ``d`` for a time
derivative: ``Xuu`` is X_u|u|, ``Yvd`` is Y_vdot, ``Zuuds`` is Z_uu delta_s. All angles in rad.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from auv_contract.errors import ConfigError
from auv_contract.yamlfile import YamlFileError, parse_yaml
from auv_sim_node.errors import VehicleFileError

PACKAGED_FILE = "remus100_prestero.yaml"
"""Name of the packaged vehicle file in ``auv_sim_node/data/``."""

BALLAST_MODES = ("neutral", "thesis")
"""``neutral``: B := W (1.5436 m/s cruise at X_prop = 3.86 N); ``thesis``: B as in the file."""

_ENTRY_KEYS = frozenset({"value", "unit", "bounds", "source", "note"})
_POSITIVE = ("W", "B", "g", "rho", "L", "d", "Ixx", "Iyy", "Izz")


def _c(unit: str) -> Any:
    """A required field whose entry in the vehicle file must carry ``unit``."""
    return field(metadata={"unit": unit})


@dataclass(frozen=True)
class VehicleParams:
    """Every parameter of Prestero's REMUS-100 model (Prestero 2001, Tables 2.1-2.6, B.1, B.2).

    Units are given in brackets; each is also the unit the field's file entry must declare.
    """

    W: float = _c("N")
    """Weight [N]."""
    B: float = _c("N")
    """Buoyancy [N] (see :func:`with_ballast`)."""
    g: float = _c("m/s^2")
    """Gravity [m/s^2]; only used for the mass m = W/g."""
    rho: float = _c("kg/m^3")
    """Water density [kg/m^3] (documentation: the coefficients are dimensional)."""
    L: float = _c("m")
    """Hull length [m]."""
    d: float = _c("m")
    """Hull diameter [m]."""
    Ixx: float = _c("kg m^2")
    """Roll moment of inertia about the CB [kg m^2]."""
    Iyy: float = _c("kg m^2")
    """Pitch moment of inertia about the CB [kg m^2]."""
    Izz: float = _c("kg m^2")
    """Yaw moment of inertia about the CB [kg m^2]."""
    xg: float = _c("m")
    """CG x relative to the CB (body origin) [m]."""
    yg: float = _c("m")
    """CG y relative to the CB [m]."""
    zg: float = _c("m")
    """CG z relative to the CB [m], positive down (CG below CB)."""
    xb: float = _c("m")
    """CB x relative to the body origin [m] (0: the origin is the CB)."""
    yb: float = _c("m")
    """CB y relative to the body origin [m]."""
    zb: float = _c("m")
    """CB z relative to the body origin [m]."""
    fin_area: float = _c("m^2")
    """Planform area of one fin [m^2]."""
    x_fin: float = _c("m")
    """Fin post x relative to the CB [m] (negative: aft)."""
    cL_alpha: float = _c("1/rad")
    """Fin lift slope [1/rad]."""
    fin_limit_thesis: float = _c("rad")
    """The thesis's maximum fin angle [rad] (13.6 deg; the simulator uses its own fin_limit)."""
    X_prop: float = _c("N")
    """Propeller thrust at 1500 rpm [N]."""
    K_prop: float = _c("N m")
    """Propeller torque at 1500 rpm [N m] (negative: rolls to port)."""
    Xuu: float = _c("kg/m")
    """Axial drag X_u|u| [kg/m]."""
    Xud: float = _c("kg")
    """Added mass X_udot [kg]."""
    Xwq: float = _c("kg/rad")
    """Added-mass cross term X_wq [kg/rad]."""
    Xqq: float = _c("kg m/rad^2")
    """Added-mass cross term X_qq [kg m/rad^2]."""
    Xvr: float = _c("kg/rad")
    """Added-mass cross term X_vr [kg/rad]."""
    Xrr: float = _c("kg m/rad^2")
    """Added-mass cross term X_rr [kg m/rad^2]."""
    Yvv: float = _c("kg/m")
    """Crossflow drag Y_v|v| [kg/m]."""
    Yrr: float = _c("kg m/rad^2")
    """Crossflow drag Y_r|r| [kg m/rad^2]."""
    Yuv: float = _c("kg/m")
    """Body lift Y_uv [kg/m]."""
    Yvd: float = _c("kg")
    """Added mass Y_vdot [kg]."""
    Yrd: float = _c("kg m/rad")
    """Added mass Y_rdot [kg m/rad]."""
    Yur: float = _c("kg/rad")
    """Added mass and fin lift Y_ur [kg/rad]."""
    Ywp: float = _c("kg/rad")
    """Added-mass cross term Y_wp [kg/rad]."""
    Ypq: float = _c("kg m/rad^2")
    """Added-mass cross term Y_pq [kg m/rad^2]."""
    Yuudr: float = _c("kg/(m rad)")
    """Rudder lift Y_uu delta_r [kg/(m rad)]."""
    Zww: float = _c("kg/m")
    """Crossflow drag Z_w|w| [kg/m]."""
    Zqq: float = _c("kg m/rad^2")
    """Crossflow drag Z_q|q| [kg m/rad^2]."""
    Zuw: float = _c("kg/m")
    """Body lift Z_uw [kg/m]."""
    Zwd: float = _c("kg")
    """Added mass Z_wdot [kg]."""
    Zqd: float = _c("kg m/rad")
    """Added mass Z_qdot [kg m/rad]."""
    Zuq: float = _c("kg/rad")
    """Added mass and fin lift Z_uq [kg/rad]."""
    Zvp: float = _c("kg/rad")
    """Added-mass cross term Z_vp [kg/rad]."""
    Zrp: float = _c("kg m/rad^2")
    """Added-mass cross term Z_rp [kg m/rad^2]."""
    Zuuds: float = _c("kg/(m rad)")
    """Stern-plane lift Z_uu delta_s [kg/(m rad)]."""
    Kpp: float = _c("kg m^2/rad^2")
    """Roll drag K_p|p| [kg m^2/rad^2]."""
    Kpd: float = _c("kg m^2/rad")
    """Added mass K_pdot [kg m^2/rad]."""
    Mww: float = _c("kg")
    """Crossflow drag M_w|w| [kg]."""
    Mqq: float = _c("kg m^2/rad^2")
    """Crossflow drag M_q|q| [kg m^2/rad^2]."""
    Muw: float = _c("kg")
    """Munk moment and lift M_uw [kg]."""
    Mwd: float = _c("kg m")
    """Added mass M_wdot [kg m]."""
    Mqd: float = _c("kg m^2/rad")
    """Added mass M_qdot [kg m^2/rad]."""
    Muq: float = _c("kg m/rad")
    """Added mass and fin lift M_uq [kg m/rad]."""
    Mvp: float = _c("kg m/rad")
    """Added-mass cross term M_vp [kg m/rad]."""
    Mrp: float = _c("kg m^2/rad^2")
    """Added-mass cross term M_rp [kg m^2/rad^2]."""
    Muuds: float = _c("kg/rad")
    """Stern-plane moment M_uu delta_s [kg/rad]."""
    Nvv: float = _c("kg")
    """Crossflow drag N_v|v| [kg]."""
    Nrr: float = _c("kg m^2/rad^2")
    """Crossflow drag N_r|r| [kg m^2/rad^2]."""
    Nuv: float = _c("kg")
    """Munk moment and lift N_uv [kg]."""
    Nvd: float = _c("kg m")
    """Added mass N_vdot [kg m]."""
    Nrd: float = _c("kg m^2/rad")
    """Added mass N_rdot [kg m^2/rad]."""
    Nur: float = _c("kg m/rad")
    """Added mass and fin lift N_ur [kg m/rad]."""
    Nwp: float = _c("kg m/rad")
    """Added-mass cross term N_wp [kg m/rad]."""
    Npq: float = _c("kg m^2/rad^2")
    """Added-mass cross term N_pq [kg m^2/rad^2]."""
    Nuudr: float = _c("kg/rad")
    """Rudder moment N_uu delta_r [kg/rad]."""

    @property
    def m(self) -> float:
        """Mass m = W/g [kg]."""
        return self.W / self.g


def field_units() -> dict[str, str]:
    """The unit every :class:`VehicleParams` field declares, by field name."""
    return {f.name: f.metadata["unit"] for f in dataclasses.fields(VehicleParams)}


def load_vehicle(path: str | Path | None = None) -> VehicleParams:
    """Load and validate a vehicle coefficient file.

    Args:
        path: A YAML file in the format of the packaged file; ``None`` loads the packaged
            ``auv_sim_node/data/remus100_prestero.yaml``.

    Raises:
        VehicleFileError: The file is missing or unreadable, is not valid YAML, lacks a field, has
            an unknown key, a wrong unit, malformed bounds, or a non-finite, out-of-bounds or
            non-positive (where required) value; the message names the file and the key.
    """
    if path is None:
        where = f"{PACKAGED_FILE} (packaged)"
        resource = resources.files("auv_sim_node").joinpath("data", PACKAGED_FILE)
        try:
            text = resource.read_text(encoding="utf-8")
        except OSError as err:
            raise VehicleFileError(f"{where}: cannot read: {err}") from err
    else:
        where = str(path)
        file = Path(path)
        if file.is_dir():
            raise VehicleFileError(f"{where}: is a directory, expected a vehicle YAML file")
        if not file.is_file():
            raise VehicleFileError(f"{where}: no such vehicle file")
        try:
            text = file.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as err:
            raise VehicleFileError(f"{where}: cannot read: {err}") from err
    return parse_vehicle(text, where=where)


@functools.cache
def packaged_bounds() -> dict[str, tuple[float, float]]:
    """The physical ``[lo, hi]`` of every entry of the packaged vehicle file, by key: what an
    entry of another vehicle file is checked against when it gives no ``bounds`` of its own."""
    resource = resources.files("auv_sim_node").joinpath("data", PACKAGED_FILE)
    where = f"{PACKAGED_FILE} (packaged)"
    data = parse_yaml(resource.read_text(encoding="utf-8"), where=where)
    return {name: _bounds(entry["bounds"], name, where) for name, entry in data.items()}


def parse_vehicle(text: str, *, where: str = "<string>") -> VehicleParams:
    """Parse the YAML text of a vehicle file (see :func:`load_vehicle`); ``where`` names it.

    Every value is checked against bounds: the entry's own ``bounds: [lo, hi]``, else the
    packaged file's bounds of that key (:func:`packaged_bounds`), so a file that drops its
    bounds is not a file without checks."""
    try:
        data = parse_yaml(text, where=where)
    except YamlFileError as err:
        raise VehicleFileError(str(err)) from err
    if not isinstance(data, dict):
        raise VehicleFileError(
            f"{where}: expected a mapping of coefficient entries, got {type(data).__name__}"
        )
    units = field_units()
    missing = [name for name in units if name not in data]
    if missing:
        raise VehicleFileError(f"{where}: missing key(s) {', '.join(map(repr, missing))}")
    unknown = sorted(str(key) for key in data if key not in units)
    if unknown:
        raise VehicleFileError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}")
    values = {name: _entry_value(data[name], name, unit, where) for name, unit in units.items()}
    for name in _POSITIVE:
        if values[name] <= 0.0:
            raise VehicleFileError(f"{where}: {name!r} = {values[name]!r} must be positive")
    for name in (n for n in units if "bounds" not in data[n]):
        lo, hi = packaged_bounds()[name]
        if not lo <= values[name] <= hi:
            raise VehicleFileError(
                f"{where}: {name!r} value {values[name]!r} is outside the packaged file's bounds "
                f"[{lo!r}, {hi!r}] (this file gives none for it)"
            )
    return VehicleParams(**values)


def _entry_value(entry: Any, name: str, unit: str, where: str) -> float:
    """The checked value of one ``{value, unit, source, note}`` entry."""
    if not isinstance(entry, dict):
        raise VehicleFileError(
            f"{where}: {name!r} must be a mapping with value, unit and source, got {entry!r}"
        )
    extra = sorted(str(k) for k in entry if k not in _ENTRY_KEYS)
    if extra:
        raise VehicleFileError(f"{where}: {name!r} has unknown field(s) {', '.join(extra)}")
    for key in ("value", "unit", "source"):
        if key not in entry:
            raise VehicleFileError(f"{where}: {name!r} has no {key!r}")
    if entry["unit"] != unit:
        raise VehicleFileError(f"{where}: {name!r} has unit {entry['unit']!r}, expected {unit!r}")
    value = entry["value"]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise VehicleFileError(f"{where}: {name!r} value {value!r} is not a number")
    if not math.isfinite(value):
        raise VehicleFileError(f"{where}: {name!r} value {value!r} is not a finite number")
    if "bounds" in entry:
        lo, hi = _bounds(entry["bounds"], name, where)
        if not lo <= value <= hi:
            raise VehicleFileError(
                f"{where}: {name!r} value {value!r} is outside its bounds [{lo!r}, {hi!r}]"
            )
    return float(value)


def _bounds(bounds: Any, name: str, where: str) -> tuple[float, float]:
    """The ``[lo, hi]`` of an entry: two finite numbers, ``lo <= hi``."""
    if (
        not isinstance(bounds, list)
        or len(bounds) != 2
        or any(isinstance(b, bool) or not isinstance(b, int | float) for b in bounds)
        or not all(math.isfinite(b) for b in bounds)
        or bounds[0] > bounds[1]
    ):
        raise VehicleFileError(
            f"{where}: {name!r} bounds {bounds!r} must be [lo, hi], two finite numbers, lo <= hi"
        )
    return float(bounds[0]), float(bounds[1])


def with_ballast(params: VehicleParams, mode: str) -> VehicleParams:
    """The vehicle with the chosen ballast (the simulator's one caller:
    :class:`auv_sim_node.plant.ConfiguredVehicle`).

    Args:
        params: Loaded parameters.
        mode: ``"neutral"``: B := W (neutrally buoyant; X_prop = 3.86 N then cruises at
            sqrt(X_prop/-X_u|u|) = 1.5436 m/s, Prestero Table 8.1); ``"thesis"``: B unchanged,
            i.e. as in the file (306 N, 7 N positive, Prestero Table 2.3).

    Raises:
        ConfigError: ``mode`` is not one of :data:`BALLAST_MODES`.
    """
    if mode == "neutral":
        return dataclasses.replace(params, B=params.W)
    if mode == "thesis":
        return params
    raise ConfigError(f"ballast = {mode!r} is not one of: {', '.join(BALLAST_MODES)}")
