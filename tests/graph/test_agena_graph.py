"""Seed 002's Agena as a recorded graph (kind: agena): the CMG plant, the torque, sensor and
compensation-controller nodes, each run short (a few orbits at a 10 s step, < 60 s).

The graph equals the plain loop (spacecraft_sim.agena.simulate.simulate_agena) to the bit on every
topic; undisturbed on a circular orbit it stays at rest; the recorded compensation run and its
uncompensated twin, read by agena-report, cut pitch as the library does; --controller external
closes with a hand-started controller.  The 30-orbit checks are on the plain loop
(tests/physics/test_agena_simulate.py)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from spacecraft_sim.agena.simulate import simulate_agena
from spacecraft_sim.analysis import agena as report
from spacecraft_sim.scenario import load
from tests.support.scenario_edit import run_beside, set_fields

from .conftest import ROOT, cli, read_bag

TYPICAL_500 = ROOT / "scenarios" / "agena_typical_500nmi.yaml"


def _scenario(tmp_path: Path, name: str = "agena.yaml", source: Path = TYPICAL_500, **changes) -> Path:
    d = yaml.safe_load(source.read_text())
    d["step"] = "10 s"
    set_fields(d, changes)
    p = tmp_path / name
    p.write_text(yaml.safe_dump(d))
    return p


def _arrays(data: dict) -> dict[str, np.ndarray]:
    def q(msgs):
        return np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                          m.pose.pose.orientation.z] for _, m in msgs])

    att, gim = data["/plant/orbit_attitude"], data["/plant/gimbals"]
    out = {
        "q": q(att), "q_eci": q(data["/plant/state"]),
        "omega": np.array([[m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z]
                           for _, m in att]),
        "sigma": np.array([m.position for _, m in gim]), "sigma_dot": np.array([m.velocity for _, m in gim]),
        "dipole": np.array([[m.vector.x, m.vector.y, m.vector.z] for _, m in data["/control/dipole"]]),
        "tau": np.array([m.effort for _, m in data["/control/gimbal_torque"]]),
    }
    for topic, msgs in data.items():
        if topic.startswith("/torque/"):
            out[topic] = np.array([[m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] for _, m in msgs])
    if "/sensors/horizon" in data:
        out["horizon"] = np.array([[m.vector.x, m.vector.y] for _, m in data["/sensors/horizon"]])
    if "/sensors/gimbals" in data:
        out["gimbals"] = np.array([m.position for _, m in data["/sensors/gimbals"]])
    if "/sensors/sun_yaw" in data:
        out["sun_yaw"] = np.array([[m.vector.z] for _, m in data["/sensors/sun_yaw"]])
    return out


def _assert_bit_equal(data: dict, run) -> None:
    a = _arrays(data)
    assert np.array_equal(a["q"], run.x[:, 0:4]) and np.array_equal(a["omega"], run.x[:, 4:7])
    assert np.array_equal(a["sigma"], run.x[:, 7:]) and np.array_equal(a["sigma_dot"], run.sigma_dot)
    assert np.array_equal(a["q_eci"], run.q_eci)
    assert np.array_equal(a["dipole"], run.dipole) and np.array_equal(a["tau"], run.tau)
    for src, torque in run.torques.items():
        assert np.array_equal(a[f"/torque/{src}"], torque), src
    for name, (_, ys) in run.samples.items():
        assert np.array_equal(a[name], ys), name


@pytest.mark.ros
def test_graph_equals_the_plain_loop_to_the_bit(tmp_path):
    """2.5 orbits of Table 2 at 500 nmi with the sun-sensor yaw on and the compensation identified
    after 0.3 orbits: every topic N + 1 times (the sensors on their sample steps), and every value
    -- states, gimbal angles and rates, eci attitude, torques, commands, noisy samples -- equal to
    the plain loop's."""
    path = _scenario(tmp_path, orbits=2.5, controller__data_start=0.3, controller__horizon_orbits=1,
                     sensors__sun_yaw={"noise_std": "0.05 deg", "interval": "300 s"})
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--no-progress", timeout=120)
    assert res.returncode == 0, res.stderr + res.stdout
    assert "MISMATCH" not in res.stdout
    s = load(path)
    data = read_bag(bag)
    n = s.steps + 1
    counts = {t: len(m) for t, m in data.items()}
    assert counts == {"/clock": n, "/plant/state": n, "/plant/orbit_attitude": n, "/plant/gimbals": n,
                      "/plant/wall_clock": n, "/control/dipole": n, "/control/gimbal_torque": n,
                      "/torque/aerodynamic": n, "/torque/solar_series": n, "/torque/residual_magnetic": n,
                      "/sensors/horizon": s.steps // 3 + 1, "/sensors/gimbals": s.steps // 3 + 1,
                      "/sensors/sun_yaw": s.steps // 30 + 1}
    run = simulate_agena(s)
    _assert_bit_equal(data, run)
    assert np.any(run.dipole[-1] != 0.0)  # the compensation was commanded within the run
    assert "identified at t =" in res.stderr and "a_x not observable" in res.stderr  # 500 nmi: thin air


@pytest.mark.ros
def test_undisturbed_circular_orbit_stays_at_rest(tmp_path):
    """No disturbance torque, e = 0, the Eq. (13) commands: 3 orbits in the graph stay on the orbit
    axes with the gimbals at null to < 1e-13 deg (achieved: 0, the plain loop 3e-15 deg over 30 orbits)."""
    path = _scenario(tmp_path, orbits=3, orbit__eccentricity=0.0, controller={"type": "none"},
                     torques={"aerodynamic": False, "solar_series": False, "residual_magnetic": False})
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--no-progress", timeout=120)
    assert res.returncode == 0, res.stderr + res.stdout
    h = report.read_agena_bag(bag)
    assert len(h.t) == load(path).steps + 1
    assert np.degrees(np.abs(h.angles())).max() < 1e-13


SHORT = dict(orbits=9, controller__data_start=3, controller__horizon_orbits=5)
"""The recorded comparison: 3 orbits for the start-up librations to settle, the data orbit, 5 more
(the prediction over those 5)."""


@pytest.fixture(scope="module")
def recorded_pair(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("agena_pair")
    bags = {}
    for kind in ("compensation", "none"):
        path = _scenario(tmp, f"{kind}.yaml", **SHORT, controller__type=kind)
        bags[kind] = tmp / f"bag_{kind}"
        res = cli("run", str(path), "--bag", str(bags[kind]), "--no-progress", timeout=120)
        assert res.returncode == 0, res.stderr + res.stdout
    return bags


@pytest.mark.ros
def test_recorded_compensation_cuts_pitch(recorded_pair, tmp_path):
    """agena-report of the recorded runs with and without compensation (500 nmi, orbits 3-6 from
    the data orbit's start): the pitch half peak-to-peak is cut by the paper's factor of two or more
    (achieved 2.87x, the shipped constrained criterion with the shaped switch-on,
    docs/agena_compensation.md), roll grows by no more than 10 % (0.950x: +5 %), yaw does not grow
    (1.048x); 30 orbits in the plain loop: tests/physics/test_agena_simulate.py.  The bag's numbers
    are the plain loop's to the bit."""
    after, before = report.read_agena_bag(recorded_pair["compensation"]), report.read_agena_bag(recorded_pair["none"])
    m_a, last = report.measures(after)
    m_b, _ = report.measures(before)
    assert last == 6
    cut = m_b["half_pp"][:3] / m_a["half_pp"][:3]
    print(f"\nrecorded 500 nmi, orbits 3-6: roll/pitch/yaw cut {cut[0]:.3f} {cut[1]:.3f} {cut[2]:.3f}")
    assert cut[1] >= 2.0  # the paper's "factor of two or more" in pitch
    assert cut[0] >= 1 / 1.1 and cut[2] >= 1.0
    s = after.scenario
    ref_a = report.history_of_run(simulate_agena(s), s)
    assert np.array_equal(report.measures(ref_a)[0]["half_pp"], m_a["half_pp"])
    out = cli("agena-report", str(recorded_pair["compensation"]), str(recorded_pair["none"]),
              "--plot-dir", str(tmp_path), timeout=120)
    assert out.returncode == 0, out.stderr
    assert f"pitch    {math.degrees(m_b['half_pp'][1]):8.3f} {math.degrees(m_a['half_pp'][1]):8.3f}" in out.stdout
    assert "every mode damped" in out.stdout and "real-time factor" in out.stdout
    assert (tmp_path / "bag_compensation-librations.png").stat().st_size > 20_000


@pytest.mark.ros
def test_external_controller_closes_the_loop(tmp_path):
    """--controller external: our compensation controller started by hand (spacecraft-sim node
    controller_agena, the stranger's node) in the run's domain gives the plain loop's values."""
    path = _scenario(tmp_path, orbits=1.5, controller__data_start=0.2, controller__horizon_orbits=1)
    bag = tmp_path / "bag"
    domain = 173
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    res = run_beside(["run", str(path), "--bag", str(bag), "--controller", "external", "--domain-id", str(domain),
                      "--no-progress"], ["node", "controller_agena", "--ros-args", "-p", f"scenario:={path}"], env)
    out, err = res.stdout, res.stderr
    assert res.returncode == 0, out + err
    assert "/control/gimbal_torque and /control/dipole" in err
    assert "(from a node outside the run)" in out
    s = load(path)
    data = read_bag(bag)
    assert len(data["/control/dipole"]) == s.steps + 1
    _assert_bit_equal(data, simulate_agena(s))
