"""Helpers shared by the sensor models: vector checks, mounting misalignment, noisy unit vectors.

Error model shared by all sensors
---------------------------------
* ``ideal(...)`` is the perfect instrument: exact geometry, no noise, no bias, no misalignment.
* ``measure(...)`` is the real instrument: the *actual* mounting (nominal mounting rotated by the
  misalignment), a constant bias and zero-mean white Gaussian noise drawn from the sensor's
  ``numpy.random.Generator``.  Every call draws the same number of variates whatever the noise level,
  so a scenario's random stream does not shift when a standard deviation is set to zero.

Misalignment is a small rotation vector ``m`` (rad, body frame): the sensor's actual axes are its
nominal axes rotated by ``|m|`` about ``m / |m|``, ``a_actual = M @ a_nominal`` with
``M = misalignment_matrix(m)``.  A body vector read in the actual sensor axes is ``M.T @ v``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import quaternion as quat

Array = NDArray[np.float64]


def vec3(v: ArrayLike, name: str = "vector") -> Array:
    """``v`` as a float array of shape (3,), with a readable error otherwise."""
    a = np.asarray(v, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a}")
    return a


def unit(v: ArrayLike, name: str = "vector") -> Array:
    """Unit vector along ``v`` (which must be non-zero)."""
    a = vec3(v, name)
    n = float(np.linalg.norm(a))
    if n == 0.0:
        raise ValueError(f"{name} must be non-zero")
    return a / n


def quat4(q: ArrayLike, name: str = "q") -> Array:
    """Attitude quaternion ``[w, x, y, z]`` (body -> eci), normalised."""
    a = np.asarray(q, dtype=float)
    if a.shape != (4,):
        raise ValueError(f"{name} must have shape (4,), got {a.shape}")
    n = float(np.linalg.norm(a))
    if not np.isfinite(n) or n == 0.0:
        raise ValueError(f"{name} must be a finite non-zero quaternion")
    return a / n


def check_rng(rng: object) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator (seeded by the scenario)")
    return rng


def non_negative(x: float, name: str) -> float:
    x = float(x)
    if not np.isfinite(x) or x < 0.0:
        raise ValueError(f"{name} must be finite and >= 0, got {x}")
    return x


def positive(x: float, name: str) -> float:
    x = float(x)
    if not np.isfinite(x) or x <= 0.0:
        raise ValueError(f"{name} must be finite and > 0, got {x}")
    return x


def per_axis(x: float | ArrayLike, n: int) -> Array:
    """A scalar or an ``(n,)`` value as an ``(n,)`` float array of its own (a copy)."""
    return np.broadcast_to(np.asarray(x, dtype=float), (n,)).copy()


def noise_per_axis(x: float | ArrayLike, n: int, name: str = "noise_std") -> Array:
    """A white-noise standard deviation per axis (:func:`per_axis`), finite and >= 0."""
    v = per_axis(x, n)
    if np.any(v < 0.0) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite and >= 0, got {v}")
    return v


def misalignment_matrix(rotation_vector: ArrayLike) -> Array:
    """``M`` with ``a_actual = M @ a_nominal`` for a misalignment rotation vector (rad, body)."""
    m = vec3(rotation_vector, "misalignment")
    angle = float(np.linalg.norm(m))
    if angle == 0.0:
        return np.eye(3)
    return quat.dcm(quat.from_axis_angle(m / angle, angle))


def perturb_unit_vector(u: Array, sigma: float, normals: Array) -> Array:
    """``normalize(u + sigma * normals)``: a direction with angular noise ``sigma`` (rad) per axis.

    To first order the error is perpendicular to ``u`` with standard deviation ``sigma`` about each
    of the two perpendicular axes (the component of ``normals`` along ``u`` drops out).
    """
    w = u + sigma * normals
    return w / np.linalg.norm(w)


def in_earth_shadow(r_eci: ArrayLike, sun_eci: ArrayLike, radius: float | None = None) -> bool:
    """Cylindrical Earth shadow (:func:`spacecraft_sim.sun.shadow_cylindrical`): True when eclipsed.

    ``r_eci`` is the spacecraft position and ``sun_eci`` the Sun's geocentric position (m, eci);
    ``radius`` defaults to the Earth's equatorial radius.  Penumbra and oblateness are ignored.
    """
    from ..constants import R_EARTH
    from ..sun import shadow_cylindrical

    lit = shadow_cylindrical(
        vec3(r_eci, "r_eci"), vec3(sun_eci, "sun_eci"), R_EARTH if radius is None else radius
    )
    return bool(lit == 0.0)
