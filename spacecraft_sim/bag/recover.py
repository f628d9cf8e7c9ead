"""Recovery of an unfinished bag (its writer killed): every complete record kept (a chunk only if whole
and its CRC matches), a finished MCAP and metadata.yaml written from them, the original kept as
``<file>.mcap.unfinished``."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, BinaryIO

from mcap.records import Channel, Chunk, DataEnd, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from .check import BagReport, check_bag
from .errors import _READ_ERRORS, BagWriteError
from .mcap_writer import DEFAULT_CHUNK_SIZE, McapFileWriter
from .metadata import _custom_data, _qos_list, _resolve, _rosbag2_info, bag_metadata, write_metadata_yaml
from .qos import dump_yaml_cpp
from .scan import _indexed_metadata, _read_header, _read_summary, _scan

__all__ = ["UNFINISHED_SUFFIX", "recover_bag"]

UNFINISHED_SUFFIX = ".unfinished"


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
