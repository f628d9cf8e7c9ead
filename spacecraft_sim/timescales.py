"""Scenario epoch and time scales (UTC, TAI, TT; UT1 = UTC).

Simulated time ``t`` is elapsed SI seconds since the scenario epoch (``t = t_ns * 1e-9``, see
``docs/CONVENTIONS.md``).  Elapsed SI seconds are uniform in TAI, so every conversion goes through
TAI: ``TAI(t) = TAI(epoch) + t``; UTC is recovered with ``erfa.taiutc`` (a leap second inside a run
is therefore handled correctly) and ``TT = TAI + 32.184 s`` with ``erfa.taitt``.

Julian dates are returned two-part, ``(jd1, jd2)`` with ``jd1`` the midnight-aligned day number and
``jd2`` the fraction plus ``t / 86400`` (the ERFA convention; UTC dates are ERFA's quasi-JD on leap
second days).  **UT1 is taken equal to UTC** (|UT1 - UTC| < 0.9 s, i.e. < 14 arcsec of Earth
rotation); no polar motion.  TDB is taken equal to TT (|TDB - TT| < 2 ms) where an ERFA routine asks
for TDB.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import erfa
import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]
JD = tuple[float | Array, float | Array]
"""A two-part Julian date: floats for a scalar time, arrays (of the shape of the times) otherwise."""

SECONDS_PER_DAY = 86400.0


@dataclass(frozen=True)
class Epoch:
    """A UTC instant, stored as the two-part UTC Julian date of ``erfa.dtf2d``.

    Build it with :func:`parse_epoch`.  ``utc1 + utc2`` is the UTC (quasi) Julian date; the TAI
    two-part date is derived once on construction.
    """

    utc1: float
    utc2: float
    tai1: float = field(init=False, repr=False, compare=False)
    tai2: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        tai1, tai2 = erfa.utctai(self.utc1, self.utc2)
        object.__setattr__(self, "tai1", float(tai1))
        object.__setattr__(self, "tai2", float(tai2))

    # --- time scales ---------------------------------------------------------------------------

    def jd_tai(self, t: ArrayLike = 0.0) -> tuple[float, Array]:
        """Two-part TAI Julian date at ``t`` seconds after the epoch."""
        return self.tai1, self.tai2 + np.asarray(t, dtype=float) / SECONDS_PER_DAY

    def jd_utc(self, t: ArrayLike = 0.0) -> JD:
        """Two-part UTC Julian date at ``t`` (SI) seconds after the epoch (``erfa.taiutc``)."""
        return self._from_tai(erfa.taiutc, t)

    def jd_ut1(self, t: ArrayLike = 0.0) -> JD:
        """Two-part UT1 Julian date; **UT1 = UTC** in this project."""
        return self.jd_utc(t)

    def jd_tt(self, t: ArrayLike = 0.0) -> JD:
        """Two-part TT Julian date (``erfa.taitt``: TT = TAI + 32.184 s)."""
        return self._from_tai(erfa.taitt, t)

    def _from_tai(self, convert: Callable[[Any, Any], tuple[Any, Any]], t: ArrayLike) -> JD:
        """The two-part TAI date at ``t`` through the erfa ``convert`` (floats for a scalar ``t``)."""
        tai1, tai2 = self.jd_tai(t)
        if np.ndim(tai2) == 0:
            a, b = convert(tai1, float(tai2))
            return float(a), float(b)
        a, b = convert(tai1, tai2)
        return a, b

    # --- calendar ------------------------------------------------------------------------------

    def datetime(self, t: float = 0.0) -> _dt.datetime:
        """UTC calendar instant at ``t`` (scalar) as a timezone-aware ``datetime`` (microseconds).

        A leap second (23:59:60) is not representable in ``datetime``; it is clamped to
        23:59:59.999999.
        """
        u1, u2 = self.jd_utc(float(t))
        iy, im, iday, hmsf = erfa.d2dtf("UTC", 6, u1, u2)
        h, m, s, f = (int(x) for x in hmsf)
        if s == 60:
            s, f = 59, 999999
        return _dt.datetime(int(iy), int(im), int(iday), h, m, s, f, tzinfo=_dt.UTC)

    def decimal_year(self, t: ArrayLike = 0.0) -> float | Array:
        """UTC calendar year plus the elapsed fraction of that year (in days of that year)."""
        u1, u2 = self.jd_utc(t)
        iy, _, _, _ = erfa.d2dtf("UTC", 6, u1, u2)
        s1, s2 = erfa.dtf2d("UTC", iy, 1, 1, 0, 0, 0.0)
        e1, e2 = erfa.dtf2d("UTC", iy + 1, 1, 1, 0, 0, 0.0)
        frac = ((u1 - s1) + (u2 - s2)) / ((e1 - s1) + (e2 - s2))
        out = iy + frac
        return float(out) if np.ndim(out) == 0 else np.asarray(out, dtype=float)

    def iso(self, t: float = 0.0) -> str:
        """ISO-8601 UTC string of the instant ``t`` seconds after the epoch."""
        return self.datetime(t).isoformat().replace("+00:00", "Z")

    def __str__(self) -> str:
        return self.iso()


def parse_iso(text: str) -> _dt.datetime:
    """An ISO-8601 time (``"2026-03-20T03:00:00Z"``, ``"...+01:00"``; without a zone: UTC) as an aware
    ``datetime`` in the zone it was written in (not converted: near the calendar's ends the
    conversion overflows, so a caller checks the year first); ``ValueError`` if it is not one.
    The one reading of an epoch text: the scenario validator, the run, a campaign's epoch offsets."""
    iso = text.strip()
    if iso.endswith(("Z", "z")):
        iso = iso[:-1] + "+00:00"
    value = _dt.datetime.fromisoformat(iso)
    return value if value.tzinfo is not None else value.replace(tzinfo=_dt.UTC)


def parse_epoch(value: Epoch | str | _dt.datetime | _dt.date) -> Epoch:
    """Epoch from an ISO-8601 UTC string (``"2026-03-20T03:00:00Z"``), a ``datetime`` or a date.

    Strings and datetimes without a time zone are taken as UTC; aware ones are converted to UTC.
    An :class:`Epoch` is returned unchanged.
    """
    if isinstance(value, Epoch):
        return value
    if isinstance(value, str):
        value = parse_iso(value)
    if isinstance(value, _dt.datetime):
        if value.tzinfo is not None:
            value = value.astimezone(_dt.UTC).replace(tzinfo=None)
    elif isinstance(value, _dt.date):
        value = _dt.datetime(value.year, value.month, value.day)
    else:
        raise TypeError(f"cannot make an Epoch from {type(value).__name__}")
    sec = value.second + value.microsecond * 1e-6
    u1, u2 = erfa.dtf2d("UTC", value.year, value.month, value.day, value.hour, value.minute, sec)
    return Epoch(float(u1), float(u2))
