"""A small declarative schema for scenario files: every field has a kind, a unit, a range.

Each error names the field by its dotted path and says what is allowed, e.g.
``orbit.eccentricity: 1.2 is out of range (allowed: 0 <= value < 1)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .units import UnitError, array_to_si, show, to_si, yaml_number_hint


class ScenarioError(ValueError):
    """One clear problem in a scenario, naming the field."""

    def __init__(self, path: str, message: str):
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}" if path else message)


@dataclass(frozen=True)
class Q:
    """A scalar quantity converted to ``unit`` (SI); ``lo``/``hi`` bound it (inclusive unless open)."""

    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    display: str = ""  # the unit to show ranges in (e.g. "deg"); defaults to the SI unit

    def parse(self, path: str, value: object) -> float:
        try:
            v = float(to_si(value, self.unit))
        except UnitError as exc:
            raise ScenarioError(path, f"{exc} ({self.allowed()})") from None
        if not math.isfinite(v):
            raise ScenarioError(path, f"{show(value)} is not finite ({self.allowed()})")
        bad_lo = self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo)
        bad_hi = self.hi is not None and (v >= self.hi if self.hi_open else v > self.hi)
        if bad_lo or bad_hi:
            raise ScenarioError(path, f"{show(value)} is out of range ({self.allowed()})")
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


@dataclass(frozen=True)
class Arr:
    """An array quantity of a fixed shape, each entry converted to ``unit``; ``limit`` bounds
    each entry's magnitude (in ``unit``)."""

    unit: str
    shape: tuple[int, ...]
    limit: float | None = None

    def parse(self, path: str, value: object) -> np.ndarray:
        try:
            arr = array_to_si(value, self.unit, self.shape)
        except UnitError as exc:
            raise ScenarioError(path, f"{exc} (allowed: shape {self.shape}, unit of {self.unit})") from None
        if not np.all(np.isfinite(arr)):
            raise ScenarioError(path, "entries must be finite")
        if self.limit is not None and np.max(np.abs(arr), initial=0.0) > self.limit:
            raise ScenarioError(
                path, f"an entry is out of range (allowed: each entry within +-{self.limit:g} {self.unit})"
            )
        return arr


@dataclass(frozen=True)
class Choice:
    options: tuple[str, ...]

    def parse(self, path: str, value: object) -> str:
        if not isinstance(value, str) or value not in self.options:
            raise ScenarioError(path, f"{show(value)} is not one of {', '.join(self.options)}")
        return value


@dataclass(frozen=True)
class Text:
    def parse(self, path: str, value: object) -> str:
        if not isinstance(value, str):
            raise ScenarioError(path, f"expected text, got {type(value).__name__}")
        return value


@dataclass(frozen=True)
class Flag:
    def parse(self, path: str, value: object) -> bool:
        if not isinstance(value, bool):
            raise ScenarioError(path, f"expected true or false, got {show(value)}")
        return value


@dataclass(frozen=True)
class Int:
    lo: int | None = None
    hi: int | None = None

    def parse(self, path: str, value: object) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(
                path, f"expected a whole number, got {show(value)}{yaml_number_hint(value, whole=True)}"
            )
        if (self.lo is not None and value < self.lo) or (self.hi is not None and value > self.hi):
            raise ScenarioError(path, f"{show(value)} is out of range (allowed: {self.lo} to {self.hi})")
        return value


@dataclass(frozen=True)
class Section:
    """A mapping with known keys; ``fields`` maps key -> (kind, default). ``REQUIRED`` marks no default."""

    fields: Mapping[str, tuple[Any, Any]]
    check: Callable[[str, dict[str, Any]], None] | None = None
    doc: str = ""

    def parse(self, path: str, value: object) -> dict[str, Any]:
        if value is None:
            value = {}
        if not isinstance(value, Mapping):
            raise ScenarioError(path, f"expected a mapping of {', '.join(self.fields)}")
        unknown = [k for k in value if k not in self.fields]
        if unknown:
            raise ScenarioError(
                _join(path, str(unknown[0])),
                f"unknown key (allowed here: {', '.join(self.fields) or 'none'})",
            )
        out: dict[str, Any] = {}
        for key, (kind, default) in self.fields.items():
            sub = _join(path, key)
            if key in value:
                out[key] = kind.parse(sub, value[key])
            elif default is REQUIRED:
                raise ScenarioError(sub, "missing (required)")
            elif isinstance(kind, (Section, Named)):
                out[key] = None if default is None else kind.parse(sub, default)
            elif isinstance(kind, Arr) and default is not None:
                out[key] = np.array(default, dtype=float)  # defaults are written in SI
            else:
                out[key] = default
        if self.check is not None:
            self.check(path, out)
        return out


@dataclass(frozen=True)
class Named:
    """A mapping from a name to a section picked by that name (e.g. torque sources)."""

    sections: Mapping[str, Section]

    def parse(self, path: str, value: object) -> dict[str, dict[str, Any]]:
        if value is None:
            return {}
        if not isinstance(value, Mapping):
            raise ScenarioError(path, f"expected a mapping with keys among {', '.join(self.sections)}")
        out = {}
        for key, sub in value.items():
            if key not in self.sections:
                raise ScenarioError(
                    _join(path, str(key)), f"unknown key (allowed here: {', '.join(self.sections)})"
                )
            out[key] = self.sections[key].parse(_join(path, key), sub)
        return out


class _NoDefault:
    pass


REQUIRED = _NoDefault()


def _join(path: str, key: str) -> str:
    key = str(key)
    if len(key) > 40 or not key.isprintable():
        key = show(key)  # one line: control characters escaped, long keys shortened
    return f"{path}.{key}" if path else key


def optional(kind: Any) -> tuple[Any, Any]:
    return (kind, None)


def default(kind: Any, value: Any) -> tuple[Any, Any]:
    return (kind, value)


def required(kind: Any) -> tuple[Any, Any]:
    return (kind, REQUIRED)


__all__ = [
    "Arr",
    "Choice",
    "Flag",
    "Int",
    "Named",
    "Q",
    "REQUIRED",
    "ScenarioError",
    "Section",
    "Text",
    "default",
    "field",
    "optional",
    "required",
]
