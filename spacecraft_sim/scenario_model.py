"""The typed tree of a spinner scenario (``scenarios/arrs.yaml``): one pydantic model per section,
each field a quantity with its unit and physical range (:mod:`spacecraft_sim.schema`).

:class:`ScenarioModel` validates a whole file's mapping; the checks across a section's fields are
its ``after`` validators, the checks across sections stay in :func:`spacecraft_sim.scenario.from_dict`.
"""

import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, model_validator

from .constants import MU_EARTH, R_EARTH, SOLAR_CONSTANT
from .orbit import KeplerElements
from .scenario_estimator import Estimator
from .schema import CHOICE, FLAG, TEXT, Arr, Int, NamedSection, Q, ScenarioError, Section, run_check
from .surfaces.section import Surfaces

# Physical ranges of the quantities without a natural bound (each far beyond any craft the
# papers fly; spacecraft_sim.scenario_limits checks that their combination can be integrated).
ORBIT_ALTITUDE_MAX = 1.0e8  # m: Earth orbits, out past the geostationary ring (3.6e7 m)
SPIN_RATE_MAX = 2 * math.pi * 10.0  # rad/s: 600 rpm
DIPOLE_MAX = 1.0e8  # A m^2: seed 001's electromagnet carries 3.3e6
EDDY_MAX = 1.0e6  # N m s / T^2
INERTIA_RANGE = (1.0e-4, 1.0e10)  # kg m^2, each principal moment

TWO_PI = 2 * math.pi
Angle = Annotated[float, Q("angle", lo=-TWO_PI, hi=TWO_PI, display="deg")]
Polar = Annotated[float, Q("angle", lo=0.0, hi=math.pi, display="deg")]
Altitude = Annotated[float, Q("m", lo=0.0, lo_open=True, hi=ORBIT_ALTITUDE_MAX, display="km")]
Seconds = Annotated[float, Q("s", lo=0.0, lo_open=True, hi=1e9)]
Positive = Annotated[float, Q("", lo=0.0, lo_open=True, hi=1e6)]
Rate = Annotated[float, Q("Hz", lo=0.0, lo_open=True, hi=1e6)]
Text = Annotated[str, TEXT]
Flag = Annotated[bool, FLAG]
Moment = Annotated[np.ndarray, Arr("A*m**2", (3,), limit=DIPOLE_MAX)]
AngleNoise = Annotated[float, Q("rad", lo=0.0, hi=math.pi)]
AngleBias = Annotated[float, Q("rad", lo=-math.pi, hi=math.pi)]
TimingNoise = Annotated[float, Q("s", lo=0.0, hi=1.0)]
Acute = Annotated[float, Q("angle", lo=0.0, hi=math.pi / 2, hi_open=True, display="deg")]
HalfField = Annotated[float, Q("angle", lo=0.0, lo_open=True, hi=math.pi / 2, display="deg")]


def _zeros3() -> np.ndarray:
    return np.zeros(3)


class Orbit(Section):
    altitude: Altitude | None = None
    semi_major_axis: Annotated[float, Q("m", lo=R_EARTH, lo_open=True, hi=R_EARTH + ORBIT_ALTITUDE_MAX,
                                        display="km")] | None = None
    perigee_altitude: Altitude | None = None
    apogee_altitude: Altitude | None = None
    eccentricity: Annotated[float, Q("", lo=0.0, hi=1.0, hi_open=True)] = 0.0
    inclination: Polar
    raan: Angle = 0.0
    argument_of_perigee: Angle = 0.0
    true_anomaly: Angle | None = None
    argument_of_latitude: Angle | None = None
    gravitational_parameter: Annotated[float, Q("m**3/s**2", lo=1e12, hi=1e16)] = MU_EARTH

    @model_validator(mode="after")
    def _check(self) -> "Orbit":
        run_check(check_orbit, self)
        return self

    def elements(self) -> KeplerElements:
        """The section's Keplerian elements (SI): ``a`` from whichever of altitude, semi-major axis or
        perigee + apogee is given (the last also sets ``e``), ``nu0`` from the true anomaly or the
        argument of latitude."""
        e = self.eccentricity or 0.0
        if self.altitude is not None:
            a = R_EARTH + self.altitude
        elif self.semi_major_axis is not None:
            a = self.semi_major_axis
        else:  # perigee + apogee (check_orbit: exactly one of the three is given)
            assert self.perigee_altitude is not None and self.apogee_altitude is not None
            rp = R_EARTH + self.perigee_altitude
            ra = R_EARTH + self.apogee_altitude
            a = 0.5 * (rp + ra)
            e = (ra - rp) / (ra + rp)
        argp = self.argument_of_perigee or 0.0
        if self.argument_of_latitude is not None:
            nu0 = self.argument_of_latitude - argp
        else:
            nu0 = self.true_anomaly or 0.0
        return KeplerElements(a=a, e=e, i=self.inclination, raan=self.raan or 0.0, argp=argp, nu0=nu0)


def check_orbit(path: str, o: dict[str, Any]) -> None:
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


class Environment(Section):
    magnetic_field: Annotated[Literal["igrf", "dipole", "centred_dipole", "simplified_eq1", "none"], CHOICE] = "igrf"
    shadow: Annotated[Literal["cylindrical", "conical", "none"], CHOICE] = "cylindrical"
    atmosphere: Annotated[Literal["exponential"], CHOICE] = "exponential"
    corotating_atmosphere: Flag = True
    solar_constant: Annotated[float, Q("W/m**2", lo=0.0, hi=1e5)] = SOLAR_CONSTANT
    solar_pressure: Annotated[float, Q("Pa", lo=0.0, hi=1e-3)] | None = None


class Initial(Section):
    """Spin axis body +y: tilted from the orbit normal at the epoch by tilt_from_orbit_normal toward
    tilt_azimuth (0 = the radial direction, 90 deg = along-track); the angular momentum makes
    cone_angle with the spin axis (nutation)."""

    spin_rate: Annotated[float, Q("rad/s", lo=-SPIN_RATE_MAX, hi=SPIN_RATE_MAX, display="rpm")]
    tilt_from_orbit_normal: Polar = 0.0
    tilt_azimuth: Angle = 0.0
    cone_angle: Acute = 0.0
    spin_phase: Angle = 0.0


class Misalignment(Section):
    """seed 001's electromagnet (instead of initial): the dipole (torques.residual_magnetic's moment,
    along body +y or -y) at asin(sine) from the local field, tilted about the along-track axis, with
    zero angular momentum relative to the orbit frame (the body turns with it) or in inertial space
    (spacecraft_sim.electromagnet.initial_state); needs a circular orbit."""

    sine: Annotated[float, Q("", lo=0.0, hi=1.0)]
    angular_momentum: Annotated[Literal["zero_relative_to_orbit", "zero_inertial"], CHOICE] = "zero_relative_to_orbit"


class Spacecraft(Section):
    inertia: Annotated[np.ndarray, Arr("kg*m**2", (3, 3))]
    initial: Initial | None = None  # one of initial (a spinner) and initial_misalignment
    initial_misalignment: Misalignment | None = None
    surfaces: Surfaces | None = None

    @model_validator(mode="after")
    def _check(self) -> "Spacecraft":
        run_check(check_inertia, self)
        return self


def check_inertia(path: str, sc: dict[str, Any]) -> None:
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


class ResidualMagnetic(Section):
    """T = M x B (seed 000, Eq. 1); in Earth's shadow the moment is moment + dark_change."""

    moment: Moment
    dark_change: Moment = Field(default_factory=_zeros3)


class EddyCurrent(Section):
    """sphere: K (w x B) x B (Eq. 2); three_coefficient: Eq. (4) with p1..p3."""

    model: Annotated[Literal["sphere", "three_coefficient"], CHOICE] = "sphere"
    k: Annotated[float, Q("N*m*s/T**2", lo=0.0, hi=EDDY_MAX)] | None = None
    p: Annotated[np.ndarray, Arr("N*m*s/T**2", (3,), limit=EDDY_MAX)] | None = None

    @model_validator(mode="after")
    def _check(self) -> "EddyCurrent":
        if self.model == "sphere" and self.k is None:
            raise_missing("k", "sphere")
        if self.model == "three_coefficient" and self.p is None:
            raise_missing("p", "three_coefficient")
        return self


def raise_missing(field: str, model: str) -> None:
    from .schema import fail

    fail(f"missing (required by model: {model})", field)


class GravityGradient(Section):
    """3 mu/R^3 r x (I r) (seed 000, Eq. 9), full inertia."""


class SolarPressure(Section):
    """seed 000 Eqs. (6)-(8) over the sunlit surfaces with self-shadowing; fast_mode: tabulated over
    one spin cycle and interpolated; magnitude: scale the torque to this constant magnitude (seed
    000's 2.75e-6 ft-lb), keeping its direction."""

    fast_mode: Flag = False
    magnitude: Annotated[float, Q("N*m", lo=0.0, lo_open=True, hi=1.0)] | None = None


class Aerodynamic(Section):
    """seed 000 Eq. (12) over the surfaces facing the flow (both shadow regimes); dissipative: the
    second term of Eq. (11); windmill: false flies the built-in ARRS with untwisted panels here (its
    panel_cant in the solar torque only: the paper's Eq. 12 takes the panels as a solid disk)."""

    dissipative: Flag = False
    windmill: Flag = True


class MagneticActuator(Section):
    """commanded dipole (/control/dipole) -> m x B, saturated per axis; a command stamped t_k acts
    over [t_{k+1+latency}, t_{k+2+latency})."""

    max_dipole: Annotated[float, Q("A*m**2", lo=0.0, lo_open=True, hi=DIPOLE_MAX)]
    latency_steps: Annotated[int, Int(0, 1000)] = 0


class Torques(NamedSection):
    residual_magnetic: ResidualMagnetic | None = None
    eddy_current: EddyCurrent | None = None
    gravity_gradient: GravityGradient | None = None
    solar_pressure: SolarPressure | None = None
    aerodynamic: Aerodynamic | None = None
    magnetic_actuator: MagneticActuator | None = None


class Magnetometer(Section):
    """three-axis magnetometer: B in the body frame + bias + white noise."""

    rate: Rate
    noise_std: Annotated[float, Q("T", lo=0.0, hi=1e-3)] = 0.0
    bias: Annotated[np.ndarray, Arr("T", (3,), limit=1e-3)] = Field(default_factory=_zeros3)


class Horizon(Section):
    """three-axis craft: roll and pitch against LVLH (boresight body +z, roll axis +x)."""

    rate: Rate
    noise_std: AngleNoise = 0.0
    bias: AngleBias = 0.0


class SpinnerHorizon(Section):
    """spinner: roll error = 90 deg - nadir angle of the spin axis."""

    rate: Rate
    noise_std: AngleNoise = 0.0
    bias: AngleBias = 0.0
    mount_angle: Polar | None = None


class SunSensor(Section):
    """sun unit vector in the body; invalid in eclipse."""

    rate: Rate
    noise_std: AngleNoise = 0.0


class SunMapper(Section):
    """V-slit sun mapper of a spinner: transit times."""

    rate: Rate
    timing_noise_std: TimingNoise = 0.0
    tilt: Acute | None = None
    half_length: HalfField | None = None  # along-slit half field


class Gyro(Section):
    """rate gyro: the body angular rate + white noise."""

    rate: Rate
    noise_std: Annotated[float, Q("rad/s", lo=0.0, hi=10.0)] = 0.0


class StarMapper(Section):
    """slit star mapper of a spinner: transit times, star ids and magnitudes."""

    rate: Rate
    timing_noise_std: TimingNoise = 0.0
    limiting_magnitude: Annotated[float, Q("", lo=-2.0, hi=8.0)] = 3.5
    # slit geometry (issue 12): tilts of the V pair about the boresight, along-slit half field
    slit_tilts: Annotated[np.ndarray, Arr("rad", (2,), limit=math.pi / 2)] | None = None
    half_length: HalfField | None = None
    magnitude_noise_std: Annotated[float, Q("", lo=0.0, hi=5.0)] | None = None
    earth_margin: Annotated[float, Q("angle", lo=0.0, hi=math.pi / 2, display="deg")] | None = None  # around the disk


class Sensors(NamedSection):
    magnetometer: Magnetometer | None = None
    horizon: Horizon | None = None
    spinner_horizon: SpinnerHorizon | None = None
    sun_sensor: SunSensor | None = None
    sun_mapper: SunMapper | None = None
    gyro: Gyro | None = None
    star_mapper: StarMapper | None = None


AcquisitionAngle = Annotated[float, Q("angle", lo=0.0, lo_open=True, hi=math.pi, display="deg")]


class Controller(Section):
    """the magnetic attitude controller of seed 002 (kalman), the filterless one (simple), or none of
    ours (external: a user's node on /control/dipole)."""

    type: Annotated[Literal["kalman", "simple", "external"], CHOICE]
    nominal_spin_rate: Annotated[float, Q("rad/s", lo=0.0, lo_open=True, hi=SPIN_RATE_MAX, display="rpm")]
    reference_field: Annotated[Literal["dipole", "centred_dipole", "igrf"], CHOICE] = "dipole"
    spin_time_constant: Seconds | None = None
    pointing_horizon: Seconds | None = None
    pointing_gain: Positive | None = None
    simple_time_constant: Seconds | None = None
    nutation_time_constant: Seconds | None = None
    spin_error_high: Positive | None = None
    spin_error_low: Positive | None = None
    hysteresis: Annotated[float, Q("", lo=0.0, hi=1e6)] | None = None
    q_angle: Annotated[float, Q("rad**2/s", lo=0.0, hi=1.0)] | None = None
    q_drift: Annotated[float, Q("rad**2/s**3", lo=0.0, hi=1.0)] | None = None
    # large-angle acquisition (control/acquisition.py, docs/magnetic_controller.md section 12)
    acquisition: Flag | None = None
    acquisition_enter: AcquisitionAngle | None = None
    acquisition_exit: AcquisitionAngle | None = None
    acquisition_time_constant: Seconds | None = None


class Plant(Section):
    torque_hold: Annotated[Literal["linear", "linear_inertial", "zoh"], CHOICE] = "linear"
    input_timeout: Annotated[float, Q("s", lo=0.0, lo_open=True, hi=3600.0)] = 20.0
    # held: one torque per source per exchange step, held across it (torque_hold);
    # stages: the windowed exchange -- step is a window of integration steps, every torque
    # evaluated at every RK4 stage, corrected until converged (spacecraft_sim/window.py).
    exchange: Annotated[Literal["held", "stages"], CHOICE] = "held"
    tolerance: Annotated[float, Q("rad", lo=0.0, lo_open=True, hi=1e-3)] = 1e-12


class Recorder(Section):
    enabled: Flag = True
    chunk_size: Annotated[int, Int(4096, 1 << 30)] = 262144
    # With plant.exchange: stages, the per-sample topics are written every record_step
    # (default: every integration step); a whole number of integration steps.
    record_step: Annotated[float, Q("s", lo=0.0, lo_open=True)] | None = None
    # plant.exchange: stages -- all: the window messages are in the bag too (every message sent);
    # none: only the per-sample topics (a bag about a quarter the size)
    windows: Annotated[Literal["all", "none"], CHOICE] = "all"


class ScenarioModel(Section):
    """A spinner scenario (no ``kind``), SI throughout once validated."""

    name: Text
    description: Text = ""
    epoch: Text  # ISO-8601 UTC (spacecraft_sim.timescales.parse_utc)
    duration: Annotated[float, Q("s", lo=0.0, lo_open=True, hi=365 * 86400.0)]
    step: Annotated[float, Q("s", lo=0.0, lo_open=True)]
    integration_step: Annotated[float, Q("s", lo=0.0, lo_open=True)] | None = None
    seed: Annotated[int, Int(0, 2**63 - 1)] = 0
    orbit: Orbit
    environment: Environment = Field(default_factory=Environment)
    spacecraft: Spacecraft
    torques: Torques = Field(default_factory=Torques)
    sensors: Sensors = Field(default_factory=Sensors)
    controller: Controller | None = None
    plant: Plant = Field(default_factory=Plant)
    recorder: Recorder = Field(default_factory=Recorder)
    estimator: Estimator | None = None  # issue 12: spacecraft_sim/scenario_estimator.py
