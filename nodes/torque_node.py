"""The shape every torque node shares: wait for a step's stamped inputs, call one model, publish.

A torque node subscribes to ``/plant/state`` and the ``/env/*`` topics its model needs; when it
holds all of them for one stamp it calls the model (:func:`spacecraft_sim.torques.build_source`,
the same function the plain loop calls) and publishes ``/torque/<source>``
(``geometry_msgs/WrenchStamped``, frame ``body``, N m) with that stamp.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from types import SimpleNamespace
from typing import Any

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray

from spacecraft_sim import contract
from spacecraft_sim.constants import MU_EARTH
from spacecraft_sim.torques import build_source
from spacecraft_sim.window import TORQUE_COLUMNS, EnvRows, stage_grid

from .common import DATA_QOS, SimNode, StampedInputs, body_wrench, message_class, quat_from_msg, stamp_ns, vec
from .windows import pack, unpack


def environment_from_messages(msgs: dict[str, Any]) -> SimpleNamespace:
    """The environment at one stamp, rebuilt from whichever ``/env/*`` messages are present."""
    env = SimpleNamespace()
    if contract.ORBIT in msgs:
        env.r = vec(msgs[contract.ORBIT].pose.pose.position)
        env.v = vec(msgs[contract.ORBIT].twist.twist.linear)
    if contract.MAGNETIC_FIELD in msgs:
        env.b_eci = vec(msgs[contract.MAGNETIC_FIELD].magnetic_field)
    if contract.SUN_DIRECTION in msgs:
        env.sun_direction = vec(msgs[contract.SUN_DIRECTION].vector)
    if contract.SOLAR_PRESSURE in msgs:
        env.solar_pressure = msgs[contract.SOLAR_PRESSURE].fluid_pressure
    if contract.AIR_VELOCITY in msgs:
        env.air_velocity = vec(msgs[contract.AIR_VELOCITY].vector)
    if contract.DYNAMIC_PRESSURE in msgs:
        env.dynamic_pressure = msgs[contract.DYNAMIC_PRESSURE].fluid_pressure
    return env


def subscribe_step_inputs(node: SimNode, needs: Iterable[str], on_input: Callable[[str, Any], None]) -> StampedInputs:
    """The held exchange's inputs of a node that reads one stamp's state and environment (torque and
    sensor nodes): ``/plant/state`` and the ``/env/*`` topics of the fields ``needs``, each message
    handed to ``on_input(topic, msg)``; returns the buffer that pairs them by stamp."""
    env_topics = tuple(dict.fromkeys(contract.FIELD_TOPIC[f] for f in needs))  # may be empty
    node.create_subscription(Odometry, contract.STATE, lambda m: on_input(contract.STATE, m), DATA_QOS)
    for topic in env_topics:
        cls = message_class(contract.ENVIRONMENT_TOPICS[topic])
        node.create_subscription(cls, topic, lambda m, t=topic: on_input(t, m), DATA_QOS)
    return StampedInputs((contract.STATE, *env_topics))


BASE_PARAMETERS: dict[str, Any] = {"exchange": "held"}
"""Every torque node's parameters besides its source's (``exchange``: held or stages)."""


class TorqueNode(SimNode):
    source: str = ""
    defaults: dict[str, Any] = {}

    def __init__(self, **kwargs: Any):
        super().__init__(f"torque_{self.source}", {**self.defaults, **BASE_PARAMETERS}, **kwargs)
        self.model = build_source(self.source, {k: self.param(k) for k in self.defaults})
        if self.param("exchange") == "stages":
            self._windowed()
            return
        self.topic = contract.torque(self.source)
        self.pub = self.create_publisher(WrenchStamped, self.topic, DATA_QOS)
        self.inputs = subscribe_step_inputs(self, self.model.needs, self.on_input)

    # --- the windowed exchange (msgs_doc/topics/windows.md) ------------------------------------
    def _windowed(self) -> None:
        self.topic = contract.torque_stages(self.source)
        self.pub = self.create_publisher(Float64MultiArray, self.topic, DATA_QOS)
        self.env_windows: dict[int, EnvRows] = {}
        self.stage_windows: dict[tuple[int, int], Any] = {}
        self.answered: tuple[int, int] = (-1, -1)
        self.create_subscription(Float64MultiArray, contract.ENV_STAGES, self.on_env_stages, DATA_QOS)
        self.create_subscription(Float64MultiArray, contract.PLANT_STAGES, self.on_plant_stages, DATA_QOS)

    def on_env_stages(self, msg: Float64MultiArray) -> None:
        w = unpack(msg)
        if w.t0_ns >= self.answered[0]:
            self.env_windows[w.t0_ns] = EnvRows(w.rows.copy())
            self.answer()

    def on_plant_stages(self, msg: Float64MultiArray) -> None:
        w = unpack(msg)
        if (w.t0_ns, w.pass_index) > self.answered:
            self.stage_windows[(w.t0_ns, w.pass_index)] = w
            self.answer()

    def window_inputs(self, t0_ns: int) -> dict[str, Any] | None:
        """More inputs of the window at ``t0_ns`` (None: not yet here; the magnetic actuator's dipole)."""
        return {}

    def answer(self) -> None:
        for key in sorted(self.stage_windows):
            env = self.env_windows.get(key[0])
            extra = self.window_inputs(key[0]) if env is not None else None
            if env is None or extra is None:
                continue
            w = self.stage_windows.pop(key)
            states = w.rows
            stage_env = env.take(stage_grid(w.steps))
            stage_env.__dict__.update(extra)
            torque = self.model.batch(states[:, :4], states[:, 4:], stage_env)
            self.send(self.pub, pack(w.t0_ns, w.pass_index, w.steps, torque, TORQUE_COLUMNS))
            self.answered = max(self.answered, key)
        for t0 in [t for t in self.env_windows if t < self.answered[0]]:
            del self.env_windows[t0]  # an older window: every pass of it is answered

    def on_input(self, topic: str, msg: Any) -> None:
        self.inputs.add(topic, stamp_ns(msg.header.stamp), msg)
        for t_ns, msgs in self.inputs.complete():
            self.publish_torque(t_ns, msgs)

    def publish_torque(self, t_ns: int, msgs: dict[str, Any], **extra: Any) -> None:
        """Call the model on one stamp's inputs (``extra``: more environment fields) and publish."""
        state = msgs[contract.STATE]
        q = quat_from_msg(state.pose.pose.orientation)
        omega = vec(state.twist.twist.angular)
        env = environment_from_messages(msgs)
        env.__dict__.update(extra)
        self.send(self.pub, body_wrench(t_ns, self.model.torque(q, omega, env)))


# --- the torque nodes that are one model each (started by name: nodes/node.py) ------------------
# Parameters (SI): ``defaults`` plus BASE_PARAMETERS; ``spacecraft-sim graph SCENARIO`` prints a
# scenario's.  ``surfaces_json``: the scenario's spacecraft.surfaces in SI as JSON (empty: the
# built-in ARRS geometry).


class ResidualMagneticNode(TorqueNode):
    """Residual magnetic moment torque node: T = M x B (seed 000, Eq. 1); in Earth's umbra
    (/env/solar_pressure = 0) the moment is moment + dark_change (Table 1)."""

    source = "residual_magnetic"
    defaults = {"moment": [0.0, 0.0, 0.0], "dark_change": [0.0, 0.0, 0.0]}


class EddyCurrentNode(TorqueNode):
    """Eddy-current torque node: sphere model K (w x B) x B (seed 000, Eq. 2) or the ARRS
    3-coefficient model (Eq. 4) with p1..p3."""

    source = "eddy_current"
    defaults = {"model": "sphere", "k": 0.0, "p": [0.0, 0.0, 0.0]}


class GravityGradientNode(TorqueNode):
    """Gravity-gradient torque node: 3 mu / R^3 r x (I r) with the full inertia dyadic (seed 000, Eq. 9)."""

    source = "gravity_gradient"
    defaults = {"gravitational_parameter": MU_EARTH, "inertia": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]}


class SolarPressureNode(TorqueNode):
    """Solar radiation pressure torque node: seed 000 Eqs. (6)-(8) in closed form over the sunlit
    surfaces with self-shadowing (fast_mode: tabulated over a spin cycle)."""

    source = "solar_pressure"
    defaults = {"surfaces_json": "", "fast_mode": False, "magnitude": 0.0}


class AerodynamicNode(TorqueNode):
    """Aerodynamic pressure torque node: seed 000 Eq. (12) over the surfaces facing the flow, both
    shadow regimes (dissipative: Eq. 11's second term)."""

    source = "aerodynamic"
    defaults = {"surfaces_json": "", "dissipative": False}
