"""Large-angle (acquisition) pointing of the spinner: a spin-axis estimate valid at any attitude,
a cross-product precession law, and the hysteresis hand-over to the paper's filter.

Derivation and choices: ``docs/magnetic_controller.md``, section 12.  In short:

Estimator (:class:`SpinAxisVectorFilter`).  The state is the spin axis itself, ``s`` in eci (three
components, not gnomonic coordinates), which is inertially fixed except for the known torque and
small disturbances.  Both measurements the controller has are *linear* in it, at any attitude:

* magnetometer: the body field's component along the body spin axis, ``b_body . s_body``, equals
  ``B(t) . s`` with ``B(t)`` the on-board reference field in eci (it does not depend on the spin
  phase);
* horizon scanner, when its reading is valid (the scan cone meets the Earth): ``sin(roll) = s . z_o(t)``
  with ``z_o = -r/|r|`` the nadir.

So a linear Kalman filter with time-varying measurement rows ``B(t)``, ``z_o(t)`` cannot diverge by
linearisation, whatever the error (0 to 180 deg).  The unit norm is not imposed (a pseudo-measurement
linearised at an early, wrong estimate locks in the wrong sign of the component the measurements do
not yet see); the three components are found from the measurements alone.  The field's direction
turns twice per orbit and has an out-of-plane part (inclination and dipole tilt), so the three
components are observable in a fraction of an orbit, and the sign of ``s . W`` (axis near the orbit
normal or near its opposite) comes from the out-of-plane field, which the roll sensor alone could
never give (``s`` and its mirror in the orbit plane have the same roll history).

Law (:func:`acquisition_torque`, :func:`precession_dipole`).  The torque that turns ``s`` toward the
orbit normal ``W`` along the great circle, ``T = H (theta / tau) d``, ``d`` the unit tangent at ``s``
toward ``W`` (any tangent at the antipode); of it the part along ``n = B_t x s / |B_t|`` -- the only
precession direction free of a spin torque -- is made by the least dipole (cross-product law
``m = B x T_n / |B|^2``), an axial part and a transverse part along the field normal to the spin axis,
which the magnetometer measures in the body: spin-synchronous commutation without a sun or star
sensor.  The progress is ``|T| (n . d)^2 >= 0``: never away from the normal, and as ``B`` turns
over the orbit ``n`` sweeps the tangent plane.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._vec import cross

Array = NDArray[np.float64]

__all__ = [
    "AcquisitionLogic",
    "LargeAngleMode",
    "SpinAxisVectorFilter",
    "acquisition_torque",
    "precession_dipole",
]


class SpinAxisVectorFilter:
    """Linear Kalman filter of the spin axis ``s`` (eci, 3 components) from scalar measurements
    ``z = h . s + v`` (module doc).

    ``q_rate`` (rad^2/s): white-noise spectral density of the axis's rate from unmodelled torques
    (isotropic).  The prior ``x0 = 0``, ``P0 = I / 3`` is that of a direction uniform on the sphere:
    no knowledge of the attitude at all.
    """

    def __init__(self, t0: float, *, q_rate: float, x0: ArrayLike | None = None, p0: ArrayLike | None = None) -> None:
        self.t = float(t0)
        self.q_rate = float(q_rate)
        self.x = np.zeros(3) if x0 is None else np.array(x0, dtype=float).reshape(3)
        self.P = np.eye(3) / 3.0 if p0 is None else np.array(p0, dtype=float).reshape(3, 3)

    def predict(self, t_new: float, du: ArrayLike | None = None) -> None:
        """Propagate to ``t_new``; ``du``: the known change of the axis from the commanded torque,
        ``(T_perp / H) dt`` in eci."""
        dt = float(t_new) - self.t
        if dt < 0.0:
            raise ValueError("the filter only propagates forward")
        if du is not None:
            self.x = self.x + np.asarray(du, dtype=float)
        self.P = self.P + self.q_rate * dt * np.eye(3)
        self.t = float(t_new)

    def update(self, h: ArrayLike, z: float, var: float) -> float:
        """Scalar update with ``z = h . s + v``, ``v ~ N(0, var)``; returns the NIS ``nu^2 / S``."""
        h = np.asarray(h, dtype=float)
        ph = self.P @ h
        s = float(h @ ph) + float(var)
        nu = float(z) - float(h @ self.x)
        k = ph / s
        self.x = self.x + k * nu
        self.P = self.P - np.outer(k, ph)  # (I - k h) P, symmetric because ph = P h
        self.P = 0.5 * (self.P + self.P.T)
        return nu * nu / s

    @property
    def axis(self) -> Array:
        """The estimated spin axis (the state normalised, eci); zero before any information."""
        n = float(np.linalg.norm(self.x))
        return self.x / n if n > 0.0 else np.zeros(3)

    def sigma(self) -> float:
        """Largest 1-sigma error (rad for a unit axis) of the estimate: the square root of the largest
        eigenvalue of ``P`` (the state is not constrained to the sphere, so every direction counts)."""
        return math.sqrt(max(0.0, float(np.linalg.eigvalsh(self.P)[-1])))


def acquisition_torque(s: Array, target: Array, h: float, time_constant: float,
                       reference: Array) -> tuple[Array, float]:
    """Desired torque (eci, N m) turning the unit axis ``s`` toward the unit ``target`` along the great
    circle at the rate ``theta / time_constant``, and ``theta`` (rad).

    ``T = H (theta / tau) d`` with ``d`` the unit tangent at ``s`` toward ``target``; within 1 deg of the
    antipode (where ``d`` is undefined) ``d`` is the tangent toward ``reference`` (any fixed vector
    normal to ``target``).
    """
    c = float(np.clip(s @ target, -1.0, 1.0))
    theta = math.acos(c)
    d = target - c * s
    if float(np.linalg.norm(d)) < math.sin(math.radians(1.0)) and c < 0.0:
        d = reference - float(reference @ s) * s
    n = float(np.linalg.norm(d))
    if n == 0.0:
        return np.zeros(3), theta
    return (h * theta / time_constant / n) * d, theta


def precession_dipole(torque_eci: Array, b_eci: Array, s_eci: Array, b_body: Array, s_body: Array,
                      min_transverse: float = 0.05) -> tuple[Array, Array]:
    """Least dipole giving the part of ``T`` (eci) along ``n = e1 x s`` -- the one torque direction
    that precesses the spin axis without a spin torque -- in the body: ``(m_body, m_eci)``.

    With ``e1 = B_t / |B_t|`` (the field normal to the spin axis) and ``B = B_s s + |B_t| e1``, the
    dipoles that give a torque normal to ``s`` *and* to the spin axis's spin are those in the plane
    of ``s`` and ``e1``; the least one for ``T_n = T . n`` is ``m = B x (T_n n) / |B|^2 = T_n (B_s e1 -
    |B_t| s) / |B|^2`` (``m x B = T_n n``): an axial part and a transverse part along the measured
    transverse field (the commutation: ``e1`` in the body is the magnetometer's field normal to the
    spin axis, no spin-phase sensor needed).  The torque along ``e1`` would need a transverse dipole
    along ``n``, which is also the spin-speed dipole of section 5: it is left to the spin loop.
    If the field is within ``asin(min_transverse)`` of the spin axis ``n`` is undefined: zero.
    """
    b2 = float(b_eci @ b_eci)
    b_s = float(b_eci @ s_eci)
    bt_i = b_eci - b_s * s_eci
    bt_b = b_body - float(b_body @ s_body) * s_body
    ni, nb = float(np.linalg.norm(bt_i)), float(np.linalg.norm(bt_b))
    if b2 < 1e-30 or ni < min_transverse * math.sqrt(b2) or nb < min_transverse * float(np.linalg.norm(b_body)):
        return np.zeros(3), np.zeros(3)
    e1 = bt_i / ni
    t_n = float(torque_eci @ cross(e1, s_eci))
    c_s, c_e = -t_n * ni / b2, t_n * b_s / b2
    return c_s * s_body + c_e * bt_b / nb, c_s * s_eci + c_e * e1


class AcquisitionLogic:
    """The pointing side of the modes: ``acquiring`` (large angle, this module's law) or not (the
    paper's filter and minimum-energy law), from the vector filter's estimate with hysteresis.

    Enter acquisition when the estimated angle to the orbit normal exceeds ``enter`` (rad) and the
    estimate's direction uncertainty is below ``sigma_max``; leave it (hand-over) when the angle is
    below ``exit`` with the same confidence.  ``step`` returns ``(acquiring, handed_over)``.
    """

    def __init__(self, enter: float, exit_: float, sigma_max: float) -> None:
        if not 0.0 < exit_ < enter:
            raise ValueError("need 0 < exit < enter")
        self.enter, self.exit, self.sigma_max = float(enter), float(exit_), float(sigma_max)
        self.acquiring = False

    def __call__(self, theta: float, sigma: float) -> tuple[bool, bool]:
        if sigma >= self.sigma_max:
            return self.acquiring, False
        if not self.acquiring and theta > self.enter:
            self.acquiring = True
        elif self.acquiring and theta < self.exit:
            self.acquiring = False
            return False, True
        return self.acquiring, False


class LargeAngleMode:
    """The large-angle side of the controller: the vector filter, fed every control step, the
    hysteresis, the torque intents in flight (eci; the latency convention of the paper's filter) and
    the hand-over state.  ``p``: the controller's :class:`ControllerParams`."""

    def __init__(self, p: Any, t0: float) -> None:
        self.p = p
        self.vf = SpinAxisVectorFilter(t0, q_rate=p.acquisition_q_rate)
        self.logic = AcquisitionLogic(p.acquisition_enter, p.acquisition_exit, p.acquisition_sigma_max)
        self.intents: deque = deque(np.zeros(3) for _ in range(p.latency_steps + 2))

    def observe(self, t: float, roll: float | None, z_o: Array | None, b_body: Array, omega: Array,
                s_body: Array, b_ref: Array, h: float, target: Array) -> tuple[bool, bool]:
        """Propagate with the eci torque that acted over the last interval (``h``: the angular momentum
        it acted on), update with the magnetometer's axial field (``b_ref``: the reference field in eci
        at ``t``) and the roll (``z_o``: nadir in eci), then the modes: ``(acquiring, handed_over)``.

        Variances: the magnetometer's noise plus the field model's relative error, the roll's noise;
        both plus half the squared nutation angle (the body axis the sensors see cones about ``H``)."""
        p, vf = self.p, self.vf
        torque = self.intents.popleft()
        u = vf.axis
        vf.predict(t, (torque - float(torque @ u) * u) * ((t - vf.t) / h))
        ws = float(omega @ s_body)
        wt = omega - ws * s_body
        nut2 = 0.5 * (p.transverse_inertia * float(np.linalg.norm(wt)) / (p.axial_inertia * abs(ws) + 1e-30)) ** 2
        b2 = float(b_ref @ b_ref)
        vf.update(b_ref, float(b_body @ s_body), p.magnetometer_sigma**2 + (p.acquisition_field_error**2 + nut2) * b2)
        if roll is not None and z_o is not None:
            vf.update(z_o, math.sin(roll), math.cos(roll) ** 2 * (p.roll_sigma**2 + nut2))
        theta = math.acos(max(-1.0, min(1.0, float(vf.axis @ target))))
        return self.logic(theta, vf.sigma())

    def filter_start(self, c_orbit: Array, drift_sigma: float) -> tuple[Array, Array]:
        """``(x0, P0)`` of the paper's filter from the vector filter: gnomonic coordinates
        ``X = s_x / s_z``, ``Y = s_y / s_z`` (orbit frame ``c_orbit @ s``) and their covariance by the
        Jacobian, inflated 4 times (the vector filter ignores the field model's correlated error) and
        floored at 0.5 deg; zero drift with ``drift_sigma``."""
        x, y, z = c_orbit @ self.vf.x
        jac = np.array([[1.0 / z, 0.0, -x / z**2], [0.0, 1.0 / z, -y / z**2]]) @ c_orbit
        p0 = np.zeros((4, 4))
        p0[:2, :2] = 4.0 * jac @ self.vf.P @ jac.T + math.radians(0.5) ** 2 * np.eye(2)
        p0[2:, 2:] = drift_sigma**2 * np.eye(2)
        return np.array([x / z, y / z, 0.0, 0.0]), p0
