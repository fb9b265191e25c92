"""Linear analysis of Prestero's REMUS-100 at the cruise trim and of the controllers on it (pure).

Plant. :func:`cruise_model` linearises the 12-state model (``auv_sim_node.trim.linearize``,
NED state (x, y, z, phi, theta, psi, u, v, w, p, q, r), inputs (rudder, stern)) at the
straight-and-level trim with W = B and X_prop = 3.86 N (the ``PhysicsConfig`` defaults:
u = 1.5436 m/s, roll -5.3 deg from K_prop). The longitudinal block (w, q, z, theta; stern plane)
and the lateral block (v, r, psi, p, phi; rudder) are ``auv_sim_node.trim.subsystem``: exact for
phi = 0, approximate at the trim's -5.3 deg of roll; :func:`cruise_model` with
``decoupled=True`` removes K_prop so the trim has phi = 0 and the blocks are exact (used as a
cross-check). Transfer functions are in zero-pole-gain form, zeros as the invariant zeros of the
Rosenbrock pencil (robust where ``ss2zpk`` warns of bad conditioning), gain = the first non-zero
Markov parameter.

Controllers. Each core of ``auv_control_node`` is a linear filter of the error followed by a
saturation (for the paper's depth gains the fin clip at 13.8 deg acts long before the fuzzy
universe ends), so its small-signal model is exact inside the unsaturated region:

* SIFOFLC: u = r s0 k_d (D^alpha e + lam e) / sqrt(1 + lam^2), s0 = slope of the SIFLC map at
  d_n = 0 (1 for the default breakpoints and singletons); D^alpha the Oustaloup filter discretised
  with the first-order hold exactly as :class:`auv_control_node.oustaloup.OustaloupFilter` does;
* T-S FLC: u = r s0 (k_e e + k_edot e_dot), e_dot the backward difference (in the central region
  |k_e e + k_edot e_dot| <= 1/3 the T-S output equals the SIFLC of the sum exactly);
* FOPID: u = kp e + ki D^-lambda e + kd D^mu e with the same filters.

Closed loops are built in discrete time at the control period h with the plant discretised by a
zero-order hold (the mission's tick order: measure at t_k, command held over [t_k, t_k+1], no
extra delay), so "stable" means spectral radius < 1. Continuous versions (controller = the
continuous Oustaloup filter) show what the paper's continuous (Simulink) design would give.

Sign conventions are those of :mod:`auv_control_node.tracking`: e = ref - measurement; direct depth
delta_s = -u; rudder delta_r = -u; cascade theta_cmd = +u_outer, delta_s = +u_inner. Units: rad,
m, s; frequencies in rad/s.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_control_node.fuzzy import Partition, siflc
from auv_control_node.oustaloup import operator_modal
from auv_control_node.registry import LinearTerm, linear_terms, make_config
from auv_control_node.sifoflc import SifoflcConfig
from auv_control_node.tracking import (
    PITCH_CMD_SIGN,
    RUDDER_SIGN,
    STERN_SIGN_CASCADE,
    STERN_SIGN_DIRECT,
)
from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.simulator import PhysicsConfig, VehicleSimulator
from auv_sim_node.trim import TrimPoint, linearize, subsystem, trim_level
from auv_sim_node.vehicle import VehicleParams, load_vehicle

LON_DEPTH = np.array([[0.0, 0.0, 1.0, 0.0]])
"""Output row of the depth z in the longitudinal state (w, q, z, theta)."""
LON_PITCH = np.array([[0.0, 0.0, 0.0, 1.0]])
"""Output row of the pitch theta in the longitudinal state."""
LAT_YAW = np.array([[0.0, 0.0, 1.0, 0.0, 0.0]])
"""Output row of the yaw psi in the lateral state (v, r, psi, p, phi)."""

_ZERO_TOL = 1e-7


# -- plant -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CruiseModel:
    """The linearisation at the cruise trim and its two planes."""

    vehicle: VehicleParams
    cfg: PhysicsConfig
    trim: TrimPoint
    a: np.ndarray
    """12 x 12 state matrix [1/s]."""
    b: np.ndarray
    """12 x 2 input matrix (rudder, stern) [state units/(rad s)]."""
    a_lon: np.ndarray
    """4 x 4 block (w, q, z, theta)."""
    b_lon: np.ndarray
    """4 x 1 stern-plane column."""
    a_lat: np.ndarray
    """5 x 5 block (v, r, psi, p, phi)."""
    b_lat: np.ndarray
    """5 x 1 rudder column."""

    @property
    def speed(self) -> float:
        """Trim surge speed U [m/s]."""
        return float(self.trim.u)


def cruise_model(
    vehicle: VehicleParams | None = None,
    cfg: PhysicsConfig | None = None,
    *,
    decoupled: bool = False,
) -> CruiseModel:
    """Linearise at the straight-and-level cruise trim.

    Args:
        vehicle: Vehicle parameters (default: the packaged Prestero file).
        cfg: Physics configuration (default ``PhysicsConfig()``: W = B).
        decoupled: Set K_prop = 0 so the trim has phi = 0 and the plane blocks are exact.
    """
    vehicle = vehicle if vehicle is not None else load_vehicle()
    cfg = cfg if cfg is not None else PhysicsConfig()
    if decoupled:
        vehicle = dataclasses.replace(vehicle, K_prop=0.0)
    trim = trim_level(vehicle, cfg)
    a, b = linearize(vehicle, cfg, trim.state, (trim.rudder, trim.stern))
    a_lon, b_lon = subsystem(a, b, "longitudinal")
    a_lat, b_lat = subsystem(a, b, "lateral")
    return CruiseModel(vehicle, cfg, trim, a, b, a_lon, b_lon, a_lat, b_lat)


@dataclass(frozen=True)
class TransferFunction:
    """SISO G(s) = gain * prod(s - zeros) / prod(s - poles) (s-plane, rad/s)."""

    zeros: np.ndarray
    poles: np.ndarray
    gain: float
    """High-frequency gain (the leading numerator coefficient over a monic denominator)."""

    def __call__(self, s: complex | np.ndarray) -> complex | np.ndarray:
        """Value at the complex frequency ``s``."""
        s = np.asarray(s, dtype=complex)
        num = np.prod([s - z for z in self.zeros], axis=0) if len(self.zeros) else 1.0
        den = np.prod([s - p for p in self.poles], axis=0) if len(self.poles) else 1.0
        return self.gain * num / den

    @property
    def rhp_zeros(self) -> np.ndarray:
        """Zeros with Re > 0 (non-minimum phase), sorted."""
        return np.sort_complex(self.zeros[self.zeros.real > _ZERO_TOL])

    @property
    def rhp_poles(self) -> np.ndarray:
        """Poles with Re > 0 (unstable), sorted."""
        return np.sort_complex(self.poles[self.poles.real > _ZERO_TOL])

    def minimal(self, tol: float = 1e-6) -> TransferFunction:
        """Cancel zero-pole pairs closer than ``tol`` [rad/s] (e.g. the z integrator in theta)."""
        zeros, poles = list(self.zeros), list(self.poles)
        for z in list(zeros):
            dist = [abs(z - p) for p in poles]
            if dist and min(dist) < tol:
                poles.pop(int(np.argmin(dist)))
                zeros.remove(z)
        return TransferFunction(np.array(zeros), np.array(poles), self.gain)

    def low_frequency_sign(self) -> float:
        """Sign of G(s) s^k as s -> 0+ (k = number of poles at the origin) [-]."""
        s = 1e-9
        val = self(s) * s ** int(np.sum(np.abs(self.poles) < 1e-9))
        return float(np.sign(np.real(val)))


def invariant_zeros(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: float = 0.0) -> np.ndarray:
    """Finite invariant zeros of (A, b, c, d): generalised eigenvalues of the Rosenbrock pencil."""
    n = a.shape[0]
    m = np.block([[a, b], [c, np.array([[d]])]])
    e = np.zeros_like(m)
    e[:n, :n] = np.eye(n)
    vals = sla.eigvals(m, e)
    finite = vals[np.isfinite(vals) & (np.abs(vals) < 1e8)]
    return np.sort_complex(np.real_if_close(finite, tol=1e6).astype(complex))


def siso(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: float = 0.0) -> TransferFunction:
    """Zero-pole-gain form of a SISO state-space model."""
    zeros = invariant_zeros(a, b, c, d)
    poles = np.sort_complex(np.linalg.eigvals(a).astype(complex))
    rel = len(poles) - len(zeros)
    if d != 0.0 and rel == 0:
        gain = d
    else:
        gain = float((c @ np.linalg.matrix_power(a, rel - 1) @ b).item())
    return TransferFunction(zeros, poles, gain)


def stern_to_depth(model: CruiseModel) -> TransferFunction:
    """z / delta_s [m/rad] of the longitudinal block."""
    return siso(model.a_lon, model.b_lon, LON_DEPTH)


def stern_to_pitch(model: CruiseModel) -> TransferFunction:
    """theta / delta_s [rad/rad] of the longitudinal block (the z integrator cancels)."""
    return siso(model.a_lon, model.b_lon, LON_PITCH)


def rudder_to_yaw(model: CruiseModel) -> TransferFunction:
    """psi / delta_r [rad/rad] of the lateral block."""
    return siso(model.a_lat, model.b_lat, LAT_YAW)


def full_stern_to_depth_zeros(model: CruiseModel) -> np.ndarray:
    """Invariant zeros of z / delta_s in the coupled 12-state model (rudder held, all couplings).

    The position states x, y and the yaw psi do not act back on the dynamics (no current), so they
    are removed first; what remains is (z, phi, theta, u, v, w, p, q, r).
    """
    keep = [STATE_INDEX[k] for k in ("z", "phi", "theta", "u", "v", "w", "p", "q", "r")]
    a = model.a[np.ix_(keep, keep)]
    b = model.b[keep, 1:2]
    c = np.zeros((1, len(keep)))
    c[0, 0] = 1.0
    return invariant_zeros(a, b, c)


def plane_eigenvalues(model: CruiseModel) -> dict[str, np.ndarray]:
    """Open-loop eigenvalues [1/s]: ``longitudinal``, ``lateral`` and ``full`` (12 states)."""
    return {
        "longitudinal": np.sort_complex(np.linalg.eigvals(model.a_lon)),
        "lateral": np.sort_complex(np.linalg.eigvals(model.a_lat)),
        "full": np.sort_complex(np.linalg.eigvals(model.a)),
    }


@dataclass(frozen=True)
class ZeroAnatomy:
    """Why z / delta_s is non-minimum phase: the two paths from the stern plane to depth."""

    heave_accel: float
    """d w_dot / d delta_s at t = 0+ [m/(s^2 rad)] (direct fin lift; < 0 = upward)."""
    pitch_accel: float
    """d q_dot / d delta_s at t = 0+ [1/s^2] (fin moment; < 0 = nose down)."""
    lever_arm: float
    """M_uuds / Z_uuds: where the fin force acts, relative to the CB [m] (< 0 = aft)."""
    numerator: np.ndarray
    """Numerator of z / delta_s over a monic denominator, highest power first [m/(rad s^k)]."""
    zero: float
    """The real right-half-plane zero [rad/s]."""
    initial_rise: float
    """Nonlinear check: the least depth change after a +2 deg stern step from trim [m] (< 0)."""
    crossing_time: float
    """Nonlinear check: time at which the depth change returns to 0 and turns deeper [s]."""


def zero_anatomy(model: CruiseModel, step_deg: float = 2.0) -> ZeroAnatomy:
    """The two paths of the stern plane, the z / delta_s numerator and a nonlinear step check.

    The step check runs the nonlinear simulator from the trim with the stern plane stepped by
    ``step_deg`` (rudder at trim) for 3 s (the plant is open-loop unstable, so no longer).
    """
    tf = stern_to_depth(model)
    num = np.real(np.poly(tf.zeros)) * tf.gain
    rhp = tf.rhp_zeros
    veh = model.vehicle
    cfg = dataclasses.replace(model.cfg, initial="cruise_trimmed", fin_limit=FIN_LIMIT_DEFAULT)
    sim = VehicleSimulator(veh, cfg)
    z0 = sim.state[2]
    dz, t_cross = [], math.nan
    step = math.radians(step_deg)
    for k in range(300):
        sim.advance(cfg.dt, model.trim.rudder, model.trim.stern + step)
        dz.append(sim.state[2] - z0)
        if k > 0 and math.isnan(t_cross) and dz[-2] < 0.0 <= dz[-1]:
            t_cross = (k + 1) * cfg.dt
    return ZeroAnatomy(
        heave_accel=float(model.b_lon[0, 0]),
        pitch_accel=float(model.b_lon[1, 0]),
        lever_arm=veh.Muuds / veh.Zuuds,
        numerator=num,
        zero=float(rhp[0].real) if len(rhp) else math.nan,
        initial_rise=float(min(dz)),
        crossing_time=t_cross,
    )


def munk_check(vehicle: VehicleParams | None = None) -> dict[str, np.ndarray]:
    """Plane eigenvalues with the Munk moment removed from M_uw and N_uv.

    Prestero's M_uw = +24.0 kg is M_uwa (Munk, +34.6) + body lift (-4.47) + fin lift (-6.15), and
    N_uv = -24.0 kg likewise; subtracting the Munk parts (+-34.6) shows whether they cause the
    instabilities. Returns ``{"longitudinal": ..., "lateral": ...}`` eigenvalues [1/s].
    """
    vehicle = vehicle if vehicle is not None else load_vehicle()
    no_munk = dataclasses.replace(vehicle, Muw=vehicle.Muw - 34.6, Nuv=vehicle.Nuv + 34.6)
    eig = plane_eigenvalues(cruise_model(no_munk))
    return {"longitudinal": eig["longitudinal"], "lateral": eig["lateral"]}


# -- controllers (linear, discrete as the cores run them) -----------------------------------------
@dataclass(frozen=True)
class StateSpace:
    """u = C xi + D e, xi+ = A xi + B e (discrete, period ``h``) or xi' = A xi + B e (h = None)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: float
    h: float | None

    def scaled(self, k: float, add_d: float = 0.0) -> StateSpace:
        """k * self + add_d (a static gain added to the feedthrough)."""
        return StateSpace(self.a, self.b, k * self.c, k * self.d + add_d, self.h)

    def plus(self, other: StateSpace) -> StateSpace:
        """Parallel sum of two controllers with the same period."""
        if self.h != other.h:
            raise ValueError("periods differ")
        a = sla.block_diag(self.a, other.a)
        return StateSpace(
            a, np.vstack([self.b, other.b]), np.hstack([self.c, other.c]), self.d + other.d, self.h
        )

    def response(self, w: np.ndarray) -> np.ndarray:
        """Frequency response at angular frequencies ``w`` [rad/s]."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        n = self.a.shape[0]
        out = np.empty(w.shape, dtype=complex)
        for i, wi in enumerate(w):
            s = np.exp(1j * wi * self.h) if self.h else 1j * wi
            if n:
                x = np.linalg.solve(s * np.eye(n) - self.a, self.b)
                out[i] = (self.c @ x).item() + self.d
            else:
                out[i] = self.d
        return out


def static_gain(k: float, h: float | None) -> StateSpace:
    """u = k e."""
    return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), float(k), h)


def _foh(rate: float, h: float) -> tuple[float, float, float]:
    """(phi, g0, g1) of x+ = phi x + g0 e[n] + g1 e[n+1] for x' = -rate x + e, e linear on h."""
    x = rate * h
    if x < 1e-4:
        return math.exp(-x), h * (0.5 - x / 3.0), h * (0.5 - x / 6.0)
    phi, om = math.exp(-x), -math.expm1(-x)
    return phi, h * (om - x * phi) / (x * x), h * (x - om) / (x * x)


def oustaloup_ss(
    alpha: float,
    h: float | None,
    *,
    n: int = 4,
    wb: float = 1e-3,
    wh: float = 1e3,
    int_order: int = 0,
) -> StateSpace:
    """The Oustaloup operator of order ``alpha`` (direct form, or exact integrator for m = -1).

    Discrete (``h`` given): the first-order-hold modal update of ``OustaloupFilter`` rewritten with
    xi[n] = x[n] - g1 e[n] so that u[n] = C xi[n] + D e[n] (A = diag(phi), B = phi g1 + g0,
    C = c, D = K + c . g1). Continuous (``h = None``): xi' = -w xi + e, u = c . xi + K e.
    """
    if int_order not in (0, -1):
        raise ValueError("only the direct form (0) and the exact integrator (-1) are modelled")
    _, modal = operator_modal(alpha, n=n, wb=wb, wh=wh, int_order=int_order)
    rates = np.array(modal.rates, dtype=float)
    c = np.array(modal.residues, dtype=float)[None, :]
    if h is None:
        return StateSpace(np.diag(-rates), np.ones((len(rates), 1)), c, modal.feedthrough, None)
    coef = np.array([_foh(w, h) for w in rates])
    phi, g0, g1 = coef[:, 0], coef[:, 1], coef[:, 2]
    a = np.diag(phi)
    b = (phi * g1 + g0)[:, None]
    return StateSpace(a, b, c, float(modal.feedthrough + (c @ g1).item()), h)


def backward_difference(h: float) -> StateSpace:
    """e_dot[n] = (e[n] - e[n-1]) / h (state: e[n-1])."""
    return StateSpace(np.zeros((1, 1)), np.ones((1, 1)), np.array([[-1.0 / h]]), 1.0 / h, h)


def siflc_slope(breakpoints: Sequence[float], singletons: Sequence[float], end_sets: str) -> float:
    """Slope du0/dd_n of the single-input map at d_n = 0 (central difference) [-]."""
    part = Partition(tuple(breakpoints), end_sets)
    eps = 1e-6
    return (siflc(eps, part, singletons) - siflc(-eps, part, singletons)) / (2.0 * eps)


def controller_ss(type_name: str, params: Any, h: float | None) -> StateSpace:
    """Small-signal model of one controller core (output u before the node's fin sign).

    The core's registry entry gives the model as parallel branches
    (:func:`auv_control_node.registry.linear_terms`); each becomes a state-space block here.

    Args:
        type_name: A registered controller type.
        params: A parameter mapping or config of that type.
        h: Control period [s]; ``None`` for the continuous-time controller (a backward
            difference, as in the T-S FLC, is not realisable then, so such types require ``h``).

    Raises:
        ValueError: no continuous-time model (``h`` None with a difference branch), or a
            configuration the registry cannot linearize.
    """
    dynamic, gain = None, 0.0
    for term in linear_terms(type_name, params):
        if term.kind == "gain":
            gain += term.gain
            continue
        block = _term_ss(type_name, term, h).scaled(term.gain)
        dynamic = block if dynamic is None else dynamic.plus(block)
    if dynamic is None:
        return static_gain(gain, h)
    return dynamic.scaled(1.0, add_d=gain)


def has_continuous_model(type_name: str, params: Any) -> bool:
    """Whether :func:`controller_ss` has a continuous-time model (``h = None``) of the core."""
    return all(t.kind != "difference" for t in linear_terms(type_name, params))


def _term_ss(type_name: str, term: LinearTerm, h: float | None) -> StateSpace:
    if term.kind == "fractional":
        n, wb, wh = term.band
        return oustaloup_ss(term.order, h, n=n, wb=wb, wh=wh, int_order=term.int_order)
    if term.kind == "difference":
        if h is None:
            raise ValueError(
                f"{type_name} uses a backward difference: give the period h (no continuous model)"
            )
        return backward_difference(h)
    raise ValueError(f"{type_name}: unknown linear branch kind {term.kind!r}")


def pd_ss(kp: float, kd: float, h: float) -> StateSpace:
    """u = kp e + kd (e[n] - e[n-1]) / h."""
    return backward_difference(h).scaled(kd, add_d=kp)


# -- closed loops ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Plant:
    """A plane of the linear model: (A, B) and output rows, discrete (ZOH at h) or continuous."""

    a: np.ndarray
    b: np.ndarray
    outputs: dict[str, np.ndarray]
    h: float | None

    def tf_response(self, out: str, w: np.ndarray) -> np.ndarray:
        """Frequency response from the fin to ``out`` at ``w`` [rad/s]."""
        n = self.a.shape[0]
        res = np.empty(len(w), dtype=complex)
        for i, wi in enumerate(w):
            s = np.exp(1j * wi * self.h) if self.h else 1j * wi
            res[i] = (self.outputs[out] @ np.linalg.solve(s * np.eye(n) - self.a, self.b)).item()
        return res


def longitudinal_plant(model: CruiseModel, h: float | None) -> Plant:
    """Stern plane -> (z, theta), ZOH-discretised at ``h`` (continuous for ``None``)."""
    return _plant(model.a_lon, model.b_lon, {"z": LON_DEPTH, "theta": LON_PITCH}, h)


def lateral_plant(model: CruiseModel, h: float | None) -> Plant:
    """Rudder -> psi, ZOH-discretised at ``h`` (continuous for ``None``)."""
    return _plant(model.a_lat, model.b_lat, {"psi": LAT_YAW}, h)


def _plant(a: np.ndarray, b: np.ndarray, outputs: dict[str, np.ndarray], h: float | None) -> Plant:
    if h is None:
        return Plant(a, b, outputs, None)
    n = a.shape[0]
    m = sla.expm(np.block([[a, b], [np.zeros((1, n + 1))]]) * h)
    return Plant(m[:n, :n], m[:n, n:], outputs, h)


def single_loop(plant: Plant, out: str, ctrl: StateSpace, fin_sign: float) -> np.ndarray:
    """Closed-loop matrix of e = -y_out (regulation), fin = fin_sign * u."""
    c = plant.outputs[out]
    a, b = plant.a, plant.b
    top = np.hstack([a - fin_sign * ctrl.d * b @ c, fin_sign * b @ ctrl.c])
    bottom = np.hstack([-ctrl.b @ c, ctrl.a])
    return np.vstack([top, bottom])


def cascade_loop(plant: Plant, outer: StateSpace, inner: StateSpace) -> np.ndarray:
    """Closed-loop matrix of the cascade: e_z = -z, theta_cmd = +u_o, e_th = theta_cmd - theta,
    delta_s = +u_i (signs of :mod:`auv_control_node.tracking`)."""
    cz, ct = plant.outputs["z"], plant.outputs["theta"]
    so, si = PITCH_CMD_SIGN, STERN_SIGN_CASCADE
    no, ni = outer.a.shape[0], inner.a.shape[0]
    # theta_cmd = so (Co xo - Do cz x); e_th = theta_cmd - ct x = Ex x + Eo xo
    ex = -so * outer.d * cz - ct
    eo = so * outer.c
    # delta_s = si (Ci xi + Di e_th)
    kx, ko, ki = si * inner.d * ex, si * inner.d * eo, si * inner.c
    b = plant.b
    rows = [
        np.hstack([plant.a + b @ kx, b @ ko, b @ ki]),
        np.hstack([-outer.b @ cz, outer.a, np.zeros((no, ni))]),
        np.hstack([inner.b @ ex, inner.b @ eo, inner.a]),
    ]
    return np.vstack(rows)


def stability_measure(acl: np.ndarray, h: float | None) -> float:
    """Spectral radius (discrete, stable < 1) or largest real part [1/s] (continuous, < 0)."""
    eig = np.linalg.eigvals(acl)
    return float(np.max(np.abs(eig))) if h else float(np.max(eig.real))


def direct_depth_measure(model: CruiseModel, ctrl: StateSpace) -> float:
    """Stability measure of the paper's direct structure (depth error -> stern, delta_s = -u)."""
    plant = longitudinal_plant(model, ctrl.h)
    return stability_measure(single_loop(plant, "z", ctrl, STERN_SIGN_DIRECT), ctrl.h)


def heading_measure(model: CruiseModel, ctrl: StateSpace) -> float:
    """Stability measure of the heading loop (yaw error -> rudder, delta_r = -u)."""
    plant = lateral_plant(model, ctrl.h)
    return stability_measure(single_loop(plant, "psi", ctrl, RUDDER_SIGN), ctrl.h)


def cascade_measure(model: CruiseModel, outer: StateSpace, inner: StateSpace) -> float:
    """Stability measure of the cascade depth structure."""
    plant = longitudinal_plant(model, outer.h)
    return stability_measure(cascade_loop(plant, outer, inner), outer.h)


def scaled_fin(plant: Plant, k: float) -> Plant:
    """The plant with fin effectiveness scaled by ``k`` (B -> k B; e.g. U^2 changes, fin damage)."""
    return Plant(plant.a, k * plant.b, plant.outputs, plant.h)


def fin_loop_response(
    plant: Plant,
    w: np.ndarray,
    *,
    out: str | None = None,
    ctrl: StateSpace | None = None,
    fin_sign: float = 1.0,
    outer: StateSpace | None = None,
    inner: StateSpace | None = None,
) -> np.ndarray:
    """Loop gain L(jw) broken at the fin (1 + L = 0 on the closed loop).

    Single loop (``out``, ``ctrl``, ``fin_sign``): L = fin_sign C P_out. Cascade (``outer``,
    ``inner``): L = s_i C_i (s_o C_o P_z + P_theta) with the signs of the cascade.
    """
    if outer is not None and inner is not None:
        pz, pt = plant.tf_response("z", w), plant.tf_response("theta", w)
        return (
            STERN_SIGN_CASCADE * inner.response(w) * (PITCH_CMD_SIGN * outer.response(w) * pz + pt)
        )
    if out is None or ctrl is None:
        raise ValueError("give out and ctrl (single loop) or outer and inner (cascade)")
    return fin_sign * ctrl.response(w) * plant.tf_response(out, w)


def modulus_margin(loop: np.ndarray) -> float:
    """min |1 + L| over the frequency grid: the radius of the largest disk around -1 that the
    Nyquist curve avoids [-] (meaningful only when the closed loop is stable)."""
    return float(np.min(np.abs(1.0 + loop)))


def frequency_grid(h: float | None, num: int = 3000) -> np.ndarray:
    """Log-spaced frequencies from 1e-3 rad/s to Nyquist (discrete) or 1e3 rad/s [rad/s]."""
    top = math.pi / h if h else 1e3
    w = np.logspace(-3, math.log10(top), num)
    if h:
        w[-1] = math.pi / h * (1.0 - 1e-9)
    return w


def fin_gain_margins(
    closed_loop: Callable[[float], np.ndarray],
    h: float | None,
    *,
    lo: float = 0.02,
    hi: float = 50.0,
    num: int = 121,
) -> tuple[float, float]:
    """Interval [k_min, k_max] of fin-effectiveness factors around 1 keeping the loop stable.

    ``closed_loop(k)`` returns the closed-loop matrix with the fin effectiveness scaled by k.
    Returns ``(nan, nan)`` if the nominal loop (k = 1) is unstable; an end of the scanned range
    [lo, hi] is returned when the loop stays stable up to it.
    """
    limit = 1.0 if h else 0.0
    if stability_measure(closed_loop(1.0), h) >= limit:
        return math.nan, math.nan
    ks = np.geomspace(lo, hi, num)
    stable = [stability_measure(closed_loop(float(k)), h) < limit for k in ks]
    i1 = int(np.searchsorted(ks, 1.0))
    k_min, k_max = lo, hi
    for i in range(i1 - 1, -1, -1):
        if not stable[i]:
            k_min = float(ks[i + 1]) if i + 1 < len(ks) else 1.0
            break
    for i in range(i1, len(ks)):
        if not stable[i]:
            k_max = float(ks[i - 1]) if i > 0 else 1.0
            break
    return min(k_min, 1.0), max(k_max, 1.0)


@dataclass(frozen=True)
class Robustness:
    """Stability and margins of one loop (broken at the fin)."""

    measure: float
    """Spectral radius (discrete) or max Re (continuous) of the nominal closed loop."""
    modulus_margin: float
    """min |1 + L| [-]."""
    gain_low: float
    """Smallest stable fin-effectiveness factor (scan grid resolution 1.1x) [-]."""
    gain_high: float
    """Largest stable fin-effectiveness factor [-]."""

    @property
    def stable(self) -> bool:
        """Whether the nominal loop is stable."""
        return math.isfinite(self.gain_low)


def cascade_robustness(model: CruiseModel, outer: StateSpace, inner: StateSpace) -> Robustness:
    """Stability and margins of the cascade depth loop."""
    plant = longitudinal_plant(model, outer.h)
    loop = fin_loop_response(plant, frequency_grid(outer.h), outer=outer, inner=inner)
    lo, hi = fin_gain_margins(lambda k: cascade_loop(scaled_fin(plant, k), outer, inner), outer.h)
    return Robustness(cascade_measure(model, outer, inner), modulus_margin(loop), lo, hi)


def heading_robustness(model: CruiseModel, ctrl: StateSpace) -> Robustness:
    """Stability and margins of the heading loop."""
    plant = lateral_plant(model, ctrl.h)
    loop = fin_loop_response(
        plant, frequency_grid(ctrl.h), out="psi", ctrl=ctrl, fin_sign=RUDDER_SIGN
    )
    lo, hi = fin_gain_margins(
        lambda k: single_loop(scaled_fin(plant, k), "psi", ctrl, RUDDER_SIGN), ctrl.h
    )
    return Robustness(heading_measure(model, ctrl), modulus_margin(loop), lo, hi)


def direct_robustness(model: CruiseModel, ctrl: StateSpace) -> Robustness:
    """Stability and margins of the direct depth loop."""
    plant = longitudinal_plant(model, ctrl.h)
    loop = fin_loop_response(
        plant, frequency_grid(ctrl.h), out="z", ctrl=ctrl, fin_sign=STERN_SIGN_DIRECT
    )
    lo, hi = fin_gain_margins(
        lambda k: single_loop(scaled_fin(plant, k), "z", ctrl, STERN_SIGN_DIRECT), ctrl.h
    )
    return Robustness(direct_depth_measure(model, ctrl), modulus_margin(loop), lo, hi)


# -- sweeps ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepResult:
    """Best point of a gain sweep and the share of stable points."""

    best: float
    """Smallest stability measure found (spectral radius, or max Re for continuous)."""
    best_point: tuple[float, ...]
    stable_fraction: float
    """Share of the grid with a stable closed loop."""
    n_points: int


def sweep(
    measure: Callable[..., float], grid: Iterable[tuple[float, ...]], h: float | None
) -> SweepResult:
    """Evaluate ``measure(*point)`` over ``grid``; stable = < 1 (discrete) or < 0 (continuous)."""
    limit = 1.0 if h else 0.0
    best, best_pt, n, stable = math.inf, (), 0, 0
    for pt in grid:
        m = measure(*pt)
        n += 1
        stable += m < limit
        if m < best:
            best, best_pt = m, tuple(float(v) for v in pt)
    return SweepResult(best, best_pt, stable / max(n, 1), n)


def signed_log_grid(lo: float, hi: float, num: int, *, zero: bool = True) -> np.ndarray:
    """Values +-logspace(lo, hi, num), plus 0 if ``zero`` (sorted)."""
    mags = np.logspace(lo, hi, num)
    vals = np.concatenate([-mags, mags, [0.0] if zero else []])
    return np.sort(vals)


def direct_pd_sweep(model: CruiseModel, h: float | None, num: int = 41) -> SweepResult:
    """Best depth-error-only PD: delta_s = kp e + kd e_dot (both signs, 1e-3..1e3 rad/m, rad s/m).

    Discrete: e_dot is the backward difference at h. Continuous (h = None): an ideal derivative.
    """
    if h is None:
        plant = longitudinal_plant(model, None)
        c, a, b = plant.outputs["z"], plant.a, plant.b

        def measure(kp: float, kd: float) -> float:
            # delta_s = kp e + kd e_dot, e = -z, e_dot = -z_dot = -(c a x + c b delta_s); c b = 0.
            k = -(kp * c + kd * c @ a)
            return float(np.max(np.linalg.eigvals(a + b @ k).real))

    else:

        def measure(kp: float, kd: float) -> float:
            return direct_depth_measure(model, pd_ss(-kp, -kd, h))  # delta_s = -u

    grid = signed_log_grid(-3, 3, num)
    return sweep(measure, ((kp, kd) for kp in grid for kd in grid), h)


def direct_sifoflc_sweep(
    model: CruiseModel,
    h: float | None,
    alphas: Sequence[float],
    rs: Sequence[float],
    lam: float = 1.0,
) -> SweepResult:
    """Best direct SIFOFLC (small-signal) over ``alphas`` x ``rs`` with switching slope ``lam``."""

    def measure(alpha: float, r: float) -> float:
        cfg = SifoflcConfig(alpha=alpha, r=r, lam=lam)
        return direct_depth_measure(model, controller_ss("sifoflc", cfg, h))

    return sweep(measure, ((a, r) for a in alphas for r in rs), h)


# -- describing function ---------------------------------------------------------------------------
def saturation_df(amplitude: float | np.ndarray, limit: float) -> np.ndarray:
    """Describing function N(A) of a unit-slope saturation at +-limit (1 for A <= limit) [-]."""
    amp = np.asarray(amplitude, dtype=float)
    ratio = np.clip(limit / np.maximum(amp, 1e-300), 0.0, 1.0)
    return np.where(
        ratio >= 1.0, 1.0, (2 / np.pi) * (np.arcsin(ratio) + ratio * np.sqrt(1 - ratio**2))
    )


def invert_saturation_df(n_value: float, limit: float) -> float:
    """Amplitude A with N(A) = n_value (0 < n_value < 1), by bisection [units of ``limit``]."""
    lo, hi = limit, limit
    while saturation_df(hi, limit) > n_value:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if saturation_df(mid, limit) > n_value:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class LimitCycle:
    """A describing-function prediction: L(jw) = -1/N(A) on the negative real axis."""

    omega: float
    """Oscillation frequency [rad/s]."""
    loop_gain: float
    """-L(jw) at the crossing (> 1 for a predicted oscillation) [-]."""
    demand_amplitude: float
    """Amplitude A of the unsaturated fin demand [rad]."""
    fin_amplitude: float
    """Fundamental amplitude of the saturated fin N(A) A [rad]."""
    output_amplitudes: dict[str, float]
    """Fundamental amplitude of each plant output [m or rad]."""
    kind: str
    """``stable`` (attracting: the linear loop is stable with a slightly lower effective gain,
    i.e. a larger amplitude, and unstable with a slightly higher one), ``unstable`` (the reverse:
    a threshold between decay and growth) or ``undetermined`` (both neighbours unstable: another
    mode diverges anyway)."""

    @property
    def period(self) -> float:
        """Oscillation period [s]."""
        return 2.0 * math.pi / self.omega


def limit_cycles(
    plant: Plant,
    out: str,
    ctrl: StateSpace,
    fin_sign: float,
    *,
    limit: float = FIN_LIMIT_DEFAULT,
    w: np.ndarray | None = None,
) -> list[LimitCycle]:
    """Describing-function limit cycles of a single loop with the fin saturation at ``limit``.

    L = fin_sign * C * P_out is the loop gain of 1 + L = 0 (e = -y, fin = fin_sign * sat(u));
    a crossing of the negative real axis with -L > 1 predicts an oscillation of fin-demand
    amplitude A with N(A) = -1/L. For a discrete loop the crossing at the Nyquist frequency is
    an exact period-2 solution (fins alternating +-limit every sample) when -L(-1) > 1.
    """
    if w is None:
        top = math.pi / plant.h if plant.h else 1e3
        w = np.logspace(-3, math.log10(top), 4000)
        if plant.h:
            w[-1] = math.pi / plant.h
    loop = fin_sign * ctrl.response(w) * plant.tf_response(out, w)
    found: list[LimitCycle] = []
    im = loop.imag
    idx = list(np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0])
    if plant.h and abs(im[-1]) < 1e-9 * max(1.0, abs(loop[-1])):
        idx.append(len(w) - 1)
    for i in idx:
        if i == len(w) - 1:
            wc, lc = w[i], loop[i].real
        else:
            f = im[i] / (im[i] - im[i + 1])
            wc = w[i] + f * (w[i + 1] - w[i])
            lc = (loop[i] + f * (loop[i + 1] - loop[i])).real
        if lc >= -1.0:
            continue
        amp = invert_saturation_df(-1.0 / lc, limit)
        fin = float(saturation_df(amp, limit) * amp)
        outs = {k: float(abs(plant.tf_response(k, np.array([wc]))[0]) * fin) for k in plant.outputs}
        bound = 1.0 if plant.h else 0.0
        n_eff = -1.0 / lc
        lower = stability_measure(
            single_loop(plant, out, ctrl.scaled(0.95 * n_eff), fin_sign), plant.h
        )
        higher = stability_measure(
            single_loop(plant, out, ctrl.scaled(1.05 * n_eff), fin_sign), plant.h
        )
        if lower < bound <= higher:
            kind = "stable"
        elif higher < bound <= lower:
            kind = "unstable"
        else:
            kind = "undetermined"
        found.append(LimitCycle(float(wc), float(-lc), amp, fin, outs, kind))
    return found


def sifoflc_distance_at_limit(params: Any, limit: float = FIN_LIMIT_DEFAULT) -> float:
    """Signed distance |d| at which r * u0(d) reaches the fin limit (u0 slope at 0) [m or rad]."""
    cfg = make_config("sifoflc", params, source="sifoflc") if isinstance(params, dict) else params
    slope = siflc_slope(cfg.breakpoints, cfg.singletons, cfg.end_sets)
    return limit / abs(cfg.r * slope * cfg.input_gain)
