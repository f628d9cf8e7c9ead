"""Agena scenarios (``kind: agena``): seed 002's gravity-gradient Agena with a vee of CMGs, its
environment, sensors and the magnetic-compensation controller, on a graph of its own.

Read by :func:`spacecraft_sim.scenario.from_dict` when the top level says ``kind: agena``.  The
numbers are written in the paper's units (slug ft^2, ft lb s, ft lb/oersted, ft^3, nmi, 1e-5 ft lb)
and converted **once** here (``spacecraft_sim.units``; ``oersted``/``Oe`` read as gauss, as
:mod:`spacecraft_sim.agena.parameters` does).  One error per bad field, naming it
(``spacecraft_sim.schema``: a typed tree, :class:`AgenaModel`).  See
``scenarios/agena_typical_300nmi.yaml`` for a commented example;
the graph: ``nodes/graph_agena.py``, the contract: ``msgs_doc/topics/agena.md``.
"""

import math
import re
from dataclasses import dataclass, field
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from .agena.parameters import CMG, Craft, OrbitSpec, SolarSeries
from .constants import MU_EARTH, R_EARTH
from .scenario_model import Sensors, Torques
from .scenario_run import RunSteps
from .schema import CHOICE, FLAG, TEXT, Arr, Int, Items, Q, ScenarioError, Section, validate

SOURCES = ("aerodynamic", "solar_series", "residual_magnetic")
"""The environment torque sources of this graph, each a node ``torque_<source>`` on ``/torque/<source>``."""
SENSORS = ("horizon", "gimbals", "sun_yaw")
CONTROLLERS = ("compensation", "none", "external")
_OERSTED = re.compile(r"\b(oersted|Oe)\b")

TWO_PI = 2 * math.pi
Angle = Annotated[float, Q("angle", lo=-TWO_PI, hi=TWO_PI, display="deg")]
Text = Annotated[str, TEXT]
Flag = Annotated[bool, FLAG]
Inertia3 = Annotated[np.ndarray, Arr("kg*m**2", (3,), limit=1e7)]
NmVec = Annotated[np.ndarray, Arr("N*m", (3,))]


def _zeros3() -> np.ndarray:
    return np.zeros(3)


def _oersted_as_gauss(unit: str) -> str:
    """The paper's ft-lb/oersted: oersted read as gauss (vacuum)."""
    return _OERSTED.sub("gauss", unit)


class SeriesAxis(Section):
    """c0 + sum_n (cos_n cos(n w0 t) + sin_n sin(n w0 t)), n = 1..3, t from the ascending node."""

    constant: Annotated[float, Q("N*m")] = 0.0
    cos: NmVec = Field(default_factory=_zeros3)
    sin: NmVec = Field(default_factory=_zeros3)


class AgenaSensor(Section):
    noise_std: Annotated[float, Q("angle", lo=0.0, hi=math.radians(10.0), display="deg")] = math.radians(0.05)
    interval: Annotated[float, Q("s", lo=0.0, lo_open=True, hi=86400.0)] = 30.0


class SunYaw(AgenaSensor):
    interval: Annotated[float, Q("s", lo=0.0, lo_open=True, hi=86400.0)] = 300.0


class CraftSpec(Section):
    inertia: Inertia3
    # I_xy, I_xz, I_yz = integral(x y dm) ...; the tensor carries their negatives
    products_of_inertia: Inertia3 = Field(default_factory=_zeros3)
    magnetic_moment: Annotated[np.ndarray, Arr("A*m**2", (3,), limit=1e4, read_unit=_oersted_as_gauss)] = \
        Field(default_factory=_zeros3)
    area_moment: Annotated[np.ndarray, Arr("m**3", (3,), limit=1e4)] = Field(default_factory=_zeros3)
    drag_coefficient: Annotated[float, Q("", lo=0.0, hi=10.0)] = 2.0


class CMGSpec(Section):
    h: Annotated[float, Q("N*m*s", lo=0.0, lo_open=True, hi=1e4)]
    beta: Annotated[float, Q("angle", lo=0.0, hi=math.pi / 2, hi_open=True, display="deg")]
    damping: Annotated[float, Q("N*m*s", lo=0.0, lo_open=True, hi=1e4)]
    side: Annotated[Literal["CMG1", "CMG2"], CHOICE]
    spring: Annotated[float, Q("N*m", lo=0.0, hi=1e4)] = 0.0
    # the torque-generator command; absent: Eq. (13), -omega_0 h sin(beta)
    tau: Annotated[float, Q("N*m", lo=-10.0, hi=10.0)] | None = None
    # or a torque-generator drift added to Eq. (13) (Table 3's "torque generator and drift")
    tau_offset: Annotated[float, Q("N*m", lo=-10.0, hi=10.0)] | None = None


class AgenaOrbit(Section):
    """altitude (mean: a = R_E + altitude) or orbit_rate (a = (mu / w0^2)^(1/3)), not both."""

    altitude: Annotated[float, Q("m", lo=100e3, hi=1000e3, display="km")] | None = None
    orbit_rate: Annotated[float, Q("rad/s", lo=1e-4, hi=2e-3)] | None = None
    eccentricity: Annotated[float, Q("", lo=0.0, hi=0.1)] = 0.0
    inclination: Annotated[float, Q("angle", lo=0.0, hi=math.pi, display="deg")]
    raan: Angle = 0.0
    argument_of_perigee: Angle = 0.0
    true_anomaly: Angle = 0.0


class SolarSeriesSpec(Section):
    x: SeriesAxis = Field(default_factory=SeriesAxis)
    y: SeriesAxis = Field(default_factory=SeriesAxis)
    z: SeriesAxis = Field(default_factory=SeriesAxis)


class AgenaEnvironment(Section):
    magnetic_field: Annotated[Literal["igrf", "dipole"], CHOICE] = "igrf"
    bulge_exponent: Annotated[float, Q("", lo=2.0, hi=6.0)] = 6.0


class AgenaTorques(Section):
    aerodynamic: Flag = True
    solar_series: Flag = True
    residual_magnetic: Flag = True


class AgenaInitial(Section):
    """3-2-1 angles from the orbit frame, body rate relative to it; gimbals at null."""

    roll: Annotated[float, Q("angle", lo=-math.pi, hi=math.pi, display="deg")] = 0.0
    pitch: Annotated[float, Q("angle", lo=-math.pi / 2, hi=math.pi / 2, display="deg")] = 0.0
    yaw: Annotated[float, Q("angle", lo=-math.pi, hi=math.pi, display="deg")] = 0.0
    rate: Annotated[np.ndarray, Arr("rad/s", (3,), limit=0.1)] = Field(default_factory=_zeros3)


class AgenaSensors(Section):
    horizon: AgenaSensor = Field(default_factory=AgenaSensor)
    gimbals: AgenaSensor = Field(default_factory=AgenaSensor)
    sun_yaw: SunYaw | None = None


class AgenaController(Section):
    """compensation: one orbit of data from data_start (orbits), identify, command; none: zero dipole
    (the baseline); external: a user's node on /control/dipole and /control/gimbal_torque.
    criterion: least_squares (the paper's Eqs. 23-24: least squares of the predicted librations) or
    constrained (the predicted pitch half peak-to-peak minimised with roll's within +5 % and yaw's
    shrinking by 5 %: the issue's +10 % / not growing less a margin for the model's error; a linear
    programme on the identified model's responses).  ramp: orbits over which
    the moment comes on as a raised cosine, predicted the same way (0: a step at the data orbit's
    end).  shaping: K raised-cosine pulses per axis over the orbit after the command, each within
    +-shaping_limit, chosen with the moment by the constrained criterion so that the switch-on does not
    excite the 1.37 w0 mode.  docs/agena_compensation.md."""

    type: Annotated[Literal["compensation", "none", "external"], CHOICE]
    data_start: Annotated[float, Q("", lo=0.0, hi=100.0)] = 8.0  # orbits before the data orbit
    horizon_orbits: Annotated[int, Int(1, 60)] = 3
    model_step: Annotated[float, Q("s", lo=0.1, hi=600.0)] = 10.0
    weights: Annotated[np.ndarray, Arr("", (3,), limit=100.0)] = Field(default_factory=lambda: np.ones(3))
    # least_squares: Eqs. 23-24 (the paper); constrained: pitch half p-p minimised, roll <= +5 %, yaw <= -5 %
    criterion: Annotated[Literal["least_squares", "constrained"], CHOICE] = "least_squares"
    ramp: Annotated[float, Q("", lo=0.0, hi=10.0)] = 0.0  # orbits: raised-cosine switch-on (0: a step)
    shaping: Annotated[int, Int(0, 12)] = 0  # pulses per axis over the orbit after the command (constrained only)
    shaping_limit: Annotated[float, Q("A*m**2", lo=0.0, hi=1e3)] = 5.0  # |pulse| at most


class AgenaPlantSpec(Section):
    torque_hold: Annotated[Literal["linear", "zoh"], CHOICE] = "linear"
    input_timeout: Annotated[float, Q("s", lo=0.0, lo_open=True)] = 120.0
    exchange: ClassVar[str] = "held"  # what the runner reads of every plant: one exchange per step


class AgenaRecorder(Section):
    enabled: Flag = True
    chunk_size: Annotated[int, Int(4096, 1 << 30)] = 262144
    windows: ClassVar[str] = "all"  # what the runner reads of every recorder: every message is in the bag
    record_step: ClassVar[None] = None


class AgenaModel(Section):
    """An Agena scenario (``kind: agena``)."""

    kind: Annotated[Literal["agena"], CHOICE]
    name: Text
    description: Text = ""
    epoch: Text = "2026-03-20T00:00:00Z"
    # duration: seconds, or orbits (duration wins when both are given: --duration sets it)
    duration: Annotated[float, Q("s", lo=0.0, lo_open=True, hi=365 * 86400.0)] | None = None
    orbits: Annotated[float, Q("", lo=0.0, lo_open=True, hi=1000.0)] | None = None
    step: Annotated[float, Q("s", lo=0.01, hi=600.0)]
    seed: Annotated[int, Int(0, 2**31 - 1)] = 0
    craft: CraftSpec
    cmgs: Annotated[list[CMGSpec], Items(1, 8)]
    orbit: AgenaOrbit
    solar_series: SolarSeriesSpec = Field(default_factory=SolarSeriesSpec)
    environment: AgenaEnvironment = Field(default_factory=AgenaEnvironment)
    torques: AgenaTorques = Field(default_factory=AgenaTorques)
    initial: AgenaInitial = Field(default_factory=AgenaInitial)
    sensors: AgenaSensors = Field(default_factory=AgenaSensors)
    controller: AgenaController
    plant: AgenaPlantSpec = Field(default_factory=AgenaPlantSpec)
    recorder: AgenaRecorder = Field(default_factory=AgenaRecorder)


@dataclass(frozen=True)
class AgenaScenario(RunSteps):
    """A validated Agena scenario, SI; the attributes the runner and the CLI read (``step_ns``,
    ``steps``, ``end_ns``, ``plant``, ``recorder``, ``controller``, ...) as for a Scenario."""

    name: str
    description: str
    craft: Craft
    step: float
    duration: float
    seed: int
    environment: AgenaEnvironment
    sources: tuple[str, ...]
    initial: AgenaInitial
    agena_sensors: dict[str, AgenaSensor]
    """The sensors that run (horizon, gimbals, and sun_yaw if given), typed."""
    controller: AgenaController
    plant: AgenaPlantSpec
    recorder: AgenaRecorder
    source_text: str = ""
    path: str = ""
    raw: dict[str, Any] = field(default_factory=dict, repr=False)
    kind: str = "agena"
    torques: Torques = field(default_factory=Torques)  # none of the rigid-body graph's sources
    sensors: Sensors = field(default_factory=Sensors)  # none of the rigid-body graph's sensors
    integration_step_ns: int = 0
    record_every: int = 1
    model: AgenaModel | None = field(default=None, repr=False, compare=False)  # the validated typed tree

    @property
    def period(self) -> float:
        return self.craft.orbit.period

    def sample_every(self, sensor: str) -> int:
        """Exchange steps between two samples of ``sensor``."""
        return round(self.agena_sensors[sensor].interval / self.step)

    @classmethod
    def reload(cls, raw: dict[str, Any], *, source_text: str, path: str) -> "AgenaScenario":
        return from_dict(raw, source_text=source_text, path=path)


def _craft(d: dict[str, Any]) -> Craft:
    c, o = d["craft"], d["orbit"]
    if (o["altitude"] is None) == (o["orbit_rate"] is None):
        raise ScenarioError("orbit", "give exactly one of altitude and orbit_rate")
    a = R_EARTH + o["altitude"] if o["altitude"] is not None else (MU_EARTH / o["orbit_rate"] ** 2) ** (1 / 3)
    if a * (1.0 - o["eccentricity"]) - R_EARTH < 100e3:
        raise ScenarioError("orbit.eccentricity", "the perigee is below 100 km (Harris-Priester's table)")
    orbit = OrbitSpec(a=a, e=o["eccentricity"], inclination=o["inclination"], raan=o["raan"],
                      argp=o["argument_of_perigee"], nu0=o["true_anomaly"], epoch=d["epoch"])
    ix, iy, iz = c["inertia"]
    pxy, pxz, pyz = c["products_of_inertia"]
    inertia = np.array([[ix, -pxy, -pxz], [-pxy, iy, -pyz], [-pxz, -pyz, iz]])
    if np.linalg.eigvalsh(inertia).min() <= 0.0:
        raise ScenarioError("craft.products_of_inertia", "the inertia tensor is not positive definite")
    w0 = orbit.mean_motion
    cmgs = []
    for i, g in enumerate(d["cmgs"]):
        tau = g["tau"]
        if g["tau_offset"] is not None:
            if tau is not None:
                raise ScenarioError(f"cmgs[{i}].tau_offset", "give tau or tau_offset, not both")
            tau = -w0 * g["h"] * math.sin(g["beta"]) + g["tau_offset"]
        cmgs.append(CMG(g["h"], g["beta"], g["damping"], +1 if g["side"] == "CMG1" else -1, g["spring"], tau))
    s = d["solar_series"]
    solar = SolarSeries(np.array([s[a]["constant"] for a in "xyz"]), np.array([s[a]["cos"] for a in "xyz"]),
                        np.array([s[a]["sin"] for a in "xyz"]))
    return Craft(name=d["name"], inertia=inertia, cmgs=tuple(cmgs), orbit=orbit, magnetic_moment=c["magnetic_moment"],
                 area_moment=c["area_moment"], drag_coefficient=c["drag_coefficient"], solar=solar)


def from_dict(data: object, *, source_text: str = "", path: str = "") -> AgenaScenario:
    model = validate(AgenaModel, data)
    d = model.to_plain()
    try:
        from .timescales import parse_epoch

        parse_epoch(d["epoch"])
    except (ValueError, TypeError, OverflowError) as exc:
        raise ScenarioError("epoch", f"not an ISO-8601 UTC time ({exc})") from None
    craft = _craft(d)
    step = d["step"]
    if d["duration"] is None and d["orbits"] is None:
        raise ScenarioError("duration", "missing (give duration, or orbits)")
    duration = d["duration"] if d["duration"] is not None else d["orbits"] * craft.orbit.period
    if step > duration:
        raise ScenarioError("step", f"{step} s is larger than the duration {duration:g} s")
    sensors = {k: v for k, v in d["sensors"].items() if v is not None}
    for name, cfg in sensors.items():
        every = cfg["interval"] / step
        if abs(every - round(every)) > 1e-9 * every or round(every) < 1:
            raise ScenarioError(f"sensors.{name}.interval", f"must be a whole number of steps ({step:g} s)")
    ctl = d["controller"]
    if ctl["type"] == "compensation":
        for name in ("horizon", "gimbals"):
            if sensors[name]["interval"] != sensors["horizon"]["interval"]:
                raise ScenarioError("sensors.gimbals.interval", "the compensation needs one telemetry frame: "
                                    "the same interval as sensors.horizon")
        ratio = sensors["horizon"]["interval"] / ctl["model_step"]
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ScenarioError("controller.model_step", "must divide sensors.horizon.interval")
        if ctl["shaping"] and ctl["criterion"] != "constrained":
            raise ScenarioError("controller.shaping", "the shaping pulses are chosen by the constrained criterion: "
                                "set controller.criterion: constrained")
        if len(craft.cmgs) % 2:
            raise ScenarioError("cmgs", "the identification (Eqs. 14-16) works on vee pairs: an even number")
        need = (ctl["data_start"] + 1.0) * craft.orbit.period + sensors["horizon"]["interval"]
        if duration < need:
            raise ScenarioError("controller.data_start", f"the run ({duration:g} s) ends before the data orbit "
                                f"does ({need:g} s)")
    return AgenaScenario(
        name=d["name"], description=d["description"], craft=craft, step=step, duration=duration, seed=d["seed"],
        environment=model.environment, sources=tuple(s for s in SOURCES if d["torques"][s]),
        initial=model.initial,
        agena_sensors={k: getattr(model.sensors, k) for k in SENSORS if getattr(model.sensors, k) is not None},
        controller=model.controller, plant=model.plant, recorder=model.recorder,
        source_text=source_text, path=path, raw=dict(data) if isinstance(data, dict) else {}, model=model,
    )
