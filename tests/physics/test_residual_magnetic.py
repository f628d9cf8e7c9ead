"""Residual magnetic moment torque, seed 000 Eq. (1) and Table 1."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from spacecraft_sim.constants import FT_LBF, GAUSS
from spacecraft_sim.torques.residual_magnetic import (
    TABLE1_DARK_FRACTION,
    residual_magnetic_torque,
    residual_moment,
    table1_dark_delta,
)

# Seed 000's simulation moment, 5.170856e-6 ft lb / G per axis, in A m^2.
PAPER_MOMENT = 5.170856e-6 * FT_LBF / GAUSS
B_LEO = 3.0e-5  # T, a typical 500 km field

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


def test_sunlit_dark_blend():
    sunlit = np.full(3, PAPER_MOMENT)
    delta = table1_dark_delta(sunlit)
    np.testing.assert_array_equal(delta, [TABLE1_DARK_FRACTION * PAPER_MOMENT, 0.0, 0.0])
    assert TABLE1_DARK_FRACTION == 0.05
    np.testing.assert_array_equal(residual_moment(sunlit, delta, 1.0), sunlit)
    np.testing.assert_allclose(
        residual_moment(sunlit, delta, 0.0), [1.05 * PAPER_MOMENT, PAPER_MOMENT, PAPER_MOMENT]
    )
    np.testing.assert_allclose(residual_moment(sunlit, delta, 0.25), sunlit + 0.75 * delta, rtol=1e-15)
    # Vectorized over the fraction (a pass through the penumbra).
    fractions = np.linspace(0.0, 1.0, 11)
    moments = residual_moment(sunlit, delta, fractions)
    assert moments.shape == (11, 3)
    np.testing.assert_allclose(moments[:, 0], PAPER_MOMENT * (1.05 - 0.05 * fractions), rtol=1e-15)
    np.testing.assert_array_equal(moments[:, 1:], PAPER_MOMENT)


@pytest.mark.parametrize("bad", [-0.01, 1.01, np.nan])
def test_fraction_outside_unit_interval_is_rejected(bad):
    with pytest.raises(ValueError):
        residual_moment(np.ones(3), np.ones(3), bad)
