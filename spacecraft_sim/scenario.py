"""Scenario files: orbit, epoch, spacecraft, which torques/sensors/controller run, duration, step.

A scenario is YAML written in the papers' own units (converted once, here, to SI).  Loading
validates everything before anything starts: an unknown key, a missing field, a wrong or
unconvertible unit or a non-physical value gets one :class:`ScenarioError` naming the field and
the allowed range.  See ``scenarios/arrs.yaml`` for a commented example.

The text itself is bounded before it is read: a regular file of at most :data:`MAX_BYTES`, UTF-8,
YAML nested at most ``yamlsafe.MAX_DEPTH`` deep with at most ``yamlsafe.MAX_VALUES`` values once
aliases are expanded, no key given twice in one mapping, and unit expressions pint can evaluate
in bounded time (``units.check_expression``).  Whatever the bytes, loading ends in a
:class:`Scenario` or one :class:`ScenarioError`.
"""

from __future__ import annotations

import math
import os
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from . import yamlsafe
from .constants import MU_EARTH, R_EARTH, SOLAR_CONSTANT
from .schema import (
    Arr,
    Choice,
    Flag,
    Int,
    Named,
    Q,
    ScenarioError,
    Section,
    Text,
    default,
    optional,
    required,
)
from .scenario_estimator import ESTIMATOR, check_estimator
from .scenario_limits import check_integrable
from .units import UnitError, quantity, show

ANGLE = dict(unit="rad", display="deg")
# Physical ranges of the quantities without a natural bound (each far beyond any craft the
# papers fly; spacecraft_sim.scenario_limits checks that their combination can be integrated).
ORBIT_ALTITUDE_MAX = 1.0e8  # m: Earth orbits, out past the geostationary ring (3.6e7 m)
SPIN_RATE_MAX = 2 * math.pi * 10.0  # rad/s: 600 rpm
DIPOLE_MAX = 1.0e8  # A m^2: seed 001's electromagnet carries 3.3e6
EDDY_MAX = 1.0e6  # N m s / T^2
INERTIA_RANGE = (1.0e-4, 1.0e10)  # kg m^2, each principal moment


def _check_orbit(path: str, o: dict[str, Any]) -> None:
    given = [k for k in ("altitude", "semi_major_axis", "perigee_altitude") if o[k] is not None]
    if len(given) != 1:
        raise ScenarioError(
            path, "give exactly one of altitude (circular), semi_major_axis, perigee_altitude (+ apogee_altitude)"
        )
    if (o["perigee_altitude"] is None) != (o["apogee_altitude"] is None):
        raise ScenarioError(path + ".apogee_altitude", "perigee_altitude and apogee_altitude go together")
    if o["true_anomaly"] is not None and o["argument_of_latitude"] is not None:
        raise ScenarioError(path, "give true_anomaly or argument_of_latitude, not both")
    if o["perigee_altitude"] is not None:
        rp, ra = R_EARTH + o["perigee_altitude"], R_EARTH + o["apogee_altitude"]
        if ra < rp:
            raise ScenarioError(path + ".apogee_altitude", "must be >= perigee_altitude")
        if o["eccentricity"] not in (None, 0.0) and not math.isclose(o["eccentricity"], (ra - rp) / (ra + rp)):
            raise ScenarioError(path + ".eccentricity", "contradicts perigee_altitude/apogee_altitude")
    if o["altitude"] is not None and o["eccentricity"] not in (None, 0.0):
        raise ScenarioError(path + ".eccentricity", "altitude means a circular orbit; use semi_major_axis")
    if o["semi_major_axis"] is not None:
        e = o["eccentricity"] or 0.0
        if o["semi_major_axis"] * (1.0 - e) <= R_EARTH:
            raise ScenarioError(
                path + ".semi_major_axis",
                f"perigee radius {o['semi_major_axis'] * (1 - e):.0f} m is below Earth's surface "
                f"({R_EARTH:.0f} m)",
            )


ORBIT = Section(
    {
        "altitude": optional(Q("m", lo=0.0, lo_open=True, hi=ORBIT_ALTITUDE_MAX, display="km")),
        "semi_major_axis": optional(Q("m", lo=R_EARTH, lo_open=True, hi=R_EARTH + ORBIT_ALTITUDE_MAX, display="km")),
        "perigee_altitude": optional(Q("m", lo=0.0, lo_open=True, hi=ORBIT_ALTITUDE_MAX, display="km")),
        "apogee_altitude": optional(Q("m", lo=0.0, lo_open=True, hi=ORBIT_ALTITUDE_MAX, display="km")),
        "eccentricity": default(Q("", lo=0.0, hi=1.0, hi_open=True), 0.0),
        "inclination": required(Q(lo=0.0, hi=math.pi, **ANGLE)),
        "raan": default(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE), 0.0),
        "argument_of_perigee": default(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE), 0.0),
        "true_anomaly": optional(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE)),
        "argument_of_latitude": optional(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE)),
        "gravitational_parameter": default(Q("m**3/s**2", lo=1e12, hi=1e16), MU_EARTH),
    },
    check=_check_orbit,
)

ENVIRONMENT = Section(
    {
        "magnetic_field": default(Choice(("igrf", "dipole", "centred_dipole", "simplified_eq1", "none")), "igrf"),
        "shadow": default(Choice(("cylindrical", "conical", "none")), "cylindrical"),
        "atmosphere": default(Choice(("exponential",)), "exponential"),
        "corotating_atmosphere": default(Flag(), True),
        "solar_constant": default(Q("W/m**2", lo=0.0, hi=1e5), SOLAR_CONSTANT),
        "solar_pressure": optional(Q("Pa", lo=0.0, hi=1e-3)),
    }
)


def _check_inertia(path: str, sc: dict[str, Any]) -> None:
    inertia = sc["inertia"]
    if not np.allclose(inertia, inertia.T, rtol=1e-12, atol=0.0):
        raise ScenarioError(path + ".inertia", "must be symmetric")
    principal = np.linalg.eigvalsh(inertia)
    if principal[0] <= 0.0:
        raise ScenarioError(
            path + ".inertia", f"must be positive definite (principal moments {principal.tolist()} kg m^2)"
        )
    if principal[0] < INERTIA_RANGE[0] or principal[-1] > INERTIA_RANGE[1]:
        raise ScenarioError(
            path + ".inertia",
            f"principal moments {principal.tolist()} kg m^2 are out of range (allowed: each within "
            f"{INERTIA_RANGE[0]:g} to {INERTIA_RANGE[1]:g} kg m^2)",
        )
    a, b, c = principal
    if a + b < c * (1.0 - 1e-12):
        raise ScenarioError(
            path + ".inertia",
            f"principal moments {principal.tolist()} kg m^2 break the triangle inequality "
            "(each must be at most the sum of the other two)",
        )


INITIAL = Section(
    {
        "spin_rate": required(Q("rad/s", lo=-SPIN_RATE_MAX, hi=SPIN_RATE_MAX, display="rpm")),
        "tilt_from_orbit_normal": default(Q(lo=0.0, hi=math.pi, **ANGLE), 0.0),
        "tilt_azimuth": default(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE), 0.0),
        "cone_angle": default(Q(lo=0.0, hi=math.pi / 2, hi_open=True, **ANGLE), 0.0),
        "spin_phase": default(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE), 0.0),
    },
    doc="Spin axis body +y: tilted from the orbit normal at the epoch by tilt_from_orbit_normal "
    "toward tilt_azimuth (0 = the radial direction, 90 deg = along-track); the angular momentum "
    "makes cone_angle with the spin axis (nutation).",
)

MISALIGNMENT = Section(
    {
        "sine": required(Q("", lo=0.0, hi=1.0)),
        "angular_momentum": default(Choice(("zero_relative_to_orbit", "zero_inertial")), "zero_relative_to_orbit"),
    },
    doc="seed 001's electromagnet (instead of initial): the dipole (torques.residual_magnetic's "
    "moment, along body +y or -y) at asin(sine) from the local field, tilted about the along-track "
    "axis, with zero angular momentum relative to the orbit frame (the body turns with it) or in "
    "inertial space (spacecraft_sim.electromagnet.initial_state); needs a circular orbit",
)


class Surfaces:
    """``arrs`` (the built-in ARRS geometry of seed 000, Fig. 1) or a surface model mapping
    (``spacecraft_sim.surfaces.FROM_DICT_LAYOUT``) whose lengths and angles may carry units."""

    def parse(self, path: str, value: object) -> dict[str, Any]:
        from .surfaces import SurfaceModel, SurfaceModelError

        if value == "arrs":
            return {"builtin": "arrs"}
        if isinstance(value, dict) and value.get("builtin") == "arrs":
            # the built-in ARRS with its open parameters: {builtin: arrs, panel_cant: 0.2 deg,
            # drag_coefficient: 2} (spacecraft_sim.surfaces.arrs_surface_model)
            from .surfaces import arrs_surface_model

            unknown = sorted(set(value) - {"builtin", "panel_cant", "drag_coefficient"})
            if unknown:
                raise ScenarioError(f"{path}.{unknown[0]}", "unknown field of the built-in arrs "
                                    "(panel_cant, drag_coefficient)")
            d = _si_tree(value, path)
            try:
                arrs_surface_model(**{k: float(v) for k, v in d.items() if k != "builtin"})
            except (SurfaceModelError, TypeError, ValueError) as exc:
                raise ScenarioError(path, str(exc)) from None
            return d
        try:
            d = _si_tree(value, path)
            SurfaceModel.from_dict(d)  # validate now: one error naming the field
        except SurfaceModelError as exc:
            raise ScenarioError(path, str(exc)) from None
        return d


def _si_tree(value: Any, path: str, depth: int = 0) -> Any:
    """Numbers and unit strings of a nested mapping to SI (lengths m, angles rad)."""
    if depth > yamlsafe.MAX_DEPTH:
        raise ScenarioError(path, f"nested more than {yamlsafe.MAX_DEPTH} levels deep")
    if isinstance(value, dict):
        return {k: _si_tree(v, f"{path}.{k}", depth + 1) for k, v in value.items()}
    if isinstance(value, list):
        return [_si_tree(v, f"{path}[{i}]", depth + 1) for i, v in enumerate(value)]
    if isinstance(value, str) and value and (value[0].isdigit() or value[0] in "+-."):
        try:
            q = quantity(value)
            dims = dict(q.dimensionality)
            if dims not in ({}, {"[length]": 1}):
                raise ScenarioError(path, f"{show(value)} is neither a length nor an angle (surface sizes take "
                                    "a length unit, e.g. '0.8 m' or '2.6 ft'; angles 'deg' or 'rad')")
            return float(q.to_base_units().magnitude)
        except ScenarioError:
            raise
        except UnitError as exc:
            raise ScenarioError(path, str(exc)) from None
        except OverflowError:
            raise ScenarioError(path, f"{show(value)} is too large to be a number") from None
        except Exception:
            raise ScenarioError(path, f"cannot read {show(value)} as a quantity") from None
    return value


SPACECRAFT = Section(
    {
        "inertia": required(Arr("kg*m**2", (3, 3))),
        "initial": optional(INITIAL),  # one of initial (a spinner) and initial_misalignment
        "initial_misalignment": optional(MISALIGNMENT),
        "surfaces": optional(Surfaces()),
    },
    check=_check_inertia,
)

TORQUES = Named(
    {
        "residual_magnetic": Section(
            {
                "moment": required(Arr("A*m**2", (3,), limit=DIPOLE_MAX)),
                "dark_change": default(Arr("A*m**2", (3,), limit=DIPOLE_MAX), [0, 0, 0]),
            },
            doc="T = M x B (seed 000, Eq. 1); in Earth's shadow the moment is moment + dark_change.",
        ),
        "eddy_current": Section(
            {
                "model": default(Choice(("sphere", "three_coefficient")), "sphere"),
                "k": optional(Q("N*m*s/T**2", lo=0.0, hi=EDDY_MAX)),
                "p": optional(Arr("N*m*s/T**2", (3,), limit=EDDY_MAX)),
            },
            check=lambda path, d: _check_eddy(path, d),
            doc="sphere: K (w x B) x B (Eq. 2); three_coefficient: Eq. (4) with p1..p3.",
        ),
        "gravity_gradient": Section({}, doc="3 mu/R^3 r x (I r) (seed 000, Eq. 9), full inertia."),
        "solar_pressure": Section(
            {"fast_mode": default(Flag(), False), "magnitude": optional(Q("N*m", lo=0.0, lo_open=True, hi=1.0))},
            doc="seed 000 Eqs. (6)-(8) over the sunlit surfaces with self-shadowing; fast_mode: "
            "tabulated over one spin cycle and interpolated; magnitude: scale the torque to this "
            "constant magnitude (seed 000's 2.75e-6 ft-lb), keeping its direction",
        ),
        "aerodynamic": Section(
            {"dissipative": default(Flag(), False), "windmill": default(Flag(), True)},
            doc="seed 000 Eq. (12) over the surfaces facing the flow (both shadow regimes); "
            "dissipative: the second term of Eq. (11); windmill: false flies the built-in ARRS with "
            "untwisted panels here (its panel_cant in the solar torque only: the paper's Eq. 12 "
            "takes the panels as a solid disk)",
        ),
        "magnetic_actuator": Section(
            {
                "max_dipole": required(Q("A*m**2", lo=0.0, lo_open=True, hi=DIPOLE_MAX)),
                "latency_steps": default(Int(lo=0, hi=1000), 0),
            },
            doc="commanded dipole (/control/dipole) -> m x B, saturated per axis; a command stamped "
            "t_k acts over [t_{k+1+latency}, t_{k+2+latency})",
        ),
    }
)


def _check_eddy(path: str, d: dict[str, Any]) -> None:
    if d["model"] == "sphere" and d["k"] is None:
        raise ScenarioError(path + ".k", "missing (required by model: sphere)")
    if d["model"] == "three_coefficient" and d["p"] is None:
        raise ScenarioError(path + ".p", "missing (required by model: three_coefficient)")


RATE = Q("Hz", lo=0.0, lo_open=True, hi=1e6)
SENSORS = Named(
    {
        "magnetometer": Section(
            {"rate": required(RATE), "noise_std": default(Q("T", lo=0.0, hi=1e-3), 0.0),
             "bias": default(Arr("T", (3,), limit=1e-3), [0, 0, 0])},
            doc="three-axis magnetometer: B in the body frame + bias + white noise",
        ),
        "horizon": Section(
            {"rate": required(RATE), "noise_std": default(Q("rad", lo=0.0, hi=math.pi), 0.0),
             "bias": default(Q("rad", lo=-math.pi, hi=math.pi), 0.0)},
            doc="three-axis craft: roll and pitch against LVLH (boresight body +z, roll axis +x)",
        ),
        "spinner_horizon": Section(
            {
                "rate": required(RATE),
                "noise_std": default(Q("rad", lo=0.0, hi=math.pi), 0.0),
                "bias": default(Q("rad", lo=-math.pi, hi=math.pi), 0.0),
                "mount_angle": optional(Q(lo=0.0, hi=math.pi, **ANGLE)),
            },
            doc="spinner: roll error = 90 deg - nadir angle of the spin axis",
        ),
        "sun_sensor": Section(
            {"rate": required(RATE), "noise_std": default(Q("rad", lo=0.0, hi=math.pi), 0.0)},
            doc="sun unit vector in the body; invalid in eclipse",
        ),
        "sun_mapper": Section(
            {
                "rate": required(RATE),
                "timing_noise_std": default(Q("s", lo=0.0, hi=1.0), 0.0),
                "tilt": optional(Q(lo=0.0, hi=math.pi / 2, hi_open=True, **ANGLE)),
                "half_length": optional(Q(lo=0.0, lo_open=True, hi=math.pi / 2, **ANGLE)),  # along-slit half field
            },
            doc="V-slit sun mapper of a spinner: transit times",
        ),
        "gyro": Section(
            {"rate": required(RATE), "noise_std": default(Q("rad/s", lo=0.0, hi=10.0), 0.0)},
            doc="rate gyro: the body angular rate + white noise",
        ),
        "star_mapper": Section(
            {
                "rate": required(RATE),
                "timing_noise_std": default(Q("s", lo=0.0, hi=1.0), 0.0),
                "limiting_magnitude": default(Q("", lo=-2.0, hi=8.0), 3.5),
                # slit geometry (issue 12): tilts of the V pair about the boresight, along-slit half field
                "slit_tilts": optional(Arr("rad", (2,), limit=math.pi / 2)),
                "half_length": optional(Q(lo=0.0, lo_open=True, hi=math.pi / 2, **ANGLE)),
                "magnitude_noise_std": optional(Q("", lo=0.0, hi=5.0)),
                "earth_margin": optional(Q(lo=0.0, hi=math.pi / 2, **ANGLE)),  # around the Earth's disk
            },
            doc="slit star mapper of a spinner: transit times, star ids and magnitudes",
        ),
    }
)

CONTROLLER = Section(
    {
        "type": required(Choice(("kalman", "simple", "external"))),
        "nominal_spin_rate": required(Q("rad/s", lo=0.0, lo_open=True, hi=SPIN_RATE_MAX, display="rpm")),
        "reference_field": default(Choice(("dipole", "centred_dipole", "igrf")), "dipole"),
        "spin_time_constant": optional(Q("s", lo=0.0, lo_open=True, hi=1e9)),
        "pointing_horizon": optional(Q("s", lo=0.0, lo_open=True, hi=1e9)),
        "pointing_gain": optional(Q("", lo=0.0, lo_open=True, hi=1e6)),
        "simple_time_constant": optional(Q("s", lo=0.0, lo_open=True, hi=1e9)),
        "nutation_time_constant": optional(Q("s", lo=0.0, lo_open=True, hi=1e9)),
        "spin_error_high": optional(Q("", lo=0.0, lo_open=True, hi=1e6)),
        "spin_error_low": optional(Q("", lo=0.0, lo_open=True, hi=1e6)),
        "hysteresis": optional(Q("", lo=0.0, hi=1e6)),
        "q_angle": optional(Q("rad**2/s", lo=0.0, hi=1.0)),
        "q_drift": optional(Q("rad**2/s**3", lo=0.0, hi=1.0)),
        # large-angle acquisition (control/acquisition.py, docs/magnetic_controller.md section 12)
        "acquisition": optional(Flag()),
        "acquisition_enter": optional(Q(lo=0.0, lo_open=True, hi=math.pi, **ANGLE)),
        "acquisition_exit": optional(Q(lo=0.0, lo_open=True, hi=math.pi, **ANGLE)),
        "acquisition_time_constant": optional(Q("s", lo=0.0, lo_open=True, hi=1e9)),
    },
    doc="the magnetic attitude controller of seed 002 (kalman), the filterless one (simple), or "
    "none of ours (external: a user's node on /control/dipole)",
)

PLANT = Section(
    {
        "torque_hold": default(Choice(("linear", "linear_inertial", "zoh")), "linear"),
        "input_timeout": default(Q("s", lo=0.0, lo_open=True, hi=3600.0), 20.0),
        # held: one torque per source per exchange step, held across it (torque_hold);
        # stages: the windowed exchange -- step is a window of integration steps, every torque
        # evaluated at every RK4 stage, corrected until converged (spacecraft_sim/window.py).
        "exchange": default(Choice(("held", "stages")), "held"),
        "tolerance": default(Q("rad", lo=0.0, lo_open=True, hi=1e-3), 1e-12),
    }
)

RECORDER = Section(
    {
        "enabled": default(Flag(), True),
        "chunk_size": default(Int(lo=4096, hi=1 << 30), 262144),
        # With plant.exchange: stages, the per-sample topics are written every record_step
        # (default: every integration step); a whole number of integration steps.
        "record_step": optional(Q("s", lo=0.0, lo_open=True)),
        # plant.exchange: stages -- all: the window messages are in the bag too (every message sent);
        # none: only the per-sample topics (a bag about a quarter the size)
        "windows": default(Choice(("all", "none")), "all"),
    }
)


def _check_top(path: str, d: dict[str, Any]) -> None:
    if d["step"] > d["duration"]:
        raise ScenarioError("step", f"{d['step']} s is larger than the duration {d['duration']} s")
    step_ns = round(d["step"] * 1e9)
    if step_ns < 1000:
        raise ScenarioError("step", "must be at least 1 microsecond")
    if d["integration_step"] is not None and d["integration_step"] < 1e-9:
        raise ScenarioError("integration_step", f"{d['integration_step']:g} s: must be at least 1 ns")
    if d["integration_step"] is not None:
        sub = d["step"] / d["integration_step"]
        if d["integration_step"] > d["step"] or abs(sub - round(sub)) > 1e-9 * sub:
            raise ScenarioError(
                "integration_step", "must divide step into a whole number of integration steps"
            )
    check_integrable(d)


TOP = Section(
    {
        "name": required(Text()),
        "description": default(Text(), ""),
        "epoch": required(Text()),
        "duration": required(Q("s", lo=0.0, lo_open=True, hi=365 * 86400.0)),
        "step": required(Q("s", lo=0.0, lo_open=True)),
        "integration_step": optional(Q("s", lo=0.0, lo_open=True)),
        "seed": default(Int(lo=0, hi=2**63 - 1), 0),
        "orbit": required(ORBIT),
        "environment": default(ENVIRONMENT, {}),
        "spacecraft": required(SPACECRAFT),
        "torques": default(TORQUES, {}),
        "sensors": default(SENSORS, {}),
        "controller": optional(CONTROLLER),
        "plant": default(PLANT, {}),
        "recorder": default(RECORDER, {}),
        "estimator": optional(ESTIMATOR),  # issue 12: spacecraft_sim/scenario_estimator.py
    },
    check=_check_top,
)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario, SI throughout."""

    name: str
    description: str
    epoch: str
    duration: float
    step: float
    integration_substeps: int
    seed: int
    orbit: dict[str, Any]
    environment: dict[str, Any]
    spacecraft: dict[str, Any]
    torques: dict[str, dict[str, Any]]
    sensors: dict[str, dict[str, Any]]
    controller: dict[str, Any] | None
    plant: dict[str, Any]
    recorder: dict[str, Any]
    source_text: str = ""
    path: str = ""
    raw: dict[str, Any] = field(default_factory=dict, repr=False)
    estimator: dict[str, Any] | None = None  # scenario_estimator.ESTIMATOR

    @property
    def step_ns(self) -> int:
        return round(self.step * 1e9)

    @property
    def steps(self) -> int:
        """Number of exchange steps (intervals) in the run."""
        return int(math.floor(self.duration * 1e9 / self.step_ns + 1e-9))

    @property
    def end_ns(self) -> int:
        return self.steps * self.step_ns

    @property
    def integration_step_ns(self) -> int:
        return self.step_ns // self.integration_substeps

    @property
    def record_every(self) -> int:
        """Integration steps between recorded samples (``recorder.record_step``; windowed exchange)."""
        rec = self.recorder.get("record_step")
        return 1 if rec is None else max(1, round(rec * 1e9 / self.integration_step_ns))

    def with_overrides(self, **changes: Any) -> "Scenario":
        """A copy with top-level raw fields replaced (re-validated), e.g. ``duration="60 s"``."""
        raw = dict(self.raw)
        raw.update(changes)
        # The text kept (and stored in bags) is what actually runs: the overrides are in it.
        text = yaml.safe_dump(raw, sort_keys=False) if changes else self.source_text
        return from_dict(raw, source_text=text, path=self.path)


def from_dict(data: object, *, source_text: str = "", path: str = "") -> Scenario:
    if isinstance(data, dict) and data.get("kind") == "tether":  # seed 001's tether: its own graph
        from .scenario_tether import from_dict as tether_from_dict

        return tether_from_dict(data, source_text=source_text, path=path)  # type: ignore[return-value]
    if isinstance(data, dict) and data.get("kind") == "agena":  # seed 002's Agena with CMGs: its own graph
        from .scenario_agena import from_dict as agena_from_dict

        return agena_from_dict(data, source_text=source_text, path=path)  # type: ignore[return-value]
    d = TOP.parse("", data)
    _check_seed001(d)
    _check_epoch(d["epoch"], d["duration"], d["environment"]["magnetic_field"])
    step = d["step"]
    for name, cfg in d["sensors"].items():
        per_step = cfg["rate"] * step
        every = 1.0 / per_step if per_step > 0.0 else math.inf
        if not math.isfinite(every) or every < 1.0 - 1e-9 or abs(every - round(every)) > 1e-9 * every:
            raise ScenarioError(
                f"sensors.{name}.rate",
                f"{cfg['rate']:g} Hz must be the exchange rate {1 / step:g} Hz divided by a whole number",
            )
    for pressure in ("solar_pressure", "aerodynamic"):
        if pressure in d["torques"] and d["spacecraft"]["surfaces"] is None:
            raise ScenarioError("spacecraft.surfaces", f"missing (required by torques.{pressure}; 'arrs' for the built-in ARRS)")
    if d["controller"] is not None:
        if "magnetic_actuator" not in d["torques"]:
            raise ScenarioError("controller", "needs torques.magnetic_actuator (the coils it commands)")
        if d["controller"]["type"] != "external":
            for needed in ("magnetometer", "gyro"):
                if needed not in d["sensors"]:
                    raise ScenarioError(f"sensors.{needed}", f"missing (required by controller: {d['controller']['type']})")
                if abs(d["sensors"][needed]["rate"] * step - 1.0) > 1e-9:
                    raise ScenarioError(f"sensors.{needed}.rate", "must equal the exchange rate (the controller runs every step)")
            if "spinner_horizon" not in d["sensors"]:
                raise ScenarioError("sensors.spinner_horizon", f"missing (required by controller: {d['controller']['type']})")
    elif "magnetic_actuator" in d["torques"]:
        raise ScenarioError("torques.magnetic_actuator", "needs a controller section (type: external for a user's node)")
    if d["plant"]["exchange"] == "stages":
        h = d["integration_step"] if d["integration_step"] is not None else d["step"]
        if round(h * 1e9) % 2:
            raise ScenarioError("integration_step", "with plant.exchange: stages, a whole even number of ns")
        rec = d["recorder"]["record_step"]
        if rec is not None:
            n = rec / h
            if abs(n - round(n)) > 1e-9 * n or round(n) < 1:
                raise ScenarioError("recorder.record_step", "must be a whole number of integration steps")
    check_estimator(d)
    integ = d["integration_step"] or step
    substeps = max(1, round(step / integ))
    return Scenario(
        name=d["name"],
        description=d["description"],
        epoch=d["epoch"],
        duration=d["duration"],
        step=step,
        integration_substeps=substeps,
        seed=d["seed"],
        orbit=d["orbit"],
        environment=d["environment"],
        spacecraft=d["spacecraft"],
        torques=d["torques"],
        sensors=d["sensors"],
        controller=d["controller"],
        plant=d["plant"],
        recorder=d["recorder"],
        estimator=d["estimator"],
        source_text=source_text,
        path=path,
        raw=dict(data) if isinstance(data, dict) else {},
    )


def _check_seed001(d: dict[str, Any]) -> None:
    """The electromagnet's options (seed 001): one initial attitude, a circular orbit for Eq. (1)'s
    orbit frame, a dipole along body y."""
    sc = d["spacecraft"]
    if (sc["initial"] is None) == (sc["initial_misalignment"] is None):
        raise ScenarioError("spacecraft.initial", "give exactly one of initial (a spinner) and initial_misalignment")
    circular = d["orbit"]["altitude"] is not None or (d["orbit"]["semi_major_axis"] is not None and not d["orbit"]["eccentricity"])
    if d["environment"]["magnetic_field"] == "simplified_eq1" and not circular:
        raise ScenarioError("environment.magnetic_field", "simplified_eq1 needs a circular orbit (orbit.altitude)")
    if sc["initial_misalignment"] is not None:
        if not circular:
            raise ScenarioError("spacecraft.initial_misalignment", "needs a circular orbit (orbit.altitude)")
        rm = d["torques"].get("residual_magnetic")
        if rm is None or rm["moment"][1] == 0.0 or rm["moment"][0] != 0.0 or rm["moment"][2] != 0.0:
            raise ScenarioError("spacecraft.initial_misalignment",
                                "needs torques.residual_magnetic with its moment along body y ([0, M, 0])")
        if d["environment"]["magnetic_field"] == "none":
            raise ScenarioError("environment.magnetic_field", "none: initial_misalignment needs a field")


IGRF_YEARS = (1900, 2030)
"""IGRF-14's validity: 1900.0 to 2030.0 (its secular variation runs to 2030)."""
EPOCH_YEARS = (1900, 2100)
"""The span of ``erfa.epv00`` (the sun's position, used by every run): 1900.0 to 2100.0."""


def _check_epoch(text: str, duration: float, field_model: str) -> None:
    from datetime import UTC, datetime, timedelta

    iso = text.strip()
    if iso.endswith(("Z", "z")):  # as timescales.parse_epoch reads it
        iso = iso[:-1] + "+00:00"
    try:
        epoch = datetime.fromisoformat(iso)
    except ValueError:
        raise ScenarioError("epoch", f"{show(text)} is not an ISO-8601 UTC time like 2026-03-21T03:00:00Z") from None
    lo, hi = EPOCH_YEARS
    ephemeris = f"must lie within {lo}-{hi} (the span of the sun's ephemeris, erfa.epv00)"
    if not lo <= epoch.year < hi:  # checked first: near the calendar's ends the sums below overflow
        raise ScenarioError("epoch", f"the run (from {epoch.date()}) {ephemeris}")
    epoch = epoch.astimezone(UTC) if epoch.tzinfo is not None else epoch.replace(tzinfo=UTC)
    end = epoch + timedelta(seconds=duration)
    if not (epoch.year >= lo and end.year < hi):
        raise ScenarioError("epoch", f"the run ({epoch.date()} to {end.date()}) {ephemeris}")
    lo, hi = IGRF_YEARS
    if field_model in ("igrf", "dipole", "centred_dipole") and not (epoch.year >= lo and end.year < hi):
        raise ScenarioError(
            "epoch", f"the run ({epoch.date()} to {end.date()}) must lie within IGRF-14's {lo}-{hi} "
            f"for magnetic_field: {field_model}"
        )


MAX_BYTES = 1 << 20
"""Largest scenario file read (the ARRS scenario is 5 kB)."""


def load(path: str | Path) -> Scenario:
    """Read and validate a scenario file (a regular file of at most :data:`MAX_BYTES`, UTF-8)."""
    p = Path(path)
    try:
        # O_NONBLOCK: a FIFO opens at once instead of waiting for a writer (and is refused below)
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ScenarioError("", f"cannot read scenario {p}: {exc.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = "a directory" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode) else "a device or socket"
            raise ScenarioError("", f"cannot read scenario {p}: not a regular file ({kind})")
        chunks, size = [], 0
        while size <= MAX_BYTES:
            chunk = os.read(fd, MAX_BYTES + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise ScenarioError("", f"cannot read scenario {p}: {exc.strerror}") from None
    finally:
        os.close(fd)
    if size > MAX_BYTES:
        raise ScenarioError("", f"the file is larger than {MAX_BYTES >> 20} MiB (a scenario is a short YAML text)")
    data = b"".join(chunks)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ScenarioError("", f"not UTF-8 text (byte 0x{data[exc.start]:02x} at line {line})") from None
    return loads(text, path=str(p))


def loads(text: str, *, path: str = "") -> Scenario:
    try:
        data = yamlsafe.load(text)
    except yamlsafe.YamlLimitError as exc:
        raise ScenarioError(exc.path, exc.message) from None
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        raise ScenarioError("", f"not valid YAML at line {line}: character #x{exc.character:04x} is not allowed") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None)
        raise ScenarioError("", f"not valid YAML{where}" + (f": {problem}" if problem else "")) from None
    if not isinstance(data, dict):
        raise ScenarioError("", "a scenario is a YAML mapping (name, epoch, duration, step, orbit, ...)")
    return from_dict(data, source_text=text, path=path)
