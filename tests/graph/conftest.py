"""Node-graph tests: each run takes a ROS domain of its own (lock files) and discovers on
localhost only, and every wait has a timeout."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support.scenario_edit import set_fields

ROOT = Path(__file__).resolve().parents[2]
ARRS = ROOT / "scenarios" / "arrs.yaml"


def cli(*args: str, timeout: float = 300, **kw):
    """Run ``spacecraft-sim`` in a child process (its own domain is taken by the runner)."""
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    return subprocess.run(
        [sys.executable, "-m", "spacecraft_sim_nodes.cli", *args],
        capture_output=True, text=True, timeout=timeout, env=env, cwd=kw.pop("cwd", None), **kw,
    )


def short_scenario(tmp_path: Path, duration: str = "20 s", **changes) -> Path:
    import yaml

    d = yaml.safe_load(ARRS.read_text())
    d["duration"] = duration
    if "plant__exchange" not in changes:
        # The per-step exchange: one message per 0.1 s step keeps a 45-min run long enough to be
        # interrupted mid-way (the windowed exchange has tests/graph/test_windowed.py).
        d.setdefault("plant", {})["exchange"] = "held"
        d["step"] = "0.1 s"
    set_fields(d, changes)
    p = tmp_path / "scenario.yaml"
    p.write_text(yaml.safe_dump(d))
    return p


def time_offset_ns(path: Path) -> int:
    """The bag's log times minus its header stamps: the epoch's Unix time (``custom_data``)."""
    import yaml

    meta = Path(path) / "metadata.yaml"
    if not meta.exists():
        return 0
    custom = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"].get("custom_data") or {}
    return int(custom.get("spacecraft_sim.time_offset_ns", 0))


def read_bag(path: Path) -> dict[str, list]:
    """Every message of a bag, decoded by rosbags with only the schemas embedded in the file, with
    its log time counted from the scenario's epoch (the bag's log times are epoch-based UTC)."""
    from rosbags.highlevel import AnyReader

    offset = time_offset_ns(path)
    out: dict[str, list] = {}
    with AnyReader([path]) as reader:
        for con, ts, raw in reader.messages():
            out.setdefault(con.topic, []).append((ts - offset, reader.deserialize(raw, con.msgtype)))
    return out


def recorded_states(data: dict[str, list]):
    """``/plant/state`` of a read bag: stamps (ns), quaternions (w, x, y, z) and body rates."""
    import numpy as np

    msgs = data["/plant/state"]
    q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                   m.pose.pose.orientation.z] for _, m in msgs])
    w = np.array([[m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z] for _, m in msgs])
    return np.array([ts for ts, _ in msgs]), q, w


@pytest.fixture
def scenario_file(tmp_path):
    return short_scenario(tmp_path)
