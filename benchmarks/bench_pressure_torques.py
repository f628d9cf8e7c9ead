"""Microseconds per call of the solar and aerodynamic pressure torques on the ARRS (seed 000).

    PYTHONPATH=. python benchmarks/bench_pressure_torques.py

A 45 minute run at 10 Hz calls each model 27 000 times.  CPU time (``time.process_time``), best of
three passes of 300 calls with the sun 45 degrees above the spin plane (turning with the spin) and the
flow within 5 degrees of it.
"""

from __future__ import annotations

import math
import time

import numpy as np

from spacecraft_sim.surfaces import arrs_surface_model
from spacecraft_sim.torques.aerodynamic import aerodynamic_torque
from spacecraft_sim.torques.solar_pressure import SolarTorqueTable, solar_pressure_torque


def per_call(f, args, passes: int = 3) -> float:
    best = math.inf
    for _ in range(passes):
        t0 = time.process_time()
        for a in args:
            f(*a)
        best = min(best, (time.process_time() - t0) / len(args))
    return best * 1e6


def main() -> None:
    az = np.linspace(0.0, 2.0 * math.pi, 300)
    el = math.radians(45.0)
    aoa = math.radians(5.0) * np.sin(np.linspace(0.0, 6.0, 300))
    om = np.array([0.0, 0.314, 0.0])
    for circular in (False, True):
        m = arrs_surface_model(circular=circular)
        sun = [(np.array([math.cos(el) * math.cos(a), math.sin(el), -math.cos(el) * math.sin(a)]), 4.788e-6, m)
               for a in az]
        air = [(-7612.6 * np.array([math.cos(b) * math.cos(a), math.sin(b), -math.cos(b) * math.sin(a)]), 6.967e-13, m)
               for a, b in zip(az, aoa, strict=True)]
        table = SolarTorqueTable(m, el, 360)
        print(f"{m.name:16s} solar {per_call(solar_pressure_torque, sun):7.0f} us   "
              f"table {per_call(table, [s[:2] for s in sun]):5.1f} us   "
              f"aero {per_call(aerodynamic_torque, air):7.0f} us   "
              f"aero+dissipative {per_call(lambda u, r, mm: aerodynamic_torque(u, r, mm, om, True), air):7.0f} us")


if __name__ == "__main__":
    main()
