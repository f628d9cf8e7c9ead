"""Environment of the gravity-gradient Agena: Harris-Priester air, area-moment aerodynamic torque,
the open-loop solar torque series and the residual magnetic torque with compensating moments.

Seed 002, first paper, "System Modeling" and Tables 2-3.  The torque functions are pure (body
vectors in, body torque out, SI); :class:`OrbitEnvironment` samples the attitude-independent part
(field, air velocity and density in **orbit axes**) along the orbit once, and
:class:`EnvironmentTorque` turns it into the body torque for any attitude -- the callable that
:meth:`AgenaPlant.step` takes as ``torque_ext``.

**Harris-Priester** (Montenbruck & Gill, *Satellite Orbits*, 2000, Sect. 3.5.2 and Table 3.8, mean
solar activity; the table agrees with Orekit's ``HarrisPriester``): between the table heights
``h_i <= h < h_i+1`` each of the antapex (minimum) and apex (maximum) densities is exponential,
``rho(h) = rho(h_i) exp((h_i - h) / H)``, ``H = (h_i - h_i+1) / ln(rho(h_i+1) / rho(h_i))``; the
diurnal bulge blends them, ``rho = rho_min + (rho_max - rho_min) cos^n(psi / 2)`` with
``cos^n(psi/2) = ((1 + r_hat . e_b) / 2)^(n/2)``; the bulge apex ``e_b`` has the sun's declination
and a right ascension 30 deg east of the sun's (the density peaks about 2 pm local time); ``n = 2``
for low and 6 for polar orbits.  Heights are above the WGS-84 ellipsoid; the table spans 100-1000 km.

**Aerodynamic torque from area moments** (the paper gives the moments, ft^3, not the law; the law
used here): the drag force ``F = 1/2 C_D rho V^2 A u`` (``u`` the unit velocity of the air relative
to the craft, ``V`` its speed, co-rotating atmosphere) acts at the centre of pressure ``r_cp``, so
``M = r_cp x F = 1/2 C_D rho V^2 (a x u)`` with the area moment ``a = A r_cp`` (m^3), ``C_D = 2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from ..atmosphere import corotating_air_velocity
from ..field import dipole_field_eci, igrf_field_eci
from ..frames import ecef_to_geodetic, eci_to_ecef_matrix
from ..sun import sun_position_eci
from ..timescales import parse_epoch
from ..torques.residual_magnetic import residual_magnetic_torque
from .parameters import Craft, SolarSeries
from .plant import AgenaPlant, body_from_orbit

Array = NDArray[np.float64]

#: Montenbruck & Gill Table 3.8: height (km), antapex density, apex density (kg/m^3).
HARRIS_PRIESTER_TABLE: tuple[tuple[float, float, float], ...] = (
    (100, 4.974e-07, 4.974e-07), (120, 2.490e-08, 2.490e-08), (130, 8.377e-09, 8.710e-09),
    (140, 3.899e-09, 4.059e-09), (150, 2.122e-09, 2.215e-09), (160, 1.263e-09, 1.344e-09),
    (170, 8.008e-10, 8.758e-10), (180, 5.283e-10, 6.010e-10), (190, 3.617e-10, 4.297e-10),
    (200, 2.557e-10, 3.162e-10), (210, 1.839e-10, 2.396e-10), (220, 1.341e-10, 1.853e-10),
    (230, 9.949e-11, 1.455e-10), (240, 7.488e-11, 1.157e-10), (250, 5.709e-11, 9.308e-11),
    (260, 4.403e-11, 7.555e-11), (270, 3.430e-11, 6.182e-11), (280, 2.697e-11, 5.095e-11),
    (290, 2.139e-11, 4.226e-11), (300, 1.708e-11, 3.526e-11), (320, 1.099e-11, 2.511e-11),
    (340, 7.214e-12, 1.819e-11), (360, 4.824e-12, 1.337e-11), (380, 3.274e-12, 9.955e-12),
    (400, 2.249e-12, 7.492e-12), (420, 1.558e-12, 5.684e-12), (440, 1.091e-12, 4.355e-12),
    (460, 7.701e-13, 3.362e-12), (480, 5.474e-13, 2.612e-12), (500, 3.916e-13, 2.042e-12),
    (520, 2.819e-13, 1.605e-12), (540, 2.042e-13, 1.267e-12), (560, 1.488e-13, 1.005e-12),
    (580, 1.092e-13, 7.997e-13), (600, 8.070e-14, 6.390e-13), (620, 6.012e-14, 5.123e-13),
    (640, 4.519e-14, 4.121e-13), (660, 3.430e-14, 3.325e-13), (680, 2.632e-14, 2.691e-13),
    (700, 2.043e-14, 2.185e-13), (720, 1.607e-14, 1.779e-13), (740, 1.281e-14, 1.452e-13),
    (760, 1.036e-14, 1.190e-13), (780, 8.496e-15, 9.776e-14), (800, 7.069e-15, 8.059e-14),
    (840, 4.680e-15, 5.741e-14), (880, 3.200e-15, 4.210e-14), (920, 2.210e-15, 3.130e-14),
    (960, 1.560e-15, 2.360e-14), (1000, 1.150e-15, 1.810e-14),
)
_HP = np.array(HARRIS_PRIESTER_TABLE)
_HP_H = _HP[:, 0] * 1e3
_HP_LOG = np.log(_HP[:, 1:])
BULGE_LAG = math.radians(30.0)
"""Right ascension of the bulge apex east of the sun's (Montenbruck & Gill)."""


def harris_priester_density(height: ArrayLike, r_hat_eci: ArrayLike, sun_hat_eci: ArrayLike, n: float = 6.0) -> Array:
    """Air density (kg/m^3), Harris-Priester with the diurnal bulge (module doc).

    ``height`` (m above the ellipsoid, 100-1000 km), ``r_hat_eci`` the unit position and
    ``sun_hat_eci`` the unit sun direction (eci), broadcast over leading axes."""
    h = np.asarray(height, dtype=float)
    if np.any(h < _HP_H[0]) or np.any(h > _HP_H[-1]):
        raise ValueError("Harris-Priester covers 100-1000 km")
    i = np.clip(np.searchsorted(_HP_H, h, side="right") - 1, 0, len(_HP_H) - 2)
    w = (h - _HP_H[i]) / (_HP_H[i + 1] - _HP_H[i])
    # exponential between the nodes = linear in log(rho)
    log_rho = _HP_LOG[i] + w[..., None] * (_HP_LOG[i + 1] - _HP_LOG[i])
    rho_min, rho_max = np.exp(log_rho[..., 0]), np.exp(log_rho[..., 1])
    s = np.asarray(sun_hat_eci, dtype=float)
    ra, dec = np.arctan2(s[..., 1], s[..., 0]), np.arcsin(np.clip(s[..., 2], -1.0, 1.0))
    apex = np.stack([np.cos(dec) * np.cos(ra + BULGE_LAG), np.cos(dec) * np.sin(ra + BULGE_LAG), np.sin(dec)], -1)
    cos_psi = np.sum(np.asarray(r_hat_eci, dtype=float) * apex, axis=-1)
    bulge = np.clip(0.5 + 0.5 * cos_psi, 0.0, 1.0) ** (0.5 * n)
    return rho_min + (rho_max - rho_min) * bulge


def aerodynamic_torque(area_moment: ArrayLike, air_velocity_body: ArrayLike, density: ArrayLike,
                       drag_coefficient: float = 2.0) -> Array:
    """``M = 1/2 C_D rho V^2 (a x u)`` (module doc): area moment ``a`` (m^3), air velocity relative
    to the craft (body, m/s), density (kg/m^3); N m, body axes, over leading axes."""
    v = np.asarray(air_velocity_body, dtype=float)
    speed = np.linalg.norm(v, axis=-1, keepdims=True)
    q = 0.5 * drag_coefficient * np.asarray(density, dtype=float)[..., None] * speed**2
    return q * np.cross(np.asarray(area_moment, dtype=float), v / speed)


def solar_torque(series: SolarSeries, omega0: float, t_from_node: ArrayLike) -> Array:
    """The open-loop solar torque of Tables 2-3, ``M = c0 + sum(a_n cos n w0 t + b_n sin n w0 t)``,
    N m body axes, ``t`` from the ascending node: shape ``t.shape + (3,)``."""
    t = np.asarray(t_from_node, dtype=float)
    n = np.arange(1, series.cos.shape[1] + 1)
    arg = omega0 * t[..., None] * n
    return series.c0 + np.cos(arg) @ series.cos.T + np.sin(arg) @ series.sin.T


def magnetic_torque(residual_moment: ArrayLike, compensating_moment: ArrayLike, b_body: ArrayLike) -> Array:
    """``(m_residual + m_compensating) x B`` (N m): the craft's residual moment plus the commanded
    compensating magnets (:func:`spacecraft_sim.torques.residual_magnetic.residual_magnetic_torque`)."""
    m = np.asarray(residual_moment, dtype=float) + np.asarray(compensating_moment, dtype=float)
    return residual_magnetic_torque(m, b_body)


@dataclass(frozen=True)
class OrbitEnvironment:
    """The field, air velocity (both orbit axes) and density sampled along the orbit at ``t``
    (uniform spacing; RK4 stage times on the grid are read exactly, others interpolated linearly)."""

    t: Array
    b_orbit: Array
    air_orbit: Array
    density: Array

    @classmethod
    def build(cls, plant: AgenaPlant, t_end: float, spacing: float, *, field: str = "igrf",
              bulge_exponent: float = 6.0) -> OrbitEnvironment:
        """Sample from 0 to ``t_end`` every ``spacing`` s.  ``field``: "igrf" (IGRF-14, degree 13),
        "dipole" (tilted dipole) -- the paper used a twelve-offset-dipole fit of the 1960-70 field."""
        o = plant.craft.orbit
        epoch = parse_epoch(o.epoch)
        t = np.arange(0.0, t_end + 1.5 * spacing, spacing)
        from ..orbit import propagate

        r, v = propagate(plant._elements, t, plant.mu)
        c = plant.orbit_frame_eci(t)  # (N, 3, 3) columns = orbit axes in eci
        m = eci_to_ecef_matrix(epoch, t, exact=False)
        if field == "igrf":
            b = igrf_field_eci(r, t, epoch, eci_to_ecef=m)
        elif field == "dipole":
            b = dipole_field_eci(r, t, epoch)
        else:
            raise ValueError(f"field must be 'igrf' or 'dipole', got {field!r}")
        # Earth's rotation axis (ecef z in eci) at the start: it moves < 1e-6 rad in a few days
        air = corotating_air_velocity(r, v, spin_axis=m[0, 2, :])
        _, _, height = ecef_to_geodetic(np.einsum("nij,nj->ni", m, r))
        sun = sun_position_eci(t, epoch, interpolate=True)
        rho = harris_priester_density(height, r / np.linalg.norm(r, axis=-1, keepdims=True),
                                      sun / np.linalg.norm(sun, axis=-1, keepdims=True), bulge_exponent)
        to_orbit = np.swapaxes(c, -1, -2)
        return cls(t, np.einsum("nij,nj->ni", to_orbit, b), np.einsum("nij,nj->ni", to_orbit, air), rho)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_rows", np.column_stack([self.b_orbit, self.air_orbit, self.density]))
        object.__setattr__(self, "_dt", float(self.t[1] - self.t[0]))

    def at(self, t: float, rows: Array | None = None) -> Array:
        """``[B_orbit (3), air_orbit (3), density]`` at ``t`` (or the row of another table ``rows``
        sampled on the same grid)."""
        u = (t - self.t[0]) / self._dt  # type: ignore[attr-defined]
        i = math.floor(u)
        rows = self._rows if rows is None else rows  # type: ignore[attr-defined]
        if i < 0 or i >= len(self.t) - 1:
            raise ValueError(f"t = {t} s is outside the sampled environment")
        w = u - i
        if w < 1e-9:
            return rows[i]
        return rows[i] * (1.0 - w) + rows[i + 1] * w


@njit(cache=True)
def _torque_kernel(x, row, m_total, area, q_factor, solar):
    """Body torque of :class:`EnvironmentTorque` for rows ``x`` (B, n): ``A`` from ``q``, then
    ``m x (A B_o) + q_factor |v|^2 a x (A v_o)/|v| + solar`` -- the same as :func:`magnetic_torque`,
    :func:`aerodynamic_torque` and :func:`solar_torque` (checked equal in the tests)."""
    n_b = x.shape[0]
    out = np.empty((n_b, 3))
    bo0, bo1, bo2, vo0, vo1, vo2, rho = row[0], row[1], row[2], row[3], row[4], row[5], row[6]
    for b in range(n_b):
        w, qx, qy, qz = x[b, 0], x[b, 1], x[b, 2], x[b, 3]
        a00, a01, a02 = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + w * qz), 2 * (qx * qz - w * qy)
        a10, a11, a12 = 2 * (qx * qy - w * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + w * qx)
        a20, a21, a22 = 2 * (qx * qz + w * qy), 2 * (qy * qz - w * qx), 1 - 2 * (qx * qx + qy * qy)
        b0 = a00 * bo0 + a01 * bo1 + a02 * bo2
        b1 = a10 * bo0 + a11 * bo1 + a12 * bo2
        b2 = a20 * bo0 + a21 * bo1 + a22 * bo2
        v0 = a00 * vo0 + a01 * vo1 + a02 * vo2
        v1 = a10 * vo0 + a11 * vo1 + a12 * vo2
        v2 = a20 * vo0 + a21 * vo1 + a22 * vo2
        k = q_factor * rho * np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        i_m = b if m_total.shape[0] > 1 else 0
        i_a = b if area.shape[0] > 1 else 0
        m0, m1, m2 = m_total[i_m, 0], m_total[i_m, 1], m_total[i_m, 2]
        c0, c1, c2 = area[i_a, 0], area[i_a, 1], area[i_a, 2]
        out[b, 0] = m1 * b2 - m2 * b1 + k * (c1 * v2 - c2 * v1) + solar[0]
        out[b, 1] = m2 * b0 - m0 * b2 + k * (c2 * v0 - c0 * v2) + solar[1]
        out[b, 2] = m0 * b1 - m1 * b0 + k * (c0 * v1 - c1 * v0) + solar[2]
    return out


def ramp_factor(t: float, t_on: float, duration: float) -> float:
    """The share of the compensating moment applied at ``t`` when it is switched on at ``t_on`` over
    ``duration`` s as a raised cosine, ``(1 - cos(pi (t - t_on) / T)) / 2`` (0 before, 1 after;
    ``duration`` 0: a step, full from ``t_on`` on).  Its rate is a half-sine pulse, whose spectrum
    falls as 1/omega^3 instead of the step's 1/omega (docs/agena_compensation.md)."""
    if t < t_on:
        return 0.0
    if duration <= 0.0 or t >= t_on + duration:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * (t - t_on) / duration))


@dataclass(frozen=True)
class SwitchOn:
    """How the compensating moment is applied from ``t_on`` (s): a parameter vector
    ``theta = (m (3), c (3 K))`` gives ``m ramp_factor(t, t_on, ramp) + sum_i c_i p_i(t) e_axis(i)``, the
    constant moment ``m`` switched on over ``ramp`` s, plus ``K = pulses`` raised-cosine pulses per axis
    (``sin^2``, width ``2 span / K``, centred at ``t_on + (i + 1) span / K``: half-overlapping, over
    ``[t_on, t_on + span (1 + 1/K)]``), with which the controller shapes the switch-on so that it does
    not excite the craft's lightly damped 1.37 w0 mode (docs/agena_compensation.md)."""

    t_on: float
    ramp: float = 0.0
    pulses: int = 0
    span: float = 0.0

    @property
    def size(self) -> int:
        return 3 + 3 * self.pulses

    @property
    def shaped(self) -> bool:
        """Whether the moment comes on other than as a step at ``t_on`` (a ramp, or pulses): a run from
        ``t_on`` on needs the switch-on only then (a step is the constant moment)."""
        return self.ramp > 0.0 or self.pulses > 0

    def basis(self, t: float) -> Array:
        """``(3, size)``: the moment at ``t`` is ``basis(t) @ theta``."""
        g = np.zeros((3, self.size))
        g[:, 0:3] = np.eye(3) * ramp_factor(t, self.t_on, self.ramp)
        if self.pulses:
            width = 2.0 * self.span / self.pulses
            for i in range(self.pulses):
                u = (t - self.t_on - i * self.span / self.pulses) / width
                if 0.0 < u < 1.0:
                    g[:, 3 + 3 * i:6 + 3 * i] = np.eye(3) * math.sin(math.pi * u) ** 2
        return g

    def moment(self, t: float, theta: ArrayLike) -> Array:
        """The moment(s) at ``t`` for ``theta`` (size,) or a batch (B, size): (3,) or (B, 3)."""
        return np.asarray(theta, dtype=float) @ self.basis(t).T


class EnvironmentTorque:
    """``torque_ext(t, x)`` for :meth:`AgenaPlant.step`: magnetic + aerodynamic + solar torque.

    ``magnetic_moment``, ``area_moment`` and ``compensating_moment`` may carry a leading batch axis
    matching that of ``x`` (the perturbation runs of the identification).  ``ramp``: ``(t_on, T)``,
    the compensating moment is scaled by :func:`ramp_factor` (off before ``t_on``, a raised cosine
    over ``T`` s, then full); None: always full (a moment already on, or a step at the run's start).
    ``switch_on``: a :class:`SwitchOn`; ``compensating_moment`` then holds its parameters ``theta``
    (size,) or (B, size) (``ramp`` is the shorthand for ``SwitchOn(t_on, T)``)."""

    def __init__(self, craft: Craft, env: OrbitEnvironment, *, magnetic_moment: ArrayLike | None = None,
                 area_moment: ArrayLike | None = None, compensating_moment: ArrayLike = (0.0, 0.0, 0.0),
                 solar: bool = True, ramp: tuple[float, float] | None = None, switch_on: SwitchOn | None = None):
        self.craft, self.env = craft, env
        self.magnetic_moment = np.asarray(craft.magnetic_moment if magnetic_moment is None else magnetic_moment, float)
        self.area_moment = np.asarray(craft.area_moment if area_moment is None else area_moment, float)
        self.compensating_moment = np.asarray(compensating_moment, dtype=float)
        self.solar = solar
        self.switch_on = switch_on if ramp is None else SwitchOn(*ramp)
        self.omega0 = craft.orbit.mean_motion
        self._solar_rows = solar_torque(craft.solar, self.omega0, env.t - craft.orbit.t_node)

    def compensating_at(self, t: float) -> Array:
        """The compensating moment(s) applied at ``t`` (A m^2): (3,) or (B, 3)."""
        if self.switch_on is None:
            return self.compensating_moment
        return self.switch_on.moment(t, self.compensating_moment)

    def __call__(self, t: float, x: Array) -> Array:
        """Compiled path (:func:`_torque_kernel`); :meth:`reference` is the same with the pure functions."""
        row = self.env.at(t)
        solar = self.env.at(t, self._solar_rows) if self.solar else np.zeros(3)
        rows = x.reshape(-1, x.shape[-1])
        m_total = np.atleast_2d(self.magnetic_moment + self.compensating_at(t))
        area = np.atleast_2d(self.area_moment)
        out = _torque_kernel(rows, row, np.ascontiguousarray(m_total), np.ascontiguousarray(area),
                             0.5 * self.craft.drag_coefficient, solar)
        return out.reshape(x.shape[:-1] + (3,))

    def reference(self, t: float, x: Array) -> Array:
        """:meth:`__call__` written with :func:`magnetic_torque`, :func:`aerodynamic_torque` and
        :func:`solar_torque`."""
        row = self.env.at(t)
        a = body_from_orbit(x[..., 0:4])
        b_body = a @ row[0:3]
        air_body = a @ row[3:6]
        torque = magnetic_torque(self.magnetic_moment, self.compensating_at(t), b_body)
        torque = torque + aerodynamic_torque(self.area_moment, air_body, row[6], self.craft.drag_coefficient)
        if self.solar:
            torque = torque + solar_torque(self.craft.solar, self.omega0, t - self.craft.orbit.t_node)
        return torque
