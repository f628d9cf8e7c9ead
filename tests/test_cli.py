"""The `spacecraft-sim` entry point itself: a reader that goes away (``| head``) and bad
``--domain-id`` values end without a traceback, and a refused domain id leaves no lock file."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ARRS = ROOT / "scenarios" / "arrs.yaml"


def _env(tmp_path: Path) -> dict[str, str]:
    env = dict(os.environ, TMPDIR=str(tmp_path))  # work files go under tmp_path (the leases stay in /tmp)
    env.pop("ROS_DOMAIN_ID", None)
    return env


def cli_into_closed_pipe(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """Run the CLI with stdout a pipe whose reader has gone (``spacecraft-sim ... | head -0``)."""
    r, w = os.pipe()
    os.close(r)  # before the child writes anything: its first write meets EPIPE
    try:
        return subprocess.run(
            [sys.executable, "-m", "spacecraft_sim_nodes.cli", *args],
            stdout=w, stderr=subprocess.PIPE, text=True, timeout=120, env=_env(tmp_path), cwd=ROOT, check=False,
        )
    finally:
        os.close(w)


@pytest.mark.parametrize(
    "args,code",
    [(["graph", str(ARRS)], 141), (["bag", "check", "BAG"], 141), (["--help"], 0)],
    ids=["graph", "bag check", "help (argparse ignores the write error itself)"],
)
def test_output_into_a_closed_pipe_ends_quietly(tmp_path, args, code):
    if args[0] == "bag":
        from spacecraft_sim.bag import BagWriter

        with BagWriter(tmp_path / "bag") as w:
            w.add_topic("/a", "std_msgs/msg/String")
            w.write("/a", b"\x00\x01\x00\x00\x02\x00\x00\x00x\x00", 1)
        args = ["bag", "check", str(tmp_path / "bag")]
    res = cli_into_closed_pipe(tmp_path, *args)
    assert res.stderr == ""  # no traceback, no "Exception ignored ... BrokenPipeError"
    assert res.returncode == code  # 141 = 128 + SIGPIPE, as the shell reports a writer whose reader left


@pytest.mark.parametrize("value", ["999", "-1", "233", str(10**30), "1e3", "abc"])
def test_bad_domain_id_is_one_error_and_leaves_no_lock_file(tmp_path, value):
    res = subprocess.run(
        [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(ARRS), "--duration", "1", "--no-bag",
         "--no-progress", "--domain-id", value],
        capture_output=True, text=True, timeout=120, env=_env(tmp_path), cwd=tmp_path, check=False,
    )
    assert "Traceback" not in res.stderr, res.stderr
    errors = [line for line in res.stderr.splitlines() if "error" in line]
    expected = (f"spacecraft-sim run: error: argument --domain-id: {value!r} is not a ROS domain id "
                "(allowed: a whole number from 0 to 232)")
    assert errors == [expected], res.stderr
    assert res.returncode == 2
    assert res.stdout == ""
    from spacecraft_sim_nodes.domain import LEASES

    valid = {f"{d}.lock" for d in range(0, 233)}
    assert not [p.name for p in LEASES.glob("*.lock") if p.name not in valid]  # no lease of a refused id


def test_graph_out_writes_every_kind(tmp_path):
    """``graph --out`` for each graph family: one params file per node the launch script starts, and
    the external controller's configuration where the contract has one (the tether's controller
    reads its scenario, msgs_doc/topics/tether.md)."""
    import re

    root = Path(__file__).resolve().parents[1]
    for name, external in (("tether", False), ("agena_a", True), ("arrs", True)):
        out = tmp_path / name
        res = subprocess.run([sys.executable, "-m", "spacecraft_sim_nodes.cli", "graph",
                              str(root / "scenarios" / f"{name}.yaml"),
                              "--out", str(out), "--bag", str(tmp_path / f"{name}-bag")],
                             capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, res.stderr
        started = re.findall(r'--params-file "\$here/(\w+)\.yaml"', (out / "launch.sh").read_text())
        assert started and all((out / f"{n}.yaml").is_file() for n in started), name
        assert (out / "external_controller.yaml").is_file() == external, name
