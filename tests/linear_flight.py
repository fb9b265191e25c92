"""An axis flown on the gain check's sampled linear plant, beside the check's own closed-loop
matrix (auv_control_node.safety.axis_loop): the two must step alike wherever the fin is not
saturated."""

from __future__ import annotations

import math

import numpy as np

from auv_control_node.axis import AxisController, Measurement
from auv_control_node.safety import (
    _PSI,
    _THETA,
    _Z,
    _sampled,
    axis_loop,
    filter_taus,
    operating_point,
    stage_model,
)

SPEED = 1.5436
"""The operating point of the flights [m/s]: the cruise."""


def fly_linear(law: AxisController, x0: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(plant states the axis's real cores, filters and damping give, plant states of the gain
    check's closed-loop matrix) over ``n`` control periods from ``x0`` at zero reference, the
    controller and filters at rest.

    The measured roll is the trim's (the plant's kinematic rows hold cos(phi_trim)); the rate
    the other plane would add is zero in a decoupled plane.
    """
    h, point = law.cfg.control_period, operating_point(SPEED)
    lateral = law.axis == "heading"
    a, b = _sampled(point.speed, h, "lateral" if lateral else "longitudinal")
    phi = math.acos(point.a_lat[2, 1])  # psi_dot = cos(phi) / cos(theta) r at theta = 0
    x, flown = x0.copy(), []
    for _ in range(n):
        flown.append(x.ravel().copy())
        if lateral:
            v = {"psi": (_PSI @ x).item(), "r": x[1, 0], "q": 0.0, "z": 0.0, "theta": 0.0}
        else:
            v = {"psi": 0.0, "r": 0.0, "q": x[1, 0], "z": (_Z @ x).item(),
                 "theta": (_THETA @ x).item()}  # fmt: skip
        meas = Measurement(psi=v["psi"], z=v["z"], theta=v["theta"], phi=phi, q=v["q"],
                           r=v["r"])  # fmt: skip
        x = a @ x + b * law.step(meas, 0.0, 0.0)
    active = law.active_type
    models = {s: stage_model(active, law.config_of(s, active), law.integral_config(s), h)
              for s in law.stages}  # fmt: skip
    structure = law.cfg.structure if not lateral else "direct"
    acl, _ = axis_loop(law.axis, structure, models, h, SPEED, filter_taus(law.cfg), law.damping,
                       np.array([1.0]))  # fmt: skip
    z = np.zeros((acl.shape[0], 1))
    z[: len(x0)] = x0
    model = []
    for _ in range(n):
        model.append(z[: len(x0)].ravel().copy())
        z = acl @ z
    return np.array(flown), np.array(model)
