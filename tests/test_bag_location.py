"""Where a bag goes is checked before any node starts: one line and exit 2 for a location that
cannot take it; default names stay under runs/, are safe folder names and unique per run."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from spacecraft_sim_nodes.cli import BagLocationError, bag_location, safe_name

ROOT = Path(__file__).resolve().parents[1]
ARRS = ROOT / "scenarios" / "arrs.yaml"


def test_a_scenario_name_that_is_a_path_stays_under_runs(tmp_path):
    runs = tmp_path / "runs"
    path = bag_location(None, "../../etc/passwd\x00" + "x" * 300, runs)
    assert path.parent == runs and path.is_dir()
    assert "/" not in path.name and "\x00" not in path.name and len(path.name) < 130
    assert safe_name("../..") == "run" and safe_name("arrs-1975") == "arrs-1975"


def test_runs_started_in_the_same_second_get_their_own_bags(tmp_path):
    runs = tmp_path / "runs"
    paths = {bag_location(None, "arrs", runs) for _ in range(5)}
    assert len(paths) == 5 and all(p.is_dir() for p in paths)


@pytest.mark.parametrize("bag", ["/proc/no/such/place/bag", "bad\x00name"], ids=["unwritable", "NUL"])
def test_a_location_that_cannot_take_the_bag_is_one_error(bag):
    with pytest.raises(BagLocationError, match="cannot write the bag at"):
        bag_location(bag, "arrs")


def test_a_bag_folder_with_something_in_it_is_refused(tmp_path):
    (tmp_path / "bag").mkdir()
    (tmp_path / "bag" / "x").write_text("")
    with pytest.raises(BagLocationError, match="exists already"):
        bag_location(str(tmp_path / "bag"), "arrs")


def test_the_cli_says_so_in_one_line_before_anything_starts(tmp_path):
    """Refused before a domain, a node or the pressure-torque tables (an empty table cache: nothing
    is built for a run that cannot record)."""
    env = dict(os.environ, TMPDIR=str(tmp_path), SCSIM_CACHE_DIR=str(tmp_path / "empty-cache"))
    env.pop("ROS_DOMAIN_ID", None)
    res = subprocess.run([sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(ARRS), "--bag",
                          "/proc/no/such/place/bag", "--no-progress"],
                         capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert lines == [lines[0]] and lines[0].startswith("error: cannot write the bag at '/proc/no/such/place/bag'")
    assert "ROS domain" not in res.stderr  # refused before a domain is leased or a node started
    assert not (tmp_path / "empty-cache").exists()


def test_a_full_location_is_refused(tmp_path, monkeypatch):
    import shutil
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda _p: usage(10 << 30, (10 << 30) - (1 << 20), 1 << 20))
    with pytest.raises(BagLocationError, match="only 1 MiB free at"):
        bag_location(str(tmp_path / "bag"), "arrs")
