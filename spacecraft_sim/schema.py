"""The typed scenario tree's building blocks (pydantic v2, pint for units).

A scenario section is a :class:`Section` (a frozen pydantic model, ``extra="forbid"``); its fields
are annotated with the metadata below, each of which validates the value as written in the papers'
units and says what is allowed:

* ``Annotated[float, Q("m", lo=0, lo_open=True, display="km")]``: one quantity type for every
  scalar: pint converts the text to the SI unit (``"length"``, ``"angle"``, ... name the same SI
  units: ``Quantity["length"]`` is ``Annotated[float, Q("m")]``), a wrong dimension is refused, and
  ``lo``/``hi`` bound the SI value;
* ``Annotated[np.ndarray, Arr("kg*m**2", (3, 3))]``: an array of such quantities;
* ``Annotated[Literal["a", "b"], CHOICE]``, ``Annotated[str, TEXT]``, ``Annotated[bool, FLAG]``,
  ``Annotated[int, Int(lo, hi)]``.

:func:`validate` turns pydantic's :class:`~pydantic.ValidationError` into one
:class:`ScenarioError` from its *first* error, naming the field by its dotted path, e.g.
``orbit.eccentricity: 1.2 is out of range (allowed: 0 <= value < 1)``.  Checks across the fields
of a section are its model's ``mode="after"`` validators; they report with :func:`fail`.
"""

from __future__ import annotations

import math
import typing
from collections.abc import Callable, ItemsView, Iterator, Mapping
from dataclasses import dataclass
from typing import Annotated, Any, ClassVar, NoReturn, TypeVar

import numpy as np
from pydantic import BaseModel, ConfigDict, PrivateAttr, ValidationError, model_validator
from pydantic_core import PydanticCustomError, core_schema

from .units import UnitError, _as_float, array_to_si, show, to_si, yaml_number_hint


class ScenarioError(ValueError):
    """One clear problem in a scenario, naming the field."""

    def __init__(self, path: str, message: str):
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}" if path else message)


def fail(message: str, sub: str = "") -> NoReturn:
    """Inside a validator: the one error of this value (``sub``: a path below it, e.g. ``inertia``)."""
    raise PydanticCustomError("scenario", "{message}", {"message": message, "sub": sub})


DIMENSIONS = {"length": "m", "angle": "rad", "time": "s", "mass": "kg", "rate": "rad/s", "frequency": "Hz",
              "dimensionless": ""}
"""Dimension names a quantity may be given by (each its SI unit)."""

_ANY_NUMBER_OR_TEXT: dict[str, Any] = {"anyOf": [{"type": "number"}, {"type": "string"}]}


@dataclass(frozen=True)
class Q:
    """A scalar quantity converted to ``unit`` (SI, or a name of :data:`DIMENSIONS`); ``lo``/``hi``
    bound it (inclusive unless open).  ``bare``: a number without a unit is taken in ``unit``
    (surface sizes, written in SI); otherwise only a dimensionless field or zero may omit it."""

    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    display: str = ""  # the unit to show ranges in (e.g. "deg"); defaults to the SI unit
    bare: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "unit", DIMENSIONS.get(self.unit, self.unit))

    def parse(self, value: object) -> float:
        try:
            if self.bare and isinstance(value, (int, float)) and not isinstance(value, bool):
                v = _as_float(value)
            else:
                v = float(to_si(value, self.unit))
        except UnitError as exc:
            fail(f"{exc} ({self.allowed()})")
        if not math.isfinite(v):
            fail(f"{show(value)} is not finite ({self.allowed()})")
        bad_lo = self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo)
        bad_hi = self.hi is not None and (v >= self.hi if self.hi_open else v > self.hi)
        if bad_lo or bad_hi:
            fail(f"{show(value)} is out of range ({self.allowed()})")
        return v

    def allowed(self) -> str:
        unit = self.display or self.unit or ""
        scale = float(to_si(f"1 {self.display}", self.unit)) if self.display else 1.0

        def fmt(x: float) -> str:
            return f"{x / scale:g}" + (f" {unit}" if unit else "")

        parts = []
        if self.lo is not None:
            parts.append(f"{fmt(self.lo)} {'<' if self.lo_open else '<='} value")
        if self.hi is not None:
            if parts:
                parts = [parts[0] + f" {'<' if self.hi_open else '<='} {fmt(self.hi)}"]
            else:
                parts.append(f"value {'<' if self.hi_open else '<='} {fmt(self.hi)}")
        rng = parts[0] if parts else "any value"
        return f"allowed: {rng}" + (f", in any unit convertible to {self.unit}" if self.unit else "")

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> core_schema.CoreSchema:
        return core_schema.no_info_plain_validator_function(self.parse)

    def __get_pydantic_json_schema__(self, schema: Any, handler: Any) -> dict[str, Any]:
        unit = f"a quantity with a unit convertible to {self.unit}" if self.unit else "a number"
        bare = f" (a bare number is in {self.unit})" if self.bare and self.unit else ""
        return {**_ANY_NUMBER_OR_TEXT, "description": f"{unit}{bare}; {self.allowed()}"}


class Quantity:
    """``Quantity["length"]``: the quantity type of a dimension (or SI unit), with no range."""

    def __class_getitem__(cls, unit: str) -> Any:
        return Annotated[float, Q(unit)]


@dataclass(frozen=True)
class Arr:
    """An array quantity of a fixed shape, each entry converted to ``unit``; ``limit`` bounds each
    entry's magnitude (in ``unit``).  ``read_unit`` rewrites the unit text of the ``{value, unit}``
    form first (the Agena's oersted); ``bare`` as for :class:`Q`."""

    unit: str
    shape: tuple[int, ...]
    limit: float | None = None
    bare: bool = False
    read_unit: Callable[[str], str] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "unit", DIMENSIONS.get(self.unit, self.unit))

    def parse(self, value: object) -> np.ndarray:
        try:
            if isinstance(value, dict) and self.read_unit is not None and isinstance(value.get("unit"), str):
                value = {**value, "unit": self.read_unit(value["unit"])}
            if self.bare and self.unit and isinstance(value, (list, tuple)):
                value = [f"{_as_float(v)!r} {self.unit}" if isinstance(v, (int, float)) and not isinstance(v, bool)
                         else v for v in value]
            arr = array_to_si(value, self.unit, self.shape)
        except UnitError as exc:
            fail(f"{exc} (allowed: shape {self.shape}, " + (f"unit of {self.unit})" if self.unit else "numbers)"))
        if not np.all(np.isfinite(arr)):
            fail("entries must be finite")
        if self.limit is not None and np.max(np.abs(arr), initial=0.0) > self.limit:
            fail(f"an entry is out of range (allowed: each entry within +-{self.limit:g} {self.unit})")
        return arr

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> core_schema.CoreSchema:
        return core_schema.no_info_plain_validator_function(self.parse)

    def __get_pydantic_json_schema__(self, schema: Any, handler: Any) -> dict[str, Any]:
        entry: dict[str, Any] = dict(_ANY_NUMBER_OR_TEXT)
        number: dict[str, Any] = {"type": "number"}
        for n in reversed(self.shape):
            entry = {"type": "array", "items": entry, "minItems": n, "maxItems": n}
            number = {"type": "array", "items": number, "minItems": n, "maxItems": n}
        form = {"type": "object", "properties": {"value": number, "unit": {"type": "string"}},
                "required": ["value"], "additionalProperties": False}
        return {"anyOf": [entry, form],
                "description": f"shape {self.shape}, each entry in a unit convertible to {self.unit or 'a number'}"}


def _before(check: Callable[[Any, Any], Any], also: dict[str, Any] | None = None) -> Any:
    """Metadata whose ``check(value, source_type)`` runs before the annotated type's own validation;
    ``also``: a JSON Schema of what ``check`` accepts besides the type (e.g. a shorthand it expands)."""

    class _Before:
        def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> core_schema.CoreSchema:
            return core_schema.no_info_before_validator_function(lambda v: check(v, source), handler(source))

        def __get_pydantic_json_schema__(self, schema: Any, handler: Any) -> Any:
            inner = handler(schema)
            return inner if also is None else {"anyOf": [also, inner]}

    return _Before()


def before(check: Callable[[Any], Any], also: dict[str, Any] | None = None) -> Any:
    """Metadata: ``check(value)`` (raising with :func:`fail`) runs first and returns what the
    annotated type then validates."""
    return _before(lambda v, _source: check(v), also)


def _check_choice(value: object, source: Any) -> object:
    options = typing.get_args(source)
    if not isinstance(value, str) or value not in options:
        fail(f"{show(value)} is not one of {', '.join(options)}")
    return value


def _check_text(value: object, source: Any) -> object:
    if not isinstance(value, str):
        fail(f"expected text, got {type(value).__name__}")
    return value


def _check_flag(value: object, source: Any) -> object:
    if not isinstance(value, bool):
        fail(f"expected true or false, got {show(value)}")
    return value


CHOICE = _before(_check_choice)
"""``Annotated[Literal["a", "b"], CHOICE]``: one of the literal's texts."""
TEXT = _before(_check_text)
FLAG = _before(_check_flag)


def Int(lo: int | None = None, hi: int | None = None) -> Any:
    """``Annotated[int, Int(lo, hi)]``: a whole number (not a boolean, not 1e6 written as text)."""

    def check(value: object, source: Any) -> object:
        if isinstance(value, bool) or not isinstance(value, int):
            fail(f"expected a whole number, got {show(value)}{yaml_number_hint(value, whole=True)}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            fail(f"{show(value)} is out of range (allowed: {lo} to {hi})")
        return value

    return _before(check)


def Items(lo: int, hi: int) -> Any:
    """``Annotated[list[X], Items(1, 8)]``: a list of ``lo`` to ``hi`` entries."""

    def check(value: object, source: Any) -> object:
        if not isinstance(value, list) or not lo <= len(value) <= hi:
            fail(f"expected a list of {lo} to {hi} entries")
        return value

    return _before(check)


def _key(key: object) -> str:
    key = str(key)
    if len(key) > 40 or not key.isprintable() or key.startswith("[") or "." in key or key != key.strip() or not key:
        # one line: control characters escaped, long keys shortened; a key that would read as
        # something else in the path quoted: one that starts like a list index ("[0]"), holds a
        # level separator ("a.b"), is empty or has spaces at its ends
        key = show(key)
    return key


def _join(path: str, key: str) -> str:
    if not key:
        return path
    if key.startswith("["):
        return path + key
    return f"{path}.{key}" if path else key


class Section(BaseModel):
    """A section of a scenario file: written as a mapping with known keys (the model's fields; ``None``
    reads as an empty mapping), read as typed attributes (``scenario.spacecraft.inertia``).

    ``named`` (:class:`NamedSection`): a mapping from names to sections, only the names given present
    (torque sources, sensors): its fields are all optional, and a name given with no value is an
    empty section."""

    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True,
                              hide_input_in_errors=True)
    named: ClassVar[bool] = False

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, value: Any) -> Any:
        fields = cls.model_fields
        if value is None:
            value = {}
        if not isinstance(value, Mapping):
            what = "with keys among" if cls.named else "of"
            fail(f"expected a mapping {what} {', '.join(fields)}")
        for key in value:
            if key not in fields:
                fail(f"unknown key (allowed here: {', '.join(fields) or 'none'})", _key(key))
        if cls.named:
            return {k: {} if v is None else v for k, v in value.items()}
        return value

    @model_validator(mode="wrap")
    @classmethod
    def _given_order(cls, value: Any, handler: Any) -> Any:
        """A named section keeps the order its names were written in (the order nodes start in)."""
        section = handler(value)
        if cls.named and isinstance(value, Mapping):
            section._order = tuple(k for k in value if k in cls.model_fields)
        return section

    _order: tuple[str, ...] = PrivateAttr(default=())

    def __eq__(self, other: object) -> bool:
        """Equal: the same section type with equal fields (arrays compared element-wise)."""
        if type(other) is not type(self):
            return NotImplemented
        return all(_same(getattr(self, k), getattr(other, k)) for k in type(self).model_fields)

    __hash__ = None  # type: ignore[assignment]  # arrays inside

    def to_plain(self) -> dict[str, Any]:
        """The section as a plain SI mapping (nested sections too; a named section: the names given,
        in the order given): what a node parameter or a JSON text is made of."""
        return {key: as_plain(getattr(self, key)) for key in type(self).model_fields}


class NamedSection(Section):
    """A named section (torque sources, sensors): a mapping from the names given, in the order
    given, to their typed sections (``for name in s.torques``, ``s.torques["eddy_current"].k``)."""

    named: ClassVar[bool] = True

    def given(self) -> dict[str, Section]:
        """The entries given, in the order given."""
        keys = [*self._order, *(k for k in type(self).model_fields if k not in self._order)]
        return {k: getattr(self, k) for k in keys if getattr(self, k) is not None}

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self.given()

    def __iter__(self) -> Iterator[str]:  # type: ignore[override]  # the names, as a mapping's keys
        return iter(self.given())

    def __len__(self) -> int:
        return len(self.given())

    def items(self) -> ItemsView[str, Section]:
        return self.given().items()

    def __getitem__(self, name: str) -> Section:
        try:
            return self.given()[name]
        except KeyError:
            raise KeyError(f"{name!r} is not given (given: {', '.join(self.given()) or 'none'})") from None

    def get(self, name: str, default: Section | None = None) -> Section | None:
        return self.given().get(name, default)

    def to_plain(self) -> dict[str, Any]:
        return {k: as_plain(v) for k, v in self.given().items()}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def as_plain(value: Any) -> Any:
    """Sections (nested) as plain mappings, lists as lists, the rest unchanged."""
    if isinstance(value, Section):
        return value.to_plain()
    if isinstance(value, list):
        return [as_plain(v) for v in value]
    return value


def ros_value(value: Any) -> Any:
    """A section value as a ROS 2 parameter: arrays (and lists of numbers) flat lists of floats,
    numpy scalars Python numbers, the rest (numbers, texts, booleans) unchanged."""
    if isinstance(value, (np.ndarray, list, tuple)):
        return [float(x) for x in np.ravel(value)]
    if isinstance(value, np.generic):
        return value.item()
    return value


def node_params(section: Section | Mapping[str, Any]) -> dict[str, Any]:
    """A section's fields as a node's ROS 2 parameters (SI, :func:`ros_value`); the fields not given
    (``None``) are left out, so that the node keeps its own default."""
    plain = section.to_plain() if isinstance(section, Section) else section
    return {k: ros_value(v) for k, v in plain.items() if v is not None}


def run_check(check: Callable[[str, dict[str, Any]], None], section: Section) -> None:
    """An after-validator's body: ``check(path, mapping)`` on the section's plain mapping, raising
    :class:`ScenarioError` with a path relative to the section (``""`` or ``.field``)."""
    try:
        check("", section.to_plain())
    except ScenarioError as exc:
        fail(exc.message, exc.path.lstrip("."))


def error_path(loc: tuple[int | str, ...]) -> str:
    """A pydantic location as a dotted path (``parts[0].radius``); the tags of tagged unions
    (written ``~name``) are left out."""
    path = ""
    for item in loc:
        if isinstance(item, int):
            path += f"[{item}]"
        elif not item.startswith("~"):
            path = _join(path, _key(item))
    return path


def first_error(exc: ValidationError) -> ScenarioError:
    """The one error of a failed validation: its first, naming the field."""
    err = exc.errors(include_url=False)[0]
    path = error_path(err["loc"])
    ctx = err.get("ctx") or {}
    if err["type"] == "scenario":
        return ScenarioError(_join(path, str(ctx.get("sub", ""))), str(ctx["message"]))
    if err["type"] == "missing":
        return ScenarioError(path, "missing (required)")
    return ScenarioError(path, err["msg"])


M = TypeVar("M", bound=BaseModel)


def validate(model: type[M], data: object) -> M:
    """``model`` validated from ``data``, or the one :class:`ScenarioError` of its first problem."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise first_error(exc) from None


__all__ = [
    "CHOICE",
    "DIMENSIONS",
    "FLAG",
    "TEXT",
    "Arr",
    "Int",
    "Items",
    "NamedSection",
    "Q",
    "Quantity",
    "ScenarioError",
    "Section",
    "as_plain",
    "before",
    "error_path",
    "fail",
    "first_error",
    "node_params",
    "ros_value",
    "run_check",
    "validate",
]
