"""Earth's magnetic field in eci (tesla): IGRF-14 through ``ppigrf``, and its dipole part.

IGRF-14 (IAGA Working Group V-MOD, 2024; coefficients shipped with ppigrf 2.1 as ``IGRF14.shc``,
https://doi.org/10.5281/zenodo.14012302; model description as for IGRF-13, Alken et al. 2021,
*Earth Planets Space* 73:49): the field is ``B = -grad V`` with

    V = a sum_{n=1}^{13} (a/r)^{n+1} sum_{m=0}^{n} (g_n^m cos m phi + h_n^m sin m phi) P_n^m(cos theta)

(Schmidt semi-normalised ``P_n^m``, geomagnetic reference radius ``a = 6371.2 km``, geocentric
radius ``r``, colatitude ``theta`` and east longitude ``phi`` in ecef).

ppigrf facts this module relies on (ppigrf 2.1, checked in its source):

* ``ppigrf.igrf_gc(r_km, theta_deg, phi_deg, date)`` returns ``(Br, Btheta, Bphi)`` in nT, each of
  shape ``(n_dates, *coords.shape)``: the dates are an outer dimension, **not** broadcast with the
  coordinates.  Passing one date per point would compute an N x N table, so this module passes the
  1-2 dates bounding the batch and interpolates linearly in time (exact: ppigrf itself interpolates
  the coefficients linearly in time between the 5-yearly models, so the field at a fixed point is
  linear in time inside one 5-year segment; batches are split at segment boundaries).
* ``date`` must be a **naive** ``datetime`` (an aware one raises ``TypeError`` against the naive
  pandas index); dates outside 1900-2030 only print a warning there -- here they raise.
* ``Btheta`` points south (increasing colatitude), ``Bphi`` east; ``Bphi`` divides by
  ``sin(theta)`` and is NaN on the polar axis, so colatitudes are clipped ``1e-7`` deg off the pole.
* Each call re-reads the ``.shc`` file with pandas (~10 ms); the per-point cost is ~10-20 us.
"""

from __future__ import annotations

import datetime as _dt
import functools
from collections.abc import Callable

import numpy as np
import ppigrf
import ppigrf.ppigrf as _ppigrf_impl
from numpy.typing import ArrayLike, NDArray

from .frames import ecef_to_geocentric, eci_to_ecef_matrix
from .timescales import Epoch, parse_epoch

Array = NDArray[np.float64]

IGRF_REFERENCE_RADIUS = 6371.2e3
"""Geomagnetic reference radius of IGRF, m (``ppigrf.ppigrf.RE`` = 6371.2 km)."""
NANOTESLA = 1.0e-9
MU0 = 4.0e-7 * np.pi
"""Vacuum permeability, H/m (the pre-2019 exact value; the SI 2019 value differs by 1e-10)."""

_POLE_CLIP_DEG = 1.0e-7
_CHUNK = 8192  # points per ppigrf call (bounds ppigrf's (N, 208) work matrices to ~13 MB each)


@functools.lru_cache(maxsize=1)
def _coefficients() -> tuple[Array, Array, Array, Array]:
    """IGRF knots (UTC JD), g and h tables (nT) of degree 1, read by ``ppigrf``'s own reader.

    Returns ``(jd_knots, g10, g11, h11)``; ``ppigrf.ppigrf.read_shc`` gives pandas frames indexed
    by the model dates, columns ``(n, m)``.
    """
    g, h = _ppigrf_impl.read_shc(_ppigrf_impl.shc_fn)
    j2000 = _dt.datetime(2000, 1, 1, 12)
    jd = np.array([2451545.0 + (d.to_pydatetime() - j2000).total_seconds() / 86400.0 for d in g.index])
    return jd, g[(1, 0)].to_numpy(float), g[(1, 1)].to_numpy(float), h[(1, 1)].to_numpy(float)


def _jd_utc_sum(epoch: Epoch, t: Array) -> Array:
    u1, u2 = epoch.jd_utc(t)
    return np.asarray(u1) + np.asarray(u2)


def _check_dates(jd: Array) -> None:
    knots = _coefficients()[0]
    if np.any(jd < knots[0]) or np.any(jd > knots[-1]):
        raise ValueError("date outside the IGRF coefficient file (1900-01-01 to 2030-01-01)")


def _naive_datetime(epoch: Epoch, t: float) -> _dt.datetime:
    return epoch.datetime(t).replace(tzinfo=None)


def _local_to_ecef(br: Array, bth: Array, bph: Array, colat: Array, lon: Array) -> Array:
    """Components on (r, theta = south, phi = east) into ecef x, y, z."""
    st, ct = np.sin(colat), np.cos(colat)
    sp, cp = np.sin(lon), np.cos(lon)
    bx = br * st * cp + bth * ct * cp - bph * sp
    by = br * st * sp + bth * ct * sp + bph * cp
    bz = br * ct - bth * st
    return np.stack((bx, by, bz), axis=-1)


def igrf_field_ecef(r_ecef: ArrayLike, t: ArrayLike, epoch: Epoch | str, *, max_degree: int = 13) -> Array:
    """IGRF field (T) in ecef at ecef positions ``r_ecef`` (m), (N, 3) or (3,); ``t`` (N,) or scalar.

    Vectorised through ``ppigrf.igrf_gc`` (see the module docstring for how dates are handled).
    """
    epoch = parse_epoch(epoch)
    r = np.asarray(r_ecef, dtype=float)
    single = r.ndim == 1
    r2 = np.atleast_2d(r)
    n = r2.shape[0]
    tt = np.broadcast_to(np.asarray(t, dtype=float), (n,)).copy()
    jd = _jd_utc_sum(epoch, tt)
    _check_dates(jd)

    radius, colat, lon = ecef_to_geocentric(r2)
    colat_deg = np.clip(np.degrees(colat), _POLE_CLIP_DEG, 180.0 - _POLE_CLIP_DEG)
    colat_c = np.radians(colat_deg)
    lon_deg = np.degrees(lon)
    r_km = radius * 1e-3

    knots = _coefficients()[0]
    segment = np.clip(np.searchsorted(knots, jd, side="right") - 1, 0, len(knots) - 2)
    out = np.empty((n, 3))
    for seg in np.unique(segment):
        idx_seg = np.nonzero(segment == seg)[0]
        t_lo, t_hi = float(tt[idx_seg].min()), float(tt[idx_seg].max())
        dates = [_naive_datetime(epoch, t_lo)]
        two = t_hi - t_lo > 1.0
        if two:
            dates.append(_naive_datetime(epoch, t_hi))
        # Exact datetimes of the two evaluation dates (microsecond rounding of datetime()).
        for start in range(0, idx_seg.size, _CHUNK):
            idx = idx_seg[start : start + _CHUNK]
            br, bth, bph = ppigrf.igrf_gc(
                r_km[idx], colat_deg[idx], lon_deg[idx], dates, max_degree=max_degree
            )
            if two:
                w = (tt[idx] - t_lo) / (t_hi - t_lo)
                br = br[0] + w * (br[1] - br[0])
                bth = bth[0] + w * (bth[1] - bth[0])
                bph = bph[0] + w * (bph[1] - bph[0])
            else:
                br, bth, bph = br[0], bth[0], bph[0]
            out[idx] = _local_to_ecef(br, bth, bph, colat_c[idx], lon[idx]) * NANOTESLA
    return out[0] if single else out


def _rotate(m: Array, v: Array, transpose: bool = False) -> Array:
    if m.ndim == 2:
        return v @ m if transpose else v @ m.T
    return np.einsum("nji,nj->ni" if transpose else "nij,nj->ni", m, v)


def igrf_field_eci(
    r_eci: ArrayLike,
    t: ArrayLike,
    epoch: Epoch | str,
    *,
    eci_to_ecef: ArrayLike | None = None,
    max_degree: int = 13,
) -> Array:
    """IGRF field (T) in eci at eci positions ``r_eci`` (m) and times ``t`` (s since ``epoch``).

    ``r_eci`` (N, 3) with ``t`` (N,) (or (3,) with a scalar).  The eci -> ecef matrices are
    computed with :func:`~spacecraft_sim.frames.eci_to_ecef_matrix` (interpolated path) unless
    given as ``eci_to_ecef`` ((N, 3, 3) or (3, 3)).
    """
    return _eci_from_ecef(
        lambda r, tt, ep: igrf_field_ecef(r, tt, ep, max_degree=max_degree), r_eci, t, epoch, eci_to_ecef
    )


def _eci_from_ecef(
    field_ecef: Callable[[Array, Array, Epoch], Array],
    r_eci: ArrayLike,
    t: ArrayLike,
    epoch: Epoch | str,
    eci_to_ecef: ArrayLike | None,
) -> Array:
    """An ecef field model ``field_ecef(r_ecef (N, 3), t (N,), epoch)`` read in eci: positions rotated
    into ecef, the field rotated back (matrices as in :func:`igrf_field_eci`); (3,) for one position."""
    epoch = parse_epoch(epoch)
    r = np.asarray(r_eci, dtype=float)
    single = r.ndim == 1
    r2 = np.atleast_2d(r)
    tt = np.broadcast_to(np.asarray(t, dtype=float), (r2.shape[0],))
    m = eci_to_ecef_matrix(epoch, tt, exact=False) if eci_to_ecef is None else np.asarray(eci_to_ecef)
    b = _rotate(m, field_ecef(_rotate(m, r2), tt, epoch), transpose=True)
    return b[0] if single else b


# --- dipole ----------------------------------------------------------------------------------


def dipole_coefficients(epoch: Epoch | str, t: ArrayLike = 0.0) -> Array:
    """IGRF degree-1 Gauss coefficients ``(g10, g11, h11)`` in **tesla**, (3,) or (N, 3).

    Read from ppigrf's shipped IGRF-14 file with ``ppigrf.ppigrf.read_shc`` and interpolated
    linearly in time between the 5-yearly models, as ppigrf does (2025.0: g10 = -29350.0,
    g11 = -1410.3, h11 = 4545.5 nT).
    """
    epoch = parse_epoch(epoch)
    jd = _jd_utc_sum(epoch, np.asarray(t, dtype=float))
    _check_dates(np.atleast_1d(jd))
    knots, g10, g11, h11 = _coefficients()
    out = np.stack([np.interp(jd, knots, c) for c in (g10, g11, h11)], axis=-1)
    return out * NANOTESLA


def dipole_vector_ecef(epoch: Epoch | str, t: ArrayLike = 0.0, kind: str = "tilted") -> Array:
    """The vector ``g = (g11, h11, g10)`` (T, ecef) with ``V = a (a/r)^2 g . r_hat``.

    ``kind="tilted"``: all three degree-1 terms; ``"centred"``: axial, ``(0, 0, g10)``.
    The dipole moment is ``m = 4 pi a^3 g / mu0`` (A m^2; it points to geographic south).
    """
    g10, g11, h11 = np.moveaxis(dipole_coefficients(epoch, t), -1, 0)
    if kind == "tilted":
        return np.stack((g11, h11, g10), axis=-1)
    if kind in ("centred", "centered", "axial"):
        z = np.zeros_like(g10)
        return np.stack((z, z, g10), axis=-1)
    raise ValueError(f"unknown dipole kind {kind!r} (use 'tilted' or 'centred')")


def dipole_moment_ecef(epoch: Epoch | str, t: ArrayLike = 0.0, kind: str = "tilted") -> Array:
    """Earth's dipole moment (A m^2) in ecef: ``4 pi a^3 g / mu0`` (about 7.7e22 A m^2 in 2026)."""
    return 4.0 * np.pi * IGRF_REFERENCE_RADIUS**3 / MU0 * dipole_vector_ecef(epoch, t, kind)


def dipole_field_ecef(r_ecef: ArrayLike, t: ArrayLike, epoch: Epoch | str, kind: str = "tilted") -> Array:
    """Field (T) of the IGRF dipole at ecef positions (m).

    From ``V = a^3 (g . r) / r^3``, ``B = -grad V = (a/r)^3 [3 (g . r_hat) r_hat - g]``: at the
    dipole equator ``|B| = B0 (a/r)^3``, on its axis ``2 B0 (a/r)^3``, ``B0 = |g|``.
    """
    r = np.asarray(r_ecef, dtype=float)
    g = dipole_vector_ecef(epoch, t, kind)
    rn = np.linalg.norm(r, axis=-1, keepdims=True)
    rh = r / rn
    gr = np.sum(g * rh, axis=-1, keepdims=True)
    return (IGRF_REFERENCE_RADIUS / rn) ** 3 * (3.0 * gr * rh - g)


def dipole_field_eci(
    r_eci: ArrayLike,
    t: ArrayLike,
    epoch: Epoch | str,
    kind: str = "tilted",
    *,
    eci_to_ecef: ArrayLike | None = None,
) -> Array:
    """Field (T) in eci of the IGRF dipole (``kind="tilted"``) or of its axial part (``"centred"``).

    The tilted dipole co-rotates with the Earth, so positions are rotated into ecef (matrices as in
    :func:`igrf_field_eci`); the centred dipole is axial about ecef z (the CIP, not eci Z).
    """
    return _eci_from_ecef(lambda r, tt, ep: dipole_field_ecef(r, tt, ep, kind), r_eci, t, epoch, eci_to_ecef)
