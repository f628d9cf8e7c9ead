"""Horizon (Earth) sensors: roll and pitch of a three-axis craft, roll error of a spinner.

Frames and angles
-----------------
**LVLH (orbit) frame** of the spacecraft at ``r_eci``, ``v_eci`` (:func:`lvlh_matrix`, the same
frame as :func:`spacecraft_sim.frames.lvlh_basis`), the orbit reference frame of seed 002 (first
paper: "unit velocity vector, unit negative orbital angular velocity vector, unit gravity
vector")::

    z_o = -r / |r|              nadir (toward the Earth's centre; spherical Earth)
    y_o = -h / |h|, h = r x v   negative orbit normal
    x_o = y_o x z_o             along-track; equals v / |v| on a circular orbit

**Sensor frame** of :class:`HorizonSensor`, fixed in the body: ``z_s`` = the ``boresight`` body
axis that should point at nadir (default body +z), ``x_s`` = the ``roll_axis`` body axis that
should point along-track (default body +x), ``y_s = z_s x x_s`` the pitch axis (default body +y),
which should point along ``y_o`` (negative orbit normal).

**Roll and pitch** are those of the 3-2-1 sequence from LVLH to the sensor frame,
``C_sensor_from_lvlh = R_x(roll) R_y(pitch) R_z(yaw)`` (frame rotations as in
:func:`spacecraft_sim.quaternion.frame_rotation`): yaw about ``z_o``, then pitch about the displaced
y axis (~ the orbit-normal axis), then roll about the sensor x axis (~ the along-track axis).  The
nadir unit vector in sensor axes is then ``n_s = (-sin(pitch), sin(roll) cos(pitch),
cos(roll) cos(pitch))``, which does not depend on yaw -- the Earth's disk carries no yaw
information -- so the sensor reads::

    pitch = atan2(-n_x, sqrt(n_y^2 + n_z^2))   in [-pi/2, pi/2]
    roll  = atan2(n_y, n_z)                    in (-pi, pi]

Positive pitch turns the boresight toward +x_o (forward); positive roll turns it toward -y_o (the
orbit normal).  The model is geometric: a spherical Earth whose centre the sensor finds exactly
(no oblateness, horizon radiance or sun/moon interference).

**Spinner** (:class:`SpinnerHorizonSensor`, seed 002 second paper, where the only attitude
measurements are sampled horizon-sensor roll errors of a craft whose spin axis should be normal to
the orbit plane).  The measured angle is the *nadir angle* ``eta`` of the spin axis ``s`` (body
``spin_axis``, default body +y as for the ARRS spinner), the angle between ``s`` and nadir::

    eta = angle(s, -r)        roll error = pi/2 - eta = asin(s . z_o)

zero when the spin axis lies in the local horizontal plane (normal to the local vertical, which is
the case when it is the orbit normal), positive when the spin axis tilts toward nadir.  How a
scanner measures it: a narrow infrared (bolometer) field of view mounted at angle ``gamma``
(``mount_angle``) from the spin axis sweeps a cone of half-angle ``gamma`` once per spin; it sees
the Earth's horizon at "Earth-in" and "Earth-out" times ``t_in``, ``t_out`` and the Earth chord
``2 * lam = spin_rate * (t_out - t_in)``.  Spherical trigonometry in the triangle (spin axis, nadir,
horizon crossing) gives::

    cos(rho) = cos(gamma) cos(eta) + sin(gamma) sin(eta) cos(lam),   sin(rho) = R_earth / |r|

(:func:`earth_chord_half_width`, :func:`nadir_angle_from_chord`), from which ``eta`` and the roll
error follow.  The chord is defined only when the scan cone meets the Earth, ``|eta - gamma| <
rho`` (else the reading is invalid).  A single scanner with ``gamma = 90 deg`` gives ``|roll|``
only (eta and pi - eta have the same chord); flight hardware uses a canted scanner or a pair at
``90 deg +- delta``; the model returns the signed roll error such a pair delivers, with Gaussian
noise of standard deviation ``noise_std`` on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import quaternion as quat
from ..constants import R_EARTH
from ..frames import lvlh_basis
from ._common import (
    check_rng,
    misalignment_matrix,
    noise_per_axis,
    non_negative,
    per_axis,
    positive,
    quat4,
    unit,
    vec3,
)

Array = NDArray[np.float64]


def lvlh_matrix(r_eci: ArrayLike, v_eci: ArrayLike) -> Array:
    """``C_eci_from_lvlh``: columns are the LVLH axes ``x_o, y_o, z_o`` in eci (see module doc).

    The transpose of :func:`spacecraft_sim.frames.lvlh_basis` (same frame definition).
    """
    r = vec3(r_eci, "r_eci")
    v = vec3(v_eci, "v_eci")
    unit(r, "r_eci")
    if np.linalg.norm(np.cross(r, v)) == 0.0:
        raise ValueError("r_eci and v_eci are parallel: no orbit plane")
    return lvlh_basis(r, v).T


def sensor_axes(boresight: ArrayLike, roll_axis: ArrayLike) -> Array:
    """Matrix whose columns are the sensor axes ``x_s, y_s, z_s`` in body coordinates."""
    z = unit(boresight, "boresight")
    x = unit(roll_axis, "roll_axis")
    if abs(float(x @ z)) > 1e-9:
        raise ValueError("roll_axis must be perpendicular to the boresight")
    x = x - (x @ z) * z
    x = x / np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def roll_pitch_from_nadir(n_sensor: ArrayLike) -> tuple[float, float]:
    """``(roll, pitch)`` (rad) from the nadir direction in sensor axes (module doc)."""
    n = np.asarray(n_sensor, dtype=float)
    pitch = math.atan2(-n[0], math.hypot(n[1], n[2]))
    roll = math.atan2(n[1], n[2])
    return roll, pitch


def attitude_from_lvlh_euler321(
    r_eci: ArrayLike,
    v_eci: ArrayLike,
    roll: float,
    pitch: float,
    yaw: float = 0.0,
    axes: ArrayLike | None = None,
) -> Array:
    """Attitude quaternion (body -> eci) whose sensor frame has these 3-2-1 angles to LVLH.

    ``axes`` is the :func:`sensor_axes` matrix (default identity: sensor frame = body frame).
    """
    s = np.eye(3) if axes is None else np.asarray(axes, dtype=float)
    c_sensor_from_lvlh = (
        quat.frame_rotation(0, roll) @ quat.frame_rotation(1, pitch) @ quat.frame_rotation(2, yaw)
    )
    c_body_from_lvlh = s @ c_sensor_from_lvlh
    return quat.from_dcm(lvlh_matrix(r_eci, v_eci) @ c_body_from_lvlh.T)


@dataclass(frozen=True)
class HorizonReading:
    """Roll and pitch (rad) of the sensor frame against LVLH; NaN when ``valid`` is False."""

    roll: float
    pitch: float
    valid: bool


class HorizonSensor:
    """Horizon sensor of a three-axis (Earth-pointing) craft: roll and pitch against LVLH.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the noise (seeded by the scenario).
    rate_hz : float
        Sample rate (Hz) at which the node calls :meth:`measure`.
    noise_std : float or (2,)
        Standard deviation (rad) of the white noise on (roll, pitch).
    bias : float or (2,)
        Constant bias (rad) added to (roll, pitch).
    misalignment : (3,)
        Mounting misalignment rotation vector (rad, body; see ``_common``).
    boresight, roll_axis : (3,)
        Body axes that should point at nadir and along-track (defaults body +z, +x).
    max_angle : float or None
        Linear range (rad): the reading is invalid when ``|roll|`` or ``|pitch|`` exceeds it
        (None: always valid).
    """

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        rate_hz: float = 10.0,
        noise_std: float | ArrayLike = 0.0,
        bias: float | ArrayLike = 0.0,
        misalignment: ArrayLike = (0.0, 0.0, 0.0),
        boresight: ArrayLike = (0.0, 0.0, 1.0),
        roll_axis: ArrayLike = (1.0, 0.0, 0.0),
        max_angle: float | None = None,
    ) -> None:
        self.rng = check_rng(rng)
        self.rate_hz = positive(rate_hz, "rate_hz")
        self.noise_std = noise_per_axis(noise_std, 2)
        self.bias = per_axis(bias, 2)
        self.misalignment = vec3(misalignment, "misalignment")
        self.axes = sensor_axes(boresight, roll_axis)
        self.actual_axes = misalignment_matrix(self.misalignment) @ self.axes
        self.max_angle = None if max_angle is None else positive(max_angle, "max_angle")

    def _angles(self, axes: Array, q: ArrayLike, r_eci: ArrayLike) -> tuple[float, float]:
        nadir_body = quat.dcm(quat4(q)).T @ (-unit(r_eci, "r_eci"))
        return roll_pitch_from_nadir(axes.T @ nadir_body)

    def ideal(self, q: ArrayLike, r_eci: ArrayLike, v_eci: ArrayLike | None = None) -> HorizonReading:
        """Exact roll and pitch of the nominal sensor frame (``v_eci`` is not needed: yaw-free)."""
        roll, pitch = self._angles(self.axes, q, r_eci)
        return HorizonReading(roll, pitch, True)

    def measure(self, q: ArrayLike, r_eci: ArrayLike, v_eci: ArrayLike | None = None) -> HorizonReading:
        """Reading of the misaligned sensor plus bias plus noise; draws 2 normal variates."""
        noise = self.rng.standard_normal(2)
        roll, pitch = self._angles(self.actual_axes, q, r_eci)
        roll, pitch = np.array([roll, pitch]) + self.bias + self.noise_std * noise
        valid = self.max_angle is None or (abs(roll) <= self.max_angle and abs(pitch) <= self.max_angle)
        if not valid:
            return HorizonReading(math.nan, math.nan, False)
        return HorizonReading(float(roll), float(pitch), True)


# --- spinner ------------------------------------------------------------------------------------


def earth_angular_radius(r_eci: ArrayLike, radius: float = R_EARTH) -> float:
    """``rho = asin(R / |r|)`` (rad), the Earth's angular radius seen from ``r_eci``."""
    d = float(np.linalg.norm(vec3(r_eci, "r_eci")))
    if d <= radius:
        raise ValueError("spacecraft is inside the Earth")
    return math.asin(radius / d)


def earth_chord_half_width(nadir_angle: float, mount_angle: float, rho: float) -> float:
    """Half the Earth chord ``lam`` (rad of spin phase) swept by a scanner; NaN if it misses.

    ``cos(rho) = cos(gamma) cos(eta) + sin(gamma) sin(eta) cos(lam)``.
    """
    den = math.sin(mount_angle) * math.sin(nadir_angle)
    if den == 0.0:
        return math.nan
    c = (math.cos(rho) - math.cos(mount_angle) * math.cos(nadir_angle)) / den
    if not -1.0 <= c <= 1.0:
        return math.nan
    return math.acos(c)


def nadir_angle_from_chord(half_width: float, mount_angle: float, rho: float) -> tuple[float, float]:
    """Both nadir angles ``eta`` (rad, ascending) that give the Earth chord half-width ``lam``.

    Solves ``A cos(eta) + B sin(eta) = cos(rho)`` with ``A = cos(gamma)``, ``B = sin(gamma)
    cos(lam)``; a second scanner (or a prior) picks the branch.  NaNs where there is no solution.
    """
    a = math.cos(mount_angle)
    b = math.sin(mount_angle) * math.cos(half_width)
    r = math.hypot(a, b)
    c = math.cos(rho) / r
    if not -1.0 <= c <= 1.0:
        return math.nan, math.nan
    delta = math.atan2(b, a)
    w = math.acos(c)
    return tuple(sorted((delta - w, delta + w)))  # type: ignore[return-value]


@dataclass(frozen=True)
class SpinnerHorizonReading:
    """Roll error and nadir angle of the spin axis (rad), Earth chord half-width (rad of spin)."""

    roll: float
    nadir_angle: float
    chord_half_width: float
    valid: bool


class SpinnerHorizonSensor:
    """Horizon scanner of a spinner: nadir angle of the spin axis -> roll error (module doc).

    Parameters
    ----------
    rng : numpy.random.Generator
    rate_hz : float
        Sample rate (Hz); a scanner gives one reading per spin (3 rpm: 0.05 Hz).
    noise_std : float
        Standard deviation (rad) of the white noise on the roll error.
    bias : float
        Constant roll-error bias (rad), e.g. from horizon radiance or scanner mounting.
    spin_axis : (3,)
        Body axis of the spin (default +y, the ARRS spinner).
    mount_angle : float
        Angle ``gamma`` (rad) of the scanner's line of sight from the spin axis (default pi/2).
    earth_radius : float
        Radius (m) of the Earth's horizon sphere (default R_EARTH; add the CO2 layer height if wanted).
    """

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        rate_hz: float = 0.05,
        noise_std: float = 0.0,
        bias: float = 0.0,
        spin_axis: ArrayLike = (0.0, 1.0, 0.0),
        mount_angle: float = 0.5 * math.pi,
        earth_radius: float = R_EARTH,
    ) -> None:
        self.rng = check_rng(rng)
        self.rate_hz = positive(rate_hz, "rate_hz")
        self.noise_std = non_negative(noise_std, "noise_std")
        self.bias = float(bias)
        self.spin_axis = unit(spin_axis, "spin_axis")
        self.mount_angle = float(mount_angle)
        if not 0.0 < self.mount_angle < math.pi:
            raise ValueError("mount_angle must be in (0, pi)")
        self.earth_radius = positive(earth_radius, "earth_radius")

    def nadir_angle(self, q: ArrayLike, r_eci: ArrayLike) -> float:
        """True nadir angle ``eta`` (rad, [0, pi]) of the spin axis."""
        s = quat.dcm(quat4(q)) @ self.spin_axis
        n = -unit(r_eci, "r_eci")
        return math.atan2(float(np.linalg.norm(np.cross(s, n))), float(s @ n))

    def _reading(self, eta: float, r_eci: ArrayLike) -> SpinnerHorizonReading:
        rho = earth_angular_radius(r_eci, self.earth_radius)
        lam = earth_chord_half_width(eta, self.mount_angle, rho)
        valid = not math.isnan(lam)
        return SpinnerHorizonReading(0.5 * math.pi - eta, eta, lam, valid)

    def ideal(self, q: ArrayLike, r_eci: ArrayLike, v_eci: ArrayLike | None = None) -> SpinnerHorizonReading:
        """Exact roll error ``pi/2 - eta``; invalid when the scan cone misses the Earth."""
        return self._reading(self.nadir_angle(q, r_eci), r_eci)

    def measure(
        self, q: ArrayLike, r_eci: ArrayLike, v_eci: ArrayLike | None = None
    ) -> SpinnerHorizonReading:
        """Roll error with bias and noise (1 normal variate); chord from the measured nadir angle.

        ``v_eci`` is accepted for a uniform signature; the nadir angle needs only ``r_eci``.
        """
        noise = float(self.rng.standard_normal())
        eta_true = self.nadir_angle(q, r_eci)
        if not self._reading(eta_true, r_eci).valid:
            return SpinnerHorizonReading(math.nan, math.nan, math.nan, False)
        roll = 0.5 * math.pi - eta_true + self.bias + self.noise_std * noise
        eta = 0.5 * math.pi - roll
        rho = earth_angular_radius(r_eci, self.earth_radius)
        return SpinnerHorizonReading(roll, eta, earth_chord_half_width(eta, self.mount_angle, rho), True)
