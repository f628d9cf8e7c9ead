"""The Agena graph's torque nodes (seed 002, ``kind: agena``): one environment torque each, at every
exchange step, from the library's pure functions (:class:`spacecraft_sim.agena.simulate.AgenaTorques`).

* ``torque_aerodynamic``: ``1/2 C_D rho V^2 (a x u)`` from the area moments, Harris-Priester air
  with its diurnal bulge; input ``/plant/orbit_attitude``.
* ``torque_solar_series``: Table 2-3's open-loop Fourier series in orbit time; input ``/clock`` only.
* ``torque_residual_magnetic``: ``(m_residual + m_compensating) x B`` with the compensating moment
  commanded on ``/control/dipole`` (the magnetic actuator); inputs ``/plant/orbit_attitude`` and
  ``/control/dipole`` stamped ``t_k``.

Each publishes ``/torque/<source>`` (``geometry_msgs/WrenchStamped``, frame ``body``, N m) stamped
``t_k`` once it holds its inputs stamped ``t_k`` (``msgs_doc/topics/agena.md``).
Parameters: ``scenario_text`` (the runner passes it) or ``scenario`` (a path).
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

from spacecraft_sim import contract
from spacecraft_sim.agena.simulate import AgenaTorques
from spacecraft_sim.scenario import load, loads

from .common import DATA_QOS, SimNode, StampedInputs, body_wrench, quat_from_msg, stamp_ns, vec

DEFAULTS: dict[str, Any] = {"scenario": "", "scenario_text": ""}
INPUTS = {
    "aerodynamic": (contract.ORBIT_ATTITUDE,),
    "solar_series": (contract.CLOCK,),
    "residual_magnetic": (contract.ORBIT_ATTITUDE, contract.DIPOLE_COMMAND),
}
_TYPES = {contract.ORBIT_ATTITUDE: Odometry, contract.CLOCK: Clock, contract.DIPOLE_COMMAND: Vector3Stamped}


def scenario_of(node: SimNode) -> Any:
    text = node.param("scenario_text")
    return loads(text) if text else load(node.param("scenario"))


class AgenaTorqueNode(SimNode):
    source = ""

    def __init__(self, **kwargs: Any):
        super().__init__(f"torque_{self.source}", DEFAULTS, **kwargs)
        self.model = AgenaTorques(scenario_of(self), self.source)
        self.pub = self.create_publisher(WrenchStamped, contract.torque(self.source), DATA_QOS)
        self.inputs = StampedInputs(INPUTS[self.source])
        for topic in INPUTS[self.source]:
            self.create_subscription(_TYPES[topic], topic, lambda m, t=topic: self.on_input(t, m), DATA_QOS)

    def on_input(self, topic: str, msg: Any) -> None:
        t_ns = stamp_ns(msg.clock if topic == contract.CLOCK else msg.header.stamp)
        self.inputs.add(topic, t_ns, msg)
        for t, msgs in self.inputs.complete():
            q = (quat_from_msg(msgs[contract.ORBIT_ATTITUDE].pose.pose.orientation)
                 if contract.ORBIT_ATTITUDE in msgs else None)
            dipole = vec(msgs[contract.DIPOLE_COMMAND].vector) if contract.DIPOLE_COMMAND in msgs else None
            self.send(self.pub, body_wrench(t, self.model.torque(t, q, dipole)))


class AerodynamicNode(AgenaTorqueNode):
    """Agena torque node ``torque_aerodynamic`` (seed 002, ``kind: agena``): the area moments' drag torque."""

    source = "aerodynamic"


class SolarSeriesNode(AgenaTorqueNode):
    """Agena torque node ``torque_solar_series`` (seed 002, ``kind: agena``): Table 2-3's Fourier series."""

    source = "solar_series"


class ResidualMagneticNode(AgenaTorqueNode):
    """Agena torque node ``torque_residual_magnetic`` (seed 002, ``kind: agena``): (m_residual + m_compensating) x B."""

    source = "residual_magnetic"
