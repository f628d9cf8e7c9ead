"""Message definitions (MCAP ``ros2msg`` schemas) and type hashes, without ROS.

The schema text is built by the rule rosbag2 Jazzy uses when recording
(``rosbag2_cpp/src/rosbag2_cpp/message_definitions/local_message_definition_source.cpp``,
``LocalMessageDefinitionSource::get_full_text``):

* the root type's ``.msg`` file, verbatim (comments and blank lines kept, no header line);
* its dependencies are the field types found by the regex
  ``(?:^|\\n)\\s*([a-zA-Z0-9_/]+)(?:\\[[^\\]]*\\])?\\s+`` over the whole file text, minus the
  primitive names ``bool byte char float32 float64 int8 uint8 int16 uint16 int32 uint32 int64
  uint64 string``; a name without ``/`` is qualified with the current package
  (``Pose`` in geometry_msgs -> ``geometry_msgs/Pose``), a qualified name is kept as written
  (``std_msgs/Header``, ``builtin_interfaces/Time``); the set of a file's dependencies is a
  ``std::set`` and therefore visited in byte-wise sorted order;
* a depth-first, pre-order walk appends, for every dependency not seen before (de-duplicated
  over the whole walk by the name as written), ``"\\n"`` + 80 ``=`` + ``"\\n"`` +
  ``"MSG: pkg/Type\\n"`` + that file's text (and, recursively, its own new dependencies).

``Header`` is therefore not special: it is ``std_msgs/Header`` because the ``.msg`` files spell it
so. Files are looked up like ament does: ``<share>/<pkg>/msg/<Type>.msg`` in the first share
directory that has the package.

Type hashes (``RIHS01_...``) come from the ``type_hashes`` list of the ``.json`` type description
that rosidl installs next to each ``.msg``.
"""

from __future__ import annotations

import functools
import json
import os
import re
import sys
from pathlib import Path

__all__ = [
    "MessageDefinitionError",
    "message_definition",
    "normalize_type_name",
    "share_dirs",
    "type_hash",
]

SEPARATOR = "=" * 80

#: Field types rosbag2 treats as primitive (``PRIMITIVE_TYPES`` there; note: no ``wstring``).
PRIMITIVE_TYPES = frozenset(
    {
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
)

_PACKAGE_TYPENAME = re.compile(r"^([a-zA-Z0-9_]+)/(?:msg/|srv/)?([a-zA-Z0-9_]+)$")
# Same pattern as rosbag2's MSG_FIELD_TYPE_REGEX; without re.MULTILINE "^" only matches at the
# start of the text, like std::regex (ECMAScript, not multiline) in a regex_iterator.
_MSG_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")

_MAX_DEPTH = 50  # ROSBAG2_CPP_LOCAL_MESSAGE_DEFINITION_SOURCE_MAX_RECURSION_DEPTH


class MessageDefinitionError(LookupError):
    """A message definition or type description could not be found or understood."""


def share_dirs() -> list[Path]:
    """Directories searched for ``<pkg>/msg/<Type>.msg``, in order.

    Each entry of ``AMENT_PREFIX_PATH`` + ``/share``, then ``<sys.prefix>/share`` (where the ROS
    wheels install). Duplicates are dropped, order is kept.
    """
    out: list[Path] = []
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            out.append(Path(prefix) / "share")
    out.append(Path(sys.prefix) / "share")
    seen: set[Path] = set()
    result = []
    for d in out:
        if d not in seen:
            seen.add(d)
            result.append(d)
    return result


def normalize_type_name(type_name: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type``."""
    pkg, name = _split(type_name)
    return f"{pkg}/msg/{name}"


def _split(type_name: str) -> tuple[str, str]:
    m = _PACKAGE_TYPENAME.match(type_name)
    if not m:
        raise MessageDefinitionError(
            f"message type name {type_name!r} not understood (expected 'pkg/msg/Type' or 'pkg/Type')"
        )
    return m.group(1), m.group(2)


def _package_share(pkg: str, what: str, dirs: tuple[Path, ...]) -> Path:
    for d in dirs:
        if (d / pkg).is_dir():
            return d / pkg
    searched = ", ".join(str(d) for d in dirs)
    raise MessageDefinitionError(f"package {pkg!r} of {what} not found in any of: {searched}")


def _msg_file(type_name: str, suffix: str, what: str, dirs: tuple[Path, ...]) -> Path:
    pkg, name = _split(type_name)
    path = _package_share(pkg, what, dirs) / "msg" / f"{name}{suffix}"
    if not path.is_file():
        searched = ", ".join(str(d) for d in dirs)
        raise MessageDefinitionError(
            f"no {suffix} file for {type_name!r} (needed by {what}): {path} does not exist "
            f"(searched share dirs: {searched})"
        )
    return path


@functools.cache
def _load_msg(type_name: str, root: str, dirs: tuple[Path, ...]) -> tuple[str, tuple[str, ...]]:
    """(file text, sorted dependency names as written) of one ``.msg`` file."""
    pkg, _ = _split(type_name)
    text = _msg_file(type_name, ".msg", f"message type {root!r}", dirs).read_bytes().decode("utf-8")
    deps = set()
    for m in _MSG_FIELD_TYPE.finditer(text):
        t = m.group(1)
        if t in PRIMITIVE_TYPES:
            continue
        deps.add(t if "/" in t else f"{pkg}/{t}")
    # std::set<std::string> orders by byte values; Python str ordering is by code point, which is
    # the same for the ASCII names the regex admits.
    return text, tuple(sorted(deps))


def message_definition(type_name: str) -> str:
    """Full ``ros2msg`` schema text of ``type_name`` exactly as rosbag2 Jazzy builds it.

    ``type_name`` is ``pkg/msg/Type`` (or ``pkg/Type``). Raises :class:`MessageDefinitionError`
    naming the missing type and the searched directories. Results are cached per search path.
    """
    return _message_definition(type_name, tuple(share_dirs()))


@functools.cache
def _message_definition(type_name: str, dirs: tuple[Path, ...]) -> str:
    _split(type_name)
    seen: set[str] = set()

    def walk(name: str, depth: int) -> str:
        if depth <= 0:
            raise MessageDefinitionError(f"reached max recursion depth resolving {type_name!r}")
        text, deps = _load_msg(name, type_name, dirs)
        parts = [text]
        for dep in deps:
            if dep not in seen:
                seen.add(dep)
                parts.append(f"\n{SEPARATOR}\nMSG: {dep}\n")
                parts.append(walk(dep, depth - 1))
        return "".join(parts)

    return walk(type_name, _MAX_DEPTH)


def type_hash(type_name: str) -> str:
    """``RIHS01_<sha256>`` type description hash of ``type_name`` from its ``.json`` file."""
    return _type_hash(type_name, tuple(share_dirs()))


@functools.cache
def _type_hash(type_name: str, dirs: tuple[Path, ...]) -> str:
    full = normalize_type_name(type_name)
    path = _msg_file(full, ".json", f"type hash of {full!r}", dirs)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        for entry in doc["type_hashes"]:
            if entry["type_name"] == full:
                return str(entry["hash_string"])
    except (ValueError, KeyError, TypeError) as exc:
        raise MessageDefinitionError(f"cannot read type hashes from {path}: {exc}") from exc
    raise MessageDefinitionError(f"{path} has no type_hashes entry for {full!r}")
