"""Recorder node: writes every listed topic's wire bytes to a rosbag2-compatible MCAP bag.

Subscriptions are raw (the CDR bytes as received, never re-serialised).  Each message is logged at
its own header stamp (simulated time; ``/clock`` at its clock value), so a bag reads the same
whatever the machine load.  ``/recorder/progress`` (``rosgraph_msgs/Clock``) acknowledges the
stamp up to which **every** lock-stepped topic (one message per exchange step) is written, which
bounds how far the plant may run ahead: a publisher whose match with the recorder comes late (DDS
discovery is per pair, and slow under load) holds the plant back until its transient-local history
has been delivered, so its keep-last history can never overflow before the recorder has it.
The bag is finished when every topic has reached ``end_ns`` or on SIGINT/SIGTERM (``close``).
"""

from __future__ import annotations

import struct
import sys
from typing import Any

from rosgraph_msgs.msg import Clock

from spacecraft_sim.bag.writer import BagWriter

from . import topics
from .common import DATA_QOS, QOS_DICT, SimNode, message_class, set_stamp
from .main import run_node

DEFAULTS: dict[str, Any] = {
    "bag": "bag",
    "topics": [""],  # "name:type[:last stamp ns[:step]]" (default last stamp: end_ns; "step": lock-stepped)
    "end_ns": -1,
    "scenario_text": "",
    "chunk_size": 262144,
    "drain_timeout": 10.0,
}

_STAMP = struct.Struct("<iI")


def stamp_of(data: bytes) -> int:
    """Header stamp of a CDR message whose first field is a ``builtin_interfaces/Time`` (every
    ``*Stamped``/Header-first message and ``rosgraph_msgs/Clock``): bytes 4-12 after the
    encapsulation header, little-endian when the header says so."""
    if data[1] == 1:  # CDR_LE
        sec, nsec = _STAMP.unpack_from(data, 4)
    else:
        sec, nsec = struct.unpack_from(">iI", data, 4)
    return sec * 1_000_000_000 + nsec


class RecorderNode(SimNode):
    def __init__(self, **kwargs: Any):
        super().__init__("recorder", DEFAULTS, **kwargs)
        self.end_ns = int(self.param("end_ns"))
        self.drain_timeout = float(self.param("drain_timeout"))
        specs = [t for t in self.param("topics") if t]
        custom = {}
        if self.param("scenario_text"):
            custom["spacecraft_sim.scenario"] = self.param("scenario_text")
        self.writer = BagWriter(self.param("bag"), chunk_size=int(self.param("chunk_size")), custom_data=custom)
        self.last: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        self.progress_pub = self.create_publisher(Clock, topics.RECORDER_PROGRESS, DATA_QOS)
        self.final: dict[str, int] = {}
        self.lockstep: list[str] = []
        self.acked = -1
        for spec in specs:
            name, type_name, *rest = spec.split(":")
            self.final[name] = int(rest[0]) if rest else self.end_ns
            if rest[1:] == ["step"]:
                self.lockstep.append(name)
            self.writer.add_topic(name, type_name, [QOS_DICT])
            self.last[name] = -1
            self.counts[name] = 0
            self.create_subscription(
                message_class(type_name),
                name,
                lambda data, n=name: self.on_message(n, data),
                DATA_QOS,
                raw=True,
            )
        self.closed = False

    def on_message(self, topic: str, data: bytes) -> None:
        if self.closed:
            return
        t_ns = stamp_of(data)
        self.writer.write(topic, bytes(data), t_ns)
        self.counts[topic] += 1
        if t_ns > self.last[topic]:
            self.last[topic] = t_ns
        if topic in self.lockstep or not self.lockstep and topic == topics.STATE:
            done = min(self.last[t] for t in self.lockstep) if self.lockstep else t_ns
            if done > self.acked:
                self.acked = done
                ack = Clock()
                set_stamp(ack.clock, done)
                self.progress_pub.publish(ack)
        if self.end_ns >= 0 and not self.finished and all(v >= self.final[t] for t, v in self.last.items()):
            self.finished = True

    def behind(self) -> dict[str, int]:
        return {t: v for t, v in self.last.items() if v < self.final[t]}

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.writer.close()


def main(args: list[str] | None = None) -> int:
    return run_node(RecorderNode, args)


if __name__ == "__main__":
    sys.exit(main())
