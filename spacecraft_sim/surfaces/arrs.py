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


_CONSTANTS = {
    "ARRS_SIDE": lambda: _parts()[0].radius,
    "ARRS_CYLINDER_LENGTH": lambda: _parts()[0].length,
    "ARRS_L2": lambda: _parts()[1].centre[1],
    "ARRS_PANEL_WIDTH": lambda: _parts()[1].width,
    "ARRS_PANEL_LENGTH": lambda: _parts()[1].length,
    "ARRS_REFLECTION": lambda: _parts()[0].optics.specular,
}
"""The file's dimensions by their names in seed 000, read on first use (the file is read once):
``ARRS_SIDE`` W, the hexagon's side = circumradius; ``ARRS_CYLINDER_LENGTH`` L = L1 + L2;
``ARRS_L2`` the centre of mass to the solar-panel end; ``ARRS_PANEL_WIDTH`` d; ``ARRS_PANEL_LENGTH``
h (radial); ``ARRS_REFLECTION`` eps0 (m; eps0 a fraction)."""


def __getattr__(name: str) -> float:
    if name in _CONSTANTS:
        return float(_CONSTANTS[name]())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def arrs_surface_model(circular: bool = False, eps0: float | None = None,
                       drag_coefficient: float | None = None, panel_cant: float = 0.0) -> SurfaceModel:
    """The ARRS of seed 000, Fig. 1 (``scenarios/surfaces/arrs.yaml``).

    ``circular=True`` gives the paper's assumption 3 (the sides a circular cylinder of the same
    perimeter, radius ``3 W / pi``, the panels starting at that radius).  ``eps0``: every surface's
    reflection coefficient instead of the file's (0.1); ``drag_coefficient``: C instead of the file's
    (2); ``panel_cant`` (rad): the windmill twist of every panel (:class:`PanelRing`'s ``cant``),
    zero in Fig. 1; ``scenarios/arrs.yaml`` fits it to the paper's solar spin-up (``docs/table2.md``).
    """
    model = _from_file()
    body, panels = _parts()
    if eps0 is not None and eps0 != body.optics.specular:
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


__all__ = ["arrs_surface_model"]  # and the ARRS_* dimensions (module __getattr__)
