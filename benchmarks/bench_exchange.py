"""Benchmark: how long an exchange step can be before a held torque costs accuracy.

    python benchmarks/bench_exchange.py [--duration 2700] [--steps 1,2,5,10] [--hold linear_inertial]

For each exchange step, the ARRS scenario (all its torques) and its untorqued twin run in the plain
loop (``spacecraft_sim.simulate``, bit-identical to the recorded graph) with the integration step
kept at 0.1 s, so only the exchange changes.  Prints the wall time, the real-time factor and the
largest difference of the end deviations (delta-psi, delta-phi, delta-theta) from the 0.1 s exchange,
in arcsec, against the ROADMAP's 0.1 arcsec.  All figures come from the one run.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
AXES = ("d_psi", "d_phi", "d_theta")


def twin_deviations(scenario):
    """Deviations of the scenario from its untorqued twin (plain loop), and the wall time of both runs."""
    from spacecraft_sim.analysis.deviations import deviations
    from spacecraft_sim.simulate import simulate

    t0 = time.perf_counter()
    ref, torqued = simulate(scenario, sources=[]), simulate(scenario)
    wall = time.perf_counter() - t0
    return deviations(ref.t, torqued.q, ref.q), wall


def end_error_arcsec(dev, reference) -> float:
    """Largest difference of the end deviations (all three angles), arcsec."""
    from spacecraft_sim.constants import ARCSEC

    return max(abs(float(getattr(dev, a)[-1] - getattr(reference, a)[-1])) for a in AXES) / ARCSEC


def main() -> int:
    from spacecraft_sim.scenario import load

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "arrs.yaml"))
    ap.add_argument("--duration", type=float, default=2700.0,
                    help="simulated seconds (default 2700, the paper's 45 min)")
    ap.add_argument("--steps", default="1,2,5,10", help="exchange steps to try, s (comma-separated)")
    ap.add_argument("--hold", default="linear_inertial", help="plant.torque_hold of the long exchanges")
    args = ap.parse_args()

    base = load(args.scenario).with_overrides(duration=f"{args.duration} s", step="0.1 s", integration_step="0.1 s")

    fine, fine_wall = twin_deviations(base)
    print(f"ARRS, {args.duration:g} s simulated, RK4 at 0.1 s, {len(base.torques)} torque sources, hold {args.hold}")
    print(f"{'exchange s':>10} {'wall s':>8} {'RT factor':>10} {'max end error arcsec':>21}")
    print(f"{0.1:>10g} {fine_wall:>8.2f} {2 * args.duration / fine_wall:>9.0f}x {'(reference)':>21}")
    for step in (float(s) for s in args.steps.split(",") if s):
        scenario = base.with_overrides(step=f"{step} s", plant={"torque_hold": args.hold})
        dev, wall = twin_deviations(scenario)
        print(f"{step:>10g} {wall:>8.2f} {2 * args.duration / wall:>9.0f}x {end_error_arcsec(dev, fine):>21.3f}")
    print("(wall time and RT factor count both runs, torqued and untorqued; the plain loop has no messaging)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
