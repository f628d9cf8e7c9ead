"""Agena scenarios (kind: agena, seed 002 Tables 1-3): the paper's units converted once at load give
the library's transcription of the tables, and every bad field gets one error naming it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from spacecraft_sim.agena import AgenaPlant, table1_agena_a, table2_typical, table3_agena_b
from spacecraft_sim.scenario import ScenarioError, from_dict, load

ROOT = Path(__file__).resolve().parents[2]
TYPICAL = ROOT / "scenarios" / "agena_typical_300nmi.yaml"


@pytest.mark.parametrize("name, ref", [
    ("agena_a", table1_agena_a()), ("agena_typical_300nmi", table2_typical(300)),
    ("agena_typical_500nmi", table2_typical(500)), ("agena_b", table3_agena_b()),
])
def test_scenarios_hold_the_tables(name, ref):
    """The YAML (slug ft^2, ft lb s, ft lb/oersted, ft^3, nmi, 1e-5 ft lb) against
    spacecraft_sim.agena.parameters' own reading of the same table: to rounding."""
    c = load(ROOT / "scenarios" / f"{name}.yaml").craft
    assert np.allclose(c.inertia, ref.inertia, rtol=1e-14, atol=0)
    assert c.orbit.a == pytest.approx(ref.orbit.a, rel=1e-14) and c.orbit.e == ref.orbit.e
    assert c.orbit.inclination == pytest.approx(ref.orbit.inclination, rel=1e-14)
    assert np.allclose(c.magnetic_moment, ref.magnetic_moment, rtol=1e-14, atol=0)
    assert np.allclose(c.area_moment, ref.area_moment, rtol=1e-14, atol=0)
    n = ref.solar.cos.shape[1]
    for a, b in ((c.solar.c0, ref.solar.c0), (c.solar.cos[:, :n], ref.solar.cos), (c.solar.sin[:, :n], ref.solar.sin)):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-20)
    assert not np.any(c.solar.cos[:, n:]) and not np.any(c.solar.sin[:, n:])
    assert np.allclose(AgenaPlant(c).tau_nominal, AgenaPlant(ref).tau_nominal, rtol=1e-14, atol=0)
    assert [g.side for g in c.cmgs] == [g.side for g in ref.cmgs]


def test_table2_units_by_hand():
    """Two conversions checked by hand: 0.0004 ft lb/Oe = 5.4233 A m^2 (the paper's 5423 UPC) and
    7300 slug ft^2 = 7300 * 14.5939 * 0.3048^2 kg m^2."""
    c = load(TYPICAL).craft
    assert c.magnetic_moment[0] == pytest.approx(0.0004 * 4.4482216152605 * 0.3048 / 1e-4, rel=1e-12)
    assert c.inertia[0, 0] == pytest.approx(7300 * 14.593902937206 * 0.3048**2, rel=1e-10)
    assert c.orbit.a == pytest.approx(6378137.0 + 300 * 1852.0, rel=1e-12)


def _raw() -> dict:
    return yaml.safe_load(TYPICAL.read_text())


@pytest.mark.parametrize("change, path, words", [
    (lambda d: d["cmgs"][0].update(beta="95 deg"), "cmgs[0].beta", "out of range"),
    (lambda d: d["cmgs"][1].update(side="left"), "cmgs[1].side", "CMG1, CMG2"),
    (lambda d: d["cmgs"].pop(), "cmgs", "even number"),
    (lambda d: d["craft"].update(magnetic_moment={"value": [1, 2], "unit": "ft*lbf/oersted"}),
     "craft.magnetic_moment", "shape"),
    (lambda d: d["orbit"].update(orbit_rate="0.0011 rad/s"), "orbit", "exactly one of altitude and orbit_rate"),
    (lambda d: d["orbit"].update(altitude="2000 nmi"), "orbit.altitude", "out of range"),
    (lambda d: d["sensors"]["horizon"].update(interval="12 s"), "sensors.horizon.interval", "whole number of steps"),
    (lambda d: d["controller"].update(type="kalman"), "controller.type", "compensation, none, external"),
    (lambda d: d["controller"].update(data_start=40), "controller.data_start", "ends before the data orbit"),
    (lambda d: d["controller"].update(criterion="least_squares", shaping=4), "controller.shaping", "constrained"),
    (lambda d: d["controller"].update(criterion="minimax"), "controller.criterion", "least_squares, constrained"),
    (lambda d: d["craft"].update(products_of_inertia={"value": [9000, 0, 0], "unit": "slug*ft**2"}),
     "craft.products_of_inertia", "positive definite"),
    (lambda d: d.update(colour="red"), "colour", "unknown key"),
    (lambda d: d.pop("orbits"), "duration", "missing"),
    (lambda d: d["cmgs"][0].update(tau="1e-4 ft*lbf", tau_offset="1e-4 ft*lbf"), "cmgs[0].tau_offset", "not both"),
])
def test_one_clear_error_per_bad_field(change, path, words):
    d = _raw()
    change(d)
    with pytest.raises(ScenarioError) as err:
        from_dict(d)
    assert err.value.path == path and words in err.value.message


def test_duration_overrides_orbits_and_tau_offset_is_added_to_eq13():
    d = _raw()
    s = from_dict(d)
    assert s.duration == pytest.approx(38 * s.period, rel=1e-12)
    assert from_dict({**d, "duration": "600 s", "controller": {"type": "none"}}).steps == 120
    d["cmgs"][0]["tau_offset"] = "4.0e-4 ft*lbf"
    plant = AgenaPlant(from_dict(d).craft)
    w0, h = plant.omega0, plant.h[0]
    assert plant.tau_nominal[0] == pytest.approx(-w0 * h * math.sin(math.radians(30)) + 4e-4 * 1.3558179483314004,
                                                 rel=1e-12)
