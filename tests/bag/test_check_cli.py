"""`spacecraft-sim bag check DIR [--recover] [--out DIR]` on paths and files that are not bags:
one line naming the problem, never a traceback.

Exit codes (unchanged meaning): 0 the bag is fine (or was recovered), 1 the bag is damaged or
unfinished (including a file that is not an MCAP at all), 2 the command cannot do its work (no bag
at the path, nowhere to write the recovered bag, bad arguments)."""

from __future__ import annotations

import ctypes
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from spacecraft_sim.bag import BagWriter
from spacecraft_sim.bag.scan import _read_summary

PAYLOAD = b"\x00\x01\x00\x00\x06\x00\x00\x00hello\x00"
MAGIC = b"\x89MCAP0\r\n"


def _drop_root_overrides() -> None:
    """As root, a mode of 0o555 stops nobody: drop the capabilities that override it (the child
    keeps uid 0 and can still read the interpreter under /root)."""
    if os.geteuid() == 0:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        for cap in (1, 2, 3):  # CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER
            if libc.prctl(24, cap, 0, 0, 0) != 0:  # PR_CAPBSET_DROP
                raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP)")


def bag_cli(*args: str, read_only: bool = False) -> tuple[int, str, str]:
    res = subprocess.run(
        [sys.executable, "-m", "spacecraft_sim_nodes.cli", "bag", "check", *map(str, args)],
        capture_output=True, text=True, timeout=60, check=False,
        preexec_fn=_drop_root_overrides if read_only else None,
    )
    return res.returncode, res.stdout, res.stderr


def one_line_error(code: int, out: str, err: str, expected_code: int, *phrases: str) -> str:
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert code == expected_code, (code, err)
    assert out == ""
    for phrase in phrases:
        assert phrase in lines[0], lines[0]
    return lines[0]


def make_bag(tmp_path: Path, name: str = "bag", n: int = 200) -> Path:
    bag = tmp_path / name
    with BagWriter(bag, chunk_size=500, custom_data={"k": "v"}) as w:
        w.add_topic("/a", "std_msgs/msg/String")
        for i in range(n):
            w.write("/a", PAYLOAD, i)
    return bag


def make_unfinished(tmp_path: Path, name: str = "torn") -> tuple[Path, int]:
    """A bag cut after its fourth chunk, without metadata.yaml (a killed writer); and its messages."""
    bag = make_bag(tmp_path, name)
    mcap = next(bag.glob("*.mcap"))
    data = mcap.read_bytes()
    with open(mcap, "rb") as f:
        chunks = _read_summary(f, len(data)).chunks
    mcap.write_bytes(data[: chunks[3].offset + chunks[3].length])
    (bag / "metadata.yaml").unlink()
    return bag, chunks[3].end + 1


@pytest.mark.parametrize("recover", [False, True], ids=["check", "recover"])
def test_missing_path(tmp_path, recover):
    missing = tmp_path / "nothing-here"
    res = bag_cli(missing, *(["--recover"] if recover else []))
    one_line_error(*res, 2, f"no bag at {missing}")


@pytest.mark.parametrize("recover", [False, True], ids=["check", "recover"])
def test_empty_folder(tmp_path, recover):
    res = bag_cli(tmp_path, *(["--recover"] if recover else []))
    one_line_error(*res, 2, f"no .mcap file in {tmp_path}")


@pytest.mark.parametrize("recover", [False, True], ids=["check", "recover"])
def test_metadata_yaml_without_its_mcap(tmp_path, recover):
    bag = make_bag(tmp_path)
    mcap = next(bag.glob("*.mcap"))
    mcap.unlink()
    res = bag_cli(bag, *(["--recover"] if recover else []))
    one_line_error(*res, 2, f"metadata.yaml names {mcap.name}, which is not in {bag}")


GARBAGE_METADATA = {
    "binary": b"\x00\xff\xfe garbage: [",
    "deeply nested": b"rosbag2_bagfile_information: " + b"[" * 10_000 + b"]" * 10_000,
    "deeply nested mapping": b"{a: " * 10_000 + b"}" * 10_000,
    "not a mapping": b"- 1\n- 2\n",
}


@pytest.mark.parametrize("content", GARBAGE_METADATA.values(), ids=GARBAGE_METADATA.keys())
def test_garbage_metadata_is_a_problem_of_the_bag_and_recover_rewrites_it(tmp_path, content):
    bag = make_bag(tmp_path)
    (bag / "metadata.yaml").write_bytes(content)
    code, out, err = bag_cli(bag)
    assert "Traceback" not in err, err
    assert code == 1, out + err
    problems = [line for line in out.splitlines() if line.startswith("  problem: ")]
    assert problems and all(p.startswith("  problem: metadata.yaml unreadable: ") for p in problems), out
    code, out, err = bag_cli(bag, "--recover")
    assert code == 0 and "Traceback" not in err, out + err
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == 200


NOT_MCAP = {
    "empty": (b"", "it is empty"),
    "8 bytes": (MAGIC, "it ends after 8 bytes, before its Header record is complete"),
    "bad magic": (b"PK\x03\x04" + bytes(60),
                  "it does not start with the MCAP magic (it starts with 50 4b 03 04 00 00 00 00)"),
    "huge header length": (MAGIC + b"\x01" + (2**63 - 1).to_bytes(8, "little"),
                           "it ends after 17 bytes, before its Header"),
    "garbage header": (MAGIC + b"\x01" + (8).to_bytes(8, "little") + b"\xff" * 8, "its Header record is unreadable"),
    "no header": (MAGIC + b"\x05" + (0).to_bytes(8, "little") + bytes(8),
                  "its first record is not a Header (opcode 0x05)"),
}


@pytest.mark.parametrize("recover", [False, True], ids=["check", "recover"])
@pytest.mark.parametrize("content,phrase", NOT_MCAP.values(), ids=NOT_MCAP.keys())
def test_a_file_that_is_not_an_mcap(tmp_path, content, phrase, recover):
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "bag_0.mcap").write_bytes(content)
    res = bag_cli(bag, *(["--recover"] if recover else []))
    one_line_error(*res, 1, f"{bag / 'bag_0.mcap'} is not an MCAP file: {phrase}")
    assert sorted(p.name for p in bag.iterdir()) == ["bag_0.mcap"]  # nothing written, nothing renamed


def test_recover_in_a_read_only_location_names_it_and_offers_out(tmp_path):
    bag, _ = make_unfinished(tmp_path)
    before = {p.name: p.read_bytes() for p in bag.iterdir()}
    bag.chmod(0o555)
    try:
        res = bag_cli(bag, "--recover", read_only=True)
    finally:
        bag.chmod(0o755)
    one_line_error(*res, 2, f"cannot write the recovered bag in {bag}", "Permission denied", "--out DIR")
    assert {p.name: p.read_bytes() for p in bag.iterdir()} == before


def test_recover_out_writes_a_new_bag_and_leaves_the_original(tmp_path):
    bag, flushed = make_unfinished(tmp_path)
    before = {p.name: p.read_bytes() for p in bag.iterdir()}
    bag.chmod(0o555)  # --out works where the original cannot be written
    try:
        code, out, err = bag_cli(bag, "--recover", "--out", tmp_path / "fixed", read_only=True)
    finally:
        bag.chmod(0o755)
    assert code == 0 and "Traceback" not in err, out + err
    assert {p.name: p.read_bytes() for p in bag.iterdir()} == before
    assert sorted(p.name for p in (tmp_path / "fixed").iterdir()) == ["metadata.yaml", "torn_0.mcap"]
    code, out, err = bag_cli(tmp_path / "fixed")
    assert code == 0, out + err
    head = out.splitlines()[0]
    assert head.startswith(f"{tmp_path / 'fixed' / 'torn_0.mcap'}: finished, OK, {flushed} messages in "), head
    assert head.endswith(f", t = 0 .. {flushed - 1} ns"), head


def test_recover_out_of_a_finished_bag_copies_it(tmp_path):
    bag = make_bag(tmp_path)
    code, out, err = bag_cli(bag, "--recover", "--out", tmp_path / "copy")
    assert code == 0, out + err
    assert (tmp_path / "copy" / "bag_0.mcap").read_bytes() == (bag / "bag_0.mcap").read_bytes()
    assert bag_cli(tmp_path / "copy")[0] == 0


def test_recover_out_refuses_a_folder_that_holds_a_bag(tmp_path):
    bag, _ = make_unfinished(tmp_path)
    other = make_bag(tmp_path, "other")
    res = bag_cli(bag, "--recover", "--out", other)
    one_line_error(*res, 2, f"--out {other} holds a bag already")


def test_out_needs_recover(tmp_path):
    bag = make_bag(tmp_path)
    res = bag_cli(bag, "--out", tmp_path / "x")
    one_line_error(*res, 2, "--out needs --recover")
    assert not (tmp_path / "x").exists()
