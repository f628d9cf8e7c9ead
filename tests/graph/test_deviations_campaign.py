"""The deviation campaign from recorded runs, and one table entry recomputed independently."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import ARCSEC

from .conftest import cli, short_scenario


def _theta_series_independent(bag):
    """3-1-2 theta from a bag via the project's own MCAP reader and rclpy's deserializer (not rosbags)."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message

    from spacecraft_sim.bag import read_messages

    thetas = {}
    for _topic, _type, _t, data in read_messages(bag, topics=["/plant/state"]):
        m = deserialize_message(data, Odometry)
        o = m.pose.pose.orientation
        stamp = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
        thetas[stamp] = quat.euler312_from_quaternion([o.w, o.x, o.y, o.z])[2]
    stamps = sorted(thetas)
    return np.array(stamps), np.unwrap([thetas[s] for s in stamps])


@pytest.mark.ros
def test_campaign_report_matches_an_independent_decoding(tmp_path):
    # the ARRS scenario's own windowed exchange (60 s windows of 0.1 s RK4 steps, every step recorded)
    path = short_scenario(tmp_path, "5 min", plant__exchange="stages")
    out = tmp_path / "report"
    res = cli("deviations", str(path), "--out", str(out), "--jobs", "2", "--no-progress", timeout=600)
    assert res.returncode == 0, res.stderr + res.stdout
    report = (out / "report.md").read_text()
    assert "Table 2" in report and "Additive property" in report and "Prediction time" in report
    for angle in ("d_theta", "d_phi", "d_psi"):  # one figure per angle, one panel per torque and the total
        assert (out / "figures" / f"deviations_{angle}.png").stat().st_size > 10_000
        assert f"](figures/deviations_{angle}.png)" in report
    rows = list(csv.DictReader((out / "table2.csv").open()))
    assert [r["time_min"] for r in rows] == ["5"]
    reported = float(rows[0]["eddy_current_d_theta_arcsec"])
    s_ref, th_ref = _theta_series_independent(out / "bags" / "untorqued")
    s_run, th_run = _theta_series_independent(out / "bags" / "eddy_current")
    assert np.array_equal(s_ref, s_run) and s_ref[-1] == 300 * 10**9
    independent = (th_run[-1] - th_ref[-1]) / ARCSEC
    assert reported == pytest.approx(independent, abs=1e-6)
    assert reported < -10.0  # eddy currents decay the spin (the paper: -20.6 arcsec at 5 min)
    # Additive property over the run, from the report: well under the paper's 1.5 arcsec.
    block = report.split("## Additive property")[1].split("##")[0]
    residuals = [float(line.split("|")[2]) for line in block.splitlines() if line.startswith("| d_")]
    assert len(residuals) == 3 and max(residuals) < 1.5
