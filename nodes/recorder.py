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

import numpy as np
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from spacecraft_sim import contract
from spacecraft_sim.bag.writer import BagWriter

from .common import DATA_QOS, QOS_DICT, RECORDER_WINDOW, RECORDER_WINDOWS, SimNode, message_class, set_stamp
from .main import run_node
from .windows import unpack

DEFAULTS: dict[str, Any] = {
    "bag": "bag",
    # The windowed exchange (plant.exchange: stages): the per-sample topics written from the windows
    "exchange": "held",
    "integration_step_ns": 100_000_000,
    "record_every": 1,
    "torque_sources": [""],
    "derived": [""],  # "name:type": written from the windows, not subscribed
    "topics": [""],  # "name:type[:last stamp ns[:step|:read]]" (default last stamp: end_ns; "step": lock-stepped;
    # "read": subscribed for the per-sample topics but not written)
    "end_ns": -1,
    "scenario_text": "",
    "chunk_size": 262144,
    "drain_timeout": 10.0,
    # added to every log time in the bag: the epoch's Unix time (ns), so that readers show the run at
    # its date; header stamps stay simulated time since the epoch (msgs_doc/README.md, "Stamps")
    "time_offset_ns": 0,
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
        offset = int(self.param("time_offset_ns"))
        custom["spacecraft_sim.time_offset_ns"] = str(offset)  # log time - offset = header stamp
        self.writer = BagWriter(self.param("bag"), chunk_size=int(self.param("chunk_size")), custom_data=custom,
                                time_offset_ns=offset)
        self.last: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        self.progress_pub = self.create_publisher(Clock, contract.RECORDER_PROGRESS, DATA_QOS)
        self.final: dict[str, int] = {}
        self.lockstep: list[str] = []
        self.acked = self.pending = -1
        self.unflushed = 0
        self.ack_every = max(1, (RECORDER_WINDOWS if self.param("exchange") == "stages" else RECORDER_WINDOW) // 2)
        for spec in specs:
            name, type_name, *rest = spec.split(":")
            self.create_subscription(
                message_class(type_name),
                name,
                lambda data, n=name: self.on_message(n, data),
                DATA_QOS,
                raw=True,
            )
            if rest[-1:] == ["read"]:
                continue  # read for the per-sample topics, not written (recorder.windows: none)
            self.final[name] = int(rest[0]) if rest else self.end_ns
            if rest[1:] == ["step"]:
                self.lockstep.append(name)
            self.writer.add_topic(name, type_name, [QOS_DICT])
            self.last[name] = -1
            self.counts[name] = 0
        for spec in (t for t in self.param("derived") if t):
            name, type_name = spec.split(":")[:2]
            self.writer.add_topic(name, type_name, [QOS_DICT])
            self.final[name], self.last[name], self.counts[name] = self.end_ns, -1, 0
        self.closed = False
        self.windows: WindowRecords | None = None
        if self.param("exchange") == "stages":
            self.windows = WindowRecords(self, int(self.param("integration_step_ns")), int(self.param("record_every")),
                                         sorted(s for s in self.param("torque_sources") if s))

    def on_message(self, topic: str, data: bytes) -> None:
        if self.closed:
            return
        try:
            self._on_message(topic, data)
        except OSError as exc:  # a full disk, a vanished folder: stop with the bag as it is on disk
            self.write_failed(exc)

    def write_failed(self, exc: OSError) -> None:
        self.closed = True
        self.writer.abort()
        kept = f"every step up to t = {self.acked * 1e-9:.3f} s is in its finished chunks" if self.acked >= 0 else (
            "no step was acknowledged yet")
        self.fail(f"cannot write the bag {self.param('bag')}: {exc.strerror or exc}; {kept} "
                  f"(free space, then: spacecraft-sim bag check {self.param('bag')} --recover)")

    def _on_message(self, topic: str, data: bytes) -> None:
        if self.windows is not None and topic in self.windows.window_topics:
            self.windows.on_window(topic, bytes(data))
            return
        t_ns = stamp_of(data)
        self.writer.write(topic, bytes(data), t_ns)
        self.counts[topic] += 1
        if t_ns > self.last[topic]:
            self.last[topic] = t_ns
        if topic in self.lockstep or not self.lockstep and topic == contract.STATE:
            self.acknowledge(min(self.last[t] for t in self.lockstep) if self.lockstep else t_ns)
        if self.end_ns >= 0 and not self.finished and all(v >= self.final[t] for t, v in self.last.items()):
            self.finished = True

    def wrote(self, topic: str, t_ns: int) -> None:
        """Count a record and check whether the bag is complete."""
        self.counts[topic] += 1
        if t_ns > self.last[topic]:
            self.last[topic] = t_ns
        if self.end_ns >= 0 and not self.finished and all(v >= self.final[t] for t, v in self.last.items()):
            self.finished = True

    def acknowledge(self, t_ns: int) -> None:
        """Everything up to ``t_ns`` is written: acknowledge it once it is on disk.  The open chunk
        is flushed (written to the file) every ``ack_every`` exchange steps -- half of what the
        plant may run ahead, so it never waits for this -- and at the end, and only then is the
        stamp acknowledged: a recorder killed at any moment (SIGKILL) leaves every acknowledged
        step in a finished chunk, which ``bag check --recover`` keeps."""
        if t_ns <= self.pending:
            return
        self.pending = t_ns
        self.unflushed += 1
        if self.unflushed < self.ack_every and not (0 <= self.end_ns <= t_ns):
            return
        self.writer.flush()
        self.unflushed = 0
        self.acked = t_ns
        ack = Clock()
        set_stamp(ack.clock, t_ns)
        self.progress_pub.publish(ack)

    def behind(self) -> dict[str, int]:
        return {t: v for t, v in self.last.items() if v < self.final[t]}

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            try:
                self.writer.close()
            except OSError as exc:
                self.closed = False
                self.write_failed(exc)


class WindowRecords:
    """The recorder's side of the windowed exchange: every window message is written as it came
    (logged at its window's start), and once a window has converged -- its ``/plant/trajectory``
    names the final pass -- the per-sample topics are written from it, every ``record_every``
    integration steps and at the end: ``/plant/state``, ``/torque/<source>`` (each source's torque
    at the step's first stage, i.e. at the state of that step) and the ``/env/*`` topics, serialized
    in bulk (:mod:`spacecraft_sim_nodes.cdr_batch`).  The acknowledgement (``/recorder/progress``) is
    the end of the last window written."""

    def __init__(self, rec: RecorderNode, h_ns: int, record_every: int, sources: list[str]) -> None:
        from geometry_msgs.msg import Vector3Stamped, WrenchStamped
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import FluidPressure, MagneticField

        from .cdr_batch import CdrTemplate
        from .cdr_batch import vector_fields as vf

        self.rec = rec
        self.h_ns = h_ns
        self.every = max(1, record_every)
        self.sources = sources
        self.window_topics = {contract.PLANT_STAGES, contract.PLANT_TRAJECTORY, contract.ENV_STAGES,
                              *(contract.torque_stages(s) for s in sources)}
        eci = {"header.frame_id": contract.ECI}
        self.state_t = CdrTemplate(Odometry, {"header.frame_id": contract.ECI, "child_frame_id": contract.BODY},
                                   ["pose.pose.orientation.w", *vf("pose.pose.orientation"),
                                    *vf("twist.twist.angular")])
        self.orbit_t = CdrTemplate(Odometry, {"header.frame_id": contract.ECI, "child_frame_id": contract.ECI,
                                              "pose.pose.orientation.w": 1.0},
                                   [*vf("pose.pose.position"), *vf("twist.twist.linear")])
        self.field_t = CdrTemplate(MagneticField, eci, list(vf("magnetic_field")))
        self.vector_t = CdrTemplate(Vector3Stamped, eci, list(vf("vector")))
        self.pressure_t = CdrTemplate(FluidPressure, eci, ["fluid_pressure"])
        self.torque_t = CdrTemplate(WrenchStamped, {"header.frame_id": contract.BODY}, list(vf("wrench.torque")))
        self.env: dict[int, Any] = {}
        self.trajectory: dict[int, Any] = {}
        self.torques: dict[tuple[str, int, int], Any] = {}
        self.next_t0 = 0

    def on_window(self, topic: str, data: bytes) -> None:
        w = unpack(deserialize_message(data, Float64MultiArray))
        if topic in self.rec.counts:  # recorder.windows: all
            self.rec.writer.write(topic, data, w.t0_ns)
            self.rec.wrote(topic, w.t0_ns)
        if w.t0_ns < self.next_t0:
            return
        if topic == contract.ENV_STAGES:
            self.env[w.t0_ns] = w
        elif topic == contract.PLANT_TRAJECTORY:
            self.trajectory[w.t0_ns] = w
        elif topic != contract.PLANT_STAGES:
            self.torques[(topic, w.t0_ns, w.pass_index)] = w
        self.flush()

    def flush(self) -> None:
        while True:
            t0 = self.next_t0
            traj, env = self.trajectory.get(t0), self.env.get(t0)
            if traj is None or env is None:
                return
            keys = [(contract.torque_stages(s), t0, traj.pass_index) for s in self.sources]
            if any(k not in self.torques for k in keys):
                return
            self.write_samples(traj, env, [self.torques[k] for k in keys])
            del self.trajectory[t0], self.env[t0]
            for k in [k for k in self.torques if k[1] == t0]:
                del self.torques[k]
            self.next_t0 = t0 + traj.steps * self.h_ns
            self.rec.acknowledge(self.next_t0 if traj.steps else t0)
            if traj.steps == 0:
                self.next_t0 = t0 + self.h_ns  # past the end: nothing more to write
                return

    def write_samples(self, traj: Any, env: Any, torques: list[Any]) -> None:
        k0 = traj.t0_ns // self.h_ns
        if traj.steps == 0:
            i = np.zeros(1, dtype=np.int64)  # the final state is always recorded
        else:
            i = np.arange(traj.steps, dtype=np.int64)
            i = i[(k0 + i) % self.every == 0]
        stamps = traj.t0_ns + i * self.h_ns
        x = traj.rows[i]
        e = env.rows[2 * i]
        out = [(contract.STATE, self.state_t.many(stamps, {
            "pose.pose.orientation.w": x[:, 0], "pose.pose.orientation.x": x[:, 1], "pose.pose.orientation.y": x[:, 2],
            "pose.pose.orientation.z": x[:, 3], "twist.twist.angular.x": x[:, 4], "twist.twist.angular.y": x[:, 5],
            "twist.twist.angular.z": x[:, 6]}))]
        for source, w in zip(self.sources, torques, strict=True):
            t = w.rows[4 * i] if traj.steps else w.rows[:1]
            out.append((contract.torque(source), self.torque_t.many(stamps, {
                "wrench.torque.x": t[:, 0], "wrench.torque.y": t[:, 1], "wrench.torque.z": t[:, 2]})))
        out.append((contract.ORBIT, self.orbit_t.many(stamps, {
            "pose.pose.position.x": e[:, 0], "pose.pose.position.y": e[:, 1], "pose.pose.position.z": e[:, 2],
            "twist.twist.linear.x": e[:, 3], "twist.twist.linear.y": e[:, 4], "twist.twist.linear.z": e[:, 5]})))
        out.append((contract.MAGNETIC_FIELD, self.field_t.many(stamps, {
            "magnetic_field.x": e[:, 6], "magnetic_field.y": e[:, 7], "magnetic_field.z": e[:, 8]})))
        out.append((contract.SUN_DIRECTION, self.vector_t.many(stamps, {
            "vector.x": e[:, 9], "vector.y": e[:, 10], "vector.z": e[:, 11]})))
        out.append((contract.SOLAR_PRESSURE, self.pressure_t.many(stamps, {"fluid_pressure": e[:, 12]})))
        out.append((contract.AIR_VELOCITY, self.vector_t.many(stamps, {
            "vector.x": e[:, 13], "vector.y": e[:, 14], "vector.z": e[:, 15]})))
        out.append((contract.DYNAMIC_PRESSURE, self.pressure_t.many(stamps, {"fluid_pressure": e[:, 16]})))
        write = self.rec.writer.write
        for n, stamp in enumerate(stamps.tolist()):
            for topic, rows in out:
                write(topic, rows[n].tobytes(), stamp)
        for topic, rows in out:
            self.rec.counts[topic] += len(rows) - 1
            self.rec.wrote(topic, int(stamps[-1]))


def main(args: list[str] | None = None) -> int:
    return run_node(RecorderNode, args)


if __name__ == "__main__":
    sys.exit(main())
