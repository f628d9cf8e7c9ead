"""Three-axis magnetometer: the geomagnetic field in body axes, with bias, misalignment and noise.

``ideal(q, b_eci) = dcm(q).T @ b_eci`` (T) for the attitude quaternion ``q`` (body -> eci) and the
field ``b_eci`` (T, eci, e.g. IGRF at the spacecraft position rotated into eci).  ``measure`` reads
the field in the actual (misaligned) sensor axes and adds a constant bias (T, per axis, e.g. the
spacecraft's own residual field at the sensor) and white Gaussian noise (T, 1 sigma per axis).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import quaternion as quat
from ._common import check_rng, misalignment_matrix, noise_per_axis, per_axis, positive, quat4, vec3

Array = NDArray[np.float64]

__all__ = ["Magnetometer"]


class Magnetometer:
    """Three-axis magnetometer.

    Parameters
    ----------
    rng : numpy.random.Generator
    rate_hz : float
        Sample rate (Hz).
    noise_std : float or (3,)
        White-noise standard deviation (T) per sensor axis.
    bias : float or (3,)
        Constant bias (T) per sensor axis.
    misalignment : (3,)
        Mounting misalignment rotation vector (rad, body).
    """

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        rate_hz: float = 10.0,
        noise_std: float | ArrayLike = 0.0,
        bias: float | ArrayLike = 0.0,
        misalignment: ArrayLike = (0.0, 0.0, 0.0),
    ) -> None:
        self.rng = check_rng(rng)
        self.rate_hz = positive(rate_hz, "rate_hz")
        self.noise_std = noise_per_axis(noise_std, 3)
        self.bias = per_axis(bias, 3)
        self.misalignment = vec3(misalignment, "misalignment")
        self._m = misalignment_matrix(self.misalignment)

    def ideal(self, q: ArrayLike, b_eci: ArrayLike) -> Array:
        """Field in body axes (T): ``dcm(q).T @ b_eci``."""
        return quat.dcm(quat4(q)).T @ vec3(b_eci, "b_eci")

    def measure(self, q: ArrayLike, b_eci: ArrayLike) -> Array:
        """Field in the misaligned sensor axes + bias + noise (T); draws 3 normal variates."""
        noise = self.rng.standard_normal(3)
        return self._m.T @ self.ideal(q, b_eci) + self.bias + self.noise_std * noise
