"""A small recorded campaign (4 samples of a 60 s ARRS, the untorqued twin and the eddy current each a
graph run) on a real dask.distributed LocalCluster with two worker processes gives the same table as
``--engine local`` and as the plain loop, to the bit; killing a worker mid-campaign loses no finished
row and the run it held is redone elsewhere, and the killed worker's graph run does not linger."""

from __future__ import annotations

import functools
import logging
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from spacecraft_sim.campaign import loads
from spacecraft_sim.campaign.engine import run_campaign
from spacecraft_sim.campaign.plain import run_sample as plain_sample
from spacecraft_sim.campaign.quantities import quantity_names
from spacecraft_sim_nodes.campaign_engine import run_sample as graph_sample

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
SPEC = {
    "name": "dask-test",
    "base": str(ROOT / "scenarios" / "arrs.yaml"),
    "samples": 4,
    "seed": 2026,
    "overrides": {"duration": "60 s", "torques": {"eddy_current": {"model": "sphere", "k": "6.226e-6 ft-lb-s/G^2"}}},
    "parameters": {
        "time_of_day": {"path": "epoch", "mode": "add", "uniform": ["-12 h", "12 h"]},
        "spin_phase": {"path": "spacecraft.initial.spin_phase", "uniform": ["0 deg", "360 deg"]},
        "spin_sense": {"path": "spacecraft.initial.tilt_from_orbit_normal", "choice": ["7.5 deg", "172.5 deg"]},
    },
    "quantities": {"table2": {"times": [0.5, 1], "columns": ["eddy_current"]}},
}
RUN_TIMEOUT = 90.0  # s, one recorded 60 s run (~5 s here)
GRAPH = functools.partial(graph_sample, timeout=RUN_TIMEOUT)


@pytest.fixture(scope="module")
def spec():
    return loads(yaml.safe_dump(SPEC))


@pytest.fixture(scope="module")
def local_table(spec, tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    return run_campaign(spec, out, GRAPH, "graph", engine="local", workers=2, progress=False).frame()


def _cluster():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return cluster, Client(cluster, timeout="30s")


def _values(df, spec):
    return df[quantity_names(spec)].to_numpy()


def test_a_dask_local_cluster_gives_the_same_table_as_local_processes_and_the_plain_loop(spec, local_table, tmp_path):
    cluster, client = _cluster()
    try:
        assert len(client.scheduler_info()["workers"]) == 2
        df = run_campaign(spec, tmp_path / "dask", GRAPH, "graph", engine="dask", client=client,
                          progress=False).frame()
    finally:
        client.close()
        cluster.close()
    assert set(local_table["status"]) == {"ok"} and set(df["status"]) == {"ok"}, df["error"].tolist()
    assert len(set(df["worker"])) == 2  # both workers ran samples
    np.testing.assert_array_equal(_values(df, spec), _values(local_table, spec))
    assert abs(_values(df, spec)).max() > 0.1  # arcsec: the eddy current's spin decay after 60 s
    plain = np.array([[plain_sample(spec, i, "")[q] for q in quantity_names(spec)] for i in range(spec.samples)])
    np.testing.assert_array_equal(_values(local_table, spec), plain)


def test_killing_a_worker_mid_campaign_loses_no_row_and_redoes_its_run(spec, local_table, tmp_path):
    import psutil

    out = tmp_path / "dask-kill"
    cluster, client = _cluster()
    killed: dict[str, object] = {}
    rows_at_kill: list[str] = []

    def kill_a_busy_worker(row):
        if killed:
            return
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:  # the next sample starts on the worker that finished
            busy = {w: keys for w, keys in client.processing().items() if keys}
            if busy:
                break
            time.sleep(0.2)
        else:
            raise AssertionError("no dask worker was running a sample within 30 s of the first row")
        address, keys = next(iter(busy.items()))
        pids = client.run(os.getpid, workers=[address])
        killed.update(pid=pids[address], key=keys[0], sample=int(str(keys[0]).split("-s")[-1].split("-")[0]))
        rows_at_kill.extend((out / "results.csv").read_text().splitlines())
        os.kill(pids[address], signal.SIGKILL)

    try:
        df = run_campaign(spec, out, GRAPH, "graph", engine="dask", client=client, progress=False,
                          on_row=kill_a_busy_worker).frame()
    finally:
        client.close()
        cluster.close()
    assert killed, "no worker was killed"
    assert set(df["status"]) == {"ok"}, df["error"].tolist()
    np.testing.assert_array_equal(_values(df, spec), _values(local_table, spec))
    lines = (out / "results.csv").read_text().splitlines()
    assert lines[:len(rows_at_kill)] == rows_at_kill  # the finished rows are all still there, unchanged
    assert len(lines) == 1 + spec.samples  # and no sample has two rows
    redone = df.set_index("sample").loc[killed["sample"]]
    assert not str(redone["worker"]).endswith(f":{killed['pid']}")  # finished by another worker process
    # the killed worker's recorded run got SIGTERM (PR_SET_PDEATHSIG) and ended: none lingers
    deadline = time.monotonic() + 20.0
    while True:
        left = [p for p in psutil.process_iter(["cmdline"]) if str(out) in " ".join(p.info["cmdline"] or [])]
        if not left or time.monotonic() > deadline:
            break
        time.sleep(0.5)
    assert not left, f"graph runs of the killed worker still running after 20 s: {[p.pid for p in left]}"
