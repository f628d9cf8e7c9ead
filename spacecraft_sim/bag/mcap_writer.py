"""The low-level streaming MCAP writer (one file, chunked, indexed, with its summary and footer):
the records of the MCAP format, written without the mcap library.  :class:`~.writer.BagWriter` writes
bags with it, and the recovery (:mod:`.recover`) writes the finished copy of a torn file."""

from __future__ import annotations

import os
import struct
import time
import zlib
from array import array
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

__all__ = ["DEFAULT_CHUNK_SIZE", "INT64_MAX", "LIBRARY", "MAGIC", "McapFileWriter"]

MAGIC = b"\x89MCAP0\r\n"
METADATA_VERSION = 9
DEFAULT_CHUNK_SIZE = 256 * 1024
LIBRARY = "spacecraft_sim.bag 1"
INT64_MAX = 2**63 - 1

# MCAP opcodes
OP_HEADER = 0x01
OP_FOOTER = 0x02
OP_SCHEMA = 0x03
OP_CHANNEL = 0x04
OP_MESSAGE = 0x05
OP_CHUNK = 0x06
OP_MESSAGE_INDEX = 0x07
OP_CHUNK_INDEX = 0x08
OP_STATISTICS = 0x0B
OP_METADATA = 0x0C
OP_METADATA_INDEX = 0x0D
OP_SUMMARY_OFFSET = 0x0E
OP_DATA_END = 0x0F

_MSG_HEAD = struct.Struct("<BQHIQQ")  # opcode, length, channel_id, sequence, log_time, publish_time
_REC_HEAD = struct.Struct("<BQ")


def _str(s: str) -> bytes:
    b = s.encode("utf-8")
    return struct.pack("<I", len(b)) + b


def _bytes32(b: bytes) -> bytes:
    return struct.pack("<I", len(b)) + b


def _str_map(m: Mapping[str, str]) -> bytes:
    body = b"".join(_str(k) + _str(v) for k, v in m.items())
    return _bytes32(body)


def _record(op: int, body: bytes) -> bytes:
    return _REC_HEAD.pack(op, len(body)) + body


def _compressor(compression: str | None, level: int | None) -> tuple[str, Callable[[bytes], bytes] | None]:
    if compression in (None, "", "none"):
        return "", None
    if compression == "zstd":
        try:
            from compression import zstd  # type: ignore[import-not-found]  # Python >= 3.14
        except ImportError:
            from backports import zstd  # type: ignore[import-not-found,no-redef,unused-ignore]
        lvl = 1 if level is None else level
        return "zstd", lambda data: zstd.compress(data, level=lvl)
    if compression == "lz4":
        import lz4.frame  # type: ignore[import-untyped]

        lvl = 0 if level is None else level
        return "lz4", lambda data: lz4.frame.compress(data, compression_level=lvl)
    raise ValueError(f"unsupported chunk compression {compression!r} (use None, 'zstd' or 'lz4')")


class McapFileWriter:
    """Low-level streaming MCAP writer (one file, chunked, indexed). Used by :class:`BagWriter`
    and by the recovery in :mod:`spacecraft_sim.bag.recover`."""

    def __init__(
        self,
        file_path: str | os.PathLike[str],
        *,
        compression: str | None = None,
        compression_level: int | None = None,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        chunk_interval_s: float | None = 1.0,
        fsync: bool = False,
        profile: str = "ros2",
        library: str = LIBRARY,
    ) -> None:
        if chunk_size <= 0:
            raise ValueError("chunk_size must be positive")
        self.file_path = Path(file_path)
        self._compression, self._compress = _compressor(compression, compression_level)
        self._chunk_size = int(chunk_size)
        self._interval = chunk_interval_s
        self._fsync = fsync
        self._f = open(self.file_path, "xb")  # noqa: SIM115 -- closed in close()
        self._pos = 0
        self._crc = 0
        self._schemas: list[bytes] = []  # serialized Schema records, for the summary
        self._channels: list[bytes] = []
        self._schema_count = 0
        self._channel_count = 0
        self._counts = [0]  # message count per channel id (index 0 unused)
        self._chunk_indexes: list[bytes] = []
        self._metadata_indexes: list[bytes] = []
        self._metadata_count = 0
        self._start = INT64_MAX
        self._end = 0
        self._flushed = 0
        self._closed = False
        self._new_chunk()
        self._raw_write(MAGIC + _record(OP_HEADER, _str(profile) + _str(library)))
        self._f.flush()

    # -- low level ----------------------------------------------------------------------------
    def _raw_write(self, data: bytes) -> None:
        self._f.write(data)
        self._crc = zlib.crc32(data, self._crc)
        self._pos += len(data)

    def _new_chunk(self) -> None:
        self._buf = bytearray()
        self._idx: dict[int, array[int]] = {}
        self._unsorted: set[int] = set()
        self._cmin = INT64_MAX
        self._cmax = -1
        self._t0 = time.monotonic()

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        self._check_open()
        self._schema_count += 1
        sid = self._schema_count
        rec = _record(OP_SCHEMA, struct.pack("<H", sid) + _str(name) + _str(encoding) + _bytes32(data))
        self._schemas.append(rec)
        self._raw_write(rec)
        self._f.flush()
        return sid

    def add_channel(
        self, topic: str, schema_id: int, message_encoding: str, metadata: Mapping[str, str]
    ) -> int:
        self._check_open()
        if self._channel_count >= 0xFFFF:
            raise ValueError("MCAP allows at most 65535 channels")
        self._channel_count += 1
        cid = self._channel_count
        body = struct.pack("<HH", cid, schema_id) + _str(topic) + _str(message_encoding) + _str_map(metadata)
        rec = _record(OP_CHANNEL, body)
        self._channels.append(rec)
        self._counts.append(0)
        self._raw_write(rec)
        self._f.flush()
        return cid

    def add_metadata(self, name: str, metadata: Mapping[str, str]) -> None:
        """Write a Metadata record (outside chunks, immediately flushed)."""
        self._check_open()
        rec = _record(OP_METADATA, _str(name) + _str_map(metadata))
        self._metadata_indexes.append(
            _record(OP_METADATA_INDEX, struct.pack("<QQ", self._pos, len(rec)) + _str(name))
        )
        self._metadata_count += 1
        self._raw_write(rec)
        self._f.flush()

    def write(
        self, channel_id: int, data: bytes, log_time: int, publish_time: int, sequence: int = 0
    ) -> None:
        # validate before mutating anything: a bad argument must not leave a torn record behind
        head = _MSG_HEAD.pack(OP_MESSAGE, 22 + len(data), channel_id, sequence, log_time, publish_time)
        self._counts[channel_id] += 1  # IndexError for a channel that was never added
        buf = self._buf
        off = len(buf)
        buf += head
        try:
            buf += data
        except TypeError:
            del buf[off:]
            self._counts[channel_id] -= 1
            raise
        idx = self._idx.get(channel_id)
        if idx is None:
            idx = self._idx[channel_id] = array("Q")
        elif log_time < idx[-2]:
            self._unsorted.add(channel_id)
        idx.append(log_time)
        idx.append(off)
        # plain comparisons: cheaper than min()/max() calls on this hot path
        if log_time < self._cmin:  # noqa: PLR1730
            self._cmin = log_time
        if log_time > self._cmax:  # noqa: PLR1730
            self._cmax = log_time
        if len(buf) >= self._chunk_size or (
            self._interval is not None and time.monotonic() - self._t0 > self._interval
        ):
            self.flush()

    def flush(self) -> None:
        """Write the open chunk (if any) and its message indexes, and flush the file."""
        if self._closed or not self._buf:
            return
        data = bytes(self._buf)
        crc = zlib.crc32(data)
        payload = self._compress(data) if self._compress else data
        head = struct.pack("<QQQI", self._cmin, self._cmax, len(data), crc) + _str(self._compression)
        chunk = (
            _REC_HEAD.pack(OP_CHUNK, len(head) + 8 + len(payload)) + head + struct.pack("<Q", len(payload))
        )
        chunk_start = self._pos
        chunk_length = len(chunk) + len(payload)
        parts = [chunk, payload]
        offsets = []
        pos = chunk_start + chunk_length
        for cid in sorted(self._idx):
            idx = self._idx[cid]
            if cid in self._unsorted:
                pairs = sorted(zip(idx[0::2], idx[1::2], strict=True))
                idx = array("Q", [v for p in pairs for v in p])
            entries = idx.tobytes() if _LITTLE else struct.pack(f"<{len(idx)}Q", *idx)
            rec = (
                _REC_HEAD.pack(OP_MESSAGE_INDEX, 6 + len(entries))
                + struct.pack("<HI", cid, len(entries))
                + entries
            )
            offsets.append(struct.pack("<HQ", cid, pos))
            parts.append(rec)
            pos += len(rec)
        index_length = pos - chunk_start - chunk_length
        self._chunk_indexes.append(
            _record(
                OP_CHUNK_INDEX,
                struct.pack("<QQQQ", self._cmin, self._cmax, chunk_start, chunk_length)
                + _bytes32(b"".join(offsets))
                + struct.pack("<Q", index_length)
                + _str(self._compression)
                + struct.pack("<QQ", len(payload), len(data)),
            )
        )
        self._start = min(self._start, self._cmin)
        self._end = max(self._end, self._cmax)
        for p in parts:
            self._raw_write(p)
        self._f.flush()
        if self._fsync:
            os.fsync(self._f.fileno())
        self._flushed = sum(self._counts)
        self._new_chunk()

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f"{self.file_path} is closed")

    @property
    def closed(self) -> bool:
        return self._closed

    def message_count(self) -> int:
        return sum(self._counts)

    @property
    def flushed_message_count(self) -> int:
        """Messages in chunks already handed to the operating system (survive a kill)."""
        return self._flushed

    def channel_counts(self) -> list[int]:
        """Message count per channel id (index 0 unused)."""
        return list(self._counts)

    def time_range(self) -> tuple[int, int] | None:
        """(first, last) log time over everything written so far, or None."""
        start, end = self._start, self._end
        if self._buf:
            start, end = min(start, self._cmin), max(end, self._cmax)
        return None if start == INT64_MAX else (start, end)

    def close(self, final_metadata: Sequence[tuple[str, Mapping[str, str]]] = ()) -> None:
        """Finish the file: last chunk, ``final_metadata`` records, DataEnd, summary, footer."""
        if self._closed:
            return
        try:
            self.flush()
            for name, meta in final_metadata:
                self.add_metadata(name, meta)
            self._raw_write(_record(OP_DATA_END, struct.pack("<I", self._crc)))
            summary_start = self._pos
            groups: list[tuple[int, bytes]] = []
            count = self.message_count()
            has_msgs = self._start != INT64_MAX
            stats_counts = b"".join(
                struct.pack("<HQ", cid, n) for cid, n in enumerate(self._counts) if cid and n
            )
            stats = _record(
                OP_STATISTICS,
                struct.pack(
                    "<QHIIIIQQ",
                    count,
                    self._schema_count,
                    self._channel_count,
                    0,
                    self._metadata_count,
                    len(self._chunk_indexes),
                    self._start if has_msgs else 0,
                    self._end if has_msgs else 0,
                )
                + _bytes32(stats_counts),
            )
            for op, recs in (
                (OP_SCHEMA, self._schemas),
                (OP_CHANNEL, self._channels),
                (OP_STATISTICS, [stats]),
                (OP_CHUNK_INDEX, self._chunk_indexes),
                (OP_METADATA_INDEX, self._metadata_indexes),
            ):
                if recs:
                    groups.append((op, b"".join(recs)))
            summary = bytearray()
            offsets = bytearray()
            for op, blob in groups:
                offsets += _record(
                    OP_SUMMARY_OFFSET, struct.pack("<BQQ", op, summary_start + len(summary), len(blob))
                )
                summary += blob
            summary_offset_start = summary_start + len(summary)
            summary += offsets
            footer_head = struct.pack("<BQQQ", OP_FOOTER, 20, summary_start, summary_offset_start)
            summary_crc = zlib.crc32(footer_head, zlib.crc32(summary))
            self._f.write(bytes(summary) + footer_head + struct.pack("<I", summary_crc) + MAGIC)
            self._f.flush()
            if self._fsync:
                os.fsync(self._f.fileno())
        finally:
            self._closed = True
            self._buf = None  # type: ignore[assignment]  # a write after close fails loudly
            self._f.close()

    def abort(self) -> None:
        """Close the file handle without finishing it (leaves an unfinished MCAP); the open chunk
        is dropped, and an error of the close itself (a full disk refusing the buffered tail) is
        swallowed: the file keeps every chunk written before."""
        if not self._closed:
            self._closed = True
            self._buf = None  # type: ignore[assignment]
            try:
                self._f.close()
            except OSError:
                pass


_LITTLE = struct.pack("=H", 1) == struct.pack("<H", 1)
