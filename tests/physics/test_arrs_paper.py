"""ARRS against seed 000's Table 2 at 45 min, and converged numerics.

The Table 2 checks run the paper's full 45 minutes (plain loop, ~1 min).  The step-halving check
runs 10 minutes in the suite; ``SCSIM_FULL=1`` runs it over the full 45:

    SCSIM_FULL=1 .venv/bin/python -m pytest tests/physics/test_arrs_paper.py
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import pytest

from spacecraft_sim import scenario as sc
from spacecraft_sim.analysis.deviations import PAPER_TABLE2, deviations
from spacecraft_sim.constants import ARCSEC
from spacecraft_sim.simulate import simulate

ARRS = Path(__file__).resolve().parents[2] / "scenarios" / "arrs.yaml"
FULL = os.environ.get("SCSIM_FULL") == "1"


@functools.lru_cache(maxsize=None)
def _scenario(minutes: int, field: str = "igrf", step: str = "0.1 s"):
    base = sc.load(ARRS)
    env = dict(base.raw["environment"], magnetic_field=field)
    return base.with_overrides(duration=f"{minutes} min", environment=env, integration_step=step)


@functools.lru_cache(maxsize=None)
def _run(minutes: int, field: str, step: str, source: str | None):
    return simulate(_scenario(minutes, field, step), sources=[] if source is None else [source])


def _end_deviation(minutes, source, field="igrf", step="0.1 s"):
    ref, run = _run(minutes, field, step, None), _run(minutes, field, step, source)
    d = deviations(ref.t, run.q, ref.q)
    return d.d_theta[-1] / ARCSEC, d.d_phi[-1] / ARCSEC


@pytest.mark.parametrize(
    "source,field,tolerance",
    [("eddy_current", "igrf", 0.05), ("eddy_current", "dipole", 0.10), ("residual_magnetic", "igrf", 0.20)],
)
def test_45_minute_spin_decay_matches_table_2(source, field, tolerance):
    d_theta, _ = _end_deviation(45, source, field)
    paper = PAPER_TABLE2["d_theta"][source][-1]
    print(f"{source} ({field}) d_theta at 45 min: {d_theta:.1f} arcsec, paper {paper}")
    assert d_theta == pytest.approx(paper, rel=tolerance)


def test_halving_the_step_changes_no_entry_by_more_than_a_tenth_of_an_arcsec():
    """Converged numerics: the integration step 0.1 s -> 0.05 s (every torque at every RK4 stage)."""
    minutes = 45 if FULL else 10
    for source in ("eddy_current", "residual_magnetic", "gravity_gradient"):
        a = _end_deviation(minutes, source, step="0.1 s")
        b = _end_deviation(minutes, source, step="0.05 s")
        assert abs(a[0] - b[0]) < 0.1 and abs(a[1] - b[1]) < 0.1, (source, a, b)


def test_45_minute_gravity_gradient_spin_change_is_small():
    """Table 2: gravity gradient changes theta by at most a few arcsec (+0.10 at 45 min)."""
    d_theta, d_phi = _end_deviation(45, "gravity_gradient")
    assert abs(d_theta) < 3.0
    assert d_phi > 0.0  # the paper's delta-phi grows positive (+33.0 at 45 min)


def test_45_minute_solar_precession_matches_table_2():
    """Solar pressure at the paper's constant 2.75e-6 ft-lb: delta-phi within 10% of +73.5 arcsec."""
    _, d_phi = _end_deviation(45, "solar_pressure")
    print(f"solar d_phi at 45 min: {d_phi:.1f} arcsec, paper +73.5")
    assert d_phi == pytest.approx(PAPER_TABLE2["d_phi"]["solar"][-1], rel=0.10)


def test_45_minute_total_spin_decay_and_aerodynamic_spin_change():
    """All five torques together: delta-theta within 5% of the paper's total (-3394.4 arcsec);
    the aerodynamic torque alone changes theta by less than 3 arcsec."""
    ref = _run(45, "igrf", "0.1 s", None)
    total = simulate(_scenario(45))
    d = deviations(ref.t, total.q, ref.q)
    assert d.d_theta[-1] / ARCSEC == pytest.approx(PAPER_TABLE2["d_theta"]["total"][-1], rel=0.05)
    d_theta_aero, _ = _end_deviation(45, "aerodynamic")
    assert abs(d_theta_aero) < 3.0
