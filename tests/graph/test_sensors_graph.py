"""Sensor nodes in the graph: each reading equals the sensor model on the recorded truth."""

from __future__ import annotations

import struct
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from spacecraft_sim import quaternion as quat
from spacecraft_sim import scenario as sc
from spacecraft_sim.sensors.registry import build_sensor, sensor_params

from .conftest import cli, read_bag, short_scenario

SENSORS = {
    "magnetometer": {"rate": "10 Hz", "noise_std": "50 nT"},
    "star_mapper": {"rate": "10 Hz", "timing_noise_std": "1 ms"},
    "spinner_horizon": {"rate": "1 Hz", "noise_std": "0.05 deg"},
    "sun_sensor": {"rate": "2 Hz"},
}


def _v(v):
    return np.array([v.x, v.y, v.z])


@pytest.mark.ros
def test_sensor_topics_equal_the_models_on_the_recorded_truth(tmp_path):
    path = short_scenario(tmp_path, "40 s")
    d = yaml.safe_load(path.read_text())
    d["sensors"] = SENSORS
    path.write_text(yaml.safe_dump(d))
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--layout", "multi", "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    data = read_bag(bag)
    s = sc.load(path)
    assert len(data["/sensors/magnetometer"]) == 401 and len(data["/sensors/spinner_horizon"]) == 41
    assert len(data["/sensors/sun_sensor"]) == 81
    states = {ts: m for ts, m in data["/plant/state"]}
    orbit = {ts: m for ts, m in data["/env/orbit"]}
    field = {ts: m for ts, m in data["/env/magnetic_field"]}
    sun = {ts: m for ts, m in data["/env/sun_direction"]}

    def truth(ts):
        st = states[ts]
        o = st.pose.pose.orientation
        env = SimpleNamespace(r=_v(orbit[ts].pose.pose.position), v=_v(orbit[ts].twist.twist.linear),
                              b_eci=_v(field[ts].magnetic_field), sun_direction=_v(sun[ts].vector))
        return np.array([o.w, o.x, o.y, o.z]), _v(st.twist.twist.angular), env

    for name in SENSORS:
        model = build_sensor(name, sensor_params(name, s), s.seed, s.step)  # the same seeded stream
        prev = None
        for ts, msg in data[f"/sensors/{name}"]:
            q, w, env = truth(ts)
            reading = model.read(ts * 1e-9, q, w, env, prev)
            prev = (ts * 1e-9, q)
            if name == "magnetometer":
                assert np.array_equal(_v(msg.magnetic_field), reading.vector)
                # noise 50 nT on a ~30 uT field: the reading is the field in the body within 6 sigma
                assert np.linalg.norm(reading.vector - quat.rotate_inverse(q, env.b_eci)) < 6 * 50e-9 * np.sqrt(3)
            elif name == "star_mapper":
                rows = [struct.unpack_from("<dIIf", bytes(msg.data), 20 * i) for i in range(msg.width)]
                assert [(r[0], r[1], r[2]) for r in rows] == [(t, sl, sid) for t, sl, sid, _m in reading.transits]
                assert all(ts * 1e-9 - 0.1 - 0.01 <= r[0] <= ts * 1e-9 + 0.01 for r in rows)
            elif name == "spinner_horizon":
                assert np.array_equal(_v(msg.vector)[:2], reading.angles)
            else:
                assert np.array_equal(_v(msg.vector), reading.vector)
    transits = sum(m.width for _, m in data["/sensors/star_mapper"])
    assert transits > 10  # bright stars cross the slits every spin turn (3 rpm)
