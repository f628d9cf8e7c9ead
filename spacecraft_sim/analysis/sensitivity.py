"""How much the 45-minute deviations move when each of the paper's unknowns moves.

Seed 000 leaves the epoch and time of day, the initial spin phase and the direction of the 7.5 deg
tilt open (and its field model).  ``sensitivity(scenario)`` re-runs the plain loop
(:func:`spacecraft_sim.simulate.simulate`, the same physics as the graph) for each variant and
tabulates each torque's delta-theta and delta-phi at the end against the baseline.
"""

from __future__ import annotations

import datetime as dt
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

from ..constants import ARCSEC
from ..scenario import Scenario
from ..simulate import simulate
from .deviations import deviations


@dataclass(frozen=True)
class Variant:
    name: str
    changes: dict  # raw scenario overrides (top-level keys, nested dicts merged)


def variants(scenario: Scenario) -> list[Variant]:
    epoch = dt.datetime.fromisoformat(scenario.epoch.replace("Z", "+00:00"))
    raw_initial = dict(scenario.raw["spacecraft"]["initial"])
    out = [Variant("baseline", {})]
    for hours in (-1, +1):
        e = (epoch + dt.timedelta(hours=hours)).strftime("%Y-%m-%dT%H:%M:%SZ")
        out.append(Variant(f"time of day {hours:+d} h", {"epoch": e}))
    e = epoch.replace(year=2026).strftime("%Y-%m-%dT%H:%M:%SZ")
    out.append(Variant("year 2026 (today's field)", {"epoch": e}))
    base_az = round(float(scenario.spacecraft["initial"]["tilt_azimuth"]) * 180.0 / 3.141592653589793) % 360
    for az in [a for a in (0, 90, 180, 270) if a != base_az]:
        out.append(Variant(f"tilt azimuth {az} deg", {"initial": {**raw_initial, "tilt_azimuth": f"{az} deg"}}))
    out.append(Variant("spin phase 90 deg", {"initial": {**raw_initial, "spin_phase": "90 deg"}}))
    out.append(Variant("tilted dipole field", {"environment": {**scenario.raw.get("environment", {}),
                                                               "magnetic_field": "dipole"}}))
    return out


def _apply(scenario: Scenario, v: Variant) -> Scenario:
    raw = dict(scenario.raw)
    for k, val in v.changes.items():
        if k == "initial":
            raw["spacecraft"] = {**raw["spacecraft"], "initial": val}
        else:
            raw[k] = val
    return scenario.with_overrides(**raw)


def _run_variant(args: tuple[Scenario, Variant]) -> tuple[str, dict[str, tuple[float, float]]]:
    scenario, v = args
    s = _apply(scenario, v)
    ref = simulate(s, sources=[])
    out = {}
    for source in sorted(s.torques):
        run = simulate(s, sources=[source])
        d = deviations(ref.t, run.q, ref.q)
        out[source] = (float(d.d_theta[-1] / ARCSEC), float(d.d_phi[-1] / ARCSEC))
    return v.name, out


def sensitivity(scenario: Scenario, jobs: int = 2) -> list[tuple[str, dict[str, tuple[float, float]]]]:
    tasks = [(scenario, v) for v in variants(scenario)]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(_run_variant, tasks))


def to_markdown(results: list[tuple[str, dict[str, tuple[float, float]]]], minutes: float) -> str:
    sources = sorted(results[0][1])
    header = "| variant | " + " | ".join(f"{s} d_theta | {s} d_phi" for s in sources) + " |"
    lines = [f"Deviations at {minutes:g} min, arcsec, for each unknown moved from the baseline:", "",
             header, "|---|" + "---:|" * (2 * len(sources))]
    for name, vals in results:
        cells = []
        for s in sources:
            cells += [f"{vals[s][0]:+.1f}", f"{vals[s][1]:+.1f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    import sys

    from ..scenario import load

    s = load(sys.argv[1] if len(sys.argv) > 1 else "scenarios/arrs.yaml")
    print(to_markdown(sensitivity(s), s.duration / 60))
