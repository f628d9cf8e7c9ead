"""Gravity-gradient torque on a rigid body in a spherical Earth's field (seed 000, Eqs. (9), (10)).

Body-frame, SI: ``mu`` in m^3/s^2, position in m, inertia in kg m^2, torque in N m.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def gravity_gradient_torque(mu: float, r_body: ArrayLike, inertia: ArrayLike) -> Array:
    """``T = 3 mu / R^3 * r_hat x (I . r_hat)`` (seed 000, Eq. (9)).

    ``r_body`` is the position of the spacecraft's centre of mass from Earth's centre, resolved
    in body axes (the torque is even in ``r_hat``, so the opposite convention, Earth from the
    spacecraft, gives the same torque).  ``inertia`` is the full inertia dyadic about the centre
    of mass in body axes, so products of inertia are kept.  With principal axes
    (``I = diag(I_x, I_y, I_z)``) this is Eq. (10)::

        T_x = 3 mu/R^3 (I_z - I_y) r_y r_z
        T_y = 3 mu/R^3 (I_x - I_z) r_z r_x
        T_z = 3 mu/R^3 (I_y - I_x) r_x r_y

    (the printed Eq. (10) is OCR-garbled in its direction-cosine indices; the form above is
    what Eq. (9) gives, and it is the one tested).  The expression is the leading term of the
    expansion in (body size / R); the next term is smaller by a factor of order size / R.

    Args:
        mu: Earth's gravitational parameter, m^3/s^2 (seed 000 uses 3.9876e14).
        r_body: spacecraft position from Earth's centre in body axes, m, shape ``(..., 3)``.
        inertia: inertia dyadic in body axes, kg m^2, shape ``(3, 3)`` or ``(..., 3, 3)``.

    Returns:
        Torque, N m, body axes, shape ``(..., 3)``.
    """
    r = np.asarray(r_body, dtype=float)
    inertia = np.asarray(inertia, dtype=float)
    radius = np.linalg.norm(r, axis=-1, keepdims=True)
    r_hat = r / radius
    i_r = np.einsum("...ij,...j->...i", inertia, r_hat)
    return 3.0 * mu / radius**3 * np.cross(r_hat, i_r)
