"""Checks across a scenario's fields that its run can be integrated: the plant's RK4 step must
resolve the body's rotation and the largest angular acceleration its torques can give.

Each field has its own physical range in :mod:`spacecraft_sim.scenario`; these checks catch the
combinations that are each in range but together blow the integrator up (a 600 rpm spin with a
10 s step, a 1e-4 kg m^2 body carrying a 1e6 A m^2 dipole), so that such a scenario gets one error
naming the field instead of a run that stops part-way when its state stops being finite.

The bounds are deliberately loose (an order of magnitude inside RK4's stability limit): a scenario
that passes may still be inaccurate, never unstable for want of a smaller step.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .atmosphere import exponential_density
from .constants import MU_EARTH, R_EARTH, SOLAR_CONSTANT, SPEED_OF_LIGHT
from .schema import ScenarioError

MAX_TURN_PER_STEP = 0.5
"""rad: the spin turns at most this much per RK4 step (>= 13 steps a revolution; RK4 is stable to 2.8)."""
MAX_KICK_PER_STEP = 0.01
"""rad: the largest angular acceleration times the step squared (the turn one step can add)."""
SURFACE_FIELD = 7.0e-5
"""T: above the largest magnitude of Earth's main field at its surface (~6.6e-5 T, near the poles)."""


def _perigee_radius(orbit: dict[str, Any]) -> float:
    if orbit.get("altitude") is not None:
        return R_EARTH + orbit["altitude"]
    if orbit.get("perigee_altitude") is not None:
        return R_EARTH + orbit["perigee_altitude"]
    return orbit["semi_major_axis"] * (1.0 - (orbit.get("eccentricity") or 0.0))


def _surface_bound(d: dict[str, Any]) -> tuple[float, float]:
    """(total area m^2, largest radius about the centre of mass m) of the spacecraft's surfaces."""
    from .surfaces import arrs_surface_model, surface_model_from_dict

    spec = d["spacecraft"].get("surfaces") or {"builtin": "arrs"}
    model = arrs_surface_model() if spec.get("builtin") == "arrs" else surface_model_from_dict(spec)
    return model.total_area, model.geometry.scale


def _largest_torques(d: dict[str, Any], spin: float) -> dict[str, float]:
    """Torque source -> an upper bound of its torque magnitude anywhere on the orbit (N m): the
    magnetic ones in the strongest field at perigee, the pressure ones as the whole area at the
    largest lever arm under the largest pressure (full reflection of sunlight; the air's dynamic
    pressure at perigee, with Earth's rotation, twice for full reflection of the molecules)."""
    r = _perigee_radius(d["orbit"])
    b = SURFACE_FIELD * (R_EARTH / r) ** 3  # the dipole field falls as 1/r^3
    principal = np.linalg.eigvalsh(d["spacecraft"]["inertia"])
    out: dict[str, float] = {}
    for name, p in (d.get("torques") or {}).items():
        if name == "residual_magnetic":
            out[name] = float(np.linalg.norm(p["moment"]) + np.linalg.norm(p["dark_change"])) * b
        elif name == "eddy_current":
            k = p["k"] if p.get("k") is not None else float(np.max(np.abs(p["p"])))
            out[name] = k * abs(spin) * b * b
        elif name == "gravity_gradient":
            mu = d["orbit"].get("gravitational_parameter") or MU_EARTH
            out[name] = 1.5 * mu / r**3 * float(principal[-1] - principal[0])
        elif name == "magnetic_actuator":
            out[name] = math.sqrt(3.0) * p["max_dipole"] * b
        elif name == "solar_pressure":
            env = d.get("environment") or {}
            pressure = env.get("solar_pressure") or (env.get("solar_constant") or SOLAR_CONSTANT) / SPEED_OF_LIGHT
            area, arm = _surface_bound(d)
            out[name] = p["magnitude"] if p.get("magnitude") else 2.0 * pressure * area * arm
        elif name == "aerodynamic":
            mu = d["orbit"].get("gravitational_parameter") or MU_EARTH
            e = (d["orbit"].get("eccentricity") or 0.0) if d["orbit"].get("perigee_altitude") is None else 0.0
            ra = (R_EARTH + d["orbit"]["apogee_altitude"]) if d["orbit"].get("apogee_altitude") is not None else None
            a = (r + ra) / 2 if ra is not None else r / (1.0 - e)
            v = math.sqrt(mu * (2.0 / r - 1.0 / a)) + 500.0  # perigee speed, plus the air's at the equator
            area, arm = _surface_bound(d)
            out[name] = 2.0 * exponential_density(r - R_EARTH) * v * v * area * arm
    return out


def check_integrable(d: dict[str, Any]) -> None:
    """Raise :class:`ScenarioError` naming the field if the plant's step cannot resolve the run."""
    h = d["integration_step"] if d.get("integration_step") is not None else d["step"]
    initial = d["spacecraft"].get("initial") or {}
    spin = initial.get("spin_rate") or 0.0
    if abs(spin) * h > MAX_TURN_PER_STEP:
        steps = math.ceil(abs(spin) * h / MAX_TURN_PER_STEP)
        raise ScenarioError(
            "spacecraft.initial.spin_rate",
            f"{abs(spin) * 60 / (2 * math.pi):g} rpm turns the body {math.degrees(abs(spin) * h):.3g} deg in one "
            f"{h:g} s integration step (at most {math.degrees(MAX_TURN_PER_STEP):.3g} deg); make the "
            f"{'integration_step' if d.get('integration_step') is not None else 'step'} "
            f"{steps} times shorter or more",
        )
    i_min = float(np.linalg.eigvalsh(d["spacecraft"]["inertia"])[0])
    torques = _largest_torques(d, spin)
    if not torques:
        return
    worst = max(torques, key=lambda k: torques[k])
    kick = sum(torques.values()) / i_min * h * h
    if kick > MAX_KICK_PER_STEP:
        raise ScenarioError(
            f"torques.{worst}",
            f"can give up to {torques[worst]:.3g} N m on a body whose smallest principal moment is "
            f"{i_min:.3g} kg m^2: {kick:.3g} rad of turn added in one {h:g} s step (at most "
            f"{MAX_KICK_PER_STEP:g}); the integrator cannot follow -- check the moment and the inertia, "
            f"or shorten the step",
        )
