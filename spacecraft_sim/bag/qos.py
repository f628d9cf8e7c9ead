"""QoS profiles as rosbag2 Jazzy stores them, and a yaml-cpp style YAML emitter.

rosbag2 Jazzy (metadata version 9) serializes each offered QoS profile
(``rosbag2_storage/src/rosbag2_storage/qos.cpp``, ``YAML::convert<rclcpp::QoS>::encode``) as a map
with the keys, in this order: ``history``, ``depth``, ``reliability``, ``durability``, ``deadline``,
``lifespan``, ``liveliness``, ``liveliness_lease_duration``, ``avoid_ros_namespace_conventions``.
From version 9 the four policies are the *names* of ``rmw_qos_*_policy_to_str`` (``keep_last``,
``reliable``, ``transient_local``, ``automatic``, ... and ``unknown``); up to version 8 they were the
integer enum values (still accepted here and converted). Durations are ``{sec, nsec}`` maps;
publishers discovered through Fast DDS report ``RMW_DURATION_INFINITE`` = ``{sec: 9223372036,
nsec: 854775807}``, which is the default here.

Where the profiles go:

* MCAP channel metadata ``offered_qos_profiles``: a *string*, ``YAML::Dump`` of the sequence
  (``serialize_rclcpp_qos_vector``, version 9) -- :func:`serialize_qos_profiles`;
* ``metadata.yaml`` (version 9): a YAML *sequence* of those maps (not a string; only version <= 8
  stored a string there).

:func:`dump_yaml_cpp` reproduces yaml-cpp's block emitter (2-space indent, sequences indented
under their key, ``~`` for null, ``[]`` for an empty sequence, double-quoted strings with yaml-cpp's
escapes when a plain scalar is not allowed, no trailing newline).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import yaml

__all__ = [
    "DURATION_INFINITE",
    "DURATION_UNSPECIFIED",
    "QOS_PROFILE_KEYS",
    "dump_yaml_cpp",
    "normalize_qos_profile",
    "qos_profile_dict",
    "serialize_qos_profiles",
]

#: RMW_DURATION_INFINITE as (sec, nsec).
DURATION_INFINITE = (9223372036, 854775807)
#: RMW_DURATION_UNSPECIFIED as (sec, nsec).
DURATION_UNSPECIFIED = (0, 0)

# rmw enum values (rmw/types.h, Jazzy) -> names written by rosbag2 >= metadata version 9.
_HISTORY = {0: "system_default", 1: "keep_last", 2: "keep_all", 3: "unknown"}
_RELIABILITY = {0: "system_default", 1: "reliable", 2: "best_effort", 3: "unknown", 4: "best_available"}
_DURABILITY = {0: "system_default", 1: "transient_local", 2: "volatile", 3: "unknown", 4: "best_available"}
_LIVELINESS = {0: "system_default", 1: "automatic", 3: "manual_by_topic", 4: "unknown", 5: "best_available"}


def _policy(value: str | int, table: dict[int, str], what: str) -> str:
    if isinstance(value, bool):
        raise TypeError(f"invalid {what} policy {value!r}")
    if isinstance(value, int):
        try:
            return table[value]
        except KeyError:
            raise ValueError(f"invalid {what} policy value {value}; known: {table}") from None
    name = str(getattr(value, "name", value)).lower()
    if name not in table.values():
        raise ValueError(f"invalid {what} policy {value!r}; expected one of {sorted(table.values())}")
    return name


def _duration(value: Any, what: str) -> dict[str, int]:
    """(sec, nsec) | {'sec','nsec'} | int nanoseconds | None (infinite) -> {'sec', 'nsec'}."""
    if value is None:
        sec, nsec = DURATION_INFINITE
    elif isinstance(value, Mapping):
        sec, nsec = int(value["sec"]), int(value["nsec"])
    elif isinstance(value, int) and not isinstance(value, bool):
        sec, nsec = divmod(value, 1_000_000_000)
    else:
        sec, nsec = (int(v) for v in value)
    if sec < 0 or nsec < 0:
        raise ValueError(f"{what} must not be negative: {value!r}")
    return {"sec": sec, "nsec": nsec}


QOS_PROFILE_KEYS = (
    "history",
    "depth",
    "reliability",
    "durability",
    "deadline",
    "lifespan",
    "liveliness",
    "liveliness_lease_duration",
    "avoid_ros_namespace_conventions",
)
"""The keys of an offered QoS profile, in the order rosbag2 Jazzy writes them (:func:`qos_profile_dict`)."""


def qos_profile_dict(
    reliability: str | int = "reliable",
    durability: str | int = "transient_local",
    history: str | int = "keep_last",
    depth: int = 10,
    *,
    deadline: Any = None,
    lifespan: Any = None,
    liveliness: str | int = "automatic",
    liveliness_lease_duration: Any = None,
    avoid_ros_namespace_conventions: bool = False,
) -> dict[str, Any]:
    """One offered QoS profile in rosbag2 Jazzy's (version 9) form.

    Policies are names (``"reliable"``, ``"best_effort"``, ``"transient_local"``, ``"volatile"``,
    ``"keep_last"``, ``"keep_all"``, ``"automatic"``, ``"manual_by_topic"``, ``"system_default"``,
    ``"best_available"``, ``"unknown"``), rmw enum integers or rclpy policy enums (by name).
    Durations are ``(sec, nsec)``, ``{"sec", "nsec"}`` or integer nanoseconds; ``None`` means
    ``RMW_DURATION_INFINITE`` (what rmw reports for a publisher that did not set them).
    """
    if int(depth) < 0:
        raise ValueError(f"depth must not be negative: {depth}")
    return {
        "history": _policy(history, _HISTORY, "history"),
        "depth": int(depth),
        "reliability": _policy(reliability, _RELIABILITY, "reliability"),
        "durability": _policy(durability, _DURABILITY, "durability"),
        "deadline": _duration(deadline, "deadline"),
        "lifespan": _duration(lifespan, "lifespan"),
        "liveliness": _policy(liveliness, _LIVELINESS, "liveliness"),
        "liveliness_lease_duration": _duration(liveliness_lease_duration, "liveliness_lease_duration"),
        "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions),
    }


def normalize_qos_profile(profile: Mapping[str, Any]) -> dict[str, Any]:
    """Validate a profile dict (v8 integers or v9 names) and return it in v9 form and key order."""
    missing = set(QOS_PROFILE_KEYS) - set(profile)
    if missing:
        raise ValueError(f"QoS profile lacks {sorted(missing)}: {dict(profile)!r}")
    return qos_profile_dict(**{key: profile[key] for key in QOS_PROFILE_KEYS})


def serialize_qos_profiles(profiles: Sequence[Mapping[str, Any]] | None) -> str:
    """The ``offered_qos_profiles`` channel-metadata string, as ``serialize_rclcpp_qos_vector``."""
    return dump_yaml_cpp([normalize_qos_profile(p) for p in (profiles or [])])


# ---------------------------------------------------------------------------------------------
# yaml-cpp style emitter (block style, as YAML::Dump / operator<< on a YAML::Node)

_PLAIN_START_BAD = set(",[]{}#&*!|>'\"%@`")
_NOT_PRINTABLE = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f\u0080-\u0084\u0086-\u009f]")


def _is_valid_plain_scalar(s: str) -> bool:
    """yaml-cpp 0.8 ``IsValidPlainScalar`` for the block context (non-ASCII allowed)."""
    if s in ("", "~", "null", "Null", "NULL"):
        return False
    c0 = s[0]
    if c0 in " \t\r\n" or c0 in _PLAIN_START_BAD:
        return False
    if c0 in "-?:" and (len(s) == 1 or s[1] in " \t\r\n"):
        return False
    if s.endswith(" "):
        return False
    if "\t" in s or "\n" in s or "\r" in s or "&" in s or "\ufeff" in s:
        return False
    if _NOT_PRINTABLE.search(s):
        return False
    for i, ch in enumerate(s):
        if ch == ":" and (i + 1 == len(s) or s[i + 1] in " \t\r\n"):
            return False
        if ch == "#" and i > 0 and s[i - 1] in " \t\r\n":
            return False
    return True


_ESCAPES = {'"': '\\"', "\\": "\\\\", "\n": "\\n", "\t": "\\t", "\r": "\\r", "\b": "\\b", "\f": "\\f"}
"""yaml-cpp's two-character escapes in a double-quoted scalar."""


def _double_quoted(s: str) -> str:
    """yaml-cpp ``WriteDoubleQuotedString`` (default escaping: non-ASCII kept as UTF-8)."""
    out = ['"']
    for ch in s:
        cp = ord(ch)
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif cp < 0x20 or 0x80 <= cp <= 0xA0:
            out.append(f"\\x{cp:02x}")
        elif cp == 0xFEFF:
            out.append("\\ufeff")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _scalar(value: Any) -> str:
    if value is None:
        return "~"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    s = str(value)
    if _is_valid_plain_scalar(s):
        # Deliberate addition to yaml-cpp's rule (which would write e.g. the string "42" or "true"
        # plain): quote strings a YAML 1.1 reader would not read back as the same string, so Python
        # readers (PyYAML, ruamel) get strings back. yaml-cpp reads both forms as std::string.
        try:
            back = yaml.safe_load(s)
        except yaml.YAMLError:
            back = None
        if back == s and isinstance(back, str):
            return s
    return _double_quoted(s)


def _is_container(v: Any) -> bool:
    return isinstance(v, Mapping) or (isinstance(v, Sequence) and not isinstance(v, (str, bytes)))


def _empty_container(v: Any) -> str:
    return "{}" if isinstance(v, Mapping) else "[]"


def _emit(node: Any, col: int, lines: list[str], first_prefix: str | None = None) -> None:
    """Emit a non-empty container whose first line starts with ``first_prefix`` (else indent)."""
    pad = " " * col
    if isinstance(node, Mapping):
        for i, (key, value) in enumerate(node.items()):
            head = (first_prefix if (i == 0 and first_prefix is not None) else pad) + _scalar(key) + ":"
            if _is_container(value):
                if len(value) == 0:
                    lines.append(head)
                    lines.append(" " * (col + 2) + _empty_container(value))
                else:
                    lines.append(head)
                    _emit(value, col + 2, lines)
            else:
                lines.append(head + " " + _scalar(value))
    else:
        for i, item in enumerate(node):
            head = (first_prefix if (i == 0 and first_prefix is not None) else pad) + "- "
            if _is_container(item):
                if len(item) == 0:
                    lines.append(head + _empty_container(item))
                else:
                    _emit(item, col + 2, lines, first_prefix=head)
            else:
                lines.append(head + _scalar(item))


def dump_yaml_cpp(node: Any) -> str:
    """``YAML::Dump`` of a node built from dicts, lists, str, int, bool and None."""
    if not _is_container(node):
        return _scalar(node)
    if len(node) == 0:
        return _empty_container(node)
    lines: list[str] = []
    _emit(node, 0, lines)
    return "\n".join(lines)
