"""Step convergence of the Agena plant with the full environment (seed 002, Table 2 at 300 nmi).

Slow: 3 orbits by default, the issue's 30 with ``SCSIM_FULL=1``."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from spacecraft_sim.agena import AgenaPlant, table2_typical
from spacecraft_sim.agena.environment import EnvironmentTorque, OrbitEnvironment

ORBITS = 30 if os.environ.get("SCSIM_FULL") == "1" else 3


@pytest.mark.slow
def test_halving_the_step_changes_the_angles_by_less_than_1e_4_deg():
    craft = table2_typical(300)
    plant = AgenaPlant(craft)
    n20 = math.ceil(ORBITS * craft.orbit.period / 20.0)
    out = {}
    for h in (20.0, 10.0):
        n = int(n20 * 20.0 / h)
        env = OrbitEnvironment.build(plant, n * h + 100.0, 0.5 * h)
        _, xs = plant.propagate(0.0, plant.nominal_state(), h, n, EnvironmentTorque(craft, env), every=int(100.0 / h))
        out[h] = np.degrees(np.column_stack([plant.angles(xs), xs[:, 7:]]))
    assert np.abs(out[20.0]).max() > 0.5  # the craft librates by degrees
    assert np.abs(out[20.0] - out[10.0]).max() < 1e-4  # achieved < 8e-7 deg over 30 orbits
