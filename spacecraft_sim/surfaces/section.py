"""The scenario's ``spacecraft.surfaces``: the built-in ARRS of seed 000 (:class:`BuiltinArrs`,
``scenarios/surfaces/arrs.yaml``, with its open parameters) or a surface model
(:class:`~spacecraft_sim.surfaces.spec.SurfaceSpec`).

Above both :mod:`.spec` and :mod:`.arrs` (which reads its file through the spec), so the imports of
the package go one way.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import Discriminator, Tag

from ..schema import CHOICE, Q, Section, before, fail
from ..units import show
from .arrs import arrs_surface_model
from .model import SurfaceModel
from .spec import SurfaceSpec, Twist, _jsonable_fields


class BuiltinArrs(Section):
    """The built-in ARRS of seed 000 (``scenarios/surfaces/arrs.yaml``) with its open parameters."""

    builtin: Annotated[Literal["arrs"], CHOICE]
    panel_cant: Twist = 0.0  # the windmill twist of the six panels
    drag_coefficient: Annotated[float, Q("", lo=0.0, lo_open=True, hi=100.0)] = 2.0

    def build(self) -> SurfaceModel:
        return arrs_surface_model(panel_cant=self.panel_cant, drag_coefficient=self.drag_coefficient)

    def to_plain(self) -> dict[str, Any]:
        return _jsonable_fields(self)


def _check_surfaces(value: object) -> object:
    if value == "arrs":
        return {"builtin": "arrs"}
    if not isinstance(value, Mapping):
        fail(f"{show(value)} is neither 'arrs' (the built-in ARRS) nor a surface model mapping")
    return value


def _surfaces_tag(value: Any) -> str:
    builtin = isinstance(value, BuiltinArrs) or (isinstance(value, Mapping) and "builtin" in value)
    return "~builtin" if builtin else "~model"


Surfaces = Annotated[
    Annotated[BuiltinArrs, Tag("~builtin")] | Annotated[SurfaceSpec, Tag("~model")],
    Discriminator(_surfaces_tag),
    before(_check_surfaces, also={"const": "arrs"}),
]
"""``spacecraft.surfaces``: ``arrs``, ``{builtin: arrs, panel_cant: ..., drag_coefficient: ...}`` or a
surface model."""


def surfaces_mapping(surfaces: BuiltinArrs | SurfaceSpec | None) -> dict[str, Any]:
    """A scenario's ``spacecraft.surfaces`` as a plain SI mapping (JSON-ready: what the pressure-torque
    nodes are given); none given: the built-in ARRS."""
    return surfaces.to_plain() if surfaces is not None else {"builtin": "arrs"}


__all__ = ["BuiltinArrs", "Surfaces", "surfaces_mapping"]
