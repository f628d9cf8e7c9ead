"""Rate gyro: the body angular rate plus bias and white noise (rad/s)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


class Gyro:
    def __init__(self, *, rng: np.random.Generator, rate_hz: float = 10.0, noise_std: float = 0.0,
                 bias: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        if noise_std < 0.0 or rate_hz <= 0.0:
            raise ValueError("noise_std must be >= 0 and rate_hz > 0")
        self.rng, self.rate_hz, self.noise_std = rng, float(rate_hz), float(noise_std)
        self.bias = np.broadcast_to(np.asarray(bias, dtype=float), (3,)).copy()

    def ideal(self, omega_body: ArrayLike) -> np.ndarray:
        return np.asarray(omega_body, dtype=float).copy()

    def measure(self, omega_body: ArrayLike) -> np.ndarray:
        """Draws 3 normal variates per call, whatever the noise level."""
        return self.ideal(omega_body) + self.bias + self.noise_std * self.rng.standard_normal(3)
