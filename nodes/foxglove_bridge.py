"""Foxglove bridge node: the running graph, live, on a Foxglove WebSocket (``--foxglove [PORT]``).

The bridge subscribes **raw** (the CDR wire bytes, as the recorder does) to every topic the
recorder records and forwards them to Foxglove channels with the bag's own ``ros2msg`` schemas
(:func:`spacecraft_sim.bag.msgdefs.message_definition`) and ``cdr`` encoding, so Foxglove decodes
them natively and the same layout (``foxglove/layout.json``) opens a live run and its bag.  With
the windowed exchange (``plant.exchange: stages``) the per-sample topics (``/plant/state``,
``/torque/<source>``, ``/env/*``) exist only in the bag, where the recorder writes them from the
window messages: the bridge derives them the same way, with the recorder's own
:class:`~spacecraft_sim_nodes.recorder.WindowRecords` -- the same bytes at the same stamps.
One channel of its own, ``/foxglove/body_transform`` (Foxglove's ``foxglove.FrameTransform``,
protobuf), carries the attitude of ``/plant/state`` as the transform ``eci`` -> ``body`` (no
translation) for the 3D panel; a bag has no such topic (msgs_doc/foxglove.md).

Best-effort, never in the way of the lock-step:

* the subscriptions are best-effort and volatile: a reliable writer never waits for this reader,
  and the plant's start-up gate counts it (``graph.add_foxglove_bridge``) so it never starts early;
* a callback only drops or queues bytes (a bounded queue: the oldest goes when it is full); all
  decoding and sending happens in a thread of its own, and only for topics a client watches;
* samples are forwarded every ``period`` simulated seconds (default 1 s; 0: every recorded
  sample), a stamp grid that is a subset of the bag's;
* the thread spends at most ``cpu_share`` (20 %) of each wall second; what comes beyond is dropped;
* the SDK drops a slow client's oldest messages (its backlog); a port that cannot be opened gives
  one warning and the run goes on without the live view.

Messages may therefore be missing from the live view, never from the bag.  The server listens on
``127.0.0.1`` only.  Log times are the messages' stamps (simulated time), as in the bag.
"""

from __future__ import annotations

import collections
import sys
import threading
import time
from typing import Any

from rclpy.qos import QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy
from rclpy.serialization import deserialize_message

from spacecraft_sim import contract
from spacecraft_sim.bag.msgdefs import message_definition, normalize_type_name

from .common import SimNode, message_class
from .main import run_node
from .recorder import WindowRecords, stamp_of

TRANSFORM_TOPIC = "/foxglove/body_transform"
"""The bridge's own channel: ``foxglove.FrameTransform`` ``eci`` -> ``body`` from ``/plant/state``."""

DEFAULTS: dict[str, Any] = {
    "port": 8765,
    "host": "127.0.0.1",
    "period": 1.0,  # simulated seconds between forwarded samples (0: every recorded sample)
    "topics": [""],  # "name:type": forwarded as they come
    "windows": [""],  # "name:type": window messages the per-sample topics are derived from
    "derived": [""],  # "name:type": the per-sample topics derived from the windows
    "exchange": "held",
    "integration_step_ns": 100_000_000,
    "record_every": 1,
    "torque_sources": [""],
    "end_ns": -1,
    "time_offset_ns": 0,
    "queue": 64,
    "idle_timeout": 30.0,
    "cpu_share": 0.2,  # of each wall second, at most this is spent decoding and sending
}

QOS = QoSProfile(history=QoSHistoryPolicy.KEEP_LAST, depth=20, reliability=QoSReliabilityPolicy.BEST_EFFORT,
                 durability=QoSDurabilityPolicy.VOLATILE)
"""Best-effort and volatile: matches the graph's reliable, transient-local writers without ever
holding them (no acknowledgements, no history replayed)."""


def ros2msg_schema(type_name: str) -> Any:
    """The Foxglove schema of a ROS type: the bag writer's concatenated ``.msg`` text."""
    import foxglove

    return foxglove.Schema(name=normalize_type_name(type_name), encoding="ros2msg",
                           data=message_definition(type_name).encode("utf-8"))


class _Watchers:
    """The server listener: which topics some client is subscribed to (the server's thread)."""

    def __init__(self) -> None:
        self.count: collections.Counter[str] = collections.Counter()

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self.count[channel.topic] += 1

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        self.count[channel.topic] -= 1


class _Sink:
    """What :class:`WindowRecords` writes to in place of the recorder: the Foxglove channels.
    ``counts`` never holds a window topic, so the window messages themselves are not forwarded."""

    def __init__(self, bridge: FoxgloveBridgeNode) -> None:
        self.counts: collections.defaultdict[str, int] = collections.defaultdict(int)
        self.writer = self
        self._bridge = bridge

    def write(self, topic: str, data: bytes, t_ns: int) -> None:
        self._bridge.forward(topic, data, t_ns)

    def wrote(self, topic: str, t_ns: int) -> None:
        pass

    def acknowledge(self, t_ns: int) -> None:
        pass


def _pairs(specs: list[str]) -> list[tuple[str, str]]:
    return [tuple(s.split(":")[:2]) for s in specs if s]  # type: ignore[misc]


class FoxgloveBridgeNode(SimNode):
    def __init__(self, **kwargs: Any):
        from foxglove.channels import FrameTransformChannel

        import foxglove

        super().__init__("foxglove_bridge", DEFAULTS, **kwargs)
        self.period_ns = max(1, round(float(self.param("period")) * 1e9))
        self.end_ns = int(self.param("end_ns"))
        self.time_offset_ns = int(self.param("time_offset_ns"))  # as the bag's log times: the epoch's Unix time
        self.idle_timeout = float(self.param("idle_timeout"))
        self.fox_context = foxglove.Context()
        self.channels: dict[str, Any] = {}
        raw, window, derived = (_pairs(self.param(k)) for k in ("topics", "windows", "derived"))
        for name, type_name in raw + derived:
            self.channels[name] = foxglove.Channel(name, schema=ros2msg_schema(type_name), message_encoding="cdr",
                                                   context=self.fox_context)
        self.transform = FrameTransformChannel(TRANSFORM_TOPIC, context=self.fox_context)
        self.watchers = _Watchers()
        self.queue: collections.deque[tuple[str, bytes]] = collections.deque(maxlen=int(self.param("queue")))
        self.dropped = 0
        self.bucket: dict[str, int] = {}
        self.windows: WindowRecords | None = None
        if self.param("exchange") == "stages":
            h_ns, every = int(self.param("integration_step_ns")), max(1, int(self.param("record_every")))
            every *= max(1, round(self.period_ns / (h_ns * every)))  # a subset of the recorder's samples
            self.windows = WindowRecords(_Sink(self), h_ns, every,  # type: ignore[arg-type]
                                         sorted(s for s in self.param("torque_sources") if s))
        self.derived = {name for name, _ in derived} | {TRANSFORM_TOPIC}
        for name, type_name in raw + window:
            self.create_subscription(message_class(type_name), name, lambda data, n=name: self.on_message(n, data),
                                     QOS, raw=True)
        self.last_seen = time.monotonic()
        self.seen_any = False
        self.server = None
        try:
            self.server = foxglove.start_server(name="spacecraft_sim", host=str(self.param("host")),
                                                port=int(self.param("port")), context=self.fox_context,
                                                server_listener=self.watchers)
        except Exception as exc:  # noqa: BLE001 -- a port in use: the run goes on without the live view
            self.get_logger().warning(f"Foxglove server not started on port {self.param('port')}: {exc}")
        self.stopping = threading.Event()
        self.wake = threading.Event()
        self.worker = threading.Thread(target=self._work, name="foxglove_bridge", daemon=True)
        self.worker.start()
        if self.end_ns >= 0:
            self.create_timer(0.5, self._check_idle)

    @property
    def port(self) -> int:
        return self.server.port if self.server is not None else -1

    def watched(self, topic: str) -> bool:
        return self.watchers.count[topic] > 0

    # --- the executor's side: drop or queue, nothing else -----------------------------------------
    def on_message(self, topic: str, data: bytes) -> None:
        self.last_seen, self.seen_any = time.monotonic(), True
        if self.windows is not None and topic in self.windows.window_topics:
            if not any(self.watched(t) for t in self.derived):
                return
        else:
            t_ns = stamp_of(data)
            if topic == contract.STATE and 0 <= self.end_ns <= t_ns:
                self.finished = True  # standalone: the run is over (the worker still sends what it has)
            if not (self.watched(topic) or topic == contract.STATE and self.watched(TRANSFORM_TOPIC)):
                return
            bucket = t_ns // self.period_ns
            if bucket <= self.bucket.get(topic, -1):
                return
            self.bucket[topic] = bucket
        if len(self.queue) == self.queue.maxlen:
            self.dropped += 1
        self.queue.append((topic, bytes(data)))
        self.wake.set()

    def _check_idle(self) -> None:
        if self.seen_any and time.monotonic() - self.last_seen > self.idle_timeout:
            self.finished = True  # standalone, and the final message was lost: nothing more comes

    # --- the bridge's thread ------------------------------------------------------------------------
    def _work(self) -> None:
        """Send what is queued, within a CPU budget: at most ``cpu_share`` of each wall second of
        this thread's CPU time (the GIL is the executor's the rest of the time); what comes beyond
        is dropped."""
        warned = False
        share = float(self.param("cpu_share"))
        slot, busy = time.monotonic(), 0.0
        while True:
            stopping = self.stopping.is_set()  # then one last pass over what is queued
            self.wake.wait(0.2)
            self.wake.clear()
            while self.queue:
                topic, data = self.queue.popleft()
                now, start = time.monotonic(), time.thread_time()
                if now - slot >= 1.0:
                    slot, busy = now, 0.0
                if busy >= share:
                    self.dropped += 1
                    continue
                try:
                    if self.windows is not None and topic in self.windows.window_topics:
                        self.windows.on_window(topic, data)
                        self._resync()
                    else:
                        self.forward(topic, data, stamp_of(data))
                except Exception as exc:  # noqa: BLE001 -- best-effort: a bad message costs the live view, not the run
                    if not warned:
                        warned = True
                        self.get_logger().warning(f"Foxglove bridge: {topic}: {exc!r} (further errors not shown)")
                busy += time.thread_time() - start  # this thread's CPU time
            if stopping:
                return

    def forward(self, topic: str, data: bytes, t_ns: int) -> None:
        """One message to its channel (and ``/plant/state`` also as the body transform)."""
        if self.watched(topic):
            self.channels[topic].log(data, log_time=t_ns + self.time_offset_ns)
        if topic == contract.STATE:
            if self.watched(TRANSFORM_TOPIC):
                self._transform(data, t_ns)
            if 0 <= self.end_ns <= t_ns:
                self.finished = True

    def _transform(self, data: bytes, t_ns: int) -> None:
        from foxglove.messages import FrameTransform, Quaternion, Timestamp, Vector3
        from nav_msgs.msg import Odometry

        q = deserialize_message(data, Odometry).pose.pose.orientation
        sec, nsec = divmod(t_ns + self.time_offset_ns, 1_000_000_000)
        self.transform.log(FrameTransform(timestamp=Timestamp(sec=sec, nsec=nsec), parent_frame_id=contract.ECI,
                                          child_frame_id=contract.BODY, translation=Vector3(x=0.0, y=0.0, z=0.0),
                                          rotation=Quaternion(x=q.x, y=q.y, z=q.z, w=q.w)),
                           log_time=t_ns + self.time_offset_ns)

    def _resync(self) -> None:
        """Skip windows the bridge lost (best-effort subscriptions, a full queue, nobody watching):
        the recorder waits for every window, the live view goes on with the next one.  A window is
        given up when nothing of it came and a later one has converged, or when two later ones have."""
        w = self.windows
        assert w is not None
        while True:
            later = sorted(t for t in w.trajectory if t > w.next_t0)
            started = w.next_t0 in w.trajectory or w.next_t0 in w.env
            if not later or started and len(later) < 2:
                if len(w.env) > 4:  # trajectories lost: keep the newest window only
                    later = [max(w.env)]
                else:
                    return
            t0 = later[0]
            if t0 <= w.next_t0:
                return
            w.next_t0 = t0
            for d in (w.trajectory, w.env):
                for k in [k for k in d if k < t0]:
                    del d[k]
            for k in [k for k in w.torques if k[1] < t0]:
                del w.torques[k]
            w.flush()

    def close(self) -> None:
        self.stopping.set()
        self.wake.set()
        self.worker.join(timeout=2.0)
        if self.server is not None:
            self.server.stop()
            self.server = None
        if self.dropped:
            self.get_logger().info(f"Foxglove bridge: {self.dropped} message(s) dropped from a full queue")


def main(args: list[str] | None = None) -> int:
    return run_node(FoxgloveBridgeNode, args)


if __name__ == "__main__":
    sys.exit(main())
