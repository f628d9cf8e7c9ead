"""The campaign engine (ROS-free): the table does not depend on the number of workers or their order;
failures are retried once then reported; an interrupted campaign resumes and keeps its finished rows;
the plain-loop runner gives the deviations of an independent twin pair, and the paper's spin decay."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from spacecraft_sim.analysis.deviations import PAPER_TABLE2, deviations
from spacecraft_sim.campaign import loads
from spacecraft_sim.campaign.engine import run_campaign
from spacecraft_sim.campaign.plain import run_sample
from spacecraft_sim.campaign.quantities import quantity_names
from spacecraft_sim.campaign.results import ResultTable, ResumeError
from spacecraft_sim.constants import ARCSEC

ROOT = Path(__file__).resolve().parents[2]
SPEC = {
    "name": "engine-test",
    "base": str(ROOT / "scenarios" / "arrs.yaml"),
    "samples": 6,
    "seed": 11,
    "overrides": {"duration": "60 s"},
    "parameters": {
        "spin_phase": {"path": "spacecraft.initial.spin_phase", "uniform": ["0 deg", "360 deg"]},
        "mx": {"path": "torques.residual_magnetic.moment[0]", "mode": "scale", "normal": [1.0, 0.05]},
    },
    "quantities": {"table2": {"times": [0.5, 1], "columns": ["eddy_current"]}},
}


def _spec(**changes):
    return loads(yaml.safe_dump({**SPEC, **changes}))


def closed_form(spec, index, workdir):
    """A stand-in for a run: quantities that are a known function of the sample's parameters."""
    v = spec.sample(index)
    return {n: math.sin(math.radians(v["spin_phase"])) * v["mx"] + k for k, n in enumerate(quantity_names(spec))}


def flaky(spec, index, workdir):
    """Fails on the first attempt of sample 1 (a marker file remembers it), always on sample 2."""
    if index == 2:
        raise ValueError("sample 2 cannot run")
    marker = Path(workdir) / f"tried-{index}"
    if index == 1 and not marker.exists():
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text("")
        raise RuntimeError("transient")
    return closed_form(spec, index, workdir)


def slow_after_two(spec, index, workdir):
    """Samples from 2 on take 20 s: an interrupt must not wait for them."""
    if index >= 2:
        import time

        time.sleep(20.0)
    return closed_form(spec, index, workdir)


QUANTS = ["eddy_current.d_theta.0.5min", "eddy_current.d_theta.1min"]


def _expected(spec):
    return np.array([[closed_form(spec, i, "")[q] for q in QUANTS] for i in range(spec.samples)])


@pytest.mark.parametrize("workers", [1, 2])
def test_the_table_is_the_same_with_one_or_two_workers(tmp_path, workers):
    spec = _spec()
    df = run_campaign(spec, tmp_path / "out", closed_form, "plain", workers=workers, progress=False).frame()
    assert list(df["sample"]) == list(range(6)) and set(df["status"]) == {"ok"}
    np.testing.assert_array_equal(df[QUANTS].to_numpy(), _expected(spec))
    np.testing.assert_array_equal(df["spin_phase"].to_numpy(), [spec.sample(i)["spin_phase"] for i in range(6)])
    pq = __import__("pandas").read_parquet(tmp_path / "out" / "results.parquet")
    np.testing.assert_array_equal(pq[QUANTS].to_numpy(), df[QUANTS].to_numpy())  # Parquet = CSV, to the bit


def test_a_failure_is_retried_once_then_reported_with_its_error(tmp_path):
    df = run_campaign(_spec(samples=4), tmp_path / "out", flaky, "plain", workers=2, progress=False).frame()
    by = df.set_index("sample")
    assert by.loc[1, "status"] == "ok" and by.loc[1, "attempts"] == 2  # transient: the retry succeeded
    assert by.loc[2, "status"] == "failed" and by.loc[2, "attempts"] == 2
    assert "ValueError: sample 2 cannot run" in by.loc[2, "error"]
    assert (by.loc[[0, 3], "attempts"] == 1).all()


class _Stop(KeyboardInterrupt):
    pass


def test_an_interrupted_campaign_resumes_and_keeps_its_finished_rows(tmp_path):
    spec = _spec()
    out = tmp_path / "out"
    rows = []

    def stop_after_two(row):
        rows.append(row)
        if len(rows) == 2:
            raise _Stop

    import time

    t0 = time.monotonic()
    with pytest.raises(_Stop):
        run_campaign(spec, out, slow_after_two, "plain", workers=1, progress=False, on_row=stop_after_two)
    assert time.monotonic() - t0 < 15.0  # the queued samples were dropped, the running one ended
    first = ResultTable(out, spec, "plain").frame()
    assert len(first) == 2
    # a kill in the middle of writing a row leaves half a line: it is dropped on resume
    with (out / "results.csv").open("a") as f:
        f.write("5,ok,1,plain,local,host:1,0.1,,3.0")
    df = run_campaign(spec, out, closed_form, "plain", workers=2, progress=False).frame()
    assert list(df["sample"]) == list(range(6))
    np.testing.assert_array_equal(df[QUANTS].to_numpy(), _expected(spec))
    kept = df.set_index("sample").loc[first["sample"]]
    assert list(kept["worker"]) == list(first["worker"]) and list(kept["wall_s"]) == list(first["wall_s"])
    assert len((out / "results.csv").read_text().splitlines()) == 1 + 6  # no row written twice
    # another spec (or mode) is refused rather than mixed in; more samples extend the campaign
    with pytest.raises(ResumeError):
        run_campaign(_spec(seed=12), out, closed_form, "plain", progress=False)
    with pytest.raises(ResumeError):
        run_campaign(spec, out, closed_form, "graph", progress=False)
    more = run_campaign(dataclasses.replace(spec, samples=8), out, closed_form, "plain", workers=1,
                        progress=False).frame()
    assert list(more["sample"]) == list(range(8))
    np.testing.assert_array_equal(more[QUANTS].to_numpy()[:6], _expected(spec))


def test_the_plain_runner_gives_the_deviations_of_the_samples_twin_pair():
    """Sample 3's quantities against simulate() of its scenario with and without the eddy current."""
    from spacecraft_sim.simulate import simulate

    spec = _spec()
    q = run_sample(spec, 3, "")
    sc = spec.scenario(3)
    ref, run = simulate(sc, sources=[]), simulate(sc, sources=["eddy_current"])
    d = deviations(ref.t, run.q, ref.q)  # phi read in the paper's frame by default: -d_phi (in_convention)
    i = int(np.argmin(np.abs(ref.t - 60.0)))
    assert ref.t[i] == pytest.approx(60.0, abs=1e-12)
    # the same samples; only the time grid's last bit differs (t_k = k h against stamps t_ns * 1e-9)
    assert q["eddy_current.d_theta.1min"] == pytest.approx(d.d_theta[i] / ARCSEC, rel=1e-12)
    assert q["eddy_current.d_phi.1min"] == pytest.approx(-d.d_phi[i] / ARCSEC, rel=1e-12, abs=1e-12)
    assert abs(q["eddy_current.d_theta.1min"]) > 0.1  # a spin decay there is, 60 s in


def test_the_plain_runner_at_the_baseline_gives_the_papers_45_minute_spin_decay():
    """No parameters dispersed: the eddy-current and residual-magnetic d_theta at 45 min are the
    paper's Table 2 entries within 5 % / 20 % (as tests/physics/test_arrs_paper.py)."""
    spec = loads(yaml.safe_dump({**SPEC, "overrides": {}, "parameters": {}, "samples": 1,
                                 "quantities": {"table2": {"times": [45],
                                                           "columns": ["eddy_current", "residual_magnetic"]}}}))
    q = run_sample(spec, 0, "")
    assert q["eddy_current.d_theta.45min"] == pytest.approx(PAPER_TABLE2["d_theta"]["eddy_current"][-1], rel=0.05)
    assert q["residual_magnetic.d_theta.45min"] == pytest.approx(
        PAPER_TABLE2["d_theta"]["residual_magnetic"][-1], rel=0.20)
