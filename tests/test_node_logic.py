"""Node logic without DDS: the recorder's acknowledgement, the plant's recorder gating and start-up
and stall timeouts, the stamp-set buffer and the recorder's stamp reader.  The nodes' methods run on
objects made without ``Node.__init__`` (no rclpy context, no participant), their collaborators
(bag writer, publisher, clock) replaced by recording fakes."""

from __future__ import annotations

import struct
from types import SimpleNamespace
from typing import Any

import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3Stamped
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from spacecraft_sim_nodes import common
from spacecraft_sim_nodes.common import PlantBase, StampedInputs
from spacecraft_sim_nodes.recorder import RecorderNode, stamp_of

# --- the recorder's stamp reader, against rclpy's own CDR ---------------------------------------------


@pytest.mark.parametrize("t_ns", [0, 1, 999_999_999, 1_000_000_000, 7_000_000_123, 2**31 * 10**9 - 1])
def test_stamp_of_reads_the_header_stamp_rclpy_serialized(t_ns: int) -> None:
    v = Vector3Stamped()
    v.header.stamp = Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
    v.header.frame_id = "body"
    v.vector.x = 1.5
    assert stamp_of(serialize_message(v)) == t_ns
    assert stamp_of(serialize_message(Clock(clock=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)))) == t_ns


def test_stamp_of_reads_a_big_endian_message() -> None:
    """Encapsulation 0x0000 (CDR_BE): the same stamp in network byte order."""
    data = b"\x00\x00\x00\x00" + struct.pack(">iI", 12, 345) + b"\x00" * 8
    assert stamp_of(data) == 12_000_000_345


# --- the recorder's acknowledgement ------------------------------------------------------------


def _recorder(ack_every: int, end_ns: int = -1) -> tuple[RecorderNode, list[tuple[str, Any]]]:
    log: list[tuple[str, Any]] = []
    rec = RecorderNode.__new__(RecorderNode)  # no Node.__init__: no DDS
    rec.writer = SimpleNamespace(flush=lambda: log.append(("flush", None)))
    rec.progress_pub = SimpleNamespace(publish=lambda msg: log.append(("ack", common.stamp_ns(msg.clock))))
    rec.acked = rec.pending = -1
    rec.unflushed = 0
    rec.ack_every = ack_every
    rec.end_ns = end_ns
    return rec, log


def test_recorder_acknowledges_every_ack_every_steps_and_only_after_the_flush() -> None:
    """A stamp is acknowledged only once its chunk is written (flush, then publish), every
    ``ack_every`` new steps; repeated or older stamps count for nothing."""
    rec, log = _recorder(ack_every=3)
    for t in (0, 100, 100, 50, 200):  # 100 again and 50: not new steps
        rec.acknowledge(t)
    assert log == [("flush", None), ("ack", 200)]
    assert rec.acked == 200
    for t in (300, 400):
        rec.acknowledge(t)
    assert log[2:] == [] and rec.acked == 200  # two new steps: not yet
    rec.acknowledge(500)
    assert log[2:] == [("flush", None), ("ack", 500)]


def test_recorder_acknowledges_the_last_step_at_once() -> None:
    """At ``end_ns`` the flush and acknowledgement do not wait for ``ack_every`` steps."""
    rec, log = _recorder(ack_every=50, end_ns=300)
    for t in (0, 100, 200):
        rec.acknowledge(t)
    assert log == []
    rec.acknowledge(300)
    assert log == [("flush", None), ("ack", 300)]


def _cdr_stamped(t_ns: int) -> bytes:
    v = Vector3Stamped()
    v.header.stamp = Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
    return serialize_message(v)


def test_recorder_acknowledges_the_slowest_lock_step_topic_and_finishes_when_all_are_in() -> None:
    """With several lock-step topics a step is acknowledged once every one of them has it (the
    least of their latest stamps); the bag is finished when every topic reached its final stamp."""
    rec, log = _recorder(ack_every=1, end_ns=200)
    written: list[tuple[str, int]] = []
    rec.writer.write = lambda topic, data, t: written.append((topic, t))
    rec.windows, rec.finished = None, False
    rec.lockstep = ["/a", "/b"]
    rec.last = {"/a": -1, "/b": -1, "/c": -1}
    rec.counts = dict.fromkeys(rec.last, 0)
    rec.final = {"/a": 200, "/b": 200, "/c": 100}
    for topic, t in [("/a", 0), ("/a", 100), ("/b", 0), ("/c", 0), ("/a", 200), ("/b", 100), ("/c", 100)]:
        rec._on_message(topic, _cdr_stamped(t))
    assert [x for x in log if x[0] == "ack"] == [("ack", 0), ("ack", 100)]  # /b lags: 100, not 200
    assert not rec.finished
    rec._on_message("/b", _cdr_stamped(200))
    assert log[-1] == ("ack", 200) and rec.finished
    assert written[-1] == ("/b", 200) and rec.counts == {"/a": 3, "/b": 3, "/c": 2}


# --- the plant's gating and timeouts ---------------------------------------------------------


class _Plant(PlantBase):
    def __init__(self) -> None:  # no Node.__init__: no DDS; PlantBase's state set by hand
        self.input_timeout, self.startup_timeout = 3.0, 20.0
        self.k, self.t_ns, self.started = 0, 0, False
        self.created = self.last_progress = 0.0
        self.wall_start = self.wall_end = 0.0
        self.wait_for_recorder, self.recorded_ns = True, -1
        self.finished, self.failure = False, None
        self.missing: list[str] = ["/torque/magnetic (no publisher)"]
        self.calls: list[str] = []

    def fail(self, message: str) -> None:
        self.failure = message

    def waiting_for(self) -> list[str]:
        return self.missing

    def begin(self) -> None:
        self.calls.append("begin")

    def on_tick(self) -> None:
        self.calls.append("tick")

    def describe_stall(self, timeout: float) -> str:
        return f"stalled after {timeout:g} s"


def _progress(t_ns: int) -> Clock:
    msg = Clock()
    common.set_stamp(msg.clock, t_ns)
    return msg


def test_plant_is_held_while_the_recorder_lags_more_than_the_window() -> None:
    p = _Plant()
    p.t_ns = 1_000
    assert p.held_by_recorder(400)  # nothing acknowledged yet
    p.on_progress(_progress(600))
    assert not p.held_by_recorder(400)  # 600 = 1000 - 400: exactly the window, not held
    assert p.held_by_recorder(399)
    p.on_progress(_progress(100))  # an older acknowledgement arriving late does not go back
    assert p.recorded_ns == 600 and not p.held_by_recorder(400)
    p.wait_for_recorder = False
    p.recorded_ns = -1
    assert not p.held_by_recorder(0)  # without the recorder gate nothing holds the plant


def test_an_acknowledgement_resumes_a_stepping_plant_only() -> None:
    p = _Plant()
    p.on_progress(_progress(100))
    assert p.calls == []  # not started: nothing to resume
    p.started = True
    p.on_progress(_progress(200))
    assert p.calls == ["tick"]


def test_start_up_waits_then_times_out_naming_what_is_missing(monkeypatch: pytest.MonkeyPatch) -> None:
    now = [0.0]
    monkeypatch.setattr(common.time, "monotonic", lambda: now[0])
    p = _Plant()
    now[0] = 19.9
    p.tick()
    assert p.failure is None and not p.started
    now[0] = 20.1
    p.tick()
    assert p.failure == "start-up timed out after 20 s waiting for /torque/magnetic (no publisher)"
    assert p.calls == []


def test_the_first_exchange_has_the_start_up_timeout_later_ones_the_input_timeout(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """At t = 0 a matched publisher may not yet see the plant: the start-up timeout applies; once a
    step is done, a step's inputs missing for ``input_timeout`` stop the run."""
    now = [0.0]
    monkeypatch.setattr(common.time, "monotonic", lambda: now[0])
    p = _Plant()
    p.missing = []
    now[0] = 1.0
    p.tick()
    assert p.started and p.calls == ["begin"] and p.wall_start == 1.0
    now[0] = 1.0 + 10.0  # > input_timeout, < startup_timeout: still waiting at t = 0
    p.tick()
    assert p.failure is None
    p.t_ns, p.last_progress = 100_000_000, now[0]
    now[0] += 2.9
    p.tick()
    assert p.failure is None
    now[0] += 0.2
    p.tick()
    assert p.failure == "stalled after 3 s"


# --- the stamp-set buffer ----------------------------------------------------------------------


def test_stamped_inputs_hand_out_complete_sets_oldest_first_whatever_the_arrival_order() -> None:
    orders = [
        [("a", 0), ("b", 0), ("a", 1), ("b", 1)],
        [("b", 1), ("a", 1), ("b", 0), ("a", 0)],
        [("a", 1), ("b", 0), ("a", 0), ("b", 1)],
    ]
    for order in orders:
        s = StampedInputs(["a", "b"])
        for topic, t in order:
            s.add(topic, t, f"{topic}{t}")
        assert s.complete() == [(0, {"a": "a0", "b": "b0"}), (1, {"a": "a1", "b": "b1"})], order


def test_stamped_inputs_forget_older_stamps_and_ignore_replays() -> None:
    """A set once handed out is never handed out again (a transient-local replay of its samples is
    dropped); an incomplete older stamp is dropped when a newer one completes."""
    s = StampedInputs(["a", "b"])
    s.add("a", 0, "a0")  # b0 never comes
    s.add("a", 1, "a1")
    s.add("b", 1, "b1")
    assert s.complete() == [(1, {"a": "a1", "b": "b1"})]
    assert s._by_stamp == {}  # a0 is not kept (a long run would pile such stamps up)
    s.add("b", 0, "b0")  # too late: t = 0 is older than the last set handed out
    s.add("a", 1, "a1 again")
    s.add("b", 1, "b1 again")
    assert s.complete() == []
    s.add("a", 2, "a2")
    assert s.complete() == []  # incomplete: kept
    s.add("b", 2, "b2")
    assert s.complete() == [(2, {"a": "a2", "b": "b2"})]
