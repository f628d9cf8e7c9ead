"""Attitude determination in the node graph (issue 12): ``scenarios/arrs_mappers.yaml`` for 10 min.

The mapper nodes' transit events equal the plain loop's to the bit; the estimator node's recorded
estimate is within seed 000's 14 arcsec of the recorded truth after convergence; ``spacecraft-sim
estimate BAG`` reproduces the live node's estimates and prints the numbers computed here.
"""

from __future__ import annotations

import math
import re
import struct

import numpy as np
import pytest
import yaml

from spacecraft_sim import scenario as sc
from spacecraft_sim.determination.bag import estimate_bag, summarize
from spacecraft_sim.determination.stream import covariance_from_odometry
from spacecraft_sim.simulate import simulate

from .conftest import ROOT, cli, read_bag

ARCSEC = math.pi / (180.0 * 3600.0)
MAPPERS = ROOT / "scenarios" / "arrs_mappers.yaml"
TRANSIT = struct.Struct("<dIIf")


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("determination")
    d = yaml.safe_load(MAPPERS.read_text())
    d["duration"] = "10 min"
    path = tmp / "arrs_mappers.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    bag = tmp / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    return sc.load(path), bag, read_bag(bag)


def _rows(msg):
    data = bytes(msg.data)
    return [TRANSIT.unpack_from(data, i * TRANSIT.size) for i in range(msg.width)]


@pytest.mark.ros
def test_recorded_transits_equal_the_plain_loop(recorded):
    scenario, _bag, data = recorded
    plain = simulate(scenario).transits
    window_ends = list(range(scenario.step_ns, scenario.end_ns + 1, scenario.step_ns))
    for mapper in ("star_mapper", "sun_mapper"):
        msgs = data[f"/sensors/{mapper}"]
        events = [(ts, _rows(m)) for ts, m in msgs]
        marks = [ts for ts, rows in events if not rows]
        transits = [(ts, rows) for ts, rows in events if rows]
        assert marks == window_ends  # one end mark per window, at its end
        assert all(len(rows) == 1 for _, rows in transits)  # one message per transit
        assert all(ts == max(0, round(rows[0][0] * 1e9)) for ts, rows in transits)  # stamp = transit time
        got = sorted(tuple(rows[0]) for _, rows in transits)
        # the plain loop's rows, through the message's float32 magnitude
        want = sorted((t, s, i, float(np.float32(m))) for t, s, i, m in plain[mapper])
        assert got == want
    # 10 min of ARRS: ~20 star transits a minute (the run starts in the Earth's shadow: no sun transits)
    assert len(plain["star_mapper"]) > 150


def _estimates(data):
    out = []
    for ts, m in data["/estimator/attitude"]:
        o, w = m.pose.pose.orientation, m.twist.twist.angular
        q = np.array([o.w, o.x, o.y, o.z])
        out.append((ts, q, np.array([w.x, w.y, w.z]),
                    covariance_from_odometry(q, np.asarray(m.pose.covariance), np.asarray(m.twist.covariance))))
    return out


def _truth(data):
    out = {}
    for ts, m in data["/plant/state"]:
        o, w = m.pose.pose.orientation, m.twist.twist.angular
        out[ts] = (np.array([o.w, o.x, o.y, o.z]), np.array([w.x, w.y, w.z]))
    return out


@pytest.mark.ros
def test_estimator_within_14_arcsec_of_the_recorded_truth(recorded):
    scenario, _bag, data = recorded
    est = _estimates(data)[:-1]  # the last is the end-of-run estimate
    truth = _truth(data)
    stamps = np.array([e[0] for e in est])
    s = summarize(stamps, np.array([e[1] for e in est]), np.array([e[2] for e in est]), np.array([e[3] for e in est]),
                  np.array([truth[t][0] for t in stamps]), np.array([truth[t][1] for t in stamps]))
    # started 0.1 deg off (1 sigma): the filter's 3 sigma is below 14 arcsec from ~220 s on (achieved 218 s)
    assert s.converged_s < 300.0 and s.n_converged > 80
    assert s.max_3sigma < 14.0 * ARCSEC
    assert s.max_error < 14.0 * ARCSEC  # achieved 7.3 arcsec
    # the end-of-run estimate is stamped at the end, within 14 arcsec too
    t_end, q_end, w_end, _cov = _estimates(data)[-1]
    assert t_end == scenario.end_ns
    from spacecraft_sim.determination.run import error_state

    err = error_state(q_end[None], w_end[None], truth[t_end][0][None], truth[t_end][1][None])[0]
    assert np.max(np.abs(err[:3])) < 14.0 * ARCSEC


@pytest.mark.ros
def test_estimate_bag_gives_the_live_numbers(recorded):
    _scenario, bag, data = recorded
    red = estimate_bag(bag)
    live = _estimates(data)
    assert len(red.outputs) == len(live)
    def key(r):
        return r[0], tuple(r[1])

    mine = sorted(((o.stamp_ns, o.q, o.omega) for o in red.outputs), key=key)
    for (t1, q1, w1), (t2, q2, w2, _c) in zip(mine, sorted(live, key=key), strict=True):
        assert t1 == t2 and np.array_equal(q1, q2) and np.array_equal(w1, w2)  # the same filter, to the bit
    n, correct, wrong, _unused = red.identification()
    assert wrong == 0 and correct / n >= 0.99
    res = cli("estimate", str(bag))
    assert res.returncode == 0, res.stdout + res.stderr
    s = red.summary()
    text = res.stdout
    assert f"identified {correct} of {n}" in text
    m = re.search(r"this reduction: .*\n  attitude error after convergence: max ([0-9.]+) arcsec.*3 sigma max ([0-9.]+)"
                  r" arcsec\n  NEES mean ([0-9.]+)", text)
    assert m is not None, text
    assert float(m.group(1)) == pytest.approx(s.max_error / ARCSEC, abs=0.006)
    assert float(m.group(2)) == pytest.approx(s.max_3sigma / ARCSEC, abs=0.006)
    assert float(m.group(3)) == pytest.approx(s.nees_mean, abs=0.006)
    assert "recorded estimates equal this reduction's, to the bit" in text


@pytest.mark.ros
def test_multi_layout_gives_the_same_transits_and_estimates(tmp_path):
    """One process per node (the estimator slow to start, the plant waiting for it; the last
    messages acknowledged before a node exits): the same transits as the plain loop, and estimates
    equal to the bag's reduction, to the bit."""
    d = yaml.safe_load(MAPPERS.read_text())
    d["duration"] = "4 min"
    path = tmp_path / "arrs_mappers.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--layout", "multi", "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    data = read_bag(bag)
    plain = simulate(sc.load(path)).transits["star_mapper"]
    got = sorted(tuple(r) for _, m in data["/sensors/star_mapper"] for r in _rows(m))
    assert got == sorted((t, s, i, float(np.float32(m))) for t, s, i, m in plain) and len(got) > 60
    red = estimate_bag(bag)
    assert red.recorded_difference() == 0.0 and len(red.recorded) == len(red.outputs) > 60
