"""Campaign files: one error naming the field for each problem; reproducible sampling; the values
written into the scenario in its own units."""

from __future__ import annotations

import datetime as dt
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from spacecraft_sim.campaign import CampaignError, loads
from spacecraft_sim.constants import DEG

ROOT = Path(__file__).resolve().parents[2]
ARRS = ROOT / "scenarios" / "arrs.yaml"

BASE = {
    "name": "t",
    "base": str(ARRS),
    "samples": 8,
    "seed": 3,
    "overrides": {"duration": "60 s"},
    "parameters": {
        "time_of_day": {"path": "epoch", "mode": "add", "uniform": ["-12 h", "12 h"]},
        "spin_phase": {"path": "spacecraft.initial.spin_phase", "uniform": ["0 deg", "360 deg"]},
        "sense": {"path": "spacecraft.initial.tilt_from_orbit_normal", "choice": ["7.5 deg", "172.5 deg"]},
        "mx": {"path": "torques.residual_magnetic.moment[0]", "mode": "scale", "normal": [1.0, 0.05]},
        "seed": {"path": "seed", "integers": [0, 100]},
    },
    "quantities": {"table2": {"times": [1], "columns": ["eddy_current"]}},
}


def _spec(**changes):
    d = yaml.safe_load(yaml.safe_dump(BASE))
    for key, value in changes.items():
        node = d
        *head, last = key.split("/")
        for k in head:
            node = node[k]
        if value is None:
            del node[last]
        else:
            node[last] = value
    return loads(yaml.safe_dump(d))


BAD = [
    ({"samples": 0}, "samples", "not a whole number from 1"),
    ({"seed": -1}, "seed", "whole number >= 0"),
    ({"name": None}, "name", "missing"),
    ({"bogus": 1}, "bogus", "unknown key"),
    ({"base": "nowhere.yaml"}, "base", "cannot read"),
    ({"overrides": {"duration": "-5 s"}}, "overrides.duration", "out of range"),
    ({"parameters/spin_phase/path": "spacecraft.initial.spin_fase"}, "parameters.spin_phase", "invalid"),
    ({"parameters/spin_phase/uniform": ["10 deg", "1 deg"]}, "parameters.spin_phase.uniform", "low value"),
    ({"parameters/spin_phase/uniform": ["0 deg", "1 kg"]}, "parameters.spin_phase.uniform[1]", "not convertible"),
    ({"parameters/spin_phase/uniform": ["0 deg"]}, "parameters.spin_phase.uniform", "expected 2 values"),
    ({"parameters/spin_phase/normal": ["0 deg", "1 deg"]}, "parameters.spin_phase", "exactly one distribution"),
    ({"parameters/mx/normal": [1.0, -0.1]}, "parameters.mx.normal", "standard deviation"),
    ({"parameters/mx/mode": "times"}, "parameters.mx.mode", "not one of"),
    ({"parameters/mx/path": "torques.residual_magnetic.moment[7]"}, "parameters.mx.path", "outside"),
    ({"parameters/seed/integers": [0, 1.5]}, "parameters.seed.integers", "whole numbers"),
    ({"parameters/sense/choice": ["7.5 deg", "200 deg"]}, "parameters.sense", "out of range"),
    ({"parameters/sense/weights": [1]}, "parameters.sense.weights", "expected 2 weights"),
    ({"parameters/time_of_day/uniform": ["-1 m", "1 m"]}, "parameters.time_of_day", "time unit"),
    ({"quantities": {"table3": {}}}, "quantities.table3", "unknown kind"),
    ({"quantities/table2/times": [90]}, "quantities.table2.times", "within the run"),
    ({"quantities/table2/columns": ["warp"]}, "quantities.table2.columns", "expected a list of"),
    ({"quantities": {"control": {}}}, "quantities.control.kind", "controller"),
    ({"criteria": {"c": {"quantity": "nope", "max": 1}}}, "criteria.c.quantity", "not among the quantities"),
]


@pytest.mark.parametrize("changes,path,words", BAD, ids=[b[1] + ":" + b[2] for b in BAD])
def test_each_bad_spec_gets_one_error_naming_the_field(changes, path, words):
    with pytest.raises(CampaignError) as err:
        _spec(**changes)
    assert err.value.path == path, str(err.value)
    assert words in err.value.message, str(err.value)


def test_the_same_seed_gives_the_same_samples_in_any_order_and_another_seed_others():
    a, b, c = _spec(), _spec(), _spec(seed=4)
    forward = [a.sample(i) for i in range(a.samples)]
    backward = [b.sample(i) for i in reversed(range(b.samples))][::-1]
    assert forward == backward
    assert [c.sample(i) for i in range(c.samples)] != forward
    # more samples extend the campaign: the first ones stay what they were
    longer = _spec(samples=20)
    assert [longer.sample(i) for i in range(8)] == forward


def test_distributions_have_their_moments_and_bounds():
    """2000 samples: uniform within its bounds with mean (lo+hi)/2 and sigma (hi-lo)/sqrt(12), the normal's
    mean and sigma, the choice's frequencies and the integers' range -- each within 4 standard errors."""
    s = _spec(samples=2000)
    draws = [s.sample(i) for i in range(s.samples)]
    n = len(draws)
    phase = np.array([d["spin_phase"] for d in draws])
    assert phase.min() >= 0.0 and phase.max() < 360.0
    sd_u = 360.0 / math.sqrt(12.0)
    assert abs(phase.mean() - 180.0) < 4 * sd_u / math.sqrt(n)
    assert abs(phase.std(ddof=1) - sd_u) < 4 * sd_u / math.sqrt(2 * n) * 1.2
    mx = np.array([d["mx"] for d in draws])
    assert abs(mx.mean() - 1.0) < 4 * 0.05 / math.sqrt(n)
    assert abs(mx.std(ddof=1) - 0.05) < 4 * 0.05 / math.sqrt(2 * n)
    sense = np.array([d["sense"] for d in draws])
    assert set(sense) == {7.5, 172.5}
    assert abs((sense == 7.5).mean() - 0.5) < 4 * 0.5 / math.sqrt(n)
    seeds = np.array([d["seed"] for d in draws])
    assert seeds.min() == 0 and seeds.max() == 100 and seeds.dtype.kind == "i"
    w = _spec(samples=2000, **{"parameters/sense/weights": [3, 1]})
    frac = np.mean([w.sample(i)["sense"] == 7.5 for i in range(w.samples)])
    assert abs(frac - 0.75) < 4 * math.sqrt(0.75 * 0.25 / 2000)


def test_values_land_in_the_scenario_in_its_own_units():
    s = _spec()
    base = loads(yaml.safe_dump({**BASE, "parameters": {}}))
    base_sc = base.scenario(0)
    for i in range(3):
        v = s.sample(i)
        sc = s.scenario(i)
        e0 = dt.datetime.fromisoformat(base_sc.epoch.replace("Z", "+00:00"))
        e1 = dt.datetime.fromisoformat(sc.epoch.replace("Z", "+00:00"))
        assert (e1 - e0).total_seconds() == pytest.approx(v["time_of_day"] * 3600.0, abs=1e-5)
        ini = sc.spacecraft.initial
        assert ini.spin_phase == pytest.approx(v["spin_phase"] * DEG, rel=1e-14)
        assert ini.tilt_from_orbit_normal == pytest.approx(v["sense"] * DEG, rel=1e-14)
        m0 = base_sc.torques["residual_magnetic"].moment
        m1 = sc.torques["residual_magnetic"].moment
        assert m1[0] == pytest.approx(m0[0] * v["mx"], rel=1e-14)
        assert m1[1:] == pytest.approx(m0[1:], rel=1e-15)  # only the entry named
        assert sc.seed == v["seed"]
        assert sc.duration == 60.0  # the overrides apply to every sample
