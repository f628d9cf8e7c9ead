"""Torque sources: one pure model per source, built from its scenario parameters (SI).

``build_source(name, params)`` returns a :class:`TorqueSource` whose ``torque(q, omega, env)``
gives the body-frame torque (N m) from the attitude quaternion (body to eci), the body rate and
the environment at that time (an :class:`~spacecraft_sim.environment.EnvironmentSample` of one
time, or anything with the same attributes).  The ROS torque nodes and the plain loop of
:mod:`spacecraft_sim.simulate` call the very same function, so the node graph and the loop agree
to the bit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from .. import quaternion as quat
from .eddy_current import eddy_sphere_torque, eddy_three_coefficient_torque
from .gravity_gradient import gravity_gradient_torque
from .residual_magnetic import residual_magnetic_torque, residual_moment

ENV_FIELDS = ("r", "v", "b_eci", "sun_direction", "solar_pressure", "air_velocity", "dynamic_pressure")


BatchFn = Callable[[np.ndarray, np.ndarray, Any], np.ndarray]
"""``batch(q (N, 4), omega (N, 3), env)`` -> ``(N, 3)``: the torque at ``N`` (time, state) points at
once; ``env`` has the fields of ``needs`` as ``(N,)`` or ``(N, 3)`` arrays (an
:class:`~spacecraft_sim.environment.EnvironmentSample` of ``N`` times, or the like)."""


@dataclass(frozen=True)
class TorqueSource:
    name: str
    needs: tuple[str, ...]
    """Environment fields the model reads (a subset of ``ENV_FIELDS``)."""
    torque: Callable[[np.ndarray, np.ndarray, Any], np.ndarray]
    vectorized: BatchFn | None = None
    """The same model over many points with numpy (None: :meth:`batch` loops over :attr:`torque`)."""

    def batch(self, q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        """The torque at ``N`` points (:data:`BatchFn`)."""
        if self.vectorized is not None:
            return self.vectorized(q, omega, env)
        out = np.empty((len(q), 3))
        for i in range(len(q)):
            one = SimpleNamespace(**{f: _row(getattr(env, f), i) for f in self.needs + ("dipole",) if hasattr(env, f)})
            out[i] = self.torque(q[i], omega[i], one)
        return out


def _row(values: Any, i: int) -> Any:
    item = np.asarray(values)[i]
    return float(item) if np.ndim(item) == 0 else item


def _residual_magnetic(p: dict[str, Any]) -> TorqueSource:
    moment = np.asarray(p["moment"], dtype=float)
    delta = np.asarray(p.get("dark_change", (0.0, 0.0, 0.0)), dtype=float)

    def torque(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        # Sunlit when the solar pressure is positive, else + dark_change (residual_moment says why).
        return residual_magnetic_torque(residual_moment(moment, delta, env.solar_pressure),
                                        quat.rotate_inverse(q, env.b_eci))

    def batch(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        return residual_magnetic_torque(residual_moment(moment, delta, env.solar_pressure),
                                        quat.rotate_inverse_many(q, env.b_eci))

    return TorqueSource("residual_magnetic", ("b_eci", "solar_pressure"), torque, batch)


def _eddy_current(p: dict[str, Any]) -> TorqueSource:
    model = p.get("model", "sphere")
    if model == "sphere":
        k = float(p["k"])

        def torque(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
            return eddy_sphere_torque(k, omega, quat.rotate_inverse(q, env.b_eci))

        def batch(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
            return eddy_sphere_torque(k, omega, quat.rotate_inverse_many(q, env.b_eci))

    elif model == "three_coefficient":
        coeffs = np.asarray(p["p"], dtype=float)

        def torque(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
            return eddy_three_coefficient_torque(coeffs, omega, quat.rotate_inverse(q, env.b_eci))

        def batch(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
            return eddy_three_coefficient_torque(coeffs, omega, quat.rotate_inverse_many(q, env.b_eci))

    else:
        raise ValueError(f"eddy_current model must be sphere or three_coefficient, got {model!r}")
    return TorqueSource("eddy_current", ("b_eci",), torque, batch)


def _gravity_gradient(p: dict[str, Any]) -> TorqueSource:
    mu = float(p["gravitational_parameter"])
    inertia = np.asarray(p["inertia"], dtype=float).reshape(3, 3)

    def torque(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        return gravity_gradient_torque(mu, quat.rotate_inverse(q, env.r), inertia)

    def batch(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        return gravity_gradient_torque(mu, quat.rotate_inverse_many(q, env.r), inertia)

    return TorqueSource("gravity_gradient", ("r",), torque, batch)


def surface_model(p: dict[str, Any]) -> Any:
    """The surface model of a source's parameters: ``surfaces_json`` (a scenario's
    ``spacecraft.surfaces`` in SI, as JSON) or the built-in ARRS geometry."""
    import json

    from ..surfaces import arrs_surface_model, surface_model_from_dict

    spec = json.loads(p.get("surfaces_json") or '{"builtin": "arrs"}')
    if spec.get("builtin") == "arrs":  # with its open parameters (panel_cant, drag_coefficient), if given
        return arrs_surface_model(**{k: float(v) for k, v in spec.items() if k != "builtin"})
    return surface_model_from_dict(spec)


def _solar_pressure(p: dict[str, Any]) -> TorqueSource:
    """Seed 000's solar torque.  ``torque``: the closed form (or, with ``fast_mode``, the paper's table
    of one spin cycle per 5 degrees of elevation), scaled to ``magnitude`` when that is given.

    The batch is the same law at ``N`` points with numpy: the fast-mode table itself, else the table of
    the torque over every sun direction (:meth:`~spacecraft_sim.torques.solar_pressure.SolarTorqueTable.sphere`,
    0.5 degrees; within 1.4e-3 of the peak torque of the closed form anywhere, 4.1e-4 over the sun
    elevations of seed 000's flight, 8e-7 in the mean over a spin), then zero where the pressure is not
    positive and the same scaling to ``magnitude``.  That table is read from the user's cache directory
    -- or built there once (~10 s, logged) -- at the first batch call, so that the nodes, which call
    ``torque`` only, never wait for it."""
    from .solar_pressure import SolarTorqueTable, solar_pressure_torque

    model = surface_model(p)
    table = SolarTorqueTable(model, np.radians(np.arange(-90.0, 90.1, 5.0))) if p.get("fast_mode") else None
    magnitude = float(p.get("magnitude") or 0.0)  # > 0: the torque is scaled to this constant magnitude

    def torque(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        if env.solar_pressure <= 0.0:
            return np.zeros(3)
        s_body = quat.rotate_inverse(q, env.sun_direction)
        if table is not None:
            t = table(s_body, env.solar_pressure)
        else:
            t = solar_pressure_torque(s_body, env.solar_pressure, model)
        if magnitude > 0.0:
            norm = float(np.linalg.norm(t))
            return t * (magnitude / norm) if norm > 0.0 else t
        return t

    sphere: list[SolarTorqueTable] = []  # the full-sphere table, once needed

    def batch(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        q = np.asarray(q, dtype=float).reshape(-1, 4)
        pressure = np.broadcast_to(np.asarray(env.solar_pressure, dtype=float).reshape(-1), (len(q),))
        out = np.zeros((len(q), 3))
        lit = np.nonzero(~(pressure <= 0.0))[0]  # as torque: zero unless the pressure is positive
        if len(lit) == 0:
            return out
        sun = np.broadcast_to(np.asarray(env.sun_direction, dtype=float).reshape(-1, 3), (len(q), 3))
        s_body = quat.rotate_inverse_many(q[lit], sun[lit])
        if table is None and not sphere:
            sphere.append(SolarTorqueTable.sphere(model))
        t = (table if table is not None else sphere[0]).many(s_body, pressure[lit])
        if magnitude > 0.0:
            norm = np.sqrt(t[:, 0] * t[:, 0] + t[:, 1] * t[:, 1] + t[:, 2] * t[:, 2])
            t = t * np.where(norm > 0.0, magnitude / np.where(norm > 0.0, norm, 1.0), 1.0)[:, None]
        out[lit] = t
        return out

    return TorqueSource("solar_pressure", ("sun_direction", "solar_pressure"), torque, batch)


def _aerodynamic(p: dict[str, Any]) -> TorqueSource:
    """Seed 000's aerodynamic torque, Eq. (12) (with ``dissipative``, Eq. 11's rate term too).

    The batch (``dissipative`` false) is Eq. (12) at ``N`` points with numpy from the table of the
    torque per unit dynamic pressure over every flow direction
    (:meth:`~spacecraft_sim.torques.aerodynamic.AerodynamicTorqueTable.sphere`, 0.5 degrees, built and
    cached with the solar one; within 1.2e-3 of the peak torque of the closed form anywhere, 9e-5 over
    the flight's angles of attack (within 13 degrees of the spin plane), 8e-7 in the mean over a spin),
    zero where there is no flow, the density recovered as ``torque`` does.  With ``dissipative`` true
    the batch falls back to the exact loop over ``torque`` (no ``vectorized``): the rate term depends on
    the body rate and has no table."""
    from .aerodynamic import AerodynamicTorqueTable, aerodynamic_torque

    model = surface_model(p)
    dissipative = bool(p.get("dissipative", False))

    def torque(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        u = np.asarray(env.air_velocity, dtype=float)
        v2 = float(u @ u)
        if v2 == 0.0:
            return np.zeros(3)
        density = 2.0 * env.dynamic_pressure / v2  # the documented way back from /env/dynamic_pressure
        return aerodynamic_torque(quat.rotate_inverse(q, u), density, model, omega, dissipative)

    sphere: list[AerodynamicTorqueTable] = []  # the full-sphere table, once needed

    def batch(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        q = np.asarray(q, dtype=float).reshape(-1, 4)
        u = np.broadcast_to(np.asarray(env.air_velocity, dtype=float).reshape(-1, 3), (len(q), 3))
        qdyn = np.broadcast_to(np.asarray(env.dynamic_pressure, dtype=float).reshape(-1), (len(q),))
        v2 = u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1] + u[:, 2] * u[:, 2]
        out = np.zeros((len(q), 3))
        on = np.nonzero(v2 != 0.0)[0]
        if len(on) == 0:
            return out
        density = 2.0 * qdyn[on] / v2[on]
        if np.any(density < 0.0):
            raise ValueError(f"density: must be >= 0, got {float(density.min())!r}")
        if not sphere:
            sphere.append(AerodynamicTorqueTable.sphere(model))
        out[on] = sphere[0].many(quat.rotate_inverse_many(q[on], u[on]), density)
        return out

    return TorqueSource("aerodynamic", ("air_velocity", "dynamic_pressure"), torque, None if dissipative else batch)


def actuator_from_params(p: dict[str, Any]) -> Any:
    """The :class:`~spacecraft_sim.torques.magnetic_actuator.MagneticActuator` of the source's parameters."""
    from .magnetic_actuator import MagneticActuator

    return MagneticActuator(max_dipole=float(p["max_dipole"]), latency_steps=int(p.get("latency_steps", 0)))


def _magnetic_actuator(p: dict[str, Any]) -> TorqueSource:
    from .magnetic_actuator import magnetic_torque

    actuator_from_params(p)  # the parameters are checked here too

    def torque(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        # env.dipole: the applied (saturated) dipole in effect at this step (body, A m^2), chosen by
        # the caller by the latency rule of msgs_doc/topics/control_dipole.md.  The plant forms the
        # same m x B at every RK4 stage (spacecraft_sim.plant); this is its value at t_k.
        return magnetic_torque(env.dipole, quat.rotate_inverse(q, env.b_eci))

    def batch(q: np.ndarray, omega: np.ndarray, env: Any) -> np.ndarray:
        return magnetic_torque(env.dipole, quat.rotate_inverse_many(q, env.b_eci))

    return TorqueSource("magnetic_actuator", ("b_eci",), torque, batch)


BUILDERS: dict[str, Callable[[dict[str, Any]], TorqueSource]] = {
    "residual_magnetic": _residual_magnetic,
    "eddy_current": _eddy_current,
    "gravity_gradient": _gravity_gradient,
    "magnetic_actuator": _magnetic_actuator,
    "solar_pressure": _solar_pressure,
    "aerodynamic": _aerodynamic,
}


def build_source(name: str, params: dict[str, Any]) -> TorqueSource:
    try:
        builder = BUILDERS[name]
    except KeyError:
        raise ValueError(f"unknown torque source {name!r} (known: {', '.join(BUILDERS)})") from None
    return builder(params)


def warm_up(scenario: Any) -> None:
    """Read (or build, ~10 s the first time on a machine) the tables the scenario's pressure torques
    evaluate in batch, once: a campaign calls this before starting its runs, so that parallel runs
    do not all build them at once on a new machine."""
    probe = SimpleNamespace(sun_direction=np.array([[1.0, 0.0, 0.0]]), solar_pressure=np.array([1.0]),
                            air_velocity=np.array([[-7.6e3, 0.0, 0.0]]), dynamic_pressure=np.array([1.0]))
    for name in ("solar_pressure", "aerodynamic"):
        if name in scenario.torques:
            build_source(name, source_params(name, scenario)).batch(np.array([[1.0, 0.0, 0.0, 0.0]]),
                                                                    np.zeros((1, 3)), probe)


def source_params(name: str, scenario: Any) -> dict[str, Any]:
    """The SI parameters of source ``name`` in a loaded scenario (what its node is given)."""
    from ..schema import node_params

    out = node_params(scenario.torques[name])
    if name in ("solar_pressure", "aerodynamic"):
        import json

        from ..surfaces.section import surfaces_mapping

        surfaces = surfaces_mapping(scenario.spacecraft.surfaces)
        if not out.pop("windmill", True):  # the built-in ARRS without its panel twist (seed 000's disk)
            surfaces = {k: v for k, v in surfaces.items() if k != "panel_cant"}
        out["surfaces_json"] = json.dumps(surfaces)
    if name == "gravity_gradient":
        out["gravitational_parameter"] = float(scenario.orbit.gravitational_parameter)
        out["inertia"] = [float(x) for x in scenario.spacecraft.inertia.ravel()]
    return out
