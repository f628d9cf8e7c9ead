"""Reading an MCAP file: its header, footer and summary with the mcap library (and the summary CRC,
which the library does not check), and the scan of a possibly damaged data section record by record
(each record's own framing length; see :func:`_scan`)."""

from __future__ import annotations

import io
import os
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, BinaryIO, NamedTuple

from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import FOOTER_SIZE, SeekingReader
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import MAGIC_SIZE, CRCValidationError, StreamReader, breakup_chunk
from mcap.summary import Summary

from .errors import _READ_ERRORS, NotMcapError, _describe
from .mcap_writer import INT64_MAX

_REC_HEAD = struct.Struct("<BQ")  # opcode, length: the framing of every MCAP record
#: the data-section records a scan needs
_SCANNED = frozenset(
    (Opcode.HEADER, Opcode.FOOTER, Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE, Opcode.CHUNK)
    + (Opcode.METADATA, Opcode.DATA_END)
)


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


def _indexed_metadata(s: _Summary) -> list[Metadata]:
    """The Metadata records the summary's metadata indexes point to (raises if one is bad)."""
    return list(s.reader.iter_metadata()) if s.summary.metadata_indexes else []
