"""The windowed exchange (spacecraft_sim.window): every torque at every RK4 stage, many steps a window.

What it must be: classical RK4 with state-dependent torques, whatever the window (the corrector
iterates until the stage states the torques were evaluated at are the ones RK4 used), so the
result does not depend on the window, it is fourth order in the integration step (the per-step
exchange with a torque hold is second order), and torque-free it conserves the invariants.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim import scenario as sc
from spacecraft_sim.dynamics import RigidBody, constant_torque
from spacecraft_sim.environment import HalfStepEnvironment, environment_model
from spacecraft_sim.simulate import simulate, simulate_windowed
from spacecraft_sim.torques import build_source, source_params
from spacecraft_sim.window import WindowedPlant, rk4_window

ARRS = Path(__file__).resolve().parents[2] / "scenarios" / "arrs.yaml"
CHEAP = ("eddy_current", "gravity_gradient", "residual_magnetic")


@functools.cache
def _scenario(duration: str = "120 s", step: str = "0.1 s"):
    return sc.load(ARRS).with_overrides(duration=duration, step=step, integration_step=step)


@functools.cache
def _run(window: float, duration: str = "120 s", step: str = "0.1 s", sources=CHEAP):
    return simulate_windowed(_scenario(duration, step), window, sources=list(sources))


def test_kernel_is_the_rigid_body_rk4():
    """The compiled kernel takes the same RK4 step as RigidBody (a constant torque, so both see the
    same torque at every stage)."""
    inertia = np.array([[70.0, 0.3, -0.1], [0.3, 88.0, 0.2], [-0.1, 0.2, 73.0]])
    body = RigidBody(inertia)
    x = np.concatenate((quat.normalize([0.9, 0.1, -0.3, 0.2]), [0.01, 0.31, -0.02]))
    tau = np.array([1e-4, -2e-5, 3e-5])
    ref = x.copy()
    for _ in range(50):
        ref = body.rk4_step(ref, 0.1, constant_torque(tau))
    xs, _stages = rk4_window(x, 0.1, np.tile(tau, (50, 4, 1)), inertia, np.linalg.inv(inertia))
    assert np.max(np.abs(xs[-1] - ref)) < 1e-15


def test_batch_torques_are_the_per_point_models():
    s = _scenario()
    env = HalfStepEnvironment(environment_model(s), s.step_ns).take(np.arange(0, 400, 7))
    rng = np.random.default_rng(3)
    q = np.array([quat.normalize(v) for v in rng.standard_normal((len(env), 4))])
    w = rng.normal(0.0, 0.3, (len(env), 3))
    for name in CHEAP:  # exact; the pressure torques' tabulated batch: tests/physics/test_pressure_batch.py
        model = build_source(name, source_params(name, s))
        got = model.batch(q, w, env)
        for i in range(len(env)):
            one = env.at(i)
            want = model.torque(q[i], w[i], one)
            assert np.allclose(got[i], want, rtol=1e-13, atol=1e-14 * np.max(np.abs(want)) + 1e-30), name


def test_result_does_not_depend_on_the_window():
    one, ten, sixty = _run(1.0), _run(10.0), _run(60.0)
    for other in (ten, sixty):
        assert np.max(np.abs(other.q - one.q)) < 1e-13  # rad (quaternion components); 2e-8 arcsec
        assert np.max(np.abs(other.omega - one.omega)) < 1e-15
    assert one.passes / one.windows <= 2.0 and sixty.passes / sixty.windows <= 3.0  # the corrector's cost


def test_stage_torques_make_it_fourth_order():
    """Halving the step shrinks the end-state error 16-fold against a fine reference."""
    ref = _run(12.0, "240 s", "0.025 s")
    err = {}
    for step in ("0.2 s", "0.1 s"):
        run = _run(12.0, "240 s", step)
        every = round(float(step.split()[0]) / 0.025)
        err[step] = float(np.max(np.abs(run.omega[-1] - ref.omega[::every][-1])))
    order = math.log2(err["0.2 s"] / err["0.1 s"])
    assert 3.5 < order < 4.5, err


def test_torque_free_windows_are_the_per_step_rk4_and_conserve_momentum_and_energy():
    s = _scenario("600 s")
    run = _run(60.0, "600 s", "0.1 s", sources=())
    per_step = simulate(s, sources=[])
    assert np.max(np.abs(run.q - per_step.q)) < 1e-13  # the same RK4: no torque, nothing held
    inertia = s.spacecraft.inertia
    h = np.array([quat.rotate(q, inertia @ w) for q, w in zip(run.q, run.omega, strict=True)])
    e = np.array([0.5 * w @ inertia @ w for w in run.omega])
    assert np.max(np.abs(h - h[0])) < 3e-11 * np.linalg.norm(h[0])  # RK4 at 0.1 s: 1.0e-11
    assert np.max(np.abs(e - e[0])) < 3e-11 * e[0]


def test_a_window_that_cannot_converge_says_so():
    """A torque that flips with the state (bang-bang on the spin phase) has no fixed point the
    corrector can reach in a long window: a clear error, not a silently wrong state."""
    plant = WindowedPlant(np.diag([1.0, 2.0, 1.0]), [1, 0, 0, 0], [0.0, 3.0, 0.0], 100_000_000, 100,
                          tolerance=1e-14, max_passes=4)

    def flip(_grid, states):
        x_body_x_eci = 1.0 - 2.0 * (states[:, 2] ** 2 + states[:, 3] ** 2)
        return np.outer(np.sign(x_body_x_eci - 0.3) * 0.5, [1.0, 0.0, 0.0])

    with pytest.raises(RuntimeError, match="did not converge in 4 passes"):
        plant.window(flip)
