"""Magnetic attitude control of an axisymmetric spinner: spin axis to the orbit normal, spin speed held.

Seed 002, second paper (Kalman filter + minimum-energy pointing + nutation damping + three logic
modes) as :class:`SpinnerMagneticController`; :class:`SimpleMagneticController` is the comparison
system without the filter.  Derivation and parameter choices: ``docs/magnetic_controller.md``.

Measurements (``step(t, measurements)``, a mapping):

``"roll"``
    Horizon-sensor roll error sample (rad) stamped ``t``, or ``None`` / absent / NaN when no new valid
    sample arrived in this control step.
``"b_body"``
    Magnetometer field, body axes (T).
``"omega_body"``
    Body rates (rad/s; rate gyros or spin-period counter).  The spin component gives the spin speed
    (both controllers); the transverse components drive the nutation damping (both controllers).

On-board knowledge (constructor): the orbit elements (ephemeris) and a reference field model
``reference_field(t) -> B_eci (N, 3)`` (e.g. a tilted dipole) -- needed to know, in the orbit
frame, which way the axial dipole precesses the spin axis; the magnetometer alone cannot give the
field's azimuth about the spin axis.

Dipole command: body frame, A m^2, already saturated (per-axis limit; nutation damping first, pointing
and spin scaled into the head-room left, see ``_ControllerBase._finish``).

The command computed at ``t_k`` acts over ``[t_{k+1+L}, t_{k+2+L})`` (``L = latency_steps``,
:mod:`spacecraft_sim.torques.magnetic_actuator`); the laws that use body-frame vectors that turn
with the spin (the field, the transverse rate) predict them to the middle of that interval by
rotating them about the spin axis at the measured spin rate (field) and at the body nutation rate
``lam = (I_a - I_t) / I_t * w_s`` (transverse rate).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..constants import MU_EARTH
from ..orbit import KeplerElements
from ..torques.magnetic_actuator import MagneticActuator
from ._vec import cross
from .acquisition import LargeAngleMode, acquisition_torque, precession_dipole
from .field_table import FieldTable as _FieldTable
from .kalman import OrbitGeometry, SpinAxisKalmanFilter

Array = NDArray[np.float64]
FieldFn = Callable[[Array], Array]

__all__ = [
    "MODE_COMBINED",
    "MODE_POINT",
    "MODE_SPIN",
    "ControllerParams",
    "ModeLogic",
    "SimpleMagneticController",
    "SpinnerMagneticController",
]

MODE_SPIN = 0
"""|spin error| large: spin-speed control at full dipole; pointing off (nutation damping stays)."""
MODE_COMBINED = 1
"""Intermediate: proportional spin-speed control plus pointing."""
MODE_POINT = 2
"""|spin error| small: pointing only."""


@dataclass(frozen=True)
class ControllerParams:
    """Parameters of both controllers (SI).

    ``spin_error_high`` / ``spin_error_low``: thresholds on the relative spin error ``|w - w0| / w0``
    between the modes; ``hysteresis``: how far back across a threshold the error must go before the
    mode changes back (see :class:`ModeLogic`).
    ``spin_time_constant``: proportional spin-speed loop ``T_s = -I_a (w - w0) / tau`` (COMBINED).
    ``pointing_gain`` (kappa) and ``pointing_horizon`` (s, default one orbit): the minimum-energy law
    removes ``kappa`` times the error over one horizon (closed-loop time constant ~ horizon / kappa).
    ``simple_time_constant``: time constant of the simple controller's roll loop.
    ``nutation_time_constant``: ``c = I_t / tau`` in the damping torque ``-c w_t``.
    Filter: ``roll_sigma`` (rad), ``q_angle`` (rad^2/s), ``q_drift`` (rad^2/s^3),
    ``initial_sigma`` (rad, on X and Y), ``initial_drift_sigma`` (rad/s), ``gate`` (NIS).
    ``pointing_sigma_max``: the paper's controller points only once the filter's 1-sigma tilt
    uncertainty ``sqrt(P_XX + P_YY)`` is below this (rad): no commands from an unconverged yaw.
    Acquisition (large angles, :mod:`~spacecraft_sim.control.acquisition`; ``acquisition=False``
    turns it off): enter when the vector filter's angle exceeds ``acquisition_enter`` (rad), hand over
    to the paper's filter and law below ``acquisition_exit``, both only with the estimate's
    1-sigma error below ``acquisition_sigma_max``; ``acquisition_time_constant`` (s) of the
    precession law ``T = H theta / tau``; the vector filter's ``acquisition_q_rate`` (rad^2/s),
    ``magnetometer_sigma`` (T) and ``acquisition_field_error`` (relative error of the on-board
    field model, added to the magnetometer's noise).
    """

    axial_inertia: float
    transverse_inertia: float
    nominal_spin_rate: float
    max_dipole: float | tuple[float, float, float]
    control_step: float
    latency_steps: int = 0
    spin_axis_body: tuple[float, float, float] = (0.0, 1.0, 0.0)
    spin_error_high: float = 0.03
    spin_error_low: float = 0.005
    hysteresis: float = 0.0025
    spin_time_constant: float = 1500.0
    pointing_gain: float = 6.0
    pointing_horizon: float | None = None
    simple_time_constant: float = 1500.0
    nutation_time_constant: float = 300.0
    roll_sigma: float = math.radians(0.1)
    q_angle: float = 1e-10
    q_drift: float = 1e-16
    initial_sigma: float = 0.5
    initial_drift_sigma: float = 1e-5
    pointing_sigma_max: float = math.radians(2.0)
    gate: float | None = 25.0
    field_grid_step: float = 10.0
    acquisition: bool = True
    acquisition_enter: float = math.radians(30.0)
    acquisition_exit: float = math.radians(10.0)
    acquisition_sigma_max: float = math.radians(3.0)
    acquisition_time_constant: float = 1500.0
    acquisition_q_rate: float = 1e-9
    magnetometer_sigma: float = 1e-7
    acquisition_field_error: float = 0.02


class ModeLogic:
    """Three logic modes chosen by the relative spin error ``eps = |w - w0| / w0`` with hysteresis.

    ``SPIN`` when ``eps > high``; leave ``SPIN`` (to ``COMBINED``) when ``eps < high - hysteresis``.
    ``POINT`` when ``eps < low``; leave ``POINT`` (to ``COMBINED``) when ``eps > low + hysteresis``.
    From ``COMBINED``: to ``SPIN`` above ``high``, to ``POINT`` below ``low``.  The first call picks
    the mode of the thresholds alone.
    """

    def __init__(self, high: float, low: float, hysteresis: float) -> None:
        if not (0.0 <= low < high and hysteresis >= 0.0 and low + hysteresis <= high - hysteresis):
            raise ValueError("need 0 <= low < high and low + hysteresis <= high - hysteresis")
        self.high, self.low, self.h = float(high), float(low), float(hysteresis)
        self.mode: int | None = None

    def __call__(self, eps: float) -> int:
        eps = abs(float(eps))
        m = self.mode
        if m is None:
            m = MODE_SPIN if eps > self.high else (MODE_POINT if eps < self.low else MODE_COMBINED)
        elif m == MODE_SPIN:
            if eps < self.high - self.h:
                m = MODE_POINT if eps < self.low else MODE_COMBINED
        elif m == MODE_POINT:
            if eps > self.low + self.h:
                m = MODE_SPIN if eps > self.high else MODE_COMBINED
        else:
            if eps > self.high:
                m = MODE_SPIN
            elif eps < self.low:
                m = MODE_POINT
        self.mode = m
        return m


def _rotate_about(axis: Array, angle: float, v: Array) -> Array:
    """Active rotation of ``v`` by ``angle`` about the unit ``axis`` (Rodrigues)."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + cross(axis, v) * s + axis * float(axis @ v) * (1.0 - c)


def _headroom(lim: Array, m: Array, part: Array) -> float:
    """The scale ``alpha = min_i (lim_i - |m_i|) / |part_i|`` (at most 1, at least 0) that fits
    ``alpha part`` into the head-room ``m`` leaves on every axis."""
    alpha = 1.0
    for i in range(3):
        r = abs(float(part[i]))
        if r > 0.0:
            alpha = min(alpha, max(0.0, lim[i] - abs(float(m[i]))) / r)
    return alpha


class _ControllerBase:
    """Spin-speed control, nutation damping, mode logic, saturation: shared by both controllers."""

    def __init__(
        self,
        params: ControllerParams,
        elements: KeplerElements,
        reference_field: FieldFn,
        *,
        mu: float = MU_EARTH,
        t0: float = 0.0,
    ) -> None:
        self.p = params
        self.geometry = OrbitGeometry(elements, mu)
        self.reference_field = reference_field
        self.actuator = MagneticActuator(params.max_dipole, params.latency_steps)
        self.s_body = np.asarray(params.spin_axis_body, dtype=float)
        self.s_body = self.s_body / np.linalg.norm(self.s_body)
        self.modes = ModeLogic(params.spin_error_high, params.spin_error_low, params.hysteresis)
        self.t0 = float(t0)
        self.period = 2.0 * math.pi / self.geometry.n
        self.last: dict[str, Any] = {}
        self.table = _FieldTable(
            reference_field, self.geometry, t0, params.field_grid_step, 2.0 * self.period
        )
        # delay from the measurement stamp to the middle of the interval the command acts over
        self.delay = (1.5 + params.latency_steps) * params.control_step
        self._init_state()

    def _init_state(self) -> None:
        """The state a controller adds to the shared pieces (called last by ``__init__``)."""

    # --- pieces ----------------------------------------------------------------------------
    def _predict_body(self, b_body: Array, omega: Array) -> tuple[Array, Array, float]:
        """Field and transverse rate predicted to the middle of the application interval."""
        ws = float(omega @ self.s_body)
        b_pred = _rotate_about(self.s_body, -ws * self.delay, b_body)
        w_t = omega - ws * self.s_body
        lam = (self.p.axial_inertia - self.p.transverse_inertia) / self.p.transverse_inertia * ws
        w_t_pred = _rotate_about(self.s_body, lam * self.delay, w_t)
        return b_pred, w_t_pred, ws

    def _spin_dipole(self, mode: int, ws: float, b: Array) -> tuple[Array, float]:
        """Transverse dipole for the spin speed; returns (m_body, k) with ``m = k (B x s)``."""
        if mode == MODE_POINT:
            return np.zeros(3), 0.0
        bxs = cross(b, self.s_body)
        bt2 = float(bxs @ bxs)
        if bt2 < 1e-30:
            return np.zeros(3), 0.0
        err = ws - self.p.nominal_spin_rate
        if mode == MODE_SPIN:
            lim = float(np.min(self.actuator.limit))
            k = -math.copysign(lim / math.sqrt(bt2), err)
        else:
            torque = -self.p.axial_inertia * err / self.p.spin_time_constant
            k = torque / bt2  # minimum |m| with (m x B) . s = torque
        return k * bxs, k

    def _nutation_dipole(self, w_t: Array, b: Array) -> Array:
        """Minimum-|m| dipole for the damping torque ``-c w_t``: ``m = B x T / |B|^2``."""
        b2 = float(b @ b)
        if b2 < 1e-30:
            return np.zeros(3)
        c = self.p.transverse_inertia / self.p.nutation_time_constant
        return cross(b, -c * w_t) / b2

    def _field_orbit(self, t: float) -> tuple[Array, Array]:
        """Reference field (eci) and the orbit-frame axes at ``t``."""
        b_eci = self.table.field_at(t)
        f = float(self.geometry.true_anomaly(t))
        return b_eci, self.geometry.orbit_axes(f)

    def _finish(self, m_first: Array, m_rest: Array, mode: int, extra: dict[str, Any]) -> Array:
        """Saturate with priority: ``m_first`` (nutation damping) gets the authority it needs (scaled
        alone if it exceeds the limit); ``m_rest`` (pointing + spin) gets the head-room left on every
        axis, ``alpha = min_i (lim_i - |m1_i|) / |r_i|`` (at most 1), so that it can never cancel
        ``m_first`` by saturating an axis the other way."""
        lim = self.actuator.limit
        m1 = self.actuator.saturate(m_first)
        alpha = _headroom(lim, m1, m_rest)
        m_sat = self.actuator.saturate(m1 + alpha * m_rest)
        self.last = {"mode": mode, "m_unsaturated": m_first + m_rest, "m": m_sat, "scale": alpha}
        self.last.update(extra)
        return m_sat

    def _finish_acquiring(self, m_nut: Array, m_spin: Array, m_point: Array, mode: int,
                          extra: dict[str, Any]) -> tuple[Array, float, float]:
        """Saturation in acquisition, by priority: nutation damping, then spin speed, then pointing
        (whose demand is far beyond the limit at large angles), each scaled into the head-room the
        others leave on every axis; returns ``(m, alpha_spin, alpha_point)``."""
        lim = self.actuator.limit
        m = self.actuator.saturate(m_nut)
        alphas = []
        for part in (m_spin, m_point):
            alpha = _headroom(lim, m, part)
            m = self.actuator.saturate(m + alpha * part)
            alphas.append(alpha)
        self.last = {"mode": mode, "m_unsaturated": m_nut + m_spin + m_point, "m": m, "scale": alphas[1]}
        self.last.update(extra)
        return m, alphas[0], alphas[1]

    @staticmethod
    def _roll(measurements: Mapping[str, Any]) -> float | None:
        r = measurements.get("roll")
        if r is None or not math.isfinite(float(r)):
            return None
        return float(r)


class SpinnerMagneticController(_ControllerBase):
    """The paper's controller: EKF (:class:`~spacecraft_sim.control.kalman.SpinAxisKalmanFilter`)
    on the roll samples, minimum-energy pointing with the axial dipole, spin-speed control with a
    transverse dipole, active nutation damping from the transverse body rates, three logic modes.

    Minimum-energy pointing (docs/magnetic_controller.md): with ``b(t)`` the in-plane direction
    (inertial tangent axes) in which a unit axial dipole precesses the spin axis per unit ``1/H``,
    ``e`` and ``D`` the estimated error and drift (same axes), and the Gramian
    ``G = int_t^{t+T_h} b b^T``::

        m_s(t) = -H b(t)^T G^{-1} (kappa e + T_h D)

    is the dipole history of least ``int m_s^2`` that removes ``kappa e`` plus the drift over the
    horizon ``T_h``; applied as a receding-horizon law.
    """

    def _init_state(self) -> None:
        params = self.p
        self.horizon = params.pointing_horizon or self.period
        self.kf: SpinAxisKalmanFilter | None = None
        # orbit-frame torque intents in flight (latency convention): the one popped at step k acted
        # over [t_{k-1}, t_k)
        self._torques: deque = deque(np.zeros(3) for _ in range(params.latency_steps + 2))
        self._h_last = params.axial_inertia * params.nominal_spin_rate
        self.large = LargeAngleMode(params, self.t0)  # acquisition.py: runs throughout, points at large angles

    def _init_filter(self, t: float, roll: float | None) -> None:
        p = self.p
        x0 = np.array([-math.tan(roll) if roll is not None else 0.0, 0.0, 0.0, 0.0])
        sx = p.roll_sigma * 3.0 if roll is not None else p.initial_sigma
        p0 = np.diag([sx**2, p.initial_sigma**2, p.initial_drift_sigma**2, p.initial_drift_sigma**2])
        self.kf = SpinAxisKalmanFilter(
            self.geometry,
            t,
            x0,
            p0,
            roll_sigma=p.roll_sigma,
            q_angle=p.q_angle,
            q_drift=p.q_drift,
            gate=p.gate,
        )

    def _handover(self, t: float) -> None:
        """The paper's filter started from the vector filter's estimate when acquisition ends."""
        p = self.p
        x0, p0 = self.large.filter_start(self.geometry.orbit_axes(float(self.geometry.true_anomaly(t))),
                                         p.initial_drift_sigma)
        self.kf = SpinAxisKalmanFilter(self.geometry, t, x0, p0, roll_sigma=p.roll_sigma, q_angle=p.q_angle,
                                       q_drift=p.q_drift, gate=p.gate)

    def step(self, t: float, measurements: Mapping[str, Any]) -> Array:
        p = self.p
        roll = self._roll(measurements)
        b_body = np.asarray(measurements["b_body"], dtype=float)
        omega = np.asarray(measurements["omega_body"], dtype=float)

        # 0. large angles: the vector filter, and the pointing side of the modes
        acquiring = handed_over = False
        if p.acquisition:
            z_o = -self.geometry.orbit_axes(float(self.geometry.true_anomaly(t)))[0] if roll is not None else None
            acquiring, handed_over = self.large.observe(t, roll, z_o, b_body, omega, self.s_body,
                                                        self.table.field_at(t), self._h_last, self.geometry.W)
            if handed_over:
                self._handover(t)

        # 1. filter: propagate with the torque that acted over the last interval, then update
        applied_t = self._torques.popleft()
        if self.kf is None:
            self._init_filter(t, roll)
            upd = None
        elif acquiring or handed_over:
            upd = None  # not run at large angles (its linearisation holds for small ones only)
        else:
            dt = t - self.kf.t
            du = applied_t * dt / self._h_last
            self.kf.predict(t, du)
            upd = None
            if roll is not None:
                # the sampled body axis cones about H at the nutation angle: add its variance
                ws0 = float(omega @ self.s_body)
                wt0 = omega - ws0 * self.s_body
                nut = math.atan2(
                    p.transverse_inertia * math.sqrt(float(wt0 @ wt0)), p.axial_inertia * abs(ws0)
                )
                upd = self.kf.update(roll, math.sqrt(p.roll_sigma**2 + 0.5 * nut * nut))
        kf = self.kf
        assert kf is not None

        # 2. modes and body-frame laws
        b_pred, w_t, ws = self._predict_body(b_body, omega)
        h = p.axial_inertia * ws
        self._h_last = h
        mode = self.modes((ws - p.nominal_spin_rate) / p.nominal_spin_rate)
        m_spin, k_spin = self._spin_dipole(mode, ws, b_pred)
        m_nut = self._nutation_dipole(w_t, b_pred)

        # 3. minimum-energy pointing with the axial dipole (orbit-frame reference field)
        t_app = t + self.delay
        b_eci, _c = self._field_orbit(t_app)
        f_app = float(self.geometry.true_anomaly(t_app))
        # estimated spin axis in eci, propagated (it moves slowly) -- use the filter's current one
        s_eci = kf.spin_axis_eci()
        bxs_eci = cross(s_eci, b_eci)  # s x B: precession direction per unit axial dipole
        b_vec = np.array([bxs_eci @ self.geometry.P, bxs_eci @ self.geometry.Q])
        m_s = 0.0
        m_point = np.zeros(3)
        m_point_eci = None
        converged = math.sqrt(kf.P[0, 0] + kf.P[1, 1]) < p.pointing_sigma_max
        if acquiring:
            # precession law toward the orbit normal, in every spin mode (acquisition.py)
            s_eci = self.large.vf.axis
            torque, _theta = acquisition_torque(s_eci, self.geometry.W, h, p.acquisition_time_constant,
                                                self.geometry.P)
            m_point, m_point_eci = precession_dipole(torque, b_eci, s_eci, b_pred, self.s_body)
            m_s = float(m_point @ self.s_body)
        elif mode != MODE_SPIN and converged:
            g = self.table.gramian(t_app, t_app + self.horizon)
            g = g + 1e-6 * np.trace(g) * np.eye(2) + 1e-40 * np.eye(2)
            e = kf.inertial_error()
            d = kf.inertial_drift()
            target = p.pointing_gain * e + self.horizon * d
            m_s = -h * float(b_vec @ np.linalg.solve(g, target))
        extra = {"m_point": m_s, "m_spin": m_spin, "m_nutation": m_nut, "filter_update": upd, "acquiring": acquiring}
        if acquiring:
            m_sat, a_spin, a_point = self._finish_acquiring(m_nut, m_spin, m_point, mode, extra)
        else:
            m_sat = self._finish(m_nut, m_s * self.s_body + m_spin, mode, extra)

        # 4. the torque this command will produce, in eci, for the filter (nutation part left out:
        #    it averages out over a nutation period); same saturation factor as the command
        scale = self.last["scale"]
        if m_point_eci is not None:
            m_eci = a_point * m_point_eci + a_spin * k_spin * cross(b_eci, s_eci)
        else:
            m_eci = scale * (m_s * s_eci + k_spin * cross(b_eci, s_eci))
        torque_eci = cross(m_eci, b_eci)
        self.large.intents.append(torque_eci)
        # in the orbit frame at the start of the interval it acts over (the filter's time when it
        # propagates across that interval)
        self._torques.append(_orbit_at(self.geometry, torque_eci, t_app - 0.5 * p.control_step))
        self.last.update(f_app=f_app, torque_eci=torque_eci)
        return m_sat


def _orbit_at(geometry: OrbitGeometry, v_eci: Array, t: float) -> Array:
    return geometry.orbit_axes(float(geometry.true_anomaly(t))) @ v_eci


class SimpleMagneticController(_ControllerBase):
    """Comparison controller without the filter.

    Pointing: the last raw roll sample (held between samples) is taken as the whole error, ``e =
    -roll x_l`` (the yaw is assumed zero), and the axial dipole is the cross-product law ``m_s s =
    (B x T_des)_s / |B|^2`` with ``T_des = -H e / tau`` (``tau = simple_time_constant``), i.e.
    ``m_s = -(H / tau) roll B_y / |B|^2`` with ``B_y`` the along-track component of the reference
    field.  Spin-speed control, nutation damping and the three modes are those of the paper's
    controller.  Measurements used: roll samples, magnetometer (spin and nutation laws), body rates.
    """

    def _init_state(self) -> None:
        self._roll_held: float | None = None

    def step(self, t: float, measurements: Mapping[str, Any]) -> Array:
        p = self.p
        roll = self._roll(measurements)
        if roll is not None:
            self._roll_held = roll
        b_body = np.asarray(measurements["b_body"], dtype=float)
        omega = np.asarray(measurements["omega_body"], dtype=float)
        b_pred, w_t, ws = self._predict_body(b_body, omega)
        h = p.axial_inertia * ws
        mode = self.modes((ws - p.nominal_spin_rate) / p.nominal_spin_rate)
        m_spin, _k = self._spin_dipole(mode, ws, b_pred)
        m_nut = self._nutation_dipole(w_t, b_pred)
        m_s = 0.0
        if mode != MODE_SPIN and self._roll_held is not None:
            b_eci, c_orbit = self._field_orbit(t + self.delay)
            b_orb = c_orbit @ b_eci
            m_s = -(h / p.simple_time_constant) * self._roll_held * b_orb[1] / float(b_orb @ b_orb)
        return self._finish(
            m_nut, m_s * self.s_body + m_spin, mode, {"m_point": m_s, "m_spin": m_spin, "m_nutation": m_nut}
        )
