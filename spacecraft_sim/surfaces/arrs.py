"""The ARRS of seed 000 (Fig. 1): the built-in surface model, read from
``scenarios/surfaces/arrs.yaml`` (installed as ``spacecraft_sim/data/arrs_surfaces.yaml``).

The file holds the geometry (every dimension ASSUMED, reasons there and in
``docs/pressure_torques.md``); the code holds only the variants the papers and the fits ask for:
assumption 3's circular cylinder, another reflection coefficient, the fitted panel twist and C.
"""

from __future__ import annotations

import functools
import math
from dataclasses import replace
from pathlib import Path

from .. import yamlsafe
from .model import SurfaceModel
from .parts import Cylinder, Optics, PanelRing

DATA = Path(__file__).resolve().parents[1] / "data" / "arrs_surfaces.yaml"
"""The ARRS geometry (a link to ``scenarios/surfaces/arrs.yaml`` in the source tree)."""


@functools.lru_cache(maxsize=1)
def _from_file() -> SurfaceModel:
    from ..schema import validate
    from .spec import SurfaceSpec

    model = validate(SurfaceSpec, yamlsafe.load(DATA.read_text(encoding="utf-8"))).build()
    body, panels = model.parts
    if not (isinstance(body, Cylinder) and body.sides == 6 and isinstance(panels, PanelRing)):
        raise ValueError(f"{DATA}: the ARRS is a hexagonal cylinder and a panel ring, in that order")
    return model


def _parts() -> tuple[Cylinder, PanelRing]:
    body, panels = _from_file().parts
    return body, panels  # type: ignore[return-value]


ARRS_SIDE = _parts()[0].radius
"""Hexagon side width W = circumradius, m (assumed): 1.6 m across the corners, 1.39 m across flats."""
ARRS_CYLINDER_LENGTH = _parts()[0].length
"""Length L = L1 + L2 of the hexagonal cylinder, m (assumed)."""
ARRS_L2 = _parts()[1].centre[1]
"""Distance from the centre of mass to the solar-panel end, m (assumed L1 = L2)."""
ARRS_PANEL_WIDTH = _parts()[1].width
"""Solar panel width d, m (assumed)."""
ARRS_PANEL_LENGTH = _parts()[1].length
"""Solar panel length h (radial, from the face at the apothem to 1.50 m from the axis), m (assumed)."""
ARRS_REFLECTION = _parts()[0].optics.specular
"""Seed 000's eps0, the specularly reflected fraction (assumed, every surface)."""


def arrs_surface_model(circular: bool = False, eps0: float = ARRS_REFLECTION,
                       drag_coefficient: float | None = None, panel_cant: float = 0.0) -> SurfaceModel:
    """The ARRS of seed 000, Fig. 1 (``scenarios/surfaces/arrs.yaml``).

    ``circular=True`` gives the paper's assumption 3 (the sides a circular cylinder of the same
    perimeter, radius ``3 W / pi``, the panels starting at that radius).  ``eps0``: every surface's
    reflection coefficient instead of the file's; ``drag_coefficient``: C instead of the file's
    (2); ``panel_cant`` (rad): the windmill twist of every panel (:class:`PanelRing`'s ``cant``),
    zero in Fig. 1; ``scenarios/arrs.yaml`` fits it to the paper's solar spin-up (``docs/table2.md``).
    """
    model = _from_file()
    body, panels = _parts()
    if eps0 != ARRS_REFLECTION:
        optics = Optics.from_reflection_coefficient(eps0)
        body, panels = replace(body, optics=optics), replace(panels, front_optics=optics)
    if circular:
        r3 = 3.0 * body.radius / math.pi
        body = replace(body, radius=r3, sides=0)
        panels = replace(panels, inner_radius=r3)
    if panel_cant:
        panels = replace(panels, cant=panel_cant)
    c = model.drag_coefficient if drag_coefficient is None else drag_coefficient
    return SurfaceModel((body, panels), c, name=model.name + (" (circular)" if circular else ""))


__all__ = ["ARRS_CYLINDER_LENGTH", "ARRS_L2", "ARRS_PANEL_LENGTH", "ARRS_PANEL_WIDTH", "ARRS_REFLECTION",
           "ARRS_SIDE", "arrs_surface_model"]
