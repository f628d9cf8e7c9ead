"""Signals during start-up (imports, scenario, graph construction -- before the runner's own
handlers exist): one line, exit 130 (SIGINT) / 143 (SIGTERM), no traceback, and never rclpy's
misleading "C extension ... isn't present".  Once the runner's loop runs, its handlers take over."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from .conftest import ARRS, short_scenario


def _start(tmp_path, *extra: str, scenario=ARRS) -> subprocess.Popen[str]:
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)  # the runner takes a domain of its own, as in every graph test
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return subprocess.Popen(
        [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(scenario), *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=str(tmp_path),
    )


def _finish(proc: subprocess.Popen[str]) -> tuple[str, str]:
    try:
        return proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def _long_and_light(tmp_path):
    """Ten minutes with one torque node: the run is still going when the signal comes."""
    return short_scenario(tmp_path, "600 s", torques={"gravity_gradient": {}})


@pytest.mark.ros
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_during_start_up_is_one_line_and_its_exit_code(tmp_path, sig):
    proc = _start(tmp_path, "--duration", "1")
    time.sleep(0.3)
    proc.send_signal(sig)
    out, err = _finish(proc)
    assert "Traceback" not in err and "C extension" not in err, err
    assert err.strip().splitlines() == [f"spacecraft-sim: interrupted during start-up ({sig.name})"], err
    assert proc.returncode == 128 + sig
    assert out == ""
    assert not (tmp_path / "runs").exists()  # nothing had started


@pytest.mark.ros
@pytest.mark.parametrize("delay", [0.8, 1.3])
def test_sigint_later_in_start_up_is_never_a_traceback(tmp_path, delay):
    """Later, the interrupt lands in rclpy's import or the graph's construction (where the runner
    has not installed its handlers yet) or in the runner's loop: either way one clean stop."""
    proc = _start(tmp_path, "--no-bag", "--no-progress", scenario=_long_and_light(tmp_path))
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    out, err = _finish(proc)
    assert "Traceback" not in err and "C extension" not in err, err
    assert proc.returncode == 130, out + err
    stopped_by_runner = out.startswith("FAILED: stopped by SIGINT")
    assert stopped_by_runner or err.strip().splitlines()[-1] == "spacecraft-sim: interrupted during start-up (SIGINT)"


@pytest.mark.ros
def test_the_runners_handlers_replace_the_start_up_ones(tmp_path):
    """A SIGINT once the run is under way is the runner's: the run stops, named, exit 130."""
    proc = _start(tmp_path, "--no-bag", "--no-progress", scenario=_long_and_light(tmp_path))
    try:
        line = proc.stderr.readline()  # printed once the domain is leased, just before the graph starts
        assert line.startswith("spacecraft-sim: ROS domain"), line
        time.sleep(2.0)  # the graph is built and matched in well under this
        proc.send_signal(signal.SIGINT)
    except BaseException:
        proc.kill()
        raise
    out, err = _finish(proc)
    assert proc.returncode == 130, out + err
    assert out.startswith("FAILED: stopped by SIGINT at t = "), out + err
    assert "interrupted during start-up" not in err and "Traceback" not in err, err
