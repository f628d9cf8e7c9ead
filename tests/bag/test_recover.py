"""Crash safety: a writer killed with SIGKILL leaves a recoverable MCAP."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader

from spacecraft_sim.bag import BagUnfinishedError, BagWriter, check_bag, read_messages, recover_bag

REPO = Path(__file__).resolve().parents[2]

CHILD = textwrap.dedent(
    """
    import sys, time
    from rclpy.serialization import serialize_message
    from geometry_msgs.msg import WrenchStamped
    from std_msgs.msg import String
    from spacecraft_sim.bag import BagWriter, qos_profile_dict

    bag, n_flush, n_more, compression = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    w = BagWriter(bag, chunk_size=8192, chunk_interval_s=None,
                  compression=None if compression == "none" else compression,
                  custom_data={"scenario": "seed: 000\\nspin_rate_rpm: 10"})
    w.add_topic("/torque", "geometry_msgs/msg/WrenchStamped", [qos_profile_dict()])
    w.add_topic("/log", "std_msgs/msg/String", [qos_profile_dict("best_effort", "volatile")])
    i = 0
    def one():
        global i
        m = WrenchStamped(); m.header.stamp.sec = i; m.wrench.torque.z = float(i)
        w.write("/torque", serialize_message(m), 1_000_000_000 + 1000 * i)
        if i % 10 == 0:
            w.write("/log", serialize_message(String(data="step %d" % i)), 1_000_000_000 + 1000 * i + 1)
        i += 1
    for _ in range(n_flush):
        one()
    w.flush()
    print("FLUSHED", w.flushed_message_count, flush=True)
    for _ in range(n_more):   # these stay in the open chunk (and some in auto-flushed chunks)
        one()
    print("WRITTEN", w.message_count, w.flushed_message_count, flush=True)
    time.sleep(60)            # killed here, never closed
    """
)


def run_and_kill(
    tmp_path: Path, n_flush: int, n_more: int, compression: str = "none"
) -> tuple[Path, int, int, int]:
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    bag = tmp_path / "crashed"
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen(
        [sys.executable, str(script), str(bag), str(n_flush), str(n_more), compression],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        flushed_line = proc.stdout.readline().split()
        written_line = proc.stdout.readline().split()
        assert flushed_line[0] == "FLUSHED" and written_line[0] == "WRITTEN", (flushed_line, written_line)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    return bag, int(flushed_line[1]), int(written_line[1]), int(written_line[2])


@pytest.mark.parametrize("compression", ["none", "zstd"])
def test_sigkill_then_recover(tmp_path: Path, compression: str) -> None:
    bag, flushed, written, flushed_at_kill = run_and_kill(tmp_path, 300, 97, compression)
    assert flushed >= 300 and written > flushed_at_kill >= flushed  # some messages were unflushed
    mcap_file = bag / "crashed_0.mcap"
    assert not (bag / "metadata.yaml").exists()

    before = check_bag(bag)
    assert not before.finished and not before.ok
    assert before.message_count == flushed_at_kill  # every flushed chunk is readable as it is
    with pytest.raises(BagUnfinishedError):
        list(read_messages(bag))

    rep = recover_bag(bag)
    assert rep.finished and rep.ok, rep.problems
    assert rep.recovered_from == bag / "crashed_0.mcap.unfinished" and rep.recovered_from.exists()
    assert mcap_file.exists()
    assert rep.message_count >= flushed
    assert rep.message_count == flushed_at_kill
    assert rep.custom_data == {"scenario": "seed: 000\nspin_rate_rpm: 10"}
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == rep.message_count and info["custom_data"] == rep.custom_data

    with AnyReader([bag]) as reader:
        stamps = [
            reader.deserialize(raw, c.msgtype).header.stamp.sec
            for c, _, raw in reader.messages()
            if c.topic == "/torque"
        ]
        assert len(list(reader.messages())) == rep.message_count
    # the recovered messages are a gap-free prefix of what was written
    assert stamps == list(range(len(stamps)))
    assert len(list(read_messages(bag))) == rep.message_count
    # recovering again is a no-op on a finished bag
    again = recover_bag(bag)
    assert again.ok and again.message_count == rep.message_count and again.recovered_from is None


def test_truncated_mid_chunk(tmp_path: Path) -> None:
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    from spacecraft_sim.bag.scan import _read_summary

    bag = tmp_path / "trunc"
    with BagWriter(bag, chunk_size=1000, custom_data={"k": "v"}) as w:
        w.add_topic("/a", "std_msgs/msg/String")
        for i in range(500):
            w.write("/a", serialize_message(String(data=f"message number {i}")), 10 + i)
    assert check_bag(bag).ok
    mcap_file = bag / "trunc_0.mcap"
    data = mcap_file.read_bytes()
    with open(mcap_file, "rb") as f:
        chunks = _read_summary(f, len(data)).chunks
    assert len(chunks) > 5
    # cut in the middle of the 4th chunk and drop metadata.yaml, like a crash during a chunk write
    cut = chunks[3].offset + chunks[3].length // 2
    mcap_file.write_bytes(data[:cut])
    (bag / "metadata.yaml").unlink()
    in_first_three = chunks[2].end - 10 + 1  # log times are 10, 11, ... in chunk order

    torn = check_bag(bag)
    assert not torn.finished and torn.message_count == in_first_three
    assert torn.lost_bytes == cut - chunks[3].offset
    rep = recover_bag(bag)
    assert rep.ok, rep.problems
    assert rep.message_count == in_first_three
    assert rep.start_time_ns == 10 and rep.end_time_ns == chunks[2].end
    assert rep.custom_data == {"k": "v"}
    assert rep.lost_bytes == cut - chunks[3].offset
    assert rep.recovered_from is not None and rep.recovered_from.stat().st_size == cut
    with AnyReader([bag]) as reader:
        got = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()]
    assert got == [f"message number {i}" for i in range(in_first_three)]


def test_torn_chunk_with_bad_crc_is_dropped(tmp_path: Path) -> None:
    from spacecraft_sim.bag.scan import _read_summary

    bag = tmp_path / "crc"
    with BagWriter(bag, chunk_size=500) as w:
        w.add_topic("/a", "std_msgs/msg/String")
        for i in range(200):
            w.write("/a", b"\x00\x01\x00\x00\x06\x00\x00\x00hello\x00", i)
    mcap_file = bag / "crc_0.mcap"
    data = bytearray(mcap_file.read_bytes())
    with open(mcap_file, "rb") as f:
        chunks = _read_summary(f, len(data)).chunks
    # corrupt a byte inside chunk 2's records and cut the file after chunk 4 (no footer)
    data[chunks[2].offset + chunks[2].length - 3] ^= 0xFF
    mcap_file.write_bytes(bytes(data[: chunks[4].offset + chunks[4].length]))
    (bag / "metadata.yaml").unlink()
    torn = check_bag(bag)
    assert any("CRC" in p for p in torn.problems)
    rep = recover_bag(bag)
    assert rep.ok, rep.problems
    # the damaged chunk (intact framing, bad CRC) is skipped; chunks 0, 1, 3, 4 survive
    lost = chunks[2].end - chunks[2].start + 1
    assert rep.message_count == chunks[4].end + 1 - lost == torn.message_count
    assert rep.chunk_count >= 1 and any("CRC" in n for n in rep.notes)
    times = [t for _, _, t, _ in read_messages(bag)]
    assert times == [t for t in range(chunks[4].end + 1) if not chunks[2].start <= t <= chunks[2].end]


def test_recover_rewrites_missing_metadata_yaml(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "b", custom_data={"scenario": "x"}) as w:
        w.add_topic("/a", "std_msgs/msg/String")
        w.write("/a", b"\x00\x01\x00\x00\x02\x00\x00\x00x\x00", 5)
    (tmp_path / "b" / "metadata.yaml").unlink()
    assert not check_bag(tmp_path / "b").ok
    rep = recover_bag(tmp_path / "b")
    assert rep.ok and rep.custom_data == {"scenario": "x"} and rep.recovered_from is None
    with AnyReader([tmp_path / "b"]) as r:
        assert r.message_count == 1


CHILD_LOOP = textwrap.dedent(
    """
    import sys
    from spacecraft_sim.bag import BagWriter
    w = BagWriter(sys.argv[1], chunk_size=4096, chunk_interval_s=0.01)
    w.add_topic("/a", "std_msgs/msg/String")
    payload = b"\\x00\\x01\\x00\\x00\\x05\\x00\\x00\\x00" + b"abcd\\x00" + b"\\x00" * 87
    i = 0
    while True:   # never closes: killed while writing
        w.write("/a", payload, i)
        i += 1
        if i % 500 == 0:
            print(w.flushed_message_count, flush=True)
    """
)


def test_sigkill_while_writing(tmp_path: Path) -> None:
    script = tmp_path / "loop.py"
    script.write_text(CHILD_LOOP)
    bag = tmp_path / "live"
    proc = subprocess.Popen(
        [sys.executable, str(script), str(bag)],
        stdout=subprocess.PIPE,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(REPO)),
    )
    try:
        flushed = 0
        while flushed < 20_000:
            line = proc.stdout.readline()
            assert line, "writer died"
            flushed = int(line)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    rep = recover_bag(bag)
    assert rep.ok, rep.problems
    assert rep.message_count >= flushed
    with AnyReader([bag]) as reader:
        times = [t for _, t, _ in reader.messages()]
    assert times == list(range(rep.message_count))
