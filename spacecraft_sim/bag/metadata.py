"""A bag's folder and its YAML texts, read and written: the ``metadata.yaml`` a bag is closed with
(:func:`bag_metadata`, :func:`write_metadata_yaml`, rosbag2 Jazzy's version 9), and, when a bag is
read, where its MCAP file is, metadata.yaml, the channels' QoS and the ``rosbag2`` metadata record,
each read within :mod:`spacecraft_sim.yamlsafe`'s bounds (a damaged or hostile text is a problem in
the report, not a crash)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from mcap.records import Channel, Metadata

from .. import yamlsafe
from .errors import BagNotFoundError
from .mcap_writer import INT64_MAX
from .qos import dump_yaml_cpp, normalize_qos_profile

METADATA_VERSION = 9

MAX_METADATA_BYTES = 64 << 20
"""Largest metadata.yaml read (one of a bag with a thousand topics is about 1 MiB)."""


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
