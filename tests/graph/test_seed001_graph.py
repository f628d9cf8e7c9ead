"""Seed 001 as recorded graphs from the CLI: the electromagnet (rigid-body graph, Eq. (1) field) and
the tether (its own plant and tension controller), each bag holding every topic, equal to the plain
loop to the bit, and each report run from the bag."""

from __future__ import annotations

import os

import numpy as np
import pytest

from spacecraft_sim import scenario as sc
from spacecraft_sim.analysis import seed001
from spacecraft_sim.constants import DEG
from spacecraft_sim.simulate import simulate
from spacecraft_sim.tether_plant import simulate_tether
from tests.support.scenario_edit import run_beside

from .conftest import ROOT, cli, read_bag, recorded_states

ELECTROMAGNET = ROOT / "scenarios" / "electromagnet.yaml"
TETHER = ROOT / "scenarios" / "tether.yaml"


def _tether_arrays(data):
    state = data["/tether/state"]
    pos = np.array([m.position for _, m in state])
    vel = np.array([m.velocity for _, m in state])
    force = np.array([m.wrench.force.x for _, m in data["/control/tension"]])
    return np.array([ts for ts, _ in state]), pos, vel, force


@pytest.mark.ros
def test_electromagnet_graph_records_every_topic_and_reports(tmp_path):
    """Eight swings of Fig. 4's case: the windowed rigid-body graph with the residual magnetic torque."""
    from spacecraft_sim_nodes.graph import derived_topics, recorded_topics

    bag = tmp_path / "bag"
    res = cli("run", str(ELECTROMAGNET), "--bag", str(bag), "--duration", "1500", "--no-progress", timeout=120)
    assert res.returncode == 0, res.stderr + res.stdout
    assert "MISMATCH" not in res.stdout
    s = sc.load(ELECTROMAGNET).with_overrides(duration="1500.0 s")
    data = read_bag(bag)
    assert set(data) == set(recorded_topics(s)) | set(derived_topics(s))
    assert {"/torque/residual_magnetic", "/env/magnetic_field", "/plant/state"} <= set(data)
    ref = simulate(s)
    stamps, q, w = recorded_states(data)
    assert len(stamps) == len(ref.t) == 751
    assert np.array_equal(q, ref.q) and np.array_equal(w, ref.omega)
    out = cli("electromagnet-report", str(bag), "--plot-dir", str(tmp_path / "plots"), timeout=120)
    assert out.returncode == 0, out.stderr
    assert "2K(k)/pi" in out.stdout and "kgf m/rad" in out.stdout
    assert (tmp_path / "plots" / "bag-sin_psi.png").stat().st_size > 10_000
    r, _ = seed001.magnet_report_from_bag(bag)
    assert r.amplitude_ratio < 0.15  # measured: 9 %
    assert r.swing_ratio_max < 0.05  # measured: 1.6 %


@pytest.mark.ros
def test_tether_reel_out_graph_follows_the_law(tmp_path):
    """The whole reel-out (5500 one-second steps): three lock-stepped topics, N + 1 messages each,
    the plain loop's values to the bit, and the report's Eq. (7) and theta criteria from the bag."""
    bag = tmp_path / "bag"
    res = cli("run", str(TETHER), "--bag", str(bag), "--no-progress", timeout=120)
    assert res.returncode == 0, res.stderr + res.stdout
    assert res.stdout.count("5501 / 5501") == 3 and "MISMATCH" not in res.stdout
    data = read_bag(bag)
    assert set(data) == {"/clock", "/tether/state", "/control/tension"}
    for topic, msgs in data.items():
        assert [ts for ts, _ in msgs] == [k * 1_000_000_000 for k in range(5501)], topic
    _, pos, vel, force = _tether_arrays(data)
    ref = simulate_tether(sc.load(TETHER))
    assert np.array_equal(pos[:, 0], ref.length) and np.array_equal(pos[:, 1], ref.angle)
    assert np.array_equal(vel[:, 0], ref.length_rate) and np.array_equal(vel[:, 1], ref.angle_rate)
    assert np.array_equal(force, ref.tension)
    out = cli("tether-report", str(bag), timeout=120)
    assert out.returncode == 0, out.stderr
    assert "reel-out; the run: reel-out" in out.stdout and "stable" in out.stdout
    r, _ = seed001.tether_report_from_bag(bag)
    assert r.sigma_error < 1e-3  # measured: 6.4e-4
    assert r.theta_error < 0.05 * DEG  # measured: 0.021 deg


@pytest.mark.ros
def test_tether_external_controller_in_the_multi_layout(tmp_path):
    """--controller external, one process per node: our tension controller started by hand as the
    stranger's node (spacecraft-sim node controller_tether) gives the plain loop's values."""
    bag = tmp_path / "bag"
    domain = 171
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    res = run_beside(["run", str(TETHER), "--bag", str(bag), "--duration", "300", "--layout", "multi", "--controller",
                      "external", "--domain-id", str(domain), "--no-progress"],
                     ["node", "controller_tether", "--ros-args", "-p", f"scenario:={TETHER}"], env)
    out, err = res.stdout, res.stderr
    assert res.returncode == 0, out + err
    assert "/control/tension" in err  # the wait names the tether's command topic
    assert "(from a node outside the run)" in out
    data = read_bag(bag)
    assert {t: len(m) for t, m in data.items()} == {"/clock": 301, "/tether/state": 301, "/control/tension": 301}
    _, pos, _, force = _tether_arrays(data)
    ref = simulate_tether(sc.load(TETHER).with_overrides(duration="300 s"))
    assert np.array_equal(pos[:, 0], ref.length) and np.array_equal(force, ref.tension)
