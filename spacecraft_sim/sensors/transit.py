"""Slit geometry and transit timing shared by the sun mapper and the star mapper of a spinner.

Slit geometry
-------------
A slit of a scanning mapper is a plane through the spacecraft origin, fixed in the body.  It is
given by two orthogonal unit vectors in the body frame:

* ``boresight`` -- the optical axis of the instrument (for a spinner it lies in the spin plane);
* ``along`` -- the direction along the slit (the long side of its field of view);

so that its plane is ``span(boresight, along)`` and its normal is ``normal = boresight x along``.
A direction ``u`` (body) is *in the field of view of the slit* when it lies in the slit plane at an
along-slit angle ``alpha = atan2(u . along, u . boresight)`` with ``|alpha| <= half_length``; the
slit is infinitely thin across (a transit is the crossing of the slit's centre line).

A "V-slit" mapper on a spinner has a slit parallel to the spin axis (``along`` = the spin axis
component perpendicular to the boresight, tilt 0) and slits rotated about the boresight by a tilt
angle ``tau`` (right-handed about the boresight): :func:`v_slits`.

Transit timing
--------------
Between two attitude samples ``(t0, q0)`` and ``(t1, q1)`` the attitude is interpolated by
:func:`slerp` (exact for rotation at a constant rate about a fixed axis, e.g. pure spin).  A fixed
inertial direction ``u`` crosses slit ``k`` where ``g(t) = (dcm(q(t)) @ normal_k) . u`` changes
sign.  :func:`find_transits` evaluates ``g`` on a grid (the interval is split so that the attitude
turns by at most ``max_substep_angle`` per piece), and refines each bracketed root with
``scipy.optimize.brentq`` on the slerped attitude.  Intervals are half-open, ``[t0, t1)``, so that a
sequence of successive calls reports each transit once.  Two crossings of one slit by one direction
inside one piece (a grazing pass) are not resolved.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from .. import quaternion as quat
from ._common import quat4, unit

Array = NDArray[np.float64]


def slerp(q0: ArrayLike, q1: ArrayLike, tau: float) -> Array:
    """Spherical linear interpolation ``q0 (x) (q0* (x) q1)^tau`` along the shorter arc.

    ``tau = 0`` gives ``q0``, ``tau = 1`` gives ``q1`` (up to sign).  The relative rotation angle is
    taken with ``atan2`` so that small steps keep full precision.
    """
    q0 = quat4(q0, "q0")
    q1 = quat4(q1, "q1")
    if float(q0 @ q1) < 0.0:
        q1 = -q1
    dq = quat.multiply(quat.conjugate(q0), q1)
    s = float(np.linalg.norm(dq[1:]))
    if s == 0.0:
        return q0
    angle = 2.0 * np.arctan2(s, dq[0])
    half = 0.5 * tau * angle
    step = np.concatenate(([np.cos(half)], np.sin(half) * dq[1:] / s))
    return quat.multiply(q0, step)


def rotation_angle(q0: ArrayLike, q1: ArrayLike) -> float:
    """Angle (rad, in [0, pi]) of the rotation taking attitude ``q0`` to ``q1``."""
    q0 = quat4(q0, "q0")
    q1 = quat4(q1, "q1")
    dq = quat.multiply(quat.conjugate(q0), q1)
    return float(2.0 * np.arctan2(np.linalg.norm(dq[1:]), abs(dq[0])))


def _rodrigues(v: Array, axis: Array, angle: float) -> Array:
    return v * np.cos(angle) + np.cross(axis, v) * np.sin(angle) + axis * (axis @ v) * (1.0 - np.cos(angle))


@dataclass(frozen=True)
class Slit:
    """One slit: plane ``span(boresight, along)`` (body frame), field of view ``|alpha| <= half_length``."""

    boresight: Array
    along: Array
    half_length: float
    slit_id: int = 0

    def __post_init__(self) -> None:
        b = unit(self.boresight, "boresight")
        a = unit(self.along, "along")
        if abs(float(a @ b)) > 1e-9:
            raise ValueError("slit 'along' must be perpendicular to its boresight")
        a = a - (a @ b) * b
        a = a / np.linalg.norm(a)
        if not 0.0 < float(self.half_length) <= 0.5 * np.pi:
            raise ValueError("half_length must be in (0, pi/2] rad")
        object.__setattr__(self, "boresight", b)
        object.__setattr__(self, "along", a)
        object.__setattr__(self, "half_length", float(self.half_length))

    @cached_property
    def normal(self) -> Array:
        """Unit normal of the slit plane, ``boresight x along`` (body; computed once)."""
        return np.cross(self.boresight, self.along)

    def along_angle(self, u_body: ArrayLike) -> float:
        """Along-slit angle ``alpha`` (rad) of a body direction, measured from the boresight."""
        u = np.asarray(u_body, dtype=float)
        return float(np.arctan2(u @ self.along, u @ self.boresight))

    def rotated(self, m: Array) -> Slit:
        """The same slit mounted with the rotation matrix ``m`` (``a_actual = m @ a_nominal``)."""
        return Slit(m @ self.boresight, m @ self.along, self.half_length, self.slit_id)


def v_slits(
    spin_axis: ArrayLike, boresight: ArrayLike, tilts: ArrayLike, half_length: float
) -> tuple[Slit, ...]:
    """Slits through ``boresight``, slit ``k`` rotated about the boresight by ``tilts[k]`` (rad).

    Tilt 0 is the slit whose plane contains the spin axis ("vertical" slit).  ``boresight`` need not
    be exactly perpendicular to ``spin_axis``; the along direction of the vertical slit is the spin
    axis component perpendicular to the boresight.
    """
    s = unit(spin_axis, "spin_axis")
    b = unit(boresight, "boresight")
    a0 = s - (s @ b) * b
    if np.linalg.norm(a0) < 1e-6:
        raise ValueError("boresight must not be parallel to the spin axis")
    a0 = a0 / np.linalg.norm(a0)
    return tuple(
        Slit(b, _rodrigues(a0, b, float(tau)), half_length, k) for k, tau in enumerate(np.atleast_1d(tilts))
    )


@dataclass(frozen=True)
class Crossing:
    """A noise-free crossing of direction ``index`` through slit ``slit_id`` at time ``time`` (s)."""

    time: float
    index: int
    slit_id: int
    along_angle: float


def find_transits(
    t0: float,
    q0: ArrayLike,
    t1: float,
    q1: ArrayLike,
    directions_eci: ArrayLike,
    slits: tuple[Slit, ...],
    *,
    max_substep_angle: float = 0.1,
    xtol: float = 1e-12,
) -> list[Crossing]:
    """Crossings in ``[t0, t1)`` of fixed inertial unit ``directions_eci`` (N, 3) through ``slits``.

    Only crossings inside the slit's field of view are returned, sorted by time.  The attitude
    between the samples is :func:`slerp`; ``xtol`` (s) is the root tolerance.
    """
    t0 = float(t0)
    t1 = float(t1)
    if not t1 > t0:
        raise ValueError("need t1 > t0")
    q0 = quat4(q0, "q0")
    q1 = quat4(q1, "q1")
    if float(q0 @ q1) < 0.0:
        q1 = -q1
    u = np.atleast_2d(np.asarray(directions_eci, dtype=float))
    if u.shape[0] == 0 or not slits:
        return []
    if u.ndim != 2 or u.shape[1] != 3:
        raise ValueError("directions_eci must have shape (N, 3)")
    normals = np.column_stack([s.normal for s in slits])  # (3, K) body
    dt = t1 - t0
    n_sub = max(1, int(np.ceil(rotation_angle(q0, q1) / max_substep_angle)))
    taus = np.linspace(0.0, 1.0, n_sub + 1)
    grid = np.stack([u @ (quat.dcm(slerp(q0, q1, tau)) @ normals) for tau in taus])  # (n+1, N, K)

    def g(s: float, i: int, k: int) -> float:
        return float(u[i] @ (quat.dcm(slerp(q0, q1, s / dt)) @ normals[:, k]))

    out: list[Crossing] = []
    for j in range(n_sub):
        a, b = grid[j], grid[j + 1]
        hits = np.argwhere((a == 0.0) | (a * b < 0.0))
        sa, sb = taus[j] * dt, taus[j + 1] * dt
        for i, k in hits:
            if a[i, k] == 0.0:
                s_root = sa
            else:
                s_root = brentq(g, sa, sb, args=(int(i), int(k)), xtol=xtol, rtol=4 * np.finfo(float).eps)
            q = slerp(q0, q1, s_root / dt)
            u_body = quat.dcm(q).T @ u[i]
            slit = slits[int(k)]
            alpha = slit.along_angle(u_body)
            if abs(alpha) <= slit.half_length:
                out.append(Crossing(t0 + s_root, int(i), slit.slit_id, alpha))
    out.sort(key=lambda c: (c.time, c.slit_id, c.index))
    return out
