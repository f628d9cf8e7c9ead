"""The scenario's ``estimator:`` section (issue 12): the attitude estimator node on the mappers'
transits, and what its vehicle model carries.

    estimator:
      torques: all five        # a subset of seed 000's: none, 1+2, 1+2+5, all five; or source names, comma-separated
      eddy_model: sphere       # optional: overrides torques.eddy_current.model in the estimator's model
      estimate: eddy_k         # optional, comma-separated: eddy_k, residual_moment (the coefficients in the state)
      initial_attitude_sigma: 0.1 deg   # the prior, 1 sigma per axis (the start is drawn from it)
      initial_rate_sigma: 1e-4 rad/s
      parameter_sigma: 0.1     # estimated coefficients: 1 sigma relative to the nominal value
      process_noise: 1e-18 rad^2/s^3    # white angular acceleration

Needs ``plant.exchange: stages`` (transits at every integration step) and a star mapper.
"""

import math
from typing import Annotated, Any, Literal

from pydantic import model_validator

from .schema import CHOICE, TEXT, Q, ScenarioError, Section, run_check

SOURCES = ("residual_magnetic", "eddy_current", "gravity_gradient", "aerodynamic", "solar_pressure")
"""Seed 000's torques 1..5 in the paper's numbering (1 residual magnetic, 2 eddy current, 3 gravity
gradient, 4 aerodynamic, 5 solar pressure)."""

SUBSETS: dict[str, tuple[str, ...]] = {
    "none": (),
    "1+2": ("residual_magnetic", "eddy_current"),
    "1+2+5": ("residual_magnetic", "eddy_current", "solar_pressure"),
    "all five": SOURCES,
}
"""The torque subsets of the issue and of seed 000's Table 3 (the estimator's vehicle model,
:mod:`spacecraft_sim.determination.model`, reads them from here)."""
PARAMETERS = ("eddy_k", "residual_moment")
"""Coefficients the estimator can estimate: ``eddy_k`` (1 state, sphere model), ``residual_moment`` (3)."""


def torque_subset(text: str) -> tuple[str, ...]:
    """The torque sources an ``estimator.torques`` text names (a subset name or source names)."""
    if text in SUBSETS:
        return SUBSETS[text]
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    return tuple(s for s in SOURCES if s in names)


def _names(text: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in text.split(",") if n.strip())


def _check(path: str, d: dict[str, Any]) -> None:
    if d["torques"] not in SUBSETS:
        bad = [n for n in _names(d["torques"]) if n not in SOURCES]
        if bad or not _names(d["torques"]):
            raise ScenarioError(f"{path}.torques", f"{d['torques']!r}: a subset ({', '.join(SUBSETS)}) or "
                                f"comma-separated sources ({', '.join(SOURCES)})")
    bad = [n for n in _names(d["estimate"]) if n not in PARAMETERS]
    if bad:
        raise ScenarioError(f"{path}.estimate", f"{bad[0]!r} is not one of {', '.join(PARAMETERS)}")
    subset = torque_subset(d["torques"])
    est = _names(d["estimate"])
    if "eddy_k" in est and "eddy_current" not in subset:
        raise ScenarioError(f"{path}.estimate", "eddy_k needs eddy_current in estimator.torques")
    if "residual_moment" in est and "residual_magnetic" not in subset:
        raise ScenarioError(f"{path}.estimate", "residual_moment needs residual_magnetic in estimator.torques")


class Estimator(Section):
    """the attitude estimator on the mappers' transits (issue 12): its model's torque subset, the
    estimated coefficients, the prior."""

    torques: Annotated[str, TEXT] = "all five"
    eddy_model: Annotated[Literal["sphere", "three_coefficient"], CHOICE] | None = None
    estimate: Annotated[str, TEXT] = ""
    initial_attitude_sigma: Annotated[float, Q("rad", lo=0.0, lo_open=True, hi=math.pi, display="deg")] = \
        math.radians(0.1)
    initial_rate_sigma: Annotated[float, Q("rad/s", lo=0.0, lo_open=True, hi=1.0)] = 1e-4
    parameter_sigma: Annotated[float, Q("", lo=0.0, lo_open=True, hi=10.0)] = 0.1
    process_noise: Annotated[float, Q("rad**2/s**3", lo=0.0, hi=1.0)] = 1e-18

    @model_validator(mode="after")
    def _check(self) -> "Estimator":
        run_check(_check, self)
        return self


def check_estimator(d: dict[str, Any]) -> None:
    """What the estimator needs from the rest of the scenario."""
    if d.get("estimator") is None:
        return
    if d["plant"]["exchange"] != "stages":
        raise ScenarioError("estimator",
                            "needs plant.exchange: stages (the mappers' transits at every integration step)")
    if "star_mapper" not in d["sensors"]:
        raise ScenarioError("sensors.star_mapper", "missing (required by estimator)")
    missing = [s for s in torque_subset(d["estimator"]["torques"]) if s not in d["torques"]]
    if missing:
        raise ScenarioError("estimator.torques",
                            f"{missing[0]} is not among the scenario's torques (its coefficients come from there)")
    est = _names(d["estimator"]["estimate"])
    model = d["estimator"]["eddy_model"] or (d["torques"].get("eddy_current") or {}).get("model")
    if "eddy_k" in est and model != "sphere":
        raise ScenarioError("estimator.estimate", "eddy_k is estimated with the sphere eddy model")
