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

import numpy as np

from ..constants import ARCSEC, FT_LBF
from ..scenario import Scenario
from ..simulate import simulate
from ..surfaces.section import BuiltinArrs, surfaces_mapping
from .deviations import deviations, in_convention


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
    base_az = round(float(scenario.spacecraft.initial.tilt_azimuth) * 180.0 / 3.141592653589793) % 360
    for az in [a for a in (0, 90, 180, 270) if a != base_az]:
        out.append(Variant(f"tilt azimuth {az} deg", {"initial": {**raw_initial, "tilt_azimuth": f"{az} deg"}}))
    out.append(Variant("spin phase 90 deg", {"initial": {**raw_initial, "spin_phase": "90 deg"}}))
    # The delta-phi study's two discrete unknowns (docs/table2.md): the other phasing (the sun on
    # the other side of the orbit plane, the Earth turned as at the epoch) and the other spin sense.
    other = epoch + dt.timedelta(days=185, hours=11, minutes=49) if epoch.month < 7 else \
        epoch - dt.timedelta(days=185, hours=11, minutes=49)
    out.append(Variant("other phasing (sun across the orbit plane)",
                       {"epoch": other.strftime("%Y-%m-%dT%H:%M:%SZ")}))
    tilt = float(scenario.spacecraft.initial.tilt_from_orbit_normal) * 180.0 / 3.141592653589793
    out.append(Variant("spin axis along -orbit normal",
                       {"initial": {**raw_initial, "tilt_from_orbit_normal": f"{180.0 - tilt:.6g} deg"}}))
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


def _run_variant(args: tuple[Scenario, Variant, str]) -> tuple[str, dict[str, tuple[float, float]]]:
    scenario, v, convention = args
    s = _apply(scenario, v)
    ref = simulate(s, sources=[])
    out = {}
    for source in sorted(s.torques):
        run = simulate(s, sources=[source])
        d = in_convention(deviations(ref.t, run.q, ref.q), convention)
        out[source] = (float(d.d_theta[-1] / ARCSEC), float(d.d_phi[-1] / ARCSEC))
    return v.name, out


def sensitivity(scenario: Scenario, jobs: int = 2,
                convention: str = "paper") -> list[tuple[str, dict[str, tuple[float, float]]]]:
    """Each variant's end deviations (delta-theta, delta-phi) per torque, arcsec, read in ``convention``."""
    tasks = [(scenario, v, convention) for v in variants(scenario)]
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


# --- The fitted settings of seed 000's Table 2 (docs/table2.md) -----------------------------------


def _with_surfaces(scenario: Scenario, **arrs: float) -> Scenario:
    """The scenario with the built-in ARRS surfaces and the given open parameters (SI)."""
    current = scenario.spacecraft.surfaces
    if current is not None and not isinstance(current, BuiltinArrs):
        raise ValueError("the fits are of the built-in ARRS surfaces (spacecraft.surfaces: arrs)")
    spec = {**surfaces_mapping(current), **{k: float(v) for k, v in arrs.items()}}
    return scenario.with_overrides(spacecraft={**scenario.raw["spacecraft"], "surfaces": spec})


def solar_spin_up(scenario: Scenario, panel_cant: float, minutes: float | None = None) -> float:
    """The solar-pressure delta-theta (arcsec) at the end of the run (or at ``minutes``) with the
    panels canted by ``panel_cant`` (rad); plain loop, run minus the untorqued twin."""
    s = _with_surfaces(scenario, panel_cant=panel_cant)
    ref = simulate(s, sources=[])
    run = simulate(s, sources=["solar_pressure"])
    d = deviations(ref.t, run.q, ref.q)
    t = s.duration if minutes is None else 60.0 * minutes
    return float(d.at([t])["d_theta"][0] / ARCSEC)


def fit_panel_cant(scenario: Scenario, target_arcsec: float = 122.6, minutes: float = 45.0,
                   probe: float = 3.490658503988659e-3) -> tuple[float, float]:
    """The panel cant (rad) whose solar delta-theta at ``minutes`` is ``target_arcsec`` (the paper's
    +122.6 at 45 min), and the value it reaches.  The spin-axis torque is linear in ``sin(cant)`` for
    a small cant (``docs/table2.md``), so a secant through cant 0 and ``probe`` (0.2 deg) and one
    secant step more land on the target to well under 0.01 arcsec."""
    a, fa = 0.0, solar_spin_up(scenario, 0.0, minutes)
    b, fb = probe, solar_spin_up(scenario, probe, minutes)
    for _ in range(2):
        c = b + (target_arcsec - fb) * (b - a) / (fb - fa)
        a, fa, b, fb = b, fb, c, solar_spin_up(scenario, c, minutes)
    return b, fb


def aerodynamic_peak(scenario: Scenario, minutes: float = 95.0) -> float:
    """The largest aerodynamic torque magnitude (N m) over ``minutes`` (one orbit, as seed 000's
    Fig. 8) of the plain-loop run with the aerodynamic torque alone."""
    s = scenario.with_overrides(duration=f"{minutes} min")
    run = simulate(s, sources=["aerodynamic"])
    return float(np.max(np.linalg.norm(run.torques["aerodynamic"], axis=1)))


def fit_drag_coefficient(scenario: Scenario, peak_nm: float = 3.0e-6 * FT_LBF,
                         minutes: float = 95.0) -> tuple[float, float]:
    """The ``C`` of the ARRS surfaces (the torque is proportional to ``C rho``) that gives the paper's
    aerodynamic peak over one orbit (3.0e-6 ft-lb), and the peak (N m) the scenario gives now."""
    now = aerodynamic_peak(scenario, minutes)
    surfaces = scenario.spacecraft.surfaces
    c_now = float(surfaces.drag_coefficient if surfaces is not None else 2.0)
    return c_now * peak_nm / now, now


if __name__ == "__main__":
    import sys

    from ..scenario import load

    s = load(sys.argv[1] if len(sys.argv) > 1 else "scenarios/arrs.yaml")
    print(to_markdown(sensitivity(s), s.duration / 60))
