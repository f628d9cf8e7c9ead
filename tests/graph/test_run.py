"""The whole graph, headless: the bag it records, and the same numbers as the plain loop."""

from __future__ import annotations

import numpy as np
import pytest

from spacecraft_sim import scenario as sc
from spacecraft_sim.simulate import simulate

from .conftest import cli, read_bag, recorded_states, short_scenario

EXPECTED_TOPICS = {
    "/clock", "/plant/state", "/env/orbit", "/env/magnetic_field", "/env/sun_direction",
    "/env/solar_pressure", "/env/air_velocity", "/env/dynamic_pressure",
    "/torque/residual_magnetic", "/torque/eddy_current", "/torque/gravity_gradient",
    "/torque/solar_pressure", "/torque/aerodynamic",
}


@pytest.mark.ros
@pytest.mark.parametrize("layout", ["single", "multi"])
def test_bag_holds_one_message_per_step_and_equals_the_plain_loop(tmp_path, layout):
    path = short_scenario(tmp_path, "20 s")
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--layout", layout, "--no-progress")
    assert res.returncode == 0, res.stderr + res.stdout
    assert "real-time factor" in res.stdout
    # Both ends counted: what the nodes sent is what the bag holds.
    assert "recorded / sent" in res.stdout and "MISMATCH" not in res.stdout
    assert res.stdout.count("201 / 201") == len(EXPECTED_TOPICS)
    data = read_bag(bag)
    assert set(data) == EXPECTED_TOPICS
    for topic, msgs in data.items():
        stamps = sorted(ts for ts, _ in msgs)
        assert stamps == [k * 100_000_000 for k in range(201)], topic  # one per step, t_0 .. t_200
    # The recorded trajectory is the plain loop's, to the bit: same functions, same inputs.
    ref = simulate(sc.load(path))
    stamps, q, w = recorded_states(data)
    assert np.allclose(stamps * 1e-9, ref.t, rtol=0, atol=1e-9)
    assert np.max(np.abs(q - ref.q)) == 0.0
    assert np.max(np.abs(w - ref.omega)) == 0.0
    for source in ref.torques:  # all five of seed 000's torques, each with one message per step
        tau = np.array([[m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]
                        for _, m in data[f"/torque/{source}"]])
        assert np.max(np.abs(tau - ref.torques[source])) == 0.0, source


@pytest.mark.ros
def test_untorqued_run_conserves_momentum_in_the_bag(tmp_path):
    """No torque source: the recorded attitude/rates keep H (inertial) to 1e-10 and energy to 1e-14
    (RK4 at 0.1 s over 120 s: measured 1.4e-11 and 2e-16, the plain loop's to the bit)."""
    import yaml

    path = short_scenario(tmp_path, "120 s")
    d = yaml.safe_load(path.read_text())
    d["torques"] = {}
    path.write_text(yaml.safe_dump(d))
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--no-progress")
    assert res.returncode == 0, res.stderr
    s = sc.load(path)
    inertia = s.spacecraft.inertia
    from spacecraft_sim import quaternion as quat

    _, q, w = recorded_states(read_bag(bag))
    h = np.array([quat.rotate(qi, inertia @ wi) for qi, wi in zip(q, w, strict=True)])
    e = 0.5 * np.einsum("ni,ij,nj->n", w, inertia, w)
    assert len(h) == 1201
    assert np.max(np.linalg.norm(h - h[0], axis=1)) / np.linalg.norm(h[0]) < 1e-10
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-14  # ~1 ulp achieved; rounding may walk to a few


@pytest.mark.ros
def test_bad_scenario_is_one_line_error_without_traceback(tmp_path):
    path = short_scenario(tmp_path, "20 s", orbit__eccentricity=1.5)
    res = cli("run", str(path), "--no-progress", cwd=str(tmp_path))
    assert res.returncode == 2
    assert "orbit.eccentricity" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "runs").exists()


@pytest.mark.ros
@pytest.mark.parametrize("exchange", ["held", "stages"])
def test_a_state_that_stops_being_finite_stops_the_run_naming_why(tmp_path, exchange):
    """A spin far too fast for the step: the scenario is refused before any node starts (exit 2,
    the field named); built past the validator in a script, the plant stops the run at once with
    one error instead of finishing with an all-NaN state."""
    import subprocess
    import sys

    import yaml

    path = short_scenario(tmp_path, "10 min", plant__exchange=exchange, step="0.1 s" if exchange == "held" else "60 s")
    d = yaml.safe_load(path.read_text())
    d["spacecraft"]["initial"]["spin_rate"] = "500 rpm"
    d["torques"] = {"gravity_gradient": {}}
    path.write_text(yaml.safe_dump(d))
    res = cli("run", str(path), "--bag", str(tmp_path / "bag"), "--no-progress")
    assert res.returncode == 2, res.stdout + res.stderr
    assert "spacecraft.initial.spin_rate: 500 rpm turns the body" in res.stderr, res.stderr
    assert not list((tmp_path / "bag").glob("*.mcap")) and "Traceback" not in res.stdout + res.stderr

    d["spacecraft"]["initial"]["spin_rate"] = "5 rpm"
    path.write_text(yaml.safe_dump(d))
    script = (
        "import dataclasses, math, sys\n"
        "from spacecraft_sim import scenario as sc\n"
        "from spacecraft_sim_nodes.runner import run\n"
        "s = sc.load(sys.argv[1])\n"
        # a spin the validator refuses (above), built past it: model_copy
        "initial = s.spacecraft.initial.model_copy(update={'spin_rate': 1e5 * 2 * math.pi / 60})\n"
        "craft = s.spacecraft.model_copy(update={'initial': initial})\n"
        "r = run(dataclasses.replace(s, spacecraft=craft), sys.argv[2], progress=False)\n"
        "print(r.summary())\n"
        "sys.exit(0 if r.ok else 1)\n"
    )
    res = subprocess.run([sys.executable, "-c", script, str(path), str(tmp_path / "bag2")], capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "plant: the attitude state stopped being finite at t = " in res.stdout, res.stdout
    assert "Traceback" not in res.stdout + res.stderr


@pytest.mark.ros
def test_the_multi_layout_leaves_no_work_folder(tmp_path):
    """The params files and logs of one process per node go with the run: nothing is left in the
    run's temporary directory (the domain leases are in /tmp whatever TMPDIR says, so that runs
    with different TMPDIRs still never share a domain)."""
    import os
    import subprocess
    import sys

    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = dict(os.environ, TMPDIR=str(tmp))
    env.pop("ROS_DOMAIN_ID", None)
    path = short_scenario(tmp_path, "2 s")
    res = subprocess.run([sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(path), "--layout", "multi",
                          "--no-bag", "--no-progress"], capture_output=True, text=True, timeout=300, env=env)
    assert res.returncode == 0, res.stdout + res.stderr
    assert sorted(p.name for p in tmp.iterdir()) == []


@pytest.mark.ros
@pytest.mark.parametrize("layout", ["single", "multi"])
def test_the_summary_shows_the_physics_the_bag_holds(tmp_path, layout):
    """The summary's spin rate, spin-axis angle from the orbit normal and largest torque per source
    are those of the recorded bag: its last /plant/state and the largest |torque| on each topic."""
    import math
    import re

    import numpy as np

    from spacecraft_sim import quaternion as quat
    from spacecraft_sim import scenario as sc
    from spacecraft_sim.orbit import elements_to_state

    from .conftest import read_bag, recorded_states

    path = short_scenario(tmp_path, "20 s")
    res = cli("run", str(path), "--bag", str(tmp_path / "bag"), "--layout", layout, "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    data = read_bag(tmp_path / "bag")
    _t, q, w = recorded_states(data)
    spin = float(re.search(r"spin rate:\s+(-?[0-9.]+) rpm about body \+y at t = 20\.0 s", res.stdout).group(1))
    assert spin == pytest.approx(w[-1, 1] * 60 / (2 * math.pi), abs=1e-4)
    s = sc.load(path)
    r, v = elements_to_state(s.orbit.elements(), s.orbit.gravitational_parameter)
    n = np.cross(r, v) / np.linalg.norm(np.cross(r, v))
    end, start = (float(x) for x in re.search(r"spin axis:\s+([0-9.]+) deg from the orbit normal \(([0-9.]+) deg",
                                               res.stdout).groups())
    assert end == pytest.approx(math.degrees(math.acos(quat.rotate(q[-1], [0, 1, 0]) @ n)), abs=1e-4)
    assert start == pytest.approx(7.5, abs=1e-4)  # the scenario's tilt from the orbit normal
    line = re.search(r"largest torque:\s+(.*)", res.stdout).group(1)
    shown = {m.group(1): float(m.group(2)) for m in re.finditer(r"(\w+) ([0-9.e+-]+) N m", line)}
    recorded = {topic.split("/")[2]: max(math.sqrt(m.wrench.torque.x ** 2 + m.wrench.torque.y ** 2
                                                   + m.wrench.torque.z ** 2) for _, m in msgs)
                for topic, msgs in data.items() if topic.startswith("/torque/")}
    assert set(shown) == set(recorded)
    for k in shown:
        assert shown[k] == pytest.approx(recorded[k], rel=5e-3)  # printed to 3 significant digits


@pytest.mark.ros
def test_the_bag_is_dated_at_the_scenarios_epoch(tmp_path):
    """Log times are UTC from the epoch (1975-03-21T12:31:00Z for ARRS), so a reader shows the run
    at its date; header stamps stay simulated seconds since the epoch, and log time minus the
    recorded offset gives them back."""
    import datetime as dt

    import yaml
    from rosbags.highlevel import AnyReader

    path = short_scenario(tmp_path, "5 s")
    epoch = yaml.safe_load(path.read_text())["epoch"]
    res = cli("run", str(path), "--bag", str(tmp_path / "bag"), "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    expected = dt.datetime.fromisoformat(epoch.replace("Z", "+00:00"))
    with AnyReader([tmp_path / "bag"]) as reader:
        first = dt.datetime.fromtimestamp(reader.start_time / 1e9, tz=dt.UTC)
        assert first == expected  # rosbags' start time
        for con, ts, raw in reader.messages(connections=[c for c in reader.connections if c.topic == "/plant/state"]):
            m = reader.deserialize(raw, con.msgtype)
            stamp = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
            assert ts - stamp == round(expected.timestamp()) * 1_000_000_000
    info = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["starting_time"]["nanoseconds_since_epoch"] == round(expected.timestamp()) * 1_000_000_000
