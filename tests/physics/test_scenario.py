"""Scenario loading: the paper's units convert once to SI; each bad input gets one clear error."""

import copy
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from spacecraft_sim import quaternion as quat
from spacecraft_sim import scenario as sc
from spacecraft_sim import scenario_model as sm
from spacecraft_sim.constants import DEG, FT_LBF, GAUSS, RPM, SLUG_FT2
from spacecraft_sim.initial import initial_state

ROOT = Path(__file__).resolve().parents[2]
ARRS = ROOT / "scenarios" / "arrs.yaml"


def arrs_dict():
    return yaml.safe_load(ARRS.read_text())


def test_arrs_scenario_converts_the_papers_units():
    s = sc.load(ARRS)
    assert s.spacecraft.inertia[1, 1] == pytest.approx(65 * SLUG_FT2, rel=1e-12)
    assert s.torques["residual_magnetic"].moment[0] == pytest.approx(5.170856e-6 * FT_LBF / GAUSS, rel=1e-12)
    assert s.torques["eddy_current"].k == pytest.approx(6.226e-6 * FT_LBF / GAUSS**2, rel=1e-12)
    assert s.orbit.inclination == pytest.approx(97.38 * DEG)
    assert s.spacecraft.initial.spin_rate == pytest.approx(3 * RPM)
    assert s.steps == 45 and s.step_ns == 60_000_000_000  # 45 windows of 60 s
    assert s.integration_step_ns == 100_000_000 and s.steps * s.integration_substeps == 27000


def test_arrs_initial_attitude_has_the_papers_tilt_and_cone():
    s = sc.load(ARRS)
    q0, w0 = initial_state(s)
    from spacecraft_sim.orbit import elements_to_state

    r, v = elements_to_state(s.orbit.elements(), s.orbit.gravitational_parameter)
    n = np.cross(r, v) / np.linalg.norm(np.cross(r, v))
    spin_axis = quat.rotate(q0, [0, 1, 0])
    assert np.degrees(np.arccos(spin_axis @ n)) == pytest.approx(7.5, abs=1e-9)
    inertia = s.spacecraft.inertia
    h_body = inertia @ w0
    cone = np.degrees(np.arccos(h_body[1] / np.linalg.norm(h_body)))
    assert cone == pytest.approx(0.61, abs=1e-9)
    assert w0[1] == pytest.approx(3 * RPM)


def mutate(path, value):
    d = arrs_dict()
    node = d
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[k]
    if value is DELETE:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return d


DELETE = object()

# (field changed, new value, the field the error must name, a phrase it must contain)
REJECTED = [
    ("orbit.inclination", "97 kg", "orbit.inclination", "not convertible"),
    ("orbit.inclination", 97.38, "orbit.inclination", "has no unit"),
    ("orbit.eccentricity", 1.2, "orbit.eccentricity", "out of range"),
    ("orbit.altitude", "-100 km", "orbit.altitude", "out of range"),
    ("orbit.bogus", 1, "orbit.bogus", "unknown key"),
    ("orbit.inclination", DELETE, "orbit.inclination", "missing"),
    ("duration", "lots", "duration", "cannot read"),
    ("step", "2 h", "step", "larger than the duration"),
    ("integration_step", "0.07 s", "integration_step", "whole number"),
    ("spacecraft.inertia", {"value": [[1, 0, 0], [0, -2, 0], [0, 0, 1]], "unit": "kg*m^2"}, "spacecraft.inertia",
     "positive definite"),
    ("spacecraft.inertia", {"value": [[1, 0, 0], [0, 1, 0], [0, 0, 5]], "unit": "kg*m^2"}, "spacecraft.inertia",
     "triangle"),
    ("spacecraft.inertia", {"value": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]], "unit": "kg*m^2"}, "spacecraft.inertia",
     "symmetric"),
    ("torques.eddy_current.model", "cube", "torques.eddy_current.model", "not one of"),
    ("torques.warp_drive", {}, "torques.warp_drive", "unknown key"),
    ("epoch", "yesterday", "epoch", "ISO-8601"),
    ("epoch", "2031-01-01T00:00:00Z", "epoch", "IGRF-14"),
    ("environment.magnetic_field", "igrf99", "environment.magnetic_field", "not one of"),
    ("spacecraft.initial.spin_rate", "1e5 rpm", "spacecraft.initial.spin_rate", "out of range"),
    ("spacecraft.initial.spin_rate", "500 rpm", "spacecraft.initial.spin_rate", "integration step"),
    ("spacecraft.inertia", {"value": [[1e-6, 0, 0], [0, 1e-6, 0], [0, 0, 1e-6]], "unit": "kg*m^2"},
     "spacecraft.inertia", "out of range"),
    ("torques.residual_magnetic.moment", {"value": [1e9, 0, 0], "unit": "A*m^2"},
     "torques.residual_magnetic.moment", "out of range"),
    ("torques.residual_magnetic.moment", {"value": [1e7, 0, 0], "unit": "A*m^2"},
     "torques.residual_magnetic", "the integrator cannot follow"),
]


@pytest.mark.parametrize("field,value,named,phrase", REJECTED, ids=[f"{r[0]}={r[1]!r}"[:60] for r in REJECTED])
def test_bad_scenario_gets_one_clear_error(field, value, named, phrase):
    with pytest.raises(sc.ScenarioError) as info:
        sc.from_dict(mutate(field, value))
    assert info.value.path == named
    assert phrase in str(info.value)


def test_orbit_below_the_surface_is_rejected():
    d = arrs_dict()
    d["orbit"] = {"semi_major_axis": "7000 km", "eccentricity": 0.2, "inclination": "10 deg"}
    with pytest.raises(sc.ScenarioError, match="below Earth's surface") as info:
        sc.from_dict(d)
    assert info.value.path == "orbit.semi_major_axis"


def test_bad_yaml_names_the_line(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("name: x\norbit: [unclosed\n")
    with pytest.raises(sc.ScenarioError, match="line"):
        sc.load(p)


json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.floats(allow_nan=True) | st.text(max_size=12),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4),
    max_leaves=12,
)
paths = st.sampled_from(
    ["name", "epoch", "duration", "step", "integration_step", "seed", "orbit.altitude", "orbit.inclination",
     "orbit.eccentricity", "orbit.raan", "spacecraft.inertia", "spacecraft.initial.spin_rate",
     "spacecraft.initial.cone_angle", "torques.residual_magnetic.moment", "torques.eddy_current.k",
     "torques.eddy_current.model", "environment.shadow", "plant.input_timeout", "recorder", "torques", "orbit"]
)


@given(paths, json_values)
@example("recorder", {"[": None})  # a key that reads like a list index (found by hypothesis)
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_validator_never_crashes_on_generated_input(path, value):
    """Any value anywhere: either a valid scenario or a ScenarioError -- never another exception."""
    d = mutate(path, copy.deepcopy(value))
    try:
        sc.from_dict(d)
    except sc.ScenarioError as exc:
        assert exc.path == "" or exc.path.split(".")[0] in d or exc.path in ("step", "integration_step")


@pytest.mark.parametrize("key,path", [("~cylinder", "recorder.~cylinder"), ("~model", "recorder.~model"),
                                      ("[0]", "recorder.'[0]'"), ("a.b", "recorder.'a.b'"), ("", "recorder.''"),
                                      (" x", "recorder.' x'")])
def test_an_unknown_key_is_named_as_written(key, path):
    """A user's key is named in the error's field path as written, quoted where it would read as
    something else (a list index, a level below, nothing), and kept where it looks like the tags of
    the surfaces' tagged unions (written ``~name``, left out of the path)."""
    d = mutate("recorder", {key: 1})
    with pytest.raises(sc.ScenarioError) as info:
        sc.from_dict(d)
    assert info.value.path == path
    assert "unknown key" in info.value.message


def _readme_rows():
    """The rows of the README's "Bad scenarios" table: (field, value as written, error)."""
    text = (ROOT / "README.md").read_text()
    table = text[text.index("## Bad scenarios"):]
    rows = []
    for line in table.splitlines():
        m = re.match(r"^\| `([^`]+)` = (.*?) \| (.*) \|$", line)
        if m:
            rows.append(m.groups())
    return rows


def test_the_readme_table_is_what_the_validator_says():
    """Every row of the README's table is a row of REJECTED, with the exact error the validator
    gives today, and every row of REJECTED is in the README."""
    rows = _readme_rows()
    assert len(rows) == len(REJECTED)
    for (field, written, error), (r_field, r_value, _named, _phrase) in zip(rows, REJECTED, strict=True):
        assert (field, written) == (r_field, "deleted" if r_value is DELETE else repr(r_value))
        with pytest.raises(sc.ScenarioError) as info:
            sc.from_dict(mutate(r_field, r_value))
        assert str(info.value) == error


@pytest.mark.parametrize("written,ok", [("0.8 kg", False), ("3 s", False), ("0.8 m", True), ("80 cm", True)])
def test_a_surface_size_must_be_a_length(written, ok):
    """A surface model's sizes take a length unit (or none, in m): '0.8 kg' was once read as 0.8 m."""
    surfaces = {"parts": [{"type": "cylinder", "radius": written, "length": "1 m", "axis": [0, 1, 0]}]}
    data = mutate("spacecraft.surfaces", surfaces)
    if ok:
        s = sc.from_dict(data)
        assert s.spacecraft.surfaces.parts[0].radius == pytest.approx(0.8, rel=1e-12)
    else:
        with pytest.raises(sc.ScenarioError) as info:
            sc.from_dict(data)
        assert info.value.path == "spacecraft.surfaces.parts[0].radius"
        assert f"{written!r} is not convertible to m" in str(info.value)


def test_named_sections_keep_the_order_written():
    """torques and sensors list the names given, in the order given (the order their nodes start in)."""
    d = arrs_dict()
    d["torques"] = {"gravity_gradient": None, "eddy_current": {"k": "1e-6 ft-lb-s/G^2"}}
    d["sensors"] = {"gyro": {"rate": "1/60 Hz"}, "magnetometer": {"rate": "1/60 Hz"}}
    s = sc.from_dict(d)
    assert list(s.torques) == ["gravity_gradient", "eddy_current"]
    assert s.torques["gravity_gradient"] == sm.GravityGradient()  # a name given with no value: an empty section
    assert list(s.sensors) == ["gyro", "magnetometer"]
    assert s.model is not None and s.model.sensors.gyro.rate == pytest.approx(1 / 60)


def test_one_quantity_type_checks_the_dimension():
    """``Quantity["length"]`` (= Q("m")): any length unit converts to m; a mass, a time or a bare
    number (not zero) is refused with the README's wording."""
    from pydantic import TypeAdapter, ValidationError

    from spacecraft_sim.schema import Quantity, first_error

    length = TypeAdapter(Quantity["length"])
    assert length.validate_python("80 cm") == pytest.approx(0.8, rel=1e-15)
    assert length.validate_python("2.6 ft") == pytest.approx(2.6 * 0.3048, rel=1e-15)
    assert length.validate_python(0) == 0.0
    for bad, why in [("0.8 kg", "'0.8 kg' is not convertible to m"), ("3 s", "'3 s' is not convertible to m"),
                     (0.8, "0.8 has no unit; write it with one, e.g. '0.8 km'")]:
        with pytest.raises(ValidationError) as info:
            length.validate_python(bad)
        assert first_error(info.value).message == f"{why} (allowed: any value, in any unit convertible to m)"
