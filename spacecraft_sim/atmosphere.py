"""Neutral atmosphere: piecewise-exponential density and the air velocity seen by the spacecraft.

Density model: Vallado, *Fundamentals of Astrodynamics and Applications* (4th ed., 2013),
Table 8-4 "Exponential atmospheric model" (U.S. Standard Atmosphere 1976 from 0 to 25 km, CIRA-72
above), ``rho(h) = rho0 exp(-(h - h0) / H)`` with the base altitude ``h0``, nominal density
``rho0`` and scale height ``H`` of the band containing ``h``; the bands are ``[h0_k, h0_{k+1})`` and
the last one (1000 km) extends upwards.  Below 0 km the 0-25 km band is extrapolated.  The table
is not exactly continuous at its breakpoints (the bands' rounded values): the largest relative
step is 0.14 % (at 25 km), all others are below 0.01 % (checked in
``tests/physics/test_atmosphere.py``).  Altitude is meant to be the height above the ellipsoid
(Vallado uses the ellipsoidal altitude); the environment model passes the WGS-84 geodetic height,
which on a 500 km circular polar orbit runs from 500 km (equator) to 521 km (poles).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constants import OMEGA_EARTH

Array = NDArray[np.float64]

#: Vallado (2013) Table 8-4: base altitude (km), nominal density (kg/m^3), scale height (km).
VALLADO_TABLE_8_4: tuple[tuple[float, float, float], ...] = (
    (0.0, 1.225, 7.249),
    (25.0, 3.899e-2, 6.349),
    (30.0, 1.774e-2, 6.682),
    (40.0, 3.972e-3, 7.554),
    (50.0, 1.057e-3, 8.382),
    (60.0, 3.206e-4, 7.714),
    (70.0, 8.770e-5, 6.549),
    (80.0, 1.905e-5, 5.799),
    (90.0, 3.396e-6, 5.382),
    (100.0, 5.297e-7, 5.877),
    (110.0, 9.661e-8, 7.263),
    (120.0, 2.438e-8, 9.473),
    (130.0, 8.484e-9, 12.636),
    (140.0, 3.845e-9, 16.149),
    (150.0, 2.070e-9, 22.523),
    (180.0, 5.464e-10, 29.740),
    (200.0, 2.789e-10, 37.105),
    (250.0, 7.248e-11, 45.546),
    (300.0, 2.418e-11, 53.628),
    (350.0, 9.518e-12, 53.298),
    (400.0, 3.725e-12, 58.515),
    (450.0, 1.585e-12, 60.828),
    (500.0, 6.967e-13, 63.822),
    (600.0, 1.454e-13, 71.835),
    (700.0, 3.614e-14, 88.667),
    (800.0, 1.170e-14, 124.64),
    (900.0, 5.245e-15, 181.05),
    (1000.0, 3.019e-15, 268.00),
)

_H0 = np.array([row[0] for row in VALLADO_TABLE_8_4]) * 1e3
_RHO0 = np.array([row[1] for row in VALLADO_TABLE_8_4])
_SCALE = np.array([row[2] for row in VALLADO_TABLE_8_4]) * 1e3


def exponential_density(altitude_m: ArrayLike) -> ArrayLike:
    """Air density (kg/m^3) at ``altitude_m`` (m above the ellipsoid), Vallado Table 8-4.

    Vectorised; a scalar in gives a float out.
    """
    h = np.asarray(altitude_m, dtype=float)
    k = np.clip(np.searchsorted(_H0, h, side="right") - 1, 0, len(_H0) - 1)
    rho = _RHO0[k] * np.exp(-(h - _H0[k]) / _SCALE[k])
    return float(rho) if rho.ndim == 0 else rho


def corotating_air_velocity(
    r_eci: ArrayLike,
    v_eci: ArrayLike,
    corotate: bool = True,
    *,
    spin_axis: ArrayLike | None = None,
    omega: float = OMEGA_EARTH,
) -> Array:
    """Velocity of the air relative to the spacecraft (m/s, eci): ``-(v - omega x r)`` or ``-v``.

    The atmosphere co-rotates rigidly with the Earth at ``omega`` about ``spin_axis`` (unit, eci;
    default eci +Z; the environment model passes the true rotation axis, ecef z in eci, which is
    ~0.15 deg from eci Z in 2026 because of precession).  With ``corotate=False`` the air is at
    rest in eci.  Winds are ignored.
    """
    r = np.asarray(r_eci, dtype=float)
    v = np.asarray(v_eci, dtype=float)
    if not corotate:
        return -v
    axis = np.array([0.0, 0.0, 1.0]) if spin_axis is None else np.asarray(spin_axis, dtype=float)
    return -(v - np.cross(omega * axis, r))
