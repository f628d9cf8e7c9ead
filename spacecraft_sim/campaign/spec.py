"""Campaign files: a base scenario, the dispersed parameters, the samples, the quantities.

A campaign file is YAML beside the scenarios (``campaigns/``)::

    name: arrs-table2
    base: ../scenarios/arrs.yaml          # relative to the campaign file
    samples: 200
    seed: 20261216
    keep_bags: false                      # graph runs: keep each run's bag under OUT/bags
    overrides: {duration: 60 s}           # fixed changes to the base (mappings merged key by key)
    parameters:
      spin_phase: {path: spacecraft.initial.spin_phase, uniform: [0 deg, 360 deg]}
      time_of_day: {path: epoch, mode: add, uniform: [-12 h, 12 h]}
      moment_x: {path: "torques.residual_magnetic.moment[0]", mode: scale, normal: [1, 0.05]}
      spin_sense: {path: spacecraft.initial.tilt_from_orbit_normal, choice: [7.5 deg, 172.5 deg]}
      noise_seed: {path: seed, integers: [0, 1000000]}
    quantities: {table2: {times: [5, 10, 45]}}   # or {control: {}}
    criteria: {settles_in_12_orbits: {quantity: settling_orbits, max: 12}}
    plots: ["*.45min"]                    # quantities to plot (fnmatch patterns; default all)

Distributions take values in the scenario's own units (``uniform: [lo, hi]``, ``normal: [mean, std]``,
``choice: [a, b, ...]`` with optional ``weights``, ``integers: [lo, hi]`` inclusive).  ``mode`` is
``set`` (default), ``add`` (to the base value; for ``epoch`` a time offset) or ``scale`` (the base
value times a dimensionless sample).  Every problem gets one :class:`CampaignError` naming the
field, found before anything runs: the spec is checked, and the base scenario with each parameter
at its extremes is validated as a scenario.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import yamlsafe
from ..scenario import Scenario, from_dict
from ..schema import ScenarioError
from ..units import UnitError, quantity, show
from .parameters import CampaignError, Parameter, apply

MODES = ("set", "add", "scale")
DISTRIBUTIONS = ("uniform", "normal", "choice", "integers")
QUANTITY_KINDS = ("table2", "control")
MAX_SAMPLES = 1_000_000
_PATH = re.compile(r"^[A-Za-z_][A-Za-z_0-9]*(\.[A-Za-z_][A-Za-z_0-9]*)*(\[\d+\])?$")


@dataclass(frozen=True)
class Criterion:
    quantity: str
    min: float | None = None
    max: float | None = None

    def holds(self, x: np.ndarray) -> np.ndarray:
        """Per value: inside [min, max]; NaN never holds (inf is compared as a number)."""
        x = np.asarray(x, dtype=float)
        ok = ~np.isnan(x)
        if self.min is not None:
            ok &= x >= self.min
        if self.max is not None:
            ok &= x <= self.max
        return ok

    def describe(self) -> str:
        parts = []
        if self.min is not None:
            parts.append(f"{self.quantity} >= {self.min:g}")
        if self.max is not None:
            parts.append(f"{self.quantity} <= {self.max:g}")
        return " and ".join(parts)


@dataclass(frozen=True)
class CampaignSpec:
    name: str
    base_path: str
    base_raw: dict[str, Any]  # the base scenario with the overrides applied (raw YAML values)
    samples: int
    seed: int
    parameters: tuple[Parameter, ...]
    quantities: dict[str, dict[str, Any]]
    criteria: dict[str, Criterion] = field(default_factory=dict)
    plots: tuple[str, ...] = ("*",)
    keep_bags: bool = False
    path: str = ""

    def digest(self) -> str:
        """A fingerprint of what decides each sample and its values (the resume check)."""
        text = json.dumps([self.base_raw, self.seed, [p.__dict__ for p in self.parameters], self.quantities],
                          sort_keys=True, default=str)  # not the count: more samples extend a campaign
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def sample(self, index: int) -> dict[str, Any]:
        """The parameter values of sample ``index`` (0-based), each in its parameter's unit.

        Reproducible whatever runs it, in any order: parameter ``j`` of sample ``i`` is drawn from
        its own stream, ``SeedSequence(seed, spawn_key=(i, j))``."""
        if not 0 <= index < self.samples:
            raise IndexError(f"sample {index} outside 0..{self.samples - 1}")
        out = {}
        for j, p in enumerate(self.parameters):
            rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(index, j)))
            out[p.name] = p.draw(rng)
        return out

    def scenario_raw(self, values: dict[str, Any]) -> dict[str, Any]:
        """The raw scenario of one sample: the base with each parameter's value applied."""
        raw = copy.deepcopy(self.base_raw)
        for p in self.parameters:
            apply(raw, p, values[p.name])
        return raw

    def scenario(self, index: int) -> Scenario:
        raw = self.scenario_raw(self.sample(index))
        raw["name"] = f"{raw.get('name', 'run')}-s{index:05d}"
        return from_dict(raw, source_text=yamlsafe_dump(raw), path=self.base_path)


def yamlsafe_dump(raw: dict[str, Any]) -> str:
    import yaml

    return yaml.safe_dump(raw, sort_keys=False)


# --- reading a campaign file --------------------------------------------------------------------

_TOP = ("name", "base", "samples", "seed", "keep_bags", "overrides", "parameters", "quantities", "criteria", "plots",
        "description")


def _number(path: str, v: Any, what: str = "a number") -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise CampaignError(path, f"expected {what}, got {show(v)}")
    return float(v)


def _values(path: str, items: list[Any], numeric_only: bool) -> tuple[tuple[Any, ...], str]:
    """Values written with units -> numbers in the first value's unit; texts that are no quantity
    (``dipole``, an ISO epoch) stay texts where ``numeric_only`` is false (a choice of options)."""
    parsed: list[Any] = []
    for i, v in enumerate(items):
        at = f"{path}[{i}]"
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise CampaignError(at, f"expected a number or a quantity, got {show(v)}")
        if isinstance(v, str):
            try:
                v = quantity(v)
            except UnitError:
                if numeric_only:
                    raise CampaignError(at, f"cannot read {show(v)} as a quantity") from None
        parsed.append(v)
    texts = [isinstance(v, str) for v in parsed]
    if any(texts):
        if not all(texts):
            raise CampaignError(path, "mix of texts and quantities; give options of one kind")
        return tuple(parsed), ""
    first = parsed[0]
    unit = "" if isinstance(first, (int, float)) or first.unitless else str(first.units)
    out: list[Any] = []
    for i, v in enumerate(parsed):
        at = f"{path}[{i}]"
        if isinstance(v, (int, float)):
            if unit:
                raise CampaignError(at, f"{v!r} has no unit; write it in {unit} like the first value")
            out.append(v)
            continue
        try:
            out.append(float(v.to(unit).magnitude if unit else v.to("dimensionless").magnitude))
        except Exception:
            raise CampaignError(at, f"{show(items[i])} is not convertible to {unit or 'a number'} "
                                "(the first value's unit)") from None
        if not math.isfinite(out[-1]):
            raise CampaignError(at, f"{show(items[i])} is not finite")
    if not all(isinstance(x, int) for x in out):
        out = [float(x) for x in out]
    return tuple(out), unit


def _parameter(name: str, d: Any) -> Parameter:
    at = f"parameters.{name}"
    if not isinstance(d, dict):
        raise CampaignError(at, "expected a mapping with path and one distribution (uniform, normal, choice, integers)")
    unknown = [k for k in d if k not in ("path", "mode", "weights", *DISTRIBUTIONS)]
    if unknown:
        raise CampaignError(f"{at}.{unknown[0]}", f"unknown key (allowed here: path, mode, weights, "
                            f"{', '.join(DISTRIBUTIONS)})")
    path = d.get("path")
    if not isinstance(path, str) or not _PATH.match(path):
        raise CampaignError(f"{at}.path", f"{show(path)} is not a scenario field like spacecraft.initial.spin_phase "
                            "or torques.residual_magnetic.moment[0]")
    mode = d.get("mode", "set")
    if mode not in MODES:
        raise CampaignError(f"{at}.mode", f"{show(mode)} is not one of {', '.join(MODES)}")
    given = [k for k in DISTRIBUTIONS if k in d]
    if len(given) != 1:
        raise CampaignError(at, f"give exactly one distribution of {', '.join(DISTRIBUTIONS)}")
    kind = given[0]
    items = d[kind]
    if not isinstance(items, list):
        raise CampaignError(f"{at}.{kind}", "expected a list, e.g. [0 deg, 360 deg]")
    need = {"uniform": 2, "normal": 2, "integers": 2}.get(kind)
    if need is not None and len(items) != need:
        raise CampaignError(f"{at}.{kind}", f"expected {need} values, got {len(items)}")
    if kind == "choice" and not items:
        raise CampaignError(f"{at}.choice", "expected at least one option")
    values, unit = _values(f"{at}.{kind}", items, numeric_only=kind != "choice")
    if kind == "uniform" and not values[0] < values[1]:
        raise CampaignError(f"{at}.uniform", "the low value must be below the high one")
    if kind == "normal" and not values[1] > 0:
        raise CampaignError(f"{at}.normal", "the standard deviation must be positive")
    if kind == "integers" and (unit or not all(isinstance(v, int) for v in values) or values[0] > values[1]):
        raise CampaignError(f"{at}.integers", "expected two whole numbers lo <= hi (no unit)")
    if mode == "scale" and unit:
        raise CampaignError(f"{at}.mode", f"scale takes dimensionless factors, not {unit}")
    if mode != "set" and kind == "choice" and not all(isinstance(v, float) for v in values):
        raise CampaignError(f"{at}.mode", f"mode {mode} needs numbers to combine")
    weights = None
    if "weights" in d:
        if kind != "choice":
            raise CampaignError(f"{at}.weights", "weights go with choice only")
        w = d["weights"]
        if not isinstance(w, list) or len(w) != len(values):
            raise CampaignError(f"{at}.weights", f"expected {len(values)} weights, one per option")
        ws = [_number(f"{at}.weights[{i}]", x) for i, x in enumerate(w)]
        if any(x < 0 for x in ws) or sum(ws) <= 0:
            raise CampaignError(f"{at}.weights", "weights must be >= 0 with a positive sum")
        weights = tuple(x / sum(ws) for x in ws)
    return Parameter(name, path, kind, values, unit, mode, weights)


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _quantities(d: Any, base: Scenario) -> dict[str, dict[str, Any]]:
    if not isinstance(d, dict) or not d:
        raise CampaignError("quantities", f"expected a mapping with one or more of {', '.join(QUANTITY_KINDS)}")
    out: dict[str, dict[str, Any]] = {}
    for kind, opts in d.items():
        if kind not in QUANTITY_KINDS:
            raise CampaignError(f"quantities.{kind}", f"unknown kind (allowed: {', '.join(QUANTITY_KINDS)})")
        opts = opts or {}
        if not isinstance(opts, dict):
            raise CampaignError(f"quantities.{kind}", "expected a mapping of options")
        from .quantities import check_options

        try:
            out[kind] = check_options(kind, opts, base)
        except ValueError as exc:
            key, _, msg = str(exc).partition(": ")
            raise CampaignError(f"quantities.{kind}.{key}", msg) from None
    return out


def loads(text: str, *, path: str = "", base_dir: str | Path = ".") -> CampaignSpec:
    """Read and validate a campaign (see the module docstring)."""
    from ..scenario import load

    try:
        d = yamlsafe.load(text)
    except Exception as exc:
        raise CampaignError("", f"not valid YAML ({exc.__class__.__name__})") from None
    if not isinstance(d, dict):
        raise CampaignError("", "a campaign is a YAML mapping (name, base, samples, seed, parameters, quantities)")
    unknown = [k for k in d if k not in _TOP]
    if unknown:
        raise CampaignError(str(unknown[0]), f"unknown key (allowed here: {', '.join(_TOP)})")
    for key in ("name", "base", "samples", "seed", "quantities"):
        if key not in d:
            raise CampaignError(key, "missing (required)")
    if not isinstance(d["name"], str) or not d["name"]:
        raise CampaignError("name", "expected a non-empty text")
    samples, seed = d["samples"], d["seed"]
    if isinstance(samples, bool) or not isinstance(samples, int) or not 1 <= samples <= MAX_SAMPLES:
        raise CampaignError("samples", f"{show(samples)} is not a whole number from 1 to {MAX_SAMPLES}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CampaignError("seed", f"{show(seed)} is not a whole number >= 0")
    keep = d.get("keep_bags", False)
    if not isinstance(keep, bool):
        raise CampaignError("keep_bags", f"expected true or false, got {show(keep)}")
    if not isinstance(d["base"], str):
        raise CampaignError("base", "expected the path of a scenario file")
    base_path = Path(base_dir) / d["base"]
    try:
        base = load(base_path)
    except ScenarioError as exc:
        raise CampaignError("base", f"{d['base']}: {exc}") from None
    over = d.get("overrides") or {}
    if not isinstance(over, dict):
        raise CampaignError("overrides", "expected a mapping of scenario fields")
    raw = _merge(base.raw, over)
    try:
        base = from_dict(raw)
    except ScenarioError as exc:
        raise CampaignError(f"overrides.{exc.path}" if exc.path else "overrides", exc.message) from None
    params = d.get("parameters") or {}
    if not isinstance(params, dict):
        raise CampaignError("parameters", "expected a mapping of name -> {path, distribution}")
    parameters = tuple(_parameter(str(n), v) for n, v in params.items())
    quantities = _quantities(d["quantities"], base)
    criteria = {}
    for cname, c in (d.get("criteria") or {}).items():
        at = f"criteria.{cname}"
        if not isinstance(c, dict) or not isinstance(c.get("quantity"), str) or not ({"min", "max"} & set(c)):
            raise CampaignError(at, "expected {quantity: NAME, min: X and/or max: Y}")
        extra = [k for k in c if k not in ("quantity", "min", "max")]
        if extra:
            raise CampaignError(f"{at}.{extra[0]}", "unknown key (allowed here: quantity, min, max)")
        criteria[str(cname)] = Criterion(c["quantity"], *(None if c.get(k) is None else _number(f"{at}.{k}", c[k])
                                                          for k in ("min", "max")))
    plots = d.get("plots", ["*"])
    if not isinstance(plots, list) or not all(isinstance(x, str) for x in plots):
        raise CampaignError("plots", "expected a list of quantity names or patterns")
    spec = CampaignSpec(d["name"], str(base_path), raw, samples, seed, parameters, quantities, criteria,
                        tuple(plots), keep, path)
    _dry_run(spec)
    from .quantities import quantity_names

    names = quantity_names(spec)
    for cname, c in criteria.items():
        if c.quantity not in names:
            raise CampaignError(f"criteria.{cname}.quantity", f"{show(c.quantity)} is not among the quantities "
                                f"({', '.join(names[:8])}{', ...' if len(names) > 8 else ''})")
    return spec


def _dry_run(spec: CampaignSpec) -> None:
    """Each parameter at each of its extremes, the others at the base: must make a valid scenario."""
    for p in spec.parameters:
        for v in p.extremes():
            raw = copy.deepcopy(spec.base_raw)
            apply(raw, p, v)
            try:
                from_dict(raw)
            except ScenarioError as exc:
                raise CampaignError(f"parameters.{p.name}", f"at {v!r}{' ' + p.unit if p.unit else ''} the scenario "
                                    f"is invalid: {exc}") from None


def load(path: str | Path) -> CampaignSpec:
    p = Path(path)
    try:
        if not p.is_file():
            raise CampaignError("", f"cannot read campaign {p}: not a regular file")
        if p.stat().st_size > 1 << 20:
            raise CampaignError("", f"campaign {p} is larger than 1 MiB")
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise CampaignError("", f"cannot read campaign {p}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise CampaignError("", f"campaign {p} is not UTF-8 text") from None
    return loads(text, path=str(p), base_dir=p.parent)
