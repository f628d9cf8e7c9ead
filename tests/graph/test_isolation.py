"""Isolation and determinism: runs at once never see each other; machine load changes nothing."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml

from spacecraft_sim import scenario as sc
from spacecraft_sim.simulate import simulate

from .conftest import read_bag, short_scenario


def _popen(args, cwd):
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    return subprocess.Popen([sys.executable, "-m", "spacecraft_sim_nodes.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, cwd=str(cwd))


@pytest.mark.ros
def test_two_runs_at_once_do_not_see_each_other(tmp_path):
    a = short_scenario(tmp_path, "30 s")
    b_dir = tmp_path / "b"
    b_dir.mkdir()
    b = short_scenario(b_dir, "20 s")
    d = yaml.safe_load(b.read_text())
    d["torques"] = {"gravity_gradient": {}}
    b.write_text(yaml.safe_dump(d))
    pa = _popen(["run", str(a), "--bag", str(tmp_path / "bag_a"), "--layout", "multi", "--no-progress"], tmp_path)
    pb = _popen(["run", str(b), "--bag", str(tmp_path / "bag_b"), "--layout", "multi", "--no-progress"], tmp_path)
    out_a, err_a = pa.communicate(timeout=300)
    out_b, err_b = pb.communicate(timeout=300)
    assert pa.returncode == 0 and pb.returncode == 0, err_a + err_b
    dom_a = re.search(r"ROS domain (\d+)", out_a).group(1)
    dom_b = re.search(r"ROS domain (\d+)", out_b).group(1)
    assert dom_a != dom_b
    bag_a, bag_b = read_bag(tmp_path / "bag_a"), read_bag(tmp_path / "bag_b")
    assert len(bag_a["/plant/state"]) == 301 and len(bag_b["/plant/state"]) == 201
    assert "/torque/eddy_current" not in bag_b
    # Each bag equals its own scenario's plain loop: nothing of the other run leaked in.
    for path, bag in ((b, bag_b), (a, bag_a)):
        ref = simulate(sc.load(path))
        w = np.array([[m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z]
                      for _, m in bag["/plant/state"]])
        assert np.array_equal(w, ref.omega)


@pytest.mark.ros
def test_same_values_under_load(tmp_path):
    """Two busy processes load both cores during a process-per-node run: values are unchanged."""
    path = short_scenario(tmp_path, "20 s")
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        p = _popen(["run", str(path), "--bag", str(tmp_path / "bag"), "--layout", "multi", "--no-progress"], tmp_path)
        out, err = p.communicate(timeout=300)
    finally:
        for b in burners:
            b.kill()
            b.wait()
    assert p.returncode == 0, err
    bag = read_bag(tmp_path / "bag")
    ref = simulate(sc.load(path))
    q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                   m.pose.pose.orientation.z] for _, m in bag["/plant/state"]])
    assert np.array_equal(q, ref.q)
    for source in ("residual_magnetic", "eddy_current", "gravity_gradient"):
        tau = np.array([[m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] for _, m in bag[f"/torque/{source}"]])
        assert np.array_equal(tau, ref.torques[source]), source


def test_a_domain_stays_leased_while_a_child_of_its_run_lives():
    """The runner's children inherit the lock: a run started while a killed run's nodes are still
    shutting down must not get their domain."""
    from spacecraft_sim_nodes import domain

    lease = domain.acquire()
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"], pass_fds=(lease.fileno(),))
    try:
        lease.release()  # the runner is gone; its child is not
        with pytest.raises(RuntimeError, match=f"ROS domain {lease.domain_id} is in use"):
            domain.acquire(lease.domain_id)
    finally:
        child.kill()
        child.wait(timeout=10)
    again = domain.acquire(lease.domain_id)  # the last process of the run has exited
    assert again.domain_id == lease.domain_id
    again.release()


def test_lease_environment_keeps_fast_dds_off_shared_memory():
    from spacecraft_sim_nodes import domain

    lease = domain.acquire()
    try:
        env = {"ROS_LOCALHOST_ONLY": "1", "PATH": "/bin"}
        lease.apply(env)
        assert env == {
            "ROS_DOMAIN_ID": str(lease.domain_id),
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT",  # LOCALHOST would open shared memory
            "FASTRTPS_DEFAULT_PROFILES_FILE": str(domain.LOOPBACK_PROFILE),
            "PATH": "/bin",
        }
        again = dict(env)
        lease.apply(again)  # a second run in the same process: the project's profile is not a user's choice
        assert again == env
        profile = domain.LOOPBACK_PROFILE.read_text()
        assert "<useBuiltinTransports>false</useBuiltinTransports>" in profile
        assert "<address>127.0.0.1</address>" in profile and "SHM" not in profile
        for choice in ({"FASTDDS_BUILTIN_TRANSPORTS": "SHM"}, {"FASTRTPS_DEFAULT_PROFILES_FILE": "/p.xml"},
                       {"FASTDDS_DEFAULT_PROFILES_FILE": "/q.xml"}):
            env = dict(choice)
            lease.apply(env)  # the user's choice is kept, with rmw's own localhost discovery
            assert env == {**choice, "ROS_DOMAIN_ID": str(lease.domain_id),
                           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    finally:
        lease.release()


def _private_shm_works() -> bool:
    try:
        return subprocess.run(["unshare", "-m", "sh", "-c", "mount -t tmpfs tmpfs /dev/shm"],
                              capture_output=True, timeout=20).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


_KILL_IN_PRIVATE_SHM = """
import json, os, sys
from pathlib import Path
import psutil
from tests.graph.test_faults import _start, _wait_for_steps
tmp, scenario = Path(sys.argv[1]), sys.argv[2]
proc = _start(["run", scenario, "--bag", str(tmp / "bag"), "--layout", "multi", "--no-progress"], tmp)
_wait_for_steps(tmp / "bag", 600_000, proc)
during = os.listdir("/dev/shm")
children = psutil.Process(proc.pid).children(recursive=True)
for c in [*children, psutil.Process(proc.pid)]:
    c.kill()
proc.wait(timeout=30)
psutil.wait_procs(children, timeout=20)
print(json.dumps({"children": len(children), "during": during, "after": os.listdir("/dev/shm")}))
"""


@pytest.mark.ros
@pytest.mark.skipif(not _private_shm_works(), reason="needs a private /dev/shm (unshare -m and mount: root)")
def test_a_killed_multi_run_leaves_nothing_in_dev_shm(tmp_path):
    """Fault 5 of the reliability issue: in a /dev/shm of its own (a private mount namespace), a
    process-per-node run is SIGKILLed mid-way, every process at once.  Fast DDS must have put
    nothing there (with rmw's LOCALHOST discovery range: 8-72 segments and port locks, left behind
    by the kill), and the run must have made progress (its bag grew), so discovery and data went
    over loopback UDP for every one of its processes."""
    import json

    from .conftest import ROOT

    scen = short_scenario(tmp_path, "45 min")
    env = dict(os.environ)
    for k in ("ROS_DOMAIN_ID", "FASTDDS_BUILTIN_TRANSPORTS", "FASTRTPS_DEFAULT_PROFILES_FILE",
              "FASTDDS_DEFAULT_PROFILES_FILE"):
        env.pop(k, None)
    done = subprocess.run(
        ["unshare", "-m", "--propagation", "private", "sh", "-c",
         'mount -t tmpfs tmpfs /dev/shm && exec "$0" -c "$1" "$2" "$3"',
         sys.executable, _KILL_IN_PRIVATE_SHM, str(tmp_path), str(scen)],
        env=env, cwd=str(ROOT), capture_output=True, text=True, timeout=240,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    seen = json.loads(done.stdout.strip().splitlines()[-1])
    assert seen["children"] >= 8  # every node in a process of its own
    dds = sorted(f for f in {*seen["during"], *seen["after"]} if "fastrtps" in f or "fastdds" in f)
    assert dds == [], dds


@pytest.mark.ros
def test_a_node_whose_clean_up_hangs_is_gone_by_the_deadline():
    """After SIGTERM, a node process that never returns from its clean-up (as Fast DDS once did)
    is ended by the kernel's SIGALRM within STOP_DEADLINE_S."""
    import signal
    import time

    from spacecraft_sim_nodes.main import STOP_DEADLINE_S

    code = (
        "import os, signal, time\n"
        "from spacecraft_sim_nodes.main import install_signal_handlers, stop_requested\n"
        "install_signal_handlers()\n"
        "os.kill(os.getpid(), signal.SIGTERM)\n"
        "assert stop_requested() == signal.SIGTERM\n"
        "print('cleaning up', flush=True)\n"
        "signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGTERM, signal.SIGINT])\n"
        "while True: time.sleep(1)  # a clean-up that never ends\n"
    )
    t0 = time.monotonic()
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=STOP_DEADLINE_S + 30)
    elapsed = time.monotonic() - t0
    assert "cleaning up" in res.stdout, res.stderr
    assert res.returncode == -signal.SIGALRM
    assert STOP_DEADLINE_S - 0.5 < elapsed < STOP_DEADLINE_S + 10
