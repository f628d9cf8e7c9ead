"""Surface model of a spacecraft for radiation- and aerodynamic-pressure torques (seed 000).

* :mod:`.parts`: the part types (cylinders, panel rings, plates, disks) and their optics;
* :mod:`.geometry`: the compiled geometry the closed forms integrate over;
* :mod:`.model`: :class:`SurfaceModel`, the parts and C;
* :mod:`.spec`: the typed description a scenario writes (units, one error naming the field);
* :mod:`.arrs`: seed 000's ARRS, read from ``scenarios/surfaces/arrs.yaml``.
"""

from __future__ import annotations

from .arrs import (
    ARRS_CYLINDER_LENGTH,
    ARRS_L2,
    ARRS_PANEL_LENGTH,
    ARRS_PANEL_WIDTH,
    ARRS_REFLECTION,
    ARRS_SIDE,
    arrs_surface_model,
)
from .geometry import (
    CircularWall,
    FlatFace,
    Geometry,
    Occluder,
    PolygonOccluder,
    PrismOccluder,
    RoundOccluder,
    compile_geometry,
)
from .model import SurfaceModel
from .parts import (
    ABSORBING,
    Cylinder,
    Disk,
    FlatPanel,
    Optics,
    PanelRing,
    Part,
    SurfaceModelError,
    Vec,
    azimuth_frame,
)
from .spec import FROM_DICT_LAYOUT

__all__ = [
    "ABSORBING",
    "ARRS_CYLINDER_LENGTH",
    "ARRS_L2",
    "ARRS_PANEL_LENGTH",
    "ARRS_PANEL_WIDTH",
    "ARRS_REFLECTION",
    "ARRS_SIDE",
    "FROM_DICT_LAYOUT",
    "CircularWall",
    "Cylinder",
    "Disk",
    "FlatFace",
    "FlatPanel",
    "Geometry",
    "Occluder",
    "Optics",
    "PanelRing",
    "Part",
    "PolygonOccluder",
    "PrismOccluder",
    "RoundOccluder",
    "SurfaceModel",
    "SurfaceModelError",
    "Vec",
    "arrs_surface_model",
    "azimuth_frame",
    "compile_geometry",
]
