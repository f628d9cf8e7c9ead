"""Check rosbag2 MCAP bags without ROS (with its siblings: recover and read them).

* :func:`check_bag` (here) -- parse the MCAP (framing, chunks and their CRCs, schemas, channels), compare
  its summary (statistics, chunk indexes) and ``metadata.yaml`` with what the data section really
  holds, and say whether the file is finished (has summary and footer).
* :func:`~.recover.recover_bag` -- for a file left unfinished by a killed writer: read every complete record
  (a chunk counts only if it is whole and its CRC matches), write a finished MCAP and
  ``metadata.yaml`` from it, keep the original as ``<file>.mcap.unfinished``.
* :func:`~.read.read_messages` -- ``(topic, type_name, log_time_ns, cdr_bytes)`` in log-time order,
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
and walking a damaged data section by each record's own framing length (see :func:`.scan._scan`).

The modules: :mod:`.errors` (the exceptions), :mod:`.scan` (reading the file: header, footer,
summary, the record-by-record scan), :mod:`.metadata` (the bag's folder and YAML texts), this one
(the report), :mod:`.recover`, :mod:`.read`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.records import Channel

from .errors import _READ_ERRORS, NotMcapError, _describe
from .metadata import _custom_data, _load_metadata_yaml, _load_yaml, _qos_list, _resolve, _rosbag2_info
from .scan import _indexed_metadata, _read_header, _read_summary, _scan, _ScanResult

__all__ = ["BagReport", "TopicReport", "check_bag"]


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
