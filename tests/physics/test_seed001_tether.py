"""Seed 001's tether as a scenario (``kind: tether``): the plant step, the tension law as a
controller, the plain loop (the graph's values) against Eqs. (7)-(10) and the report."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from spacecraft_sim import tether as te
from spacecraft_sim.analysis import seed001
from spacecraft_sim.constants import DEG, MU_EARTH, R_EARTH
from spacecraft_sim.scenario import ScenarioError, load
from spacecraft_sim.tether_plant import TensionLaw, simulate_tether

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "scenarios" / "tether.yaml"
IN = ROOT / "scenarios" / "tether_reel_in.yaml"


def report(path: Path, **overrides):
    s = load(path)
    if overrides:
        s = s.with_overrides(**overrides)
    tr = simulate_tether(s)
    return s, tr, seed001.tether_report(tr.t, tr.length, tr.angle, tr.length_rate, tr.tension, s)


@pytest.fixture(scope="module")
def reel_out():
    return report(OUT)


@pytest.fixture(scope="module")
def reel_in():
    return report(IN)


def test_scenario():
    s = load(OUT)
    assert s.kind == "tether"
    r1 = R_EARTH + 463e3
    assert s.orbit_rate == pytest.approx(math.sqrt(MU_EARTH / r1**3), rel=1e-15)
    assert s.lambda_max == pytest.approx(6.8e3 / r1, rel=1e-15)
    assert s.lambda_max <= 1e-3
    assert s.reduced_mass == pytest.approx(1e5 * 500 / (1e5 + 500), rel=1e-15)
    assert s.initial_rates()[0] == pytest.approx(0.75 * s.orbit_rate * 68.0, rel=1e-14)  # Eq. (10) at -45 deg
    assert s.steps == 5500 and s.end_ns == 5500 * 10**9
    assert s.with_overrides(duration="60 s").steps == 60


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"tether": {"max_length": "6.8 km", "initial_length": "7 km", "initial_angle": "-45 deg"}},
         "tether.initial_length"),
        ({"controller": {"type": "angle_hold"}}, "controller.angle"),
        ({"controller": {"type": "pid", "angle": "1 deg"}}, "controller.type"),
        ({"tether": {"max_length": "700 km", "initial_length": "7 km", "initial_angle": "0 deg"}}, "tether.max_length"),
        ({"station": {"mass": "-1 kg", "altitude": "463 km"}}, "station.mass"),
        ({"orbit": {"altitude": "1 km"}}, "orbit"),
    ],
)
def test_scenario_errors_name_the_field(change, field):
    with pytest.raises(ScenarioError) as err:
        load(OUT).with_overrides(**change)
    assert err.value.path == field


def test_tension_law_is_eq8_in_newtons():
    """F = K_tau m~ phi1_dot^2 l: at theta = 0 the radial gravity-gradient tension 3 m~ n^2 l."""
    s = load(OUT)
    law = TensionLaw.from_scenario(s)
    n, m = s.orbit_rate, s.reduced_mass
    assert law.tension(3000.0) == pytest.approx((3.0 - 2.25 * 0.5) * 0.5 * m * n * n * 3000.0, rel=1e-14)
    radial = TensionLaw.from_scenario(s.with_overrides(controller={"type": "angle_hold", "angle": "0 deg"}))
    assert radial.tension(3000.0) == pytest.approx(3.0 * m * n * n * 3000.0, rel=1e-14)


def test_plant_step_converges_to_the_continuous_law_at_second_order():
    """The held tension (linear: from the last two commands) against the law applied at every RK4
    stage (tether.AngleHold): the difference falls ~4x per halving of the step."""
    s = load(OUT).with_overrides(duration="2000 s")
    hold = te.AngleHold(s.lambda_max, s.controller.angle)
    x0 = np.array([0.01, -45 * DEG, 0.75 * 0.01, 0.0])
    phi_end = s.orbit_rate * 2000.0
    _, ref = hold.propagate(x0, phi_end, 8000)
    errors = []
    for h in (8, 4, 2):
        tr = simulate_tether(s.with_overrides(step=f"{h} s", integration_step=f"{h} s"))
        errors.append(abs(tr.angle[-1] - ref[-1, 1]) + abs(tr.length[-1] / s.max_length - ref[-1, 0]))
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.15)
    assert errors[1] / errors[2] == pytest.approx(4.0, rel=0.15)
    assert errors[2] < 1e-6  # measured: 4.7e-7 at 2 s


def test_zoh_hold_is_first_order():
    s = load(OUT).with_overrides(duration="2000 s", plant={"tension_hold": "zoh"})
    finals = [simulate_tether(s.with_overrides(step=f"{h} s", integration_step=f"{h} s")).angle[-1] for h in (8, 4, 2)]
    assert (finals[0] - finals[1]) / (finals[1] - finals[2]) == pytest.approx(2.0, rel=0.15)


def test_plant_refuses_a_tether_through_the_station():
    tether = dict(load(OUT).raw["tether"], initial_length_rate="-5 m/s")  # 68 m, in at 5 m/s
    s = load(OUT).with_overrides(tether=tether, step="60 s", integration_step="60 s", duration="600 s")
    with pytest.raises(FloatingPointError, match="stopped being physical"):
        simulate_tether(s)


def test_reel_out_follows_eqs_7_to_10(reel_out):
    """lambda_max = 9.9e-4, sigma 0.01 -> 0.997: sigma within 0.1 % of sigma0 exp(K_sigma phi),
    theta within 0.05 deg, the commands on Eq. (8), Eq. (9)'s times within 0.1 %."""
    _, _, r = reel_out
    assert r.sigma_error < 1e-3  # measured: 6.4e-4
    assert r.theta_error < 0.05 * DEG  # measured: 0.021 deg
    assert r.tau_law_error < 1e-14  # our controller is the law
    assert r.tau_closed_error < 1e-3
    assert r.rate_error < 1e-3
    assert len(r.eq9) == 4
    for _, t_run, t_eq9 in r.eq9:
        assert t_run == pytest.approx(t_eq9, rel=1e-3)  # measured: <= 1.2e-4
    assert r.direction_rule == r.direction_seen == 1
    assert r.roots.real.max() < 0 and r.leaves == []


def test_reel_out_error_is_the_first_order_term(reel_out):
    """theta - theta_set at the end is tether.first_order_deviation's a lambda (the law's O(lambda))."""
    s, tr, _ = reel_out
    a, _ = te.first_order_deviation(s.controller.angle)
    assert tr.angle[-1] - s.controller.angle == pytest.approx(a * tr.length[-1] / s.orbit_radius, rel=0.02)


def test_reel_in_leaves_the_law(reel_in):
    """+45 deg, sigma 1 -> 0.015: the quadrant rule's reel-in, but unstable (roots 1.5, 0.75 +- 1.85i):
    the drift passes 1 deg near sigma = 0.09 and grows past 10 deg (it tends to the mirror angle)."""
    s, tr, r = reel_in
    assert r.direction_rule == r.direction_seen == -1
    assert r.roots.real.max() == pytest.approx(1.5, abs=1e-9)
    bounds = {round(b / DEG, 2): (phi, sigma) for b, phi, sigma in r.leaves}
    assert set(bounds) == {0.05, 1.0, 10.0}
    assert 0.05 < bounds[1.0][1] < 0.15  # measured: sigma = 0.087
    assert tr.angle[-1] < s.controller.angle - 10 * DEG  # toward -45 deg
    # early on, still on the law: Eq. (9)'s time to sigma = 0.9 within 0.1 %
    assert r.eq9[0][0] == 0.9 and r.eq9[0][1] == pytest.approx(r.eq9[0][2], rel=1e-3)
    text = seed001.tether_text(r, s.name)
    assert "UNSTABLE" in text and "reel-in" in text and "leaves the law by 1 deg" in text


@pytest.mark.parametrize(("path", "step"), [(OUT, 1.0), (IN, 0.5)])
def test_halving_the_step_changes_the_report_by_less_than_0_1_percent(path, step):
    figures = []
    for h in (step, step / 2):
        _, _, r = report(path, step=f"{h} s", integration_step=f"{h} s")
        figures.append(np.array([r.sigma_error, r.theta_error, r.rate_error, r.tau_closed_error, r.sigma[-1],
                                 *(e[1] for e in r.eq9), *(e[1] for e in r.leaves)]))
    np.testing.assert_allclose(figures[1], figures[0], rtol=1e-3)  # measured: <= 3.2e-4
