"""Sensors of a scenario, built from their parameters (SI) with a seeded generator each.

``build_sensor(name, params, seed, step)`` returns a :class:`SensorSource` whose ``read(t, q,
omega, env, previous)`` gives the measurement at time ``t`` (``previous`` = ``(t0, q0)`` of the
last sample, for the mappers, which report transits inside ``[t0, t)``).  The ROS sensor nodes and
any plain loop call the same function; each sensor's generator is seeded by the scenario seed and
the sensor's name, so readings do not depend on which other sensors run or on the process layout.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..constants import AU
from .gyro import Gyro
from .horizon import HorizonSensor, SpinnerHorizonSensor
from .magnetometer import Magnetometer
from .mapper_steps import mapper_steps
from .star_mapper import StarMapper
from .sun_sensor import SunMapper, SunSensor


@dataclass(frozen=True)
class Reading:
    """``vector`` (3,) for vector sensors; ``angles`` (2,) for horizon sensors; ``transits`` rows
    ``(time s, slit id, star id (0 for the sun), magnitude)`` for mappers; ``valid``."""

    valid: bool = True
    vector: np.ndarray | None = None
    angles: np.ndarray | None = None
    transits: tuple[tuple[float, int, int, float], ...] = ()


@dataclass(frozen=True)
class SensorSource:
    name: str
    kind: str  # "vector", "angles", "transits"
    needs: tuple[str, ...]
    every: int  # exchange steps between samples
    read: Callable[[float, np.ndarray, np.ndarray, Any, tuple[float, np.ndarray] | None], Reading]
    read_steps: Callable[..., list[tuple[float, int, int, float]]] | None = None
    """Mappers: the transits along samples at every integration step, ``(t, q, r, sun_direction)``
    arrays (:func:`spacecraft_sim.sensors.mapper_steps.mapper_steps`; the windowed exchange)."""


def published_vector(source: SensorSource, reading: Reading) -> tuple[float, float, float] | None:
    """The ``x, y, z`` a vector-like sensor's message carries (``msgs_doc/topics/sensors.md``):
    the vector (zeros when invalid), or for horizon sensors the two angles and 0 (NaN when invalid);
    None for transit sensors (their message is a point cloud)."""
    if source.kind == "transits":
        return None
    if source.kind == "angles":
        a = reading.angles if reading.valid and reading.angles is not None else (float("nan"), float("nan"))
        return (float(a[0]), float(a[1]), 0.0)
    v = reading.vector if reading.valid and reading.vector is not None else (0.0, 0.0, 0.0)
    return (float(v[0]), float(v[1]), float(v[2]))


def sensor_rng(seed: int, name: str) -> np.random.Generator:
    return np.random.default_rng([int(seed), zlib.crc32(name.encode())])


def steps_between_samples(rate_hz: float, step_s: float) -> int:
    every = 1.0 / (rate_hz * step_s)
    n = round(every)
    if n < 1 or abs(every - n) > 1e-9 * every:
        raise ValueError(f"rate {rate_hz:g} Hz is not a whole fraction of the {1 / step_s:g} Hz exchange rate")
    return n


def _sun_position(env: Any) -> np.ndarray:
    return np.asarray(env.r) + AU * np.asarray(env.sun_direction)


def build_sensor(name: str, params: dict[str, Any], seed: int, step_s: float) -> SensorSource:
    rng = sensor_rng(seed, name)
    p = dict(params)
    rate = float(p.pop("rate"))
    every = steps_between_samples(rate, step_s)
    if name == "magnetometer":
        s = Magnetometer(rng=rng, rate_hz=rate, noise_std=p.get("noise_std", 0.0), bias=p.get("bias", 0.0))

        def read(t, q, omega, env, prev):  # type: ignore[no-untyped-def]
            return Reading(vector=np.asarray(s.measure(q, env.b_eci)))

        return SensorSource(name, "vector", ("b_eci",), every, read)
    if name in ("horizon", "spinner_horizon"):
        cls = HorizonSensor if name == "horizon" else SpinnerHorizonSensor
        extra = {"mount_angle": p["mount_angle"]} if "mount_angle" in p else {}
        h = cls(rng=rng, rate_hz=rate, noise_std=p.get("noise_std", 0.0), bias=p.get("bias", 0.0), **extra)

        def read(t, q, omega, env, prev):  # type: ignore[no-untyped-def]
            r = h.measure(q, env.r, env.v)
            second = r.pitch if name == "horizon" else r.nadir_angle
            return Reading(valid=bool(r.valid), angles=np.array([r.roll, second]))

        return SensorSource(name, "angles", ("r", "v"), every, read)
    if name == "sun_sensor":
        ss = SunSensor(rng=rng, rate_hz=rate, noise_std=p.get("noise_std", 0.0))

        def read(t, q, omega, env, prev):  # type: ignore[no-untyped-def]
            r = ss.measure(q, _sun_position(env), env.r)
            return Reading(valid=bool(r.valid), vector=np.asarray(r.vector))

        return SensorSource(name, "vector", ("r", "sun_direction"), every, read)
    if name == "sun_mapper":
        sm = SunMapper(rng=rng, rate_hz=rate, timing_noise_std=p.get("timing_noise_std", 0.0),
                       **{k: p[k] for k in ("tilt", "half_length") if k in p})

        def read(t, q, omega, env, prev):  # type: ignore[no-untyped-def]
            if prev is None:
                return Reading()
            hits = sm.measure(prev[0], prev[1], t, q, _sun_position(env), env.r)
            return Reading(transits=tuple((float(h.time), int(h.slit_id), 0, -26.74) for h in hits))

        return SensorSource(name, "transits", ("r", "sun_direction"), every, read,
                            lambda t, q, r, sun: mapper_steps(sm, t, q, r, sun))
    if name == "star_mapper":
        extra = {k: p[k] for k in ("slit_tilts", "half_length", "magnitude_noise_std", "earth_margin") if k in p}
        st = StarMapper(rng=rng, rate_hz=rate, timing_noise_std=p.get("timing_noise_std", 0.0),
                        limiting_magnitude=p.get("limiting_magnitude", 3.5), **extra)

        def read(t, q, omega, env, prev):  # type: ignore[no-untyped-def]
            if prev is None:
                return Reading()
            hits = st.measure(prev[0], prev[1], t, q, _sun_position(env), env.r)
            return Reading(transits=tuple((float(h.time), int(h.slit_id), int(h.star_id), float(h.magnitude))
                                          for h in hits))

        return SensorSource(name, "transits", ("r", "sun_direction"), every, read,
                            lambda t, q, r, sun: mapper_steps(st, t, q, r, sun))
    if name == "gyro":
        g = Gyro(rng=rng, rate_hz=rate, noise_std=p.get("noise_std", 0.0))

        def read(t, q, omega, env, prev):  # type: ignore[no-untyped-def]
            return Reading(vector=g.measure(omega))

        return SensorSource(name, "vector", (), every, read)
    raise ValueError(f"unknown sensor {name!r}")


def sensor_params(name: str, scenario: Any) -> dict[str, Any]:
    """The SI parameters of sensor ``name`` in a loaded scenario (what its node is given)."""
    from ..schema import node_params

    return node_params(scenario.sensors[name])
