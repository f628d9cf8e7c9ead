"""Benchmark: the ARRS scenario in the one-process and process-per-node layouts, and the same
physics in one plain loop without messaging -- all in one run, with the ratios.

    python benchmarks/bench_arrs.py [--duration 300] [--layouts single,multi]
    python benchmarks/bench_arrs.py --memory [--memory-step 1.0]

Prints steps per second and real-time factor of each, and the ratios to the plain loop.  The
ROADMAP's targets (1000x real time for the recorded graph) are read against these figures.
``--memory`` records 1 and 24 simulated hours (one process, streaming bag) and prints the peak
resident memory of each run: flat memory means the bag is streamed, never held.  A 0.1 s step
makes 24 h take ~20 min here; ``--memory-step 1.0`` (the default) makes it ~3 min with the same
per-message memory behaviour.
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
    ap.add_argument("--memory", action="store_true", help="peak memory at 1 and 24 simulated hours")
    ap.add_argument("--memory-step", type=float, default=1.0, help="exchange step of the memory runs, s")
    args = ap.parse_args()
    if args.memory:
        return memory(args.scenario, args.memory_step)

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
    # One exchange carrying many integration steps (the ROADMAP's road to 1000x): 1 s exchange,
    # 0.1 s RK4, torques held linear in the inertial frame; accuracy against the 0.1 s run.
    from bench_exchange import end_error_arcsec, twin_deviations

    long = scenario.with_overrides(step="1 s", integration_step="0.1 s", plant={"torque_hold": "linear_inertial"})
    with tempfile.TemporaryDirectory() as tmp:
        res = run(long, Path(tmp) / "bag", layout="single", progress=False)
    rows.append(("graph, single, 1 s exchange x10 RK4", res.steps, res.wall_time))
    err = end_error_arcsec(twin_deviations(long)[0], twin_deviations(scenario)[0])
    base = rows[0][2]
    print(f"ARRS, {scenario.duration:g} s simulated, step {scenario.step:g} s, "
          f"{len(scenario.torques)} torque sources")
    print(f"{'configuration':<36} {'steps':>7} {'wall s':>8} {'steps/s':>9} {'RT factor':>10} {'vs loop':>8}")
    for name, steps, wall in rows:
        print(f"{name:<36} {steps:>7} {wall:>8.2f} {steps / wall:>9.0f} {scenario.duration / wall:>9.1f}x "
              f"{base / wall:>7.3f}")
    print(f"1 s exchange: end deviations within {err:.3f} arcsec of the 0.1 s exchange "
          f"({len(scenario.torques)} torques, {scenario.duration:g} s)")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS of this process: {peak:.0f} MiB")
    return 0


def memory(scenario_path: str, step: float) -> int:
    import subprocess

    import psutil
    import yaml

    rows = []
    for hours in (1, 24):
        with tempfile.TemporaryDirectory() as tmp:
            d = yaml.safe_load(Path(scenario_path).read_text())
            d.update(duration=f"{hours} h", step=f"{step} s", integration_step=f"{step / 10} s")
            path = Path(tmp) / "scenario.yaml"
            path.write_text(yaml.safe_dump(d))
            cmd = [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(path), "--bag", f"{tmp}/bag", "--no-progress"]
            t0 = time.perf_counter()
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            ps, peak = psutil.Process(proc.pid), 0
            while proc.poll() is None:
                try:
                    peak = max(peak, ps.memory_info().rss)
                except psutil.Error:
                    pass
                time.sleep(0.25)
            out = proc.stdout.read() if proc.stdout else ""
            if proc.returncode != 0:
                print(out, file=sys.stderr)
                return 1
            bag_mb = sum(f.stat().st_size for f in Path(f"{tmp}/bag").iterdir()) / 2**20
            rows.append((hours, peak / 2**20, bag_mb, time.perf_counter() - t0))
    print(f"memory, ARRS recorded in one process, step {step:g} s")
    print(f"{'simulated':>10} {'peak RSS MiB':>13} {'bag MiB':>9} {'wall s':>8}")
    for hours, peak, bag_mb, wall in rows:
        print(f"{hours:>8} h {peak:>13.0f} {bag_mb:>9.0f} {wall:>8.0f}")
    print(f"ratio of peak RSS, 24 h / 1 h: {rows[1][1] / rows[0][1]:.2f} (bag grew {rows[1][2] / rows[0][2]:.0f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
