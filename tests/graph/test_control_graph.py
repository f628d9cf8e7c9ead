"""The closed loop in the graph: our controller, and a stranger's (examples/) started by hand."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from spacecraft_sim import quaternion as quat
from spacecraft_sim import scenario as sc
from spacecraft_sim.simulate import simulate

from .conftest import ROOT, cli, read_bag

SPINNER = ROOT / "scenarios" / "spinner_magnetic_control.yaml"


def _scenario(tmp_path: Path, duration: str, **changes) -> Path:
    d = yaml.safe_load(SPINNER.read_text())
    d["duration"] = duration
    d.update(changes)
    p = tmp_path / "spinner.yaml"
    p.write_text(yaml.safe_dump(d))
    return p


def _spin_rates(bag):
    return np.array([m.twist.twist.angular.y for _, m in read_bag(bag)["/plant/state"]])


def _vectors(msgs, field):
    return np.array([[getattr(getattr(m, field), a) for a in "xyz"] for _, m in msgs])


@pytest.mark.ros
def test_our_controller_spins_the_craft_up_by_the_torque_available(tmp_path):
    """SPIN mode (10 % low): the spin rate rises, at most by the dipole limit's torque |m||B|/I_a;
    and the closed-loop graph is the closed-loop plain loop, to the bit (one plant step)."""
    path = _scenario(tmp_path, "1200 s")
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    data = read_bag(bag)
    w = np.array([m.twist.twist.angular.y for _, m in data["/plant/state"]])
    dipole = np.array([[m.vector.x, m.vector.y, m.vector.z] for _, m in data["/control/dipole"]])
    field = np.array([[m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z]
                      for _, m in data["/env/magnetic_field"]])
    assert len(dipole) == len(w) == 2401
    assert np.all(np.abs(dipole) <= 10.0 + 1e-12)
    gain = w[-1] - w[0]
    bound = np.sum(np.sqrt(3) * 10.0 * np.linalg.norm(field, axis=1)) * 0.5 / 8.0  # int |m||B| dt / I_a
    assert 0.05 * bound < gain <= bound

    ref = simulate(sc.load(path))
    q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                   m.pose.pose.orientation.z] for _, m in data["/plant/state"]])
    assert np.array_equal(q, ref.q)
    assert np.array_equal(w, ref.omega[:, 1])
    assert np.array_equal(dipole, ref.commands)
    assert np.array_equal(_vectors(data["/actuator/dipole"], "vector"), ref.dipoles)
    for source in ("magnetic_actuator", "gravity_gradient"):
        tau = np.array([[m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]
                        for _, m in data[f"/torque/{source}"]])
        assert np.array_equal(tau, ref.torques[source]), source

    report = cli("control-report", str(bag))  # 1200 s: not settled -- a warning, and the spin error in percent
    assert report.returncode == 0, report.stdout + report.stderr
    row = next(line for line in report.stdout.splitlines() if line.startswith(f"| {bag} |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[2] == "not settled" and "final spin error, %" in report.stdout
    nominal = sc.load(path).controller.nominal_spin_rate
    assert float(cells[6]) == pytest.approx(100 * (w[-1] / nominal - 1), abs=0.006)
    assert f"warning: {bag} did not settle" in report.stderr


def _joined(stream, deadline):
    """Read the runner's stderr up to the params-file line: (the environment to join, its path)."""
    import re
    import shlex
    import time

    env, params, seen = None, None, []
    while time.monotonic() < deadline and params is None:
        line = stream.readline()
        if not line:
            break
        seen.append(line)
        if line.startswith("export "):
            env = dict(item.split("=", 1) for item in shlex.split(line[len("export "):]))
        m = re.search(r"external controller's parameters .*--params-file (\S+)$", line)
        if m:
            params = m.group(1)
    assert env and params, "the runner did not print how to join:\n" + "".join(seen)
    return env, params


@pytest.mark.ros
def test_external_controller_closes_the_loop_and_repeats_exactly(tmp_path):
    """The example controller, started the documented way only: in the domain and with the params
    file the run prints (no scenario parsing, no domain chosen by hand); it closes the loop, two
    runs record the same values, and it exits by itself at the end of each run."""
    import time

    path = _scenario(tmp_path, "300 s")
    results = []
    for attempt in range(2):
        bag = tmp_path / f"bag{attempt}"
        env = dict(os.environ)
        env.pop("ROS_DOMAIN_ID", None)
        runner = subprocess.Popen(
            [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(path), "--bag", str(bag), "--controller",
             "external", "--no-progress"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        )
        joined, params = _joined(runner.stderr, time.monotonic() + 120)
        external = subprocess.Popen([sys.executable, str(ROOT / "examples" / "external_controller.py"), "--ros-args",
                                     "--params-file", params], env={**env, **joined},
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            out, err = runner.communicate(timeout=300)
            ext_out, _ = external.communicate(timeout=30)  # the end-of-run signal ends it
        finally:
            for p in (external, runner):
                if p.poll() is None:
                    p.kill()
        assert runner.returncode == 0, out + err
        assert external.returncode == 0, ext_out
        data = read_bag(bag)
        assert "/control/dipole" in data and len(data["/control/dipole"]) == 601
        results.append(data)
    w0, w1 = (np.array([[m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z]
                        for _, m in d["/plant/state"]]) for d in results)
    assert np.array_equal(w0, w1)  # the same recorded result twice
    assert w0[-1, 1] > w0[0, 1] + 1e-5  # the stranger's law spins the craft up toward 10 rpm
    q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                   m.pose.pose.orientation.z] for _, m in results[0]["/plant/state"]])
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert quat.rotate(q[-1], [0, 1, 0]) @ quat.rotate(q[0], [0, 1, 0]) > 0.9


@pytest.mark.ros
def test_missing_external_controller_is_named(tmp_path):
    path = _scenario(tmp_path, "60 s", plant={"input_timeout": "3 s"})
    res = cli("run", str(path), "--bag", str(tmp_path / "bag"), "--controller", "external", "--no-progress")
    assert res.returncode == 1
    assert "/control/dipole" in res.stdout and "controller" in res.stdout


@pytest.mark.ros
def test_acquisition_mode_is_the_same_in_the_graph_and_the_plain_loop(tmp_path):
    """Issue 18: the large-angle mode runs in the graph's controller node exactly as in the plain
    loop.  120 deg off the orbit normal (the suite's acquisition case: 1 s step, 30 A m^2), 1500 s:
    the recorded dipoles and states equal the plain loop's to the bit, and they are the acquisition
    mode's (the same run with ``controller.acquisition: false`` commands differently once the
    vector filter is confident) -- so the graph cannot be running the small-angle law alone."""
    from tests.physics.test_control_acquisition import _loop_case

    scenario = _loop_case(120.0, 1500.0 / 7159.0, suite=True)
    path = tmp_path / "acq.yaml"
    path.write_text(yaml.safe_dump(scenario.raw))
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    data = read_bag(bag)
    dipole = _vectors(data["/control/dipole"], "vector")
    q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                   m.pose.pose.orientation.z] for _, m in data["/plant/state"]])
    ref = simulate(sc.load(path))
    assert len(dipole) == 1501
    assert np.array_equal(dipole, ref.commands)
    assert np.array_equal(q, ref.q)

    raw = yaml.safe_load(path.read_text())
    raw["controller"]["acquisition"] = False
    off_path = tmp_path / "off.yaml"
    off_path.write_text(yaml.safe_dump(raw))
    off = simulate(sc.load(off_path))
    differs = np.flatnonzero(np.any(off.commands != ref.commands, axis=1))
    assert differs.size > 0 and differs[0] < 200  # the large-angle mode takes over at 95 s
