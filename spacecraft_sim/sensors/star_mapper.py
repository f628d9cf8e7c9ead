"""Passive scanned star mapper of a spinner (seed 000: the ARRS star mapper gives transit times).

Geometry (see :mod:`spacecraft_sim.sensors.transit`): the optical axis ``b`` lies in the spin plane
(default body +x; spin axis body +y), and each slit is a plane through ``b``; slit ``k`` is the
"vertical" slit ``span(b, s)`` rotated about ``b`` by ``slit_tilts[k]`` (rad).  As the craft spins,
each catalogue star brighter than ``limiting_magnitude`` whose direction crosses a slit plane at an
along-slit angle within ``half_length`` of the optical axis gives a transit: time, star id,
magnitude, slit id.  Transit times are found between two successive attitude samples by slerp and
``brentq`` (:func:`~spacecraft_sim.sensors.transit.find_transits`) to ``xtol`` (default 1e-12 s).

Star directions are the catalogue's J2000 unit vectors used directly as eci directions: no proper
motion after J2000, no aberration, no parallax.  Optional exclusions: a star behind the Earth's
disk (plus ``earth_margin``) when ``r_eci`` is given, and a star within ``sun_exclusion_angle`` of
the Sun when ``sun_eci`` is given.  The argument order is the sun mapper's and the sun sensor's:
``(t0, q0, t1, q1, sun_eci, r_eci)`` (the Sun's position, then the craft's, both eci, m).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from importlib import resources
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..constants import R_EARTH
from ._common import (
    check_rng,
    misalignment_matrix,
    non_negative,
    positive,
    unit,
    vec3,
)
from .transit import Slit, find_transits, v_slits

Array = NDArray[np.float64]

__all__ = ["StarCatalogue", "StarMapper", "Transit", "load_catalogue", "radec_to_unit"]

CATALOGUE_RESOURCE = "data/bright_stars.csv"
DEFAULT_SLIT_TILTS = (0.0, math.radians(30.0))
DEFAULT_HALF_LENGTH = math.radians(5.0)


class StarCatalogue(NamedTuple):
    """Star catalogue as arrays: ``unit_vectors`` (N, 3) eci (J2000), ``magnitudes`` (N,) V,
    ``ids`` (N,) int, ``names`` tuple of N str."""

    unit_vectors: Array
    magnitudes: Array
    ids: NDArray[np.int64]
    names: tuple[str, ...]

    @property
    def size(self) -> int:
        """Number of stars."""
        return int(self.ids.size)

    def brighter_than(self, magnitude: float) -> StarCatalogue:
        """The stars with ``magnitude <= magnitude``."""
        keep = self.magnitudes <= magnitude
        return StarCatalogue(
            self.unit_vectors[keep],
            self.magnitudes[keep],
            self.ids[keep],
            tuple(n for n, k in zip(self.names, keep, strict=True) if k),
        )


def radec_to_unit(ra: ArrayLike, dec: ArrayLike) -> Array:
    """Unit vectors (..., 3) in eci of right ascension and declination (rad)."""
    ra = np.asarray(ra, dtype=float)
    dec = np.asarray(dec, dtype=float)
    return np.stack([np.cos(dec) * np.cos(ra), np.cos(dec) * np.sin(ra), np.sin(dec)], axis=-1)


def load_catalogue(max_magnitude: float | None = None) -> StarCatalogue:
    """The packaged bright-star catalogue (``spacecraft_sim/data/bright_stars.csv``, 108 stars from
    the Hipparcos catalogue via PyEphem; see ``data/README.md``), optionally cut at ``max_magnitude``."""
    text = resources.files("spacecraft_sim").joinpath(CATALOGUE_RESOURCE).read_text(encoding="utf-8")
    rows = list(csv.DictReader(io.StringIO(text)))
    ids = np.array([int(r["id"]) for r in rows], dtype=np.int64)
    ra = np.radians([float(r["ra_deg"]) for r in rows])
    dec = np.radians([float(r["dec_deg"]) for r in rows])
    mags = np.array([float(r["vmag"]) for r in rows])
    cat = StarCatalogue(radec_to_unit(ra, dec), mags, ids, tuple(r["name"] for r in rows))
    return cat if max_magnitude is None else cat.brighter_than(max_magnitude)


@dataclass(frozen=True)
class Transit:
    """A star transit: ``time`` (s since epoch), catalogue ``star_id``, ``magnitude``, ``slit_id``."""

    time: float
    star_id: int
    magnitude: float
    slit_id: int


class StarMapper:
    """Slit star mapper of a spinner: transits of catalogue stars across its slits.

    Parameters
    ----------
    rng : numpy.random.Generator
    catalogue : StarCatalogue or None
        Stars to observe (default :func:`load_catalogue`).
    rate_hz : float
        Rate (Hz) of the attitude samples the node feeds to :meth:`measure` (one interval per call).
    spin_axis, optical_axis : (3,)
        Body spin axis (default +y) and optical axis (default +x, in the spin plane).
    slit_tilts : sequence of float
        Tilt (rad) of each slit about the optical axis from the vertical slit (default (0, 30 deg):
        a V pair).  Slit ids are the indices into this sequence.
    half_length : float
        Along-slit half field of view (rad, default 5 deg).
    limiting_magnitude : float
        Faintest V magnitude detected (default 3.5).
    timing_noise_std, timing_bias : float
        White noise (s, 1 sigma) on and constant delay (s) of each transit time.
    magnitude_noise_std : float
        White noise (mag) on the reported magnitude.
    misalignment : (3,)
        Mounting misalignment rotation vector (rad, body) of the slit assembly.
    earth_margin : float
        Extra angle (rad) around the Earth's disk in which stars are occulted (needs ``r_eci``).
    sun_exclusion_angle : float
        Stars closer than this to the Sun (rad) are not detected (needs ``sun_eci``; 0 disables).
    max_substep_angle, xtol :
        Root-finding controls (rad, s).
    """

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        catalogue: StarCatalogue | None = None,
        rate_hz: float = 10.0,
        spin_axis: ArrayLike = (0.0, 1.0, 0.0),
        optical_axis: ArrayLike = (1.0, 0.0, 0.0),
        slit_tilts: ArrayLike = DEFAULT_SLIT_TILTS,
        half_length: float = DEFAULT_HALF_LENGTH,
        limiting_magnitude: float = 3.5,
        timing_noise_std: float = 0.0,
        timing_bias: float = 0.0,
        magnitude_noise_std: float = 0.0,
        misalignment: ArrayLike = (0.0, 0.0, 0.0),
        earth_margin: float = 0.0,
        sun_exclusion_angle: float = 0.0,
        max_substep_angle: float = 0.1,
        xtol: float = 1e-12,
    ) -> None:
        self.rng = check_rng(rng)
        self.rate_hz = positive(rate_hz, "rate_hz")
        self.spin_axis = unit(spin_axis, "spin_axis")
        self.slit_tilts = tuple(float(t) for t in np.atleast_1d(slit_tilts))
        self.slits: tuple[Slit, ...] = v_slits(self.spin_axis, optical_axis, self.slit_tilts, half_length)
        self.misalignment = vec3(misalignment, "misalignment")
        m = misalignment_matrix(self.misalignment)
        self.actual_slits = tuple(s.rotated(m) for s in self.slits)
        self.limiting_magnitude = float(limiting_magnitude)
        cat = load_catalogue() if catalogue is None else catalogue
        self.catalogue = cat.brighter_than(self.limiting_magnitude)
        self.timing_noise_std = non_negative(timing_noise_std, "timing_noise_std")
        self.timing_bias = float(timing_bias)
        self.magnitude_noise_std = non_negative(magnitude_noise_std, "magnitude_noise_std")
        self.earth_margin = non_negative(earth_margin, "earth_margin")
        self.sun_exclusion_angle = non_negative(sun_exclusion_angle, "sun_exclusion_angle")
        self.max_substep_angle = positive(max_substep_angle, "max_substep_angle")
        self.xtol = positive(xtol, "xtol")

    def _visible_mask(self, sun_eci: ArrayLike | None, r_eci: ArrayLike | None) -> NDArray[np.bool_]:
        u = self.catalogue.unit_vectors
        keep = np.ones(self.catalogue.size, dtype=bool)
        if r_eci is not None:
            r = vec3(r_eci, "r_eci")
            rho = math.asin(min(1.0, R_EARTH / float(np.linalg.norm(r))))
            nadir = -r / np.linalg.norm(r)
            keep &= u @ nadir < math.cos(min(math.pi, rho + self.earth_margin))
        if sun_eci is not None and self.sun_exclusion_angle > 0.0:
            sun = vec3(sun_eci, "sun_eci") - (0.0 if r_eci is None else vec3(r_eci, "r_eci"))
            keep &= u @ unit(sun, "sun direction") < math.cos(self.sun_exclusion_angle)
        return keep

    def _transits(self, slits, t0, q0, t1, q1, sun_eci, r_eci) -> list[Transit]:
        idx = np.flatnonzero(self._visible_mask(sun_eci, r_eci))
        found = find_transits(
            t0,
            q0,
            t1,
            q1,
            self.catalogue.unit_vectors[idx],
            slits,
            max_substep_angle=self.max_substep_angle,
            xtol=self.xtol,
        )
        cat = self.catalogue
        return [
            Transit(c.time, int(cat.ids[idx[c.index]]), float(cat.magnitudes[idx[c.index]]), c.slit_id)
            for c in found
        ]

    def ideal(
        self,
        t0: float,
        q0: ArrayLike,
        t1: float,
        q1: ArrayLike,
        sun_eci: ArrayLike | None = None,
        r_eci: ArrayLike | None = None,
    ) -> list[Transit]:
        """Exact transits in ``[t0, t1)`` through the nominal slits, sorted by time."""
        return self._transits(self.slits, t0, q0, t1, q1, sun_eci, r_eci)

    def measure(
        self,
        t0: float,
        q0: ArrayLike,
        t1: float,
        q1: ArrayLike,
        sun_eci: ArrayLike | None = None,
        r_eci: ArrayLike | None = None,
    ) -> list[Transit]:
        """Transits through the misaligned slits, with timing bias and noise and magnitude noise.

        Two normal variates per transit (time, magnitude), drawn in order of true time; the result
        is sorted by reported time.
        """
        out = []
        for tr in self._transits(self.actual_slits, t0, q0, t1, q1, sun_eci, r_eci):
            dt_noise, mag_noise = self.rng.standard_normal(2)
            out.append(
                Transit(
                    tr.time + self.timing_bias + self.timing_noise_std * float(dt_noise),
                    tr.star_id,
                    tr.magnitude + self.magnitude_noise_std * float(mag_noise),
                    tr.slit_id,
                )
            )
        out.sort(key=lambda tr: tr.time)
        return out
