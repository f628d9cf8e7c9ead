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

pint evaluates ``**`` with Python integers, so ``2**2**2**2**2**2`` would never return: before pint
sees a text it must be at most :data:`MAX_TEXT` characters and every power a single small literal
exponent (:func:`check_expression`).
"""

from __future__ import annotations

import functools
import re
import reprlib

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


MAX_TEXT = 1000
"""Characters of a quantity's text."""
MAX_EXPONENT = 100
"""Largest |exponent| of a power (``m**3``, ``ft^3/s^2``, ``G^2``, ``10**16``): with at most
:data:`MAX_TEXT` characters, no integer pint builds can then exceed 10**100000 (milliseconds)."""

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_EXPONENT = re.compile(rf"\s*(\(\s*)?({_NUMBER})(?:\s*/\s*(\d+))?\s*(\))?")


def check_expression(text: str) -> None:
    """Raise :class:`UnitError` unless ``text`` is short and each ``**``/``^`` is one power with a
    small literal exponent: no chains (``2**2**2``), no powers of powers (``(2**9)**9``), no exponent
    that is a unit or a large number (``10**400``)."""
    if len(text) > MAX_TEXT:
        raise UnitError(f"{show(text)} is too long for a quantity (at most {MAX_TEXT} characters)")
    t = _preprocess(text)
    bad = (
        f"{show(text)}: each exponent (** or ^) must be one number from -{MAX_EXPONENT} to {MAX_EXPONENT}, "
        "not a unit, a chain or a power of a power"
    )
    for op in re.finditer(r"\*\*", t):
        e = _EXPONENT.match(t, op.end())
        if e is None or (e.group(1) is None) != (e.group(4) is None):
            raise UnitError(bad)
        value = float(e.group(2)) / (int(e.group(3)) if e.group(3) else 1)
        if not abs(value) <= MAX_EXPONENT or t[e.end():].lstrip().startswith("**"):
            raise UnitError(bad)
        base = t[: op.start()].rstrip()
        if base.endswith(")"):
            depth, i = 0, len(base) - 1
            while i >= 0:
                depth += {")": 1, "(": -1}.get(base[i], 0)
                if depth == 0:
                    break
                i -= 1
            if "**" in base[i + 1 :]:
                raise UnitError(bad)


def quantity(text: str) -> pint.Quantity:
    """``text`` read by pint, within :func:`check_expression`'s bounds; :class:`UnitError` otherwise."""
    check_expression(text)
    ureg = registry()
    try:
        q = ureg.Quantity(text)
    except Exception as exc:  # pint raises several unrelated types for bad text
        raise UnitError(f"cannot read {show(text)} as a quantity ({exc.__class__.__name__})") from None
    if not isinstance(q, pint.Quantity):
        q = ureg.Quantity(_as_float(q, text))
    return q


def _as_float(x: object, shown: object = None) -> float:
    try:
        return float(x)  # type: ignore[arg-type]
    except OverflowError:
        raise UnitError(f"{show(x if shown is None else shown)} is too large to be a number") from None


_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 60
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 3, 6, 6, 4


def show(value: object) -> str:
    """``repr(value)``, shortened for a one-line message (long text, huge integers, deep lists)."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        if value.bit_length() > 14000:  # str() refuses more than 4300 digits
            return f"an integer of about {int(value.bit_length() * 0.30103)} digits"
        digits = str(value)
        return f"{digits[:8]}...{digits[-4:]} ({len(digits.lstrip('-'))} digits)"
    return _REPR.repr(value)


_AS_TEXT = re.compile(r"([-+]?)(\d+|\d*\.\d*)[eE]([-+]?)(\d+)")


def yaml_number_hint(value: object, whole: bool = False) -> str:
    """Why YAML gave a number as text, and how to write it: YAML 1.1 (PyYAML) reads ``5e-6`` (no
    dot) and ``1.0e6`` (no exponent sign) as strings.  ``whole``: the field wants an integer."""
    if isinstance(value, float) and whole and value.is_integer() and abs(value) < 2**63:
        return f" (write it as {int(value)})"
    if not isinstance(value, str):
        return ""
    m = _AS_TEXT.fullmatch(value.strip())
    if m is None or not any(c.isdigit() for c in m.group(2)):
        return ""
    sign, mantissa, esign, exponent = m.groups()
    why = "with an exponent but no dot" if "." not in mantissa else "whose exponent has no sign"
    if whole:
        x = float(value)
        if not (x.is_integer() and abs(x) < 2**63):
            return ""
        fixed = str(int(x))
    else:
        fixed = f"{sign}{mantissa if '.' in mantissa else mantissa + '.0'}e{esign or '+'}{exponent}"
    return f" (YAML 1.1 reads a number {why} as text: write it as {fixed})"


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
        number = _as_float(value)
        if not unit or number == 0:
            return number
        if not np.isfinite(number):
            raise UnitError(f"{show(value)} is not finite")
        raise UnitError(f"{show(value)} has no unit; write it with one, e.g. '{_plain(value)} {_example(unit)}'")
    if isinstance(value, str):
        q = quantity(value)
        try:
            if isinstance(q.magnitude, float) and not np.isfinite(q.magnitude):
                raise UnitError(f"{show(value)} is not a finite quantity")
            if unit and q.unitless and q.magnitude != 0:
                raise UnitError(
                    f"{show(value)} has no unit; write it with one, e.g. '{_plain(q.magnitude)} {_example(unit)}'"
                )
            try:
                mag = q.to(target).magnitude
            except pint.DimensionalityError:
                raise UnitError(
                    f"{show(value)} is not convertible to {unit or 'a dimensionless number'}"
                ) from None
            mag = float(mag)
        except OverflowError:
            raise UnitError(f"{show(value)} is too large to be a number") from None
        if not np.isfinite(mag):
            raise UnitError(f"{show(value)} is not a finite quantity")
        return mag
    raise UnitError(f"expected a quantity in {unit or 'no unit'}, got {type(value).__name__}")


def _plain(x: object) -> str:
    """A number as written in an example (``97.38``), shortened if huge."""
    return show(x) if isinstance(x, int) and x.bit_length() > 128 else str(x)


def array_to_si(value: object, unit: str, shape: tuple[int, ...]) -> np.ndarray:
    """An array quantity: ``{value: [...], unit: "..."}``, or a list of quantity strings/numbers."""
    if isinstance(value, dict):
        extra = set(value) - {"value", "unit"}
        if extra or "value" not in value:
            raise UnitError("an array quantity is written {value: [...], unit: '...'}")
        unit_text = value.get("unit", "")
        if not isinstance(unit_text, str):
            raise UnitError("'unit' must be a string")
        flat = [_scalar(v, unit_text, unit) for v in _entries(value["value"], shape)]
        return np.array(flat, dtype=float).reshape(shape)
    if isinstance(value, (list, tuple)):
        return np.array([to_si(v, unit) for v in _entries(value, shape)], dtype=float).reshape(shape)
    raise UnitError(f"expected an array of shape {shape} ({{value: [...], unit: '...'}})")


def _entries(value: object, shape: tuple[int, ...]) -> list[object]:
    """The entries of nested lists of exactly ``shape``, row-major (never deeper than ``shape``)."""
    level = [value]
    for n in shape:
        below: list[object] = []
        for v in level:
            if not isinstance(v, (list, tuple)) or len(v) != n:
                raise UnitError(f"expected shape {shape}, got {_shape(value)}")
            below.extend(v)
        level = below
    if any(isinstance(v, (list, tuple)) for v in level):
        raise UnitError(f"expected shape {shape}, got {_shape(value)}")
    return level


def _shape(value: object) -> tuple[int, ...]:
    dims: list[int] = []
    while isinstance(value, (list, tuple)) and len(dims) < 4:
        dims.append(len(value))
        value = value[0] if value else None
    return tuple(dims)


def _scalar(v: object, unit_text: str, unit: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise UnitError(f"array entries must be numbers, got {show(v)}{yaml_number_hint(v)}")
    if not unit_text:
        return float(to_si(v, unit))
    return float(to_si(f"{_as_float(v)!r} {unit_text}", unit))


def _example(unit: str) -> str:
    return {"rad": "deg", "s": "s", "m": "km", "rad/s": "rpm"}.get(unit, unit)
