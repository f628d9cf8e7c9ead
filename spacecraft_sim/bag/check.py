"""Check, recover and read rosbag2 MCAP bags without ROS.

* :func:`check_bag` -- parse the MCAP (framing, chunks and their CRCs, schemas, channels), compare
  its summary (statistics, chunk indexes) and ``metadata.yaml`` with what the data section really
  holds, and say whether the file is finished (has summary and footer).
* :func:`recover_bag` -- for a file left unfinished by a killed writer: read every complete record
  (a chunk counts only if it is whole and its CRC matches), write a finished MCAP and
  ``metadata.yaml`` from it, keep the original as ``<file>.mcap.unfinished``.
* :func:`read_messages` -- ``(topic, type_name, log_time_ns, cdr_bytes)`` in log-time order,
  streaming chunk by chunk (memory bounded by the chunks that overlap in time).

What is not a bag gets one exception of its own, never a traceback from deep inside: no bag at
the path (:class:`BagNotFoundError`), a file that is not an MCAP at all (:class:`NotMcapError`,
before anything is written), nowhere to write the recovered bag (:class:`BagWriteError`, the
original untouched).  Every YAML text of a bag (metadata.yaml, channel QoS, the ``rosbag2``
record) is read within :mod:`spacecraft_sim.yamlsafe`'s bounds, so a damaged or hostile one is a
problem in the report, not a crash.

The MCAP itself is read with the ``mcap`` library: its record classes (through a
:class:`mcap.stream_reader.StreamReader`) parse every record, :func:`mcap.stream_reader.breakup_chunk`
decompresses and CRC-checks a chunk, :class:`mcap.reader.SeekingReader` reads the header, footer,
summary, metadata indexes and the messages in log-time order. What stays here is this project's
own: the rosbag2 checks and their wording, the recovery policy (where a torn file ends, which
chunks to keep), and the two things the library does not do: the summary CRC (a ``zlib.crc32``)
and walking a damaged data section by each record's own framing length (see :func:`_scan`).
"""

from __future__ import annotations

import io
import os
import shutil
import struct
import zlib
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO, NamedTuple

import yaml
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import FOOTER_SIZE, SeekingReader
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import MAGIC_SIZE, CRCValidationError, StreamReader, breakup_chunk
from mcap.summary import Summary

from .. import yamlsafe
from .qos import dump_yaml_cpp
from .writer import DEFAULT_CHUNK_SIZE, INT64_MAX, McapFileWriter, bag_metadata, write_metadata_yaml

__all__ = [
    "BagNotFoundError",
    "BagReport",
    "BagUnfinishedError",
    "BagWriteError",
    "NotMcapError",
    "TopicReport",
    "check_bag",
    "read_messages",
    "recover_bag",
]

UNFINISHED_SUFFIX = ".unfinished"

#: what the mcap library raises on a damaged or torn file (CRCValidationError and
#: UnicodeDecodeError are ValueErrors; a short read of a fixed-size field is a struct.error; a
#: damaged length field inside a record can make it ask for an impossibly large read)
_READ_ERRORS = (McapError, struct.error, ValueError, OSError, MemoryError, OverflowError)
_REC_HEAD = struct.Struct("<BQ")  # opcode, length: the framing of every MCAP record
#: the data-section records a scan needs
_SCANNED = frozenset(
    (Opcode.HEADER, Opcode.FOOTER, Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE, Opcode.CHUNK)
    + (Opcode.METADATA, Opcode.DATA_END)
)


class BagUnfinishedError(RuntimeError):
    """The MCAP file has no summary/footer (writer killed); run :func:`recover_bag`."""


class BagNotFoundError(FileNotFoundError):
    """No bag at the path: nothing there, a folder without its ``.mcap``, not a file or folder."""


class NotMcapError(McapError):
    """The bag's file is not an MCAP at all (empty, another format, no Header record)."""


class BagWriteError(OSError):
    """:func:`recover_bag` cannot write where the recovered bag goes (read-only, no room, ``out``
    holds a bag already); nothing of the original was changed."""


MAX_METADATA_BYTES = 64 << 20
"""Largest metadata.yaml read (one of a bag with a thousand topics is about 1 MiB)."""


def _describe(exc: BaseException) -> str:
    return str(exc) or type(exc).__name__


# ------------------------------------------------------------------------------------------------
# reading the file with the mcap library


class _ChunkSpan(NamedTuple):
    """Where a chunk is and what it spans (the tests cut and damage files with these)."""

    start: int  #: first log time
    end: int  #: last log time
    offset: int  #: of the Chunk record in the file
    length: int  #: of the Chunk record


@dataclass
class _Summary:
    """The summary of a finished file (the library's), and its CRC check (not done by it)."""

    reader: SeekingReader
    summary: Summary  #: empty when the footer says there is no summary section
    crc_ok: bool | None  #: None: the footer carries no summary CRC

    @property
    def chunks(self) -> list[_ChunkSpan]:
        return [
            _ChunkSpan(c.message_start_time, c.message_end_time, c.chunk_start_offset, c.chunk_length)
            for c in self.summary.chunk_indexes
        ]


def _read_footer(f: BinaryIO) -> Footer | None:
    """The Footer, or None if the file does not end with Footer + magic (its writer never closed it)."""
    try:
        f.seek(-(FOOTER_SIZE + MAGIC_SIZE), io.SEEK_END)
        # draining the reader makes it check the closing magic after the Footer
        recs = list(StreamReader(f, skip_magic=True, record_size_limit=FOOTER_SIZE).records)
    except _READ_ERRORS:
        return None
    return recs[0] if len(recs) == 1 and isinstance(recs[0], Footer) else None


def _read_summary(f: BinaryIO, size: int) -> _Summary | None:
    """The summary, or None if the file is unfinished (no valid footer). Raises if the footer is
    there but the summary section it points to is damaged."""
    footer = _read_footer(f)
    if footer is None or not 0 <= footer.summary_start <= size - FOOTER_SIZE - MAGIC_SIZE:
        return None
    f.seek(0)
    reader = SeekingReader(f, validate_crcs=True, record_size_limit=size)
    if footer.summary_start == 0:
        return _Summary(reader, Summary(), None)
    summary = reader.get_summary()
    if summary is None:
        raise McapError("footer points to no summary")
    crc_ok = None
    if footer.summary_crc:
        # summary section + footer up to (not including) its summary_crc field
        f.seek(footer.summary_start)
        crc = zlib.crc32(f.read(size - MAGIC_SIZE - 4 - footer.summary_start))
        crc_ok = crc == footer.summary_crc
    return _Summary(reader, summary, crc_ok)


_MAGIC = b"\x89MCAP0\r\n"


def _read_header(f: BinaryIO, path: str | os.PathLike[str] = "the file") -> Header:
    """The Header record; raises :class:`NotMcapError` (naming ``path`` and why) unless the file
    starts with the MCAP magic and a whole, readable Header record."""
    size = os.fstat(f.fileno()).st_size
    f.seek(0)
    head = f.read(MAGIC_SIZE + 9)
    if not head:
        why = "it is empty"
    elif head[:MAGIC_SIZE] != _MAGIC:
        if len(head) < MAGIC_SIZE and _MAGIC.startswith(head):
            why = f"it ends after {size} bytes, inside the MCAP magic"
        else:
            why = f"it does not start with the MCAP magic (it starts with {head[:MAGIC_SIZE].hex(' ')})"
    elif len(head) < MAGIC_SIZE + 9:
        why = f"it ends after {size} bytes, before its Header record is complete"
    else:
        op, length = _REC_HEAD.unpack(head[MAGIC_SIZE:])
        if op != Opcode.HEADER:
            why = f"its first record is not a Header (opcode 0x{op:02x})"
        elif length > size - MAGIC_SIZE - 9:
            why = f"it ends after {size} bytes, before its Header record is complete"
        else:
            f.seek(0)
            try:
                return SeekingReader(f, record_size_limit=size).get_header()
            except (*_READ_ERRORS, StopIteration) as exc:
                why = f"its Header record is unreadable ({_describe(exc)})"
    raise NotMcapError(f"{path} is not an MCAP file: {why}")


@dataclass
class _ScanResult:
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    start: int = INT64_MAX
    end: int = -1
    chunk_count: int = 0
    metadata: list[Metadata] = field(default_factory=list)
    data_end: bool = False
    data_crc_ok: bool | None = None
    good_end: int = 0  # offset after the last complete, valid top-level record
    error: str | None = None
    unknown_channel_messages: int = 0
    bad_chunks: list[str] = field(default_factory=list)
    last_time: dict[int, int] = field(default_factory=dict)
    repeated: dict[int, int] = field(default_factory=dict)  # messages whose log time is not after the previous


def _scan(
    f: BinaryIO,
    size: int,
    *,
    on_schema: Callable[[Schema], None] | None = None,
    on_channel: Callable[[Channel], None] | None = None,
    on_message: Callable[[Message], None] | None = None,
    on_metadata: Callable[[Metadata], None] | None = None,
) -> _ScanResult:
    """Walk the data section, tolerating a truncated or torn tail.

    Stops at DataEnd, or at the first top-level record that is incomplete or invalid (then
    ``error`` says why and ``good_end`` is where that record starts). A Chunk whose framing is
    whole but whose content is bad (CRC, decompression, a damaged field) is skipped and noted in
    ``bad_chunks``. Callbacks see records in file order; a chunk's records are delivered only
    after the whole chunk has been read, decompressed and CRC-checked. Exceptions of the callbacks
    propagate.

    Only the framing (opcode u8, length u64) is read here: the library's StreamReader trusts the
    length fields *inside* a record (a damaged one makes it read on into the following records),
    so each record is cut out by its own length and handed to the library on its own.
    """
    r = _ScanResult(good_end=MAGIC_SIZE)
    f.seek(0)
    crc = zlib.crc32(f.read(MAGIC_SIZE))  # the header was checked by _read_header
    pos = MAGIC_SIZE
    while True:
        head = f.read(9)
        if len(head) < 9:
            r.error = (
                "file ends without DataEnd record"
                if not head
                else f"file ends inside a record at offset {pos}"
            )
            break
        op, length = _REC_HEAD.unpack(head)
        if op == 0:  # reserved: never written, but what a zero-filled tail (power loss) reads as
            r.error = f"invalid opcode 0x00 at offset {pos}"
            break
        if length > size - pos - 9:
            r.error = f"file ends inside a record (opcode 0x{op:02x}, {length} bytes) at offset {pos}"
            break
        body = f.read(length)
        try:
            rec = (
                next(StreamReader(io.BytesIO(head + body), skip_magic=True, emit_chunks=True).records)
                if op in _SCANNED
                else None  # MessageIndex, Attachment, unknown opcodes: not needed, not parsed
            )
        except _READ_ERRORS as exc:
            if op != Opcode.CHUNK:
                r.error = f"invalid record (opcode 0x{op:02x}) at offset {pos}: {_describe(exc)}"
                break
            r.bad_chunks.append(f"chunk at offset {pos} skipped: {_describe(exc)}")
            rec = None
        if isinstance(rec, DataEnd):
            r.data_end, r.good_end = True, pos + 9 + length
            if rec.data_section_crc:
                r.data_crc_ok = rec.data_section_crc == crc
            break
        if isinstance(rec, (Header, Footer)) and not (pos == MAGIC_SIZE and isinstance(rec, Header)):
            r.error = f"unexpected {type(rec).__name__} record at offset {pos}"
            break
        if isinstance(rec, Chunk):
            _scan_chunk(r, rec, pos, on_schema, on_channel, on_message)
        elif _take(r, rec, on_schema, on_channel, on_message):
            pass
        elif isinstance(rec, Metadata):
            r.metadata.append(rec)
            if on_metadata:
                on_metadata(rec)
        crc = zlib.crc32(body, zlib.crc32(head, crc))
        pos += 9 + length
        r.good_end = pos
    return r


def _scan_chunk(r: _ScanResult, chunk: Chunk, offset: int, on_schema: Callable[[Schema], None] | None,
                on_channel: Callable[[Channel], None] | None, on_message: Callable[[Message], None] | None) -> None:
    try:
        inner = breakup_chunk(chunk, validate_crc=True)
    except CRCValidationError:
        r.bad_chunks.append(f"chunk at offset {offset} skipped: CRC mismatch")
        return
    except Exception as exc:  # noqa: BLE001 -- zstd/lz4 errors, torn records inside the chunk
        # the chunk record itself is whole: skip its content only
        r.bad_chunks.append(f"chunk at offset {offset} skipped: {type(exc).__name__}: {_describe(exc)}")
        return
    r.chunk_count += 1
    for rec in inner:
        _take(r, rec, on_schema, on_channel, on_message)


def _take(r: _ScanResult, rec: Any, on_schema, on_channel, on_message) -> bool:  # type: ignore[no-untyped-def]
    """Record a schema, channel or message (in or out of a chunk); False for any other record."""
    if isinstance(rec, Message):
        _count(r, rec)
        if on_message:
            on_message(rec)
    elif isinstance(rec, Schema):
        r.schemas[rec.id] = rec
        if on_schema:
            on_schema(rec)
    elif isinstance(rec, Channel):
        r.channels[rec.id] = rec
        if on_channel:
            on_channel(rec)
    else:
        return False
    return True


def _count(r: _ScanResult, m: Message) -> None:
    cid, lt = m.channel_id, m.log_time
    if cid not in r.channels:
        r.unknown_channel_messages += 1
    r.counts[cid] = r.counts.get(cid, 0) + 1
    last = r.last_time.get(cid)
    if last is not None and lt <= last:
        r.repeated[cid] = r.repeated.get(cid, 0) + 1
    else:
        r.last_time[cid] = lt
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
    recovered_from: Path | None = None  #: the original, after a recovery (renamed, or left as it was with ``out``)
    lost_bytes: int = 0  #: bytes of the (original) file after its last complete record
    notes: list[str] = field(default_factory=list)  #: informational (e.g. what a recovery kept)
    not_mcap: bool = False  #: the file is not an MCAP at all (``problems[0]`` says why)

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
    """(bag folder, its MCAP file) for a bag folder or an MCAP file; :class:`BagNotFoundError` if
    there is none (``NotImplementedError`` for split bags and folders of several files)."""
    p = Path(path)
    if p.is_file():
        return p.parent, p
    if not p.is_dir():
        if p.exists() or p.is_symlink():
            raise BagNotFoundError(f"{p} is not a bag folder or an MCAP file")
        raise BagNotFoundError(f"no bag at {p}")
    info, _ = _load_metadata_yaml(p)
    files: list[str] = []
    if info is not None:
        try:
            files = [Path(x).name for x in info["relative_file_paths"]]
        except (KeyError, TypeError):
            files = []
    if len(files) > 1:
        raise NotImplementedError(f"{p} is a split bag ({len(files)} files); only single-file bags are handled")
    if files and (p / files[0]).is_file():
        return p, p / files[0]
    cands = sorted(c for c in p.glob("*.mcap") if c.is_file())
    if len(cands) == 1:
        return p, cands[0]
    if not cands:
        if files:
            raise BagNotFoundError(f"metadata.yaml names {files[0]}, which is not in {p}")
        raise BagNotFoundError(f"no .mcap file in {p}")
    raise NotImplementedError(f"{p} holds several .mcap files: {[c.name for c in cands]}")


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """A YAML error on one line (PyYAML's own text spans several, with the offending snippet)."""
    if isinstance(exc, yamlsafe.YamlLimitError):
        return str(exc)
    if isinstance(exc, yaml.reader.ReaderError):
        return f"character #x{exc.character:04x} is not allowed (at position {exc.position})"
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or type(exc).__name__
    return problem + (f" (at line {mark.line + 1}, column {mark.column + 1})" if mark else "")


def _load_yaml(text: str) -> Any:
    """A YAML text of the bag (metadata.yaml, a channel's QoS, the ``rosbag2`` record), read with
    :mod:`spacecraft_sim.yamlsafe`'s bounds; raises ``yaml.YAMLError``."""
    return yamlsafe.load(text)


def _load_metadata_yaml(bag_dir: Path) -> tuple[dict[str, Any] | None, str | None]:
    """(the ``rosbag2_bagfile_information`` map, None), (None, what is wrong), or (None, None) when
    there is no metadata.yaml.  Never raises: any file, however damaged, gives one line."""
    meta = bag_dir / "metadata.yaml"
    if not meta.is_file():
        return None, None
    try:
        with open(meta, "rb") as f:
            data = f.read(MAX_METADATA_BYTES + 1)
    except OSError as exc:
        return None, f"metadata.yaml unreadable: {exc.strerror or exc}"
    if len(data) > MAX_METADATA_BYTES:
        return None, f"metadata.yaml unreadable: larger than {MAX_METADATA_BYTES >> 20} MiB"
    try:
        doc = _load_yaml(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        return None, f"metadata.yaml unreadable: not UTF-8 text (byte 0x{data[exc.start]:02x} at line {line})"
    except yaml.YAMLError as exc:
        return None, f"metadata.yaml unreadable: {_yaml_problem(exc)}"
    info = doc.get("rosbag2_bagfile_information") if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        return None, "metadata.yaml unreadable: it holds no rosbag2_bagfile_information map"
    return info, None


def _custom_data(value: Any) -> dict[str, str]:
    """custom_data as the map it should be (a damaged file may hold anything there)."""
    return dict(value) if isinstance(value, dict) else {}


def _qos_list(ch: Channel) -> list[dict[str, Any]]:
    s = ch.metadata.get("offered_qos_profiles", "")
    try:
        v = _load_yaml(s) if s else []
    except yaml.YAMLError:
        return []
    return v if isinstance(v, list) else []


def _rosbag2_info(metadata: Iterable[Metadata]) -> list[dict[str, Any]]:
    out = []
    for rec in metadata:
        if rec.name == "rosbag2" and rec.metadata.get("serialized_metadata"):
            try:
                d = _load_yaml(rec.metadata["serialized_metadata"])
            except yaml.YAMLError:
                continue
            if isinstance(d, dict):
                out.append(d)
    return out


def _indexed_metadata(s: _Summary) -> list[Metadata]:
    """The Metadata records the summary's metadata indexes point to (raises if one is bad)."""
    return list(s.reader.iter_metadata()) if s.summary.metadata_indexes else []


def check_bag(path: str | os.PathLike[str]) -> BagReport:
    """Open the bag (folder or .mcap file) and verify it; never raises for a damaged file."""
    bag_dir, mcap_path = _resolve(path)
    problems: list[str] = []
    size = mcap_path.stat().st_size
    with open(mcap_path, "rb") as f:
        try:
            header = _read_header(f, mcap_path)
        except NotMcapError as exc:
            return BagReport(
                bag_dir, mcap_path, False, 0, {}, None, None, 0, "", "", False, {}, None, [_describe(exc)],
                not_mcap=True,
            )
        profile, library = header.profile, header.library
        if profile != "ros2":
            problems.append(f"MCAP profile is {profile!r}, not 'ros2'")
        try:
            s = _read_summary(f, size)
        except _READ_ERRORS as exc:
            problems.append(f"summary section unreadable: {_describe(exc)}")
            s = None
        scan = _scan(f, size)
        metadata_records = scan.metadata
        if s is not None and s.summary.metadata_indexes:
            try:
                metadata_records = _indexed_metadata(s)
            except _READ_ERRORS as exc:
                problems.append(f"metadata index points to an unreadable record: {_describe(exc)}")
                metadata_records = []
    summary = None if s is None else s.summary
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
    if s is not None and summary is not None:
        if s.crc_ok is False:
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
            if st.message_count != total:
                problems.append(
                    f"statistics message_count {st.message_count} != {total} messages in the file"
                )
            nonzero = {k: v for k, v in scan.counts.items() if v}
            if {k: v for k, v in st.channel_message_counts.items() if v} != nonzero:
                problems.append(f"statistics channel counts {st.channel_message_counts} != counted {nonzero}")
            if st.chunk_count != scan.chunk_count:
                problems.append(f"statistics chunk_count {st.chunk_count} != {scan.chunk_count} chunks")
            if total and (st.message_start_time, st.message_end_time) != (scan.start, scan.end):
                problems.append("statistics time range differs from the messages")
            if st.schema_count != len(schemas) or st.channel_count != len(channels):
                problems.append("statistics schema/channel counts differ from the records")
        if len(summary.chunk_indexes) != scan.chunk_count:
            problems.append(f"{len(summary.chunk_indexes)} chunk indexes for {scan.chunk_count} chunks")

    topics: dict[str, TopicReport] = {}
    for cid, ch in sorted(channels.items()):
        schema = schemas.get(ch.schema_id)
        schema_ok = schema is not None and schema.encoding == "ros2msg" and len(schema.data) > 0
        if schema is None:
            problems.append(f"topic {ch.topic}: schema {ch.schema_id} missing")
        elif not schema_ok:
            problems.append(f"topic {ch.topic}: schema {schema.name!r} empty or not ros2msg ({schema.encoding!r})")
        if ch.message_encoding != "cdr":
            problems.append(f"topic {ch.topic}: message encoding {ch.message_encoding!r}, not cdr")
        for key in ("offered_qos_profiles", "topic_type_hash"):
            if key not in ch.metadata:
                problems.append(f"topic {ch.topic}: channel metadata lacks {key!r}")
        if ch.topic in topics:
            problems.append(f"topic {ch.topic} has several channels")
        topics[ch.topic] = TopicReport(
            ch.topic,
            schema.name if schema else "",
            scan.counts.get(cid, 0),
            ch.metadata.get("topic_type_hash", ""),
            _qos_list(ch),
            schema_ok,
        )

    infos = _rosbag2_info(metadata_records)
    custom: dict[str, str] = {}
    distro = None
    if infos:
        custom = _custom_data(infos[-1].get("custom_data"))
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
        custom = _custom_data(info.get("custom_data"))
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
        notes=_repeated_stamps(scan, channels),
    )


def _repeated_stamps(scan: _ScanResult, channels: dict[int, Channel]) -> list[str]:
    """Lock-stepped topics carry one message per stamp, in stamp order: flag those that do not
    (a command re-sent for a stamp is two messages with one stamp; msgs_doc/topics/control_dipole.md)."""
    return [f"{channels[cid].topic if cid in channels else f'channel {cid}'}: {n} message(s) whose stamp repeats "
            "or goes back (e.g. re-sent for a stamp already recorded)" for cid, n in sorted(scan.repeated.items())]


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
                    qos = _load_yaml(qos) or []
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
            _read_header(f, mcap_path)
            return _read_summary(f, mcap_path.stat().st_size) is not None
        except _READ_ERRORS:
            return False


@contextmanager
def _writing(where: Path, offer_out: bool) -> Iterator[None]:
    """An OSError of writing the recovered bag as one :class:`BagWriteError` naming the folder."""
    try:
        yield
    except BagWriteError:
        raise
    except OSError as exc:
        hint = " (--out DIR writes the recovered bag elsewhere)" if offer_out else ""
        raise BagWriteError(
            exc.errno, f"cannot write the recovered bag in {where}: {exc.strerror or exc}{hint}"
        ) from None


def _prepare_out(out: Path) -> Path:
    """``out`` for a recovered bag: a new folder, or an existing one that holds no bag."""
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise BagWriteError(f"--out {out} is not a folder")
        if (out / "metadata.yaml").exists() or any(out.glob("*.mcap")):
            raise BagWriteError(f"--out {out} holds a bag already; choose a new or empty folder")
        return out
    with _writing(out, False):
        out.mkdir(parents=True)
    return out


def recover_bag(
    path: str | os.PathLike[str], *, chunk_size: int | None = None, out: str | os.PathLike[str] | None = None
) -> BagReport:
    """Make an unfinished bag readable again.

    A finished MCAP is left as it is (only a missing or wrong metadata.yaml is rewritten from the
    file). An unfinished one (no footer, possibly truncated mid-chunk) is read up to its last
    complete record; everything recovered (schemas, channels, messages of complete chunks, the
    ``rosbag2`` metadata: custom_data, ros_distro) is written to a new finished MCAP under the
    original name, plus metadata.yaml; the original is kept as ``<name>.mcap.unfinished``.

    With ``out`` the recovered bag (or a copy of a finished one, with a fresh metadata.yaml) goes
    to the folder ``out`` instead, under the same file name, and the original bag is not touched.

    Raises :class:`NotMcapError` (before writing anything) if the file is not an MCAP at all, and
    :class:`BagWriteError` if the recovered bag cannot be written (the original stays as it was).
    """
    bag_dir, mcap_path = _resolve(path)
    with open(mcap_path, "rb") as f:
        _read_header(f, mcap_path)  # not an MCAP at all: raise, before anything is written
    out_dir = None if out is None else _prepare_out(Path(out))
    dest_dir = bag_dir if out_dir is None else out_dir
    offer_out = out_dir is None
    dest = dest_dir / mcap_path.name
    if _is_finished(mcap_path):
        if out_dir is not None:
            with _writing(out_dir, False):
                shutil.copyfile(mcap_path, dest)
            with _writing(out_dir, False):
                _rewrite_metadata_yaml(check_bag(dest))
            return check_bag(dest)
        rep = check_bag(mcap_path)
        if rep.finished and (not rep.metadata_yaml or any("metadata.yaml" in x for x in rep.problems)):
            with _writing(bag_dir, offer_out):
                _rewrite_metadata_yaml(rep)
            rep = check_bag(mcap_path)
        return rep

    tmp = dest.with_name(dest.name + ".recovering")
    size = mcap_path.stat().st_size
    with open(mcap_path, "rb") as f:
        with _writing(dest_dir, offer_out):
            if tmp.exists():
                tmp.unlink()
            w = McapFileWriter(
                tmp,
                compression=_first_chunk_compression(f, size) or None,
                chunk_size=chunk_size or DEFAULT_CHUNK_SIZE,
                chunk_interval_s=None,
            )
        schema_map: dict[int, int] = {}
        channel_map: dict[int, int] = {}
        schemas: dict[int, Schema] = {}
        topics: dict[int, dict[str, Any]] = {}
        rosbag2_records: list[Metadata] = []
        dropped = [0]

        def on_schema(sc: Schema) -> None:
            if sc.id not in schema_map:
                with _writing(dest_dir, offer_out):
                    schema_map[sc.id] = w.add_schema(sc.name, sc.encoding, sc.data)
                schemas[sc.id] = sc

        def on_channel(ch: Channel) -> None:
            if ch.id in channel_map:
                return
            if ch.schema_id not in schema_map:
                return  # schemaless or schema lost: its messages are dropped (and counted)
            with _writing(dest_dir, offer_out):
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

        def on_message(m: Message) -> None:
            new = channel_map.get(m.channel_id)
            if new is None:
                dropped[0] += 1
                return
            with _writing(dest_dir, offer_out):
                w.write(new, m.data, m.log_time, m.publish_time, m.sequence)

        def on_metadata(rec: Metadata) -> None:
            if rec.name == "rosbag2":
                rosbag2_records.append(rec)
                if len(rosbag2_records) == 1:
                    with _writing(dest_dir, offer_out):
                        w.add_metadata(rec.name, rec.metadata)  # the initial record, as written at open

        try:
            scan = _scan(
                f,
                size,
                on_schema=on_schema,
                on_channel=on_channel,
                on_message=on_message,
                on_metadata=on_metadata,
            )
        except BaseException:
            w.abort()
            with suppress(OSError):
                tmp.unlink(missing_ok=True)
            raise
    infos = _rosbag2_info(rosbag2_records)
    custom = _custom_data(infos[-1].get("custom_data") if infos else None)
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
    try:
        with _writing(dest_dir, offer_out):
            w.close([("rosbag2", {"serialized_metadata": dump_yaml_cpp(meta)})])
            if out_dir is None:
                kept = mcap_path.with_name(mcap_path.name + UNFINISHED_SUFFIX)
                n = 1
                while kept.exists():
                    kept = mcap_path.with_name(f"{mcap_path.name}{UNFINISHED_SUFFIX}.{n}")
                    n += 1
                os.replace(mcap_path, kept)
                os.replace(tmp, mcap_path)
            else:
                kept = mcap_path  # left where it is
                os.replace(tmp, dest)
            write_metadata_yaml(dest_dir, meta)
    except BaseException:
        w.abort()
        if mcap_path.exists():  # the original is in place: the partial output goes
            with suppress(OSError):
                tmp.unlink(missing_ok=True)
        raise
    rep = check_bag(dest)
    rep.recovered_from = kept
    rep.lost_bytes = size - scan.good_end
    rep.notes.append(
        f"recovered {rep.message_count} messages in {scan.chunk_count} complete chunks from "
        f"{kept.name if out_dir is None else kept}; "
        f"kept bytes 0..{scan.good_end} of {size}" + (f" (stopped: {scan.error})" if scan.error else "")
    )
    rep.notes.extend(scan.bad_chunks)
    if dropped[0]:
        rep.problems.append(
            f"{dropped[0]} messages dropped: their channel or schema record was not recovered"
        )
    return rep


def _first_chunk_compression(f: BinaryIO, size: int) -> str:
    """The compression of the first whole chunk ("" if there is none): the recovered file keeps it."""
    f.seek(0)
    try:
        for rec in StreamReader(f, emit_chunks=True, record_size_limit=size).records:
            if isinstance(rec, Chunk):
                return rec.compression
            if isinstance(rec, DataEnd):
                break
    except _READ_ERRORS:
        pass
    return ""


def _rewrite_metadata_yaml(rep: BagReport) -> None:
    """metadata.yaml from a finished MCAP (its channels, counts and last rosbag2 record)."""
    with open(rep.mcap_path, "rb") as f:
        s = _read_summary(f, rep.mcap_path.stat().st_size)
        infos = _rosbag2_info(_indexed_metadata(s) if s is not None else [])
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
        custom_data=_custom_data(infos[-1].get("custom_data")) if infos else {},
        ros_distro=str(infos[-1].get("ros_distro") or "") if infos else "jazzy",
    )
    write_metadata_yaml(rep.path, meta)


# ------------------------------------------------------------------------------------------------
# reading


def read_messages(
    path: str | os.PathLike[str], topics: Iterable[str] | None = None
) -> Iterator[tuple[str, str, int, bytes]]:
    """Yield ``(topic, type_name, log_time_ns, cdr_bytes)`` in log-time order.

    Equal log times keep file order (chunk order, then record order within the chunk).

    Needs a finished file (raises :class:`BagUnfinishedError` otherwise; see :func:`recover_bag`).
    Chunks are read lazily (:meth:`mcap.reader.SeekingReader.iter_messages`): a chunk is
    decompressed and CRC-checked only when its first message is due.
    """
    _, mcap_path = _resolve(path)
    wanted = None if topics is None else set(topics)
    with open(mcap_path, "rb") as f:
        s = _read_summary(f, mcap_path.stat().st_size)
        if s is None:
            raise BagUnfinishedError(f"{mcap_path} is unfinished (no footer); run recover_bag() first")
        try:
            for schema, channel, m in s.reader.iter_messages(topics=wanted, log_time_order=True):
                yield channel.topic, schema.name if schema is not None else "", m.log_time, m.data
        except (MemoryError, OverflowError) as exc:  # the library trusts a damaged length field
            raise McapError(f"{mcap_path}: a record asks for an impossible read ({exc!r})") from exc
