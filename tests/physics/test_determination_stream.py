"""The pieces that put the determination library in the node graph (issue 12), without ROS:
the mappers' transits at every integration step, the ordering of transit events for the EKF, the
covariance in the estimate's message, and the scenario's estimator section."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import AU
from spacecraft_sim.determination.run import reduce_transits
from spacecraft_sim.determination.stream import (
    TransitStream,
    build_filter,
    covariance_from_odometry,
    mapper_config,
    odometry_covariances,
)
from spacecraft_sim.determination.transits import MapperConfig, Observation
from spacecraft_sim.initial import initial_state
from spacecraft_sim.scenario import ScenarioError, load
from spacecraft_sim.sensors.mapper_steps import mapper_steps
from spacecraft_sim.sensors.registry import sensor_rng
from spacecraft_sim.simulate import simulate
from spacecraft_sim.window import rk4_window

ROOT = Path(__file__).resolve().parents[2]
MAPPERS = ROOT / "scenarios" / "arrs_mappers.yaml"


@pytest.fixture(scope="module")
def spin():
    """60 s of the ARRS spinner, torque-free (3 rpm, 0.61 deg cone) at 0.1 s, sunlit: the Sun 40 deg
    above the spin plane, the craft on the Sun's side of the Earth."""
    sc = load(MAPPERS)
    q0, w0 = initial_state(sc)
    inertia = np.asarray(sc.spacecraft.inertia, dtype=float)
    xs, _ = rk4_window(np.concatenate((q0, w0)), 0.1, np.zeros((600, 4, 3)), inertia, np.linalg.inv(inertia))
    spin_axis = quat.rotate(q0, [0.0, 1.0, 0.0])
    perp = np.cross(spin_axis, [0.0, 0.0, 1.0])
    perp /= np.linalg.norm(perp)
    sun = math.sin(math.radians(40.0)) * spin_axis + math.cos(math.radians(40.0)) * perp
    n = len(xs)
    r = np.tile(6.9e6 * sun, (n, 1))
    return sc, np.arange(n) * 0.1, xs[:, :4], r, np.tile(sun, (n, 1))


@pytest.mark.parametrize("mapper", ["star", "sun"])
def test_step_transits_equal_measure_on_every_interval(spin, mapper):
    """The screened search finds what ``measure`` finds on every 0.1 s interval, with the same
    random stream (the next draw after both is the same)."""
    sc, t, q, r, sun = spin
    cfg = mapper_config(sc)
    make = cfg.star_mapper if mapper == "star" else cfg.sun_mapper
    a, b = make(sensor_rng(0, "x")), make(sensor_rng(0, "x"))
    got = mapper_steps(a, t, q, r, sun)
    sun_pos = r + AU * sun
    want = []
    for i in range(len(t) - 1):
        if mapper == "star":
            want += [(h.time, h.slit_id, h.star_id, h.magnitude)
                     for h in b.measure(t[i], q[i], t[i + 1], q[i + 1], sun_pos[i + 1], r[i + 1])]
        else:
            want += [(h.time, h.slit_id, 0, -26.74)
                     for h in b.measure(t[i], q[i], t[i + 1], q[i + 1], sun_pos[i + 1], r[i + 1])]
    want.sort(key=lambda row: row[0])
    assert got == want
    # three spin turns: the Sun crosses both slits once a turn; ~24 star transits a minute
    if mapper == "sun":
        assert len(got) == 6
    else:
        assert len(got) > 20
    assert a.rng.standard_normal() == b.rng.standard_normal()


def test_scenario_mapper_settings_are_the_library_choice():
    """``scenarios/arrs_mappers.yaml`` writes the values ``MapperConfig`` chose (to the float)."""
    assert mapper_config(load(MAPPERS)) == MapperConfig()


@pytest.fixture(scope="module")
def three_minutes():
    sc = load(MAPPERS).with_overrides(duration="3 min")
    return sc, simulate(sc).transits


def _events(transits, window_ns, end_ns):
    """Each mapper's events as the node publishes them: its transits window by window, each window
    closed by its end mark."""
    out = {}
    for mapper, rows in transits.items():
        ev = []
        for w_end in range(window_ns, end_ns + 1, window_ns):
            ev += [("transit", row) for row in rows if w_end - window_ns <= row[0] * 1e9 < w_end
                   or (w_end == end_ns and row[0] * 1e9 >= end_ns) or (w_end == window_ns and row[0] < 0)]
            ev.append(("mark", w_end))
        out[mapper] = ev
    return out


def _run(sc, events, order):
    stream = TransitStream(build_filter(sc), ("star_mapper", "sun_mapper"), sc.end_ns)
    outs = []
    for mapper, (kind, value) in order(events):
        if kind == "transit":
            stream.transit(mapper, value)
        else:
            outs += stream.end_mark(mapper, value)
    return stream, outs


def test_transit_order_does_not_depend_on_how_the_mappers_interleave(three_minutes):
    """Sun mapper first, or star mapper first, or window by window: the same updates, equal to the
    library's own reduction of the time-sorted transits."""
    sc, transits = three_minutes
    events = _events(transits, sc.step_ns, sc.end_ns)

    def sun_first(ev):
        return [("sun_mapper", e) for e in ev["sun_mapper"]] + [("star_mapper", e) for e in ev["star_mapper"]]

    def star_first(ev):
        return [("star_mapper", e) for e in ev["star_mapper"]] + [("sun_mapper", e) for e in ev["sun_mapper"]]

    runs = [_run(sc, events, order) for order in (sun_first, star_first)]
    (_s1, o1), (_s2, o2) = runs
    assert len(o1) == len(o2) > 50
    for a, b in zip(o1, o2, strict=True):
        assert a.stamp_ns == b.stamp_ns and np.array_equal(a.q, b.q) and np.array_equal(a.covariance, b.covariance)
    # The library's reduction of the same transits sorted by time:
    rows = sorted([(r[0], "star", r[1], r[3]) for r in transits["star_mapper"]]
                  + [(r[0], "sun", r[1], float("nan")) for r in transits["sun_mapper"]], key=lambda x: x[:3])
    red = reduce_transits(build_filter(sc), [Observation(*x) for x in rows])
    used = [o for o in o1 if o.result is not None]
    assert len(used) == len(red.states)
    assert all(np.array_equal(o.q, x[:4]) for o, x in zip(used, red.states, strict=True))
    assert o1[-1].result is None and o1[-1].stamp_ns == sc.end_ns  # the end-of-run estimate


def test_odometry_covariance_turns_the_attitude_block_to_eci():
    """A body attitude covariance diag(a, b, c) of a craft turned 90 deg about z is diag(b, a, c)
    about the eci axes; the rate block stays in the body; the round trip restores both blocks."""
    q = quat.from_axis_angle([0.0, 0.0, 1.0], math.pi / 2)
    rng = np.random.default_rng(3)
    m = rng.standard_normal((6, 6))
    cov = m @ m.T
    cov[:3, :3] = np.diag([1.0, 2.0, 3.0])
    pose, twist = odometry_covariances(q, cov)
    assert np.allclose(pose[3:, 3:], np.diag([2.0, 1.0, 3.0]), atol=1e-15)
    assert np.array_equal(twist[3:, 3:], cov[3:, 3:]) and not pose[:3].any() and not twist[:3].any()
    back = covariance_from_odometry(q, pose.ravel(), twist.ravel())
    assert np.allclose(back[:3, :3], cov[:3, :3], atol=1e-15) and np.array_equal(back[3:, 3:], cov[3:, 3:])
    assert not back[:3, 3:].any()  # the cross terms do not fit the message


@pytest.mark.parametrize("change, field", [
    ({"plant": {"exchange": "held"}, "step": "0.1 s"}, "estimator"),
    ({"estimator": {"torques": "1+3"}}, "estimator.torques"),
    ({"estimator": {"torques": "1+2", "estimate": "residual_moment, drag"}}, "estimator.estimate"),
    ({"estimator": {"torques": "gravity_gradient", "estimate": "eddy_k"}}, "estimator.estimate"),
    ({"sensors": {"sun_mapper": {"rate": "1 /min"}}}, "sensors.star_mapper"),
])
def test_estimator_section_errors_name_the_field(change, field):
    with pytest.raises(ScenarioError) as exc:
        load(MAPPERS).with_overrides(**change)
    assert str(exc.value).startswith(field + ":"), str(exc.value)
