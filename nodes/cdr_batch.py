"""Many messages of one fixed-size type serialized at once: the CDR bytes rclpy would write.

The recorder turns the windowed exchange's arrays back into per-sample messages (``/plant/state``,
``/torque/<source>``, ``/env/*`` at the record rate).  Serializing each with rclpy costs ~20 us a
message; here a message type's CDR layout is read once from rclpy itself -- a template message with
a distinct marker value in every field we fill is serialized and the markers' byte offsets found --
and then ``N`` messages are one ``(N, size)`` byte array whose columns are written with numpy.
Fields not filled keep the template's values (zeros, the frame ids).  rclpy leaves CDR's alignment
padding uninitialised (whatever was in memory); the template is put in canonical form with zero
padding (rosbags' deserializer and serializer, which read the same layout), so the result is
byte-for-byte the canonical form of ``rclpy.serialization.serialize_message`` (tested) and the
same bytes on every run.

Only types whose size does not depend on the values qualify (fixed strings, no unbounded
sequences): the stamped vectors, wrenches, odometry, magnetic field and fluid pressure of the
contract.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from rclpy.serialization import serialize_message

STAMP_FIELDS = ("header.stamp.sec", "header.stamp.nanosec")


def _canonical(data: bytes, type_name: str) -> bytes:
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    return bytes(store.serialize_cdr(store.deserialize_cdr(data, type_name), type_name))


def _set(msg: Any, path: str, value: Any) -> None:
    *parents, leaf = path.split(".")
    for p in parents:
        msg = getattr(msg, p)
    setattr(msg, leaf, value)


class CdrTemplate:
    """``CdrTemplate(Odometry, {"header.frame_id": "eci", ...}, ["pose.pose.orientation.w", ...])``:
    the fixed values (strings, constants) and the float64 fields to fill per message."""

    def __init__(self, cls: type, fixed: Mapping[str, Any], fields: Sequence[str]) -> None:
        self.fields = tuple(fields)
        msg = cls()
        for path, value in fixed.items():
            _set(msg, path, value)
        type_name = f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"
        base = _canonical(bytes(serialize_message(msg)), type_name)
        marked = cls()
        for path, value in fixed.items():
            _set(marked, path, value)
        markers: dict[str, bytes] = {}
        for i, path in enumerate(self.fields):
            value = 1.0e-300 * (7919 + i)  # tiny distinct doubles: never a coincidental byte run
            _set(marked, path, value)
            markers[path] = struct.pack("<d", value)
        _set(marked, STAMP_FIELDS[0], 0x5AC3_A55A)
        _set(marked, STAMP_FIELDS[1], 0x3CA5_5AC3)
        data = _canonical(bytes(serialize_message(marked)), type_name)
        if len(data) != len(base) or data[:4] != b"\x00\x01\x00\x00":
            raise ValueError(f"{cls.__name__}: not a fixed-size little-endian CDR type")
        self.size = len(data)
        self.offsets = {p: self._find(data, m, p) for p, m in markers.items()}
        self.sec_offset = self._find(data, struct.pack("<i", 0x5AC3_A55A), STAMP_FIELDS[0])
        self.nsec_offset = self._find(data, struct.pack("<I", 0x3CA5_5AC3), STAMP_FIELDS[1])
        self.base = np.frombuffer(base, dtype=np.uint8)

    @staticmethod
    def _find(data: bytes, marker: bytes, path: str) -> int:
        at = data.find(marker)
        if at < 0 or data.find(marker, at + 1) >= 0:
            raise ValueError(f"field {path}: marker not found exactly once")
        return at

    def many(self, stamps_ns: np.ndarray, values: Mapping[str, np.ndarray]) -> np.ndarray:
        """``(N, size)`` uint8: one serialized message a row, stamped ``stamps_ns`` (int ns)."""
        stamps = np.asarray(stamps_ns, dtype=np.int64)
        n = stamps.size
        out = np.tile(self.base, (n, 1))
        sec, nsec = np.divmod(stamps, 1_000_000_000)
        out[:, self.sec_offset:self.sec_offset + 4] = sec.astype("<i4").view(np.uint8).reshape(n, 4)
        out[:, self.nsec_offset:self.nsec_offset + 4] = nsec.astype("<u4").view(np.uint8).reshape(n, 4)
        for path, column in values.items():
            at = self.offsets[path]
            col = np.ascontiguousarray(np.asarray(column, dtype="<f8").reshape(n))
            out[:, at:at + 8] = col.view(np.uint8).reshape(n, 8)
        return out


def vector_fields(prefix: str) -> tuple[str, str, str]:
    return (f"{prefix}.x", f"{prefix}.y", f"{prefix}.z")
