"""Seed 001's electromagnet as a scenario: the note's units, the Eq. (1) field option, the initial
condition, and the plain loop (the graph's physics) against the issue's criteria and the report."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from spacecraft_sim import electromagnet as em
from spacecraft_sim import quaternion as quat
from spacecraft_sim.analysis import seed001
from spacecraft_sim.constants import DEG, GAUSS
from spacecraft_sim.environment import environment_model
from spacecraft_sim.initial import initial_state
from spacecraft_sim.scenario import ScenarioError, load
from spacecraft_sim.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]
LARGE = ROOT / "scenarios" / "electromagnet.yaml"
ALIGNED = ROOT / "scenarios" / "electromagnet_aligned.yaml"
FULL = os.environ.get("SCSIM_FULL") == "1"


def run(path: Path, **overrides):
    s = load(path)
    if overrides:
        s = s.with_overrides(**overrides)
    tr = simulate(s)
    b = environment_model(s).sample(tr.t).b_eci
    x = np.hstack((tr.q, tr.omega))
    psi0 = math.asin(s.spacecraft.initial_misalignment.sine)
    moment = float(s.torques["residual_magnetic"].moment[1])
    return s, x, b, seed001.magnet_report(tr.t, x, b, moment, s.spacecraft.inertia, psi0)


@pytest.fixture(scope="module")
def large():
    return run(LARGE)


@pytest.fixture(scope="module")
def aligned():
    return run(ALIGNED)


def test_scenario_in_the_notes_units():
    s = load(LARGE)
    # 3.3e9 abamp cm^2: 1 abA = 10 A, 1 cm^2 = 1e-4 m^2 -> 3.3e6 A m^2 along body eta (+y)
    np.testing.assert_allclose(s.torques["residual_magnetic"].moment, [0.0, 3.3e9 * 10.0 * 1e-4, 0.0], rtol=1e-15)
    assert s.orbit.altitude == pytest.approx(250 * 1852.0, rel=1e-15)  # nmi
    assert s.orbit.inclination == pytest.approx(25.0 * DEG, rel=1e-15)
    np.testing.assert_allclose(np.diag(s.spacecraft.inertia), [1.92e5, 3.1e5, 1.92e5], rtol=1e-15)
    assert s.spacecraft.initial_misalignment.sine == 0.927
    assert load(ALIGNED).spacecraft.initial_misalignment.sine == 0.00267


def test_field_option_is_eq1_along_the_scenario_orbit():
    """simplified_eq1 in the environment (environment node, torque node and plain loop alike) is
    Eq. (1) turned by the orbit frame: against the frame built from the elements at t = 0."""
    s = load(LARGE)
    frame = em.OrbitFrame.from_elements(em.note_orbit())
    field = frame.field_eci(em.simplified_field_orbit)
    t = np.linspace(0.0, 6000.0, 13)
    b = environment_model(s).sample(t).b_eci
    np.testing.assert_allclose(b, [field(ti) for ti in t], rtol=0.0, atol=1e-12 * 0.8 * GAUSS)
    # |B| at maximum latitude (t = 0) and a quarter orbit later (the equator), from Eq. (1) by hand
    lat = math.radians(25.0)
    quarter = 0.5 * math.pi / frame.rate
    mags = np.linalg.norm(environment_model(s).sample([0.0, quarter]).b_eci, axis=1) / GAUSS
    np.testing.assert_allclose(mags, [math.hypot(0.7 * (1 - math.sin(lat)), 0.4 * math.cos(lat)), math.hypot(0.7, 0.4)],
                               rtol=1e-12)


@pytest.mark.parametrize("momentum", ["zero_relative_to_orbit", "zero_inertial"])
def test_initial_condition(momentum):
    s = load(LARGE)
    raw = dict(s.raw["spacecraft"], initial_misalignment={"sine": 0.927, "angular_momentum": momentum})
    s = s.with_overrides(spacecraft=raw)
    q0, w0 = initial_state(s)
    b0 = environment_model(s).sample(0.0).b_eci[0]
    x0 = np.concatenate((q0, w0))
    assert math.sin(em.misalignment(x0, 3.3e6, b0)) == pytest.approx(0.927, abs=1e-14)
    frame = em.OrbitFrame.from_elements(em.note_orbit())
    # angular momentum relative to the orbit frame: I (omega - omega_frame in body) = 0, or inertial I omega = 0
    relative = w0 - quat.rotate_inverse(q0, frame.angular_velocity())
    np.testing.assert_allclose(relative if momentum == "zero_relative_to_orbit" else w0, 0.0, atol=1e-18)
    # the tilt is about the along-track axis x_o (the note's alpha): the dipole stays in the y_o-z_o plane
    dipole = quat.rotate(q0, [0.0, 1.0, 0.0])
    assert dipole @ frame.eci_from_orbit(0.0)[:, 0] == pytest.approx(0.0, abs=1e-15)


def test_initial_condition_about_the_igrf_field():
    s = load(LARGE).with_overrides(environment={"magnetic_field": "igrf", "shadow": "none"})
    q0, w0 = initial_state(s)
    b0 = environment_model(s).sample(0.0).b_eci[0]
    assert math.sin(em.misalignment(np.concatenate((q0, w0)), 3.3e6, b0)) == pytest.approx(0.927, abs=1e-14)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"spacecraft": {"inertia": {"value": [[1.92e+5, 0, 0], [0, 3.1e+5, 0], [0, 0, 1.92e+5]], "unit": "kg*m^2"}}},
         "spacecraft.initial"),
        ({"torques": {"residual_magnetic": {"moment": {"value": [1, 3, 0], "unit": "A*m^2"}}}},
         "spacecraft.initial_misalignment"),
        ({"orbit": {"semi_major_axis": "7000 km", "eccentricity": 0.01, "inclination": "25 deg"}},
         "environment.magnetic_field"),
    ],
)
def test_scenario_errors_name_the_field(change, field):
    with pytest.raises(ScenarioError) as err:
        load(LARGE).with_overrides(**change)
    assert err.value.path == field


# --- the criteria on the plain loop (the graph's values, to the bit: tests/graph) -------------


def test_large_misalignment_amplitude_and_pendulum_frequency(large):
    """Fig. 4: peaks within 15 % of psi0 = 68 deg; each swing within 5 % of sqrt(M|B|/I1) / (2K(k)/pi)."""
    _, _, _, r = large
    assert r.amplitude_ratio < 0.15  # measured: 10.2 %
    assert r.swing_ratio_max < 0.05  # measured: 1.8 %
    assert r.pendulum_factor == pytest.approx(1.0958, abs=1e-4)  # 2 K(sin 34 deg) / pi
    # without the pendulum correction the small-angle frequency misses by the factor's 9.6 %
    assert abs(r.frequency / r.natural_frequency - 1.0) > 0.06


def test_aligned_swings_at_the_small_angle_frequency(aligned):
    """Fig. 5: sin(psi0) = 0.00267; every swing within 5 % of sqrt(M|B|/I1) (factor 1 + 4e-7)."""
    _, _, _, r = aligned
    assert r.pendulum_factor - 1.0 < 1e-6
    assert r.swing_ratio_max < 0.05  # measured: 0.44 %
    assert r.frequency == pytest.approx(r.natural_frequency, rel=0.01)


def test_aligned_still_swings(aligned):
    """Conclusion 2: aligned, the dipole still swings about the moving field.  Turning with the orbit
    frame at the start (the scenario's reading) the swing is ~2 psi0 (0.29 deg); at rest in inertial
    space the field sweeps past at |omega_o x d| and the swing is |omega_o x d| / omega_1 (1.56 deg,
    the note's "a few degrees")."""
    _, _, _, r = aligned
    assert 1.5 * r.psi0 < r.amplitude < 0.5 * DEG  # measured: 0.294 deg
    raw = dict(load(ALIGNED).raw["spacecraft"],
               initial_misalignment={"sine": 0.00267, "angular_momentum": "zero_inertial"})
    _, x, b, rest = run(ALIGNED, spacecraft=raw, duration="5631 s")
    frame = em.OrbitFrame.from_elements(em.note_orbit())
    sweep = np.linalg.norm(np.cross(frame.angular_velocity(), quat.rotate(x[0, :4], [0.0, 1.0, 0.0])))
    omega1 = em.natural_frequency(3.3e6, np.linalg.norm(b[0]))
    assert rest.amplitude == pytest.approx(sweep / omega1, rel=0.15)
    assert 1.0 * DEG < rest.amplitude < 3.0 * DEG


def test_hold_torque_is_the_notes_23_kgf_m_per_rad(large):
    _, _, _, r = large
    assert r.hold_note_field == pytest.approx(3.3e6 * 0.7e-4, rel=1e-15)
    assert r.hold_note_field / seed001.KGF_M == pytest.approx(23.0, rel=0.03)  # 23.56
    assert r.hold_max == pytest.approx(3.3e6 * r.field.max(), rel=1e-15)
    assert r.field.max() == pytest.approx(math.hypot(0.7, 0.4) * GAUSS, rel=1e-6)  # at the equator crossings


def test_report_text_names_the_figures(large):
    text = seed001.magnet_text(large[3], "electromagnet")
    for needle in ("67.97", "2K(k)/pi", "1.09579", "23.56 kgf m/rad", "the note: 23 kg-m/rad"):
        assert needle in text


def test_linearised_eqs6_is_the_small_angle_model():
    """The second model, Eqs. (6), against the nonlinear plant along Eq. (1) (stable dipole-down start
    at the equilibrium alpha = H_z / H_y of a field with H_z scaled to 2 %): within 5 % of the swing."""

    def field_orbit(phi):
        return em.simplified_field_orbit(phi) * np.array([1.0, 1.0, 0.02])

    frame = em.OrbitFrame.from_elements(em.note_orbit())
    magnet = em.note_magnet(frame.field_eci(field_orbit), -em.DIPOLE_MOMENT)
    h = field_orbit(0.0)
    angles0 = np.array([h[2] / h[1], 0.0, 0.008])
    q0 = frame.attitude(0.0, angles0)
    x0 = np.concatenate((q0, quat.rotate_inverse(q0, frame.angular_velocity())))
    t, x = magnet.propagate(x0, 1800.0, 900)
    _, y = em.LinearisedAttitude(frame, -em.DIPOLE_MOMENT, field_orbit).propagate(np.r_[angles0, 0, 0, 0], 1800.0, 900)
    angles = np.array([frame.small_angles(ti, xi[:4]) for ti, xi in zip(t, x, strict=True)])
    assert np.all(np.abs(angles - y[:, :3]).max(axis=0) < 0.05 * np.abs(y[:, :3]).max(axis=0) + 1e-12)


@pytest.mark.slow
def test_halving_the_step_changes_the_report_by_less_than_0_1_percent():
    """integration_step 2 s -> 1 s (one orbit; SCSIM_FULL=1: the scenario's three): amplitude,
    frequencies and swing ratios move by < 1e-3 (measured: <= 4e-5)."""
    duration = None if FULL else "5631 s"
    for path in (LARGE, ALIGNED):
        figures = []
        for h in ("2 s", "1 s"):
            over = {"integration_step": h} | ({"duration": duration} if duration else {})
            r = run(path, **over)[3]
            figures.append(np.array([r.amplitude, r.frequency, r.natural_frequency, r.swing_ratio_mean,
                                     r.amplitude_ratio]))
        np.testing.assert_allclose(figures[1], figures[0], rtol=1e-3)
