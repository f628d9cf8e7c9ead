"""Rigid-body attitude motion: Euler's equations with a full inertia tensor and quaternion kinematics.

Seed 000, Appendix ("Vehicle Model"): the body rates obey Euler's equations and the attitude is
carried in Euler symmetric parameters.  Here, with the inertia tensor ``I`` (body frame, kg m^2),
an external torque ``T`` (body, N m) and an optional internal angular momentum ``h`` of momentum
devices (CMGs, wheels; body, N m s) with its rate ``h_dot``::

    I omega_dot = T - omega x (I omega + h) - h_dot
    q_dot       = 0.5 q (x) [0, omega]

The state vector is ``x = [q_w, q_x, q_y, q_z, omega_x, omega_y, omega_z]``.  Integration is the
classical fixed-step Runge-Kutta 4 (deterministic: the same inputs give the same bits), with the
quaternion renormalised after each step.  The integration step is a setting of its own, separate
from the interval at which the nodes exchange messages (an exchange interval carries an integer
number of integration steps).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import quaternion as quat
from .vec3 import cross

Array = NDArray[np.float64]
TorqueFn = Callable[[float, Array], Array]
"""Torque (body, N m) as a function of the time since the start of the interval (s) and the
attitude quaternion at that instant (for holds defined in the inertial frame)."""


@dataclass(frozen=True)
class RigidBody:
    """A rigid body with inertia tensor ``inertia`` (body frame, kg m^2)."""

    inertia: Array

    def __post_init__(self) -> None:
        inertia = np.array(self.inertia, dtype=float)
        if inertia.shape != (3, 3):
            raise ValueError(f"inertia must be 3x3, got shape {inertia.shape}")
        if not np.allclose(inertia, inertia.T, rtol=0.0, atol=1e-12 * np.abs(inertia).max()):
            raise ValueError("inertia must be symmetric")
        object.__setattr__(self, "inertia", inertia)
        object.__setattr__(self, "_inverse", np.linalg.inv(inertia))

    def omega_dot(
        self,
        omega: ArrayLike,
        torque: ArrayLike,
        h_internal: ArrayLike | None = None,
        h_internal_dot: ArrayLike | None = None,
    ) -> Array:
        """Euler's equations ``I w' = T - w x (I w + h) - h'`` (seed 000, Appendix)."""
        omega = np.asarray(omega, dtype=float)
        momentum = self.inertia @ omega
        if h_internal is not None:
            momentum = momentum + np.asarray(h_internal, dtype=float)
        rhs = np.asarray(torque, dtype=float) - cross(omega, momentum)
        if h_internal_dot is not None:
            rhs = rhs - np.asarray(h_internal_dot, dtype=float)
        return self._inverse @ rhs  # type: ignore[attr-defined]

    def derivative(self, x: Array, torque: ArrayLike) -> Array:
        """Time derivative of the state ``x = [q, omega]`` under ``torque``."""
        return np.concatenate((quat.derivative(x[:4], x[4:]), self.omega_dot(x[4:], torque)))

    def rk4_step(self, x: Array, dt: float, torque: TorqueFn, s0: float = 0.0) -> Array:
        """One classical RK4 step of length ``dt`` from interval time ``s0``; quaternion renormalised."""
        k1 = self.derivative(x, torque(s0, x[:4]))
        x2 = x + 0.5 * dt * k1
        k2 = self.derivative(x2, torque(s0 + 0.5 * dt, x2[:4]))
        x3 = x + 0.5 * dt * k2
        k3 = self.derivative(x3, torque(s0 + 0.5 * dt, x3[:4]))
        x4 = x + dt * k3
        k4 = self.derivative(x4, torque(s0 + dt, x4[:4]))
        out = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        out[:4] /= np.linalg.norm(out[:4])
        return out

    def propagate(self, x: Array, interval: float, substeps: int, torque: TorqueFn) -> Array:
        """Integrate over ``interval`` seconds in ``substeps`` equal RK4 steps."""
        if substeps < 1:
            raise ValueError("substeps must be >= 1")
        h = interval / substeps
        for i in range(substeps):
            x = self.rk4_step(x, h, torque, i * h)
        return x

    # --- invariants ------------------------------------------------------------------------
    def angular_momentum_inertial(self, x: Array) -> Array:
        """``H = C(q) I omega`` in the inertial frame, N m s."""
        return quat.dcm(x[:4]) @ (self.inertia @ x[4:])

    def kinetic_energy(self, x: Array) -> float:
        """``0.5 omega . I omega``, J."""
        return 0.5 * float(x[4:] @ self.inertia @ x[4:])


Derivative = Callable[[float, Array], Array]
"""``f(t, x)`` of a first-order system ``x' = f(t, x)``."""


def rk4_step(f: Derivative, t: float, x: Array, h: float) -> Array:
    """One classical Runge-Kutta 4 step of ``x' = f(t, x)`` from ``t`` over ``h`` (the generic form
    of :meth:`RigidBody.rk4_step`, which also renormalises its quaternion), for any first-order
    system (the tether of seed 001)."""
    k1 = f(t, x)
    k2 = f(t + 0.5 * h, x + 0.5 * h * k1)
    k3 = f(t + 0.5 * h, x + 0.5 * h * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def state(q: ArrayLike, omega: ArrayLike) -> Array:
    """State vector from an attitude quaternion (body to inertial) and a body rate."""
    return np.concatenate((quat.normalize(q), np.asarray(omega, dtype=float)))


def constant_torque(torque: ArrayLike) -> TorqueFn:
    """Zero-order hold of one torque over the interval."""
    t = np.asarray(torque, dtype=float)
    return lambda _s, _q: t


def linear_torque(previous: ArrayLike, current: ArrayLike, previous_interval: float) -> TorqueFn:
    """First-order extrapolation from the torques at the last two exchange times.

    ``T(s) = T_k + (T_k - T_{k-1}) s / dt_{k-1}``: a second-order accurate hold of a torque that
    depends on the state, using only values already computed (the lock-step never waits on the
    future).
    """
    cur = np.asarray(current, dtype=float)
    slope = (cur - np.asarray(previous, dtype=float)) / previous_interval
    return lambda s, _q: cur + slope * s


def linear_inertial_torque(
    previous: ArrayLike, q_previous: ArrayLike, current: ArrayLike, q_current: ArrayLike, previous_interval: float
) -> TorqueFn:
    """First-order extrapolation of the torque in the **inertial** frame, applied in the body.

    The environmental torques of a spinner turn with the body at the spin rate when seen in the
    body, but change slowly (at the orbit rate) in inertial space, so extrapolating there keeps a
    long exchange interval accurate: ``T_I(s) = T_I,k + (T_I,k - T_I,k-1) s / dt``, applied as
    ``C(q(s))^T T_I(s)`` with the attitude ``q(s)`` of the integrator's stage.
    """
    cur = quat.rotate(q_current, current)
    slope = (cur - quat.rotate(q_previous, previous)) / previous_interval
    return lambda s, q: quat.rotate_inverse(q, cur + slope * s)


HOLDS = ("linear", "linear_inertial", "zoh")


def torque_hold(
    kind: str, previous: tuple[Array, Array] | None, current: tuple[Array, Array], interval: float
) -> TorqueFn:
    """The torque over the next exchange interval from ``(torque_body, q)`` at the last two
    exchange times (``previous`` is None at the first step: zero-order hold)."""
    if kind not in HOLDS:
        raise ValueError(f"torque hold must be one of {HOLDS}, got {kind!r}")
    if previous is None or kind == "zoh":
        return constant_torque(current[0])
    if kind == "linear":
        return linear_torque(previous[0], current[0], interval)
    return linear_inertial_torque(previous[0], previous[1], current[0], current[1], interval)


# --- closed form: torque-free axisymmetric body ------------------------------------------------


@dataclass(frozen=True)
class AxisymmetricFreeMotion:
    """Torque-free motion of a body with ``I = diag(It, Ia, It)`` (symmetry axis body y).

    Body frame: ``omega_y`` is constant and the transverse rate rotates at
    ``lam = (Ia - It) / It * omega_y`` (about +y when ``lam > 0``)::

        omega_x + i omega_z = (omega_x0 + i omega_z0) exp(-i lam t)

    Inertial frame: the symmetry axis cones about the fixed ``H`` at the constant nutation angle
    ``arctan(It w_t / (Ia w_y))`` with the precession rate ``|H| / It``.
    """

    transverse_inertia: float
    axial_inertia: float
    omega0: Array

    def body_rate(self, t: float | Array) -> Array:
        it, ia = self.transverse_inertia, self.axial_inertia
        wx0, wy0, wz0 = np.asarray(self.omega0, dtype=float)
        lam = (ia - it) / it * wy0
        c = (wx0 + 1j * wz0) * np.exp(-1j * lam * np.asarray(t, dtype=float))
        return np.stack([np.real(c), np.full_like(np.real(c), wy0), np.imag(c)], axis=-1)

    def nutation_angle(self) -> float:
        it, ia = self.transverse_inertia, self.axial_inertia
        wx0, wy0, wz0 = np.asarray(self.omega0, dtype=float)
        return float(np.arctan2(it * np.hypot(wx0, wz0), ia * wy0))

    def precession_rate(self) -> float:
        it, ia = self.transverse_inertia, self.axial_inertia
        wx0, wy0, wz0 = np.asarray(self.omega0, dtype=float)
        h = np.sqrt((it * wx0) ** 2 + (ia * wy0) ** 2 + (it * wz0) ** 2)
        return float(h / it)
