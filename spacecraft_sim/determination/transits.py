"""Star- and sun-mapper transits of a truth trajectory (seed 000: "a passive scanned star mapper and a
sun mapper ... determine transit times of a celestial body").

The transits come from the sensor models themselves (:class:`~spacecraft_sim.sensors.StarMapper`,
:class:`~spacecraft_sim.sensors.SunMapper`: slit geometry, magnitude limit, timing noise, Earth
occultation of stars), fed with successive samples of the truth trajectory on its integration grid
(0.1 s for ARRS; the slerp between samples then errs by ``~ h^2 |d(omega_eci)/dt| / 8``, 0.3 arcsec
for the ARRS coning -- see ``docs/attitude_determination.md``).  The estimator sees an
:class:`Observation` (time, which mapper, slit, magnitude); the catalogue star that caused a star
transit is kept apart, in :attr:`TransitSet.true_ids`, only to score the identification.

:class:`MapperConfig` holds the mappers' settings (the paper gives none of them: the defaults are
ASSUMED, chosen so that one transit is a few arcsec at 3 rpm and the 14 arcsec budget is met with
margin -- listed in ``docs/attitude_determination.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..constants import AU
from ..environment import HalfStepEnvironment, environment_model
from ..scenario import Scenario
from ..sensors import StarMapper, SunMapper
from ..sensors.registry import sensor_rng
from ..sensors.star_mapper import DEFAULT_HALF_LENGTH, DEFAULT_SLIT_TILTS
from ..sensors.sun_sensor import DEFAULT_HALF_LENGTH as SUN_HALF_LENGTH
from ..sensors.sun_sensor import DEFAULT_TILT
from ..simulate import Trajectory

Array = NDArray[np.float64]

STAR, SUN = "star", "sun"


@dataclass(frozen=True)
class MapperConfig:
    """The two mappers' settings (SI).  Defaults ASSUMED (module doc)."""

    star_slit_tilts: tuple[float, ...] = DEFAULT_SLIT_TILTS
    star_half_length: float = DEFAULT_HALF_LENGTH
    limiting_magnitude: float = 3.5
    star_timing_noise: float = 100e-6  # s, 1 sigma: 6.5 arcsec of spin phase at 3 rpm
    magnitude_noise: float = 0.1  # mag, 1 sigma
    sun_tilt: float = DEFAULT_TILT
    sun_half_length: float = SUN_HALF_LENGTH
    sun_timing_noise: float = 1e-3  # s, 1 sigma: 65 arcsec (the Sun's 32 arcmin disk, centroided)
    earth_margin: float = math.radians(1.0)

    def star_mapper(self, rng: np.random.Generator) -> StarMapper:
        return StarMapper(rng=rng, slit_tilts=self.star_slit_tilts, half_length=self.star_half_length,
                          limiting_magnitude=self.limiting_magnitude, timing_noise_std=self.star_timing_noise,
                          magnitude_noise_std=self.magnitude_noise, earth_margin=self.earth_margin)

    def sun_mapper(self, rng: np.random.Generator) -> SunMapper:
        return SunMapper(rng=rng, tilt=self.sun_tilt, half_length=self.sun_half_length,
                         timing_noise_std=self.sun_timing_noise)


@dataclass(frozen=True)
class Observation:
    """One transit as the estimator receives it: ``time`` (s since the epoch), ``sensor``
    (``"star"`` or ``"sun"``), ``slit_id`` and the measured ``magnitude`` (NaN for the Sun)."""

    time: float
    sensor: str
    slit_id: int
    magnitude: float = float("nan")


@dataclass
class TransitSet:
    """Transits of a run, sorted by time, and the truth kept apart for scoring."""

    observations: list[Observation]
    true_ids: list[int]  # catalogue id of each star transit; 0 for the Sun
    config: MapperConfig = field(default_factory=MapperConfig)

    def __len__(self) -> int:
        return len(self.observations)


def simulate_transits(scenario: Scenario, truth: Trajectory, config: MapperConfig | None = None,
                      seed: int | None = None) -> TransitSet:
    """Both mappers' transits along ``truth`` (a plain-loop run of ``scenario`` on its integration
    grid, :func:`spacecraft_sim.simulate.simulate`): the sensor models' ``measure`` on every
    interval of successive samples, with the environment (position, Sun) of the interval's end, as
    the registry's mapper nodes read it.  Generators seeded by ``seed`` (default the scenario's)
    and the mapper's name."""
    cfg = MapperConfig() if config is None else config
    seed = scenario.seed if seed is None else int(seed)
    stars = cfg.star_mapper(sensor_rng(seed, "star_mapper"))
    sun = cfg.sun_mapper(sensor_rng(seed, "sun_mapper"))
    t, q = truth.t, truth.q
    h_ns = round((t[1] - t[0]) * 1e9)
    env = HalfStepEnvironment(environment_model(scenario), h_ns).take(2 * np.arange(len(t)))
    sun_pos = env.r + AU * env.sun_direction
    rows: list[tuple[Observation, int]] = []
    for i in range(len(t) - 1):
        for s in stars.measure(t[i], q[i], t[i + 1], q[i + 1], sun_pos[i + 1], env.r[i + 1]):
            rows.append((Observation(s.time, STAR, s.slit_id, s.magnitude), s.star_id))
        for s in sun.measure(t[i], q[i], t[i + 1], q[i + 1], sun_pos[i + 1], env.r[i + 1]):
            rows.append((Observation(s.time, SUN, s.slit_id), 0))
    rows.sort(key=lambda r: r[0].time)
    return TransitSet([r[0] for r in rows], [r[1] for r in rows], cfg)
