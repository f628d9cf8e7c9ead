"""Sun position, Earth's shadow and solar radiation pressure.

* Sun position: ``erfa.epv00`` (Earth's heliocentric position, AU, BCRS axes, which are the GCRS
  = eci axes to < 1 mas); the geocentric sun is ``-earth_heliocentric``.  This is the **geometric**
  position: no light time, no aberration (together ~20.5 arcsec, the annual aberration), which is
  below the accuracy any torque model of seed 000 needs.  TDB is taken as TT.
* Shadow: cylindrical (Montenbruck & Gill, *Satellite Orbits*, 2000, Sect. 3.4.2, Eq. 3.78) and
  conical with penumbra (same section, Eqs. 3.79-3.83; spherical Earth of radius ``R_EARTH``, sun of
  radius ``R_SUN``).
* Pressure: ``P = E0 / c * (AU / |r_sun - r_sc|)^2 * nu`` with ``nu`` the illuminated fraction
  (Montenbruck & Gill Eq. 3.73; seed 000 uses ``E0 = 1396 W/m^2`` and a constant
  ``1e-7 lbf/ft^2 = 4.79e-6 Pa``; ``1396 / c = 4.66e-6 Pa``).
"""

from __future__ import annotations

import erfa
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constants import AU, R_EARTH, R_SUN, SOLAR_CONSTANT, SPEED_OF_LIGHT
from .timescales import Epoch, parse_epoch

Array = NDArray[np.float64]

#: Knot spacing (s) of the interpolated path of :func:`sun_position_eci`.  The geocentric sun
#: accelerates at ~6e-3 m/s^2, so the chord error of linear interpolation is <= a dt^2 / 8 = 270 m,
#: 2e-12 rad of direction.
SUN_KNOT_SPACING = 600.0


def _epv00_sun(epoch: Epoch, t: Array) -> Array:
    tt1, tt2 = epoch.jd_tt(t)
    pvh, _pvb = erfa.epv00(tt1, tt2)
    return -np.asarray(pvh["p"], dtype=float) * AU


def sun_position_eci(t: ArrayLike, epoch: Epoch | str, *, interpolate: bool = False) -> Array:
    """Geocentric position of the sun (m, eci) at ``t`` s after ``epoch``: (3,) or (N, 3).

    ``erfa.epv00`` at every time (~25 us each), or with ``interpolate=True`` on knots
    ``SUN_KNOT_SPACING`` apart with linear interpolation (error < 300 m, see above).
    """
    epoch = parse_epoch(epoch)
    t_arr = np.asarray(t, dtype=float)
    t1 = np.atleast_1d(t_arr).ravel()
    if interpolate and t1.size > 4:
        t_min, t_max = float(t1.min()), float(t1.max())
        n_knots = max(2, int(np.ceil((t_max - t_min) / SUN_KNOT_SPACING)) + 1)
        knots = np.linspace(t_min, t_max, n_knots)
        pk = _epv00_sun(epoch, knots)
        out = np.stack([np.interp(t1, knots, pk[:, j]) for j in range(3)], axis=-1)
    else:
        out = _epv00_sun(epoch, t1)
    return out[0] if t_arr.ndim == 0 else out.reshape(t_arr.shape + (3,))


def sun_direction(r_sc: ArrayLike, r_sun: ArrayLike) -> Array:
    """Unit vector from the spacecraft to the sun (same frame as the inputs)."""
    d = np.asarray(r_sun, dtype=float) - np.asarray(r_sc, dtype=float)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def shadow_cylindrical(r_sc: ArrayLike, r_sun: ArrayLike, r_body: float = R_EARTH) -> ArrayLike:
    """Illuminated fraction (0 or 1) in the cylindrical shadow model (Montenbruck & Gill 3.4.2).

    The spacecraft is in shadow when it is behind the Earth (``r . s_hat < 0``) and within
    ``r_body`` of the Earth-sun line: ``|r - (r . s_hat) s_hat| < r_body``.
    """
    r = np.asarray(r_sc, dtype=float)
    s = np.asarray(r_sun, dtype=float)
    s_hat = s / np.linalg.norm(s, axis=-1, keepdims=True)
    proj = np.sum(r * s_hat, axis=-1)
    perp = np.linalg.norm(r - proj[..., None] * s_hat, axis=-1)
    lit = np.where((proj < 0.0) & (perp < r_body), 0.0, 1.0)
    return float(lit) if lit.ndim == 0 else lit


def shadow_conical(
    r_sc: ArrayLike, r_sun: ArrayLike, r_body: float = R_EARTH, r_sun_radius: float = R_SUN
) -> ArrayLike:
    """Illuminated fraction in [0, 1] with umbra and penumbra (Montenbruck & Gill Eqs. 3.79-3.83).

    Apparent radii ``a = asin(R_sun / |r_sun - r|)`` (sun) and ``b = asin(R_body / |r|)`` (Earth),
    apparent separation ``c = acos(-r . (r_sun - r) / (|r| |r_sun - r|))``.  Full light if
    ``c >= a + b``; umbra (0) if ``c <= b - a``; annular (``1 - b^2/a^2``) if ``c <= a - b``;
    otherwise the overlap of the two discs, ``x = (c^2 + a^2 - b^2) / (2c)``,
    ``y = sqrt(a^2 - x^2)``, ``A = a^2 acos(x/a) + b^2 acos((c - x)/b) - c y``,
    ``nu = 1 - A / (pi a^2)``.
    """
    r = np.asarray(r_sc, dtype=float)
    d = np.asarray(r_sun, dtype=float) - r
    rn = np.linalg.norm(r, axis=-1)
    dn = np.linalg.norm(d, axis=-1)
    a = np.arcsin(np.clip(r_sun_radius / dn, -1.0, 1.0))
    b = np.arcsin(np.clip(r_body / rn, -1.0, 1.0))
    c = np.arccos(np.clip(-np.sum(r * d, axis=-1) / (rn * dn), -1.0, 1.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        x = (c**2 + a**2 - b**2) / (2.0 * c)
        y = np.sqrt(np.maximum(a**2 - x**2, 0.0))
        area = (
            a**2 * np.arccos(np.clip(x / a, -1.0, 1.0))
            + b**2 * np.arccos(np.clip((c - x) / b, -1.0, 1.0))
            - c * y
        )
        partial = 1.0 - area / (np.pi * a**2)
    nu = np.where(
        c >= a + b, 1.0, np.where(c <= b - a, 0.0, np.where(c <= a - b, 1.0 - b**2 / a**2, partial))
    )
    nu = np.clip(nu, 0.0, 1.0)
    return float(nu) if nu.ndim == 0 else nu


def illumination(r_sc: ArrayLike, r_sun: ArrayLike, shadow: str = "cylindrical") -> ArrayLike:
    """Illuminated fraction by the named model: ``"cylindrical"``, ``"conical"`` or ``"none"``."""
    if shadow == "cylindrical":
        return shadow_cylindrical(r_sc, r_sun)
    if shadow == "conical":
        return shadow_conical(r_sc, r_sun)
    if shadow == "none":
        ones = np.ones(np.shape(r_sc)[:-1])
        return float(ones) if ones.ndim == 0 else ones
    raise ValueError(f"unknown shadow model {shadow!r}")


def solar_pressure(
    r_sc: ArrayLike,
    r_sun: ArrayLike,
    solar_constant: float = SOLAR_CONSTANT,
    shadow: str = "cylindrical",
) -> ArrayLike:
    """Solar radiation pressure (Pa) at the spacecraft on a surface normal to the sun line.

    ``E0 / c * (AU / |r_sun - r_sc|)^2 * nu``, ``nu`` from :func:`illumination`.
    """
    d = np.asarray(r_sun, dtype=float) - np.asarray(r_sc, dtype=float)
    dist = np.linalg.norm(d, axis=-1)
    p = solar_constant / SPEED_OF_LIGHT * (AU / dist) ** 2 * illumination(r_sc, r_sun, shadow)
    return float(p) if np.ndim(p) == 0 else p
