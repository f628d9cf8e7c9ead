"""Initial conditions of a scenario: the spinner's (or seed 001's electromagnet's) attitude at the
epoch (the orbit elements: :meth:`spacecraft_sim.scenario_model.Orbit.elements`).

The spinner's spin axis is body +y (seed 000: theta, the spin angle, is about the second-displaced
y axis; Table 1: I_y is the largest moment).  At the epoch:

* the spin axis is the orbit normal ``n`` tilted by ``tilt_from_orbit_normal`` toward the
  direction ``cos(az) r_hat + sin(az) (n x r_hat)`` (``az = tilt_azimuth``: 0 = radial, 90 deg =
  along-track);
* body +x is the component of ``r_hat`` (or, if the tilt is radial and large, of the along-track
  direction) perpendicular to the spin axis, turned by ``spin_phase`` about the spin axis;
* the body rate is ``spin_rate`` about +y plus a transverse rate along body +x chosen so that the
  angular momentum makes ``cone_angle`` with the spin axis: ``tan(cone) = I_x w_x / (I_y w_y)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import quaternion as quat
from .orbit import elements_to_state


def spinner_initial_state(
    r: np.ndarray, v: np.ndarray, inertia: np.ndarray, initial: Mapping[str, float]
) -> tuple[np.ndarray, np.ndarray]:
    """``(q0, omega0)``: attitude quaternion (body to eci) and body rate at the epoch.  ``initial``:
    the fields of a scenario's ``spacecraft.initial`` as a plain mapping (SI; ``Initial.to_plain()``,
    or :attr:`spacecraft_sim.control.closed_loop.ClosedLoopConfig.initial`)."""
    r_hat = r / np.linalg.norm(r)
    n = np.cross(r, v)
    n /= np.linalg.norm(n)
    along = np.cross(n, r_hat)
    tilt, az = initial["tilt_from_orbit_normal"], initial["tilt_azimuth"]
    direction = math.cos(az) * r_hat + math.sin(az) * along
    y_b = math.cos(tilt) * n + math.sin(tilt) * direction
    y_b /= np.linalg.norm(y_b)
    ref = r_hat - (r_hat @ y_b) * y_b
    if np.linalg.norm(ref) < 1e-6:
        ref = along - (along @ y_b) * y_b
    x_b = ref / np.linalg.norm(ref)
    x_b = quat.rotate(quat.from_axis_angle(y_b, initial["spin_phase"]), x_b)
    z_b = np.cross(x_b, y_b)
    q0 = quat.from_dcm(np.column_stack((x_b, y_b, z_b)))
    wy = initial["spin_rate"]
    wx = math.tan(initial["cone_angle"]) * inertia[1, 1] * wy / inertia[0, 0]
    return q0, np.array([wx, wy, 0.0])


def initial_state(scenario: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(q0, omega0)`` of a loaded :class:`~spacecraft_sim.scenario.Scenario`."""
    craft = scenario.spacecraft
    if craft.initial_misalignment is not None:
        return magnet_initial_state(scenario)
    el = scenario.orbit.elements()
    r, v = elements_to_state(el, scenario.orbit.gravitational_parameter)
    return spinner_initial_state(r, v, craft.inertia, craft.initial.to_plain())


def magnet_initial_state(scenario: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(q0, omega0)`` of seed 001's electromagnet (``spacecraft.initial_misalignment``): the dipole
    ``asin(sine)`` from the scenario's own field at the epoch, by
    :func:`spacecraft_sim.electromagnet.initial_state`."""
    from .dynamics import RigidBody
    from .electromagnet import MagnetAttitude, OrbitFrame
    from .electromagnet import initial_state as magnet_state
    from .environment import environment_model

    misalignment = scenario.spacecraft.initial_misalignment
    frame = OrbitFrame.from_elements(scenario.orbit.elements(), scenario.orbit.gravitational_parameter)
    b0 = environment_model(scenario).sample(0.0).b_eci[0]
    moment = float(scenario.torques["residual_magnetic"].moment[1])
    magnet = MagnetAttitude(RigidBody(scenario.spacecraft.inertia), moment, lambda _t: b0)
    corotating = misalignment.angular_momentum == "zero_relative_to_orbit"
    x0 = magnet_state(magnet, frame, math.asin(misalignment.sine), corotating=corotating)
    return x0[:4], x0[4:]
