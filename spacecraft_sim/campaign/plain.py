"""One campaign sample in the plain loop (:func:`spacecraft_sim.simulate.simulate`): the same
physics as the recorded graph, to the bit, without ROS -- each of the sample's runs in turn."""

from __future__ import annotations

from typing import Any

from .quantities import extract, from_trajectory, runs_needed
from .spec import CampaignSpec

MODE = "plain"


def run_sample(spec: CampaignSpec, index: int, workdir: str) -> dict[str, Any]:
    """Quantities of sample ``index`` (``workdir`` unused: the plain loop writes nothing)."""
    from ..simulate import simulate

    scenario = spec.scenario(index)
    runs = {name: from_trajectory(simulate(scenario, sources=sources), scenario)
            for name, sources in runs_needed(spec, scenario).items()}
    return extract(spec, scenario, runs)
