"""Streaming writer of rosbag2 (Jazzy, metadata version 9) bags in MCAP storage, without ROS.

A bag is a folder ``path/`` holding ``path/<name>_0.mcap`` (``<name>`` = the folder's name) and,
once closed, ``path/metadata.yaml``. Messages are raw CDR bytes (e.g. from
``rclpy.serialization.serialize_message``); nothing here imports rclpy.

What is written, following rosbag2 Jazzy (``rosbag2_storage_mcap/src/mcap_storage.cpp``,
``rosbag2_cpp/src/rosbag2_cpp/writers/sequential_writer.cpp``,
``rosbag2_storage/include/rosbag2_storage/yaml.hpp``):

* MCAP header profile ``ros2``;
* one Schema per message type: name ``pkg/msg/Type``, encoding ``ros2msg``, data = the
  concatenated definition (:func:`spacecraft_sim.bag.msgdefs.message_definition`);
* one Channel per topic: message encoding ``cdr``, metadata ``offered_qos_profiles`` (yaml-cpp
  dump of the v9 profile sequence) and ``topic_type_hash`` (``RIHS01_...``);
* messages with ``sequence`` 0 unless given (rosbag2 always writes 0), ``log_time`` = receive time,
  ``publish_time`` = send time (defaults to ``log_time``);
* a Metadata record named ``rosbag2`` with the single key ``serialized_metadata`` (the yaml-cpp
  dump of the bag metadata) right after the header (as ``SequentialWriter::open`` does via
  ``update_metadata``) and again at close with the final counts. Jazzy no longer writes a
  ``ROS_DISTRO`` key there (removed in rosbag2 #1423; ``ros_distro`` is inside the YAML);
* at close: DataEnd, summary (schemas, channels, statistics, chunk indexes, metadata indexes),
  summary offsets, footer with summary CRC; then ``metadata.yaml`` (``rosbag2_bagfile_information``
  at version 9).

Crash safety: messages are buffered in an in-memory chunk that is written to the file and flushed
to the operating system when it reaches ``chunk_size`` bytes (default 256 KiB) or when it is older
than ``chunk_interval_s`` seconds of wall time (checked on each write), and on :meth:`flush`. Schema
and channel records are written (outside chunks) and flushed when a topic is added. A process killed
at any point (even SIGKILL) therefore leaves a file whose completed chunks are intact; at most the
last open chunk is lost. :func:`spacecraft_sim.bag.recover.recover_bag` turns such a file into a
finished bag. Against power loss pass ``fsync=True`` (an ``os.fsync`` after every chunk).

Memory is flat: only the open chunk, its per-channel message indexes and one small serialized
chunk-index entry per finished chunk are kept.
"""

from __future__ import annotations

import os
import shutil
import struct
import time
import zlib
from array import array
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Self

from .msgdefs import message_definition, normalize_type_name, type_hash
from .qos import dump_yaml_cpp, normalize_qos_profile, serialize_qos_profiles

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "MAGIC",
    "METADATA_VERSION",
    "BagWriter",
    "McapFileWriter",
    "bag_metadata",
    "write_metadata_yaml",
]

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
                pairs = sorted(zip(idx[0::2], idx[1::2]))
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


def _time_node(ns: int) -> dict[str, int]:
    return {"nanoseconds_since_epoch": int(ns)}


def bag_metadata(
    *,
    file_name: str,
    topics: Sequence[Mapping[str, Any]],
    starting_time: int | None,
    duration: int,
    compression_format: str = "",
    compression_mode: str = "",
    custom_data: Mapping[str, str] | None = None,
    ros_distro: str = "jazzy",
) -> dict[str, Any]:
    """The ``BagMetadata`` node of rosbag2 Jazzy (version 9), keys in ``yaml.hpp`` order.

    ``topics``: dicts with name, type, serialization_format, offered_qos_profiles (list of dicts),
    type_description_hash, message_count. ``starting_time`` None = no messages (rosbag2 then writes
    ``INT64_MAX``).
    """
    start = INT64_MAX if starting_time is None else int(starting_time)
    total = sum(int(t["message_count"]) for t in topics)
    return {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": int(duration)},
        "starting_time": _time_node(start),
        "message_count": total,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t["name"],
                    "type": t["type"],
                    "serialization_format": t.get("serialization_format", "cdr"),
                    "offered_qos_profiles": [
                        normalize_qos_profile(p) for p in t.get("offered_qos_profiles") or []
                    ],
                    "type_description_hash": t.get("type_description_hash", ""),
                },
                "message_count": int(t["message_count"]),
            }
            for t in topics
        ],
        "compression_format": compression_format,
        "compression_mode": compression_mode,
        "relative_file_paths": [file_name],
        "files": [
            {
                "path": file_name,
                "starting_time": _time_node(start),
                "duration": {"nanoseconds": int(duration)},
                "message_count": total,
            }
        ],
        # yaml-cpp writes an empty unordered_map as a null node ("~").
        "custom_data": dict(custom_data) if custom_data else None,
        "ros_distro": ros_distro,
    }


def write_metadata_yaml(bag_dir: str | os.PathLike[str], metadata: Mapping[str, Any]) -> Path:
    """Write ``bag_dir/metadata.yaml`` as ``MetadataIo::write_metadata`` does (yaml-cpp layout, no
    trailing newline), via a temporary file and a rename."""
    path = Path(bag_dir) / "metadata.yaml"
    tmp = path.with_name("metadata.yaml.tmp")
    tmp.write_text(dump_yaml_cpp({"rosbag2_bagfile_information": dict(metadata)}), encoding="utf-8")
    os.replace(tmp, path)
    return path


class BagWriter:
    """Write a rosbag2 Jazzy compatible bag folder with one MCAP file.

    ``BagWriter(path, compression=None|"zstd"|"lz4", chunk_size=256 KiB, chunk_interval_s=1.0,
    custom_data=None, ros_distro=None, fsync=False)``. ``path`` must not exist (or be an empty
    directory), like ``ros2 bag record``. Use as a context manager; :meth:`close` is idempotent.

    ``chunk_interval_s`` bounds (in wall-clock seconds, checked at each write) how long messages
    may sit in the in-memory chunk; None disables it. A process that stops writing for a while
    should call :meth:`flush` itself. Not thread-safe: use one thread or a lock. A process killed
    by a signal Python does not handle (SIGKILL, default SIGTERM) leaves an unfinished file for
    :func:`spacecraft_sim.bag.recover.recover_bag`; handle SIGTERM/SIGINT and call :meth:`close`
    to get a finished bag. ``ros_distro`` defaults to ``$ROS_DISTRO`` or ``"jazzy"``.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        compression: str | None = None,
        compression_level: int | None = None,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        chunk_interval_s: float | None = 1.0,
        custom_data: Mapping[str, str] | None = None,
        ros_distro: str | None = None,
        fsync: bool = False,
        time_offset_ns: int = 0,
    ) -> None:
        self.path = Path(path)
        if time_offset_ns < 0:
            raise ValueError("time_offset_ns must not be negative (MCAP times are unsigned)")
        self.time_offset_ns = int(time_offset_ns)
        """Added to every log and publish time written (a simulation's stamps from its epoch: the
        epoch's Unix time, so that readers show the bag at its date)."""
        if self.path.exists() and (not self.path.is_dir() or any(self.path.iterdir())):
            raise FileExistsError(f"bag directory {self.path} already exists and is not empty")
        created = not self.path.exists()
        self.path.mkdir(parents=True, exist_ok=True)
        self.file_name = f"{self.path.name}_0.mcap"
        self.mcap_path = self.path / self.file_name
        self.custom_data: dict[str, str] = {}
        for k, v in (custom_data or {}).items():
            self.set_custom_data(k, v)
        self.ros_distro = ros_distro if ros_distro is not None else (os.environ.get("ROS_DISTRO") or "jazzy")
        self._topics: dict[str, dict[str, Any]] = {}  # topic -> info (insertion ordered)
        self._topic_cid: dict[str, int] = {}
        self._schema_ids: dict[str, int] = {}
        self._closed = False
        try:
            self._mcap = McapFileWriter(
                self.mcap_path,
                compression=compression,
                compression_level=compression_level,
                chunk_size=chunk_size,
                chunk_interval_s=chunk_interval_s,
                fsync=fsync,
            )
        except BaseException:
            if created:
                shutil.rmtree(self.path, ignore_errors=True)
            raise
        # SequentialWriter::open -> storage->update_metadata(initial metadata)
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": dump_yaml_cpp(self._metadata())})

    # -- topics ---------------------------------------------------------------------------------
    def add_topic(
        self,
        name: str,
        type_name: str,
        qos_profiles: Sequence[Mapping[str, Any]] | None = None,
        *,
        type_description_hash: str | None = None,
        definition: str | None = None,
    ) -> int:
        """Register a topic; returns its MCAP channel id. The schema of ``type_name`` is written
        once per type. ``qos_profiles``: offered profiles (:func:`qos_profile_dict`); None -> [].
        Adding the same topic again with the same type returns the existing id."""
        self._check_open()
        full = normalize_type_name(type_name)
        if name in self._topics:
            if self._topics[name]["type"] != full:
                raise ValueError(f"topic {name!r} already added with type {self._topics[name]['type']}")
            return self._topic_cid[name]
        profiles = [normalize_qos_profile(p) for p in (qos_profiles or [])]
        thash = type_description_hash if type_description_hash is not None else type_hash(full)
        sid = self._schema_ids.get(full)
        if sid is None:
            text = definition if definition is not None else message_definition(full)
            sid = self._mcap.add_schema(full, "ros2msg", text.encode("utf-8"))
            self._schema_ids[full] = sid
        cid = self._mcap.add_channel(
            name,
            sid,
            "cdr",
            {"offered_qos_profiles": serialize_qos_profiles(profiles), "topic_type_hash": thash},
        )
        self._topics[name] = {
            "name": name,
            "type": full,
            "serialization_format": "cdr",
            "offered_qos_profiles": profiles,
            "type_description_hash": thash,
            "channel_id": cid,
        }
        self._topic_cid[name] = cid
        return cid

    def set_custom_data(self, key: str, value: str) -> None:
        """Set a ``custom_data`` entry of metadata.yaml (strings only, as rosbag2)."""
        if not isinstance(key, str) or not isinstance(value, str):
            raise TypeError(f"custom_data keys and values must be str, got {key!r}: {type(value).__name__}")
        self.custom_data[key] = value

    # -- messages -------------------------------------------------------------------------------
    def write(
        self,
        topic: str,
        cdr_bytes: bytes,
        log_time_ns: int,
        publish_time_ns: int | None = None,
        sequence: int = 0,
    ) -> None:
        """Append one serialized message. ``log_time_ns`` is rosbag2's receive time stamp."""
        try:
            cid = self._topic_cid[topic]
        except KeyError:
            self._check_open()
            raise KeyError(f"topic {topic!r} was not added (call add_topic first)") from None
        log = log_time_ns + self.time_offset_ns
        self._mcap.write(
            cid, cdr_bytes, log, log if publish_time_ns is None else publish_time_ns + self.time_offset_ns, sequence
        )

    def flush(self) -> None:
        """Write the open chunk to the file now (crash-safe point)."""
        self._mcap.flush()

    def message_counts(self) -> dict[str, int]:
        """Messages written so far, per topic."""
        if self._closed:
            return dict(self._final_counts)
        counts = self._mcap.channel_counts()
        return {name: counts[cid] for name, cid in self._topic_cid.items()}

    @property
    def message_count(self) -> int:
        """Messages written so far (all topics)."""
        return self._mcap.message_count()

    @property
    def flushed_message_count(self) -> int:
        """Messages already in completed chunks on disk: what a crash now would keep."""
        return self._mcap.flushed_message_count

    # -- closing --------------------------------------------------------------------------------
    def _metadata(self) -> dict[str, Any]:
        counts = self._mcap.channel_counts()
        rng = self._mcap.time_range()
        topics = [dict(t, message_count=counts[t["channel_id"]]) for t in self._topics.values()]
        return bag_metadata(
            file_name=self.file_name,
            topics=topics,
            starting_time=None if rng is None else rng[0],
            duration=0 if rng is None else rng[1] - rng[0],
            custom_data=self.custom_data,
            ros_distro=self.ros_distro,
        )

    def close(self) -> None:
        """Finish the MCAP (summary, footer, final ``rosbag2`` metadata) and write metadata.yaml."""
        if self._closed:
            return
        self._mcap.flush()
        meta = self._metadata()
        self._final_counts = self.message_counts()
        self._closed = True
        self._topic_cid = {}  # a write after close raises
        self._mcap.close([("rosbag2", {"serialized_metadata": dump_yaml_cpp(meta)})])
        write_metadata_yaml(self.path, meta)

    def abort(self) -> None:
        """Stop writing after a write error (a full disk): the MCAP is left unfinished, with every
        finished chunk intact, for ``spacecraft-sim bag check --recover``; no metadata.yaml."""
        if not self._closed:
            self._closed = True
            self._topic_cid = {}
            self._mcap.abort()

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f"bag {self.path} is closed")

    @property
    def closed(self) -> bool:
        return self._closed

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
