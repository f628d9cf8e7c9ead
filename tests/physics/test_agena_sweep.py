"""The tools of the compensation sweep (spacecraft_sim.agena.sweep), on synthetic responses whose
answers are known in closed form; the sweep's physics runs are the docs' (docs/agena_compensation.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spacecraft_sim.agena import sweep

PERIOD = 6000.0
W = 2 * math.pi / PERIOD


def _responses(base: np.ndarray, unit: np.ndarray, t: np.ndarray) -> sweep.Responses:
    return sweep.Responses(t, PERIOD, base, unit, {})


def _grid(orbits: int = 30, dt: float = 25.0) -> np.ndarray:
    return np.arange(0.0, orbits * PERIOD + 0.5 * dt, dt)


def test_bands_recover_the_amplitudes_of_a_sum_of_orbit_harmonics():
    """A bias, a 1x and a 2x term and a slow drift: each band gives its sinusoid's amplitude."""
    t = _grid()
    r = _responses(np.zeros((len(t), 3)), np.zeros((3, len(t), 3)), t)
    slow = 2 * math.pi / (28 * PERIOD)  # one cycle over the 28-orbit window
    v = 0.3 + 1.0 * np.cos(W * t + 0.4) + 0.25 * np.sin(2 * W * t) + 0.1 * np.sin(slow * (t - 2 * PERIOD))
    b = sweep.bands(r, v)
    assert b["1"] == pytest.approx(1.0, rel=1e-9)
    assert b["2"] == pytest.approx(0.25, rel=1e-9)
    assert b["drift"] == pytest.approx(0.1, rel=1e-9)
    assert b["3"] < 1e-12 and b[">=4"] < 1e-12
    amp = sweep.orbit_amplitudes(r, np.cos(W * t + 0.4) + 0.05 * (t / PERIOD))  # a trend is not an oscillation
    assert np.allclose(amp, 1.0, rtol=1e-6)
    assert sweep.bias_drift(r, 0.02 * t / PERIOD) == pytest.approx(0.5 * 0.02 * 27, rel=1e-6)


def test_best_moment_cancels_a_term_the_moments_can_make_and_keeps_what_they_cannot():
    """Pitch = cos + 0.2 sin 2w; the y moment makes a cos, the x moment a sin: the best constant moment
    cancels the 1x term exactly (the half peak-to-peak left is the 2x term's 0.2), the quadratic
    criterion gives the same moment, and a per-orbit bias step the moments cannot touch is not cut."""
    t = _grid()
    n = len(t)
    base = np.zeros((n, 3))
    base[:, 1] = np.cos(W * t) + 0.2 * np.sin(2 * W * t)
    base[:, 0] = 0.1 * np.sin(W * t)  # roll: unaffected by the moments
    base[:, 2] = 0.1 * np.cos(W * t)
    unit = np.zeros((3, n, 3))
    unit[1, :, 1] = -0.5 * sweep.DM * np.cos(W * t)  # 1 A m^2 along y: -0.5 cos
    unit[0, :, 1] = 0.1 * sweep.DM * np.sin(W * t)
    r = _responses(base, unit, t)
    m = sweep.best_moment(r)
    assert m[1] == pytest.approx(2.0, abs=1e-6)
    assert sweep.measure(r, sweep.compensated(r, m))[1] == pytest.approx(0.2, rel=1e-6)
    assert sweep.cut(r, m)[1] == pytest.approx(sweep.measure(r, base)[1] / 0.2, rel=1e-6)
    assert np.allclose(sweep.quadratic_moment(r)[0:2], [0.0, 2.0], atol=1e-9)
    # a constraint that binds: roll may not grow, and now the y moment also drives roll
    unit[1, :, 0] = 0.05 * sweep.DM * np.sin(W * t)
    r2 = _responses(base, unit, t)
    m2 = sweep.best_moment(r2, roll_growth=1.0)
    after = sweep.measure(r2, sweep.compensated(r2, m2))
    assert after[0] <= sweep.measure(r2, base)[0] * (1 + 1e-9)
    assert after[1] > 0.2  # the free optimum is out of reach


def test_per_orbit_half_peak_to_peak_ignores_bias_changes_between_orbits():
    t = _grid()
    k = np.floor(t / PERIOD)
    v = np.stack([np.sin(W * t) + 0.5 * k] * 3, axis=1)
    r = _responses(v, np.zeros((3, len(t), 3)), t)
    assert np.allclose(sweep.measure(r, v, "orbit"), 1.0, rtol=1e-4)
    assert sweep.measure(r, v)[1] > 5.0  # over the window the staircase counts
