"""Faults: SIGINT leaves a finished bag; a killed torque node stops the run, named, in time."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from .conftest import read_bag, short_scenario


def _start(args, tmp_path):
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    return subprocess.Popen(
        [sys.executable, "-m", "spacecraft_sim_nodes.cli", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=str(tmp_path),
    )


def _survivors(children):
    """The children still running (zombies count as gone), each with its command line and where it waits."""
    out = []
    for c in children:
        try:
            if c.is_running() and c.status() != psutil.STATUS_ZOMBIE:
                wchan = Path(f"/proc/{c.pid}/wchan").read_text()
                out.append(f"pid {c.pid} {' '.join(c.cmdline()[-3:])} status {c.status()} wchan {wchan}")
        except (psutil.NoSuchProcess, OSError):
            pass
    return out


def _wait_for_steps(bag, minimum, proc, timeout=60.0):
    """Wait until the recorder has flushed some chunks (the .mcap grows); if it does not, stop the
    runner and show what it printed."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        files = list(bag.glob("*.mcap"))
        if files and files[0].stat().st_size > minimum:
            return
        if proc.poll() is not None:
            break
        time.sleep(0.2)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    raise AssertionError(
        f"the bag {bag} did not grow past {minimum} bytes within {timeout} s; the runner printed:\n{out}\n{err}"
    )


def _fault_in_a_multi_run(tmp_path, process: str, fault: str):
    """Start a 45-min multi-layout run (input timeout 3 s), wait for its bag to grow, then ``fault``
    (a psutil method: kill, suspend) the child whose command line holds ``process``.  Returns the
    runner's exit code, output, the seconds from the fault to its end, its children and the bag."""
    path = short_scenario(tmp_path, "45 min", plant__input_timeout="3 s")
    bag = tmp_path / "bag"
    proc = _start(["run", str(path), "--bag", str(bag), "--layout", "multi", "--no-progress"], tmp_path)
    try:
        _wait_for_steps(bag, 600_000, proc)
        children = psutil.Process(proc.pid).children(recursive=True)
        victims = [c for c in children if process in " ".join(c.cmdline())]
        assert victims, f"the {process} process was not found"
        getattr(victims[0], fault)()
        faulted_at = time.monotonic()
        out, err = proc.communicate(timeout=90)
        elapsed = time.monotonic() - faulted_at
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, out + err, elapsed, children, bag


@pytest.mark.ros
@pytest.mark.parametrize("layout,sig", [("single", signal.SIGINT), ("multi", signal.SIGINT), ("multi", signal.SIGTERM)])
def test_signal_finishes_the_bag_and_leaves_no_process(tmp_path, layout, sig):
    path = short_scenario(tmp_path, "45 min")
    bag = tmp_path / "bag"
    proc = _start(["run", str(path), "--bag", str(bag), "--layout", layout, "--no-progress"], tmp_path)
    try:
        _wait_for_steps(bag, 600_000, proc)
        children = psutil.Process(proc.pid).children(recursive=True)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 128 + sig, err
    assert f"stopped by {signal.Signals(sig).name}" in out
    assert "MISMATCH" not in out, out  # the messages in flight at the stop are counted as such
    assert not _survivors(children)
    assert (bag / "metadata.yaml").exists()
    data = read_bag(bag)
    n = len(data["/plant/state"])
    assert n > 100
    stamps = sorted(ts for ts, _ in data["/plant/state"])
    assert stamps == [k * 100_000_000 for k in range(n)]  # no gap before the stop


@pytest.mark.ros
@pytest.mark.parametrize(
    "node,fault", [("torque_eddy_current", "kill"), ("torque_gravity_gradient", "suspend")], ids=["dies", "hangs"]
)
def test_faulty_torque_node_stops_the_run_naming_it(tmp_path, node, fault):
    """A torque node that dies (SIGKILL) or hangs (SIGSTOP): the runner exits within the input
    timeout naming it, no process survives, and the bag holds every step before the fault."""
    code, out, elapsed, children, bag = _fault_in_a_multi_run(tmp_path, node, fault)
    assert code == 1, out
    assert node in out
    assert elapsed < 3.0 + 15.0  # the input timeout plus shutdown
    assert not _survivors(children)
    data = read_bag(bag)
    assert len(data["/plant/state"]) > 100
    source = node.removeprefix("torque_")
    stamps = sorted(ts for ts, _ in data[f"/torque/{source}"])
    assert stamps == [k * 100_000_000 for k in range(len(stamps))]  # every step before the fault


@pytest.mark.ros
def test_a_run_after_a_crashed_run_works(tmp_path):
    """SIGKILL the runner (no clean-up at all), then run again: stale DDS state must not matter."""
    path = short_scenario(tmp_path, "45 min")
    bag = tmp_path / "bag"
    proc = _start(["run", str(path), "--bag", str(bag), "--layout", "multi", "--no-progress"], tmp_path)
    _wait_for_steps(bag, 600_000, proc)
    children = psutil.Process(proc.pid).children(recursive=True)
    proc.kill()
    proc.wait(timeout=30)
    psutil.wait_procs(children, timeout=20)
    assert not _survivors(children)
    short = short_scenario(tmp_path, "10 s")
    res = subprocess.run(
        [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(short), "--bag", str(tmp_path / "again"),
         "--layout", "multi", "--no-progress"],
        capture_output=True, text=True, timeout=120,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    assert len(read_bag(tmp_path / "again")["/plant/state"]) == 101


@pytest.mark.ros
def test_bag_check_recovers_a_killed_runs_bag(tmp_path):
    """SIGKILL (no clean-up) in the one-process layout: the bag is unfinished; bag check says so,
    --recover finishes it with every flushed chunk, and rosbags opens it."""
    path = short_scenario(tmp_path, "45 min")
    bag = tmp_path / "bag"
    proc = _start(["run", str(path), "--bag", str(bag), "--no-progress"], tmp_path)
    _wait_for_steps(bag, 600_000, proc)
    proc.kill()
    proc.wait(timeout=30)
    assert not (bag / "metadata.yaml").exists()
    check = subprocess.run([sys.executable, "-m", "spacecraft_sim_nodes.cli", "bag", "check", str(bag)],
                           capture_output=True, text=True, timeout=120)
    assert check.returncode == 1 and "unfinished" in (check.stdout + check.stderr).lower()
    fix = subprocess.run([sys.executable, "-m", "spacecraft_sim_nodes.cli", "bag", "check", str(bag), "--recover"],
                         capture_output=True, text=True, timeout=120)
    assert fix.returncode == 0, fix.stdout + fix.stderr
    data = read_bag(bag)
    n = len(data["/plant/state"])
    assert n > 100
    assert sorted(ts for ts, _ in data["/plant/state"]) == [k * 100_000_000 for k in range(n)]


@pytest.mark.ros
def test_a_stopped_plant_is_named_and_every_child_goes(tmp_path):
    """SIGSTOP the plant (multi layout): it owns every input timeout, so the runner watches /clock
    itself, names the stopped node after input_timeout + 15 s, resumes it before stopping it, and
    leaves no process and a readable bag."""
    code, out, elapsed, children, bag = _fault_in_a_multi_run(tmp_path, "spacecraft_sim_nodes.node plant ", "suspend")
    assert code == 1, out
    assert "node(s) 'plant'" in out and "stopped" in out, out
    assert elapsed < 3.0 + 15.0 + 15.0  # the watchdog, plus shutdown
    assert not _survivors(children)
    data = read_bag(bag)
    assert len(data["/plant/state"]) > 100


@pytest.mark.ros
def test_a_stopped_recorder_keeps_what_it_acknowledged(tmp_path):
    """SIGSTOP the recorder: the plant stops acknowledging-bound and names it; the runner resumes the
    recorder before asking it to stop, so the bag it finishes holds every step it acknowledged."""
    code, out, _elapsed, children, bag = _fault_in_a_multi_run(tmp_path, "spacecraft_sim_nodes.node recorder ",
                                                               "suspend")
    assert code == 1, out
    assert "recorder" in out, out
    assert not _survivors(children)
    assert (bag / "metadata.yaml").exists()  # finished, not left for --recover
    stamps = sorted(ts for ts, _ in read_bag(bag)["/plant/state"])
    assert len(stamps) > 100 and stamps == [k * 100_000_000 for k in range(len(stamps))]


@pytest.mark.ros
def test_a_killed_recorder_leaves_every_step_it_acknowledged_on_disk(tmp_path):
    """SIGKILL the recorder mid-run (its open chunk dies with it): the runner names it with the
    stamp it last acknowledged (on /recorder/progress), and the bag recovered from the file holds
    every step up to that stamp -- the recorder acknowledges only what it has written out of its
    open chunk (before: the open chunk held up to a second of acknowledged steps)."""
    import re

    code, out, _elapsed, children, bag = _fault_in_a_multi_run(tmp_path, "spacecraft_sim_nodes.node recorder ", "kill")
    assert code == 1, out
    m = re.search(r"recorder exited with code -9; it had acknowledged t = ([0-9.]+) s", out)
    assert m, out
    acked_ns = round(float(m.group(1)) * 1e9)
    assert acked_ns > 10 * 100_000_000  # the run was well under way
    assert not _survivors(children)
    fix = subprocess.run([sys.executable, "-m", "spacecraft_sim_nodes.cli", "bag", "check", str(bag), "--recover",
                          "--out", str(tmp_path / "recovered")], capture_output=True, text=True, timeout=120)
    assert fix.returncode == 0, fix.stdout + fix.stderr
    stamps = sorted(ts for ts, _ in read_bag(tmp_path / "recovered")["/plant/state"])
    wanted = list(range(0, acked_ns + 1, 100_000_000))
    assert stamps[: len(wanted)] == wanted, (len(stamps), len(wanted), out)


def _can_mount_tmpfs() -> bool:
    try:
        return subprocess.run(["unshare", "-m", "sh", "-c", "mount -t tmpfs -o size=1M tmpfs /mnt"],
                              capture_output=True, timeout=20).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


_FILL_THE_DISK = """
import os, subprocess, sys, time
from pathlib import Path
from tests.graph.test_faults import _start, _wait_for_steps
tmp, scenario = Path(sys.argv[1]), sys.argv[2]
bag = Path("/mnt/bag")
proc = _start(["run", scenario, "--bag", str(bag), "--no-progress"], tmp)
_wait_for_steps(bag, 1_000_000, proc)
with open("/mnt/filler", "wb") as f:  # another program fills the disk
    try:
        while True:
            f.write(b"\\0" * (1 << 20))
            f.flush()
    except OSError:
        pass
out, err = proc.communicate(timeout=120)
os.remove("/mnt/filler")
print(out + err)
print("EXIT", proc.returncode)
fix = subprocess.run([sys.executable, "-m", "spacecraft_sim_nodes.cli", "bag", "check", str(bag), "--recover",
                      "--out", str(tmp / "recovered")], capture_output=True, text=True, timeout=120)
print(fix.stdout + fix.stderr)
print("RECOVER", fix.returncode)
"""


@pytest.mark.ros
@pytest.mark.skipif(not _can_mount_tmpfs(), reason="needs a private mount (unshare -m and mount: root)")
def test_a_full_disk_mid_run_stops_it_with_one_error_and_a_recoverable_bag(tmp_path):
    """The bag's disk (an 80 MiB tmpfs of its own) fills up mid-run: the run stops with one error
    (no traceback) that says which steps are safe and how to recover, and ``bag check --recover``
    (after space is freed) turns the file into a bag holding every step up to that stamp."""
    import re

    from .conftest import ROOT

    scen = short_scenario(tmp_path, "45 min")
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    done = subprocess.run(
        ["unshare", "-m", "--propagation", "private", "sh", "-c",
         'mount -t tmpfs -o size=80M tmpfs /mnt && exec "$0" -c "$1" "$2" "$3"',
         sys.executable, _FILL_THE_DISK, str(tmp_path), str(scen)],
        env=env, cwd=str(ROOT), capture_output=True, text=True, timeout=300,
    )
    out = done.stdout + done.stderr
    assert "EXIT 1" in out and "RECOVER 0" in out, out
    assert "Traceback" not in out, out
    m = re.search(r"FAILED: recorder: cannot write the bag /mnt/bag: No space left on device; every step up to "
                  r"t = ([0-9.]+) s is in its finished chunks \(free space, then: spacecraft-sim bag check /mnt/bag "
                  r"--recover\)", out)
    assert m, out
    kept_ns = round(float(m.group(1)) * 1e9)
    stamps = sorted(ts for ts, _ in read_bag(tmp_path / "recovered")["/plant/state"])
    wanted = list(range(0, kept_ns + 1, 100_000_000))
    assert len(wanted) > 10 and stamps[: len(wanted)] == wanted


_SLOW_PLANT_EXIT = """
import atexit, sys, time

def _linger():
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    if spec is not None and spec.name == "spacecraft_sim_nodes.node" and sys.argv[1:2] == ["plant"]:
        time.sleep(4.0)  # the plant's process is slow to go, after its last step
        open(MARK, "w").close()

atexit.register(_linger)
"""


@pytest.mark.ros
def test_a_recorder_that_finishes_before_the_plant_exits_is_a_finished_run(tmp_path):
    """Fault 3 of the reliability issue: the recorder finishes the bag and exits 0 while the
    plant's process is still on its way out (delayed here by 4 s at its exit): the run is
    finished, exit 0 -- not ``FAILED: recorder exited with code 0``."""
    hook = tmp_path / "hook"
    hook.mkdir()
    mark = tmp_path / "plant-lingered"
    (hook / "sitecustomize.py").write_text(f"MARK = {str(mark)!r}\n" + _SLOW_PLANT_EXIT)
    path = short_scenario(tmp_path, "5 s")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(hook), os.environ.get("PYTHONPATH", "")]))
    env.pop("ROS_DOMAIN_ID", None)
    t0 = time.monotonic()
    res = subprocess.run([sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(path), "--bag",
                          str(tmp_path / "bag"), "--layout", "multi", "--no-progress"],
                         capture_output=True, text=True, timeout=180, env=env, cwd=str(tmp_path))
    assert res.returncode == 0, res.stdout + res.stderr
    assert res.stdout.startswith("finished"), res.stdout
    assert mark.exists() and time.monotonic() - t0 > 4.0  # the plant's exit was delayed indeed
    assert len(read_bag(tmp_path / "bag")["/plant/state"]) == 51
