"""Physical ranges and integrability (fault 4 of the reliability issue): no accepted scenario makes
the plant's state stop being finite; the combinations that would are refused, the field named."""

from __future__ import annotations

import math
from datetime import timedelta
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from spacecraft_sim import scenario as sc
from spacecraft_sim import scenario_limits as limits
from spacecraft_sim.constants import R_EARTH
from spacecraft_sim.simulate import simulate
from tests.support.scenario_edit import set_fields

ROOT = Path(__file__).resolve().parents[2]
ARRS = ROOT / "scenarios" / "arrs.yaml"


def _arrs(**changes):
    """The ARRS scenario as data, per-step exchange of 0.1 s, 2 s long, with ``changes`` (dotted
    keys split on ``__``) applied."""
    d = yaml.safe_load(ARRS.read_text())
    d.update(duration="2 s", step="0.1 s")
    d.pop("integration_step", None)
    d["plant"] = {"exchange": "held"}
    set_fields(d, changes)
    return d


def test_the_turn_per_step_limit_is_where_the_message_says():
    """0.5 rad a step: with a 0.1 s step, 5 rad/s passes and 5.01 rad/s is refused, naming the spin
    rate, the turn per step in degrees and how much to shorten the step."""
    sc.from_dict(_arrs(spacecraft__initial__spin_rate="5.0 rad/s"))
    with pytest.raises(sc.ScenarioError) as err:
        sc.from_dict(_arrs(spacecraft__initial__spin_rate="5.01 rad/s"))
    assert err.value.path == "spacecraft.initial.spin_rate"
    assert f"{math.degrees(0.501):.3g} deg in one 0.1 s integration step" in str(err.value)
    assert "make the step 2 times shorter" in str(err.value)


def test_the_kick_limit_bounds_a_dipole_on_a_light_body():
    """The residual dipole's torque bound is |m| B_max (R/r)^3 with B_max = 7e-5 T at the surface; a
    body of 1 kg m^2 at 500 km with a 0.1 s step takes |m| B / I h^2 <= 0.01 rad."""
    r = R_EARTH + 500e3
    b = 7.0e-5 * (R_EARTH / r) ** 3
    limit_moment = 0.01 / (0.1**2) / b  # A m^2 with I = 1 kg m^2, every other torque off
    base = dict(spacecraft__inertia={"value": [[1, 0, 0], [0, 1.5, 0], [0, 0, 1]], "unit": "kg*m^2"},
                spacecraft__initial__spin_rate="1 rpm", orbit__altitude="500 km")
    ok = _arrs(**base, torques={"residual_magnetic": {"moment": {"value": [0.98 * limit_moment, 0, 0],
                                                                   "unit": "A*m^2"}}})
    sc.from_dict(ok)
    bad = _arrs(**base, torques={"residual_magnetic": {"moment": {"value": [1.02 * limit_moment, 0, 0],
                                                                    "unit": "A*m^2"}}})
    with pytest.raises(sc.ScenarioError) as err:
        sc.from_dict(bad)
    assert err.value.path == "torques.residual_magnetic" and "smallest principal moment is 1 kg m^2" in str(err.value)


@pytest.mark.parametrize("dotted,value,field", [
    ("spacecraft__initial__spin_rate", "1e5 rpm", "spacecraft.initial.spin_rate"),
    ("spacecraft__inertia", {"value": [[1e-9, 0, 0], [0, 1e-9, 0], [0, 0, 1e-9]], "unit": "kg*m^2"},
     "spacecraft.inertia"),
    ("orbit__altitude", "1e12 m", "orbit.altitude"),
    ("torques__residual_magnetic__moment", {"value": [1e20, 0, 0], "unit": "A*m^2"},
     "torques.residual_magnetic.moment"),
    ("torques__eddy_current__k", "1e30 N*m*s/T**2", "torques.eddy_current.k"),
    ("plant__input_timeout", "1e9 s", "plant.input_timeout"),
    ("sensors", {"magnetometer": {"rate": "1e12 Hz"}}, "sensors.magnetometer.rate"),
])
def test_each_quantity_has_a_physical_range(dotted, value, field):
    with pytest.raises(sc.ScenarioError) as err:
        sc.from_dict(_arrs(**{dotted: value}))
    assert err.value.path == field and "out of range" in str(err.value), str(err.value)


MAGNITUDES = st.one_of(
    st.floats(min_value=-30, max_value=30).map(lambda e: 10.0**e),
    st.sampled_from([0.0, 1e-300, 1e300, 5e-324]),
)


@settings(max_examples=60, deadline=timedelta(seconds=20), suppress_health_check=[HealthCheck.too_slow])
@given(spin=MAGNITUDES, sign=st.sampled_from([1.0, -1.0]), inertia=MAGNITUDES, moment=MAGNITUDES,
       eddy=MAGNITUDES, altitude=MAGNITUDES, step=MAGNITUDES)
@example(spin=1e3, sign=1.0, inertia=1.0, moment=1.0, eddy=1e-6, altitude=5e5, step=0.1)  # 1e3 rad/s
@example(spin=0.3, sign=1.0, inertia=1e-4, moment=1e8, eddy=1e-6, altitude=8e4, step=0.1)  # light, strong
@example(spin=0.3, sign=1.0, inertia=1e-4, moment=1e-6, eddy=1e-6, altitude=1e5, step=0.1)  # light, low: air
def test_no_accepted_scenario_produces_a_non_finite_state(spin, sign, inertia, moment, eddy, altitude, step):
    """Huge and tiny values of the quantities that drive the dynamics: each scenario is either
    refused with one ScenarioError (one line, a field named) or its first 20 steps of the plain
    loop (every torque of ARRS) stay finite."""
    d = _arrs(
        spacecraft__initial__spin_rate=f"{sign * spin!r} rad/s",
        spacecraft__inertia={"value": [[inertia, 0, 0], [0, 1.2 * inertia, 0], [0, 0, inertia]], "unit": "kg*m^2"},
        torques__residual_magnetic__moment={"value": [moment, 0, 0], "unit": "A*m^2"},
        torques__eddy_current__k=f"{eddy!r} N*m*s/T**2",
        orbit__altitude=f"{altitude!r} m",
        step=f"{step!r} s",
        duration=f"{20 * step!r} s",
    )
    try:
        s = sc.from_dict(d)
    except sc.ScenarioError as exc:
        assert exc.path and "\n" not in str(exc), str(exc)
        return
    with np.errstate(over="raise", invalid="raise"):
        traj = simulate(s)
    assert np.all(np.isfinite(traj.q)) and np.all(np.isfinite(traj.omega))
    assert np.allclose(np.linalg.norm(traj.q, axis=1), 1.0, atol=1e-6)


def test_the_shipped_scenarios_are_well_inside_the_limits():
    """Every shipped scenario passes with at least a factor 2 to spare on each limit."""
    for path in sorted((ROOT / "scenarios").glob("*.yaml")):
        raw = yaml.safe_load(path.read_text())
        if "spacecraft" not in raw:  # the tether scenarios: no rigid body
            continue
        s = sc.load(path)
        h = s.step / s.integration_substeps
        spin = s.spacecraft.initial.spin_rate if s.spacecraft.initial is not None else 0.0
        assert abs(spin) * h < limits.MAX_TURN_PER_STEP / 2, path.name
        d = s.model.to_plain()  # the plain tree the loader's limits read
        i_min = np.linalg.eigvalsh(s.spacecraft.inertia)[0]
        kick = sum(limits._largest_torques(d, spin).values()) / i_min * h * h
        assert kick < limits.MAX_KICK_PER_STEP / 2, path.name
