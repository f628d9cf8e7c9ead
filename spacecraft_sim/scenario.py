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

import yaml

from . import scenario_model as sm
from . import yamlsafe
from .scenario_estimator import Estimator, check_estimator
from .scenario_limits import check_integrable
from .scenario_model import ScenarioModel
from .scenario_run import RunSteps
from .schema import ScenarioError, validate
from .units import show


def _check_top(d: dict[str, Any]) -> None:
    """The checks across the top-level fields (after every section is valid)."""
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


@dataclass(frozen=True)
class Scenario(RunSteps):
    """A validated scenario, SI throughout."""

    name: str
    description: str
    epoch: str
    duration: float
    step: float
    integration_substeps: int
    seed: int
    orbit: sm.Orbit
    environment: sm.Environment
    spacecraft: sm.Spacecraft
    torques: sm.Torques
    """The torque sources given, in the order given: a mapping from names to typed sections."""
    sensors: sm.Sensors
    """The sensors given, in the order given: a mapping from names to typed sections."""
    controller: sm.Controller | None
    plant: sm.Plant
    recorder: sm.Recorder
    source_text: str = ""
    path: str = ""
    raw: dict[str, Any] = field(default_factory=dict, repr=False)
    estimator: Estimator | None = None
    model: ScenarioModel | None = field(default=None, repr=False, compare=False)
    """The validated typed tree (:class:`~spacecraft_sim.scenario_model.ScenarioModel`); the sections
    above are its sections."""

    @property
    def integration_step_ns(self) -> int:
        return self.step_ns // self.integration_substeps

    @property
    def record_every(self) -> int:
        """Integration steps between recorded samples (``recorder.record_step``; windowed exchange)."""
        rec = self.recorder.record_step
        return 1 if rec is None else max(1, round(rec * 1e9 / self.integration_step_ns))

    @classmethod
    def reload(cls, raw: dict[str, Any], *, source_text: str, path: str) -> Scenario:
        return from_dict(raw, source_text=source_text, path=path)


def from_dict(data: object, *, source_text: str = "", path: str = "") -> Scenario:
    if isinstance(data, dict) and data.get("kind") == "tether":  # seed 001's tether: its own graph
        from .scenario_tether import from_dict as tether_from_dict

        return tether_from_dict(data, source_text=source_text, path=path)  # type: ignore[return-value]
    if isinstance(data, dict) and data.get("kind") == "agena":  # seed 002's Agena with CMGs: its own graph
        from .scenario_agena import from_dict as agena_from_dict

        return agena_from_dict(data, source_text=source_text, path=path)  # type: ignore[return-value]
    model = validate(ScenarioModel, data)
    d = model.to_plain()
    _check_top(d)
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
            raise ScenarioError("spacecraft.surfaces",
                                f"missing (required by torques.{pressure}; 'arrs' for the built-in ARRS)")
    if d["controller"] is not None:
        if "magnetic_actuator" not in d["torques"]:
            raise ScenarioError("controller", "needs torques.magnetic_actuator (the coils it commands)")
        if d["controller"]["type"] != "external":
            for needed in ("magnetometer", "gyro"):
                if needed not in d["sensors"]:
                    raise ScenarioError(f"sensors.{needed}",
                                        f"missing (required by controller: {d['controller']['type']})")
                if abs(d["sensors"][needed]["rate"] * step - 1.0) > 1e-9:
                    raise ScenarioError(f"sensors.{needed}.rate",
                                        "must equal the exchange rate (the controller runs every step)")
            if "spinner_horizon" not in d["sensors"]:
                raise ScenarioError("sensors.spinner_horizon",
                                    f"missing (required by controller: {d['controller']['type']})")
    elif "magnetic_actuator" in d["torques"]:
        raise ScenarioError("torques.magnetic_actuator",
                            "needs a controller section (type: external for a user's node)")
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
        orbit=model.orbit,
        environment=model.environment,
        spacecraft=model.spacecraft,
        torques=model.torques,
        sensors=model.sensors,
        controller=model.controller,
        plant=model.plant,
        recorder=model.recorder,
        estimator=model.estimator,
        source_text=source_text,
        path=path,
        raw=dict(data) if isinstance(data, dict) else {},
        model=model,
    )


def _check_seed001(d: dict[str, Any]) -> None:
    """The electromagnet's options (seed 001): one initial attitude, a circular orbit for Eq. (1)'s
    orbit frame, a dipole along body y."""
    sc = d["spacecraft"]
    if (sc["initial"] is None) == (sc["initial_misalignment"] is None):
        raise ScenarioError("spacecraft.initial", "give exactly one of initial (a spinner) and initial_misalignment")
    circular = d["orbit"]["altitude"] is not None or (d["orbit"]["semi_major_axis"] is not None
                                                      and not d["orbit"]["eccentricity"])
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
    from datetime import UTC, timedelta

    from .timescales import parse_iso

    try:
        epoch = parse_iso(text)
    except ValueError:
        raise ScenarioError("epoch", f"{show(text)} is not an ISO-8601 UTC time like 2026-03-21T03:00:00Z") from None
    lo, hi = EPOCH_YEARS
    ephemeris = f"must lie within {lo}-{hi} (the span of the sun's ephemeris, erfa.epv00)"
    if not lo <= epoch.year < hi:  # checked first: near the calendar's ends the sums below overflow
        raise ScenarioError("epoch", f"the run (from {epoch.date()}) {ephemeris}")
    epoch = epoch.astimezone(UTC)
    end = epoch + timedelta(seconds=duration)
    if not (epoch.year >= lo and end.year < hi):
        raise ScenarioError("epoch", f"the run ({epoch.date()} to {end.date()}) {ephemeris}")
    lo, hi = IGRF_YEARS
    if field_model in ("igrf", "dipole", "centred_dipole") and not (epoch.year >= lo and end.year < hi):
        raise ScenarioError(
            "epoch", f"the run ({epoch.date()} to {end.date()}) must lie within IGRF-14's {lo}-{hi} "
            f"for magnetic_field: {field_model}"
        )


def json_schema() -> dict[str, Any]:
    """The JSON Schema of a scenario file of any kind (spinner, ``kind: agena``, ``kind: tether``), for
    editors: ``spacecraft-sim schema > scenario.schema.json`` (``scenarios/scenario.schema.json``).
    It checks the structure, the keys and the kinds of values; the units, ranges and checks across
    fields are the loader's (a quantity is a number or a text there)."""
    from pydantic import TypeAdapter

    from .scenario_agena import AgenaModel
    from .scenario_tether import TetherModel

    schema = TypeAdapter(ScenarioModel | AgenaModel | TetherModel).json_schema()
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "spacecraft_sim scenario",
            **schema}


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
        raise ScenarioError("", f"not valid YAML at line {line}: character #x{exc.character:04x} "
                                "is not allowed") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None)
        raise ScenarioError("", f"not valid YAML{where}" + (f": {problem}" if problem else "")) from None
    if not isinstance(data, dict):
        raise ScenarioError("", "a scenario is a YAML mapping (name, epoch, duration, step, orbit, ...)")
    return from_dict(data, source_text=text, path=path)
