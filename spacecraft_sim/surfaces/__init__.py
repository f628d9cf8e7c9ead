"""Surface model of a spacecraft for radiation- and aerodynamic-pressure torques (seed 000).

* :mod:`.parts`: the part types (cylinders, panel rings, plates, disks) and their optics;
* :mod:`.geometry`: the compiled geometry the closed forms integrate over;
* :mod:`.model`: :class:`SurfaceModel`, the parts and C;
* :mod:`.spec`: the typed description a scenario writes (units, one error naming the field), and
  the mapping -> model builders through it (:func:`surface_model_from_dict`, :func:`optics_from_dict`);
* :mod:`.arrs`: seed 000's ARRS, read from ``scenarios/surfaces/arrs.yaml``;
* :mod:`.section`: a scenario's ``spacecraft.surfaces``, the built-in ARRS or a surface model.

The imports go one way: parts <- geometry <- model <- spec <- arrs <- section.
"""

from __future__ import annotations

from . import arrs as _arrs
from .arrs import arrs_surface_model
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
from .spec import FROM_DICT_LAYOUT, optics_from_dict, surface_model_from_dict


def __getattr__(name: str) -> float:  # the ARRS_* dimensions, read from the file on first use
    return getattr(_arrs, name)  # type: ignore[no-any-return]

__all__ = [  # and the ARRS_* dimensions (read on first use, .arrs)
    "ABSORBING",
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
    "optics_from_dict",
    "surface_model_from_dict",
]
