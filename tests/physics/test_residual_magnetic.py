"""Residual magnetic moment torque, seed 000 Eq. (1) and Table 1."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import FT_LBF, GAUSS
from spacecraft_sim.scenario import load
from spacecraft_sim.torques import build_source
from spacecraft_sim.torques.residual_magnetic import (
    TABLE1_DARK_FRACTION,
    residual_magnetic_torque,
    residual_moment,
    table1_dark_delta,
)

# Seed 000's simulation moment, 5.170856e-6 ft lb / G per axis, in A m^2.
PAPER_MOMENT = 5.170856e-6 * FT_LBF / GAUSS
B_LEO = 3.0e-5  # T, a typical 500 km field
SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

# Components below 1e-30 are flushed to zero: their squares underflow, which tests nothing.
vec = arrays(np.float64, 3, elements=st.floats(-10.0, 10.0).map(lambda x: x if abs(x) > 1e-30 else 0.0))


def test_unit_factor_of_ft_lb_per_gauss():
    # 1 ft lbf / G = 1.3558 N m / 1e-4 T = 13558 A m^2; the paper's moment is 0.0701 A m^2.
    assert FT_LBF / GAUSS == pytest.approx(13558.18, rel=1e-6)
    assert PAPER_MOMENT == pytest.approx(0.070106, rel=1e-4)


def test_hand_worked_sign_and_magnitude():
    # x cross y = z: a moment along body x in a field along body y twists about +z.
    torque = residual_magnetic_torque([PAPER_MOMENT, 0.0, 0.0], [0.0, B_LEO, 0.0])
    np.testing.assert_allclose(torque, [0.0, 0.0, PAPER_MOMENT * B_LEO], rtol=1e-15, atol=0.0)
    # The paper's all-axes moment in a field along z: T = M (1, -1, 0) B.
    torque = residual_magnetic_torque(np.full(3, PAPER_MOMENT), [0.0, 0.0, B_LEO])
    np.testing.assert_allclose(torque, PAPER_MOMENT * B_LEO * np.array([1.0, -1.0, 0.0]), rtol=1e-15)


@given(vec, vec)
def test_torque_perpendicular_to_moment_and_field(m, b):
    torque = residual_magnetic_torque(m, b)
    scale = np.linalg.norm(m) * np.linalg.norm(b)
    assert abs(torque @ m) <= 1e-12 * scale * np.linalg.norm(m) + 1e-300
    assert abs(torque @ b) <= 1e-12 * scale * np.linalg.norm(b) + 1e-300
    # |M x B|^2 = |M|^2 |B|^2 - (M.B)^2 (Lagrange's identity).
    expected = max(scale**2 - (m @ b) ** 2, 0.0)
    assert torque @ torque == pytest.approx(expected, rel=1e-9, abs=1e-12 * scale**2)


def test_vectorized_over_leading_axis():
    rng = np.random.default_rng(0)
    m, b = rng.normal(size=(50, 3)), rng.normal(size=(50, 3)) * B_LEO
    batch = residual_magnetic_torque(m, b)
    assert batch.shape == (50, 3)
    for i in range(50):
        np.testing.assert_array_equal(batch[i], residual_magnetic_torque(m[i], b[i]))


def test_table1_dark_change_is_five_percent_of_m_x_in_the_shipped_scenarios():
    sunlit = np.full(3, PAPER_MOMENT)
    np.testing.assert_array_equal(table1_dark_delta(sunlit), [0.05 * PAPER_MOMENT, 0.0, 0.0])
    assert TABLE1_DARK_FRACTION == 0.05
    for name in ("arrs.yaml", "arrs_mappers.yaml"):
        p = load(SCENARIOS / name).torques["residual_magnetic"]
        np.testing.assert_allclose(p.moment, sunlit, rtol=1e-12)
        np.testing.assert_allclose(p.dark_change, table1_dark_delta(p.moment), rtol=1e-12)


def test_dark_side_moment_is_a_switch_on_the_solar_pressure():
    """Sunlit (any sunlight, the penumbra included) -> the sunlit moment; zero pressure (umbra) or
    NaN -> sunlit + delta.  A pass through a conical shadow's penumbra: dark only at p = 0."""
    sunlit = np.full(3, PAPER_MOMENT)
    delta = np.array([0.05 * PAPER_MOMENT, 0.0, 0.0])
    dark = [1.05 * PAPER_MOMENT, PAPER_MOMENT, PAPER_MOMENT]
    np.testing.assert_array_equal(residual_moment(sunlit, delta, 4.5e-6), sunlit)
    np.testing.assert_array_equal(residual_moment(sunlit, delta, 1e-15), sunlit)  # a sliver of the disc
    np.testing.assert_allclose(residual_moment(sunlit, delta, 0.0), dark, rtol=1e-15)
    np.testing.assert_allclose(residual_moment(sunlit, delta, np.nan), dark, rtol=1e-15)
    pressures = np.linspace(0.0, 4.5e-6, 11)
    moments = residual_moment(sunlit, delta, pressures)
    assert moments.shape == (11, 3)
    np.testing.assert_allclose(moments[0], dark, rtol=1e-15)
    np.testing.assert_array_equal(moments[1:], np.broadcast_to(sunlit, (10, 3)))


def test_residual_magnetic_source_uses_the_dark_moment_in_the_umbra_only():
    """The torque source (node and plain loop) against ``M x B`` written out, scalar and batch."""
    sunlit = np.array([0.07, -0.02, 0.03])
    delta = np.array([0.0035, 0.0, 0.0])
    src = build_source("residual_magnetic", {"moment": sunlit, "dark_change": delta})
    q = quat.from_axis_angle([1.0, 2.0, 3.0], 0.7)
    b_eci = np.array([1e-5, -2e-5, 3e-5])
    b_body = quat.dcm(q).T @ b_eci

    def cross(m, b):
        return np.array([m[1] * b[2] - m[2] * b[1], m[2] * b[0] - m[0] * b[2], m[0] * b[1] - m[1] * b[0]])

    for p, m in ((4.5e-6, sunlit), (1e-12, sunlit), (0.0, sunlit + delta)):
        env = SimpleNamespace(b_eci=b_eci, solar_pressure=p)
        np.testing.assert_allclose(src.torque(q, np.zeros(3), env), cross(m, b_body), rtol=1e-12, atol=1e-22)
    env = SimpleNamespace(b_eci=np.tile(b_eci, (3, 1)), solar_pressure=np.array([4.5e-6, 1e-12, 0.0]))
    batch = src.batch(np.tile(q, (3, 1)), np.zeros((3, 3)), env)
    want = [cross(sunlit, b_body), cross(sunlit, b_body), cross(sunlit + delta, b_body)]
    np.testing.assert_allclose(batch, want, rtol=1e-12, atol=1e-22)
