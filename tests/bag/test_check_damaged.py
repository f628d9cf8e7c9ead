"""check_bag / recover_bag on files damaged inside records (not only torn at the end)."""

from __future__ import annotations

import struct
from pathlib import Path

from spacecraft_sim.bag import BagWriter, check_bag, read_messages, recover_bag
from spacecraft_sim.bag.scan import _read_summary

PAYLOAD = b"\x00\x01\x00\x00\x06\x00\x00\x00hello\x00"


def _bag(tmp_path: Path, name: str, compression: str | None = None):
    bag = tmp_path / name
    with BagWriter(bag, chunk_size=500, compression=compression, custom_data={"k": "v"}) as w:
        w.add_topic("/a", "std_msgs/msg/String")
        for i in range(200):
            w.write("/a", PAYLOAD, i)
    mcap_file = bag / f"{name}_0.mcap"
    data = bytearray(mcap_file.read_bytes())
    with open(mcap_file, "rb") as f:
        s = _read_summary(f, len(data))
    return bag, mcap_file, data, s


def _unfinished(bag: Path, mcap_file: Path, data: bytearray, end: int) -> None:
    mcap_file.write_bytes(bytes(data[:end]))
    (bag / "metadata.yaml").unlink()


def test_damaged_chunk_header_skips_only_that_chunk(tmp_path: Path) -> None:
    bag, mcap_file, data, s = _bag(tmp_path, "hdr", "zstd")
    chunks = s.chunks
    # Chunk body: start u64, end u64, size u64, crc u32, compression (u32 length + "zstd"), ...
    data[chunks[2].offset + 9 + 28 + 4 + 3] ^= 0x01  # "zstd" -> "zste": unknown compression
    _unfinished(bag, mcap_file, data, chunks[4].offset + chunks[4].length)
    rep = recover_bag(bag)
    assert rep.ok, rep.problems
    lost = chunks[2].end - chunks[2].start + 1
    assert rep.message_count == chunks[4].end + 1 - lost
    assert any(f"chunk at offset {chunks[2].offset} skipped" in n for n in rep.notes)
    times = [t for _, _, t, _ in read_messages(bag)]
    assert times == [t for t in range(chunks[4].end + 1) if not chunks[2].start <= t <= chunks[2].end]


def test_damaged_length_inside_a_record_does_not_desync_the_walk(tmp_path: Path) -> None:
    """A length field *inside* a record must not make the scan read on into the next records:
    the record's own framing length decides where the next one starts."""
    bag, mcap_file, data, s = _bag(tmp_path, "len")
    chunks = s.chunks
    # the MessageIndex after chunk 1: opcode, length, channel_id u16, records_length u32
    mi = chunks[1].offset + chunks[1].length
    assert data[mi] == 0x07
    struct.pack_into("<I", data, mi + 9 + 2, 0xFFFFFF00)
    # chunk 3's compressed-data length (uncompressed chunk): claims far more than the record holds
    struct.pack_into("<Q", data, chunks[3].offset + 9 + 28 + 4, 2**40)
    _unfinished(bag, mcap_file, data, chunks[5].offset + chunks[5].length)
    torn = check_bag(bag)
    assert not torn.finished and torn.lost_bytes == 0
    rep = recover_bag(bag)
    assert rep.ok, rep.problems
    assert rep.message_count == chunks[5].end + 1  # chunk 3's records are whole and CRC-checked
    assert [t for _, _, t, _ in read_messages(bag)] == list(range(chunks[5].end + 1))


def test_check_bag_reports_a_damaged_metadata_record(tmp_path: Path) -> None:
    bag, mcap_file, data, s = _bag(tmp_path, "meta")
    last = s.summary.metadata_indexes[-1]
    data[last.offset + last.length - 40] = 0xFF  # not UTF-8, inside the YAML text
    mcap_file.write_bytes(bytes(data))
    rep = check_bag(bag)  # never raises for a damaged file
    assert not rep.ok
    assert any("metadata index points to an unreadable record" in p for p in rep.problems)
    assert any(f"at offset {last.offset}" in p for p in rep.problems)
    assert rep.message_count == 200


def test_zero_filled_tail_counts_as_lost(tmp_path: Path) -> None:
    """After a power loss a file can end in zeros where the last writes should be."""
    bag, mcap_file, data, s = _bag(tmp_path, "zeros")
    end = s.chunks[3].offset + s.chunks[3].length
    mcap_file.write_bytes(bytes(data[:end]) + bytes(4096))
    (bag / "metadata.yaml").unlink()
    torn = check_bag(bag)
    assert not torn.finished and torn.lost_bytes >= 4096
    rep = recover_bag(bag)
    assert rep.ok, rep.problems
    assert rep.message_count == s.chunks[3].end + 1
