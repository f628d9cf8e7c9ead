"""The cross product, fast for single 3-vectors (``np.cross`` costs ~30 us per call on them, most
of a plain-loop step's budget); the same products and differences, so bit-identical to ``np.cross``."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["cross"]


def cross(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """``a x b`` for (3,) vectors, or broadcast (..., 3) arrays through ``np.cross``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape == b.shape == (3,):
        a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
        b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
        return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    return np.cross(a, b)
