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

Array = NDArray[np.float64]

TABLE1_DARK_FRACTION = 0.05
"""Seed 000, Table 1: ``Delta M_x`` between sunlight and dark is 5 % of ``M_x``."""


def residual_magnetic_torque(moment_body: ArrayLike, b_body: ArrayLike) -> Array:
    """``T = M x B`` (seed 000, Eq. (1)).

    Args:
        moment_body: residual magnetic moment ``M``, A m^2, body axes, shape ``(..., 3)``.
        b_body: geomagnetic field ``B`` at the spacecraft, T, body axes, shape ``(..., 3)``.

    Returns:
        Torque, N m, body axes, shape ``(..., 3)``.
    """
    m = np.asarray(moment_body, dtype=float)
    b = np.asarray(b_body, dtype=float)
    return np.cross(m, b)


def residual_moment(
    moment_sunlit: ArrayLike, delta_dark: ArrayLike, illuminated_fraction: ArrayLike
) -> Array:
    """Residual moment blended between sunlight and Earth shadow (seed 000, Table 1).

    Table 1 gives a moment that differs between sunlight and dark conditions by ``Delta M``
    (``Delta M_x = 5 %`` of ``M_x``).  This function takes the moment in full sunlight as the
    reference and adds the dark-condition change in proportion to the *unlit* fraction::

        M = moment_sunlit + (1 - f) * delta_dark,      f = illuminated_fraction in [0, 1]

    so ``f = 1`` (full sun) gives ``moment_sunlit``, ``f = 0`` (umbra) gives
    ``moment_sunlit + delta_dark``, and in the penumbra the moment varies linearly with the
    fraction of the solar disc seen (the power-usage change that causes ``Delta M`` is taken to
    scale with the solar-array output, which is proportional to that fraction).  The paper does
    not say how the change happens across the penumbra, nor its sign; the sign is carried by
    ``delta_dark`` (see :func:`table1_dark_delta`).

    Args:
        moment_sunlit: moment in full sunlight, A m^2, shape ``(..., 3)``.
        delta_dark: ``M_dark - M_sunlit``, A m^2, shape ``(..., 3)``.
        illuminated_fraction: fraction of the solar disc visible, in [0, 1], shape ``(...)``.

    Raises:
        ValueError: if a fraction lies outside [0, 1] (or is NaN).
    """
    m = np.asarray(moment_sunlit, dtype=float)
    dm = np.asarray(delta_dark, dtype=float)
    f = np.asarray(illuminated_fraction, dtype=float)
    if not np.all((f >= 0.0) & (f <= 1.0)):
        raise ValueError(f"illuminated_fraction must lie in [0, 1], got {f!r}")
    return m + (1.0 - f)[..., np.newaxis] * dm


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
