"""Surface models as written in a scenario: the typed description of each part (pydantic, one
quantity type for every size and angle), built into :mod:`spacecraft_sim.surfaces.parts`.

Sizes take a length unit (``0.8 m``, ``2.6 ft``; a bare number is in m), angles an angle unit
(``5 deg``; a bare number is in rad): ``0.8 kg`` is refused, naming the field.  The layout is
:data:`FROM_DICT_LAYOUT`; :func:`surface_model_from_dict` and :func:`optics_from_dict` build from a
mapping through these.  ``spacecraft.surfaces`` of a scenario is one of these or the built-in ARRS
(:mod:`spacecraft_sim.surfaces.section`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import Discriminator, Tag, ValidationError, model_validator

from ..schema import CHOICE, FLAG, TEXT, Arr, Int, Q, Section, before, fail, first_error
from ..units import show
from .model import SurfaceModel
from .parts import ABSORBING, Cylinder, Disk, FlatPanel, Optics, PanelRing, Part, SurfaceModelError

Size = Annotated[float, Q("length", lo=0.0, lo_open=True, bare=True)]
Angle = Annotated[float, Q("angle", bare=True)]
Twist = Annotated[float, Q("angle", lo=-math.pi / 2, hi=math.pi / 2, lo_open=True, hi_open=True, display="deg",
                           bare=True)]
Point = Annotated[np.ndarray, Arr("length", (3,), bare=True)]
Direction = Annotated[np.ndarray, Arr("", (3,))]
Fraction = Annotated[float, Q("", lo=0.0, hi=1.0)]
Name = Annotated[str, TEXT]
Flag = Annotated[bool, FLAG]


class OpticsSpec(Section):
    """``{reflection_coefficient: eps0}`` (seed 000's Eq. 8) or some of the three fractions
    (``absorbed`` takes the remainder)."""

    reflection_coefficient: Fraction | None = None
    absorbed: Fraction | None = None
    specular: Fraction | None = None
    diffuse: Fraction | None = None

    @model_validator(mode="after")
    def _check(self) -> OpticsSpec:
        given = sorted(k for k in type(self).model_fields if getattr(self, k) is not None)
        if self.reflection_coefficient is not None and len(given) > 1:
            fail(f"give either reflection_coefficient or absorbed/specular/diffuse, not both (got {given})")
        if not given:
            fail("empty optics")
        try:
            self.build()
        except SurfaceModelError as exc:
            fail(str(exc).removeprefix("optics: "))
        return self

    def build(self) -> Optics:
        if self.reflection_coefficient is not None:
            return Optics.from_reflection_coefficient(self.reflection_coefficient)
        spec, diff = self.specular or 0.0, self.diffuse or 0.0
        absb = self.absorbed if self.absorbed is not None else 1.0 - spec - diff
        return Optics(absorbed=absb, specular=spec, diffuse=diff)


class _PartSpec(Section):
    """What every part has: a name and its main optics (``main_optics``, defaulting to the model's)."""

    part_class: ClassVar[type]
    main_optics: ClassVar[str]

    def kwargs(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key in type(self).model_fields:
            value = getattr(self, key)
            if key == "type" or value is None:
                continue
            if isinstance(value, OpticsSpec):
                value = value.build()
            elif isinstance(value, np.ndarray):
                value = tuple(float(x) for x in value)
            out[key] = value
        return out

    def build(self, name: str, default_optics: Optics | None, *, probe: bool = False) -> Part:
        """The part (named ``name`` unless it has a name; ``probe``: named ``@`` to check it)."""
        kw = self.kwargs()
        if self.main_optics not in kw and default_optics is not None:
            kw[self.main_optics] = default_optics
        if probe:
            kw["name"] = "@"
        kw.setdefault("name", name)
        return self.part_class(**kw)  # type: ignore[no-any-return]

    @model_validator(mode="after")
    def _invariants(self) -> _PartSpec:
        """The part's own checks (a zero axis, a reference along it), named by field."""
        try:
            self.build("@", ABSORBING, probe=True)
        except SurfaceModelError as exc:
            field, _, message = str(exc).removeprefix("@.").partition(": ")
            fail(message, field if field in type(self).model_fields else "")
        return self


class CylinderSpec(_PartSpec):
    type: Annotated[Literal["cylinder"], CHOICE]
    radius: Size  # circumradius of a prism
    length: Size
    axis: Direction | None = None
    centre: Point | None = None
    sides: Annotated[int, Int(0, 1000)] = 0
    optics: OpticsSpec | None = None
    cap_optics: OpticsSpec | None = None
    caps: Flag = True
    reference: Direction | None = None
    phase: Angle = 0.0
    name: Name | None = None
    part_class = Cylinder
    main_optics = "optics"


class PanelRingSpec(_PartSpec):
    type: Annotated[Literal["panel_ring"], CHOICE]
    inner_radius: Annotated[float, Q("length", lo=0.0, bare=True)]
    width: Size
    length: Size
    centre: Point | None = None
    axis: Direction | None = None
    n: Annotated[int, Int(1, 1000)] = 6
    tilt: Twist = 0.0
    phase: Angle = 0.0
    front_optics: OpticsSpec | None = None
    back_optics: OpticsSpec | None = None
    reference: Direction | None = None
    name: Name | None = None
    cant: Twist = 0.0
    part_class = PanelRing
    main_optics = "front_optics"


class FlatPanelSpec(_PartSpec):
    type: Annotated[Literal["flat_panel"], CHOICE]
    width: Size
    length: Size
    centre: Point | None = None
    normal: Direction | None = None
    width_direction: Direction | None = None
    front_optics: OpticsSpec | None = None
    back_optics: OpticsSpec | None = None
    two_sided: Flag = True
    name: Name | None = None
    part_class = FlatPanel
    main_optics = "front_optics"


class DiskSpec(_PartSpec):
    type: Annotated[Literal["disk"], CHOICE]
    radius: Size
    centre: Point | None = None
    normal: Direction | None = None
    optics: OpticsSpec | None = None
    back_optics: OpticsSpec | None = None
    two_sided: Flag = True
    name: Name | None = None
    part_class = Disk
    main_optics = "optics"


_KINDS = {"cylinder": CylinderSpec, "panel_ring": PanelRingSpec, "flat_panel": FlatPanelSpec, "disk": DiskSpec}


def _check_part(value: object) -> object:
    if not isinstance(value, Mapping):
        fail(f"expected a mapping, got {show(value)}")
    if "type" not in value:
        fail(f"missing (one of {sorted(_KINDS)})", "type")
    if value["type"] not in _KINDS:
        fail(f"unknown part type {show(value['type'])} (one of {sorted(_KINDS)})", "type")
    return value


def _part_tag(value: Any) -> str | None:
    kind = value.get("type") if isinstance(value, Mapping) else getattr(value, "type", None)
    return f"~{kind}" if kind in _KINDS else None


PartSpec = Annotated[
    Annotated[CylinderSpec, Tag("~cylinder")] | Annotated[PanelRingSpec, Tag("~panel_ring")]
    | Annotated[FlatPanelSpec, Tag("~flat_panel")] | Annotated[DiskSpec, Tag("~disk")],
    Discriminator(_part_tag),
    before(_check_part),
]


def _check_parts(value: object) -> object:
    if not isinstance(value, list) or not value:
        fail("expected a non-empty list of parts")
    return value


class SurfaceSpec(Section):
    """A surface model (:data:`FROM_DICT_LAYOUT`)."""

    parts: Annotated[list[PartSpec], before(_check_parts)]
    drag_coefficient: Annotated[float, Q("", lo=0.0, lo_open=True, hi=100.0)] = 2.0
    name: Name = ""
    optics: OpticsSpec | None = None  # the default of the parts that give none

    def build(self) -> SurfaceModel:
        default = self.optics.build() if self.optics is not None else None
        parts = tuple(p.build(f"parts[{i}]:{p.type}", default) for i, p in enumerate(self.parts))
        return SurfaceModel(parts, self.drag_coefficient, self.name)

    def to_plain(self) -> dict[str, Any]:
        """The fields given, in SI, as JSON-ready values (what the pressure-torque nodes are given)."""
        return _jsonable_fields(self)


def _jsonable_fields(section: Section) -> dict[str, Any]:
    """The fields given of ``section`` as JSON-ready values (:func:`_jsonable` of each)."""
    return {k: _jsonable(v) for k, v in section.model_dump(exclude_unset=True).items()}


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_jsonable(v) for v in value]
    return value


FROM_DICT_LAYOUT = """\
drag_coefficient: 2.0          # optional (default 2.0), seed 000's C
name: ARRS                     # optional
optics: {reflection_coefficient: 0.2}   # optional default for parts that give none
parts:                         # sizes in a length unit (bare numbers: m), angles in deg or rad (bare: rad)
  - type: cylinder             # circular (sides: 0) or a regular prism (sides >= 3)
    radius: 0.75 m             # circumradius
    length: 1.2 m
    sides: 6
    axis: [0, 1, 0]            # default body +y
    centre: [0 m, 0 m, 0 m]    # mid-length point relative to the centre of mass
    reference: [1, 0, 0]       # azimuth zero (default body x), phase: 0 deg (first face normal)
    caps: true
    optics: {absorbed: 0.8, specular: 0.2, diffuse: 0.0}   # or {reflection_coefficient: 0.2}
    cap_optics: {...}          # optional
  - type: panel_ring
    n: 6
    inner_radius: 0.65 m
    width: 0.6 m
    length: 0.9 m
    centre: [0 m, 0.6 m, 0 m]  # on the axis, in the plane of the panel roots
    axis: [0, 1, 0]
    tilt: 0 deg
    cant: 0 deg                # windmill twist of every panel about its centre line
    phase: 0 deg
    front_optics: {...}
    back_optics: {...}         # optional
  - type: flat_panel           # width, length, centre, normal, width_direction, front_optics, back_optics, two_sided
  - type: disk                 # radius, centre, normal, optics, back_optics, two_sided
"""


def surface_model_from_dict(d: Mapping[str, Any]) -> SurfaceModel:
    """A :class:`~spacecraft_sim.surfaces.model.SurfaceModel` from a mapping in the layout of
    :data:`FROM_DICT_LAYOUT` (bare numbers in SI; quantities with units too), validated by
    :class:`SurfaceSpec`; :class:`~spacecraft_sim.surfaces.parts.SurfaceModelError` names the field."""
    try:
        return SurfaceSpec.model_validate(d).build()
    except ValidationError as exc:
        raise SurfaceModelError(str(first_error(exc))) from None


def optics_from_dict(d: Any, where: str = "optics") -> Optics:
    """:class:`~spacecraft_sim.surfaces.parts.Optics` from ``{reflection_coefficient: eps0}`` or some of
    ``absorbed``/``specular``/``diffuse`` (``absorbed`` takes the remainder; an ``Optics`` is returned
    as it is), validated by :class:`OpticsSpec`; :class:`~spacecraft_sim.surfaces.parts.SurfaceModelError`
    names the field below ``where``."""
    if isinstance(d, Optics):
        return d
    try:
        return OpticsSpec.model_validate(d).build()
    except ValidationError as exc:
        err = first_error(exc)
        raise SurfaceModelError(f"{where}.{err.path}: {err.message}" if err.path
                                else f"{where}: {err.message}") from None


__all__ = ["FROM_DICT_LAYOUT", "OpticsSpec", "PartSpec", "SurfaceSpec", "optics_from_dict",
           "surface_model_from_dict"]
