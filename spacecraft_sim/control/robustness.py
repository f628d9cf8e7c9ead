"""Robustness table of the spinner magnetic controller (issue 18): the shipped scenario and variants,
each run in the plain loop (:func:`spacecraft_sim.simulate.simulate`, bit-identical to the graph),
summarised by :func:`spacecraft_sim.analysis.control.summarize`.

Run ``python -m spacecraft_sim.control.robustness`` (all cases, markdown on stdout);
``--case NAME`` (repeatable) for some, ``--orbits N`` to change every run's length, ``--jobs N``
for parallel runs.  A case is a list of changes to the scenario's raw YAML tree (paths of keys),
so any scenario file can stand in for the shipped one (``--scenario``).
"""

from __future__ import annotations

import argparse
import copy
import math
import sys
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..analysis.bags import RecordedRun
from ..analysis.control import pointing_angle, summarize
from ..orbit import period, propagate
from ..scenario import Scenario, from_dict, load

SHIPPED = Path(__file__).resolve().parents[2] / "scenarios" / "spinner_magnetic_control.yaml"
HOLD_ORBITS = 5
"""The error 'held' is the worst over the last this many orbits of a run."""

Changes = dict[str, Any]
"""``{"spacecraft.initial.tilt_from_orbit_normal": "90 deg", ...}``: raw YAML values by key path."""


@dataclass(frozen=True)
class Case:
    name: str
    changes: Changes
    orbits: float
    why: str = ""


def _tilt(deg: float) -> Changes:
    return {"spacecraft.initial.tilt_from_orbit_normal": f"{deg:g} deg"}


CASES: tuple[Case, ...] = (
    Case("shipped: axis error 20 deg, spin 10 % low", {}, 8),
    Case("axis error 45 deg", _tilt(45), 12),
    Case("axis error 90 deg", _tilt(90), 16),
    Case("axis error 135 deg", _tilt(135), 21),
    Case("axis error 180 deg", _tilt(180), 26),
    Case("spin 10 % high", {"spacecraft.initial.spin_rate": "11 rpm"}, 10),
    Case("dipole limit halved", {"torques.magnetic_actuator.max_dipole": "5 A*m^2"}, 12),
    Case("sensor noise tripled", {"sensors.spinner_horizon.noise_std": "0.3 deg",
                                  "sensors.magnetometer.noise_std": "300 nT",
                                  "sensors.gyro.noise_std": "3.0e-5 rad/s"}, 8),
    Case("2 deg initial nutation", {"spacecraft.initial.cone_angle": "2 deg"}, 10),
    Case("residual dipole 1 A m^2 along the spin axis",
         {"torques.residual_magnetic": {"moment": {"value": [0.0, 1.0, 0.0], "unit": "A*m^2"}}}, 10),
)
"""The issue's cases on the shipped scenario (20 deg off the normal, 10 % slow) unless changed."""


def variant(base: Scenario, changes: Changes, orbits: float | None = None) -> Scenario:
    """``base`` with ``changes`` applied to its raw tree (and the duration set to ``orbits`` orbits)."""
    raw = copy.deepcopy(base.raw)
    for path, value in changes.items():
        node = raw
        *head, last = path.split(".")
        for key in head:
            node = node.setdefault(key, {})
        node[last] = value
    if orbits is not None:
        t_orb = period(base.orbit.elements(), base.orbit.gravitational_parameter)
        raw["duration"] = f"{round(orbits * t_orb / base.step) * base.step:.6g} s"
    return from_dict(raw, source_text=yaml.safe_dump(raw, sort_keys=False), path=base.path)


@dataclass(frozen=True)
class CaseResult:
    name: str
    orbit_period: float
    orbits_run: float
    settling_time: float  # s, inf if not settled (1 deg and 1 %, to the end of the run)
    energy_sq: float  # A^2 m^4 s until settling (whole run if not settled)
    held_angle_deg: float  # worst angle over the last HOLD_ORBITS orbits
    held_spin_error: float  # worst |relative spin error| over the same span
    final_angle_deg: float

    @property
    def orbits_to_settle(self) -> float:
        return self.settling_time / self.orbit_period

    @property
    def settled(self) -> bool:
        return (math.isfinite(self.settling_time)
                and self.settling_time <= self.orbits_run * self.orbit_period - HOLD_ORBITS * self.orbit_period)


def recorded(scenario: Scenario, traj: Any) -> RecordedRun:
    """A plain-loop trajectory as the recorded run :mod:`spacecraft_sim.analysis.control` reads
    (the orbit from the two-body ephemeris, the dipole as commanded -- ``/control/dipole``)."""
    el = scenario.orbit.elements()
    r, v = propagate(el, traj.t, scenario.orbit.gravitational_parameter)
    return RecordedRun("plain-loop", np.round(traj.t * 1e9).astype(np.int64), traj.q, traj.omega,
                       r=r, v=v, dipole=traj.commands)


def evaluate(name: str, scenario: Scenario, run: RecordedRun) -> CaseResult:
    w0 = scenario.controller.nominal_spin_rate
    s = summarize(run, w0)
    t_orb = period(scenario.orbit.elements(), scenario.orbit.gravitational_parameter)
    last = run.t >= run.t[-1] - HOLD_ORBITS * t_orb
    angle = np.degrees(pointing_angle(run))
    spin = np.abs(run.omega[:, 1] / w0 - 1.0)
    return CaseResult(name, t_orb, float(run.t[-1] / t_orb), s.settling_time, s.energy_sq,
                      float(np.max(angle[last])), float(np.max(spin[last])), s.final_angle_deg)


def run_case(case: Case, base: Scenario | None = None, orbits: float | None = None) -> CaseResult:
    from ..simulate import simulate

    base = base or load(SHIPPED)
    sc = variant(base, case.changes, orbits or case.orbits)
    return evaluate(case.name, sc, recorded(sc, simulate(sc)))


HEADER = ("| case | orbits to settle (1 deg, 1 %) | dipole energy to settle (A^2 m^4 s) | "
          "held over the last 5 orbits: angle, spin error | settled? |\n|---|---|---|---|---|")


def row(r: CaseResult, why: str = "") -> str:
    """One table row; a case that is not settled says why (still off at the end, or settled too late
    in the run to show 5 orbits of holding)."""
    settle = f"{r.orbits_to_settle:.2f}" if math.isfinite(r.settling_time) else f"> {r.orbits_run:.0f}"
    verdict = "yes" if r.settled else "no: " + (
        f"still {r.final_angle_deg:.1f} deg off at the end" if not math.isfinite(r.settling_time) else
        f"held only {r.orbits_run - r.orbits_to_settle:.1f} of the {HOLD_ORBITS} orbits (run longer: --orbits)")
    note = f" ({why})" if why else ""
    return (f"| {r.name}{note} | {settle} | {r.energy_sq:.3g} | {r.held_angle_deg:.3f} deg, "
            f"{100 * r.held_spin_error:.2f} % | {verdict} |")


def table(results: Sequence[CaseResult], cases: Sequence[Case]) -> str:
    why = {c.name: c.why for c in cases}
    return "\n".join([HEADER] + [row(r, why.get(r.name, "")) for r in results])


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m spacecraft_sim.control.robustness",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(SHIPPED))
    ap.add_argument("--case", action="append", help="case name (or a unique start of it); repeatable")
    ap.add_argument("--orbits", type=float, help="length of every run (default: per case)")
    ap.add_argument("--jobs", type=int, default=1)
    a = ap.parse_args(argv)
    cases = [c for c in CASES if not a.case or any(c.name.startswith(n) for n in a.case)]
    if not cases:
        ap.error("no such case; cases: " + "; ".join(c.name for c in CASES))
    base = load(a.scenario)
    args = (cases, [base] * len(cases), [a.orbits] * len(cases))
    print(HEADER, flush=True)
    if a.jobs > 1:
        with ProcessPoolExecutor(a.jobs) as ex:
            for c, r in zip(cases, ex.map(run_case, *args), strict=True):
                print(row(r, c.why), flush=True)
    else:
        for c, r in zip(cases, map(run_case, *args), strict=True):
            print(row(r, c.why), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
