"""Schema text and type hashes against an independent reading of the installed .msg/.json files."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from spacecraft_sim.bag.msgdefs import MessageDefinitionError, message_definition, share_dirs, type_hash

from .conftest import rosbags_rihs01

SHARE = Path(sys.prefix) / "share"
SEP = "\n" + "=" * 80 + "\nMSG: "
BUILTIN = {
    "bool",
    "byte",
    "char",
    "float32",
    "float64",
    "int8",
    "uint8",
    "int16",
    "uint16",
    "int32",
    "uint32",
    "int64",
    "uint64",
    "string",
}


def field_types(text: str, pkg: str) -> list[str]:
    """Independent line parser: non-primitive field types of a .msg, qualified as written."""
    out = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        typ = line.split()[0].split("[", 1)[0]
        if typ.split("<=", 1)[0] in BUILTIN:
            continue
        out.append(typ if "/" in typ else f"{pkg}/{typ}")
    return out


def expected_definition(type_name: str, share: Path = SHARE) -> str:
    pkg, _, name = type_name.split("/")
    root = (share / pkg / "msg" / f"{name}.msg").read_text()
    out = [root]
    seen: set[str] = set()

    def visit(text: str, pkg: str) -> None:
        for dep in sorted(set(field_types(text, pkg))):
            if dep in seen:
                continue
            seen.add(dep)
            dpkg, dname = dep.split("/")
            dtext = (share / dpkg / "msg" / f"{dname}.msg").read_text()
            out.append(SEP + dep + "\n" + dtext)
            visit(dtext, dpkg)

    visit(root, pkg)
    return "".join(out)


TYPES = [
    "std_msgs/msg/String",
    "std_msgs/msg/Header",
    "std_msgs/msg/Float64MultiArray",
    "geometry_msgs/msg/WrenchStamped",
    "geometry_msgs/msg/Vector3Stamped",
    "geometry_msgs/msg/QuaternionStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "nav_msgs/msg/Odometry",
    "sensor_msgs/msg/Imu",
    "sensor_msgs/msg/MagneticField",
    "rosgraph_msgs/msg/Clock",
]


@pytest.mark.parametrize("type_name", TYPES)
def test_definition_matches_independent_build(type_name: str) -> None:
    assert message_definition(type_name) == expected_definition(type_name)


def test_odometry_layout_and_order() -> None:
    text = message_definition("nav_msgs/msg/Odometry")
    # root text first, verbatim (comments kept, no MSG line for the root)
    assert text.startswith((SHARE / "nav_msgs/msg/Odometry.msg").read_text())
    assert not text.startswith("=")
    names = [part.split("\n", 1)[0] for part in text.split(SEP)[1:]]
    # depth-first, dependencies of each file in sorted order, each once, named as written (pkg/Type)
    assert names == [
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3",
        "std_msgs/Header",
        "builtin_interfaces/Time",
    ]
    # the separator is preceded by a newline added after the previous file's own final newline
    assert "\n\n" + "=" * 80 + "\nMSG: geometry_msgs/PoseWithCovariance\n# This represents" in text
    assert message_definition("nav_msgs/Odometry") == text


def test_primitive_only_type_has_no_dependencies() -> None:
    assert message_definition("std_msgs/msg/String") == (SHARE / "std_msgs/msg/String.msg").read_text()
    assert SEP not in message_definition("geometry_msgs/msg/Vector3")


@pytest.mark.parametrize("type_name", TYPES)
def test_type_hash_matches_rosbags_computation(type_name: str) -> None:
    """Our hash (read from the installed .json) equals the one rosbags computes from its own Jazzy
    type definitions, and the one it computes from the schema text we embed in the bag."""
    pkg, _, name = type_name.split("/")
    want = rosbags_rihs01(type_name)
    assert want.startswith("RIHS01_") and len(want) == 7 + 64
    assert type_hash(type_name) == want
    assert type_hash(f"{pkg}/{name}") == want
    from_schema = get_typestore(Stores.EMPTY)
    from_schema.register(get_types_from_msg(message_definition(type_name), type_name))
    assert from_schema.hash_rihs01(type_name) == want


def test_missing_type_error_names_type_and_dirs() -> None:
    with pytest.raises(MessageDefinitionError) as err:
        message_definition("std_msgs/msg/NoSuchType")
    assert "std_msgs/msg/NoSuchType" in str(err.value) and str(SHARE) in str(err.value)
    with pytest.raises(MessageDefinitionError, match="no_such_msgs"):
        type_hash("no_such_msgs/msg/Thing")
    with pytest.raises(MessageDefinitionError, match="not understood"):
        message_definition("not a type")


def test_ament_prefix_path_searched_first(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    share = tmp_path / "overlay" / "share"
    (share / "fake_msgs" / "msg").mkdir(parents=True)
    (share / "fake_msgs" / "msg" / "Thing.msg").write_text(
        "# a test type\nstd_msgs/Header header\nfloat64[3] v\nPart[] parts\nuint8 K=3\n"
    )
    (share / "fake_msgs" / "msg" / "Part.msg").write_text("string name\n")
    (share / "fake_msgs" / "msg" / "Thing.json").write_text(
        json.dumps(
            {"type_hashes": [{"type_name": "fake_msgs/msg/Thing", "hash_string": "RIHS01_" + "0" * 64}]}
        )
    )
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "overlay") + ":" + str(tmp_path / "nowhere"))
    assert share_dirs()[:3] == [share, tmp_path / "nowhere" / "share", SHARE]
    text = message_definition("fake_msgs/msg/Thing")
    assert [p.split("\n", 1)[0] for p in text.split(SEP)[1:]] == [
        "fake_msgs/Part",
        "std_msgs/Header",
        "builtin_interfaces/Time",
    ]
    assert type_hash("fake_msgs/msg/Thing") == "RIHS01_" + "0" * 64
    monkeypatch.delenv("AMENT_PREFIX_PATH")
    with pytest.raises(MessageDefinitionError):  # no stale cache once the overlay is gone
        message_definition("fake_msgs/msg/Thing")
