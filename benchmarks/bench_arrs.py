"""Benchmark: the ARRS scenario in the one-process and process-per-node layouts, and the same
physics in one plain loop without messaging -- all in one run, with the ratios.

    python benchmarks/bench_arrs.py [--duration 300] [--layouts single,multi]

Prints steps per second and real-time factor of each, and the ratios to the plain loop.  The
ROADMAP's targets (1000x real time for the recorded graph) are read against these figures.
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "arrs.yaml"))
    ap.add_argument("--duration", type=float, default=300.0, help="simulated seconds (default 300)")
    ap.add_argument("--layouts", default="single,multi")
    args = ap.parse_args()

    from spacecraft_sim.scenario import load
    from spacecraft_sim.simulate import simulate
    from spacecraft_sim_nodes.runner import run

    scenario = load(args.scenario).with_overrides(duration=f"{args.duration} s")
    rows = []
    t0 = time.perf_counter()
    simulate(scenario)
    wall = time.perf_counter() - t0
    rows.append(("plain loop (no messaging)", scenario.steps, wall))
    for layout in [x for x in args.layouts.split(",") if x]:
        with tempfile.TemporaryDirectory() as tmp:
            res = run(scenario, Path(tmp) / "bag", layout=layout, progress=False)
            if not res.ok:
                print(f"{layout}: FAILED: {res.message}", file=sys.stderr)
                return 1
            rows.append((f"graph, {layout} layout, recorded", res.steps, res.wall_time))
    base = rows[0][2]
    print(f"ARRS, {scenario.duration:g} s simulated, step {scenario.step:g} s, "
          f"{len(scenario.torques)} torque sources")
    print(f"{'configuration':<36} {'steps':>7} {'wall s':>8} {'steps/s':>9} {'RT factor':>10} {'vs loop':>8}")
    for name, steps, wall in rows:
        print(f"{name:<36} {steps:>7} {wall:>8.2f} {steps / wall:>9.0f} {scenario.duration / wall:>9.1f}x "
              f"{base / wall:>7.3f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS of this process: {peak:.0f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
