"""Scenario quantities in the papers' units, converted once to SI (pint).

A scenario may write a quantity as the papers do: ``"65 slug*ft**2"``, ``"5.17e-6 ft-lb/gauss"``,
``"6.226e-6 ft-lb-s/G^2"``, ``"3 rpm"``, ``"500 km"``.  The text is read by pint with three
readings of this project's own, stated here because they differ from pint's defaults:

* ``gauss`` / ``G`` is the SI-equivalent 1e-4 T (pint's own gauss lives in the Gaussian system and
  does not convert to tesla), so ``ft*lbf/gauss`` converts to A m^2 and ``ft*lbf*s/gauss**2`` to
  N m s / T^2.
* ``lb`` is the pound-force (the papers give torques in ft-lb and pressures in lb/ft^2; their
  masses are in slugs).
* ``ft-lb`` style hyphens between unit words mean products; ``^`` means ``**``; ``²``/``³`` too.
"""

from __future__ import annotations

import functools
import re

import numpy as np
import pint

_SUPERSCRIPTS = {"²": "**2", "³": "**3", "·": "*", "−": "-"}
_UNIT_WORD = r"[A-Za-z_][A-Za-z_0-9]*"


def _preprocess(text: str) -> str:
    for k, v in _SUPERSCRIPTS.items():
        text = text.replace(k, v)
    text = text.replace("^", "**")
    # "ft-lb-s" -> "ft*lb*s": a hyphen between two unit words (never inside a number's exponent).
    text = re.sub(rf"(?<=[A-Za-z])-(?={_UNIT_WORD})", "*", text)
    text = re.sub(r"\b(gauss|G|Gs)\b", "(1e-4*tesla)", text)
    text = re.sub(r"\blbs?\b", "lbf", text)
    return text


@functools.lru_cache(maxsize=1)
def registry() -> pint.UnitRegistry:
    return pint.UnitRegistry(preprocessors=[_preprocess], autoconvert_offset_to_baseunit=True)


class UnitError(ValueError):
    """A quantity that cannot be read or has the wrong dimension."""


def to_si(value: object, unit: str) -> float | np.ndarray:
    """Convert ``value`` (a string with a unit, a number, or a list of them) to ``unit``.

    ``unit`` names the SI unit expected (e.g. ``"kg*m**2"``, ``"rad"``, ``"s"``, ``""`` for
    dimensionless).  A bare number is accepted only where the field is dimensionless, or when it is
    zero; anything else must carry its unit.
    """
    ureg = registry()
    target = ureg.Unit(unit) if unit else ureg.dimensionless
    if isinstance(value, bool):
        raise UnitError(f"expected a quantity in {unit or 'no unit'}, got a boolean")
    if isinstance(value, (int, float)):
        if not unit or value == 0:
            return float(value)
        raise UnitError(f"{value!r} has no unit; write it with one, e.g. '{value} {_example(unit)}'")
    if isinstance(value, str):
        try:
            q = ureg.Quantity(value)
        except Exception as exc:  # pint raises several unrelated types for bad text
            raise UnitError(f"cannot read {value!r} as a quantity ({exc.__class__.__name__})") from None
        if not isinstance(q, pint.Quantity):
            q = ureg.Quantity(float(q))
        if unit and q.unitless and q.magnitude != 0:
            raise UnitError(f"{value!r} has no unit; write it with one, e.g. '{q.magnitude} {_example(unit)}'")
        try:
            mag = q.to(target).magnitude
        except pint.DimensionalityError:
            raise UnitError(
                f"{value!r} is not convertible to {unit or 'a dimensionless number'}"
            ) from None
        mag = float(mag)
        if not np.isfinite(mag):
            raise UnitError(f"{value!r} is not a finite quantity")
        return mag
    raise UnitError(f"expected a quantity in {unit or 'no unit'}, got {type(value).__name__}")


def array_to_si(value: object, unit: str, shape: tuple[int, ...]) -> np.ndarray:
    """An array quantity: ``{value: [...], unit: "..."}``, or a list of quantity strings/numbers."""
    if isinstance(value, dict):
        extra = set(value) - {"value", "unit"}
        if extra or "value" not in value:
            raise UnitError("an array quantity is written {value: [...], unit: '...'}")
        unit_text = value.get("unit", "")
        if not isinstance(unit_text, str):
            raise UnitError("'unit' must be a string")
        arr = np.asarray(value["value"], dtype=object)
        if arr.shape != shape:
            raise UnitError(f"expected shape {shape}, got {arr.shape}")
        flat = [_scalar(v, unit_text, unit) for v in arr.ravel()]
        return np.array(flat, dtype=float).reshape(shape)
    if isinstance(value, (list, tuple)):
        arr = np.asarray(value, dtype=object)
        if arr.shape != shape:
            raise UnitError(f"expected shape {shape}, got {arr.shape}")
        return np.array([to_si(v, unit) for v in arr.ravel()], dtype=float).reshape(shape)
    raise UnitError(f"expected an array of shape {shape} ({{value: [...], unit: '...'}})")


def _scalar(v: object, unit_text: str, unit: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise UnitError(f"array entries must be numbers, got {v!r}")
    if not unit_text:
        return float(to_si(v, unit))
    return float(to_si(f"{float(v)!r} {unit_text}", unit))


def _example(unit: str) -> str:
    return {"rad": "deg", "s": "s", "m": "km", "rad/s": "rpm"}.get(unit, unit)
