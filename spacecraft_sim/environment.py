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

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import atmosphere, contract, sun
from .constants import MU_EARTH, SOLAR_CONSTANT
from .field import dipole_field_ecef, igrf_field_ecef
from .frames import ecef_to_geodetic, eci_to_ecef_matrix
from .orbit import KeplerElements, propagate
from .timescales import Epoch, parse_epoch

Array = NDArray[np.float64]

FIELD_MODELS = ("igrf", "dipole", "centred_dipole", "simplified_eq1", "none")
SHADOW_MODELS = ("cylindrical", "conical", "none")
ATMOSPHERE_MODELS = ("exponential", "none")


@dataclass(frozen=True)
class EnvironmentConfig:
    """What the environment is made of.

    ``epoch``: an :class:`~spacecraft_sim.timescales.Epoch` or anything
    :func:`~spacecraft_sim.timescales.parse_epoch` takes (converted on construction).
    ``field_model``: ``"igrf"`` (IGRF-14, degree 13), ``"dipole"`` (tilted IGRF dipole),
    ``"centred_dipole"`` (axial, g10 only), ``"simplified_eq1"`` (seed 001's Eq. (1) in the orbit
    frame of a circular orbit: :func:`~spacecraft_sim.electromagnet.simplified_field_eci`) or
    ``"none"``.  ``shadow``: ``"cylindrical"``, ``"conical"`` or ``"none"``.  ``atmosphere``:
    ``"exponential"`` (Vallado Table 8-4 at the WGS-84 geodetic height) or ``"none"``.  ``j2``:
    secular J2 drift of the orbit's angles (off by default: seed 000 flies a two-body orbit).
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
    field_step: float = 1.0
    """Spacing (s) of the knots on which the field is synthesised and interpolated (4-point
    Lagrange, knots at whole multiples of it, so a time's value does not depend on the batch it is
    asked in); 0 synthesises it at every time.  At 1 s the interpolation error is below 1e-12 of
    |B| on a low orbit (tested) and IGRF's cost drops from ~30 us a time to ~1.5 us."""

    @classmethod
    def from_parameters(cls, params: Mapping[str, Any]) -> EnvironmentConfig:
        """The configuration of the environment parameters
        (:func:`spacecraft_sim.contract.environment_parameters`, or the environment node's ROS
        parameters): the one way from a scenario to its environment, so the node and the plain loop
        build the same model."""
        override = float(params["solar_pressure_override"])
        return cls(
            epoch=parse_epoch(params["epoch"]),
            elements=KeplerElements(
                a=float(params["semi_major_axis"]),
                e=float(params["eccentricity"]),
                i=float(params["inclination"]),
                raan=float(params["raan"]),
                argp=float(params["argument_of_perigee"]),
                nu0=float(params["true_anomaly"]),
            ),
            mu=float(params["gravitational_parameter"]),
            field_model=str(params["magnetic_field"]),
            shadow=str(params["shadow"]),
            atmosphere=str(params["atmosphere"]),
            corotating_atmosphere=bool(params["corotating_atmosphere"]),
            solar_constant=float(params["solar_constant"]),
            solar_pressure_override=None if override < 0 else override,
        )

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

    def _field_exact(self, tt: Array, r_ecef: Array, m: Array) -> Array:
        cfg = self.config
        if cfg.field_model == "igrf":
            b_ecef = igrf_field_ecef(r_ecef, tt, cfg.epoch)
        else:
            b_ecef = dipole_field_ecef(r_ecef, tt, cfg.epoch, "tilted" if cfg.field_model == "dipole" else "centred")
        return np.einsum("nji,nj->ni", m, b_ecef)

    KNOT_BLOCK = 2048

    def _knots(self, block: int) -> Array:
        """The field (eci) at the knots ``block * KNOT_BLOCK + (0 .. KNOT_BLOCK + 2) - 1``, cached."""
        cache: dict[int, Array] = self.__dict__.setdefault("_knot_cache", {})
        if block not in cache:
            if len(cache) > 4:
                cache.pop(min(cache))
            cfg = self.config
            tk = (block * self.KNOT_BLOCK - 1 + np.arange(self.KNOT_BLOCK + 3)) * cfg.field_step
            r, _v = propagate(cfg.elements, tk, cfg.mu, j2=cfg.j2)
            m = eci_to_ecef_matrix(cfg.epoch, tk, exact=False)
            cache[block] = self._field_exact(tk, np.einsum("nij,nj->ni", m, r), m)
        return cache[block]

    def _field_interpolated(self, tt: Array) -> Array:
        u_all = tt / self.config.field_step
        i = np.floor(u_all).astype(np.int64)
        u = u_all - i
        w = np.stack((-u * (u - 1.0) * (u - 2.0) / 6.0, (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0,
                      -(u + 1.0) * u * (u - 2.0) / 2.0, (u + 1.0) * u * (u - 1.0) / 6.0), axis=-1)
        out = np.empty((tt.size, 3))
        blocks = i // self.KNOT_BLOCK
        for b in np.unique(blocks):
            sel = np.nonzero(blocks == b)[0]
            kn = self._knots(int(b))
            j = i[sel] - b * self.KNOT_BLOCK  # knot j sits at row j + 1 of the block
            out[sel] = np.einsum("nk,nkc->nc", w[sel], np.stack([kn[j + o] for o in range(4)], axis=1))
        return out

    def sample(self, t: ArrayLike) -> EnvironmentSample:
        """Environment at the times ``t`` (s since the epoch; scalar or (N,)), as (N,)-arrays."""
        cfg = self.config
        tt = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        n = tt.size
        r, v = propagate(cfg.elements, tt, cfg.mu, j2=cfg.j2)
        m = eci_to_ecef_matrix(cfg.epoch, tt, exact=False)  # (N, 3, 3), v_ecef = m @ v_eci
        r_ecef = np.einsum("nij,nj->ni", m, r)

        if cfg.field_model == "none":
            b_eci = np.zeros((n, 3))
        elif cfg.field_model == "simplified_eq1":  # seed 001's Eq. (1), a circular orbit's frame
            from .electromagnet import OrbitFrame, simplified_field_eci

            phi = OrbitFrame.from_elements(cfg.elements, cfg.mu).angle(tt)
            b_eci = simplified_field_eci(r, v, phi, cfg.elements.i)
        elif cfg.field_step > 0.0:
            b_eci = self._field_interpolated(tt)
        else:
            b_eci = self._field_exact(tt, r_ecef, m)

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


ENV_BATCH = contract.ENV_BATCH
"""Exchange steps per environment batch (defined in :mod:`spacecraft_sim.contract`)."""


def environment_model(scenario: Any) -> EnvironmentModel:
    """The environment of a loaded :class:`~spacecraft_sim.scenario.Scenario`, built as the environment
    node builds it (from :func:`spacecraft_sim.contract.environment_parameters`)."""
    return EnvironmentModel(EnvironmentConfig.from_parameters(contract.environment_parameters(scenario)))


class EnvironmentBatches:
    """The environment on the grid ``k * step_ns``, sampled in batches of ``batch`` grid points that
    start at multiples of ``batch`` -- whoever asks (the environment node, the plain loop, the
    closed-loop harness) gets the same values to the bit, whatever order it asks in and however a
    run is cut into windows."""

    KEPT = 3
    """Batches kept (the current one, and those a window may straddle)."""

    def __init__(self, model: EnvironmentModel, step_ns: int, batch: int = ENV_BATCH) -> None:
        if int(step_ns) <= 0 or int(batch) < 1:
            raise ValueError("step_ns must be > 0 and batch >= 1")
        self.model = model
        self.step_ns = int(step_ns)
        self.batch = int(batch)
        self._batches: dict[int, EnvironmentSample] = {}

    def _get(self, b: int) -> EnvironmentSample:
        if b not in self._batches:
            if len(self._batches) >= self.KEPT:
                self._batches.pop(min(self._batches))
            times_ns = (b * self.batch + np.arange(self.batch, dtype=np.int64)) * self.step_ns
            self._batches[b] = self.model.sample(times_ns.astype(float) * 1e-9)
        return self._batches[b]

    def at(self, k: int) -> EnvironmentSample:
        """The environment at grid point ``k`` (one time: floats and (3,) arrays)."""
        b = int(k) // self.batch
        return self._get(b).at(int(k) - b * self.batch)

    def take(self, index: np.ndarray) -> EnvironmentSample:
        """The environment at the grid points ``index`` (non-decreasing), as arrays."""
        index = np.asarray(index, dtype=np.int64)
        batches = index // self.batch
        names = [f.name for f in fields(EnvironmentSample)]
        parts: dict[str, list[np.ndarray]] = {f: [] for f in names}
        for b in np.unique(batches):
            s = self._get(int(b))
            sel = index[batches == b] - b * self.batch
            for f in names:
                parts[f].append(getattr(s, f)[sel])
        return EnvironmentSample(**{f: np.concatenate(v) for f, v in parts.items()})


class HalfStepEnvironment(EnvironmentBatches):
    """The environment on the half-step grid ``j * h / 2`` of an integration step ``h`` (the RK4
    stage times of the windowed exchange), in batches of ``block`` grid points."""

    def __init__(self, model: EnvironmentModel, h_ns: int, block: int = 2 * ENV_BATCH) -> None:
        if int(h_ns) <= 0 or int(h_ns) % 2:
            raise ValueError("h_ns must be a positive even number of ns")
        super().__init__(model, int(h_ns) // 2, block)
