"""Tracking errors and fin signs of the heading and depth loops (pure).

Error convention (both loops): ``e = reference - measurement``.

* Heading: ``e_psi = wrap(psi_ref - psi)`` into (-pi, pi]. The odometry yaw is wrapped, the
  reference is unwrapped (0 -> 4 pi); the wrapped difference is continuous while the true error is
  below half a turn, so the error has no jump at +-180 deg while the reference ramps through
  720 deg.
* Depth: ``e_z = z_ref - z`` [m], depth positive down (NED z).
* Pitch (inner loop of the cascade): ``e_theta = theta_cmd - theta`` [rad], NED pitch (nose up > 0).

Fin signs. The controllers output ``u`` as the paper writes it (``u = r * u0``), and the paper's
Table 3 signs are: heading r > 0, depth r < 0. On Prestero's plant (see
:mod:`auv_contract.interface`): a positive rudder turns the nose to PORT (decreases psi), a positive
stern plane pitches the nose DOWN (increases depth). Negative feedback with the paper's signs
therefore needs

* rudder ``delta_r = -u_heading``: e_psi > 0 -> u > 0 -> delta_r < 0 -> starboard turn -> psi grows;
* stern plane (direct structure) ``delta_s = -u_depth``: e_z > 0 (too shallow) -> u < 0 (r < 0) ->
  delta_s > 0 -> nose down -> deeper.

Cascade depth structure (depth error -> pitch command -> stern plane), each stage with the depth
sign pattern (r < 0):

* outer ``theta_cmd = +u_outer``: e_z > 0 (too shallow) -> u < 0 -> nose-down pitch command;
* inner ``delta_s = +u_inner``: e_theta < 0 (nose must go down) -> u > 0 -> delta_s > 0 ->
  nose down.
"""

from __future__ import annotations

import math

RUDDER_SIGN = -1.0
"""delta_r = RUDDER_SIGN * u_heading."""
STERN_SIGN_DIRECT = -1.0
"""delta_s = STERN_SIGN_DIRECT * u_depth (direct structure)."""
PITCH_CMD_SIGN = 1.0
"""theta_cmd = PITCH_CMD_SIGN * u_outer (cascade outer stage)."""
STERN_SIGN_CASCADE = 1.0
"""delta_s = STERN_SIGN_CASCADE * u_inner (cascade inner stage)."""

_TWO_PI = 2.0 * math.pi


def wrap_pi(angle: float) -> float:
    """An angle folded into (-pi, pi] [rad]."""
    a = math.fmod(angle, _TWO_PI)
    if a <= -math.pi:
        a += _TWO_PI
    elif a > math.pi:
        a -= _TWO_PI
    return a


def heading_error(psi_ref: float, psi: float) -> float:
    """Yaw error [rad] in (-pi, pi] of an unwrapped reference and a (wrapped) measured yaw."""
    return wrap_pi(psi_ref - psi)


def depth_error(z_ref: float, z: float) -> float:
    """Depth error [m], positive when the vehicle is shallower than the reference."""
    return z_ref - z


def pitch_error(theta_cmd: float, theta: float) -> float:
    """Pitch error [rad] of the cascade's inner loop."""
    return theta_cmd - theta
