"""The one plant step (spacecraft_sim.plant): the held dipole's m x B formed at every RK4 stage.

Checked against conservation laws of a body carrying a dipole fixed in it, in a uniform constant
field (the potential is -m.B: E = 0.5 w.Iw - m_eci.B is conserved, and so is the angular momentum
along B, since m x B is perpendicular to B), and against the exchange step: with the dipole held
in the body, the result must not depend on how often the inputs are exchanged, which is what the
per-step sampled torque got wrong.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.plant import HeldDipole, Plant, exchanged_sources, sum_torques
from spacecraft_sim.torques.magnetic_actuator import magnetic_torque

INERTIA = np.diag([6.4, 8.0, 6.4])
SPIN = 9.0 * 2.0 * math.pi / 60.0  # 9 rpm about body y
DIPOLE = np.array([10.0, 0.0, 0.0])  # A m^2, body x: turns with the body
FIELD = np.array([2.0e-5, 1.0e-5, -3.0e-5])  # T, eci


def _spinner(step_s: float, substeps: int) -> Plant:
    q0 = quat.normalize([1.0, 0.1, 0.0, 0.05])
    return Plant(INERTIA, q0, [0.01, SPIN, -0.02], round(step_s * 1e9), substeps)


def _energy(p: Plant, b: np.ndarray) -> float:
    w = p.omega
    return 0.5 * float(w @ INERTIA @ w) - float(quat.rotate(p.q, DIPOLE) @ b)


def _h_along(p: Plant, b: np.ndarray) -> float:
    return float(quat.rotate(p.q, INERTIA @ p.omega) @ b) / float(np.linalg.norm(b))


def _drifts(step_s: float) -> tuple[float, float]:
    p = _spinner(step_s, 1)
    e0, h0 = _energy(p, FIELD), _h_along(p, FIELD)
    for _ in range(round(100.0 / step_s)):  # 100 s, 15 turns
        p.advance(np.zeros(3), HeldDipole(DIPOLE, FIELD))
    return abs(_energy(p, FIELD) - e0), abs(_h_along(p, FIELD) - h0)


def test_held_dipole_in_a_constant_field_conserves_energy_and_momentum_along_the_field():
    """Both invariants drift only by RK4's truncation error: fourth order in the step."""
    coarse, fine = _drifts(0.05), _drifts(0.025)
    for c, f in zip(coarse, fine, strict=True):
        assert math.log2(c / f) > 3.8
    e_scale = float(np.linalg.norm(DIPOLE) * np.linalg.norm(FIELD))  # the potential's size, J
    h_scale = float(np.linalg.norm(INERTIA @ [0.0, SPIN, 0.0]))
    assert fine[0] < 1e-7 * e_scale  # 3e-8 here
    assert fine[1] < 2e-11 * h_scale  # 5e-12 here


def _perturbation(step_s: float, substeps: int, sampled: bool) -> np.ndarray:
    """The state change the dipole makes over 60 s (against the same body without it)."""
    p, free = _spinner(step_s, substeps), _spinner(step_s, substeps)
    for _ in range(round(60.0 / step_s)):
        if sampled:  # the old graph: m x B at t_k, extrapolated linearly across the step
            p.advance(magnetic_torque(DIPOLE, quat.rotate_inverse(p.q, FIELD)))
        else:
            p.advance(np.zeros(3), HeldDipole(DIPOLE, FIELD))
        free.advance(np.zeros(3))
    return p.x - free.x


def test_the_held_dipole_does_not_depend_on_the_exchange_step():
    fine = _perturbation(0.01, 1, sampled=False)
    coarse = _perturbation(0.5, 10, sampled=False)  # 27 deg of spin per exchange at 9 rpm
    sampled = _perturbation(0.5, 10, sampled=True)
    size = float(np.max(np.abs(fine)))  # 8e-4
    assert float(np.max(np.abs(coarse - fine))) < 1e-6 * size  # 3e-7 here
    assert float(np.max(np.abs(sampled - fine))) > 1e-2 * size  # the sampled torque: 1.8 % off


def test_the_field_is_extrapolated_linearly_in_eci():
    """A field changing linearly in eci is extrapolated exactly: any exchange step gives the result
    of a fine one (an interval's field comes from the last two exchange times only)."""
    slope = np.array([1e-8, -2e-8, 5e-9])  # T/s

    def run(step_s: float) -> np.ndarray:
        p = _spinner(step_s, 1 if step_s < 0.05 else 10)
        for k in range(round(30.0 / step_s)):
            p.advance(np.zeros(3), HeldDipole(DIPOLE, FIELD + slope * k * step_s))
        return p.x

    # The first interval holds the field (no earlier sample), so compare runs whose first
    # interval's error is itself small: the difference shrinks with the coarse step squared.
    fine, coarse = run(0.005), run(0.5)
    held_error = float(np.linalg.norm(slope)) * 0.5 / float(np.linalg.norm(FIELD))  # first step only
    assert np.max(np.abs(coarse - fine)) < held_error


def test_exchanged_sources_leave_the_held_input_ones_to_the_plant_and_sum_in_name_order():
    assert exchanged_sources(["solar_pressure", "magnetic_actuator", "", "eddy_current"]) == [
        "eddy_current",
        "solar_pressure",
    ]
    big, small = 1.0, 1e-17
    torques = {"a": [big, 0, 0], "b": [small, 0, 0], "c": [-big, 0, 0]}
    assert sum_torques(torques, ["a", "b", "c"])[0] == pytest.approx(0.0, abs=0.0)  # (1+1e-17)-1 == 0
    assert sum_torques(torques, ["a", "c", "b"])[0] == small


@pytest.mark.parametrize("exchange", ["held", "stages"])
def test_a_state_that_stops_being_finite_stops_the_run(exchange):
    """A spin far too fast for the step makes RK4 diverge (the nutation turns at ~2000 rad/s,
    200 rad a step): the plain loop raises at once instead of finishing with a NaN state."""
    import dataclasses
    import math
    from pathlib import Path

    from spacecraft_sim import scenario as sc
    from spacecraft_sim.simulate import simulate

    arrs = sc.load(Path(__file__).resolve().parents[2] / "scenarios" / "arrs.yaml")
    s = arrs.with_overrides(duration="10 min", plant=dict(arrs.raw["plant"], exchange=exchange),
                            step="0.1 s" if exchange == "held" else "60 s")
    # 1e5 rpm: the validator refuses it (tests/physics/test_scenario_limits.py); built past it, as a
    # script may, the plant must still stop at the first non-finite state
    initial = s.spacecraft.initial.model_copy(update={"spin_rate": 1e5 * 2 * math.pi / 60})
    s = dataclasses.replace(s, spacecraft=s.spacecraft.model_copy(update={"initial": initial}))
    with (np.errstate(over="ignore", invalid="ignore"),
          pytest.raises(FloatingPointError, match=r"stopped being finite at t = .*\(shorten integration_step\)")):
        simulate(s, sources=["gravity_gradient"])
