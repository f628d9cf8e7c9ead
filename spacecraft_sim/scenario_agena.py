"""Agena scenarios (``kind: agena``): seed 002's gravity-gradient Agena with a vee of CMGs, its
environment, sensors and the magnetic-compensation controller, on a graph of its own.

Read by :func:`spacecraft_sim.scenario.from_dict` when the top level says ``kind: agena``.  The
numbers are written in the paper's units (slug ft^2, ft lb s, ft lb/oersted, ft^3, nmi, 1e-5 ft lb)
and converted **once** here (``spacecraft_sim.units``; ``oersted``/``Oe`` read as gauss, as
:mod:`spacecraft_sim.agena.parameters` does).  One error per bad field, naming it
(``spacecraft_sim.schema``).  See ``scenarios/agena_typical_300nmi.yaml`` for a commented example;
the graph: ``nodes/graph_agena.py``, the contract: ``msgs_doc/topics/agena.md``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import yaml

from .agena.parameters import CMG, Craft, OrbitSpec, SolarSeries
from .constants import MU_EARTH, R_EARTH
from .schema import Arr, Choice, Flag, Int, Q, ScenarioError, Section, Text, default, optional, required

ANGLE = dict(unit="rad", display="deg")
SOURCES = ("aerodynamic", "solar_series", "residual_magnetic")
"""The environment torque sources of this graph, each a node ``torque_<source>`` on ``/torque/<source>``."""
SENSORS = ("horizon", "gimbals", "sun_yaw")
CONTROLLERS = ("compensation", "none", "external")
_OERSTED = re.compile(r"\b(oersted|Oe)\b")


@dataclass(frozen=True)
class Moment(Arr):
    """An array of magnetic moments; the paper's ft-lb/oersted is read with oersted as gauss (vacuum)."""

    def parse(self, path: str, value: object) -> np.ndarray:
        if isinstance(value, dict) and isinstance(value.get("unit"), str):
            value = {**value, "unit": _OERSTED.sub("gauss", value["unit"])}
        return super().parse(path, value)


@dataclass(frozen=True)
class Items:
    """A list of sections (the CMGs), ``lo`` to ``hi`` entries."""

    section: Section
    lo: int = 1
    hi: int = 8

    def parse(self, path: str, value: object) -> list[dict[str, Any]]:
        if not isinstance(value, list) or not self.lo <= len(value) <= self.hi:
            raise ScenarioError(path, f"expected a list of {self.lo} to {self.hi} entries")
        return [self.section.parse(f"{path}[{i}]", v) for i, v in enumerate(value)]


SERIES_AXIS = Section({
    "constant": default(Q("N*m"), 0.0),
    "cos": default(Arr("N*m", (3,)), [0.0, 0.0, 0.0]),
    "sin": default(Arr("N*m", (3,)), [0.0, 0.0, 0.0]),
}, doc="c0 + sum_n (cos_n cos(n w0 t) + sin_n sin(n w0 t)), n = 1..3, t from the ascending node")


def _sensor(noise: float, interval: float) -> Section:
    return Section({
        "noise_std": default(Q(lo=0.0, hi=math.radians(10.0), **ANGLE), noise),
        "interval": default(Q("s", lo=0.0, lo_open=True, hi=86400.0), interval),
    })


AGENA_TOP = Section({
    "kind": required(Choice(("agena",))),
    "name": required(Text()),
    "description": default(Text(), ""),
    "epoch": default(Text(), "2026-03-20T00:00:00Z"),
    # duration: seconds, or orbits (duration wins when both are given: --duration sets it)
    "duration": optional(Q("s", lo=0.0, lo_open=True, hi=365 * 86400.0)),
    "orbits": optional(Q(lo=0.0, lo_open=True, hi=1000.0)),
    "step": required(Q("s", lo=0.01, hi=600.0)),
    "seed": default(Int(lo=0, hi=2**31 - 1), 0),
    "craft": required(Section({
        "inertia": required(Arr("kg*m**2", (3,), limit=1e7)),
        # I_xy, I_xz, I_yz = integral(x y dm) ...; the tensor carries their negatives
        "products_of_inertia": default(Arr("kg*m**2", (3,), limit=1e7), [0.0, 0.0, 0.0]),
        "magnetic_moment": default(Moment("A*m**2", (3,), limit=1e4), [0.0, 0.0, 0.0]),
        "area_moment": default(Arr("m**3", (3,), limit=1e4), [0.0, 0.0, 0.0]),
        "drag_coefficient": default(Q(lo=0.0, hi=10.0), 2.0),
    })),
    "cmgs": required(Items(Section({
        "h": required(Q("N*m*s", lo=0.0, lo_open=True, hi=1e4)),
        "beta": required(Q(lo=0.0, hi=math.pi / 2, hi_open=True, **ANGLE)),
        "damping": required(Q("N*m*s", lo=0.0, lo_open=True, hi=1e4)),
        "side": required(Choice(("CMG1", "CMG2"))),
        "spring": default(Q("N*m", lo=0.0, hi=1e4), 0.0),
        # the torque-generator command; absent: Eq. (13), -omega_0 h sin(beta)
        "tau": optional(Q("N*m", lo=-10.0, hi=10.0)),
        # or a torque-generator drift added to Eq. (13) (Table 3's "torque generator and drift")
        "tau_offset": optional(Q("N*m", lo=-10.0, hi=10.0)),
    }), lo=1, hi=8)),
    "orbit": required(Section({
        "altitude": optional(Q("m", lo=100e3, hi=1000e3, display="km")),
        "orbit_rate": optional(Q("rad/s", lo=1e-4, hi=2e-3)),
        "eccentricity": default(Q(lo=0.0, hi=0.1), 0.0),
        "inclination": required(Q(lo=0.0, hi=math.pi, **ANGLE)),
        "raan": default(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE), 0.0),
        "argument_of_perigee": default(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE), 0.0),
        "true_anomaly": default(Q(lo=-2 * math.pi, hi=2 * math.pi, **ANGLE), 0.0),
    }, doc="altitude (mean: a = R_E + altitude) or orbit_rate (a = (mu / w0^2)^(1/3)), not both")),
    "solar_series": default(Section({
        "x": default(SERIES_AXIS, {}), "y": default(SERIES_AXIS, {}), "z": default(SERIES_AXIS, {}),
    }), {}),
    "environment": default(Section({
        "magnetic_field": default(Choice(("igrf", "dipole")), "igrf"),
        "bulge_exponent": default(Q(lo=2.0, hi=6.0), 6.0),
    }), {}),
    "torques": default(Section({s: default(Flag(), True) for s in SOURCES}), {}),
    "initial": default(Section({
        "roll": default(Q(lo=-math.pi, hi=math.pi, **ANGLE), 0.0),
        "pitch": default(Q(lo=-math.pi / 2, hi=math.pi / 2, **ANGLE), 0.0),
        "yaw": default(Q(lo=-math.pi, hi=math.pi, **ANGLE), 0.0),
        "rate": default(Arr("rad/s", (3,), limit=0.1), [0.0, 0.0, 0.0]),
    }, doc="3-2-1 angles from the orbit frame, body rate relative to it; gimbals at null"), {}),
    "sensors": default(Section({
        "horizon": default(_sensor(math.radians(0.05), 30.0), {}),
        "gimbals": default(_sensor(math.radians(0.05), 30.0), {}),
        "sun_yaw": optional(_sensor(math.radians(0.05), 300.0)),
    }), {}),
    "controller": required(Section({
        "type": required(Choice(CONTROLLERS)),
        "data_start": default(Q(lo=0.0, hi=100.0), 8.0),  # orbits before the data orbit (free librations decay)
        "horizon_orbits": default(Int(lo=1, hi=60), 3),
        "model_step": default(Q("s", lo=0.1, hi=600.0), 10.0),
        "weights": default(Arr("", (3,), limit=100.0), [1.0, 1.0, 1.0]),
    }, doc="compensation: one orbit of data from data_start (orbits), identify, command; none: zero "
           "dipole (the baseline); external: a user's node on /control/dipole and /control/gimbal_torque")),
    "plant": default(Section({
        "torque_hold": default(Choice(("linear", "zoh")), "linear"),
        "input_timeout": default(Q("s", lo=0.0, lo_open=True), 120.0),
    }), {}),
    "recorder": default(Section({
        "enabled": default(Flag(), True),
        "chunk_size": default(Int(lo=4096, hi=1 << 30), 262144),
    }), {}),
})


@dataclass(frozen=True)
class AgenaScenario:
    """A validated Agena scenario, SI; the attributes the runner and the CLI read (``step_ns``,
    ``steps``, ``end_ns``, ``plant``, ``recorder``, ``controller``, ...) as for a Scenario."""

    name: str
    description: str
    craft: Craft
    step: float
    duration: float
    seed: int
    environment: dict[str, Any]
    sources: tuple[str, ...]
    initial: dict[str, Any]
    agena_sensors: dict[str, dict[str, Any]]
    controller: dict[str, Any]
    plant: dict[str, Any]
    recorder: dict[str, Any]
    source_text: str = ""
    path: str = ""
    raw: dict[str, Any] = field(default_factory=dict, repr=False)
    kind: str = "agena"
    torques: dict[str, Any] = field(default_factory=dict)  # none of the rigid-body graph's sources
    sensors: dict[str, Any] = field(default_factory=dict)  # none of the rigid-body graph's sensors
    integration_step_ns: int = 0
    record_every: int = 1

    @property
    def step_ns(self) -> int:
        return round(self.step * 1e9)

    @property
    def steps(self) -> int:
        return math.floor(self.duration * 1e9 / self.step_ns + 1e-9)

    @property
    def end_ns(self) -> int:
        return self.steps * self.step_ns

    @property
    def period(self) -> float:
        return self.craft.orbit.period

    def sample_every(self, sensor: str) -> int:
        """Exchange steps between two samples of ``sensor``."""
        return round(self.agena_sensors[sensor]["interval"] / self.step)

    def with_overrides(self, **changes: Any) -> AgenaScenario:
        raw = dict(self.raw)
        raw.update(changes)
        text = yaml.safe_dump(raw, sort_keys=False) if changes else self.source_text
        return from_dict(raw, source_text=text, path=self.path)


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
    d = AGENA_TOP.parse("", data)
    try:
        from .timescales import parse_epoch

        parse_epoch(d["epoch"])
    except (ValueError, TypeError) as exc:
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
        if len(craft.cmgs) % 2:
            raise ScenarioError("cmgs", "the identification (Eqs. 14-16) works on vee pairs: an even number")
        need = (ctl["data_start"] + 1.0) * craft.orbit.period + sensors["horizon"]["interval"]
        if duration < need:
            raise ScenarioError("controller.data_start", f"the run ({duration:g} s) ends before the data orbit "
                                f"does ({need:g} s)")
    return AgenaScenario(
        name=d["name"], description=d["description"], craft=craft, step=step, duration=duration, seed=d["seed"],
        environment=d["environment"], sources=tuple(s for s in SOURCES if d["torques"][s]), initial=d["initial"],
        agena_sensors=sensors, controller=ctl, plant={**d["plant"], "exchange": "held"},
        recorder={**d["recorder"], "windows": "all", "record_step": None},
        source_text=source_text, path=path, raw=dict(data) if isinstance(data, dict) else {},
    )
