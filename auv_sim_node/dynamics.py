"""Prestero's 6-DOF nonlinear REMUS-100 model (paper Sect. 2, Eqs. 1-4; Prestero 2001, Ch. 3, 6).

State (12, in this order): NED position ``x, y, z`` [m] (z = depth, positive down), ZYX Euler angles
``phi, theta, psi`` [rad], body (FSD) velocities ``u, v, w`` [m/s] and rates ``p, q, r`` [rad/s].
The body origin is the centre of buoyancy. Inputs: rudder ``delta_r`` and stern plane ``delta_s``
[rad], already saturated by the caller; constant propeller thrust X_prop [N] and torque K_prop
[N m]; an optional constant, irrotational ocean current ``v_c`` in NED [m/s].

Force sums (the erratum-corrected Eq. 3 with every acceleration term moved into the constant mass
matrix of Eq. 4, general CG offsets xg, yg, zg and CB offsets xb, yb, zb):

* the rigid-body velocity terms and the hydrodynamic terms are evaluated with the velocity
  relative to the water, nu_r = nu - (R^T v_c, 0); the mass matrix multiplies nu_r_dot;
* the kinematics (Eq. 1, 2) use the absolute velocity nu = nu_r + (R^T v_c, 0), and
  nu_dot = nu_r_dot - (omega x R^T v_c, 0), because d(R^T v_c)/dt = -omega x R^T v_c.

Current: for a current constant in NED (irrotational), M_RB nu_dot + C_RB(nu) nu equals
M_RB nu_r_dot + C_RB(nu_r) nu_r exactly (Fossen's property for an irrotational constant ocean
current, Handbook of Marine Craft Hydrodynamics), so writing the whole model in nu_r is not an
approximation of the rigid body. The modelling assumption is the usual one: the
added-mass inertia acts on nu_r_dot (Fossen's M_A nu_r_dot) and Prestero's added-mass cross terms
(Munk moments, X_wq, Y_ur, ...) and drag/lift terms are functions of nu_r, i.e. the current only
shifts the flow the hull sees. :func:`derivatives_numpy` writes the same model the other way round
(rigid body in the absolute nu, added mass on nu_r_dot = nu_dot + (omega x R^T v_c, 0)); a test
checks that both agree. Hydrostatics (Prestero Eq. 4.2/4.3 with the y/x-offset signs corrected,
which multiply zero offsets for REMUS) depend on the attitude only.

:class:`RemusModel` is the fast core (plain floats, hand-expanded, mass matrix inverted once);
:func:`derivatives_numpy` is the straightforward matrix reference used by tests and the benchmark.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from auv_sim_node.vehicle import VehicleParams

STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
"""Names of the 12 state components, in state order."""
STATE_INDEX = {name: i for i, name in enumerate(STATE_NAMES)}
"""Index of each state component by name."""

Derivatives = Callable[[Sequence[float], float, float], tuple[float, ...]]
"""``f(x, delta_r, delta_s) -> x_dot``: the signature of :attr:`RemusModel.derivatives`."""


def _rigid_body_mass(p: VehicleParams) -> np.ndarray:
    m = p.m
    xg, yg, zg = m * p.xg, m * p.yg, m * p.zg
    return np.array(
        [
            [m, 0.0, 0.0, 0.0, zg, -yg],
            [0.0, m, 0.0, -zg, 0.0, xg],
            [0.0, 0.0, m, yg, -xg, 0.0],
            [0.0, -zg, yg, p.Ixx, 0.0, 0.0],
            [zg, 0.0, -xg, 0.0, p.Iyy, 0.0],
            [-yg, xg, 0.0, 0.0, 0.0, p.Izz],
        ]
    )


def _added_mass(p: VehicleParams) -> np.ndarray:
    return -np.array(
        [
            [p.Xud, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, p.Yvd, 0.0, 0.0, 0.0, p.Yrd],
            [0.0, 0.0, p.Zwd, 0.0, p.Zqd, 0.0],
            [0.0, 0.0, 0.0, p.Kpd, 0.0, 0.0],
            [0.0, 0.0, p.Mwd, 0.0, p.Mqd, 0.0],
            [0.0, p.Nvd, 0.0, 0.0, 0.0, p.Nrd],
        ]
    )


def mass_matrix(params: VehicleParams) -> np.ndarray:
    """The constant 6x6 mass matrix M = M_RB + M_A of paper Eq. 4 (Prestero Eq. 6.8) [SI]."""
    return _rigid_body_mass(params) + _added_mass(params)


class RemusModel:
    """The fast model: ``model.derivatives(x, delta_r, delta_s)`` returns a tuple of 12 floats.

    Args:
        params: Vehicle parameters (ballast already applied, see ``plant.ConfiguredVehicle``).
        x_prop: Propeller thrust [N]; ``None`` takes ``params.X_prop``.
        k_prop: Propeller torque [N m]; ``None`` takes ``params.K_prop``.
        current_ned: Constant ocean current in NED [m/s].
    """

    __slots__ = ("current_ned", "derivatives", "k_prop", "mass_inverse", "params", "x_prop")

    def __init__(
        self,
        params: VehicleParams,
        *,
        x_prop: float | None = None,
        k_prop: float | None = None,
        current_ned: Sequence[float] = (0.0, 0.0, 0.0),
    ) -> None:
        self.params = params
        self.x_prop = float(params.X_prop if x_prop is None else x_prop)
        self.k_prop = float(params.K_prop if k_prop is None else k_prop)
        self.current_ned = tuple(float(c) for c in current_ned)
        if len(self.current_ned) != 3:
            raise ValueError(f"current_ned must have 3 components, got {len(self.current_ned)}")
        self.mass_inverse = np.linalg.inv(mass_matrix(params))
        self.derivatives: Derivatives = _make_derivatives(
            params, self.x_prop, self.k_prop, self.current_ned, self.mass_inverse
        )


def _make_derivatives(
    pr: VehicleParams,
    x_prop: float,
    k_prop: float,
    current: tuple[float, ...],
    minv: np.ndarray,
) -> Derivatives:
    """Bind every constant product into a closure; the returned function uses plain floats only."""
    sin, cos, tan = math.sin, math.cos, math.tan
    m = pr.m
    wmb = pr.W - pr.B
    hk = pr.yg * pr.W - pr.yb * pr.B  # K: +hk c(th)c(ph); N: +hk s(th)
    hz = pr.zg * pr.W - pr.zb * pr.B  # K: -hz c(th)s(ph); M: -hz s(th)
    hx = pr.xg * pr.W - pr.xb * pr.B  # M: -hx c(th)c(ph); N: +hx c(th)s(ph)
    mxg, myg, mzg = m * pr.xg, m * pr.yg, m * pr.zg
    Xuu, Xwq, Xqq, Xvr, Xrr = pr.Xuu, pr.Xwq - m, pr.Xqq, pr.Xvr + m, pr.Xrr
    Yvv, Yrr, Yuv, Ywp, Yur = pr.Yvv, pr.Yrr, pr.Yuv, pr.Ywp + m, pr.Yur - m
    Ypq, Yuudr = pr.Ypq - mxg, pr.Yuudr
    Zww, Zqq, Zuw, Zuq, Zvp = pr.Zww, pr.Zqq, pr.Zuw, pr.Zuq + m, pr.Zvp - m
    Zrp, Zuuds = pr.Zrp - mxg, pr.Zuuds
    Kpp, Kqr = pr.Kpp, -(pr.Izz - pr.Iyy)
    Mww, Mqq, Mrp, Muq = pr.Mww, pr.Mqq, pr.Mrp - (pr.Ixx - pr.Izz), pr.Muq - mxg
    Muw, Mvp, Muuds = pr.Muw, pr.Mvp + mxg, pr.Muuds
    Nvv, Nrr, Nuv, Npq = pr.Nvv, pr.Nrr, pr.Nuv, pr.Npq - (pr.Iyy - pr.Ixx)
    Nwp, Nur, Nuudr = pr.Nwp + mxg, pr.Nur - mxg, pr.Nuudr
    (
        (a11, a12, a13, a14, a15, a16),
        (a21, a22, a23, a24, a25, a26),
        (a31, a32, a33, a34, a35, a36),
        (a41, a42, a43, a44, a45, a46),
        (a51, a52, a53, a54, a55, a56),
        (a61, a62, a63, a64, a65, a66),
    ) = minv.tolist()
    cn, ce, cd = current
    has_current = any(c != 0.0 for c in current)

    def derivatives(x: Sequence[float], dr: float, ds: float) -> tuple[float, ...]:
        """State derivative [SI per s] at state ``x`` with rudder ``dr`` and stern ``ds`` [rad]."""
        _, _, _, phi, th, psi, u, v, w, p, q, r = x
        sph, cph, sth, cth, sps, cps = sin(phi), cos(phi), sin(th), cos(th), sin(psi), cos(psi)
        r11, r21, r31 = cps * cth, sps * cth, -sth
        r12 = cps * sth * sph - sps * cph
        r22 = sps * sth * sph + cps * cph
        r13 = cps * sth * cph + sps * sph
        r23 = sps * sth * cph - cps * sph
        r32, r33 = cth * sph, cth * cph
        if has_current:
            uc = r11 * cn + r21 * ce + r31 * cd
            vc = r12 * cn + r22 * ce + r32 * cd
            wc = r13 * cn + r23 * ce + r33 * cd
            ur, vr, wr = u - uc, v - vc, w - wc
        else:
            ur, vr, wr = u, v, w
        uu = ur * ur
        pp, qq, rr = p * p, q * q, r * r
        fx = (
            -wmb * sth + Xuu * ur * abs(ur) + Xwq * wr * q + Xqq * qq + Xvr * vr * r
            + Xrr * rr + mxg * (qq + rr) - myg * p * q - mzg * p * r + x_prop
        )  # fmt: skip
        fy = (
            wmb * r32 + Yvv * vr * abs(vr) + Yrr * r * abs(r) + Yuv * ur * vr + Ywp * wr * p
            + Yur * ur * r + myg * (rr + pp) - mzg * q * r + Ypq * p * q + Yuudr * uu * dr
        )  # fmt: skip
        fz = (
            wmb * r33 + Zww * wr * abs(wr) + Zqq * q * abs(q) + Zuw * ur * wr + Zuq * ur * q
            + Zvp * vr * p + mzg * (pp + qq) - myg * r * q + Zrp * r * p + Zuuds * uu * ds
        )  # fmt: skip
        fk = (
            hk * r33 - hz * r32 + Kpp * p * abs(p) + Kqr * q * r + myg * (ur * q - vr * p)
            - mzg * wr * p + mzg * ur * r + k_prop
        )  # fmt: skip
        fm = (
            -hz * sth - hx * r33 + Mww * wr * abs(wr) + Mqq * q * abs(q) + Mrp * r * p
            + mzg * (vr * r - wr * q) + Muq * ur * q + Muw * ur * wr + Mvp * vr * p
            + Muuds * uu * ds
        )  # fmt: skip
        fn = (
            hx * r32 + hk * sth + Nvv * vr * abs(vr) + Nrr * r * abs(r) + Nuv * ur * vr
            + Npq * p * q + Nwp * wr * p + Nur * ur * r + myg * (wr * q - vr * r)
            + Nuudr * uu * dr
        )  # fmt: skip
        du = a11 * fx + a12 * fy + a13 * fz + a14 * fk + a15 * fm + a16 * fn
        dv = a21 * fx + a22 * fy + a23 * fz + a24 * fk + a25 * fm + a26 * fn
        dw = a31 * fx + a32 * fy + a33 * fz + a34 * fk + a35 * fm + a36 * fn
        dp = a41 * fx + a42 * fy + a43 * fz + a44 * fk + a45 * fm + a46 * fn
        dq = a51 * fx + a52 * fy + a53 * fz + a54 * fk + a55 * fm + a56 * fn
        dr_ = a61 * fx + a62 * fy + a63 * fz + a64 * fk + a65 * fm + a66 * fn
        if has_current:
            du -= q * wc - r * vc
            dv -= r * uc - p * wc
            dw -= p * vc - q * uc
        t = q * sph + r * cph
        return (
            r11 * u + r12 * v + r13 * w,
            r21 * u + r22 * v + r23 * w,
            r31 * u + r32 * v + r33 * w,
            p + t * tan(th),
            q * cph - r * sph,
            t / cth,
            du,
            dv,
            dw,
            dp,
            dq,
            dr_,
        )

    return derivatives


def rotation_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """Body-to-NED rotation J1 (paper Eq. 1), ZYX Euler angles [rad]."""
    cx, sx, cy, sy, cz, sz = (
        np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    )  # fmt: skip
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def euler_rate_matrix(phi: float, theta: float) -> np.ndarray:
    """J2 of paper Eq. 2: (phi_dot, theta_dot, psi_dot) = J2 (p, q, r)."""
    sx, cx, ty, cy = np.sin(phi), np.cos(phi), np.tan(theta), np.cos(theta)
    return np.array([[1.0, sx * ty, cx * ty], [0.0, cx, -sx], [0.0, sx / cy, cx / cy]])


def derivatives_numpy(
    x: Sequence[float],
    delta_r: float,
    delta_s: float,
    params: VehicleParams,
    *,
    x_prop: float | None = None,
    k_prop: float | None = None,
    current_ned: Sequence[float] = (0.0, 0.0, 0.0),
) -> np.ndarray:
    """Reference implementation in 6x6 matrix form (slow; ``np.linalg.solve`` every call).

    (M_RB + M_A) nu_dot = tau_H(nu_r) + g(eta) - c_RB(nu) - M_A (omega x R^T v_c, 0), with
    c_RB(nu) = [m(omega x v + omega x (omega x r_G)); omega x I omega + m r_G x (omega x v)]
    (paper Eq. 3 left-hand side), tau_H Prestero's hydrodynamic, fin and propeller terms.

    Args:
        x: State (12) as documented in the module.
        delta_r: Rudder angle [rad].
        delta_s: Stern-plane angle [rad].
        params: Vehicle parameters.
        x_prop: Thrust [N] (``None``: ``params.X_prop``).
        k_prop: Torque [N m] (``None``: ``params.K_prop``).
        current_ned: Constant current in NED [m/s].

    Returns:
        The 12-element state derivative.
    """
    pr = params
    xs = np.asarray(x, dtype=float)
    phi, theta, psi = xs[3:6]
    nu = xs[6:12]
    v, omega = nu[:3], nu[3:]
    rot = rotation_matrix(phi, theta, psi)
    v_cb = rot.T @ np.asarray(current_ned, dtype=float)
    u, vv, w = v - v_cb
    p, q, r = omega
    xp = pr.X_prop if x_prop is None else x_prop
    kp = pr.K_prop if k_prop is None else k_prop
    uu = u * u
    tau_h = np.array(
        [
            pr.Xuu * u * abs(u) + pr.Xwq * w * q + pr.Xqq * q * q + pr.Xvr * vv * r
            + pr.Xrr * r * r + xp,
            pr.Yvv * vv * abs(vv) + pr.Yrr * r * abs(r) + pr.Yuv * u * vv + pr.Ywp * w * p
            + pr.Yur * u * r + pr.Ypq * p * q + pr.Yuudr * uu * delta_r,
            pr.Zww * w * abs(w) + pr.Zqq * q * abs(q) + pr.Zuw * u * w + pr.Zuq * u * q
            + pr.Zvp * vv * p + pr.Zrp * r * p + pr.Zuuds * uu * delta_s,
            pr.Kpp * p * abs(p) + kp,
            pr.Mww * w * abs(w) + pr.Mqq * q * abs(q) + pr.Mrp * r * p + pr.Muq * u * q
            + pr.Muw * u * w + pr.Mvp * vv * p + pr.Muuds * uu * delta_s,
            pr.Nvv * vv * abs(vv) + pr.Nrr * r * abs(r) + pr.Nuv * u * vv + pr.Npq * p * q
            + pr.Nwp * w * p + pr.Nur * u * r + pr.Nuudr * uu * delta_r,
        ]
    )  # fmt: skip
    down = rot.T @ np.array([0.0, 0.0, 1.0])  # earth z axis in body axes
    r_g, r_b = np.array([pr.xg, pr.yg, pr.zg]), np.array([pr.xb, pr.yb, pr.zb])
    g_vec = np.concatenate(
        [(pr.W - pr.B) * down, np.cross(r_g, pr.W * down) - np.cross(r_b, pr.B * down)]
    )
    inertia = np.diag([pr.Ixx, pr.Iyy, pr.Izz])
    wxv = np.cross(omega, v)
    c_rb = np.concatenate(
        [
            pr.m * (wxv + np.cross(omega, np.cross(omega, r_g))),
            np.cross(omega, inertia @ omega) + pr.m * np.cross(r_g, wxv),
        ]
    )
    m_a = _added_mass(pr)
    a_c = np.concatenate([np.cross(omega, v_cb), np.zeros(3)])
    rhs = tau_h + g_vec - c_rb - m_a @ a_c
    nu_dot = np.linalg.solve(_rigid_body_mass(pr) + m_a, rhs)
    eta_dot = np.concatenate([rot @ v, euler_rate_matrix(phi, theta) @ omega])
    return np.concatenate([eta_dot, nu_dot])
