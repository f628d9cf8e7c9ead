"""Torque of the spacecraft's residual magnetic moment (seed 000, Eq. (1) and Table 1).

All vectors are body-frame, SI: moment in A m^2, field in T, torque in N m.  The papers' unit
``ft lb / gauss`` is a magnetic moment: ``1 ft lbf / G = 1.3558 N m / 1e-4 T = 13558 A m^2``
(``FT_LBF / GAUSS`` in :mod:`spacecraft_sim.constants`).  Seed 000's simulation moment
``M_x = M_y = M_z = 5.170856e-6 ft lb/G`` is ``0.070106 A m^2`` per axis.

Every function broadcasts over leading axes: vectors of shape ``(3,)`` or ``(N, 3)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..vec3 import cross

Array = NDArray[np.float64]

TABLE1_DARK_FRACTION = 0.05
"""Seed 000, Table 1: ``Delta M_x`` between sunlight and dark is 5 % of ``M_x``."""


def residual_magnetic_torque(moment_body: ArrayLike, b_body: ArrayLike) -> Array:
    """``T = M x B`` (seed 000, Eq. (1)): the torque of any magnetic dipole in a field, the project's
    one home of it (the torquers' :func:`spacecraft_sim.torques.magnetic_actuator.magnetic_torque`
    is this function).

    Args:
        moment_body: residual magnetic moment ``M``, A m^2, body axes, shape ``(..., 3)``.
        b_body: geomagnetic field ``B`` at the spacecraft, T, body axes, shape ``(..., 3)``.

    Returns:
        Torque, N m, body axes, shape ``(..., 3)``.
    """
    return cross(moment_body, b_body)


def sunlit(solar_pressure: ArrayLike) -> NDArray[np.bool_]:
    """Where seed 000's Table 1 moment is the sunlight one: a positive solar pressure (any part of
    the Sun's disc seen); zero (umbra) or NaN is dark.  :func:`residual_moment` says why a switch."""
    return np.asarray(solar_pressure, dtype=float) > 0.0


def residual_moment(moment_sunlit: ArrayLike, delta_dark: ArrayLike, solar_pressure: ArrayLike) -> Array:
    """The residual moment in sunlight or in the dark (seed 000, Table 1): a binary switch.

    ``moment_sunlit`` where the solar pressure is positive (any part of the Sun's disc seen), else
    ``moment_sunlit + delta_dark`` (``solar_pressure`` zero, or NaN)::

        M = moment_sunlit            if solar_pressure > 0
        M = moment_sunlit + delta_dark  otherwise (umbra)

    Why a switch and not a blend across the penumbra: Table 1 states only "``Delta M_x`` due to
    differences in sunlight and dark conditions = 5 % of ``M_x``" -- two conditions and one change,
    with the text blaming "changes in spacecraft control modes and power usage".  It gives no law
    for the transition, and a blend linear in the illuminated fraction would be an assumption of
    ours (that the change follows the solar-array output) with no evidence for it.  The switch
    needs only the ``/env/solar_pressure`` every torque node already reads (the illuminated fraction
    is on no topic); with the cylindrical shadow it is exact either way, and with the conical one
    the two differ only over the ~10 s penumbra crossings of a 500 km orbit, by at most
    ``|delta_dark x B|`` (0.0035 A m^2 x 3e-5 T ~ 1e-7 N m for ARRS).  The paper's own runs have no
    eclipse (``scenarios/arrs.yaml``: ``shadow: none``), so none of its numbers can tell the two apart.
    The sign of the change is not given either: it is carried by ``delta_dark``
    (:func:`table1_dark_delta`).

    Args:
        moment_sunlit: moment in sunlight, A m^2, shape ``(3,)`` or ``(..., 3)``.
        delta_dark: ``M_dark - M_sunlit``, A m^2, shape ``(3,)`` or ``(..., 3)``.
        solar_pressure: the solar radiation pressure (Pa, shadow included), shape ``()`` or ``(...)``.

    Returns:
        The moment, A m^2, shape ``solar_pressure.shape + (3,)``.
    """
    m = np.asarray(moment_sunlit, dtype=float)
    dark = m + np.asarray(delta_dark, dtype=float)
    return np.where(sunlit(solar_pressure)[..., np.newaxis], m, dark)


def table1_dark_delta(moment_sunlit: ArrayLike, fraction: float = TABLE1_DARK_FRACTION) -> Array:
    """``delta_dark = (fraction * M_x, 0, 0)``: seed 000 Table 1's sunlight/dark change.

    Table 1 states only ``Delta M_x = 5 % of M_x``; the change is taken along body x alone, with
    the dark moment larger in magnitude (positive sign).  Pass ``fraction=-0.05`` for the other
    sign.
    """
    m = np.asarray(moment_sunlit, dtype=float)
    delta = np.zeros_like(m)
    delta[..., 0] = fraction * m[..., 0]
    return delta
