"""The controllers' cross product: :func:`spacecraft_sim.vec3.cross` (fast on (3,) vectors)."""

from __future__ import annotations

from ..vec3 import cross

__all__ = ["cross"]
