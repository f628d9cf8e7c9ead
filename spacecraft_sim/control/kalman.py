"""Extended Kalman filter of a spinner's spin-axis error from sampled horizon-sensor roll errors.

Seed 002, second paper ("A Magnetic Attitude Control System for an Axisymmetric Spinning
Spacecraft"): the only attitude measurements are sampled roll errors of the spin axis; a Kalman
filter turns them into estimates of the yaw error and of the attitude rates.  The model and its
derivation are in ``docs/magnetic_controller.md``; in short:

Orbit frame (the paper's local frame, Fig. 1): ``x_l = r/|r|`` (radial, outward), ``z_l = h/|h|``
(orbit normal), ``y_l = z_l x x_l`` (along-track).  It turns about ``z_l`` at the true-anomaly rate
``f_dot = |h| / r^2`` (time-varying on an eccentric orbit).

State (gnomonic coordinates of the spin axis about the orbit normal, in the orbit frame)::

    s = (X x_l + Y y_l + z_l) / sqrt(1 + X^2 + Y^2)
    x = [X, Y, D_x, D_y]

``X`` and ``Y`` are the radial and along-track tilts of the spin axis (``roll = asin(s . z_o) =
asin(-X / n)``, ``yaw = asin(Y / n)``, ``n = sqrt(1 + X^2 + Y^2)``); ``D`` is the drift rate of
``(X, Y)`` caused by unmodelled torques (rad/s), constant in inertial axes.

Dynamics: an inertially fixed vector's components in the turning frame rotate by ``-df``, so over
a step from ``t_k`` to ``t_{k+1}`` with ``df = f(t_{k+1}) - f(t_k)`` (exact for any ``f_dot(t)``)::

    [X, Y]_{k+1} = R(df) ([X, Y]_k + D_k dt + du_k),   D_{k+1} = R(df) D_k
    R(a) = [[cos a, sin a], [-sin a, cos a]]

with ``du_k`` the known change of ``(X, Y)`` produced by the commanded torque (``ds/dt = T_perp / H``,
``H = I_axial * spin_rate``), mapped into gnomonic coordinates.  Process noise: white angular
acceleration noise on ``D`` (spectral density ``q_drift``, rad^2/s^3) and white rate noise on
``(X, Y)`` (``q_angle``, rad^2/s), isotropic in the plane (so invariant under ``R``).

Measurement: ``roll = asin(-X / n) + v``, ``v ~ N(0, roll_sigma^2)``; linearised at the predicted
state (EKF), Joseph-form covariance update.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..constants import MU_EARTH
from ..orbit import KeplerElements, solve_kepler, true_to_mean_anomaly
from ._vec import cross

Array = NDArray[np.float64]

__all__ = [
    "OrbitGeometry",
    "SpinAxisKalmanFilter",
    "gnomonic_from_unit",
    "roll_from_gnomonic",
    "unit_from_gnomonic",
    "yaw_from_gnomonic",
]


class OrbitGeometry:
    """True anomaly, its rate and the orbit-frame axes of a two-body ellipse (the controller's
    on-board ephemeris; the same elements as the plant's orbit)."""

    def __init__(self, elements: KeplerElements, mu: float = MU_EARTH) -> None:
        self.el = elements
        self.mu = float(mu)
        self.n = math.sqrt(mu / elements.a**3)
        self.m0 = true_to_mean_anomaly(elements.nu0, elements.e)
        e = elements.e
        self.p = elements.a * (1.0 - e * e)
        self.h = math.sqrt(mu * self.p)
        # perifocal axes P (perigee), Q, W (orbit normal) in eci
        co, so = math.cos(elements.raan), math.sin(elements.raan)
        ci, si = math.cos(elements.i), math.sin(elements.i)
        cw, sw = math.cos(elements.argp), math.sin(elements.argp)
        self.P = np.array([co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si])
        self.Q = np.array([-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si])
        self.W = cross(self.P, self.Q)

    def true_anomaly(self, t: ArrayLike) -> Array:
        """Unwrapped true anomaly ``f(t)`` (rad, continuous in ``t``); a float for a float ``t``."""
        e = self.el.e
        if isinstance(t, (float, int)):
            return self._true_anomaly_scalar(float(t))
        m = self.m0 + self.n * np.asarray(t, dtype=float)
        big_e = solve_kepler(m, e)
        f = 2.0 * np.arctan2(
            math.sqrt(1.0 + e) * np.sin(0.5 * big_e), math.sqrt(1.0 - e) * np.cos(0.5 * big_e)
        )
        # solve_kepler keeps E in M's branch; bring f into the same revolution as E
        return f + 2.0 * np.pi * np.round((big_e - f) / (2.0 * np.pi))

    def _true_anomaly_scalar(self, t: float) -> float:
        e = self.el.e
        m = self.m0 + self.n * t
        rev = math.floor((m + math.pi) / (2.0 * math.pi))
        mr = m - 2.0 * math.pi * rev
        big_e = mr + 0.85 * e * math.copysign(1.0, math.sin(mr))
        for _ in range(50):
            d = (big_e - e * math.sin(big_e) - mr) / (1.0 - e * math.cos(big_e))
            big_e -= d
            if abs(d) < 1e-15:
                break
        f = 2.0 * math.atan2(
            math.sqrt(1.0 + e) * math.sin(0.5 * big_e), math.sqrt(1.0 - e) * math.cos(0.5 * big_e)
        )
        return f + 2.0 * math.pi * rev

    def radius(self, f: ArrayLike) -> Array:
        return self.p / (1.0 + self.el.e * np.cos(np.asarray(f, dtype=float)))

    def f_dot(self, f: ArrayLike) -> Array:
        """``f_dot = h / r^2`` (rad/s)."""
        r = self.radius(f)
        return self.h / (r * r)

    def orbit_axes(self, f: float) -> Array:
        """Rows ``x_l, y_l, z_l`` in eci at true anomaly ``f`` (``v_orbit = C @ v_eci``)."""
        c, s = math.cos(f), math.sin(f)
        out = np.empty((3, 3))
        out[0] = c * self.P + s * self.Q
        out[1] = -s * self.P + c * self.Q
        out[2] = self.W
        return out


def unit_from_gnomonic(x: float, y: float) -> Array:
    """Spin axis ``(X, Y, 1) / n`` (orbit-frame components) of the gnomonic coordinates."""
    v = np.array([x, y, 1.0])
    return v / np.linalg.norm(v)


def gnomonic_from_unit(u: ArrayLike) -> tuple[float, float]:
    """``(X, Y) = (u_x / u_z, u_y / u_z)``; ``u`` in orbit-frame components, ``u_z > 0``."""
    u = np.asarray(u, dtype=float)
    if u[2] <= 0.0:
        raise ValueError("spin axis is 90 deg or more from the orbit normal: no gnomonic coordinates")
    return float(u[0] / u[2]), float(u[1] / u[2])


def roll_from_gnomonic(x: float, y: float) -> float:
    """Horizon-sensor roll error ``asin(s . z_o) = asin(-X / n)`` (rad)."""
    return math.asin(-x / math.sqrt(1.0 + x * x + y * y))


def yaw_from_gnomonic(x: float, y: float) -> float:
    """Yaw error ``asin(s . y_l) = asin(Y / n)`` (rad): the along-track tilt, unseen by the roll sensor."""
    return math.asin(y / math.sqrt(1.0 + x * x + y * y))


def _rot(a: float) -> Array:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s], [-s, c]])


@dataclass
class FilterUpdate:
    """One measurement update: innovation (rad), its variance ``S`` (rad^2) and ``nis = nu^2 / S``."""

    innovation: float
    variance: float
    nis: float
    accepted: bool


class SpinAxisKalmanFilter:
    """EKF of ``x = [X, Y, D_x, D_y]`` (module doc).

    Parameters
    ----------
    geometry : OrbitGeometry
    t0 : float
        Time (s since the epoch) of ``x0``.
    x0, p0 : (4,), (4, 4)
        Initial state and covariance.
    roll_sigma : float
        Roll measurement noise (rad, 1 sigma): sensor noise plus the nutation the sampled body axis
        shows about the angular momentum.
    q_angle : float
        White-noise spectral density (rad^2/s) on the rates of ``X, Y``.
    q_drift : float
        White-noise spectral density (rad^2/s^3) on the drift rates ``D``.
    gate : float or None
        Innovations with ``nu^2 / S > gate`` are rejected (None: accept all).
    """

    def __init__(
        self,
        geometry: OrbitGeometry,
        t0: float,
        x0: ArrayLike,
        p0: ArrayLike,
        *,
        roll_sigma: float,
        q_angle: float = 0.0,
        q_drift: float = 0.0,
        gate: float | None = None,
    ) -> None:
        self.geometry = geometry
        self.t = float(t0)
        self.f = float(geometry.true_anomaly(self.t))
        self.x = np.array(x0, dtype=float).reshape(4)
        self.P = np.array(p0, dtype=float).reshape(4, 4)
        self.roll_sigma = float(roll_sigma)
        self.q_angle = float(q_angle)
        self.q_drift = float(q_drift)
        self.gate = gate

    # --- model ---------------------------------------------------------------------------
    @staticmethod
    def gnomonic_increment(x: float, y: float, du_orbit: ArrayLike) -> Array:
        """``(dX, dY)`` for a small change ``du`` of the unit spin axis (orbit-frame components).

        ``X = u_x / u_z`` -> ``dX = (du_x - X du_z) / u_z`` (the part of ``du`` along ``u`` drops out
        to first order as ``du`` of a unit vector is perpendicular to it).
        """
        du = np.asarray(du_orbit, dtype=float)
        u = unit_from_gnomonic(x, y)
        du = du - u * float(u @ du)
        return np.array([(du[0] - x * du[2]) / u[2], (du[1] - y * du[2]) / u[2]])

    def transition(self, dt: float, df: float) -> tuple[Array, Array]:
        """``(Phi, Q)`` of one step of length ``dt`` over which the true anomaly advances ``df``."""
        r = _rot(df)
        phi = np.zeros((4, 4))
        phi[:2, :2] = r
        phi[:2, 2:] = r * dt
        phi[2:, 2:] = r
        qa, qd = self.q_angle, self.q_drift
        q11 = qa * dt + qd * dt**3 / 3.0
        q12 = qd * dt**2 / 2.0
        q22 = qd * dt
        q = np.zeros((4, 4))
        q[:2, :2] = q11 * np.eye(2)
        q[:2, 2:] = q12 * np.eye(2)
        q[2:, :2] = q12 * np.eye(2)
        q[2:, 2:] = q22 * np.eye(2)
        return phi, q

    def predict(self, t_new: float, du_orbit: ArrayLike | None = None) -> None:
        """Propagate to ``t_new``; ``du_orbit``: known change of the unit spin axis over the step
        from the commanded torque, ``(T_perp / H) dt`` in orbit-frame components at the old time."""
        dt = float(t_new) - self.t
        if dt < 0.0:
            raise ValueError("the filter only propagates forward")
        if dt == 0.0:
            return
        f_new = float(self.geometry.true_anomaly(t_new))
        df = f_new - self.f
        phi, q = self.transition(dt, df)
        x = self.x.copy()
        if du_orbit is not None:
            x[:2] += self.gnomonic_increment(x[0], x[1], du_orbit)
        self.x = phi @ x
        self.P = phi @ self.P @ phi.T + q
        self.P = 0.5 * (self.P + self.P.T)
        self.t = float(t_new)
        self.f = f_new

    @staticmethod
    def measurement_jacobian(x: ArrayLike) -> Array:
        """``d roll / d x`` of ``roll = asin(-X / n)``."""
        xx, yy = float(x[0]), float(x[1])
        n = math.sqrt(1.0 + xx * xx + yy * yy)
        g = -xx / n
        dg_dx = -(1.0 + yy * yy) / n**3
        dg_dy = xx * yy / n**3
        k = 1.0 / math.sqrt(max(1e-12, 1.0 - g * g))
        return np.array([dg_dx * k, dg_dy * k, 0.0, 0.0])

    def update(self, roll: float, sigma: float | None = None) -> FilterUpdate:
        """Measurement update with a roll-error sample (rad) taken at the filter's time."""
        sig = self.roll_sigma if sigma is None else float(sigma)
        h = self.measurement_jacobian(self.x)
        nu = float(roll) - roll_from_gnomonic(self.x[0], self.x[1])
        s = float(h @ self.P @ h) + sig * sig
        nis = nu * nu / s
        if self.gate is not None and nis > self.gate:
            return FilterUpdate(nu, s, nis, False)
        k = (self.P @ h) / s
        self.x = self.x + k * nu
        i_kh = np.eye(4) - np.outer(k, h)
        self.P = i_kh @ self.P @ i_kh.T + sig * sig * np.outer(k, k)
        return FilterUpdate(nu, s, nis, True)

    # --- outputs -------------------------------------------------------------------------
    @property
    def roll(self) -> float:
        return roll_from_gnomonic(self.x[0], self.x[1])

    @property
    def yaw(self) -> float:
        return yaw_from_gnomonic(self.x[0], self.x[1])

    def spin_axis_orbit(self) -> Array:
        """Estimated spin axis, orbit-frame components."""
        return unit_from_gnomonic(self.x[0], self.x[1])

    def spin_axis_eci(self) -> Array:
        return self.geometry.orbit_axes(self.f).T @ self.spin_axis_orbit()

    def inertial_error(self) -> Array:
        """``(X, Y)`` rotated to the inertial tangent axes (P, Q at f = 0): the error the pointing
        law removes, in axes that do not turn."""
        return _rot(-self.f) @ self.x[:2]

    def inertial_drift(self) -> Array:
        return _rot(-self.f) @ self.x[2:]
