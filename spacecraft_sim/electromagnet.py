"""Attitude dynamics of an orbiting electromagnet (seed 001, first note: Cohen and Savet).

A homogeneous cylinder carrying a huge dipole along its symmetry axis, on a circular orbit, turned
by the torque ``M x B`` of the geomagnetic field.  Body axes ``(xi, eta, zeta)`` are body
``(x, y, z)``; the dipole and the symmetry axis are body ``eta`` (= +y, as for the project's
spinner), with ``I = diag(I1, I3, I1)``.

The orbit frame of Eq. (1) follows the vehicle: ``x_o`` along-track, ``y_o`` the local vertical
(up), ``z_o = x_o x y_o`` normal to the orbit plane (``-h/|h|``: the frame turns at ``-omega_o``
about ``z_o``, the choice that gives the signs of the note's gyroscopic terms in Eqs. (6)).  The
orbit angle ``phi = omega_o t`` of Eq. (1) is measured from the point of maximum latitude.

Two models: the full nonlinear rigid body under ``M x B`` (:class:`MagnetAttitude`, on
:class:`~spacecraft_sim.dynamics.RigidBody`), and the linearised Eqs. (6) about the dipole on
the local vertical (:class:`LinearisedAttitude`).  Analysis helpers give the misalignment ``psi``
between dipole and field, its swing, and the note's closed forms.

Corrections to the printed note (each derived where it is used):

* Eq. (1): the first line reads ``H_yo ~ 0``; it is ``H_xo ~ 0`` (the text drops ``H_x``).
* Eq. (1) has ``H_yo < 0`` (field pointing down), so the dipole radially *outward* of Fig. 1 is
  the unstable, anti-aligned orientation: Eqs. (6) oscillate only when ``M H_y > 0``.  Here the
  moment is a signed value along ``eta``; a dipole pointing down (negative ``M``) is the stable one.
* Eqs. (6): the dots lost in print (``I_x omega_o beta_dot``, ``I_y beta_ddot``), the gyroscopic
  coefficient, an orbit-rate stiffness and the place of the ``M H_z`` coupling; see
  :class:`LinearisedAttitude`.
* The note's ``omega_o = 2 pi / 5400 s`` is rounded: the 250 nmi orbit's period is 5631 s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ellipk

from . import quaternion as quat
from .constants import DEG, GAUSS, MU_EARTH
from .dynamics import RigidBody, rk4_step
from .frames import lvlh_basis
from .orbit import KeplerElements, circular, elements_to_state, mean_motion
from .torques.residual_magnetic import residual_magnetic_torque

Array = NDArray[np.float64]
FieldFn = Callable[[float], Array]
"""Geomagnetic field (T, eci) as a function of the time since the epoch (s)."""
OrbitFieldFn = Callable[[float], Array]
"""Field (T, orbit frame ``x_o, y_o, z_o``) as a function of the orbit angle ``phi`` (rad)."""

NAUTICAL_MILE = 1852.0
"""m (international nautical mile)."""
POUND_MASS = 0.45359237
"""kg (international avoirdupois pound)."""
ABAMPERE_CM2 = 1.0e-3
"""A m^2 per abampere square centimetre (1 abA = 10 A, 1 cm^2 = 1e-4 m^2)."""

MASS = 150_000.0 * POUND_MASS
"""68,039 kg (the note's 150,000 lb, "6.8 x 10^4 kg")."""
TRANSVERSE_INERTIA = 1.92e5
"""``I1 = I2``, kg m^2, Eq. (2): ``6.8e4 kg x (1.7 m)^2``, about the axes perpendicular to the dipole."""
AXIAL_INERTIA = 3.1e5
"""``I3``, kg m^2, Eq. (2): ``6.8e4 kg x (2.1 m)^2``, about the dipole (symmetry) axis."""
INERTIA = np.diag([TRANSVERSE_INERTIA, AXIAL_INERTIA, TRANSVERSE_INERTIA])
"""Body-frame inertia tensor, dipole along body ``eta`` (= y)."""
DIPOLE_MOMENT = 3.3e9 * ABAMPERE_CM2
"""3.3e6 A m^2: the note's ``3.3 x 10^9 abamp-cm^2`` (``M = B V / 4 pi``, B = 66 kG, a 2-m-diameter
20-cm-thick coil)."""
ALTITUDE = 250.0 * NAUTICAL_MILE
"""463 km."""
INCLINATION = 25.0 * DEG
"""The simulation's orbit inclination, ``lambda_o`` of Eq. (1)."""


def note_orbit() -> KeplerElements:
    """The simulated orbit: circular, 250 nmi, 25 deg, zero node; t = 0 at maximum latitude.

    Keplerian period 5631 s (``omega_o = 1.116e-3 rad/s``); the note rounds it to 5400 s.
    """
    return circular(ALTITUDE, INCLINATION, 0.0, 0.5 * math.pi)


def simplified_field_orbit(phi: ArrayLike, inclination: float = INCLINATION) -> Array:
    """The note's simplified field, Eq. (1), in T, orbit frame ``(x_o, y_o, z_o)``, shape ``(..., 3)``::

        H_xo = 0
        H_yo = -0.7 (1 - sin(lambda_o) cos^2 phi)                       gauss
        H_zo =  0.4 (sin^2 phi + cos(lambda_o) cos^2 phi)               gauss

    with ``phi = omega_o t`` from the point of maximum latitude and ``B = 1e-4 T/G x H`` in vacuum.
    The printed first line names ``H_yo`` twice; the first is ``H_xo`` (the text drops ``H_x``).
    This is the note's fit with the second harmonic of ``phi``, not a dipole (a centred dipole has
    no vertical field at the equator crossing, where this model has its largest ``|H_yo|``).
    ``|B|`` runs from 0.54 G (``phi = 0``) to 0.81 G (``phi = 90 deg``) at 25 deg.
    """
    phi = np.asarray(phi, dtype=float)
    c2 = np.cos(phi) ** 2
    h_y = -0.7 * (1.0 - math.sin(inclination) * c2)
    h_z = 0.4 * (np.sin(phi) ** 2 + math.cos(inclination) * c2)
    return GAUSS * np.stack(np.broadcast_arrays(np.zeros_like(phi), h_y, h_z), axis=-1)


def simplified_field_eci(r: ArrayLike, v: ArrayLike, phi: ArrayLike, inclination: float = INCLINATION) -> Array:
    """Eq. (1) in eci (T) along the states ``r``, ``v`` (m, m/s, shape ``(N, 3)``) at the orbit
    angles ``phi`` (rad from maximum latitude, ``(N,)``): the environment's ``simplified_eq1`` field.

    The orbit axes are those of :class:`OrbitFrame` (``x_o`` along-track, ``y_o`` up, ``z_o = -h``)
    from :func:`~spacecraft_sim.frames.lvlh_basis` of each state, so the field turns with the
    propagated orbit.
    """
    c = lvlh_basis(r, v)  # rows: along-track, -h, nadir
    h = simplified_field_orbit(phi, inclination)
    return h[..., 0, None] * c[..., 0, :] - h[..., 1, None] * c[..., 2, :] + h[..., 2, None] * c[..., 1, :]


@dataclass(frozen=True)
class OrbitFrame:
    """The orbit frame of Eq. (1) along a circular orbit, in eci.

    ``x0``, ``y0`` are ``x_o``, ``y_o`` at t = 0, ``z`` the fixed ``z_o``; ``rate`` is
    ``omega_o`` (rad/s) and ``phase0`` the orbit angle from maximum latitude at t = 0 (rad).
    """

    x0: Array
    y0: Array
    z: Array
    rate: float
    phase0: float

    @classmethod
    def from_elements(cls, el: KeplerElements, mu: float = MU_EARTH) -> OrbitFrame:
        """The frame of a circular orbit, its axes from :func:`~spacecraft_sim.frames.lvlh_basis`.

        LVLH rows are (along-track, ``-h``, nadir), so ``x_o = x_lvlh``, ``y_o = -z_lvlh``,
        ``z_o = y_lvlh``.
        """
        if el.e != 0.0:
            raise ValueError(f"the orbit frame of Eq. (1) needs a circular orbit, got e={el.e}")
        c = lvlh_basis(*elements_to_state(el, mu))
        return cls(c[0], -c[2], c[1], mean_motion(el, mu), el.argp + el.nu0 - 0.5 * math.pi)

    def angle(self, t: float) -> float:
        """Orbit angle ``phi`` from the point of maximum latitude, rad."""
        return self.phase0 + self.rate * t

    def eci_from_orbit(self, t: float) -> Array:
        """Matrix with the orbit axes ``x_o, y_o, z_o`` (eci) as columns at time ``t``."""
        c, s = math.cos(self.rate * t), math.sin(self.rate * t)
        return np.column_stack((c * self.x0 - s * self.y0, s * self.x0 + c * self.y0, self.z))

    def angular_velocity(self) -> Array:
        """The frame's inertial angular velocity in eci, rad/s (``omega_o`` about the orbit normal)."""
        return -self.rate * self.z

    def field_eci(self, field_orbit: OrbitFieldFn) -> FieldFn:
        """An orbit-frame field model as a function of time in eci."""
        return lambda t: self.eci_from_orbit(t) @ field_orbit(self.angle(t))

    def attitude(self, t: float, angles: ArrayLike) -> Array:
        """Attitude (body to eci) turned from the orbit frame by the rotation vector
        ``(alpha, beta, gamma)`` of Eq. (3); the inverse of :meth:`small_angles`."""
        angles = np.asarray(angles, dtype=float)
        angle = float(np.linalg.norm(angles))
        turn = quat.from_axis_angle(angles, angle) if angle > 0.0 else np.array([1.0, 0.0, 0.0, 0.0])
        return quat.normalize(quat.multiply(quat.from_dcm(self.eci_from_orbit(t)), turn))

    def small_angles(self, t: float, q: ArrayLike) -> Array:
        """``(alpha, beta, gamma)`` of Eq. (3): rotation vector from the orbit frame to the body."""
        q_rel = quat.normalize(quat.multiply(quat.conjugate(quat.from_dcm(self.eci_from_orbit(t))), q))
        v = q_rel[1:]
        norm = np.linalg.norm(v)
        return v * (2.0 * math.atan2(norm, q_rel[0]) / norm) if norm > 0.0 else np.zeros(3)


def uniform_field(b_eci: ArrayLike) -> FieldFn:
    """A field constant in time and in inertial space (T, eci)."""
    b = np.asarray(b_eci, dtype=float)
    return lambda _t: b


# --- nonlinear model ---------------------------------------------------------------------------


@dataclass(frozen=True)
class MagnetAttitude:
    """The rigid electromagnet under ``Gamma = M x H`` (the note's "refinement", full nonlinear).

    Euler's equations ``Gamma = dL/dt + omega x L`` of the note are those of
    :class:`~spacecraft_sim.dynamics.RigidBody`; ``moment`` is the signed dipole along body
    ``eta`` (A m^2), ``field_eci`` the field along the trajectory (T, eci).
    """

    body: RigidBody
    moment: float
    field_eci: FieldFn

    @property
    def moment_body(self) -> Array:
        return np.array([0.0, self.moment, 0.0])

    def torque(self, t: float, q: Array) -> Array:
        """``M x B`` in body axes at time ``t`` (s) and attitude ``q`` (body to eci), N m."""
        return residual_magnetic_torque(self.moment_body, quat.rotate_inverse(q, self.field_eci(t)))

    def energy(self, t: float, x: Array) -> float:
        """``0.5 omega . I omega - M . B``, J: conserved when the field is constant in eci."""
        b_body = quat.rotate_inverse(x[:4], self.field_eci(t))
        return self.body.kinetic_energy(x) - float(self.moment_body @ b_body)

    def propagate(self, x0: Array, duration: float, steps: int, t0: float = 0.0) -> tuple[Array, Array]:
        """Fixed-step RK4 from ``t0`` over ``duration`` s: times (steps + 1,) and states (steps + 1, 7).

        The run is one interval of :meth:`RigidBody.rk4_step` starting at the epoch, so the torque
        function sees the time since the epoch.
        """
        h = duration / steps
        out = np.empty((steps + 1, 7))
        out[0] = x0
        for i in range(steps):
            out[i + 1] = self.body.rk4_step(out[i], h, self.torque, t0 + i * h)
        return t0 + h * np.arange(steps + 1), out


def note_magnet(field_eci: FieldFn, moment: float = DIPOLE_MOMENT) -> MagnetAttitude:
    """The note's vehicle (Eq. (2), ``M = 3.3e6 A m^2``) in the field ``field_eci``."""
    return MagnetAttitude(RigidBody(INERTIA), moment, field_eci)


def misaligned_attitude(b: ArrayLike, psi0: float, hinge: ArrayLike, moment: float = 1.0) -> Array:
    """Attitude (body to eci) with the dipole at ``psi0`` from the field ``b``.

    The dipole is ``b`` turned by ``psi0`` about the part of ``hinge`` perpendicular to ``b``;
    body ``xi`` is that hinge axis.  With ``moment < 0`` the dipole points along body ``-eta``.
    """
    b_hat = np.asarray(b, dtype=float) / np.linalg.norm(b)
    hinge = np.asarray(hinge, dtype=float)
    e_xi = hinge - (hinge @ b_hat) * b_hat
    e_xi /= np.linalg.norm(e_xi)
    dipole = math.cos(psi0) * b_hat + math.sin(psi0) * np.cross(e_xi, b_hat)
    e_eta = math.copysign(1.0, moment) * dipole
    return quat.from_dcm(np.column_stack((e_xi, e_eta, np.cross(e_xi, e_eta))))


def initial_state(
    magnet: MagnetAttitude, frame: OrbitFrame, psi0: float, t0: float = 0.0, *, corotating: bool = True
) -> Array:
    """The note's start: the dipole ``psi0`` from the local field (tilted about ``x_o``).

    "All cases were run with zero initial angular momentum": with ``corotating`` (the default)
    zero relative to the orbit frame (the body turns with the frame at ``omega_o``), otherwise
    zero in inertial space.  A body at rest sees the field sweep past at the part
    ``|omega_o x d|`` of the frame rate across the dipole ``d``, and swings with the amplitude
    ``|omega_o x d| / omega_1`` (1.56 deg here) even when aligned: the note's conclusion 2 ("an
    oscillation of a few degrees"), which the co-rotating start does not show (0.3 deg).
    """
    q = misaligned_attitude(magnet.field_eci(t0), psi0, frame.eci_from_orbit(t0)[:, 0], magnet.moment)
    omega = quat.rotate_inverse(q, frame.angular_velocity()) if corotating else np.zeros(3)
    return np.concatenate((q, omega))


def misalignment(x: Array, moment: float, b_eci: Array) -> Array:
    """Angle ``psi`` (rad, in [0, pi]) between the dipole and the field, per sample.

    ``x`` states (N, 7) or (7,), ``b_eci`` fields (N, 3) or (3,).  The note's
    ``psi = asin(sqrt(H_xi^2 + H_zeta^2) / |H|)`` is this angle's sine; ``atan2`` keeps the
    quadrant and the accuracy near 0.
    """
    x2, b2 = np.atleast_2d(x), np.atleast_2d(b_eci)
    b2 = np.broadcast_to(b2, (x2.shape[0], 3))
    sign = math.copysign(1.0, moment)
    psi = np.empty(x2.shape[0])
    for i, (xi, bi) in enumerate(zip(x2, b2, strict=True)):
        b_body = quat.rotate_inverse(xi[:4], bi)
        psi[i] = math.atan2(math.hypot(b_body[0], b_body[2]), sign * b_body[1])
    return psi if np.ndim(x) == 2 else psi[0]


# --- linearised model, Eqs. (6) ----------------------------------------------------------------


@dataclass(frozen=True)
class LinearisedAttitude:
    """Eqs. (3)-(6): small angles ``(alpha, beta, gamma)`` of the body about the orbit frame.

    Re-derived, to first order in the angles, from Euler's equations with
    ``omega = (alpha' + w beta, beta' - w alpha, gamma' - w)`` (the frame turns at ``-w`` about
    ``z_o``, ``w = omega_o``), ``I = diag(I1, I3, I1)`` and the body-axis torque
    ``M e_eta x (H - theta x H)`` with ``theta = (alpha, beta, gamma)``::

        I1 alpha'' + I3 w beta' + [M H_y + (I1 - I3) w^2] alpha = M (H_z + beta H_x)
        I3 beta''  - I3 w alpha'                                = 0
        I1 gamma'' + M H_y gamma                                = M (beta H_z - H_x)

    Against the printed Eqs. (6), each change and its reason:

    * the gyroscopic coefficient is ``I3 w`` (``I_y``), not ``I_x w``, and the ``(I1 - I3) w^2``
      stiffness appears: both come from ``(I_z - I_y) omega_y omega_z``, which is first order
      because ``omega_z`` carries the orbit rate (the note dropped it as "quadratic");
    * Eq. (5)'s ``Gamma_y = M (alpha H_x + gamma H_z)`` is the torque along ``y_o``; along the
      body's symmetry axis the dipole torque is zero, so the ``beta`` equation has no ``M H_z
      gamma`` and the spin ``beta' - w alpha`` is conserved; rotating the torque into body axes
      moves that term to the ``gamma`` equation as ``M H_z beta``;
    * the lost dots of ``beta`` (the text: "beta occurs only by its first and second time-derivatives").

    ``moment`` is signed along ``y_o`` (see the module note: stable when ``M H_y > 0``);
    ``field_orbit`` gives ``H`` (T, orbit frame) at the orbit angle.  State
    ``[alpha, beta, gamma, alpha', beta', gamma']`` (rad, rad/s).
    """

    frame: OrbitFrame
    moment: float
    field_orbit: OrbitFieldFn
    transverse_inertia: float = TRANSVERSE_INERTIA
    axial_inertia: float = AXIAL_INERTIA

    def derivative(self, t: float, x: Array) -> Array:
        alpha, beta, gamma, d_alpha, d_beta, d_gamma = x
        h_x, h_y, h_z = self.field_orbit(self.frame.angle(t))
        w, m = self.frame.rate, self.moment
        i1, i3 = self.transverse_inertia, self.axial_inertia
        dd_alpha = (m * (h_z + beta * h_x) - i3 * w * d_beta - (m * h_y + (i1 - i3) * w * w) * alpha) / i1
        dd_gamma = m * (beta * h_z - h_x - gamma * h_y) / i1
        return np.array([d_alpha, d_beta, d_gamma, dd_alpha, w * d_alpha, dd_gamma])

    def propagate(self, x0: ArrayLike, duration: float, steps: int, t0: float = 0.0) -> tuple[Array, Array]:
        """Fixed-step RK4: times (steps + 1,) and states (steps + 1, 6)."""
        h = duration / steps
        out = np.empty((steps + 1, 6))
        out[0] = x0
        for i in range(steps):
            out[i + 1] = rk4_step(self.derivative, t0 + i * h, out[i], h)
        return t0 + h * np.arange(steps + 1), out


# --- analysis ----------------------------------------------------------------------------------


def natural_frequency(moment: float, field: float, transverse_inertia: float = TRANSVERSE_INERTIA) -> float:
    """Small-angle frequency ``omega_1 = sqrt(M |B| / I1)``, rad/s (the note's ``(M H / I)^(1/2)``).

    The note's ``3.2e-2 rad/s`` is ``|B| = 0.60 G``; along Eq. (1) at 25 deg ``omega_1`` runs from
    3.05e-2 to 3.72e-2 rad/s, against ``omega_o = 1.12e-3 rad/s``.
    """
    return math.sqrt(abs(moment) * field / transverse_inertia)


def pendulum_factor(psi0: float) -> float:
    """Period of a swing of amplitude ``psi0`` over the small-angle period: ``2 K(k) / pi``,
    ``k = sin(psi0 / 2)`` (``scipy.special.ellipk`` takes the parameter ``m = k^2``)."""
    return 2.0 * float(ellipk(math.sin(0.5 * psi0) ** 2)) / math.pi


def hold_stiffness(moment: float, field: float) -> float:
    """Torque per radian of misalignment an attitude hold must supply, ``M |B|``, N m/rad.

    ``|M x B| = M |B| sin(psi)``, so a hold that keeps the dipole off the field by a small ``psi``
    pushes ``M |B|`` per radian; an inertial hold sweeps ``psi`` through every angle once an orbit
    and needs up to ``M |B|`` itself.  The note's "23 kg-m/rad" is ``3.3e6 A m^2 x 0.7 G =
    231 N m/rad = 23.6 kgf m/rad``.
    """
    return abs(moment) * field


@dataclass(frozen=True)
class Oscillation:
    """Swing of ``psi(t)``: ``amplitude`` (rad, largest peak), angular ``frequency`` (rad/s) of
    the swing, and the interpolated peaks."""

    amplitude: float
    frequency: float
    peak_times: Array
    peak_values: Array


def oscillation(t: ArrayLike, psi: ArrayLike) -> Oscillation:
    """Amplitude and frequency of the swing of the dipole about the field from ``psi(t)``.

    ``psi`` is an angle from the field, so it peaks at both ends of a swing (a planar swing gives
    ``psi = |theta|``, a conical one peaks twice per turn of the ellipse): the swing's angular
    frequency is ``pi`` over the mean interval between successive maxima.  Peaks are the interior
    local maxima refined by a parabola through the three samples around each (``t`` evenly spaced).
    """
    t, psi = np.asarray(t, dtype=float), np.asarray(psi, dtype=float)
    i = np.nonzero((psi[1:-1] > psi[:-2]) & (psi[1:-1] >= psi[2:]))[0] + 1
    if i.size < 2:
        raise ValueError("fewer than two maxima of psi: the series is shorter than a swing")
    y0, y1, y2 = psi[i - 1], psi[i], psi[i + 1]
    shift = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2)  # vertex, in samples; the curvature is < 0
    times = t[i] + shift * (t[i + 1] - t[i])
    values = y1 - 0.25 * (y0 - y2) * shift
    frequency = math.pi * (times.size - 1) / (times[-1] - times[0])
    return Oscillation(float(values.max()), frequency, times, values)
