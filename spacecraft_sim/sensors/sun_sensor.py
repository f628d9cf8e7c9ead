"""Sun sensors: a vector sun sensor and the V-slit sun mapper of a spinner.

Sun direction
-------------
Both take ``sun_eci``, the Sun's position relative to the Earth's centre (m, eci), and optionally
the spacecraft position ``r_eci`` (m).  The direction to the Sun is ``unit(sun_eci - r_eci)``
(parallax up to ~5e-5 rad in low orbit); without ``r_eci`` it is ``unit(sun_eci)`` and no eclipse
is detected.  Eclipse: the cylindrical Earth shadow (:func:`spacecraft_sim.sun.shadow_cylindrical`).
The Sun is a point (its 0.27 deg radius is not modelled); the sun mapper times its centre.

V-slit sun mapper (:class:`SunMapper`)
--------------------------------------
Two slit planes through the optical axis ``b`` (body, in the spin plane; default body +x), the spin
axis ``s`` (default body +y; the ARRS spinner):

* slit 0 ("vertical"): plane ``span(b, s)``, normal ``b x s``;
* slit 1 ("tilted"): slit 0 rotated about ``b`` by the tilt ``tau`` (right-handed about ``b``),
  plane ``span(b, a1)`` with ``a1 = cos(tau) s + sin(tau) (b x s)``, normal ``b x a1``.

For a craft spinning at rate ``w`` (rad/s, signed, about ``+s``) and the Sun at elevation ``beta``
above the spin plane (``sin(beta) = u_body . s``), the Sun crosses slit 0 when its spin-plane
azimuth equals the boresight's and slit 1 a time ``dt = t1 - t0`` later with::

    sin(w dt) = tan(beta) tan(tau)   =>   beta = atan(sin(w dt) / tan(tau))

(:meth:`SunMapper.elevation_from_delay`).  Field of view: along-slit half-length ``half_length``
(rad) about the boresight (front crossings only).  The tilted slit sees the Sun up to an elevation
``|beta| = asin(cos(tau) sin(half_length))`` (45 deg for the defaults tau = 35 deg, half_length =
60 deg); the vertical slit up to ``half_length``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import quaternion as quat
from ._common import (
    check_rng,
    in_earth_shadow,
    misalignment_matrix,
    non_negative,
    perturb_unit_vector,
    positive,
    quat4,
    unit,
    vec3,
)
from .transit import Slit, find_transits, v_slits

Array = NDArray[np.float64]
DEFAULT_TILT = math.radians(35.0)
DEFAULT_HALF_LENGTH = math.radians(60.0)

__all__ = ["SunMapper", "SunReading", "SunSensor", "SunTransit", "in_earth_shadow", "sun_line"]


def sun_line(sun_eci: ArrayLike, r_eci: ArrayLike | None = None) -> Array:
    """Unit vector (eci) from the spacecraft at ``r_eci`` (or the Earth's centre) to the Sun."""
    s = vec3(sun_eci, "sun_eci")
    if r_eci is not None:
        s = s - vec3(r_eci, "r_eci")
    return unit(s, "sun direction")


@dataclass(frozen=True)
class SunReading:
    """Sun unit vector in the body frame; the zero vector and ``valid=False`` when not seen."""

    vector: Array
    valid: bool


class SunSensor:
    """Vector sun sensor: unit vector to the Sun in body axes, with angular noise.

    Parameters
    ----------
    rng : numpy.random.Generator
    rate_hz : float
        Sample rate (Hz).
    noise_std : float
        Angular noise (rad, 1 sigma) about each of the two axes perpendicular to the Sun line.
    misalignment : (3,)
        Mounting misalignment rotation vector (rad, body).  For a unit-vector sensor a constant
        bias is such a rotation, so there is no separate bias parameter.
    boresight : (3,)
        Body axis of the sensor's field of view (default +z).
    fov_half_angle : float
        Half-angle (rad) of the conical field of view about the boresight; pi (default) sees the
        whole sphere (a cluster of coarse sensors).
    """

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        rate_hz: float = 10.0,
        noise_std: float = 0.0,
        misalignment: ArrayLike = (0.0, 0.0, 0.0),
        boresight: ArrayLike = (0.0, 0.0, 1.0),
        fov_half_angle: float = math.pi,
    ) -> None:
        self.rng = check_rng(rng)
        self.rate_hz = positive(rate_hz, "rate_hz")
        self.noise_std = non_negative(noise_std, "noise_std")
        self.misalignment = vec3(misalignment, "misalignment")
        self._m = misalignment_matrix(self.misalignment)
        self.boresight = unit(boresight, "boresight")
        self.fov_half_angle = positive(fov_half_angle, "fov_half_angle")

    def _visible(self, u_body: Array, sun_eci: ArrayLike, r_eci: ArrayLike | None) -> bool:
        if r_eci is not None and in_earth_shadow(r_eci, sun_eci):
            return False
        if self.fov_half_angle >= math.pi:
            return True
        return float(u_body @ self.boresight) >= math.cos(self.fov_half_angle)

    def ideal(self, q: ArrayLike, sun_eci: ArrayLike, r_eci: ArrayLike | None = None) -> SunReading:
        """Exact Sun direction in body axes (``dcm(q).T @ u``), invalid in eclipse or out of view."""
        u = quat.dcm(quat4(q)).T @ sun_line(sun_eci, r_eci)
        if not self._visible(u, sun_eci, r_eci):
            return SunReading(np.zeros(3), False)
        return SunReading(u, True)

    def measure(self, q: ArrayLike, sun_eci: ArrayLike, r_eci: ArrayLike | None = None) -> SunReading:
        """Reading of the misaligned sensor with angular noise; draws 3 normal variates."""
        noise = self.rng.standard_normal(3)
        u_true = quat.dcm(quat4(q)).T @ sun_line(sun_eci, r_eci)
        # Read in the actual (misaligned) sensor axes, reported as if they were the nominal ones.
        u = self._m.T @ u_true
        if not self._visible(u, sun_eci, r_eci):
            return SunReading(np.zeros(3), False)
        return SunReading(perturb_unit_vector(u, self.noise_std, noise), True)


@dataclass(frozen=True)
class SunTransit:
    """The Sun crossing slit ``slit_id`` (0 vertical, 1 tilted) at ``time`` (s since epoch)."""

    time: float
    slit_id: int


class SunMapper:
    """V-slit sun mapper of a spinner: Sun transit times of two slits, and the Sun's elevation.

    Parameters
    ----------
    rng : numpy.random.Generator
    rate_hz : float
        Rate (Hz) of the attitude samples the node feeds to :meth:`measure` (one interval per call).
    spin_axis, optical_axis : (3,)
        Body spin axis (default +y) and the mapper's boresight (default +x, in the spin plane).
    tilt : float
        Tilt ``tau`` (rad) of slit 1 from slit 0 about the boresight (default 35 deg).
    half_length : float
        Along-slit half field of view (rad, default 60 deg).
    timing_noise_std : float
        White noise (s, 1 sigma) on each transit time.
    timing_bias : float
        Constant delay (s) added to every transit time.
    misalignment : (3,)
        Mounting misalignment rotation vector (rad, body) of the whole slit assembly.
    max_substep_angle, xtol :
        Root-finding controls of :func:`find_transits` (rad, s).
    """

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        rate_hz: float = 10.0,
        spin_axis: ArrayLike = (0.0, 1.0, 0.0),
        optical_axis: ArrayLike = (1.0, 0.0, 0.0),
        tilt: float = DEFAULT_TILT,
        half_length: float = DEFAULT_HALF_LENGTH,
        timing_noise_std: float = 0.0,
        timing_bias: float = 0.0,
        misalignment: ArrayLike = (0.0, 0.0, 0.0),
        max_substep_angle: float = 0.1,
        xtol: float = 1e-12,
    ) -> None:
        self.rng = check_rng(rng)
        self.rate_hz = positive(rate_hz, "rate_hz")
        self.spin_axis = unit(spin_axis, "spin_axis")
        self.tilt = float(tilt)
        if not 0.0 < abs(self.tilt) < 0.5 * math.pi:
            raise ValueError("tilt must be in (0, pi/2) rad in magnitude")
        self.slits: tuple[Slit, ...] = v_slits(self.spin_axis, optical_axis, (0.0, self.tilt), half_length)
        self.misalignment = vec3(misalignment, "misalignment")
        m = misalignment_matrix(self.misalignment)
        self.actual_slits = tuple(s.rotated(m) for s in self.slits)
        self.timing_noise_std = non_negative(timing_noise_std, "timing_noise_std")
        self.timing_bias = float(timing_bias)
        self.max_substep_angle = positive(max_substep_angle, "max_substep_angle")
        self.xtol = positive(xtol, "xtol")

    def _transits(self, slits, t0, q0, t1, q1, sun_eci, r_eci) -> list[SunTransit]:
        if r_eci is not None and in_earth_shadow(r_eci, sun_eci):
            return []
        u = sun_line(sun_eci, r_eci)[None, :]
        found = find_transits(
            t0, q0, t1, q1, u, slits, max_substep_angle=self.max_substep_angle, xtol=self.xtol
        )
        return [SunTransit(c.time, c.slit_id) for c in found]

    def ideal(
        self,
        t0: float,
        q0: ArrayLike,
        t1: float,
        q1: ArrayLike,
        sun_eci: ArrayLike,
        r_eci: ArrayLike | None = None,
    ) -> list[SunTransit]:
        """Exact transits in ``[t0, t1)`` of the nominal slits (attitude slerped between samples)."""
        return self._transits(self.slits, t0, q0, t1, q1, sun_eci, r_eci)

    def measure(
        self,
        t0: float,
        q0: ArrayLike,
        t1: float,
        q1: ArrayLike,
        sun_eci: ArrayLike,
        r_eci: ArrayLike | None = None,
    ) -> list[SunTransit]:
        """Transits of the misaligned slits with timing bias and noise (one variate per transit)."""
        found = self._transits(self.actual_slits, t0, q0, t1, q1, sun_eci, r_eci)
        out = []
        for tr in found:
            dt = self.timing_bias + self.timing_noise_std * float(self.rng.standard_normal())
            out.append(SunTransit(tr.time + dt, tr.slit_id))
        return out

    def ideal_elevation(self, q: ArrayLike, sun_eci: ArrayLike, r_eci: ArrayLike | None = None) -> float:
        """True Sun elevation ``beta`` (rad) above the spin plane, toward ``+spin_axis``."""
        u = quat.dcm(quat4(q)).T @ sun_line(sun_eci, r_eci)
        return math.asin(max(-1.0, min(1.0, float(u @ self.spin_axis))))

    @staticmethod
    def elevation_from_delay(delay: float, spin_rate: float, tilt: float) -> float:
        """``beta = atan(sin(w dt) / tan(tau))`` for ``dt = t_slit1 - t_slit0`` (s), ``w`` (rad/s)."""
        return math.atan(math.sin(spin_rate * delay) / math.tan(tilt))

    def elevations(self, transits: list[SunTransit], spin_rate: float) -> list[tuple[float, float]]:
        """``(t_slit0, beta)`` for every slit-0 transit paired with the nearest slit-1 transit.

        ``spin_rate`` (rad/s, signed about ``+spin_axis``) is known or estimated from the period
        between successive slit-0 transits.  A pair is accepted within a quarter spin period.
        """
        w = float(spin_rate)
        if w == 0.0:
            raise ValueError("spin_rate must be non-zero")
        window = 0.5 * math.pi / abs(w)
        t_v = np.array([tr.time for tr in transits if tr.slit_id == 0])
        t_t = np.array([tr.time for tr in transits if tr.slit_id == 1])
        out = []
        if t_t.size == 0:
            return out
        for t in np.sort(t_v):
            j = int(np.argmin(np.abs(t_t - t)))
            delay = float(t_t[j] - t)
            if abs(delay) <= window:
                out.append((float(t), self.elevation_from_delay(delay, w, self.tilt)))
        return out
