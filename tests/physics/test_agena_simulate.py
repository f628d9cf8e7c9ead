"""The Agena graph's plain loop (spacecraft_sim.agena.simulate, the same objects as the nodes) over
the issue's 30 orbits: at rest undisturbed, step convergence, and the compensation's cut at both
Table 2 altitudes.  Slow ones are shortened by default; SCSIM_FULL=1 runs the full length."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from spacecraft_sim.agena.simulate import simulate_agena
from spacecraft_sim.analysis import agena as report
from spacecraft_sim.scenario import load

ROOT = Path(__file__).resolve().parents[2]
FULL = os.environ.get("SCSIM_FULL") == "1"
OFF = {"aerodynamic": False, "solar_series": False, "residual_magnetic": False}


def _typical(alt: int, **top):
    s = load(ROOT / "scenarios" / f"agena_typical_{alt}nmi.yaml")
    return s.with_overrides(**top) if top else s


def test_undisturbed_circular_orbit_stays_at_rest_for_30_orbits():
    """Eq. (13) commands, principal axes, e = 0, no torque but gravity gradient: the nominal state is
    an equilibrium; 30 orbits at 5 s stay within 1e-13 deg (achieved: rounding, 3e-15 deg)."""
    s = _typical(300, orbits=30, torques=OFF, controller={"type": "none"},
                 orbit={**_typical(300).raw["orbit"], "eccentricity": 0.0})
    run = simulate_agena(s, every=100)
    assert run.t[-1] >= 30 * s.period - s.step
    assert np.degrees(np.abs(run.angles())).max() < 1e-13


@pytest.mark.slow
def test_halving_the_step_changes_the_angles_by_less_than_1e_4_deg():
    """The graph's scheme (gravity gradient at every stage, the other torques held linearly):
    5 s against 2.5 s over 30 orbits (3 by default), Table 2 at 300 nmi, uncompensated.  Achieved:
    5.2e-5 deg over 30 orbits (10 s against 5 s: 2.1e-4, second order)."""
    orbits = 30 if FULL else 3
    out = {}
    for step, every in (("5 s", 20), ("2.5 s", 40)):
        s = _typical(300, orbits=orbits, step=step, controller={"type": "none"})
        run = simulate_agena(s, every=every)
        keep = np.isclose(np.round(run.t / 100.0) * 100.0, run.t, rtol=0, atol=1e-6)  # every 100 s (not the end)
        out[step] = np.degrees(run.angles()[keep])
    assert out["5 s"].shape == out["2.5 s"].shape
    assert np.abs(out["5 s"]).max() > 0.5  # the craft librates by degrees
    assert np.abs(out["5 s"] - out["2.5 s"]).max() < 1e-4


@pytest.fixture(scope="module", params=[300, 500])
def compensation_pair(request):
    """Compensated and uncompensated runs of one Table 2 altitude: the scenario as written with
    SCSIM_FULL=1 (8 orbits of settling, the data orbit, 29 more, the prediction over 28: orbits 3-30
    measured), else 3 orbits of settling and 8 after the data orbit start (orbits 3-9)."""
    alt = request.param
    s = _typical(alt)
    if not FULL:
        s = s.with_overrides(orbits=12, controller={**s.raw["controller"], "data_start": 3, "horizon_orbits": 8})
    none = s.with_overrides(controller={**s.raw["controller"], "type": "none"})
    after = report.history_of_run(simulate_agena(s), s)
    before = report.history_of_run(simulate_agena(none), none)
    sustained = report.measures(after, SUSTAINED)[0], report.measures(before, SUSTAINED)[0]
    return alt, report.measures(after), report.measures(before), sustained


SUSTAINED = 6
"""First orbit of the "sustained" window: the compensating moment is switched on at the end of the
data orbit (orbit 1); stepped on alone it excites the lightly damped 1.37 w0 mode (e-folding time
2.4 orbits), which the shipped controller's shaping pulses cancel (docs/agena_compensation.md)."""


@pytest.mark.slow
def test_compensation_halves_pitch_and_keeps_roll(compensation_pair):
    """The issue's acceptance, with the Table 2 scenarios' controller (the constrained criterion and
    four shaping pulses per axis on the step; docs/agena_compensation.md, section 3): the pitch half
    peak-to-peak is cut 2x or more at both altitudes, roll grows by no more than 10 %, yaw does not
    grow.  Achieved over orbits 3-30 (SCSIM_FULL=1): 2.11x (roll 0.95x, yaw 1.05x) at 300 nmi,
    2.84x (1.05/1.05) at 500 nmi; shortened (orbits 3-9): 2.44x (0.93/1.16) and 2.77x (0.95/1.01).
    With the paper's step and Eqs. 23-24: 1.48x (roll +19 %) and 1.73x over orbits 3-30."""
    _, (after, last), (before, _), _ = compensation_pair
    assert last == (30 if FULL else 9)
    cut = before["half_pp"][:3] / after["half_pp"][:3]
    assert cut[1] >= 2.0
    assert cut[0] >= 1 / 1.1
    assert cut[2] >= 1.0


@pytest.mark.slow
@pytest.mark.skipif(not FULL, reason="the sustained window needs the 30-orbit run (SCSIM_FULL=1)")
def test_sustained_pitch_cut_is_2x_at_both_altitudes(compensation_pair):
    """Over orbits 6-30 too (with the paper's step and Eqs. 23-24: 2.14x and 2.33x, roll +19 % at
    300 nmi); achieved 2.10x (0.95/1.05) and 2.89x (1.05/1.05)."""
    _, _, _, (after, before) = compensation_pair
    cut = before["half_pp"][:3] / after["half_pp"][:3]
    assert cut[1] >= 2.0
    assert cut[2] >= 1.0
    assert cut[0] >= 1 / 1.1
