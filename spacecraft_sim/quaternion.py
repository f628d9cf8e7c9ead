"""Quaternions (Euler symmetric parameters) and the paper's 3-1-2 Euler angles.

Convention, used everywhere in the project and on every topic:

* A quaternion is ``q = [w, x, y, z]`` (scalar first), Hamilton product, unit norm.
* The attitude quaternion ``q`` rotates **body** vectors into the **inertial** frame:
  ``v_inertial = rotate(q, v_body)``.  This is ROS's ``orientation`` of child frame ``body`` in
  parent frame ``eci`` (on the wire ROS orders the fields x, y, z, w).
* ``dcm(q)`` is the matrix of that rotation, ``v_inertial = dcm(q) @ v_body``; its transpose takes
  inertial vectors into the body.
* Kinematics with the body rate ``omega`` (rad/s, body frame): ``q_dot = 0.5 * q (x) [0, omega]``.
  Seed 000's Appendix writes the same equations in Euler symmetric parameters
  (alpha1, alpha2, gamma1, gamma2).

Seed 000's attitude angles are a 3-1-2 sequence from inertial to body: ``psi`` about the inertial
Z axis, ``phi`` about the first-displaced x axis, ``theta`` about the second-displaced y axis
(the nominal spin axis), so that ``C_body_from_inertial = R_y(theta) R_x(phi) R_z(psi)`` with the
frame-rotation matrices ``R_i`` below.

Vectorised rotations of a series (the analysis) go through :func:`rotation`, a
``scipy.spatial.transform.Rotation`` of the same attitudes (scipy orders a quaternion scalar
**last**, ``[x, y, z, w]``; :func:`rotation` reorders, and its ``apply`` is ``rotate``, body to
inertial).  The hot paths of the plant and the torques keep the closed forms below
(:func:`rotate_inverse_many`), which the graph and the plain loop share to the bit.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

Array = NDArray[np.float64]


def normalize(q: ArrayLike) -> Array:
    """Unit quaternion with non-negative scalar part (the same rotation)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q)
    return -q if q[0] < 0.0 else q


def multiply(p: ArrayLike, q: ArrayLike) -> Array:
    """Hamilton product ``p (x) q``."""
    pw, px, py, pz = np.asarray(p, dtype=float)
    qw, qx, qy, qz = np.asarray(q, dtype=float)
    return np.array(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ]
    )


def conjugate(q: ArrayLike) -> Array:
    q = np.asarray(q, dtype=float)
    return np.array([q[0], -q[1], -q[2], -q[3]])


def from_axis_angle(axis: ArrayLike, angle: float) -> Array:
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    half = 0.5 * angle
    return np.concatenate(([np.cos(half)], np.sin(half) * axis))


def dcm(q: ArrayLike) -> Array:
    """Rotation matrix of ``q``: ``v_inertial = dcm(q) @ v_body``."""
    w, x, y, z = np.asarray(q, dtype=float)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def from_dcm(m: ArrayLike) -> Array:
    """Quaternion of a rotation matrix (Shepperd's method, numerically safe)."""
    m = np.asarray(m, dtype=float)
    tr = np.trace(m)
    k = int(np.argmax([tr, m[0, 0], m[1, 1], m[2, 2]]))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + 2 * m[0, 0] - tr)
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + 2 * m[1, 1] - tr)
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + 2 * m[2, 2] - tr)
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    return normalize(q)


def rotate(q: ArrayLike, v: ArrayLike) -> Array:
    """Body vector ``v`` expressed in the inertial frame."""
    return dcm(q) @ np.asarray(v, dtype=float)


def rotate_inverse(q: ArrayLike, v: ArrayLike) -> Array:
    """Inertial vector ``v`` expressed in the body frame."""
    return dcm(q).T @ np.asarray(v, dtype=float)


def rotate_inverse_many(q: ArrayLike, v: ArrayLike) -> Array:
    """Row-wise :func:`rotate_inverse`, broadcast over leading axes: quaternions ``(..., 4)`` and
    inertial vectors ``(..., 3)`` -> body vectors (``C(q)^T v``; ``q`` taken as unit)."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    out = np.empty(np.broadcast_shapes(q.shape[:-1], v.shape[:-1]) + (3,))
    out[..., 0] = (1 - 2 * (y * y + z * z)) * vx + 2 * (x * y + w * z) * vy + 2 * (x * z - w * y) * vz
    out[..., 1] = 2 * (x * y - w * z) * vx + (1 - 2 * (x * x + z * z)) * vy + 2 * (y * z + w * x) * vz
    out[..., 2] = 2 * (x * z + w * y) * vx + 2 * (y * z - w * x) * vy + (1 - 2 * (x * x + y * y)) * vz
    return out


def rotation(q: ArrayLike) -> Rotation:
    """The attitude(s) ``q`` (``(4,)`` or ``(N, 4)``, scalar first, body to inertial) as a
    ``scipy.spatial.transform.Rotation`` (scalar last inside; normalised by scipy): its
    ``apply(v)`` is :func:`rotate` (body to inertial), ``inv().apply(v)`` :func:`rotate_inverse`,
    ``as_matrix()`` :func:`dcm`."""
    from scipy.spatial.transform import Rotation

    q = np.asarray(q, dtype=float)
    return Rotation.from_quat(np.concatenate((q[..., 1:], q[..., :1]), axis=-1))


def rotate_many(q: ArrayLike, v: ArrayLike) -> Array:
    """Row-wise :func:`rotate`: ``(N, 4)`` attitudes, ``(N, 3)`` body vectors (or one ``(3,)`` for
    all) -> ``(N, 3)`` inertial vectors, by :func:`rotation` (the quaternions need not be unit)."""
    return np.asarray(rotation(np.atleast_2d(q)).apply(np.asarray(v, dtype=float)), dtype=float)


def derivative(q: ArrayLike, omega_body: ArrayLike) -> Array:
    """``q_dot = 0.5 q (x) [0, omega]`` for the body rate ``omega`` (seed 000, Appendix)."""
    w, x, y, z = np.asarray(q, dtype=float)
    p, r, s = np.asarray(omega_body, dtype=float)
    return 0.5 * np.array(
        [
            -x * p - y * r - z * s,
            w * p + y * s - z * r,
            w * r - x * s + z * p,
            w * s + x * r - y * p,
        ]
    )


# --- Frame rotations and the 3-1-2 sequence ----------------------------------------------------


def frame_rotation(axis: int, angle: float) -> Array:
    """Matrix taking coordinates into a frame rotated by ``angle`` about ``axis`` (0=x, 1=y, 2=z)."""
    c, s = np.cos(angle), np.sin(angle)
    if axis == 0:
        return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])
    if axis == 1:
        return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def body_from_inertial_312(psi: float, phi: float, theta: float) -> Array:
    """``C = R_y(theta) R_x(phi) R_z(psi)``: inertial coordinates into body (seed 000, Appendix)."""
    return frame_rotation(1, theta) @ frame_rotation(0, phi) @ frame_rotation(2, psi)


def euler312_from_quaternion(q: ArrayLike) -> tuple[Any, Any, Any]:
    """``(psi, phi, theta)`` of attitude quaternions (body to inertial, as above); ``phi`` in
    [-pi/2, pi/2], ``psi`` and ``theta`` in (-pi, pi].

    ``q`` is one quaternion ``(4,)`` (three floats back) or a series ``(..., 4)`` (three arrays),
    taken as unit.  With ``C = dcm(q).T = R_y(theta) R_x(phi) R_z(psi)`` (inertial into body):
    ``C[1] = (-cos(phi) sin(psi), cos(phi) cos(psi), sin(phi))``, ``C[0, 2] = -sin(theta) cos(phi)``
    and ``C[2, 2] = cos(theta) cos(phi)``; the five elements are formed from ``q`` directly.
    """
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    c10 = 2 * (x * y - w * z)  # C[i, j] = dcm(q)[j, i]
    c11 = 1 - 2 * (x * x + z * z)
    c12 = 2 * (y * z + w * x)
    c02 = 2 * (x * z - w * y)
    c22 = 1 - 2 * (x * x + y * y)
    phi = np.arcsin(np.clip(c12, -1.0, 1.0))
    psi = np.arctan2(-c10, c11)
    theta = np.arctan2(-c02, c22)
    if q.ndim == 1:
        return float(psi), float(phi), float(theta)
    return psi, phi, theta


def quaternion_from_euler312(psi: float, phi: float, theta: float) -> Array:
    """Attitude quaternion (body to inertial) of the 3-1-2 angles."""
    return from_dcm(body_from_inertial_312(psi, phi, theta).T)


def wrap_angle(a: ArrayLike) -> Any:
    """Angle(s) wrapped into (-pi, pi]: an array for an array, a numpy float for a number."""
    return -((np.pi - np.asarray(a)) % (2.0 * np.pi) - np.pi)
