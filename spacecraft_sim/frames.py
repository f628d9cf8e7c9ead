"""Reference frames: eci (GCRS axes) <-> ecef (ITRS), geocentric/geodetic coordinates, LVLH.

* ``eci -> ecef``: the IAU 2006/2000A celestial-to-terrestrial matrix ``erfa.c2t06a`` with
  UT1 = UTC and no polar motion (``xp = yp = 0``), see ``docs/CONVENTIONS.md``.
  ``v_ecef = M @ v_eci``.
* LVLH (local vertical / local horizontal, the usual orbit frame): ``z`` to nadir (``-r/|r|``),
  ``y`` opposite the orbit normal (``-h/|h|``, ``h = r x v``), ``x = y x z`` (along-track; equal to
  the velocity direction on a circular orbit).
"""

from __future__ import annotations

import erfa
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .timescales import Epoch, parse_epoch

Array = NDArray[np.float64]

#: Spacing, seconds, of the knots at which the slowly varying celestial-to-intermediate matrix is
#: evaluated exactly in the interpolated path of :func:`eci_to_ecef_matrix`.  Its largest
#: short-period term (nutation, 13.7 d) makes linear interpolation over 600 s good to ~1e-12 rad.
C2I_KNOT_SPACING = 600.0


def _rz_frame(angle: Array) -> Array:
    """Frame-rotation matrices R3(angle) (ERFA's ``rz``), shape (N, 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = s
    out[..., 1, 0] = -s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def eci_to_ecef_matrix(epoch: Epoch | str, t: ArrayLike, *, exact: bool = True) -> Array:
    """Matrix ``M`` with ``v_ecef = M @ v_eci`` at ``t`` seconds after ``epoch``.

    ``(3, 3)`` for scalar ``t``, ``(N, 3, 3)`` for an array.

    ``exact=True`` calls ``erfa.c2t06a(TT, UT1, 0, 0)`` at every time (~27 us per time: the IAU
    2000A nutation series).  ``exact=False`` factors the same matrix as
    ``W(s') @ R3(ERA(UT1)) @ C2I(TT)`` (``erfa.pom00`` with zero polar motion and the TIO locator
    ``erfa.sp00``, ``erfa.era00``, ``erfa.c2i06a``), evaluates ``C2I`` exactly on knots
    ``C2I_KNOT_SPACING`` apart and interpolates it linearly between them; it agrees with
    ``c2t06a`` to < 1e-12 rad (2e-7 arcsec) and costs ~1 us per time for long batches.
    """
    epoch = parse_epoch(epoch)
    t_arr = np.asarray(t, dtype=float)
    scalar = t_arr.ndim == 0
    t1 = np.atleast_1d(t_arr).ravel()
    if exact or t1.size < 4:
        tt1, tt2 = epoch.jd_tt(t1)
        ut1, ut2 = epoch.jd_ut1(t1)
        m = erfa.c2t06a(tt1, tt2, ut1, ut2, 0.0, 0.0)
    else:
        t_min, t_max = float(t1.min()), float(t1.max())
        n_knots = max(2, int(np.ceil((t_max - t_min) / C2I_KNOT_SPACING)) + 1)
        knots = np.linspace(t_min, t_max, n_knots)
        c2i_k = erfa.c2i06a(*epoch.jd_tt(knots)).reshape(n_knots, 9)
        c2i = np.empty((t1.size, 9))
        for j in range(9):
            c2i[:, j] = np.interp(t1, knots, c2i_k[:, j])
        era = erfa.era00(*epoch.jd_ut1(t1))
        rpom = erfa.pom00(0.0, 0.0, erfa.sp00(*epoch.jd_tt(t1)))  # TIO locator s' only
        m = rpom @ (_rz_frame(np.asarray(era)) @ c2i.reshape(-1, 3, 3))
    m = np.asarray(m, dtype=float)
    return m[0] if scalar else m.reshape(t_arr.shape + (3, 3))


def ecef_to_geocentric(r_ecef: ArrayLike) -> tuple[Array, Array, Array]:
    """``(radius [m], colatitude [rad, 0..pi], longitude [rad, -pi..pi, east])`` of ecef points."""
    r = np.asarray(r_ecef, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    rho = np.hypot(x, y)
    radius = np.hypot(rho, z)
    colat = np.arctan2(rho, z)
    lon = np.arctan2(y, x)
    return radius, colat, lon


def ecef_to_geodetic(r_ecef: ArrayLike) -> tuple[Array, Array, Array]:
    """``(geodetic latitude [rad], longitude [rad], height above the WGS-84 ellipsoid [m])``.

    ``erfa.gc2gd`` with the WGS-84 ellipsoid.
    """
    r = np.asarray(r_ecef, dtype=float)
    lon, lat, h = erfa.gc2gd(1, r)
    return np.asarray(lat), np.asarray(lon), np.asarray(h)


def geodetic_to_ecef(lat: ArrayLike, lon: ArrayLike, height: ArrayLike) -> Array:
    """ecef position (m) of a geodetic latitude/longitude (rad) and WGS-84 height (m)."""
    return np.asarray(erfa.gd2gc(1, lon, lat, height), dtype=float)


def orbit_normal(r: ArrayLike, v: ArrayLike) -> Array:
    """Unit orbit normal ``h/|h|`` with ``h = r x v`` (same frame as the inputs), (3,) or (N, 3)."""
    h = np.cross(np.asarray(r, dtype=float), np.asarray(v, dtype=float))
    return h / np.linalg.norm(h, axis=-1, keepdims=True)


def lvlh_basis(r: ArrayLike, v: ArrayLike) -> Array:
    """LVLH unit axes as the **rows** of a matrix: ``C = lvlh_basis(r, v)``, ``v_lvlh = C @ v_eci``.

    Rows: ``x`` along-track (``y x z``), ``y = -h/|h|`` (opposite the orbit normal),
    ``z = -r/|r|`` (nadir).  ``C`` is the LVLH-from-eci matrix, its transpose has the axes as
    columns.  (3, 3) for one state, (N, 3, 3) for arrays of states.
    """
    r = np.asarray(r, dtype=float)
    z = -r / np.linalg.norm(r, axis=-1, keepdims=True)
    y = -orbit_normal(r, v)
    x = np.cross(y, z)
    return np.stack((x, y, z), axis=-2)
