"""The gravity-gradient Agena with a roll-skewed vee of CMGs: one state, one integrator.

Seed 002, first paper, Eqs. (1)-(13).  Frames: ``orbit`` = the paper's orbit reference frame
``(X0, Y0, Z0)`` = (along-track, negative orbit normal, nadir) -- the LVLH frame of
:func:`spacecraft_sim.frames.lvlh_basis`; ``body`` = roll X, pitch Y, yaw Z.

State ``x = [q (4), omega (3), sigma (n)]``:

* ``q`` -- attitude quaternion ``[w, x, y, z]`` of the **body relative to the orbit frame**
  (rotates body vectors into orbit axes, the project's convention with parent ``orbit``);
  the paper's direction cosine matrix is ``A = dcm(q)^T`` (``v_body = A v_orbit``).
* ``omega`` -- inertial angular velocity of the body, body axes, rad/s.
* ``sigma`` -- CMG gimbal angles, rad.

The gimbal **rates** are not states: Eq. (10) neglects the gimbal inertia (millisecond time
constant), so ``sigma_dot`` is an algebraic function of the state and the torque-generator command
(:meth:`AgenaPlant.gimbal_rates`); carrying it as a state would need that inertia and make the
system stiff.  Equations::

    A' = -(omega x) A + A (omega_R x)                          Eq. (3)  (q' = q (x) [0, omega_D] / 2,
                                                                          omega_D = omega - A omega_R)
    omega_R = (0, -nu', 0) in orbit axes                       Eq. (7)  (printed as omega_D)
    nu' = omega_0 (1 + e cos nu)^2 / (1 - e^2)^(3/2)           Eq. (8)  (exact Kepler, not linearised)
    k / r^3 = nu'^2 / (1 + e cos nu)                           Eq. (9)
    I omega' = M + M_G - omega x (I omega + H) - H'            Eq. (1)  (full inertia tensor)
    D_i sigma_i' + K_i sigma_i = tau_i - O_i . (omega x H_i)   Eq. (10)
    H_i = h_i (0, -cos phi_i, -s_i sin phi_i),  phi_i = beta_i - sigma_i,  O_i = (-s_i, 0, 0)  Eq. (11)
    tau_i = -omega_0 h_i sin beta_i                            Eq. (13) (default command)

with ``s_i = +1`` for CMG_1-type and ``-1`` for CMG_2-type gyros (:class:`~.parameters.CMG`).
``M_G = 3 k / r^3 R x I R`` is :func:`spacecraft_sim.torques.gravity_gradient.gravity_gradient_torque`.
Every method broadcasts over leading batch axes of ``x`` (``(..., 7 + n)``), so a set of
simulations (the perturbation runs of the identification) advance in one call.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from .. import quaternion as quat
from ..constants import MU_EARTH
from ..dynamics import rk4_step
from ..frames import lvlh_basis
from ..orbit import KeplerElements, propagate, solve_kepler, true_to_mean_anomaly
from ..torques.gravity_gradient import gravity_gradient_torque
from .parameters import Craft

Array = NDArray[np.float64]
TorqueInput = ArrayLike | Callable[[float, Array], Array] | None
"""External torque (body, N m, exclusive of gravity gradient): None, an array broadcastable to
``(..., 3)`` held over the step, or ``f(t, x) -> (..., 3)`` evaluated at every RK4 stage."""


def quaternion_rates(q: Array, omega: Array) -> Array:
    """``q' = 0.5 q (x) [0, omega]`` over leading axes: the batched form of
    :func:`spacecraft_sim.quaternion.derivative` (which takes one quaternion)."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    p, r, s = omega[..., 0], omega[..., 1], omega[..., 2]
    return 0.5 * np.stack(
        [-x * p - y * r - z * s, w * p + y * s - z * r, w * r - x * s + z * p, w * s + x * r - y * p], axis=-1
    )


def body_from_orbit(q: Array) -> Array:
    """The paper's ``A`` (``v_body = A v_orbit``) of ``q`` (body -> orbit), shape ``(..., 3, 3)``:
    the transpose of :func:`spacecraft_sim.quaternion.dcm`, over leading axes."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)],
        [2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)],
        [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


@njit(cache=True)
def _rhs_kernel(x, torque, tau, nudot, radius, mu, gg, inertia, inertia_inv, h, beta, damping, spring, side):
    """The derivative of :meth:`AgenaPlant.derivative` for rows ``x`` (B, 7 + n), compiled: the same
    equations as :meth:`AgenaPlant.derivative_numpy` (checked equal in the tests)."""
    n_b, n_x = x.shape
    n = n_x - 7
    out = np.empty_like(x)
    for b in range(n_b):
        qw, qx, qy, qz = x[b, 0], x[b, 1], x[b, 2], x[b, 3]
        wx, wy, wz = x[b, 4], x[b, 5], x[b, 6]
        # columns 1 and 2 of A (orbit y and z axes in body)
        a1x, a1y, a1z = 2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)
        a2x, a2y, a2z = 2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)
        hx = 0.0
        hy = 0.0
        hz = 0.0
        hdx = 0.0
        hdy = 0.0
        hdz = 0.0
        for i in range(n):
            phi = beta[i] - x[b, 7 + i]
            c = np.cos(phi)
            s = np.sin(phi)
            hiy = -h[i] * c
            hiz = -side[i] * h[i] * s
            o_wxh = -side[i] * (wy * hiz - wz * hiy)
            sd = (tau[i] - spring[i] * x[b, 7 + i] - o_wxh) / damping[i]
            out[b, 7 + i] = sd
            hy += hiy
            hz += hiz
            hdy += -h[i] * s * sd
            hdz += side[i] * h[i] * c * sd
        tx, ty, tz = torque[b, 0], torque[b, 1], torque[b, 2]
        if gg:
            k3 = 3.0 * mu / radius**3
            rx, ry, rz = -a2x, -a2y, -a2z
            irx = inertia[0, 0] * rx + inertia[0, 1] * ry + inertia[0, 2] * rz
            iry = inertia[1, 0] * rx + inertia[1, 1] * ry + inertia[1, 2] * rz
            irz = inertia[2, 0] * rx + inertia[2, 1] * ry + inertia[2, 2] * rz
            tx += k3 * (ry * irz - rz * iry)
            ty += k3 * (rz * irx - rx * irz)
            tz += k3 * (rx * iry - ry * irx)
        mx = inertia[0, 0] * wx + inertia[0, 1] * wy + inertia[0, 2] * wz + hx
        my = inertia[1, 0] * wx + inertia[1, 1] * wy + inertia[1, 2] * wz + hy
        mz = inertia[2, 0] * wx + inertia[2, 1] * wy + inertia[2, 2] * wz + hz
        rhs_x = tx - (wy * mz - wz * my) - hdx
        rhs_y = ty - (wz * mx - wx * mz) - hdy
        rhs_z = tz - (wx * my - wy * mx) - hdz
        for j in range(3):
            out[b, 4 + j] = inertia_inv[j, 0] * rhs_x + inertia_inv[j, 1] * rhs_y + inertia_inv[j, 2] * rhs_z
        p = wx + nudot * a1x
        r = wy + nudot * a1y
        s2 = wz + nudot * a1z
        out[b, 0] = 0.5 * (-qx * p - qy * r - qz * s2)
        out[b, 1] = 0.5 * (qw * p + qy * s2 - qz * r)
        out[b, 2] = 0.5 * (qw * r - qx * s2 + qz * p)
        out[b, 3] = 0.5 * (qw * s2 + qx * r - qy * p)
    return out


class AgenaPlant:
    """Rigid body + CMGs in an elliptic two-body orbit (module doc).

    ``orbit=False`` drops the orbit: the reference frame is then inertial (``omega_R = 0``) and
    there is no gravity gradient -- the free body whose total angular momentum is conserved.
    ``gravity_gradient=False`` keeps the rotating frame but leaves ``M_G`` to an outside node.
    """

    def __init__(self, craft: Craft, *, orbit: bool = True, gravity_gradient: bool = True, mu: float = MU_EARTH):
        self.craft = craft
        self.mu = mu
        self.inertia = np.array(craft.inertia, dtype=float)
        self.inertia_inv = np.linalg.inv(self.inertia)
        self.n_cmg = len(craft.cmgs)
        self.h = np.array([c.h for c in craft.cmgs])
        self.beta = np.array([c.beta for c in craft.cmgs])
        self.damping = np.array([c.damping for c in craft.cmgs])
        self.spring = np.array([c.spring for c in craft.cmgs])
        self.side = np.array([float(c.side) for c in craft.cmgs])
        o = craft.orbit
        self.omega0 = o.mean_motion
        self.tau_nominal = np.array(
            [c.tau if c.tau is not None else -self.omega0 * c.h * math.sin(c.beta) for c in craft.cmgs]
        )
        self.with_orbit = orbit
        self.gravity_gradient = gravity_gradient and orbit
        self._elements = KeplerElements(o.a, o.e, o.inclination, o.raan, o.argp, o.nu0)
        self._m0 = true_to_mean_anomaly(o.nu0, o.e)
        self._p = o.a * (1.0 - o.e**2)
        self._cache: dict[float, tuple[float, float, float]] = {}

    @property
    def size(self) -> int:
        return 7 + self.n_cmg

    # --- orbit (Eqs. 7-9) -------------------------------------------------------------------------
    def orbit_state(self, t: float) -> tuple[float, float, float]:
        """``(nu, nu', r)`` at ``t``: true anomaly, its rate (Eq. 8) and the radius, exact Kepler."""
        hit = self._cache.get(t)
        if hit is None:
            self.prime_orbit((t,))
            hit = self._cache[t]
        return hit

    def orbit_states(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """:meth:`orbit_state` for an array of times (one :func:`~spacecraft_sim.orbit.solve_kepler`)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        e = self.craft.orbit.e
        m = self._m0 + self.omega0 * tt
        big_e = solve_kepler(m, e) if e > 0.0 else m
        nu = 2.0 * np.arctan2(np.sqrt(1.0 + e) * np.sin(0.5 * big_e), np.sqrt(1.0 - e) * np.cos(0.5 * big_e))
        c = 1.0 + e * np.cos(nu)
        return nu, self.omega0 * c * c / (1.0 - e * e) ** 1.5, self._p / c

    def prime_orbit(self, times: tuple[float, ...]) -> None:
        """Compute and remember the orbit states at ``times`` (the stages of the next RK4 step)."""
        if len(self._cache) > 64:
            self._cache.clear()
        nu, nudot, radius = self.orbit_states(times)
        for k, t in enumerate(times):
            self._cache[t] = (float(nu[k]), float(nudot[k]), float(radius[k]))

    def orbit_rate_body(self, t: float, q: Array) -> Array:
        """``A omega_R``: the orbit frame's angular velocity in body axes (Eq. 7, corrected)."""
        if not self.with_orbit:
            return np.zeros(q.shape[:-1] + (3,))
        nudot = self.orbit_state(t)[1]
        return -nudot * body_from_orbit(q)[..., :, 1]

    def orbit_frame_eci(self, t: ArrayLike) -> Array:
        """``C_eci_from_orbit`` (columns = orbit axes in eci) at ``t``: (3, 3) or (N, 3, 3)."""
        r, v = propagate(self._elements, t, self.mu)
        return np.swapaxes(lvlh_basis(r, v), -1, -2)

    # --- CMGs (Eqs. 10-13) ------------------------------------------------------------------------
    def cmg_momenta(self, sigma: Array) -> tuple[Array, Array]:
        """``(H_i, dH_i/dsigma_i)`` in body axes, each ``(..., n, 3)`` (Eq. 11)."""
        phi = self.beta - sigma
        c, s = np.cos(phi), np.sin(phi)
        z = np.zeros_like(phi)
        hh = self.h * np.ones_like(phi)
        big_h = np.stack([z, -hh * c, -self.side * hh * s], axis=-1)
        dh = np.stack([z, -hh * s, self.side * hh * c], axis=-1)
        return big_h, dh

    def gimbal_rates(self, t: float, x: Array, tau_cmd: ArrayLike | None = None) -> Array:
        """``sigma_i' = (tau_i - K_i sigma_i - O_i . (omega x H_i)) / D_i`` (Eq. 10)."""
        x = np.asarray(x, dtype=float)
        omega, sigma = x[..., 4:7], x[..., 7:]
        big_h, _ = self.cmg_momenta(sigma)
        return self._gimbal_rates(omega, sigma, big_h, tau_cmd)

    def _gimbal_rates(self, omega: Array, sigma: Array, big_h: Array, tau_cmd: ArrayLike | None) -> Array:
        tau = self.tau_nominal if tau_cmd is None else np.asarray(tau_cmd, dtype=float)
        wy, wz = omega[..., 1:2], omega[..., 2:3]
        o_dot_wxh = -self.side * (wy * big_h[..., 2] - wz * big_h[..., 1])
        return (tau - self.spring * sigma - o_dot_wxh) / self.damping

    # --- the plant --------------------------------------------------------------------------------
    def derivative(self, t: float, x: ArrayLike, torque_ext: TorqueInput = None,
                   tau_cmd: ArrayLike | None = None) -> Array:
        """``x'`` at ``t`` under the external torque (body, N m, without gravity gradient) and the
        torque-generator commands ``tau_cmd`` (N m, one per CMG; None: the nominal command).

        Evaluated by a compiled kernel; :meth:`derivative_numpy` is the same in numpy."""
        x = np.asarray(x, dtype=float)
        torque = self._torque(t, x, torque_ext)
        tau = self.tau_nominal if tau_cmd is None else np.asarray(tau_cmd, dtype=float)
        if self.with_orbit:
            _, nudot, radius = self.orbit_state(t)
        else:
            nudot, radius = 0.0, 1.0
        rows = x.reshape(-1, self.size)
        if torque.shape != (rows.shape[0], 3):
            torque = np.broadcast_to(torque, x.shape[:-1] + (3,)).reshape(-1, 3)
        if tau.shape != (self.n_cmg,):
            tau = np.broadcast_to(tau, (self.n_cmg,))
        out = _rhs_kernel(rows, np.ascontiguousarray(torque, dtype=float), np.ascontiguousarray(tau, dtype=float),
                          nudot, radius, self.mu,
                          self.gravity_gradient, self.inertia, self.inertia_inv, self.h, self.beta,
                          self.damping, self.spring, self.side)
        return out.reshape(x.shape)

    @staticmethod
    def _torque(t: float, x: Array, torque_ext: TorqueInput) -> Array:
        if callable(torque_ext):
            return np.asarray(torque_ext(t, x), dtype=float)
        if torque_ext is None:
            return np.zeros(3)
        return np.asarray(torque_ext, dtype=float)

    def derivative_numpy(self, t: float, x: ArrayLike, torque_ext: TorqueInput = None,
                         tau_cmd: ArrayLike | None = None) -> Array:
        """:meth:`derivative` written with the project's numpy functions (the readable reference)."""
        x = np.asarray(x, dtype=float)
        q, omega, sigma = x[..., 0:4], x[..., 4:7], x[..., 7:]
        torque = self._torque(t, x, torque_ext)
        big_h, dh = self.cmg_momenta(sigma)
        sigma_dot = self._gimbal_rates(omega, sigma, big_h, tau_cmd)
        h_total = big_h.sum(axis=-2)
        h_dot = np.einsum("...n,...nj->...j", sigma_dot, dh)
        if self.gravity_gradient:
            _, _, radius = self.orbit_state(t)
            r_body = -radius * body_from_orbit(q)[..., :, 2]
            torque = torque + gravity_gradient_torque(self.mu, r_body, self.inertia)
        momentum = omega @ self.inertia.T + h_total
        omega_dot = (torque - np.cross(omega, momentum) - h_dot) @ self.inertia_inv.T
        q_dot = quaternion_rates(q, omega - self.orbit_rate_body(t, q))
        return np.concatenate([q_dot, omega_dot, sigma_dot], axis=-1)

    def step(self, t: float, x: ArrayLike, h: float, torque_ext: TorqueInput = None,
             tau_cmd: ArrayLike | None = None) -> Array:
        """One RK4 step (:func:`spacecraft_sim.dynamics.rk4_step`) of length ``h``; the quaternion is
        renormalised.  A callable ``torque_ext`` is evaluated at every stage."""
        if self.with_orbit:
            self.prime_orbit((t, t + 0.5 * h, t + h))
        out = rk4_step(lambda s, y: self.derivative(s, y, torque_ext, tau_cmd), t, np.asarray(x, dtype=float), h)
        out[..., 0:4] /= np.linalg.norm(out[..., 0:4], axis=-1, keepdims=True)
        return out

    def propagate(self, t0: float, x0: ArrayLike, h: float, n_steps: int, torque_ext: TorqueInput = None,
                  tau_cmd: ArrayLike | None = None, every: int = 1) -> tuple[Array, Array]:
        """``n_steps`` RK4 steps; returns the times and states every ``every`` steps (start included)."""
        x = np.asarray(x0, dtype=float)
        ts, xs = [t0], [x.copy()]
        for k in range(n_steps):
            x = self.step(t0 + k * h, x, h, torque_ext, tau_cmd)
            if (k + 1) % every == 0:
                ts.append(t0 + (k + 1) * h)
                xs.append(x.copy())
        return np.array(ts), np.stack(xs)

    # --- states, angles and invariants ------------------------------------------------------------
    def nominal_state(self, t: float = 0.0) -> Array:
        """Body on the orbit axes, ``omega = A omega_R``, gimbals at null: the equilibrium of a
        circular orbit with the Eq. (13) commands and principal axes (Tables 1-2)."""
        q = np.array([1.0, 0.0, 0.0, 0.0])
        return np.concatenate([q, self.orbit_rate_body(t, q), np.zeros(self.n_cmg)])

    def state_from_angles(self, t: float, roll: float, pitch: float, yaw: float,
                          omega_rel: ArrayLike = (0.0, 0.0, 0.0), sigma: ArrayLike | None = None) -> Array:
        """State from 3-2-1 angles to the orbit frame (``A = R_x(roll) R_y(pitch) R_z(yaw)``, as
        :mod:`spacecraft_sim.sensors.horizon`), the body rate relative to the orbit frame and
        the gimbal angles."""
        a = quat.frame_rotation(0, roll) @ quat.frame_rotation(1, pitch) @ quat.frame_rotation(2, yaw)
        q = quat.from_dcm(a.T)
        omega = self.orbit_rate_body(t, q) + np.asarray(omega_rel, dtype=float)
        sig = np.zeros(self.n_cmg) if sigma is None else np.asarray(sigma, dtype=float)
        return np.concatenate([q, omega, sig])

    @staticmethod
    def angles(x: ArrayLike) -> Array:
        """``(roll, pitch, yaw)`` (rad) of the 3-2-1 sequence orbit -> body, over leading axes."""
        a = body_from_orbit(np.asarray(x, dtype=float)[..., 0:4])
        roll = np.arctan2(a[..., 1, 2], a[..., 2, 2])
        pitch = -np.arcsin(np.clip(a[..., 0, 2], -1.0, 1.0))
        yaw = np.arctan2(a[..., 0, 1], a[..., 0, 0])
        return np.stack([roll, pitch, yaw], axis=-1)

    def total_momentum(self, x: ArrayLike) -> Array:
        """``C (I omega + sum H_i)`` in the reference frame (inertial when ``orbit=False``), N m s."""
        x = np.asarray(x, dtype=float)
        big_h, _ = self.cmg_momenta(x[..., 7:])
        hb = x[..., 4:7] @ self.inertia.T + big_h.sum(axis=-2)
        return np.einsum("...ij,...j->...i", np.swapaxes(body_from_orbit(x[..., 0:4]), -1, -2), hb)

    def storage_function(self, x: ArrayLike, tau_cmd: ArrayLike | None = None) -> Array:
        """``E = omega.I.omega/2 + sum(K sigma^2/2 - tau sigma)``; with no orbit and no external
        torque ``E' = -sum D_i sigma_i'^2`` (derived in docs/agena_equations.md)."""
        x = np.asarray(x, dtype=float)
        tau = self.tau_nominal if tau_cmd is None else np.asarray(tau_cmd, dtype=float)
        w, s = x[..., 4:7], x[..., 7:]
        return 0.5 * np.einsum("...i,ij,...j->...", w, self.inertia, w) + (0.5 * self.spring * s**2 - tau * s).sum(-1)
