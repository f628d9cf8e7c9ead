"""The on-board reference field along the orbit, tabulated, with the running Gramian integral of the
minimum-energy pointing law (``docs/magnetic_controller.md``, section 3)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .kalman import OrbitGeometry

Array = NDArray[np.float64]
FieldFn = Callable[[Array], Array]

__all__ = ["FieldTable"]


class FieldTable:
    """The reference field along the orbit on a grid, with the running integral of ``b b^T``
    (``b = (-B.Q, B.P)``, the in-plane precession direction of an axial dipole on the orbit normal),
    extended lazily: the Gramian of the minimum-energy law over any window in O(1)."""

    def __init__(self, field: FieldFn, geometry: OrbitGeometry, t0: float, step: float, chunk: float) -> None:
        self.field, self.geo, self.t0, self.h, self.chunk = (
            field,
            geometry,
            float(t0),
            float(step),
            float(chunk),
        )
        self.times = np.zeros(0)
        self.b_eci = np.zeros((0, 3))
        self.cum = np.zeros((0, 3))  # integrals of b1^2, b1 b2, b2^2 from t0
        self._extend(self.t0 + chunk)

    def _extend(self, t_end: float) -> None:
        n_have = self.times.size
        n_new = math.ceil((t_end - self.t0) / self.h) + 1
        if n_new <= n_have:
            return
        tt = self.t0 + self.h * np.arange(n_have, n_new)
        b_eci = np.asarray(self.field(tt), dtype=float).reshape(-1, 3)
        b1 = -(b_eci @ self.geo.Q)
        b2 = b_eci @ self.geo.P
        g = np.stack((b1 * b1, b1 * b2, b2 * b2), axis=-1)
        if n_have == 0:
            prev_g, start = g[:1], np.zeros(3)
            inc = np.vstack((np.zeros((1, 3)), 0.5 * self.h * (g[1:] + g[:-1])))
        else:
            prev_g, start = self._g_last[None, :], self.cum[-1]
            inc = 0.5 * self.h * (g + np.vstack((prev_g, g[:-1])))
        self._g_last = g[-1]
        self.times = np.concatenate((self.times, tt))
        self.b_eci = np.vstack((self.b_eci, b_eci))
        self.cum = np.vstack((self.cum, start + np.cumsum(inc, axis=0)))

    def _index(self, t: float) -> tuple[int, float]:
        if t > self.times[-1]:
            self._extend(t + self.chunk)
        u = (t - self.t0) / self.h
        i = min(max(math.floor(u), 0), self.times.size - 2)
        return i, min(max(u - i, 0.0), 1.0)

    def integral(self, t: float) -> Array:
        i, w = self._index(t)
        return (1.0 - w) * self.cum[i] + w * self.cum[i + 1]

    def field_at(self, t: float) -> Array:
        """Reference field (eci, T) at ``t``, linear between grid points."""
        i, w = self._index(t)
        return (1.0 - w) * self.b_eci[i] + w * self.b_eci[i + 1]

    def gramian(self, t_a: float, t_b: float) -> Array:
        g = self.integral(t_b) - self.integral(t_a)
        return np.array([[g[0], g[1]], [g[1], g[2]]])
