"""Small-angle stability of the Table 2 craft (seed 002): hand linearisation vs numerical Jacobian."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from spacecraft_sim.agena import AgenaPlant, table2_typical
from spacecraft_sim.agena.linear import hand_matrix, matched_eigenvalues, numerical_jacobian


def plant_300(scale_h: float = 1.0) -> AgenaPlant:
    c = table2_typical(300)
    c = c.with_(orbit=replace(c.orbit, e=0.0), cmgs=tuple(replace(g, h=g.h * scale_h) for g in c.cmgs))
    return AgenaPlant(c)


def test_hand_and_numerical_eigenvalues_agree_and_are_damped():
    hand, num = matched_eigenvalues(plant_300())
    assert np.abs(hand - num).max() <= 5e-3 * np.abs(hand).min()  # within 0.5 % of the smallest mode
    assert np.all(np.abs(hand - num) <= 1e-8 * np.abs(hand))  # achieved: ~1e-11
    assert np.all(hand.real < 0) and np.all(num.real < 0)  # every mode damped


def test_without_cmg_momentum_the_classical_librations_remain():
    """h -> 0: the pitch frequency is w0 sqrt(3 (Ix - Iz) / Iy) and roll-yaw obey
    s^4 + s^2 w0^2 (1 + 3 k1 + k1 k3) + 4 k1 k3 w0^4 = 0 (k1 = (Iy - Iz)/Ix, k3 = (Iy - Ix)/Iz)."""
    plant = plant_300(1e-9)
    ix, iy, iz = np.diag(plant.inertia)
    w0 = plant.omega0
    lam = np.linalg.eigvals(numerical_jacobian(plant))
    freqs = np.sort(np.abs(lam.imag[lam.imag > 1e-9 * w0]))
    k1, k3 = (iy - iz) / ix, (iy - ix) / iz
    b, c = 1 + 3 * k1 + k1 * k3, 4 * k1 * k3
    roll_yaw = np.sqrt([(b - np.sqrt(b * b - 4 * c)) / 2, (b + np.sqrt(b * b - 4 * c)) / 2]) * w0
    pitch = w0 * np.sqrt(3 * (ix - iz) / iy)
    assert freqs == pytest.approx(np.sort(np.r_[roll_yaw, pitch]), rel=1e-6)
    assert np.abs(hand_matrix(plant) - numerical_jacobian(plant)).max() < 1e-9 * np.abs(hand_matrix(plant)).max()
