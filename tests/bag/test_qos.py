"""QoS profiles and the yaml-cpp style emitter."""

from __future__ import annotations

import pytest
import yaml
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, ReliabilityPolicy
from rosbags.interfaces import QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.rosbag2.metadata import parse_qos

from spacecraft_sim.bag.qos import dump_yaml_cpp, qos_profile_dict, serialize_qos_profiles
from tests.support.rosbag2 import rosbags_v9_profile

INF = {"sec": 9223372036, "nsec": 854775807}


def test_profile_dict_defaults_and_order() -> None:
    """The defaults and the key order against rosbags' own v9 writer (an independent library)."""
    p = qos_profile_dict(depth=7)
    want = rosbags_v9_profile(depth=7)
    assert p == want
    assert list(p) == list(want)
    assert want["deadline"] == INF


def test_policy_names_are_rmw_names() -> None:
    # rclpy's short_key is rmw_qos_*_policy_to_str, what rosbag2 v9 writes
    for enum, kw in (
        (ReliabilityPolicy, "reliability"),
        (DurabilityPolicy, "durability"),
        (HistoryPolicy, "history"),
        (LivelinessPolicy, "liveliness"),
    ):
        for member in enum:
            assert qos_profile_dict(**{kw: member})[kw] == member.short_key
            assert qos_profile_dict(**{kw: member.value})[kw] == member.short_key  # v8 integers
            assert qos_profile_dict(**{kw: member.short_key})[kw] == member.short_key
    with pytest.raises(ValueError):
        qos_profile_dict(reliability="sometimes")
    with pytest.raises(ValueError):
        qos_profile_dict(durability=7)
    with pytest.raises(ValueError):
        qos_profile_dict(depth=-1)


def test_durations() -> None:
    p = qos_profile_dict(
        deadline=(1, 5), lifespan=2_500_000_000, liveliness_lease_duration={"sec": 0, "nsec": 0}
    )
    assert p["deadline"] == {"sec": 1, "nsec": 5}
    assert p["lifespan"] == {"sec": 2, "nsec": 500_000_000}
    assert p["liveliness_lease_duration"] == {"sec": 0, "nsec": 0}


def test_channel_string_is_yaml_cpp_dump() -> None:
    s = serialize_qos_profiles([qos_profile_dict("best_effort", "volatile", depth=1, deadline=(0, 0))])
    assert s == (
        "- history: keep_last\n"
        "  depth: 1\n"
        "  reliability: best_effort\n"
        "  durability: volatile\n"
        "  deadline:\n"
        "    sec: 0\n"
        "    nsec: 0\n"
        "  lifespan:\n"
        "    sec: 9223372036\n"
        "    nsec: 854775807\n"
        "  liveliness: automatic\n"
        "  liveliness_lease_duration:\n"
        "    sec: 9223372036\n"
        "    nsec: 854775807\n"
        "  avoid_ros_namespace_conventions: false"
    )
    assert serialize_qos_profiles([]) == "[]"
    (q,) = parse_qos(s)
    assert (q.history, q.depth, q.reliability, q.durability, q.liveliness) == (
        QosHistory.KEEP_LAST,
        1,
        QosReliability.BEST_EFFORT,
        QosDurability.VOLATILE,
        QosLiveliness.AUTOMATIC,
    )


def test_dump_yaml_cpp_style() -> None:
    node = {
        "a": {"b": 1, "c": ""},
        "seq": [{"x": {"y": True}, "z": "w"}, "plain"],
        "empty": [],
        "none": None,
        "text": 'line 1\nsays "hi"\t\\ & done',
        "numeric_string": "000",
        "colon": "a: b",
        "path": "/sensors/imu",
    }
    out = dump_yaml_cpp(node)
    assert out == (
        "a:\n"
        "  b: 1\n"
        '  c: ""\n'
        "seq:\n"
        "  - x:\n"
        "      y: true\n"
        "    z: w\n"
        "  - plain\n"
        "empty:\n"
        "  []\n"
        "none: ~\n"
        'text: "line 1\\nsays \\"hi\\"\\t\\\\ & done"\n'
        'numeric_string: "000"\n'
        'colon: "a: b"\n'
        "path: /sensors/imu"
    )
    assert yaml.safe_load(out) == node
