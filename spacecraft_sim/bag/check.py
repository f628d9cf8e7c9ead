"""Check, recover and read rosbag2 MCAP bags without ROS.

* :func:`check_bag` -- parse the MCAP (framing, chunks and their CRCs, schemas, channels), compare
  its summary (statistics, chunk indexes) and ``metadata.yaml`` with what the data section really
  holds, and say whether the file is finished (has summary and footer).
* :func:`recover_bag` -- for a file left unfinished by a killed writer: read every complete record
  (a chunk counts only if it is whole and its CRC matches), write a finished MCAP and
  ``metadata.yaml`` from it, keep the original as ``<file>.mcap.unfinished``.
* :func:`read_messages` -- ``(topic, type_name, log_time_ns, cdr_bytes)`` in log-time order,
  streaming chunk by chunk (memory bounded by the chunks that overlap in time).

The MCAP parsing is done here by hand over the record framing (opcode u8, length u64, body) so
that truncated files are handled and zstd/lz4 chunks need no extra package beyond those rosbags
uses (``backports.zstd``/``compression.zstd`` and ``lz4``).
"""

from __future__ import annotations

import heapq
import os
import struct
import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import yaml

from .qos import dump_yaml_cpp
from .writer import (
    INT64_MAX,
    MAGIC,
    OP_CHANNEL,
    OP_CHUNK,
    OP_CHUNK_INDEX,
    OP_DATA_END,
    OP_FOOTER,
    OP_HEADER,
    OP_MESSAGE,
    OP_METADATA,
    OP_METADATA_INDEX,
    OP_SCHEMA,
    OP_STATISTICS,
    McapFileWriter,
    bag_metadata,
    write_metadata_yaml,
)

__all__ = ["BagReport", "BagUnfinishedError", "TopicReport", "check_bag", "read_messages", "recover_bag"]

UNFINISHED_SUFFIX = ".unfinished"


class BagUnfinishedError(RuntimeError):
    """The MCAP file has no summary/footer (writer killed); run :func:`recover_bag`."""


class McapFormatError(ValueError):
    """A record could not be parsed."""


# ------------------------------------------------------------------------------------------------
# record parsing


@dataclass
class _Schema:
    id: int
    name: str
    encoding: str
    data: bytes


@dataclass
class _Channel:
    id: int
    schema_id: int
    topic: str
    message_encoding: str
    metadata: dict[str, str]


@dataclass
class _ChunkIndex:
    start: int
    end: int
    offset: int
    length: int
    channels: tuple[int, ...]
    compression: str
    compressed_size: int
    uncompressed_size: int


@dataclass
class _Summary:
    schemas: dict[int, _Schema] = field(default_factory=dict)
    channels: dict[int, _Channel] = field(default_factory=dict)
    statistics: dict[str, Any] | None = None
    chunks: list[_ChunkIndex] = field(default_factory=list)
    metadata_offsets: list[tuple[int, int, str]] = field(default_factory=list)
    crc_ok: bool | None = None


class _Buf:
    """Cursor over a bytes-like object."""

    __slots__ = ("b", "p")

    def __init__(self, b: bytes | memoryview, p: int = 0) -> None:
        self.b = b
        self.p = p

    def u8(self) -> int:
        v = self.b[self.p]
        self.p += 1
        return v

    def u16(self) -> int:
        (v,) = struct.unpack_from("<H", self.b, self.p)
        self.p += 2
        return v

    def u32(self) -> int:
        (v,) = struct.unpack_from("<I", self.b, self.p)
        self.p += 4
        return v

    def u64(self) -> int:
        (v,) = struct.unpack_from("<Q", self.b, self.p)
        self.p += 8
        return v

    def raw(self, n: int) -> bytes:
        if self.p + n > len(self.b):
            raise McapFormatError("field runs past the end of its record")
        v = bytes(self.b[self.p : self.p + n])
        self.p += n
        return v

    def str(self) -> str:
        return self.raw(self.u32()).decode("utf-8")

    def str_map(self) -> dict[str, str]:
        end = self.u32() + self.p
        out = {}
        while self.p < end:
            k = self.str()
            out[k] = self.str()
        return out


def _parse_schema(body: bytes | memoryview) -> _Schema:
    b = _Buf(body)
    return _Schema(b.u16(), b.str(), b.str(), b.raw(b.u32()))


def _parse_channel(body: bytes | memoryview) -> _Channel:
    b = _Buf(body)
    return _Channel(b.u16(), b.u16(), b.str(), b.str(), b.str_map())


def _parse_metadata(body: bytes | memoryview) -> tuple[str, dict[str, str]]:
    b = _Buf(body)
    return b.str(), b.str_map()


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == "":
        out = data
    elif compression == "zstd":
        try:
            from compression import zstd  # type: ignore[import-not-found]
        except ImportError:
            from backports import zstd  # type: ignore[import-not-found,no-redef]
        out = zstd.decompress(data)
    elif compression == "lz4":
        import lz4.frame  # type: ignore[import-untyped]

        out = lz4.frame.decompress(data)
    else:
        raise McapFormatError(f"unsupported chunk compression {compression!r}")
    if len(out) != size:
        raise McapFormatError(f"chunk decompressed to {len(out)} bytes, expected {size}")
    return out


def _parse_chunk(body: bytes | memoryview) -> tuple[int, int, bytes]:
    """Chunk record body -> (start, end, uncompressed records). Checks size and CRC."""
    b = _Buf(body)
    start, end, size, crc = b.u64(), b.u64(), b.u64(), b.u32()
    compression = b.str()
    n = b.u64()
    data = _decompress(compression, b.raw(n), size)
    if crc and zlib.crc32(data) != crc:
        raise McapFormatError("chunk CRC mismatch")
    return start, end, data


_MSG = struct.Struct("<HIQQ")


def _chunk_records(data: bytes) -> Iterator[tuple[int, int, int]]:
    """(opcode, body start, body end) of the records inside an uncompressed chunk."""
    p, n = 0, len(data)
    while p < n:
        if p + 9 > n:
            raise McapFormatError("record header runs past the end of the chunk")
        op, length = struct.unpack_from("<BQ", data, p)
        p += 9
        if p + length > n:
            raise McapFormatError("record runs past the end of the chunk")
        yield op, p, p + length
        p += length


def _read_exact(f: BinaryIO, offset: int, n: int) -> bytes:
    f.seek(offset)
    data = f.read(n)
    if len(data) != n:
        raise McapFormatError(f"file ends inside a record at offset {offset}")
    return data


def _read_header(f: BinaryIO) -> tuple[str, str, int]:
    """(profile, library, offset after header)."""
    head = f.read(8)
    if head != MAGIC:
        raise McapFormatError("not an MCAP file (bad magic)")
    op_len = f.read(9)
    if len(op_len) != 9:
        raise McapFormatError("file ends inside the header")
    op, length = struct.unpack("<BQ", op_len)
    if op != OP_HEADER:
        raise McapFormatError("first record is not a Header")
    b = _Buf(_read_exact(f, 17, length))
    return b.str(), b.str(), 17 + length


def _read_summary(f: BinaryIO, size: int) -> _Summary | None:
    """The summary section, or None if the file has no valid footer (unfinished)."""
    if size < 8 + 9 + 29 + 8:
        return None
    tail = _read_exact(f, size - 37, 37)
    if tail[-8:] != MAGIC or tail[0] != OP_FOOTER or struct.unpack_from("<Q", tail, 1)[0] != 20:
        return None
    summary_start, _summary_offset_start, summary_crc = struct.unpack_from("<QQI", tail, 9)
    footer_pos = size - 37
    s = _Summary()
    if summary_start == 0:
        return s
    if not 0 < summary_start <= footer_pos:
        return None
    blob = _read_exact(f, summary_start, footer_pos - summary_start)
    if summary_crc:
        crc = zlib.crc32(tail[:25], zlib.crc32(blob))
        s.crc_ok = crc == summary_crc
    p = 0
    while p < len(blob):
        op, length = struct.unpack_from("<BQ", blob, p)
        body = memoryview(blob)[p + 9 : p + 9 + length]
        p += 9 + length
        if op == OP_SCHEMA:
            sc = _parse_schema(body)
            s.schemas[sc.id] = sc
        elif op == OP_CHANNEL:
            ch = _parse_channel(body)
            s.channels[ch.id] = ch
        elif op == OP_STATISTICS:
            b = _Buf(body)
            st: dict[str, Any] = {
                "message_count": b.u64(),
                "schema_count": b.u16(),
                "channel_count": b.u32(),
                "attachment_count": b.u32(),
                "metadata_count": b.u32(),
                "chunk_count": b.u32(),
                "message_start_time": b.u64(),
                "message_end_time": b.u64(),
            }
            end = b.u32() + b.p
            counts = {}
            while b.p < end:
                cid = b.u16()
                counts[cid] = b.u64()
            st["channel_message_counts"] = counts
            s.statistics = st
        elif op == OP_CHUNK_INDEX:
            b = _Buf(body)
            start, end_t, offset, length_ = b.u64(), b.u64(), b.u64(), b.u64()
            mend = b.u32() + b.p
            chans = []
            while b.p < mend:
                chans.append(b.u16())
                b.u64()
            b.u64()  # message_index_length
            comp = b.str()
            s.chunks.append(_ChunkIndex(start, end_t, offset, length_, tuple(chans), comp, b.u64(), b.u64()))
        elif op == OP_METADATA_INDEX:
            b = _Buf(body)
            off, ln = b.u64(), b.u64()
            s.metadata_offsets.append((off, ln, b.str()))
    return s


@dataclass
class _ScanResult:
    schemas: dict[int, _Schema] = field(default_factory=dict)
    channels: dict[int, _Channel] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    start: int = INT64_MAX
    end: int = -1
    chunk_count: int = 0
    metadata: list[tuple[str, dict[str, str]]] = field(default_factory=list)
    data_end: bool = False
    data_crc_ok: bool | None = None
    good_end: int = 0  # offset after the last complete, valid top-level record
    error: str | None = None
    unknown_channel_messages: int = 0
    bad_chunks: list[str] = field(default_factory=list)


def _scan(
    f: BinaryIO,
    start: int,
    size: int,
    *,
    on_schema=None,
    on_channel=None,
    on_message=None,
    on_metadata=None,
    check_data_crc: bool = False,
) -> _ScanResult:
    """Walk the data section from ``start``, tolerating a truncated or torn tail.

    Stops at DataEnd, at the end of the file, or at the first record that is incomplete or
    invalid (then ``error`` says why). Callbacks see records in file order; a chunk's messages
    are delivered only after the whole chunk has been read and verified.
    """
    r = _ScanResult(good_end=start)
    crc = zlib.crc32(_read_exact(f, 0, start)) if check_data_crc else 0
    pos = start
    f.seek(pos)
    while True:
        head = f.read(9)
        if len(head) == 0:
            r.error = "file ends without DataEnd record"
            break
        if len(head) < 9:
            r.error = f"file ends inside a record header at offset {pos}"
            break
        op, length = struct.unpack("<BQ", head)
        if op == OP_DATA_END:
            body = f.read(length)
            if len(body) < length:
                r.error = f"file ends inside DataEnd at offset {pos}"
                break
            r.data_end = True
            (data_crc,) = struct.unpack_from("<I", body, 0) if length >= 4 else (0,)
            if check_data_crc and data_crc:
                r.data_crc_ok = data_crc == crc
            r.good_end = pos + 9 + length
            break
        if op in (OP_FOOTER, OP_HEADER) or op == 0 or length > size - pos - 9:
            r.error = (
                f"file ends inside record (opcode 0x{op:02x}, {length} bytes) at offset {pos}"
                if length > size - pos - 9
                else f"unexpected opcode 0x{op:02x} at offset {pos}"
            )
            break
        body = f.read(length)
        if len(body) < length:
            r.error = f"file ends inside record at offset {pos}"
            break
        try:
            if op == OP_SCHEMA:
                sc = _parse_schema(body)
                r.schemas[sc.id] = sc
                if on_schema:
                    on_schema(sc)
            elif op == OP_CHANNEL:
                ch = _parse_channel(body)
                r.channels[ch.id] = ch
                if on_channel:
                    on_channel(ch)
            elif op == OP_MESSAGE:
                cid, seq, lt, pt = _MSG.unpack_from(body, 0)
                _count(r, cid, lt)
                if on_message:
                    on_message(cid, seq, lt, pt, body[22:])
            elif op == OP_CHUNK:
                bad = False
                try:
                    _, _, data = _parse_chunk(body)
                except (McapFormatError, struct.error, ValueError, OSError) as exc:
                    # the framing is intact (the whole record is there): skip this chunk only
                    r.bad_chunks.append(f"chunk at offset {pos} skipped: {exc}")
                    data, bad = b"", True
                msgs = []
                for cop, b0, b1 in _chunk_records(data):
                    if cop == OP_MESSAGE:
                        if b1 - b0 < 22:
                            raise McapFormatError("message record too short")
                        msgs.append((*_MSG.unpack_from(data, b0), b0 + 22, b1))
                    elif cop == OP_SCHEMA:
                        sc = _parse_schema(memoryview(data)[b0:b1])
                        r.schemas[sc.id] = sc
                        if on_schema:
                            on_schema(sc)
                    elif cop == OP_CHANNEL:
                        ch = _parse_channel(memoryview(data)[b0:b1])
                        r.channels[ch.id] = ch
                        if on_channel:
                            on_channel(ch)
                if not bad:
                    r.chunk_count += 1
                for cid, seq, lt, pt, b0, b1 in msgs:
                    _count(r, cid, lt)
                    if on_message:
                        on_message(cid, seq, lt, pt, data[b0:b1])
            elif op == OP_METADATA:
                name, meta = _parse_metadata(body)
                r.metadata.append((name, meta))
                if on_metadata:
                    on_metadata(name, meta)
            # MessageIndex, Attachment, unknown opcodes: skipped
        except (McapFormatError, struct.error, UnicodeDecodeError, ValueError, OSError) as exc:
            r.error = f"invalid record (opcode 0x{op:02x}) at offset {pos}: {exc}"
            break
        if check_data_crc:
            crc = zlib.crc32(body, zlib.crc32(head, crc))
        pos += 9 + length
        r.good_end = pos
    return r


def _count(r: _ScanResult, cid: int, lt: int) -> None:
    if cid not in r.channels:
        r.unknown_channel_messages += 1
    r.counts[cid] = r.counts.get(cid, 0) + 1
    r.start = min(r.start, lt)
    r.end = max(r.end, lt)


# ------------------------------------------------------------------------------------------------
# reports


@dataclass
class TopicReport:
    name: str
    type: str
    message_count: int
    type_description_hash: str
    offered_qos_profiles: list[dict[str, Any]]
    schema_ok: bool


@dataclass
class BagReport:
    """Result of :func:`check_bag` / :func:`recover_bag`."""

    path: Path  #: bag folder
    mcap_path: Path
    finished: bool  #: the MCAP has a footer and summary
    message_count: int  #: messages actually found in the data section
    topics: dict[str, TopicReport]
    start_time_ns: int | None
    end_time_ns: int | None
    chunk_count: int
    profile: str
    library: str
    metadata_yaml: bool  #: metadata.yaml present and parsed
    custom_data: dict[str, str]
    ros_distro: str | None
    problems: list[str] = field(default_factory=list)
    recovered_from: Path | None = None  #: the kept original, after a recovery
    lost_bytes: int = 0  #: bytes of the (original) file after its last complete record
    notes: list[str] = field(default_factory=list)  #: informational (e.g. what a recovery kept)

    @property
    def ok(self) -> bool:
        """Finished and consistent (no problems found)."""
        return self.finished and not self.problems

    def message_counts(self) -> dict[str, int]:
        return {name: t.message_count for name, t in self.topics.items()}

    def __str__(self) -> str:
        state = "finished" if self.finished else "UNFINISHED"
        span = (
            f", t = {self.start_time_ns} .. {self.end_time_ns} ns" if self.start_time_ns is not None else ""
        )
        verdict = "OK" if self.ok else "NOT OK"
        head = f"{self.mcap_path}: {state}, {verdict}, {self.message_count} messages in {self.chunk_count} chunks"
        lines = [head + span]
        lines += [f"  {t.name} [{t.type}]: {t.message_count}" for t in self.topics.values()]
        if self.recovered_from is not None:
            lines.append(f"  original kept as {self.recovered_from} ({self.lost_bytes} bytes lost)")
        lines += [f"  note: {n}" for n in self.notes]
        lines += [f"  problem: {p}" for p in self.problems]
        return "\n".join(lines)


def _resolve(path: str | os.PathLike[str]) -> tuple[Path, Path]:
    p = Path(path)
    if p.is_file():
        return p.parent, p
    if not p.is_dir():
        raise FileNotFoundError(f"no bag at {p}")
    meta = p / "metadata.yaml"
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text(encoding="utf-8"))["rosbag2_bagfile_information"]
            files = [Path(x).name for x in info["relative_file_paths"]]
        except (yaml.YAMLError, KeyError, TypeError) as exc:
            files = []
            _ = exc
        if len(files) > 1:
            raise NotImplementedError(
                f"{p} is a split bag ({len(files)} files); only single-file bags are handled"
            )
        if files and (p / files[0]).is_file():
            return p, p / files[0]
    cands = sorted(p.glob("*.mcap"))
    if len(cands) == 1:
        return p, cands[0]
    if not cands:
        raise FileNotFoundError(f"no .mcap file in {p}")
    raise NotImplementedError(f"{p} holds several .mcap files: {[c.name for c in cands]}")


def _load_metadata_yaml(bag_dir: Path) -> tuple[dict[str, Any] | None, str | None]:
    meta = bag_dir / "metadata.yaml"
    if not meta.is_file():
        return None, None
    try:
        info = yaml.safe_load(meta.read_text(encoding="utf-8"))["rosbag2_bagfile_information"]
        if not isinstance(info, dict):
            raise TypeError("rosbag2_bagfile_information is not a map")
        return info, None
    except (yaml.YAMLError, KeyError, TypeError) as exc:
        return None, f"metadata.yaml unreadable: {exc}"


def _qos_list(ch: _Channel) -> list[dict[str, Any]]:
    s = ch.metadata.get("offered_qos_profiles", "")
    try:
        v = yaml.safe_load(s) if s else []
    except yaml.YAMLError:
        return []
    return v if isinstance(v, list) else []


def _rosbag2_info(metadata: Iterable[tuple[str, dict[str, str]]]) -> list[dict[str, Any]]:
    out = []
    for name, meta in metadata:
        if name == "rosbag2" and meta.get("serialized_metadata"):
            try:
                d = yaml.safe_load(meta["serialized_metadata"])
            except yaml.YAMLError:
                continue
            if isinstance(d, dict):
                out.append(d)
    return out


def check_bag(path: str | os.PathLike[str]) -> BagReport:
    """Open the bag (folder or .mcap file) and verify it; never raises for a damaged file."""
    bag_dir, mcap_path = _resolve(path)
    problems: list[str] = []
    size = mcap_path.stat().st_size
    with open(mcap_path, "rb") as f:
        try:
            profile, library, start = _read_header(f)
        except (McapFormatError, struct.error) as exc:
            return BagReport(
                bag_dir, mcap_path, False, 0, {}, None, None, 0, "", "", False, {}, None, [str(exc)]
            )
        if profile != "ros2":
            problems.append(f"MCAP profile is {profile!r}, not 'ros2'")
        try:
            summary = _read_summary(f, size)
        except (McapFormatError, struct.error, UnicodeDecodeError, ValueError) as exc:
            problems.append(f"summary section unreadable: {exc}")
            summary = None
        scan = _scan(f, start, size, check_data_crc=True)
        metadata_records = scan.metadata
        if summary is not None and summary.metadata_offsets:
            metadata_records = []
            for off, ln, name in summary.metadata_offsets:
                try:
                    rec = _read_exact(f, off, ln)
                    metadata_records.append(_parse_metadata(memoryview(rec)[9:]))
                except (McapFormatError, struct.error) as exc:
                    problems.append(f"metadata index points to an unreadable record: {exc}")
    finished = summary is not None and scan.data_end
    if summary is None:
        problems.append("MCAP is unfinished: no footer/summary (writer did not close it)")
    if scan.error and not (summary is not None and scan.data_end):
        problems.append(f"data section: {scan.error}")
    if scan.data_crc_ok is False:
        problems.append("data section CRC mismatch")
    problems.extend(scan.bad_chunks)
    if scan.unknown_channel_messages:
        problems.append(f"{scan.unknown_channel_messages} messages on channels without a Channel record")

    schemas = dict(scan.schemas)
    channels = dict(scan.channels)
    if summary is not None:
        if summary.crc_ok is False:
            problems.append("summary CRC mismatch")
        for sid, sc in summary.schemas.items():
            if sid in schemas and schemas[sid] != sc:
                problems.append(f"schema {sid} differs between data section and summary")
            schemas.setdefault(sid, sc)
        for cid, ch in summary.channels.items():
            if cid in channels and channels[cid] != ch:
                problems.append(f"channel {cid} differs between data section and summary")
            channels.setdefault(cid, ch)
        missing = set(scan.channels) - set(summary.channels)
        if missing:
            problems.append(f"channels {sorted(missing)} missing from the summary")
        st = summary.statistics
        total = sum(scan.counts.values())
        if st is None:
            problems.append("summary has no Statistics record")
        else:
            if st["message_count"] != total:
                problems.append(
                    f"statistics message_count {st['message_count']} != {total} messages in the file"
                )
            nonzero = {k: v for k, v in scan.counts.items() if v}
            if {k: v for k, v in st["channel_message_counts"].items() if v} != nonzero:
                problems.append(
                    f"statistics channel counts {st['channel_message_counts']} != counted {nonzero}"
                )
            if st["chunk_count"] != scan.chunk_count:
                problems.append(f"statistics chunk_count {st['chunk_count']} != {scan.chunk_count} chunks")
            if total and (st["message_start_time"], st["message_end_time"]) != (scan.start, scan.end):
                problems.append("statistics time range differs from the messages")
            if st["schema_count"] != len(schemas) or st["channel_count"] != len(channels):
                problems.append("statistics schema/channel counts differ from the records")
        if len(summary.chunks) != scan.chunk_count:
            problems.append(f"{len(summary.chunks)} chunk indexes for {scan.chunk_count} chunks")

    topics: dict[str, TopicReport] = {}
    for cid, ch in sorted(channels.items()):
        sc = schemas.get(ch.schema_id)
        schema_ok = sc is not None and sc.encoding == "ros2msg" and len(sc.data) > 0
        if sc is None:
            problems.append(f"topic {ch.topic}: schema {ch.schema_id} missing")
        elif not schema_ok:
            problems.append(f"topic {ch.topic}: schema {sc.name!r} empty or not ros2msg ({sc.encoding!r})")
        if ch.message_encoding != "cdr":
            problems.append(f"topic {ch.topic}: message encoding {ch.message_encoding!r}, not cdr")
        for key in ("offered_qos_profiles", "topic_type_hash"):
            if key not in ch.metadata:
                problems.append(f"topic {ch.topic}: channel metadata lacks {key!r}")
        if ch.topic in topics:
            problems.append(f"topic {ch.topic} has several channels")
        topics[ch.topic] = TopicReport(
            ch.topic,
            sc.name if sc else "",
            scan.counts.get(cid, 0),
            ch.metadata.get("topic_type_hash", ""),
            _qos_list(ch),
            schema_ok,
        )

    infos = _rosbag2_info(metadata_records)
    custom: dict[str, str] = {}
    distro = None
    if infos:
        custom = dict(infos[-1].get("custom_data") or {})
        distro = infos[-1].get("ros_distro")
    else:
        problems.append("no 'rosbag2' metadata record with serialized_metadata")
    total = sum(scan.counts.values())
    if finished and infos and infos[-1].get("message_count") != total:
        problems.append(
            f"final 'rosbag2' metadata record says {infos[-1].get('message_count')} messages, file has {total}"
        )

    info, err = _load_metadata_yaml(bag_dir)
    if err:
        problems.append(err)
    if info is None and err is None:
        problems.append("metadata.yaml missing")
    if info is not None:
        custom = dict(info.get("custom_data") or {})
        distro = info.get("ros_distro", distro)
        problems.extend(_compare_metadata_yaml(info, mcap_path.name, topics, total, scan))

    return BagReport(
        path=bag_dir,
        mcap_path=mcap_path,
        finished=finished,
        message_count=total,
        topics=topics,
        start_time_ns=scan.start if total else None,
        end_time_ns=scan.end if total else None,
        chunk_count=scan.chunk_count,
        profile=profile,
        library=library,
        metadata_yaml=info is not None,
        custom_data=custom,
        ros_distro=distro,
        problems=problems,
        lost_bytes=size - scan.good_end if not finished else 0,
    )


def _compare_metadata_yaml(
    info: dict[str, Any], file_name: str, topics: dict[str, TopicReport], total: int, scan: _ScanResult
) -> list[str]:
    p: list[str] = []
    try:
        if info.get("version") != 9:
            p.append(f"metadata.yaml version {info.get('version')} (expected 9)")
        if info.get("storage_identifier") != "mcap":
            p.append(f"metadata.yaml storage_identifier {info.get('storage_identifier')!r}")
        if [Path(x).name for x in info.get("relative_file_paths", [])] != [file_name]:
            p.append(
                f"metadata.yaml relative_file_paths {info.get('relative_file_paths')} != [{file_name!r}]"
            )
        if info.get("message_count") != total:
            p.append(f"metadata.yaml message_count {info.get('message_count')} != {total} in the file")
        start = info["starting_time"]["nanoseconds_since_epoch"]
        duration = info["duration"]["nanoseconds"]
        if total and (start, duration) != (scan.start, scan.end - scan.start):
            p.append(
                f"metadata.yaml starting_time/duration {start}/{duration} != {scan.start}/{scan.end - scan.start}"
            )
        seen = set()
        for t in info.get("topics_with_message_count", []):
            tm = t["topic_metadata"]
            name = tm["name"]
            seen.add(name)
            rep = topics.get(name)
            if rep is None:
                p.append(f"metadata.yaml topic {name} has no channel in the MCAP")
                continue
            if tm["type"] != rep.type:
                p.append(f"topic {name}: metadata.yaml type {tm['type']} != schema {rep.type}")
            if t["message_count"] != rep.message_count:
                p.append(
                    f"topic {name}: metadata.yaml count {t['message_count']} != {rep.message_count} in the file"
                )
            if tm.get("type_description_hash", "") != rep.type_description_hash:
                p.append(f"topic {name}: metadata.yaml type_description_hash differs from the channel's")
            if tm.get("serialization_format") != "cdr":
                p.append(f"topic {name}: serialization_format {tm.get('serialization_format')!r}")
            qos = tm.get("offered_qos_profiles", [])
            if isinstance(qos, str) and info.get("version", 9) <= 8:  # v4..v8 stored a YAML string
                try:
                    qos = yaml.safe_load(qos) or []
                except yaml.YAMLError:
                    qos = None
            if not isinstance(qos, list):
                p.append(f"topic {name}: offered_qos_profiles is not a sequence (version 9 layout)")
            elif qos != rep.offered_qos_profiles:
                p.append(f"topic {name}: metadata.yaml offered_qos_profiles differ from the channel's")
        for name in set(topics) - seen:
            p.append(f"topic {name} missing from metadata.yaml")
        files = info.get("files", [])
        if len(files) != 1 or Path(files[0]["path"]).name != file_name or files[0]["message_count"] != total:
            p.append("metadata.yaml files entry does not match the MCAP file")
    except (KeyError, TypeError, IndexError) as exc:
        p.append(f"metadata.yaml malformed: {exc!r}")
    return p


# ------------------------------------------------------------------------------------------------
# recovery


def _is_finished(mcap_path: Path) -> bool:
    with open(mcap_path, "rb") as f:
        try:
            _read_header(f)
            return _read_summary(f, mcap_path.stat().st_size) is not None
        except (McapFormatError, struct.error, UnicodeDecodeError, ValueError):
            return False


def recover_bag(path: str | os.PathLike[str], *, chunk_size: int | None = None) -> BagReport:
    """Make an unfinished bag readable again.

    A finished MCAP is left as it is (only a missing or wrong metadata.yaml is rewritten from the
    file). An unfinished one (no footer, possibly truncated mid-chunk) is read up to its last
    complete record; everything recovered (schemas, channels, messages of complete chunks, the
    ``rosbag2`` metadata: custom_data, ros_distro) is written to a new finished MCAP under the
    original name, plus metadata.yaml; the original is kept as ``<name>.mcap.unfinished``.
    """
    bag_dir, mcap_path = _resolve(path)
    if _is_finished(mcap_path):
        rep = check_bag(mcap_path)
        if rep.finished and (not rep.metadata_yaml or any("metadata.yaml" in x for x in rep.problems)):
            _rewrite_metadata_yaml(rep)
            rep = check_bag(mcap_path)
        return rep

    tmp = mcap_path.with_name(mcap_path.name + ".recovering")
    if tmp.exists():
        tmp.unlink()
    size = mcap_path.stat().st_size
    with open(mcap_path, "rb") as f:
        _, _, start = _read_header(f)
        # first pass over the framing only to learn the chunk compression and the metadata
        compression = _first_chunk_compression(f, start, size)
        w = McapFileWriter(
            tmp,
            compression=compression or None,
            **({"chunk_size": chunk_size} if chunk_size else {}),
            chunk_interval_s=None,
        )
        schema_map: dict[int, int] = {}
        channel_map: dict[int, int] = {}
        schemas: dict[int, _Schema] = {}
        topics: dict[int, dict[str, Any]] = {}
        rosbag2_records: list[dict[str, str]] = []
        dropped = [0]

        def on_schema(sc: _Schema) -> None:
            if sc.id not in schema_map:
                schema_map[sc.id] = w.add_schema(sc.name, sc.encoding, sc.data)
                schemas[sc.id] = sc

        def on_channel(ch: _Channel) -> None:
            if ch.id in channel_map:
                return
            if ch.schema_id not in schema_map:
                return  # schemaless or schema lost: its messages are dropped (and counted)
            channel_map[ch.id] = w.add_channel(
                ch.topic, schema_map[ch.schema_id], ch.message_encoding, ch.metadata
            )
            topics[channel_map[ch.id]] = {
                "name": ch.topic,
                "type": schemas[ch.schema_id].name,
                "serialization_format": ch.message_encoding,
                "offered_qos_profiles": _qos_list(ch),
                "type_description_hash": ch.metadata.get("topic_type_hash", ""),
            }

        def on_message(cid: int, seq: int, lt: int, pt: int, data: bytes) -> None:
            new = channel_map.get(cid)
            if new is None:
                dropped[0] += 1
                return
            w.write(new, data, lt, pt, seq)

        def on_metadata(name: str, meta: dict[str, str]) -> None:
            if name == "rosbag2":
                rosbag2_records.append(meta)
                if len(rosbag2_records) == 1:
                    w.add_metadata(name, meta)  # the initial record, as written at open

        try:
            scan = _scan(
                f,
                start,
                size,
                on_schema=on_schema,
                on_channel=on_channel,
                on_message=on_message,
                on_metadata=on_metadata,
            )
        except BaseException:
            w.abort()
            tmp.unlink(missing_ok=True)
            raise
    infos = _rosbag2_info(("rosbag2", m) for m in rosbag2_records)
    custom = dict((infos[-1].get("custom_data") or {}) if infos else {})
    distro = str(infos[-1].get("ros_distro") or "") if infos else (os.environ.get("ROS_DISTRO") or "jazzy")
    counts = w.channel_counts()
    rng = w.time_range()
    meta = bag_metadata(
        file_name=mcap_path.name,
        topics=[dict(t, message_count=counts[cid]) for cid, t in topics.items()],
        starting_time=None if rng is None else rng[0],
        duration=0 if rng is None else rng[1] - rng[0],
        custom_data=custom,
        ros_distro=distro,
    )
    w.close([("rosbag2", {"serialized_metadata": dump_yaml_cpp(meta)})])
    kept = mcap_path.with_name(mcap_path.name + UNFINISHED_SUFFIX)
    n = 1
    while kept.exists():
        kept = mcap_path.with_name(f"{mcap_path.name}{UNFINISHED_SUFFIX}.{n}")
        n += 1
    os.replace(mcap_path, kept)
    os.replace(tmp, mcap_path)
    write_metadata_yaml(bag_dir, meta)
    rep = check_bag(mcap_path)
    rep.recovered_from = kept
    rep.lost_bytes = size - scan.good_end
    rep.notes.append(
        f"recovered {rep.message_count} messages in {scan.chunk_count} complete chunks from {kept.name}; "
        f"kept bytes 0..{scan.good_end} of {size}" + (f" (stopped: {scan.error})" if scan.error else "")
    )
    rep.notes.extend(scan.bad_chunks)
    if dropped[0]:
        rep.problems.append(
            f"{dropped[0]} messages dropped: their channel or schema record was not recovered"
        )
    return rep


def _first_chunk_compression(f: BinaryIO, start: int, size: int) -> str:
    pos = start
    while pos + 9 <= size:
        f.seek(pos)
        op, length = struct.unpack("<BQ", f.read(9))
        if op == OP_CHUNK and pos + 9 + 32 <= size:
            f.seek(pos + 9 + 28)
            n = struct.unpack("<I", f.read(4))[0]
            return f.read(n).decode("utf-8", "replace")
        if op in (OP_DATA_END, OP_FOOTER) or op == 0:
            break
        pos += 9 + length
    return ""


def _rewrite_metadata_yaml(rep: BagReport) -> None:
    """metadata.yaml from a finished MCAP (its channels, counts and last rosbag2 record)."""
    with open(rep.mcap_path, "rb") as f:
        _read_header(f)
        summary = _read_summary(f, rep.mcap_path.stat().st_size)
        recs = []
        if summary is not None:
            for off, ln, _name in summary.metadata_offsets:
                recs.append(_parse_metadata(memoryview(_read_exact(f, off, ln))[9:]))
    infos = _rosbag2_info(recs)
    meta = bag_metadata(
        file_name=rep.mcap_path.name,
        topics=[
            {
                "name": t.name,
                "type": t.type,
                "offered_qos_profiles": t.offered_qos_profiles,
                "type_description_hash": t.type_description_hash,
                "message_count": t.message_count,
            }
            for t in rep.topics.values()
        ],
        starting_time=rep.start_time_ns,
        duration=0 if rep.start_time_ns is None else rep.end_time_ns - rep.start_time_ns,  # type: ignore[operator]
        custom_data=(infos[-1].get("custom_data") or {}) if infos else {},
        ros_distro=str(infos[-1].get("ros_distro") or "") if infos else "jazzy",
    )
    write_metadata_yaml(rep.path, meta)


# ------------------------------------------------------------------------------------------------
# reading


def read_messages(
    path: str | os.PathLike[str], topics: Iterable[str] | None = None
) -> Iterator[tuple[str, str, int, bytes]]:
    """Yield ``(topic, type_name, log_time_ns, cdr_bytes)`` in log-time order.

    Equal log times keep chunk order, then record order within the chunk.

    Needs a finished file (raises :class:`BagUnfinishedError` otherwise; see :func:`recover_bag`).
    Chunks are read lazily: a chunk is decompressed only when its first message is due.
    """
    _, mcap_path = _resolve(path)
    wanted = None if topics is None else set(topics)
    with open(mcap_path, "rb") as f:
        _, _, start = _read_header(f)
        summary = _read_summary(f, mcap_path.stat().st_size)
        if summary is None:
            raise BagUnfinishedError(f"{mcap_path} is unfinished (no footer); run recover_bag() first")
        chans = {
            cid: (ch.topic, summary.schemas[ch.schema_id].name if ch.schema_id in summary.schemas else "")
            for cid, ch in summary.channels.items()
            if wanted is None or ch.topic in wanted
        }
        if not chans:
            return
        if not summary.chunks:
            yield from _read_unchunked(f, start, mcap_path.stat().st_size, chans)
            return
        sources = [
            _chunk_source(f, k, ci, chans)
            for k, ci in enumerate(sorted(summary.chunks, key=lambda c: (c.start, c.offset)))
            if any(c in chans for c in ci.channels) or not ci.channels
        ]
        for lt, _k, i, item in heapq.merge(*sources):
            if i >= 0:
                yield item[0], item[1], lt, item[2]


def _chunk_source(f: BinaryIO, k: int, ci: _ChunkIndex, chans: dict[int, tuple[str, str]]):
    yield ci.start, k, -1, None  # sentinel: the chunk is only read when this is due
    rec = _read_exact(f, ci.offset, ci.length)
    if rec[0] != OP_CHUNK:
        raise McapFormatError(f"chunk index points to opcode 0x{rec[0]:02x} at {ci.offset}")
    _, _, data = _parse_chunk(memoryview(rec)[9:])
    out = []
    i = 0
    for op, b0, b1 in _chunk_records(data):
        if op == OP_MESSAGE:
            cid, _seq, lt, _pt = _MSG.unpack_from(data, b0)
            ch = chans.get(cid)
            if ch is not None:
                out.append((lt, k, i, (ch[0], ch[1], data[b0 + 22 : b1])))
                i += 1
    out.sort(key=lambda x: (x[0], x[2]))
    yield from out


def _read_unchunked(f: BinaryIO, start: int, size: int, chans: dict[int, tuple[str, str]]):
    msgs: list[tuple[int, int, str, str, bytes]] = []

    def on_message(cid: int, seq: int, lt: int, pt: int, data: bytes) -> None:
        ch = chans.get(cid)
        if ch is not None:
            msgs.append((lt, len(msgs), ch[0], ch[1], bytes(data)))

    _scan(f, start, size, on_message=on_message)
    msgs.sort(key=lambda x: (x[0], x[1]))
    for lt, _, topic, typ, data in msgs:
        yield topic, typ, lt, data
