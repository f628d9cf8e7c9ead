"""The surface model: its parts, its aerodynamic coefficient, its compiled geometry (seed 000)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from .geometry import Geometry, compile_geometry
from .parts import Cylinder, Disk, FlatPanel, PanelRing, Part, SurfaceModelError, _positive


@dataclass(frozen=True)
class SurfaceModel:
    """The spacecraft's exposed surfaces and its aerodynamic coefficient ``drag_coefficient`` (seed
    000's ``C`` in Eqs. 11-12: the force on a windward element is ``1/2 C rho V^2 cos dA``)."""

    parts: tuple[Part, ...]
    drag_coefficient: float = 2.0
    name: str = ""

    def __post_init__(self) -> None:
        parts = tuple(self.parts)
        if not parts:
            raise SurfaceModelError("parts: a surface model needs at least one part")
        for i, p in enumerate(parts):
            if not isinstance(p, (Cylinder, PanelRing, FlatPanel, Disk)):
                raise SurfaceModelError(f"parts[{i}]: not a surface part: {p!r}")
        object.__setattr__(self, "parts", parts)
        object.__setattr__(self, "drag_coefficient", _positive(self.drag_coefficient, "drag_coefficient"))

    @cached_property
    def geometry(self) -> Geometry:
        return compile_geometry(self.parts)

    @property
    def total_area(self) -> float:
        g = self.geometry
        return sum(f.area for f in g.faces) + sum(2 * math.pi * w.radius * (w.y1 - w.y0) for w in g.walls)


__all__ = ["SurfaceModel"]
