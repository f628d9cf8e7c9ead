"""One dispersed parameter of a campaign (:mod:`spacecraft_sim.campaign.spec`): its distribution,
and how a drawn value is written into the raw base scenario at its path, in the scenario's own units
(``mode`` set, add or scale; ``epoch`` offsets)."""

from __future__ import annotations

import datetime as dt
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..schema import ScenarioError
from ..timescales import parse_iso
from ..units import quantity, show


class CampaignError(ScenarioError):
    """One clear problem in a campaign file, naming the field."""


@dataclass(frozen=True)
class Parameter:
    """One dispersed scenario field.  ``unit`` is the unit the values are written in (that of the
    first value given; "" for numbers); ``values`` the distribution's numbers in that unit (for
    ``choice`` the options, numbers in ``unit`` or texts)."""

    name: str
    path: str
    distribution: str
    values: tuple[Any, ...]
    unit: str = ""
    mode: str = "set"
    weights: tuple[float, ...] | None = None

    def draw(self, rng: np.random.Generator) -> Any:
        """One value, in :attr:`unit` (a float, an int for ``integers``, or a choice's option)."""
        v = self.values
        if self.distribution == "uniform":
            return float(rng.uniform(v[0], v[1]))
        if self.distribution == "normal":
            return float(rng.normal(v[0], v[1]))
        if self.distribution == "integers":
            return int(rng.integers(v[0], v[1], endpoint=True))
        i = int(rng.choice(len(v), p=None if self.weights is None else np.asarray(self.weights)))
        return v[i]

    def extremes(self) -> list[Any]:
        """Values that bound what :meth:`draw` gives (normal: mean +- 4 std), for the dry-run check."""
        v = self.values
        if self.distribution == "normal":
            return [v[0] - 4 * v[1], v[0], v[0] + 4 * v[1]]
        return list(v)


# --- applying a value to the raw scenario -------------------------------------------------------


def _split(path: str) -> tuple[list[str], int | None]:
    m = re.match(r"^(.*?)(?:\[(\d+)\])?$", path)
    assert m is not None
    return m.group(1).split("."), None if m.group(2) is None else int(m.group(2))


def _fmt(mag: float, unit: str) -> Any:
    return mag if not unit else f"{mag!r} {unit}"


def apply(raw: dict[str, Any], p: Parameter, value: Any, where: str = "") -> None:
    """Write ``value`` (in ``p.unit``) into ``raw`` at ``p.path`` by ``p.mode``; CampaignError if the
    base has no such field or its value cannot take it."""
    where = where or f"parameters.{p.name}"
    keys, index = _split(p.path)
    node: Any = raw
    for k in keys[:-1]:
        if not isinstance(node, dict) or not isinstance(node.get(k), dict):
            raise CampaignError(f"{where}.path", f"{p.path}: the base scenario has no section {k!r} here")
        node = node[k]
    last = keys[-1]
    if not isinstance(node, dict):
        raise CampaignError(f"{where}.path", f"{p.path}: not a field of the base scenario")
    base = node.get(last)
    if keys == ["epoch"]:
        node[last] = _epoch(base, p, value, where)
        return
    if p.mode == "set" and index is None:
        node[last] = _fmt(value, p.unit) if isinstance(value, (int, float)) and not isinstance(value, bool) else value
        return
    if base is None:
        raise CampaignError(f"{where}.path", f"{p.path}: mode {p.mode} needs a value in the base scenario "
                            "(set one there or under overrides)")
    if index is not None or isinstance(base, (dict, list)):
        node[last] = _array(base, index, p, value, where)
        return
    node[last] = _scalar(base, p, value, where)


def _combine(base_mag: float, p: Parameter, value: float) -> float:
    if p.mode == "scale":
        return base_mag * value
    if p.mode == "add":
        return base_mag + value
    return value


def _scalar(base: Any, p: Parameter, value: Any, where: str) -> Any:
    if not isinstance(value, (int, float)):
        raise CampaignError(where, f"mode {p.mode} needs numbers, not {show(value)}")
    if isinstance(base, (int, float)) and not isinstance(base, bool):
        if p.mode == "add" and p.unit:
            raise CampaignError(where, f"the base value {base!r} has no unit to add {p.unit} to")
        return _combine(float(base), p, float(value))
    if not isinstance(base, str):
        raise CampaignError(f"{where}.path", f"{p.path}: the base value {show(base)} is not a quantity")
    try:
        q = quantity(base)
        if p.mode == "scale":
            return f"{float(q.magnitude) * float(value)!r} {q.units}"
        q = q.to(p.unit) if p.unit else q.to("dimensionless")
    except Exception as exc:  # UnitError, pint's DimensionalityError and friends
        raise CampaignError(where, f"cannot combine {show(base)} with {p.unit or 'a number'} ({exc})") from None
    return _fmt(_combine(float(q.magnitude), p, float(value)), p.unit)


def _array(base: Any, index: int | None, p: Parameter, value: Any, where: str) -> Any:
    values, unit = (base.get("value"), base.get("unit", "")) if isinstance(base, dict) else (base, "")
    if not isinstance(values, list) or not all(isinstance(x, (int, float)) for x in values):
        raise CampaignError(f"{where}.path", f"{p.path}: the base value is not a list of numbers")
    if index is None and p.mode != "scale":
        raise CampaignError(f"{where}.path", f"{p.path}: give an entry, e.g. {p.path}[0] (mode {p.mode})")
    if index is not None and index >= len(values):
        raise CampaignError(f"{where}.path", f"{p.path}: index {index} outside the {len(values)} entries")
    factor = 1.0
    if p.mode != "scale" and p.unit:
        try:
            factor = float(quantity(f"1 {p.unit}").to(unit or "dimensionless").magnitude)
        except Exception as exc:
            raise CampaignError(where, f"{p.unit} is not convertible to the base's unit {unit!r} ({exc})") from None
    new = [float(x) for x in values]
    for i in range(len(new)) if index is None else [index]:
        new[i] = _combine(new[i], p, float(value) * factor)
    return {**base, "value": new} if isinstance(base, dict) else new


def _epoch(base: Any, p: Parameter, value: Any, where: str) -> str:
    if p.mode == "set":
        if not isinstance(value, str):
            raise CampaignError(where, "epoch with mode set takes ISO-8601 texts (choice); use mode add for offsets")
        return value
    if p.mode != "add" or not isinstance(base, str):
        raise CampaignError(f"{where}.mode", "epoch takes mode add (a time offset) or set (ISO-8601 texts)")
    try:
        seconds = float(quantity(f"{float(value)!r} {p.unit}").to("s").magnitude)
    except Exception:
        raise CampaignError(where, f"epoch offsets need a time unit, not {p.unit or 'none'}") from None
    start = parse_iso(base)
    return (start + dt.timedelta(seconds=seconds)).isoformat().replace("+00:00", "Z")
