"""Magnetic actuator: saturation within the per-axis limit, torque perpendicular to B, latency FIFO."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from spacecraft_sim.torques.magnetic_actuator import MagneticActuator, command_queue, magnetic_torque

# physical magnitudes (no denormals): dipoles up to 1e3 A m^2, fields up to 60 uT
_m = st.floats(-1e3, 1e3, allow_nan=False).filter(lambda x: x == 0.0 or abs(x) > 1e-6)
_b = st.floats(-6e-5, 6e-5, allow_nan=False).filter(lambda x: x == 0.0 or abs(x) > 1e-12)
vec = st.lists(_m, min_size=3, max_size=3).map(np.array)
field = st.lists(_b, min_size=3, max_size=3).map(np.array)


@given(vec, st.sampled_from(["scale", "clip"]))
def test_saturation_keeps_each_axis_within_limit(m, mode):
    lim = np.array([10.0, 5.0, 20.0])
    act = MagneticActuator(lim, mode=mode)
    out = act.saturate(m)
    assert np.all(np.abs(out) <= lim * (1.0 + 1e-12))
    if np.all(np.abs(m) <= lim):
        np.testing.assert_array_equal(out, m)  # inside the limits the command passes unchanged


@given(vec)
def test_scaling_keeps_direction(m):
    out = MagneticActuator(10.0).saturate(m)
    n = np.linalg.norm(m)
    if n > 1e-9:
        assert np.linalg.norm(np.cross(out, m)) <= 1e-9 * n * max(1.0, np.linalg.norm(out))
        assert out @ m >= 0.0


@given(vec)
def test_norm_limit(m):
    out = MagneticActuator(7.0, norm_limit=True).saturate(m)
    assert np.linalg.norm(out) <= 7.0 * (1 + 1e-12)


@given(vec, field)
def test_torque_is_perpendicular_to_field_and_dipole(m, b):
    t = MagneticActuator(10.0).torque(m, b)
    scale = np.linalg.norm(m) * np.linalg.norm(b) + 1e-300
    assert abs(t @ b) <= 1e-12 * scale * np.linalg.norm(b)
    assert abs(t @ m) <= 1e-12 * scale * np.linalg.norm(m)
    np.testing.assert_allclose(t, magnetic_torque(m, b), rtol=0, atol=0)


def test_torque_closed_form():
    # unit dipole along x in a field along y: T = x cross y B = B z
    np.testing.assert_allclose(magnetic_torque([1.0, 0, 0], [0, 3e-5, 0]), [0, 0, 3e-5], atol=0)


@pytest.mark.parametrize("latency", [0, 1, 3])
def test_command_queue_realises_latency_convention(latency):
    fifo = command_queue(latency)
    applied = []
    for k in range(8):
        fifo.append(np.full(3, float(k + 1)))  # command computed from measurements at t_k
        applied.append(fifo.popleft()[0])  # held over [t_k, t_{k+1})
    # command k acts over [t_{k+1+L}, t_{k+2+L}); zeros before
    expected = [0.0] * (latency + 1) + [float(k + 1) for k in range(8 - latency - 1)]
    assert applied == expected


def test_bad_parameters():
    with pytest.raises(ValueError):
        MagneticActuator(0.0)
    with pytest.raises(ValueError):
        MagneticActuator(1.0, latency_steps=-1)
    with pytest.raises(ValueError):
        MagneticActuator([1.0, 2.0, 3.0], norm_limit=True)
    with pytest.raises(ValueError):
        MagneticActuator(1.0).saturate([np.nan, 0, 0])
