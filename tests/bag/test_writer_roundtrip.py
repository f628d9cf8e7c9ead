"""BagWriter output read back by independent readers (rosbags, mcap) and by our own check/read."""

from __future__ import annotations

import struct
import sys
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Metadata as McapMetadata
from mcap.stream_reader import StreamReader
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.rosbag2 import Reader as Rosbag2Reader

from spacecraft_sim.bag import (
    BagWriter,
    check_bag,
    message_definition,
    qos_profile_dict,
    read_messages,
)
from tests.support.rosbag2 import rosbags_v9_profile

from .conftest import assert_same, rosbags_rihs01

SCENARIO = 'name: arrs_spinner\nseed: 000\ntorques: [gravity_gradient, magnetic]\nnote: "quoted" & #hash\n'


def write_bag(path: Path, messages, **kw) -> dict[str, int]:
    """Write ``messages``; the CDR bytes written are stored in ``write_bag.cdr`` (serialize_message
    leaves CDR padding bytes uninitialized, so serializing twice need not give equal bytes)."""
    qos = {
        "/clock": [qos_profile_dict("best_effort", "volatile", depth=1)],
        "/attitude": [qos_profile_dict(depth=10), qos_profile_dict("best_effort", "volatile", "keep_all", 0)],
    }
    with BagWriter(path, custom_data={"scenario": SCENARIO, "seed": "000"}, **kw) as w:
        for topic, typ, _, _ in messages:
            w.add_topic(topic, typ, qos.get(topic, [qos_profile_dict()]))
        write_bag.cdr = [serialize_message(msg) for _, _, msg, _ in messages]
        for (topic, _, _, t), data in zip(messages, write_bag.cdr, strict=True):
            w.write(topic, data, t, publish_time_ns=t - 1000)
        counts = w.message_counts()
    return counts


@pytest.mark.parametrize("compression", [None, "zstd", "lz4"])
def test_anyreader_decodes_with_embedded_schemas_only(tmp_path: Path, messages, compression) -> None:
    bag = tmp_path / "run"
    write_bag(bag, messages, compression=compression, chunk_size=4096)
    by_key = {(topic, t): msg for topic, _, msg, t in messages}
    # No default_typestore: AnyReader builds its typestore from the MCAP ros2msg schemas alone,
    # and checks each type's RIHS01 hash (from metadata.yaml) against those definitions.
    with AnyReader([bag]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == {t: ty for t, ty, _, _ in messages}
        n = 0
        last = -1
        for conn, t, raw in reader.messages():
            assert t >= last
            last = t
            assert_same(by_key[(conn.topic, t)], reader.deserialize(raw, conn.msgtype), conn.topic)
            n += 1
    assert n == len(messages)


def test_rosbag2_reader_metadata(tmp_path: Path, messages) -> None:
    bag = tmp_path / "run"
    counts = write_bag(bag, messages)
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "run_0.mcap"]
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert list(info) == [
        "version",
        "storage_identifier",
        "duration",
        "starting_time",
        "message_count",
        "topics_with_message_count",
        "compression_format",
        "compression_mode",
        "relative_file_paths",
        "files",
        "custom_data",
        "ros_distro",
    ]
    times = [t for *_, t in messages]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["message_count"] == len(messages) == sum(counts.values())
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(times)
    assert info["duration"]["nanoseconds"] == max(times) - min(times)
    assert info["relative_file_paths"] == ["run_0.mcap"]
    assert info["files"] == [
        {
            "path": "run_0.mcap",
            "starting_time": {"nanoseconds_since_epoch": min(times)},
            "duration": {"nanoseconds": max(times) - min(times)},
            "message_count": len(messages),
        }
    ]
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    assert info["custom_data"] == {"scenario": SCENARIO, "seed": "000"}
    assert info["ros_distro"] == "jazzy"
    for entry in info["topics_with_message_count"]:
        tm = entry["topic_metadata"]
        assert entry["message_count"] == counts[tm["name"]]
        assert tm["serialization_format"] == "cdr"
        assert tm["type_description_hash"] == rosbags_rihs01(tm["type"])
        assert isinstance(tm["offered_qos_profiles"], list)  # v9: a sequence, not a string
        assert list(tm["offered_qos_profiles"][0]) == list(rosbags_v9_profile())  # rosbags' key order

    with Rosbag2Reader(bag) as reader:
        assert reader.message_count == len(messages)
        times = [t for *_, t in messages]
        assert (reader.start_time, reader.end_time) == (min(times), max(times) + 1)
        assert reader.ros_distro == "jazzy"
        assert reader.storage.metadata.custom == {"scenario": SCENARIO, "seed": "000"}
        conns = {c.topic: c for c in reader.connections}
        assert {t: c.msgcount for t, c in conns.items()} == counts
        att = conns["/attitude"].ext.offered_qos_profiles
        assert [q.reliability for q in att] == [QosReliability.RELIABLE, QosReliability.BEST_EFFORT]
        assert [q.durability for q in att] == [QosDurability.TRANSIENT_LOCAL, QosDurability.VOLATILE]
        assert [q.history for q in att] == [QosHistory.KEEP_LAST, QosHistory.KEEP_ALL]
        assert att[0].depth == 10 and att[0].deadline.sec == 9223372036
        assert conns["/odom"].digest == rosbags_rihs01("nav_msgs/msg/Odometry")
        assert sum(1 for _ in reader.messages()) == len(messages)


def test_mcap_layout_read_by_mcap_library(tmp_path: Path, messages) -> None:
    bag = tmp_path / "run"
    write_bag(bag, messages, chunk_size=2048)
    mcap_file = bag / "run_0.mcap"
    with open(mcap_file, "rb") as f:
        records = list(StreamReader(f, validate_crcs=True).records)  # chunk, data and record CRCs
    kinds = [type(r).__name__ for r in records]
    assert kinds[0] == "Header" and records[0].profile == "ros2"
    assert kinds[1] == "Metadata" and records[1].name == "rosbag2"  # written at open, like Jazzy
    assert set(records[1].metadata) == {"serialized_metadata"}
    first = yaml.safe_load(records[1].metadata["serialized_metadata"])
    assert first["message_count"] == 0 and first["topics_with_message_count"] == []
    assert first["custom_data"]["seed"] == "000"
    rosbag2_records = [r for r in records if isinstance(r, McapMetadata) and r.name == "rosbag2"]
    assert len(rosbag2_records) == 2  # open + close, as SequentialWriter does
    final = yaml.safe_load(rosbag2_records[-1].metadata["serialized_metadata"])
    assert final == yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert kinds[-1] == "Footer"

    with open(mcap_file, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary.statistics.message_count == len(messages)
        assert summary.statistics.chunk_count == len(summary.chunk_indexes) > 1
        schemas = {s.name: s for s in summary.schemas.values()}
        assert len(schemas) == len({ty for _, ty, _, _ in messages})  # one schema per type
        for s in schemas.values():
            assert s.encoding == "ros2msg"
            assert s.data.decode() == message_definition(s.name)
        for ch in summary.channels.values():
            assert ch.message_encoding == "cdr"
            assert set(ch.metadata) == {"offered_qos_profiles", "topic_type_hash"}
            assert ch.metadata["topic_type_hash"] == rosbags_rihs01(summary.schemas[ch.schema_id].name)
            assert ch.metadata["offered_qos_profiles"].startswith("- history: keep_last\n  depth: ")
        got = [
            (ch.topic, m.log_time, m.publish_time, m.sequence, m.data)
            for _, ch, m in reader.iter_messages(log_time_order=True)
        ]
    want = sorted(
        ((topic, t, t - 1000, 0, data) for (topic, _, _, t), data in zip(messages, write_bag.cdr, strict=True)),
        key=lambda x: x[1],
    )
    assert got == want


def test_check_and_read_messages(tmp_path: Path, messages) -> None:
    bag = tmp_path / "run"
    counts = write_bag(bag, messages, compression="zstd", chunk_size=3000)
    rep = check_bag(bag)
    assert rep.ok, rep.problems
    assert rep.finished and rep.message_count == len(messages) and rep.message_counts() == counts
    assert rep.custom_data["scenario"] == SCENARIO and rep.ros_distro == "jazzy"
    assert all(t.schema_ok for t in rep.topics.values())
    got = list(read_messages(bag))
    want = sorted(
        ((topic, ty, t, data) for (topic, ty, _, t), data in zip(messages, write_bag.cdr, strict=True)),
        key=lambda x: x[2],
    )
    assert got == want
    only = list(read_messages(bag / "run_0.mcap", topics=["/odom", "/clock"]))
    assert only == [x for x in want if x[0] in ("/odom", "/clock")]


def test_out_of_order_log_times_are_read_in_order(tmp_path: Path) -> None:
    from std_msgs.msg import String

    times = [50, 10, 40, 20, 30, 5, 45, 15] * 50
    with BagWriter(tmp_path / "ooo", chunk_size=600) as w:
        w.add_topic("/a", "std_msgs/msg/String")
        w.add_topic("/b", "std_msgs/msg/String")
        for k, t in enumerate(times):
            w.write("/a" if k % 3 else "/b", serialize_message(String(data=str(k))), t + k)
    got = [t for _, _, t, _ in read_messages(tmp_path / "ooo")]
    assert got == sorted(t + k for k, t in enumerate(times))
    with AnyReader([tmp_path / "ooo"]) as r:
        assert [t for _, t, _ in r.messages()] == got
    assert check_bag(tmp_path / "ooo").ok


def test_writer_api_contract(tmp_path: Path) -> None:
    from std_msgs.msg import String

    with pytest.raises(FileExistsError):
        (tmp_path / "busy").mkdir()
        (tmp_path / "busy" / "x").write_text("x")
        BagWriter(tmp_path / "busy")
    w = BagWriter(tmp_path / "b")
    a = w.add_topic("/a", "std_msgs/msg/String")
    assert w.add_topic("/a", "std_msgs/String") == a  # same topic again: same channel
    b = w.add_topic("/b", "std_msgs/msg/String")
    assert b != a
    with pytest.raises(ValueError):
        w.add_topic("/a", "std_msgs/msg/Header")
    with pytest.raises(KeyError, match="/nope"):
        w.write("/nope", b"", 0)
    data = serialize_message(String(data="x"))
    w.write("/a", data, 1)
    w.write("/b", data, 2)
    with pytest.raises(TypeError):
        w.write("/a", "not bytes", 3)  # type: ignore[arg-type]
    with pytest.raises(struct.error):
        w.write("/a", data, -1)
    assert w.message_counts() == {"/a": 1, "/b": 1} and w.message_count == 2
    assert w.flushed_message_count == 0
    w.flush()
    assert w.flushed_message_count == 2
    w.close()
    w.close()  # idempotent
    assert w.closed and w.message_counts() == {"/a": 1, "/b": 1}
    with pytest.raises(ValueError, match="closed"):
        w.write("/a", data, 3)
    with pytest.raises(TypeError):
        BagWriter(tmp_path / "c", custom_data={"k": 1})  # type: ignore[dict-item]
    with Rosbag2Reader(tmp_path / "b") as r:
        assert r.message_count == 2
    with AnyReader([tmp_path / "b"]) as r:
        schemas = {c.msgdef.data for c in r.connections}
    assert len(schemas) == 1  # one schema record shared by both channels


def test_empty_bag(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "empty") as w:
        w.add_topic("/a", "geometry_msgs/msg/WrenchStamped", [qos_profile_dict()])
    info = yaml.safe_load((tmp_path / "empty" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == 0
    assert info["starting_time"]["nanoseconds_since_epoch"] == 2**63 - 1  # as rosbag2 (max ns)
    assert info["custom_data"] is None  # yaml-cpp writes the empty map as "~"
    rep = check_bag(tmp_path / "empty")
    assert rep.ok, rep.problems
    with AnyReader([tmp_path / "empty"]) as r:
        assert list(r.messages()) == []
    assert list(read_messages(tmp_path / "empty")) == []


def test_package_does_not_import_rclpy(tmp_path: Path) -> None:
    import subprocess

    code = (
        "import sys, spacecraft_sim.bag as b; "
        "w = b.BagWriter(sys.argv[1]); w.add_topic('/a', 'nav_msgs/msg/Odometry'); w.write('/a', b'\\0\\1\\0\\0', 1); "
        "w.close(); b.check_bag(sys.argv[1]); list(b.read_messages(sys.argv[1])); "
        "bad = [m for m in sys.modules if m.startswith(('rclpy', 'rosidl', 'rosbags'))]; "
        "assert not bad, bad"
    )
    env = {"PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    subprocess.run([sys.executable, "-c", code, str(tmp_path / "x")], check=True, env=env, timeout=60)
