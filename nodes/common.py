"""What every node shares: QoS, stamps, message conversions, the lock-step input buffer."""

from __future__ import annotations

import importlib
import time
from collections.abc import Iterable
from typing import Any

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy
from rosgraph_msgs.msg import Clock

from spacecraft_sim import contract
from spacecraft_sim.bag.qos import qos_profile_dict

DEPTH = 200
"""History depth of every data topic.  The plant runs at most ``RECORDER_WINDOW`` steps ahead of
the recorder, so a reliable writer never has to overwrite a sample a reader has not acknowledged."""
RECORDER_WINDOW = 50
END_WATCH_S = 0.5
"""Seconds between a node's checks of the end-of-run signal (``/clock`` without a publisher)."""
RECORDER_WINDOWS = 20
"""The windowed plant runs at most this many windows ahead of the recorder (each window one message
per topic, so the histories stay within ``DEPTH``)."""

DATA_QOS = QoSProfile(
    history=QoSHistoryPolicy.KEEP_LAST,
    depth=DEPTH,
    reliability=QoSReliabilityPolicy.RELIABLE,
    durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
)
"""Reliable, transient-local, depth 200: a subscriber that matches late (start-up, a node started
by hand) still receives the samples it missed; nothing is dropped while the lock-step holds."""

QOS_DICT = qos_profile_dict(reliability="reliable", durability="transient_local", history="keep_last", depth=DEPTH)
"""The same profile as rosbag2 writes it in a bag's ``offered_qos_profiles``."""


def stamp_ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def set_stamp(stamp: Any, t_ns: int) -> None:
    stamp.sec, stamp.nanosec = divmod(int(t_ns), 1_000_000_000)


def vec(v: Any) -> np.ndarray:
    return np.array((v.x, v.y, v.z))


def set_vec(target: Any, values: Iterable[float]) -> None:
    target.x, target.y, target.z = (float(a) for a in values)


def quat_from_msg(q: Any) -> np.ndarray:
    """ROS orders x, y, z, w; the physics uses w, x, y, z."""
    return np.array((q.w, q.x, q.y, q.z))


def set_quat(target: Any, q: Iterable[float]) -> None:
    w, x, y, z = (float(a) for a in q)
    target.w, target.x, target.y, target.z = w, x, y, z


def body_wrench(t_ns: int, torque: Iterable[float]) -> WrenchStamped:
    """A ``/torque/<source>`` message: the torque (N m, body axes) stamped ``t_ns``."""
    out = WrenchStamped()
    set_stamp(out.header.stamp, t_ns)
    out.header.frame_id = contract.BODY
    set_vec(out.wrench.torque, torque)
    return out


def message_class(type_name: str) -> type:
    """``"geometry_msgs/msg/WrenchStamped"`` -> the Python message class."""
    pkg, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


class SimNode(Node):
    """A node of the graph: parameters declared with defaults, no parameter services or rosout
    (fewer DDS entities to discover), overridable by ``--ros-args -p`` or a params file."""

    def __init__(self, name: str, defaults: dict[str, Any], **kwargs: Any):
        overrides = kwargs.pop("parameter_overrides", None) or []
        super().__init__(
            name,
            start_parameter_services=False,
            enable_rosout=False,
            parameter_overrides=overrides,
            **kwargs,
        )
        for key, value in defaults.items():
            self.declare_parameter(key, value)
        self.failure: str | None = None
        self.finished = False
        self.sent: dict[str, int] = {}
        self._clock_seen = False
        if name not in ("plant", "recorder"):  # those two end the run themselves
            self.create_timer(END_WATCH_S, self._watch_for_the_end)

    def _watch_for_the_end(self) -> None:
        """The end-of-run signal (msgs_doc/README.md): once ``/clock`` has had a publisher, neither it
        nor ``/recorder/progress`` having one any more means the plant and the recorder have
        exited -- the run is over, this node finishes (exit 0), also when it was started by hand
        or by another program.  Waiting for the recorder too keeps a node's transient-local
        history alive until the bag has it (the plant may finish before the recorder has matched
        every publisher)."""
        if self.count_publishers(contract.CLOCK) or self.count_publishers(contract.RECORDER_PROGRESS):
            self._clock_seen = self._clock_seen or bool(self.count_publishers(contract.CLOCK))
        elif self._clock_seen and not self.finished and self.failure is None:
            self.finished = True

    def send(self, publisher: Any, msg: Any) -> None:
        """Publish and count (the runner compares what was sent with what the bag holds)."""
        publisher.publish(msg)
        self.sent[publisher.topic_name] = self.sent.get(publisher.topic_name, 0) + 1

    def param(self, key: str) -> Any:
        value = self.get_parameter(key).value
        if isinstance(value, (list, tuple)) or (hasattr(value, "__len__") and not isinstance(value, str)):
            return list(value)
        return value

    def fail(self, message: str) -> None:
        """Record a fatal problem; the runner (or this node's main) stops the run with it."""
        if self.failure is None:
            self.failure = message
            self.get_logger().error(message)


def rigid_body(param: Any) -> tuple[np.ndarray, Any, Any]:
    """A rigid-body plant's ``inertia`` (3, 3), ``q0`` and ``omega0`` from its parameters."""
    return np.array(param("inertia"), dtype=float).reshape(3, 3), param("q0"), param("omega0")


class PlantBase(SimNode):
    """What every plant node shares (the per-step ``plant``, the windowed ``plant_windowed``, the
    tether's and the Agena's): start-up waits at most ``startup_timeout`` for every consumer and
    producer to match (:meth:`waiting_for`), then :meth:`begin` steps; afterwards a step's inputs
    missing for ``input_timeout`` stop the run with :meth:`describe_stall`.  With
    ``wait_for_recorder`` the plant follows ``/recorder/progress`` and holds back while
    :meth:`held_by_recorder`; each acknowledgement resumes it through :meth:`on_tick`.  The first exchange is still
    start-up: a publisher that the plant sees may not yet see the plant (discovery is per side),
    and its ``t = 0`` sample arrives once it does.

    A plant that steps one library stepper (``self.plant``: ``advance``, ``k``, ``t_ns``) once a
    step's inputs are in -- the per-step ``plant``, the tether's, the Agena's -- needs only
    :meth:`inputs_ready`, :meth:`advance` and :meth:`publish_state`: :meth:`begin`, :meth:`on_tick`
    and :meth:`try_advance` are the lock-step loop (end of run, recorder hold, non-finite state)."""

    def __init__(self, defaults: dict[str, Any], **kwargs: Any):
        super().__init__("plant", defaults, **kwargs)
        self.input_timeout = float(self.param("input_timeout"))
        self.startup_timeout = float(self.param("startup_timeout"))
        self.k = 0
        self.t_ns = 0
        self.started = False
        self.created = self.last_progress = time.monotonic()
        self.wall_start = self.wall_end = 0.0
        self.largest_torque: dict[str, float] = {}
        self.wait_for_recorder = bool(self.param("wait_for_recorder"))
        self.recorded_ns = -1
        if self.wait_for_recorder:
            self.create_subscription(Clock, contract.RECORDER_PROGRESS, self.on_progress, DATA_QOS)
        self.step_ns = self.end_ns = 0  # set by the plant
        self.clock_pub = self.create_publisher(Clock, contract.CLOCK, DATA_QOS)
        self.create_timer(0.05, self.tick)

    def on_progress(self, msg: Clock) -> None:
        self.recorded_ns = max(self.recorded_ns, stamp_ns(msg.clock))
        if self.started:
            self.on_tick()

    def held_by_recorder(self, ahead_ns: int) -> bool:
        """The recorder has not acknowledged up to ``ahead_ns`` before the plant's time."""
        return self.wait_for_recorder and self.recorded_ns < self.t_ns - ahead_ns

    def recorder_stall(self) -> str:
        return (f"the recorder stopped acknowledging at t = {self.recorded_ns * 1e-9:.3f} s (node 'recorder', "
                "or a topic whose publisher has not reached it)")

    def stalled(self) -> str:
        """A stall with every input of the step in: the recorder holds the plant back, or nothing known."""
        return self.recorder_stall() if self.wait_for_recorder else f"stalled at t = {self.t_ns * 1e-9:.3f} s"

    def publish_clock(self) -> None:
        clock = Clock()
        set_stamp(clock.clock, self.t_ns)
        self.send(self.clock_pub, clock)

    def note_torque(self, source: str, magnitude: float) -> None:
        """Keep the largest torque magnitude of each source (N m), for the run's summary."""
        if magnitude > self.largest_torque.get(source, -1.0):
            self.largest_torque[source] = float(magnitude)

    def physics(self) -> dict[str, Any]:
        """What the run's summary shows of the physics: the final attitude and rates, the largest
        torque of each source (the rigid-body plants; others give nothing)."""
        plant = getattr(self, "plant", None)
        x = getattr(plant, "x", None)
        if x is None or len(x) != 7:  # a rigid body's [q, omega] only (not the tether's state)
            return {}
        return {"t": self.t_ns * 1e-9, "q": [float(v) for v in x[:4]], "omega": [float(v) for v in x[4:7]],
                "largest_torque": dict(sorted(self.largest_torque.items()))}

    def waiting_for(self) -> list[str]:
        raise NotImplementedError

    @staticmethod
    def fewer_subscribers(pub: Any, wanted: int, topic: str, note: str = "") -> list[str]:
        """Start-up: what ``pub`` still lacks of ``wanted`` subscribers to ``topic`` (nothing, or one line)."""
        n = pub.get_subscription_count()
        return [f"{wanted - n} more subscriber(s) to {topic}{note}"] if n < wanted else []

    @staticmethod
    def silent_torques(subs: dict[str, Any], topic_of: Any) -> list[str]:
        """Start-up: the torque sources (``subs``: source -> subscription) without a publisher yet."""
        return [f"a publisher of {topic_of(s)} (node torque_{s})" for s, sub in subs.items()
                if sub.get_publisher_count() < 1]

    def begin(self) -> None:
        """Stepping starts: the state of ``t = 0`` goes out."""
        self.publish_state()
        self.try_advance()

    def on_tick(self) -> None:
        """Called every tick once stepping (a plant held back by the recorder resumes here)."""
        self.try_advance()

    # --- the lock-step loop of a plant stepping one stepper (see the class doc) ---------------
    def inputs_ready(self) -> bool:
        """Every input of the step from ``t_ns`` is in."""
        raise NotImplementedError

    def advance(self) -> None:
        """Step ``self.plant`` from ``t_ns`` with that step's inputs (and forget them)."""
        raise NotImplementedError

    def publish_state(self) -> None:
        """Publish ``/clock`` and the state of ``t_ns``."""
        raise NotImplementedError

    def try_advance(self) -> None:
        """Step while the inputs are in; finish once those of the end are (the last step's inputs are
        awaited too); hold back while the recorder lags; stop on a non-finite state."""
        while self.started and not self.finished and not self.failure:
            if not self.inputs_ready():
                return
            if self.t_ns >= self.end_ns:
                self.finished = True
                self.wall_end = time.monotonic()
                return
            if self.held_by_recorder(RECORDER_WINDOW * self.step_ns):
                return
            try:
                self.advance()
            except FloatingPointError as e:
                self.fail(str(e))
                return
            self.k, self.t_ns = self.plant.k, self.plant.t_ns
            self.last_progress = time.monotonic()
            self.publish_state()

    def describe_stall(self, timeout: float) -> str:
        raise NotImplementedError

    def tick(self) -> None:
        now = time.monotonic()
        if self.finished or self.failure:
            return
        if not self.started:
            missing = self.waiting_for()
            if not missing:
                self.started = True
                self.wall_start = self.last_progress = now
                self.begin()
            elif now - self.created > self.startup_timeout:
                self.fail(f"start-up timed out after {self.startup_timeout:g} s waiting for " + "; ".join(missing))
            return
        self.on_tick()
        timeout = self.startup_timeout if self.t_ns == 0 else self.input_timeout
        if not self.finished and not self.failure and now - self.last_progress > timeout:
            self.fail(self.describe_stall(timeout))


def overrides(params: dict[str, Any]) -> list[Parameter]:
    return [Parameter(k, value=v) for k, v in params.items()]


class StampedInputs:
    """Buffers the latest messages of several topics by stamp and hands out complete sets.

    ``add(topic, t_ns, msg)`` stores; ``complete()`` yields ``(t_ns, {topic: msg})`` for every stamp
    at which all topics have arrived, oldest first, and forgets older stamps.  Deterministic: the
    output depends on the stamps only, never on the arrival order.
    """

    def __init__(self, topics: Iterable[str]):
        self.topics = tuple(topics)
        self._by_stamp: dict[int, dict[str, Any]] = {}
        self._done = -1

    def add(self, topic: str, t_ns: int, msg: Any) -> None:
        if t_ns <= self._done:
            return  # a replayed (transient-local) sample of a stamp already handled
        self._by_stamp.setdefault(t_ns, {})[topic] = msg

    def complete(self) -> list[tuple[int, dict[str, Any]]]:
        ready = sorted(t for t, d in self._by_stamp.items() if len(d) == len(self.topics))
        out = []
        for t in ready:
            out.append((t, self._by_stamp.pop(t)))
            self._done = max(self._done, t)
        if ready:
            for t in [t for t in self._by_stamp if t <= self._done]:
                del self._by_stamp[t]
        return out
