"""Tether scenarios (``kind: tether``): seed 001's second note (Eades), a subsatellite on a
massless extensible tether from a station in a circular orbit, in the orbit plane.

Read by :func:`spacecraft_sim.scenario.from_dict` when the top level says ``kind: tether``; the
same bounds and the same one-error-per-problem rule as every scenario (``spacecraft_sim.schema``).
See ``scenarios/tether.yaml`` for a commented example.  The graph is its own (``nodes/graph_tether``):
the tether plant (``/clock``, ``/tether/state``), the tension controller (``/control/tension``) and
the recorder.
"""

import math
from dataclasses import dataclass, field
from typing import Annotated, Any, ClassVar, Literal

from pydantic import Field

from . import tether as te
from .constants import MU_EARTH, R_EARTH
from .scenario_model import Sensors, Torques
from .scenario_run import RunSteps
from .schema import CHOICE, FLAG, TEXT, Int, Q, ScenarioError, Section, validate

Angle = Annotated[float, Q("angle", lo=-2 * math.pi, hi=2 * math.pi, display="deg")]
Mass = Annotated[float, Q("kg", lo=0.0, lo_open=True)]
Length = Annotated[float, Q("m", lo=0.0, lo_open=True, display="km")]


class Station(Section):
    """m1 on a circular orbit of radius r1 = R_earth + altitude."""

    mass: Mass
    altitude: Length
    gravitational_parameter: Annotated[float, Q("m**3/s**2", lo=0.0, lo_open=True)] = MU_EARTH


class Subsatellite(Section):
    mass: Mass


class TetherSpec(Section):
    """l from the station, theta from the local vertical (up) toward along-track."""

    max_length: Length
    initial_length: Length
    initial_angle: Angle
    # default: on the law of Eq. (10) at the initial angle, l_dot = K_sigma(theta0) n l0
    initial_length_rate: Annotated[float, Q("m/s")] | None = None
    initial_angle_rate: Annotated[float, Q("rad/s", display="deg/s")] = 0.0


class TetherController(Section):
    """angle_hold: the tension law of Eq. (8) for the angle (the note's theta); external: a user's
    node on /control/tension."""

    type: Annotated[Literal["angle_hold", "external"], CHOICE]
    angle: Angle


class TetherPlant(Section):
    # linear: the tension extrapolated from the last two commands across a step (second order, as
    # plant.torque_hold: linear); zoh: held constant
    tension_hold: Annotated[Literal["linear", "zoh"], CHOICE] = "linear"
    input_timeout: Annotated[float, Q("s", lo=0.0, lo_open=True)] = 20.0
    exchange: ClassVar[str] = "held"  # what the runner reads of every plant: one exchange per step


class TetherRecorder(Section):
    enabled: Annotated[bool, FLAG] = True
    chunk_size: Annotated[int, Int(4096, 1 << 30)] = 262144
    windows: ClassVar[str] = "all"  # what the runner reads of every recorder: every message is in the bag
    record_step: ClassVar[None] = None


class TetherModel(Section):
    """A tether scenario (``kind: tether``)."""

    kind: Annotated[Literal["tether"], CHOICE]
    name: Annotated[str, TEXT]
    description: Annotated[str, TEXT] = ""
    duration: Annotated[float, Q("s", lo=0.0, lo_open=True, hi=365 * 86400.0)]
    step: Annotated[float, Q("s", lo=0.0, lo_open=True)]
    integration_step: Annotated[float, Q("s", lo=0.0, lo_open=True)] | None = None
    station: Station
    subsatellite: Subsatellite
    tether: TetherSpec
    controller: TetherController
    plant: TetherPlant = Field(default_factory=TetherPlant)
    recorder: TetherRecorder = Field(default_factory=TetherRecorder)


@dataclass(frozen=True)
class TetherScenario(RunSteps):
    """A validated tether scenario, SI throughout; the attributes the runner and the CLI read
    (``step_ns``, ``steps``, ``end_ns``, ``plant``, ``recorder``, ``controller``, ...) as for a
    :class:`~spacecraft_sim.scenario.Scenario`."""

    name: str
    description: str
    duration: float
    step: float
    integration_substeps: int
    station: Station
    subsatellite: Subsatellite
    tether: TetherSpec
    controller: TetherController
    plant: "TetherPlant"
    recorder: "TetherRecorder"
    source_text: str = ""
    path: str = ""
    raw: dict[str, Any] = field(default_factory=dict, repr=False)
    kind: str = "tether"
    torques: Torques = field(default_factory=Torques)  # none of the rigid-body graph's sources
    sensors: Sensors = field(default_factory=Sensors)  # none of the rigid-body graph's sensors
    model: TetherModel | None = field(default=None, repr=False, compare=False)  # the validated typed tree

    @property
    def integration_step_ns(self) -> int:
        return self.step_ns // self.integration_substeps

    @property
    def orbit_radius(self) -> float:
        """``r1``, m."""
        return R_EARTH + self.station.altitude

    @property
    def orbit_rate(self) -> float:
        """``phi1_dot = (mu / r1^3)^(1/2)``, rad/s."""
        return math.sqrt(self.station.gravitational_parameter / self.orbit_radius**3)

    @property
    def reduced_mass(self) -> float:
        return te.reduced_mass(self.station.mass, self.subsatellite.mass)

    @property
    def max_length(self) -> float:
        return self.tether.max_length

    @property
    def lambda_max(self) -> float:
        """``lambda_m = l_max / r1``."""
        return self.max_length / self.orbit_radius

    def initial_rates(self) -> tuple[float, float]:
        """``(l_dot, theta_dot)`` at the start, m/s and rad/s."""
        t = self.tether
        l_dot = t.initial_length_rate
        if l_dot is None:
            l_dot = float(te.k_sigma(t.initial_angle)) * self.orbit_rate * t.initial_length
        return l_dot, t.initial_angle_rate

    @classmethod
    def reload(cls, raw: dict[str, Any], *, source_text: str, path: str) -> "TetherScenario":
        return from_dict(raw, source_text=source_text, path=path)


def from_dict(data: object, *, source_text: str = "", path: str = "") -> TetherScenario:
    model = validate(TetherModel, data)
    d = model.to_plain()
    if d["step"] > d["duration"]:
        raise ScenarioError("step", f"{d['step']} s is larger than the duration {d['duration']} s")
    if round(d["step"] * 1e9) < 1000:
        raise ScenarioError("step", "must be at least 1 microsecond")
    integ = d["integration_step"] or d["step"]
    sub = d["step"] / integ
    if integ > d["step"] or abs(sub - round(sub)) > 1e-9 * sub:
        raise ScenarioError("integration_step", "must divide step into a whole number of integration steps")
    t = d["tether"]
    if t["initial_length"] > t["max_length"]:
        raise ScenarioError("tether.initial_length", "must be at most tether.max_length")
    r1 = R_EARTH + d["station"]["altitude"]
    if t["max_length"] >= 0.1 * r1:
        raise ScenarioError("tether.max_length", f"must be below a tenth of the orbit radius ({0.1 * r1:.0f} m): "
                            "Eqs. (7)-(10) are first order in l / r1")
    return TetherScenario(
        name=d["name"], description=d["description"], duration=d["duration"], step=d["step"],
        integration_substeps=max(1, round(sub)), station=model.station, subsatellite=model.subsatellite,
        tether=model.tether, controller=model.controller, plant=model.plant, recorder=model.recorder,
        source_text=source_text, path=path, raw=dict(data) if isinstance(data, dict) else {}, model=model,
    )
