"""The closed form of a pure spin about body +y, which the slit-sensor tests hold the root finder against."""

from __future__ import annotations

import math

import numpy as np

from spacecraft_sim import quaternion as quat

SPIN_AXIS = np.array([0.0, 1.0, 0.0])


def spin_attitude(q0, w, t):
    """Pure spin at rate ``w`` (rad/s) about body +y: ``q(t) = q0 (x) exp(w t y / 2)``."""
    return quat.multiply(q0, quat.from_axis_angle(SPIN_AXIS, w * t))


def closed_form_crossings(u_eci, q0, w, normal, t_end):
    """Times in [0, t_end), sorted, at which ``u_eci`` crosses the body plane of ``normal`` under
    pure spin.

    In the body, ``u(t) = u_par + cos(w t) u_perp - sin(w t) (s x u0)``, so the crossing condition
    ``normal . u(t) = 0`` reads ``A + B cos(x) + C sin(x) = 0`` with ``x = w t``: ``x = delta +- half``
    (``delta = atan2(C, B)``, ``half = acos(-A / hypot(B, C))``) plus every whole turn up to ``t_end``.
    """
    s = SPIN_AXIS
    u0 = quat.dcm(q0).T @ u_eci
    u_par = (u0 @ s) * s
    a, b, c = normal @ u_par, normal @ (u0 - u_par), -normal @ np.cross(s, u0)
    rr = math.hypot(b, c)
    if abs(a) >= rr:
        return []
    delta, half = math.atan2(c, b), math.acos(-a / rr)
    n = math.ceil(abs(w) * t_end / (2 * math.pi))  # whole turns in [0, t_end); |delta +- half| <= 2 pi
    turns = range(-n - 3, n + 4)
    return sorted(
        t
        for base in (delta - half, delta + half)
        for k in turns
        if 0.0 <= (t := (base + 2 * math.pi * k) / w) < t_end
    )
