"""What a campaign measures in each sample, and which runs a sample needs for it.

Two kinds, both computed by the project's existing analysis functions:

* ``table2`` -- seed 000's Table 2 entries: each torque's deviations against an untorqued twin
  with the same unknowns (:func:`spacecraft_sim.analysis.deviations.deviations`), for each torque
  alone, all together ("total") and the sum of the single-torque deviations ("sum_1_5"), at
  ``times`` (min; default the paper's 5..45) for ``angles`` (default d_theta, d_phi), in arcsec,
  read in ``convention`` (default ``paper``: phi and psi in seed 000's inertial frame, as the
  deviations report; ``native``: the project's eci; :func:`~spacecraft_sim.analysis.deviations.in_convention`).
  Named ``<column>.<angle>.<t>min``, e.g. ``eddy_current.d_theta.45min``.  Runs: ``untorqued``,
  one per torque, ``total``.
* ``control`` -- the closed loop's figures of merit of
  :func:`spacecraft_sim.analysis.control.summarize` (settling time with ``angle_tolerance`` /
  ``spin_tolerance``, dipole energies, final errors), plus ``settling_orbits`` (the settling time in
  orbital periods of the sample's orbit).  Runs: the scenario as it is (``closed``).

A run is given as a :class:`spacecraft_sim.analysis.bags.RecordedRun`: read from a bag for a graph
run, or made from the plain loop's trajectory by :func:`from_trajectory` (the same values).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..analysis.bags import RecordedRun, align
from ..analysis.control import summarize
from ..analysis.deviations import (
    ANGLES,
    CONVENTIONS,
    PAPER_TABLE2,
    PAPER_TIMES_MIN,
    Deviations,
    deviations,
    in_convention,
)
from ..constants import ARCSEC
from ..scenario import Scenario

UNTORQUED = "untorqued"
TOTAL = "total"
SUM = "sum_1_5"
CLOSED = "closed"
PAPER_COLUMN = {"residual_magnetic": "residual_magnetic", "eddy_current": "eddy_current",
                "gravity_gradient": "gravity_gradient", "aerodynamic": "aerodynamic", "solar_pressure": "solar",
                TOTAL: TOTAL, SUM: SUM}
"""Our column names -> those of :data:`PAPER_TABLE2`."""
CONTROL_QUANTITIES = ("settling_time", "settling_orbits", "energy_sq", "energy_abs", "final_angle_deg",
                      "final_spin_error")
CONTROL_UNITS = {"settling_time": "s", "settling_orbits": "orbits", "energy_sq": "A^2 m^4 s",
                 "energy_abs": "A m^2 s", "final_angle_deg": "deg", "final_spin_error": "1"}


def check_options(kind: str, opts: dict[str, Any], base: Scenario) -> dict[str, Any]:
    """Validated options of one quantity kind; ``ValueError("key: message")`` otherwise."""
    if kind == "table2":
        extra = [k for k in opts if k not in ("times", "angles", "columns", "convention")]
        if extra:
            raise ValueError(f"{extra[0]}: unknown key (allowed here: times, angles, columns, convention)")
        convention = opts.get("convention", "paper")
        if convention not in CONVENTIONS:
            raise ValueError(f"convention: {convention!r} is not one of {', '.join(CONVENTIONS)}")
        times = opts.get("times", list(PAPER_TIMES_MIN))
        if not isinstance(times, list) or not times or not all(
                isinstance(t, (int, float)) and not isinstance(t, bool) and 0 < t <= base.duration / 60 + 1e-9
                for t in times):
            raise ValueError(f"times: expected minutes within the run (0 < t <= {base.duration / 60:g}), got {times!r}")
        angles = opts.get("angles", ["d_theta", "d_phi"])
        if not isinstance(angles, list) or not angles or any(a not in ANGLES for a in angles):
            raise ValueError(f"angles: expected a list of {', '.join(ANGLES)}")
        sources = sorted(base.torques)
        if not sources:
            raise ValueError("columns: the base scenario has no torques to compare with its untorqued twin")
        columns = opts.get("columns", [*sources, TOTAL, SUM])
        allowed = [*sources, TOTAL, SUM]
        if not isinstance(columns, list) or not columns or any(c not in allowed for c in columns):
            raise ValueError(f"columns: expected a list of {', '.join(allowed)}")
        return {"times": [float(t) for t in times], "angles": list(angles), "columns": list(columns),
                "convention": convention}
    extra = [k for k in opts if k not in ("angle_tolerance", "spin_tolerance")]
    if extra:
        raise ValueError(f"{extra[0]}: unknown key (allowed here: angle_tolerance, spin_tolerance)")
    if base.controller is None:
        raise ValueError("kind: control needs a scenario with a controller")
    from ..units import to_si

    try:
        angle = float(to_si(opts.get("angle_tolerance", "1 deg"), "rad"))
    except Exception as exc:
        raise ValueError(f"angle_tolerance: {exc}") from None
    spin = opts.get("spin_tolerance", 0.01)
    if isinstance(spin, bool) or not isinstance(spin, (int, float)) or not spin > 0:
        raise ValueError(f"spin_tolerance: expected a positive number, got {spin!r}")
    return {"angle_tolerance": angle, "spin_tolerance": float(spin)}


def _t2_names(o: dict[str, Any]) -> list[tuple[str, str, str, float]]:
    return [(f"{c}.{a}.{t:g}min", c, a, t) for c in o["columns"] for a in o["angles"] for t in o["times"]]


def quantity_names(spec: Any) -> list[str]:
    names: list[str] = []
    if "table2" in spec.quantities:
        names += [n for n, *_ in _t2_names(spec.quantities["table2"])]
    if "control" in spec.quantities:
        names += list(CONTROL_QUANTITIES)
    return names


def runs_needed(spec: Any, scenario: Scenario) -> dict[str, list[str] | None]:
    """Run name -> torque sources (None: all of the scenario's), for one sample."""
    runs: dict[str, list[str] | None] = {}
    if "table2" in spec.quantities:
        cols = spec.quantities["table2"]["columns"]
        runs[UNTORQUED] = []
        singles = sorted(scenario.torques) if SUM in cols else [c for c in cols if c in scenario.torques]
        for s in singles:
            runs[s] = [s]
        if TOTAL in cols:
            runs[TOTAL] = None
    if "control" in spec.quantities:
        runs[CLOSED] = None
    return runs


def paper_value(name: str) -> float:
    """The printed Table 2 entry a ``table2`` quantity stands for (NaN if the paper has none)."""
    try:
        col, angle, t = name.split(".")
        minute = float(t.removesuffix("min"))
        values = PAPER_TABLE2[angle][PAPER_COLUMN[col]]
        return float(values[list(PAPER_TIMES_MIN).index(minute)])
    except (KeyError, ValueError):
        return math.nan


def from_trajectory(traj: Any, scenario: Scenario) -> RecordedRun:
    """A plain-loop trajectory as the run a bag would hold: the state, the orbit (``propagate``, as
    the environment gives it) and the dipole command stamped ``t_k``."""
    from ..environment import environment_model
    from ..orbit import propagate

    cfg = environment_model(scenario).config
    r, v = propagate(cfg.elements, traj.t, cfg.mu, j2=cfg.j2)
    t_ns = np.rint(np.asarray(traj.t) * 1e9).astype(np.int64)
    return RecordedRun("plain", t_ns, traj.q, traj.omega, dict(traj.torques), None, "", r, v, traj.commands)


def extract(spec: Any, scenario: Scenario, runs: dict[str, RecordedRun]) -> dict[str, float]:
    """Every quantity of the spec from one sample's runs (keyed as :func:`runs_needed`)."""
    out: dict[str, float] = {}
    if "table2" in spec.quantities:
        o = spec.quantities["table2"]
        names = list(runs_needed(spec, scenario))
        names = [n for n in names if n != CLOSED]
        _, aligned = align([runs[n] for n in names])
        by = dict(zip(names, aligned, strict=True))
        ref = by[UNTORQUED]
        devs: dict[str, Deviations] = {n: deviations(ref.t, r.q, ref.q) for n, r in by.items() if n != UNTORQUED}
        singles = [n for n in names if n not in (UNTORQUED, TOTAL)]
        if SUM in o["columns"]:
            acc = devs[singles[0]]
            for n in singles[1:]:
                acc = acc + devs[n]
            devs[SUM] = acc
        for col in o["columns"]:
            sampled = in_convention(devs[col], o["convention"]).at(np.array(o["times"]) * 60.0)
            for a in o["angles"]:
                for i, t in enumerate(o["times"]):
                    out[f"{col}.{a}.{t:g}min"] = float(sampled[a][i] / ARCSEC)
    if "control" in spec.quantities:
        o = spec.quantities["control"]
        c = summarize(runs[CLOSED], scenario.controller.nominal_spin_rate, o["angle_tolerance"],
                      o["spin_tolerance"])
        from ..orbit import period

        orbit = period(scenario.orbit.elements(), scenario.orbit.gravitational_parameter)
        out.update(settling_time=c.settling_time, settling_orbits=c.settling_time / orbit, energy_sq=c.energy_sq,
                   energy_abs=c.energy_abs, final_angle_deg=c.final_angle_deg, final_spin_error=c.final_spin_error)
    return out
