"""Sensors of the Agena identification: horizon-sensor roll and pitch, CMG gimbal pick-offs and an
optional sun-sensor yaw, each sampled at its own interval with white Gaussian noise.

Roll and pitch are those of :mod:`spacecraft_sim.sensors.horizon` (3-2-1 angles of the body from
the orbit frame, read from the nadir direction in body axes by
:func:`~spacecraft_sim.sensors.horizon.roll_pitch_from_nadir`; the Earth's disk carries no yaw).
Yaw is the third 3-2-1 angle, read only at discrete times (a sun sensor sees yaw only when the sun
is up and in its field; the paper uses it "at discrete times throughout the orbit").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .plant import AgenaPlant, body_from_orbit

Array = NDArray[np.float64]


def horizon_roll_pitch(x: ArrayLike) -> Array:
    """Ideal ``(roll, pitch)`` (rad) of states ``x`` (..., n): the nadir ``n = A (0, 0, 1)`` in body
    axes read as a horizon sensor does, ``roll = atan2(n_y, n_z)``, ``pitch = atan2(-n_x, |n_yz|)``
    -- :func:`~spacecraft_sim.sensors.horizon.roll_pitch_from_nadir` over leading axes."""
    a = body_from_orbit(np.asarray(x, dtype=float)[..., 0:4])
    n = a[..., :, 2]
    return np.stack([np.arctan2(n[..., 1], n[..., 2]), np.arctan2(-n[..., 0], np.hypot(n[..., 1], n[..., 2]))], -1)


def gimbal_pickoffs(x: ArrayLike) -> Array:
    """Ideal gimbal angles ``sigma_i`` (rad) of states ``x``."""
    return np.asarray(x, dtype=float)[..., 7:]


def sun_sensor_yaw(x: ArrayLike) -> Array:
    """Ideal yaw (rad), the third 3-2-1 angle of the body from the orbit frame."""
    return AgenaPlant.angles(x)[..., 2]


@dataclass(frozen=True)
class SensorSpec:
    """Noise (1 sigma, rad) and sample interval (s) of one instrument."""

    noise_std: float = np.deg2rad(0.05)
    interval: float = 30.0


@dataclass(frozen=True)
class Telemetry:
    """One orbit (or more) of sampled data: ``t`` (s), ``roll``, ``pitch`` (rad), ``sigma`` (N, n)
    (rad), and the sun-sensor yaw at ``t_yaw`` (may be empty)."""

    t: Array
    roll: Array
    pitch: Array
    sigma: Array
    t_yaw: Array
    yaw: Array

    def channels(self) -> Array:
        """``(N, 2 + n)``: roll, pitch, sigma_1..n (the paper's data vector y, Eq. 17)."""
        return np.column_stack([self.roll, self.pitch, self.sigma])


def sample(t: ArrayLike, x: ArrayLike, rng: np.random.Generator | None, horizon: SensorSpec = SensorSpec(),
           gimbal: SensorSpec = SensorSpec(), yaw: SensorSpec | None = None) -> Telemetry:
    """Sample a simulated history ``(t, x)`` (times must include the sample instants: multiples of
    each interval from ``t[0]``) into :class:`Telemetry`; ``rng=None`` gives noise-free data.
    Horizon sensor and gimbal pick-offs share the horizon interval (one telemetry frame)."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)

    def pick(interval: float) -> Array:
        k = np.round((t - t[0]) / interval, 9)
        return np.flatnonzero(np.isclose(k, np.round(k), rtol=0.0, atol=1e-6))

    def noise(spec: SensorSpec, shape: tuple[int, ...]) -> Array:
        if rng is None:
            return np.zeros(shape)
        return rng.normal(0.0, spec.noise_std, shape)

    i = pick(horizon.interval)
    rp = horizon_roll_pitch(x[i]) + noise(horizon, (len(i), 2))
    sig = gimbal_pickoffs(x[i]) + noise(gimbal, (len(i), x.shape[-1] - 7))
    if yaw is None:
        ty, yv = np.zeros(0), np.zeros(0)
    else:
        j = pick(yaw.interval)
        ty, yv = t[j], sun_sensor_yaw(x[j]) + noise(yaw, (len(j),))
    return Telemetry(t[i], rp[:, 0], rp[:, 1], sig, ty, yv)
