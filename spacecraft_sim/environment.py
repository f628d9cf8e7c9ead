"""The spacecraft's environment as a function of time only: orbit, field, sun, air.

:class:`EnvironmentModel` evaluates, for an array of times (s since the epoch), the two-body orbit
(:mod:`~spacecraft_sim.orbit`), the geomagnetic field (:mod:`~spacecraft_sim.field`), the sun
direction, shadow and radiation pressure (:mod:`~spacecraft_sim.sun`) and the air density and
flow (:mod:`~spacecraft_sim.atmosphere`).  Nothing depends on the attitude, so a caller (the ROS
environment node) samples whole batches of future steps at once; everything is vectorised and the
slowly varying parts (precession-nutation matrix, sun ephemeris) are evaluated on 600 s knots and
interpolated (errors < 1e-11 rad, see :func:`~spacecraft_sim.frames.eci_to_ecef_matrix` and
:func:`~spacecraft_sim.sun.sun_position_eci`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import atmosphere, sun
from .constants import MU_EARTH, SOLAR_CONSTANT
from .field import dipole_field_ecef, igrf_field_ecef
from .frames import ecef_to_geodetic, eci_to_ecef_matrix
from .orbit import KeplerElements, propagate
from .timescales import Epoch, parse_epoch

Array = NDArray[np.float64]

FIELD_MODELS = ("igrf", "dipole", "centred_dipole", "none")
SHADOW_MODELS = ("cylindrical", "conical", "none")
ATMOSPHERE_MODELS = ("exponential", "none")


@dataclass(frozen=True)
class EnvironmentConfig:
    """What the environment is made of.

    ``epoch``: an :class:`~spacecraft_sim.timescales.Epoch` or anything
    :func:`~spacecraft_sim.timescales.parse_epoch` takes (converted on construction).
    ``field_model``: ``"igrf"`` (IGRF-14, degree 13), ``"dipole"`` (tilted IGRF dipole),
    ``"centred_dipole"`` (axial, g10 only) or ``"none"``.  ``shadow``: ``"cylindrical"``,
    ``"conical"`` or ``"none"``.  ``atmosphere``: ``"exponential"`` (Vallado Table 8-4 at the
    WGS-84 geodetic height) or ``"none"``.  ``j2``: secular J2 drift of the orbit's angles
    (off by default: seed 000 flies a two-body orbit).
    """

    epoch: Epoch | str
    elements: KeplerElements
    mu: float = MU_EARTH
    field_model: str = "igrf"
    shadow: str = "cylindrical"
    atmosphere: str = "exponential"
    corotating_atmosphere: bool = True
    solar_constant: float = SOLAR_CONSTANT
    solar_pressure_override: float | None = None
    """A fixed solar radiation pressure (Pa) in sunlight instead of ``E0/c (AU/d)^2`` (seed 000
    uses 1e-7 lb/ft^2); still scaled by the illuminated fraction."""
    j2: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "epoch", parse_epoch(self.epoch))
        for name, allowed in (
            ("field_model", FIELD_MODELS),
            ("shadow", SHADOW_MODELS),
            ("atmosphere", ATMOSPHERE_MODELS),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")


@dataclass
class EnvironmentSample:
    """Environment at ``N`` times (arrays; after :meth:`at`, one time with scalars and (3,) vectors).

    All vectors in eci, SI: ``r`` m, ``v`` m/s, ``b_eci`` T, ``sun_direction`` unit
    spacecraft -> sun, ``solar_pressure`` Pa (shadow included), ``illumination`` illuminated
    fraction (0..1), ``density`` kg/m^3, ``altitude`` m (WGS-84 geodetic height), ``air_velocity``
    m/s (air relative to the spacecraft), ``dynamic_pressure = 0.5 rho |air_velocity|^2`` Pa.
    """

    t: Array
    r: Array
    v: Array
    b_eci: Array
    sun_direction: Array
    solar_pressure: Array
    density: Array
    air_velocity: Array
    dynamic_pressure: Array
    illumination: Array = field(default=None)  # type: ignore[assignment]
    altitude: Array = field(default=None)  # type: ignore[assignment]

    def __len__(self) -> int:
        return int(np.size(self.t))

    def at(self, i: int) -> EnvironmentSample:
        """The sample at index ``i``: floats and (3,) arrays (views into this batch)."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                out[f.name] = None
                continue
            item = value[i]
            out[f.name] = float(item) if np.ndim(item) == 0 else item
        return EnvironmentSample(**out)


class EnvironmentModel:
    """Vectorised environment of one orbit: ``sample(t)`` for an array of times."""

    def __init__(self, config: EnvironmentConfig) -> None:
        self.config = config

    @property
    def epoch(self) -> Epoch:
        return self.config.epoch

    def sample(self, t: ArrayLike) -> EnvironmentSample:
        """Environment at the times ``t`` (s since the epoch; scalar or (N,)), as (N,)-arrays."""
        cfg = self.config
        tt = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        n = tt.size
        r, v = propagate(cfg.elements, tt, cfg.mu, j2=cfg.j2)
        m = eci_to_ecef_matrix(cfg.epoch, tt, exact=False)  # (N, 3, 3), v_ecef = m @ v_eci
        r_ecef = np.einsum("nij,nj->ni", m, r)

        if cfg.field_model == "igrf":
            b_ecef = igrf_field_ecef(r_ecef, tt, cfg.epoch)
        elif cfg.field_model == "dipole":
            b_ecef = dipole_field_ecef(r_ecef, tt, cfg.epoch, "tilted")
        elif cfg.field_model == "centred_dipole":
            b_ecef = dipole_field_ecef(r_ecef, tt, cfg.epoch, "centred")
        else:
            b_ecef = np.zeros((n, 3))
        b_eci = np.einsum("nji,nj->ni", m, b_ecef)

        r_sun = sun.sun_position_eci(tt, cfg.epoch, interpolate=True)
        sun_dir = sun.sun_direction(r, r_sun)
        lit = np.asarray(sun.illumination(r, r_sun, cfg.shadow), dtype=float).reshape(n)
        if cfg.solar_pressure_override is not None:
            p_sun = cfg.solar_pressure_override * lit
        else:
            p_sun = np.asarray(sun.solar_pressure(r, r_sun, cfg.solar_constant, "none"), dtype=float) * lit

        _lat, _lon, height = ecef_to_geodetic(r_ecef)
        height = np.asarray(height, dtype=float).reshape(n)
        if cfg.atmosphere == "exponential":
            rho = np.asarray(atmosphere.exponential_density(height), dtype=float).reshape(n)
        else:
            rho = np.zeros(n)
        air = atmosphere.corotating_air_velocity(
            r,
            v,
            cfg.corotating_atmosphere,
            spin_axis=m[:, 2, :],  # ecef z (the CIP) in eci
        )
        q = 0.5 * rho * np.sum(air * air, axis=-1)
        return EnvironmentSample(
            t=tt,
            r=r,
            v=v,
            b_eci=b_eci,
            sun_direction=sun_dir,
            solar_pressure=p_sun.reshape(n),
            density=rho,
            air_velocity=air,
            dynamic_pressure=q,
            illumination=lit,
            altitude=height,
        )
