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

The MCAP records themselves are written by :class:`~.mcap_writer.McapFileWriter`, the metadata.yaml
by :func:`~.metadata.bag_metadata` and :func:`~.metadata.write_metadata_yaml` (both re-exported here).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Self

from .mcap_writer import DEFAULT_CHUNK_SIZE, MAGIC, McapFileWriter
from .metadata import METADATA_VERSION, bag_metadata, write_metadata_yaml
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
