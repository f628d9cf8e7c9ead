"""ARRS against seed 000's Tables 2 and 3 at 45 min: the fitted numbers apart from the predicted ones.

Every number of Table 2 the project reproduces is either *fitted* -- an open unknown of the paper was
chosen to match it, and the test checks the fit -- or *predicted* -- no unknown was chosen on it, and
the test checks the prediction with a tolerance a small multiple of what is achieved.  The labels are
those of :data:`spacecraft_sim.analysis.report.STATUS` and ``docs/table2.md``; deviations are read in
the paper's convention (phi and psi in its inertial frame, ECI turned 180 deg about X).

One module fixture runs the paper's 45 minutes with the plain loop (the same physics as the graph):
the untorqued twin, each torque alone and all five, ~10 s (the first run on a machine also builds the
pressure-torque tables, cached).  The step-halving check runs 10 minutes (``SCSIM_FULL=1``: 45).
"""

from __future__ import annotations

import functools
import math
import os
from pathlib import Path

import numpy as np
import pytest

from spacecraft_sim import scenario as sc
from spacecraft_sim.analysis.deviations import (
    PAPER_TABLE2,
    PAPER_TIMES_MIN,
    additive_residual,
    deviations,
    in_convention,
    ripple_periods,
    spin_averaged,
)
from spacecraft_sim.analysis.report import STATUS, status
from spacecraft_sim.analysis.sensitivity import _with_surfaces, aerodynamic_peak
from spacecraft_sim.constants import ARCSEC, FT_LBF
from spacecraft_sim.simulate import simulate
from spacecraft_sim.surfaces import SurfaceModel, arrs_surface_model, azimuth_frame
from spacecraft_sim.torques.solar_pressure import SolarTorqueTable, model_symmetries, solar_pressure_torque

ARRS = Path(__file__).resolve().parents[2] / "scenarios" / "arrs.yaml"
FULL = os.environ.get("SCSIM_FULL") == "1"
SINGLES = {"residual_magnetic": "residual_magnetic", "eddy_current": "eddy_current",
           "gravity_gradient": "gravity_gradient", "aerodynamic": "aerodynamic", "solar_pressure": "solar"}
MARKS_S = np.array(PAPER_TIMES_MIN, dtype=float) * 60.0
# The printed 40-min solar delta-theta is -97.9; its row sums say +97.9 (PAPER_SUSPECT).
SOLAR_THETA = np.array([abs(v) for v in PAPER_TABLE2["d_theta"]["solar"]])


@functools.cache
def _scenario(minutes: int = 45, field: str = "igrf", step: str = "0.1 s"):
    base = sc.load(ARRS)
    env = dict(base.raw["environment"], magnetic_field=field)
    return base.with_overrides(duration=f"{minutes} min", environment=env, integration_step=step)


@functools.cache
def _run(minutes: int, field: str, step: str, source: str | None):
    return simulate(_scenario(minutes, field, step), sources=[] if source is None else [source])


def _end_deviation(minutes, source, field="igrf", step="0.1 s"):
    ref, run = _run(minutes, field, step, None), _run(minutes, field, step, source)
    d = in_convention(deviations(ref.t, run.q, ref.q), "paper")
    return d.d_theta[-1] / ARCSEC, d.d_phi[-1] / ARCSEC


@pytest.fixture(scope="module")
def table2():
    """Paper-convention deviations by the paper's column names: raw and spin-averaged, arcsec at the
    5-min marks, and the Deviations themselves."""
    s = _scenario()
    ref = _run(45, "igrf", "0.1 s", None)
    devs = {}
    for source, name in SINGLES.items():
        run = _run(45, "igrf", "0.1 s", source)
        devs[name] = in_convention(deviations(ref.t, run.q, ref.q), "paper")
    devs["total"] = in_convention(deviations(ref.t, simulate(s).q, ref.q), "paper")
    periods = ripple_periods(s.spacecraft.inertia, ref.omega[0, 1])
    raw = {n: {a: v / ARCSEC for a, v in d.at(MARKS_S).items()} for n, d in devs.items()}
    avg = {n: {a: v / ARCSEC for a, v in spin_averaged(d, periods).at(MARKS_S).items()} for n, d in devs.items()}
    return {"devs": devs, "raw": raw, "avg": avg}


def _paper(angle, column):
    return np.array(PAPER_TABLE2[angle][column], dtype=float)


class TestFitted:
    """Numbers an open unknown was chosen on (``fitted`` in the report): each test checks the fit."""

    def test_labels(self):
        assert status("d_theta", "eddy_current", 30) == "fitted"
        assert status("d_theta", "solar", 45) == "fitted" and status("d_theta", "solar", 40) == "predicted"
        assert status("d_phi", "gravity_gradient", 45) == "fitted"
        assert all(status(a, c, 45) == "predicted" for a in ("d_theta", "d_phi")
                   for c in ("residual_magnetic", "aerodynamic", "total", "sum_1_5"))
        assert {v[0] for v in STATUS.values()} == {"fitted", "predicted", "fitted at 45 min"}

    def test_windmill_cant_gives_the_paper_45_minute_spin_up(self, table2):
        """The panel cant (0.19405 deg, fitted once) puts the solar delta-theta at 45 min on +122.6."""
        cant = sc.load(ARRS).spacecraft.surfaces.panel_cant
        assert math.degrees(cant) == pytest.approx(0.194, abs=0.001)
        got = table2["raw"]["solar"]["d_theta"][-1]
        print(f"\nsolar d_theta at 45 min: {got:+.3f} arcsec (paper +122.6, fitted)")
        assert got == pytest.approx(122.6, abs=0.05)  # the cant rounded to 5 digits: ~0.001 arcsec

    def test_drag_coefficient_gives_the_paper_aerodynamic_peak(self):
        """C (1.385, fitted; the torque goes with C rho) gives Fig. 8's 3.0e-6 ft-lb peak over one orbit."""
        peak = aerodynamic_peak(_scenario(), 95.0) / FT_LBF
        print(f"\naerodynamic peak over one orbit: {peak:.4e} ft-lb (paper 3.0e-6, fitted)")
        assert peak == pytest.approx(3.0e-6, rel=2e-3)

    def test_the_fits_move_one_open_parameter_of_the_built_in_arrs(self):
        """The fits (fit_panel_cant, fit_drag_coefficient) re-run the scenario with one open parameter
        of the built-in ARRS moved: it lands in the typed surfaces, the other one kept; a scenario
        with its own surface model has no such parameter to fit."""
        base = sc.load(ARRS)
        moved = _with_surfaces(base, panel_cant=0.01)
        assert moved.spacecraft.surfaces.panel_cant == 0.01
        assert moved.spacecraft.surfaces.drag_coefficient == base.spacecraft.surfaces.drag_coefficient
        own = base.with_overrides(spacecraft={**base.raw["spacecraft"], "surfaces": {
            "parts": [{"type": "disk", "radius": "0.5 m", "centre": [0, 0.1, 0], "normal": [0, 1, 0],
                       "optics": {"reflection_coefficient": 0.2}}]}})
        with pytest.raises(ValueError, match="built-in ARRS"):
            _with_surfaces(own, drag_coefficient=2.2)

    def test_eddy_current_spin_decay_fitted_by_the_time_of_day(self, table2):
        ours = table2["raw"]["eddy_current"]["d_theta"]
        paper = _paper("d_theta", "eddy_current")
        rms = np.sqrt(np.mean(((ours - paper) / paper) ** 2))
        print(f"\neddy d_theta: 45 min {ours[-1]:+.1f} (paper -3473.9), rms {rms:.2%} over 5..45 min")
        assert ours[-1] == pytest.approx(paper[-1], rel=0.01)  # achieved 0.4 %
        assert rms < 0.05  # achieved 2.6 % (the 5..15-min marks are the largest part)

    def test_gravity_gradient_fitted_by_the_tilt_azimuth(self, table2):
        """The tilt azimuth (225 deg of eight 45 deg apart) fits the gravity-gradient columns."""
        th, ph = table2["avg"]["gravity_gradient"]["d_theta"], table2["avg"]["gravity_gradient"]["d_phi"]
        print(f"\nGG spin-averaged d_theta {np.round(th, 2)}\n   d_phi {np.round(ph, 1)}")
        assert np.sqrt(np.mean((th - _paper("d_theta", "gravity_gradient")) ** 2)) < 1.5  # achieved 1.1
        assert ph[-1] == pytest.approx(33.0, rel=0.15)  # achieved +35.1 (+6 %)
        assert np.all(ph > 0)  # the paper's sign at every mark


class TestPredicted:
    """Numbers no unknown was chosen on (``predicted``): each checks the prediction."""

    def test_residual_magnetic_spin_decay(self, table2):
        got = table2["raw"]["residual_magnetic"]["d_theta"][-1]
        print(f"\nresidual magnetic d_theta at 45 min: {got:+.2f} arcsec (paper -42.6)")
        assert got == pytest.approx(-42.6, rel=0.02)  # achieved 0.6 %

    def test_residual_magnetic_precession_every_mark(self, table2):
        """The paper's delta-phi column (+2.8 .. +16.9 .. +0.6) in the paper's convention."""
        got = table2["raw"]["residual_magnetic"]["d_phi"]
        err = np.abs(got - _paper("d_phi", "residual_magnetic"))
        print(f"\nresidual magnetic d_phi {np.round(got, 2)}, max |ours - paper| {err.max():.2f} arcsec")
        assert err.max() < 1.5  # achieved 1.0 (at 45 min)

    def test_solar_spin_up_has_the_paper_t2_shape(self, table2):
        """Fitted at 45 min only: within 5 % of the paper at every 5-min mark from 15 min on."""
        got = table2["raw"]["solar"]["d_theta"]
        rel = (got - SOLAR_THETA) / SOLAR_THETA
        print(f"\nsolar d_theta {np.round(got, 2)}\n   relative to the paper {np.round(rel, 3)}")
        assert np.all(np.abs(rel[2:]) < 0.05)  # achieved 1.8 % at most (15 min)

    def test_solar_precession(self, table2):
        err = np.abs(table2["raw"]["solar"]["d_phi"] - _paper("d_phi", "solar"))
        assert err.max() < 2.5  # achieved 1.2 arcsec (the paper's column grows to +73.5)

    def test_aerodynamic_spin_change_is_below_an_arcsec(self, table2):
        got = table2["raw"]["aerodynamic"]["d_theta"]
        assert np.abs(got).max() < 1.0  # achieved 0.33; the paper's column stays within 0.7

    def test_every_delta_phi_sign_at_once(self, table2):
        """Paper convention: the spin-averaged delta-phi of the residual-magnetic, gravity-gradient,
        aerodynamic and solar columns and of the total has the paper's sign at every 5-min mark (the
        eddy column is the paper's sampling of a +-40 arcsec ripple); the native reading fails the
        residual-magnetic, aerodynamic and solar ones -- the convention is not a free relabelling."""
        for name in ("residual_magnetic", "gravity_gradient", "aerodynamic", "solar", "total"):
            paper = np.abs(_paper("d_phi", name)) if name == "total" else _paper("d_phi", name)  # -56.5 suspect
            ours = table2["avg"][name]["d_phi"]
            assert np.all(np.sign(ours) == np.sign(paper)), (name, ours)
        for name in ("residual_magnetic", "aerodynamic", "solar"):
            assert np.all(np.sign(-table2["avg"][name]["d_phi"]) != np.sign(_paper("d_phi", name)))

    def test_total_spin_decay(self, table2):
        got = table2["raw"]["total"]["d_theta"][-1]
        assert got == pytest.approx(-3394.4, rel=0.01)  # achieved 0.3 %

    def test_total_precession_apart_from_the_eddy_ripple(self, table2):
        """The total's delta-phi at 45 min: spin-averaged +136 against the paper's +114.7 (+19 %).  The
        paper's total carries its eddy column's sample of the coning ripple (-10.8; the column swings
        -22.4, +28.1, -10.8 at 35-45 min); without it, ours is within 15 % (achieved +8.5 %)."""
        total, eddy = table2["avg"]["total"]["d_phi"][-1], table2["avg"]["eddy_current"]["d_phi"][-1]
        paper = PAPER_TABLE2["d_phi"]["total"][-1] - PAPER_TABLE2["d_phi"]["eddy_current"][-1]
        print(f"\ntotal d_phi at 45 min: {total:+.1f} spin-averaged (paper +114.7); less the eddy "
              f"column: {total - eddy:+.1f} against {paper:+.1f}")
        assert abs(eddy) < 2.0  # the eddy column averages to nearly nothing
        assert total - eddy == pytest.approx(paper, rel=0.15)

    def test_additive_property(self, table2):
        d = table2["devs"]
        res = additive_residual(d["total"], [d[n] for n in SINGLES.values()])
        print(f"\nadditive residual over 45 min: {res} arcsec (paper 1.1 / 1.0 / 0.5)")
        assert res["d_theta"] < 0.3 and res["d_phi"] < 0.3  # achieved 0.17 / 0.24
        assert res["d_psi"] < 0.5  # achieved 0.33


class TestWindmill:
    """The panel cant in the surface model: its torque, the symmetry it breaks, the table's cache."""

    def test_ring_mean_spin_torque_is_the_closed_form(self):
        """A ring of panels canted by c, lit from 45 deg above its plane: averaged over the spin,
        ``T_axis = P A rho sin c [(1 - eps) cos c cos^2 e / 2 + 2 eps (cos^2 c sin^2 e + sin^2 c cos^2 e / 2)]``
        (A all panels' area, rho the centroid radius, e the sun's elevation; docs/table2.md)."""
        c, e, p = math.radians(0.2), math.radians(45.0), 4.788e-6
        ring = SurfaceModel((arrs_surface_model(panel_cant=c).parts[1],))
        az = np.linspace(0.0, 2.0 * math.pi, 360, endpoint=False)
        s = np.stack([np.cos(e) * np.cos(az), np.full_like(az, np.sin(e)), np.cos(e) * np.sin(az)], axis=1)
        mean = np.mean([solar_pressure_torque(v, p, ring) for v in s], axis=0)
        part = ring.parts[0]
        area, rho, eps = part.n * part.width * part.length, part.inner_radius + part.length / 2, 0.1
        expect = p * area * rho * math.sin(c) * ((1 - eps) * math.cos(c) * math.cos(e) ** 2 / 2
                                                   + 2 * eps * (math.cos(c) ** 2 * math.sin(e) ** 2
                                                                + math.sin(c) ** 2 * math.cos(e) ** 2 / 2))
        assert mean[1] == pytest.approx(expect, rel=1e-4)  # achieved 4e-6
        assert abs(mean[0]) < 1e-6 * expect and abs(mean[2]) < 1e-6 * expect

    def test_cant_breaks_the_mirror_not_the_rotation(self):
        frame = azimuth_frame((0, 1, 0), (1, 0, 0))
        assert model_symmetries(arrs_surface_model(), frame, 720) == (6, 0)
        assert model_symmetries(arrs_surface_model(panel_cant=math.radians(0.2)), frame, 720) == (6, None)
        flat = arrs_surface_model().parts[1].panel_corners(0)
        tw = arrs_surface_model(panel_cant=math.radians(0.2)).parts[1].panel_corners(0)
        n = np.cross(tw[1] - tw[0], tw[3] - tw[0])
        assert math.degrees(math.acos(n[1] / np.linalg.norm(n))) == pytest.approx(0.2, rel=1e-9)
        assert np.allclose(flat[0] + flat[3], tw[0] + tw[3])  # turned about the centre line

    def test_sphere_table_of_the_canted_scenario_model(self, table2):
        """The scenario's canted model: its own cache entry, and the table (built without the mirror)
        against the closed form, spin-axis torque included."""
        from spacecraft_sim.torques.pressure_cache import _sphere_key

        cant = sc.load(ARRS).spacecraft.surfaces.panel_cant
        m0, m1 = arrs_surface_model(), arrs_surface_model(panel_cant=cant)
        frame = azimuth_frame((0, 1, 0), (1, 0, 0))
        el, n = np.radians(np.arange(-90.0, 90.5, 0.5)), 720
        assert _sphere_key(m0, frame, el, n) != _sphere_key(m1, frame, el, n)
        table = SolarTorqueTable.sphere(m1)  # built by the fixture's runs (cached)
        rng = np.random.default_rng(3)
        s = rng.normal(size=(200, 3))
        s[:, 1] = np.abs(s[:, 1]) + 0.5  # the panel side, where the spin-up comes from
        s /= np.linalg.norm(s, axis=1, keepdims=True)
        exact = np.array([solar_pressure_torque(v, 4.788e-6, m1) for v in s])
        got = table.many(s, 4.788e-6)
        peak = np.abs(exact).max()
        assert np.abs(got - exact).max() < 2e-3 * peak
        # the spin-axis part the mirror-free table must not lose: the mean over a spin at 45 deg
        az = np.linspace(0.0, 2.0 * math.pi, 720, endpoint=False)
        ring = np.stack([np.cos(az), np.ones_like(az), np.sin(az)], axis=1) / math.sqrt(2.0)
        t_exact = np.mean([solar_pressure_torque(v, 4.788e-6, m1) for v in ring[::8]], axis=0)[1]
        assert np.mean(table.many(ring, 4.788e-6)[:, 1]) == pytest.approx(t_exact, rel=0.02)
        assert t_exact > 1e-8  # a spin-up of 1.6e-8 N m


def test_45_minute_spin_decay_with_the_tilted_dipole_field():
    """The cheap field: the eddy spin decay within 10 % of the paper's (IGRF is the fitted one)."""
    d_theta, _ = _end_deviation(45, "eddy_current", "dipole")
    assert d_theta == pytest.approx(PAPER_TABLE2["d_theta"]["eddy_current"][-1], rel=0.10)


def test_halving_the_step_changes_no_entry_by_more_than_a_tenth_of_an_arcsec():
    """Converged numerics: the integration step 0.1 s -> 0.05 s (every torque at every RK4 stage)."""
    minutes = 45 if FULL else 10
    for source in ("eddy_current", "residual_magnetic", "gravity_gradient"):
        a = _end_deviation(minutes, source, step="0.1 s")
        b = _end_deviation(minutes, source, step="0.05 s")
        assert abs(a[0] - b[0]) < 0.1 and abs(a[1] - b[1]) < 0.1, (source, a, b)
