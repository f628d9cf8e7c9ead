"""Swapping a node from the CLI: ``run --without NODE`` plus a replacement started by someone
else gives the same bag as the whole graph; ``graph --out DIR`` writes a launch script that runs
the same graph by hand; every node exits when the run ends."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import time

import pytest

from .conftest import cli, read_bag, recorded_states, short_scenario


def _values(bag):
    data = read_bag(bag)
    t, q, w = recorded_states(data)
    torques = {topic: [(ts, m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z) for ts, m in msgs]
               for topic, msgs in data.items() if topic.startswith("/torque/")}
    return t.tolist(), q.tolist(), w.tolist(), torques


def _read_until(stream, pattern, deadline):
    seen = []
    while time.monotonic() < deadline:
        line = stream.readline()
        if not line:
            break
        seen.append(line)
        m = re.search(pattern, line)
        if m:
            return m, seen
    raise AssertionError(f"no line matching {pattern!r} within the deadline; got:\n{''.join(seen)}")


@pytest.mark.ros
@pytest.mark.parametrize("layout", ["single", "multi"])
def test_run_without_a_torque_node_and_a_replacement_gives_the_same_bag(tmp_path, layout):
    path = short_scenario(tmp_path, "20 s")
    whole = cli("run", str(path), "--bag", str(tmp_path / "whole"), "--no-progress")
    assert whole.returncode == 0, whole.stdout + whole.stderr

    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    run = subprocess.Popen(
        [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(path), "--bag", str(tmp_path / "swapped"),
         "--layout", layout, "--no-progress", "--without", "torque_solar_pressure"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + 60
    joined, _ = _read_until(run.stderr, r"^export (.*)$", deadline)
    waiting, _ = _read_until(run.stderr, r"replacement of node 'torque_solar_pressure', e\.g\.: (.*)$", deadline)
    node_env = dict(env)
    for item in shlex.split(joined.group(1)):
        k, v = item.split("=", 1)
        node_env[k] = v
    command = shlex.split(waiting.group(1))
    assert command[:3] == ["spacecraft-sim", "node", "torque_solar_pressure"]
    replacement = subprocess.Popen([sys.executable, "-m", "spacecraft_sim_nodes.cli", *command[1:]],
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=node_env)
    try:
        out, err = run.communicate(timeout=240)
        node_out, _ = replacement.communicate(timeout=30)  # it exits by itself when the run ends
    finally:
        for p in (run, replacement):
            if p.poll() is None:
                p.kill()
    assert run.returncode == 0, out + err
    assert replacement.returncode == 0, node_out
    assert "/torque/solar_pressure     201  (from a node outside the run)" in out, out
    assert _values(tmp_path / "swapped") == _values(tmp_path / "whole")


def test_without_names_what_it_can_leave_out(tmp_path):
    path = short_scenario(tmp_path, "2 s")
    res = cli("run", str(path), "--no-bag", "--no-progress", "--without", "plant")
    assert res.returncode == 2
    assert ("error: --without plant: not a node this graph can run without (allowed: controller, environment"
            in res.stderr or "error: --without plant: not a node this graph can run without (allowed: environment"
            in res.stderr), res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.ros
def test_the_launch_script_of_graph_out_runs_the_same_graph(tmp_path):
    """``graph SCENARIO --out DIR --bag BAG`` writes every node's params file and a launch script;
    the script, started in a domain of our own, runs the graph to its end (every node exits by
    itself) and its bag holds the values of ``spacecraft-sim run``."""
    from spacecraft_sim_nodes import domain

    path = short_scenario(tmp_path, "10 s")
    whole = cli("run", str(path), "--bag", str(tmp_path / "whole"), "--no-progress")
    assert whole.returncode == 0, whole.stdout + whole.stderr
    res = cli("graph", str(path), "--out", str(tmp_path / "graph"), "--bag", str(tmp_path / "launched"))
    assert res.returncode == 0, res.stdout + res.stderr
    names = sorted(p.stem for p in (tmp_path / "graph").glob("*.yaml"))
    assert "plant" in names and "recorder" in names and "external_controller" in names
    lease = domain.acquire()
    try:
        env = dict(os.environ)
        for k in ("FASTDDS_BUILTIN_TRANSPORTS", "FASTRTPS_DEFAULT_PROFILES_FILE", "ROS_DOMAIN_ID"):
            env.pop(k, None)
        launched = subprocess.run(["bash", str(tmp_path / "graph" / "launch.sh"), str(lease.domain_id)],
                                  capture_output=True, text=True, timeout=240, env=env)
    finally:
        lease.release()
    assert launched.returncode == 0, launched.stdout + launched.stderr
    assert _values(tmp_path / "launched") == _values(tmp_path / "whole")
