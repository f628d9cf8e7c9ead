"""Benchmark: ARRS, recorded, in every layout and window, against the plain loop and Basilisk -- in one run.

    python benchmarks/bench_arrs.py [--duration 2700] [--windows 0.1,1,10,60] [--layouts single,multi]
                                    [--sources all|a,b,...] [--no-before] [--no-basilisk]
    python benchmarks/bench_arrs.py --memory [--memory-step 1.0]

Rows, each timed here and now: Basilisk 2.12 on the same rigid spinner (gravity gradient and a
residual dipole in a centred-dipole field; ``pip install -e '.[bench]'``); the per-step exchange of
before the windowed one (plain loop, and the one-process graph, torques held across a 0.1 s
exchange); the windowed plain loop; the recorded graph with the windowed exchange (``plant.exchange:
stages``) in one process and one process per node for each window.  For every run: wall time,
real-time factor, the ratio to Basilisk, and its accuracy -- the largest difference, over the
Table 2 marks (5, 10, ..., 45 min) and the three 3-1-2 angles, between its deviations from the
untorqued twin (at the run's RK4 step) and those of a converged reference (plain loop, RK4 at
0.01 s, against its own twin), in arcsec: the "all torques" column of Table 2.  Wall times are the
graph's own (start to the last step, start-up excluded; the process start-up is printed apart).

``--memory`` records 1 and 24 simulated hours (one process, streaming bag; samples every 1 s and
the window messages left out, so that 24 h stay a few hundred MiB on disk) and prints the peak
resident memory of each run: flat memory means the bag is streamed, never held.
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
MARKS_MIN = tuple(range(5, 46, 5))


def table2_error(t, q, twin_t, twin_q, ref_dev) -> float:
    """Largest |deviation - reference deviation| at the Table 2 marks (arcsec)."""
    from spacecraft_sim.analysis.deviations import deviations
    from spacecraft_sim.constants import ARCSEC

    idx = [int(np.argmin(np.abs(t - 60.0 * m))) for m in MARKS_MIN if 60.0 * m <= t[-1] + 1e-9]
    jdx = [int(np.argmin(np.abs(twin_t - t[i]))) for i in idx]
    dev = deviations(t[idx], q[idx], twin_q[jdx])
    return max(float(np.max(np.abs(getattr(dev, a) - getattr(ref_dev, a)[: len(idx)])))
               for a in ("d_theta", "d_phi", "d_psi")) / ARCSEC


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "arrs.yaml"))
    ap.add_argument("--duration", type=float, default=2700.0,
                    help="simulated seconds (default 2700, the paper's 45 min)")
    ap.add_argument("--windows", default="0.1,1,10,60", help="windows of the windowed exchange, s")
    ap.add_argument("--layouts", default="single,multi")
    ap.add_argument("--sources", default="all", help="torque sources (default: all of the scenario)")
    ap.add_argument("--no-before", action="store_true", help="skip the per-step exchange rows")
    ap.add_argument("--no-basilisk", action="store_true")
    ap.add_argument("--memory", action="store_true", help="peak memory at 1 and 24 simulated hours")
    ap.add_argument("--memory-step", type=float, default=60.0, help="window of the memory runs, s")
    args = ap.parse_args()
    if args.memory:
        return memory(args.scenario, args.memory_step)

    from spacecraft_sim.analysis.bags import load_run
    from spacecraft_sim.analysis.deviations import deviations
    from spacecraft_sim.scenario import load
    from spacecraft_sim.simulate import simulate
    from spacecraft_sim_nodes.runner import run

    base = load(args.scenario).with_overrides(duration=f"{args.duration} s", integration_step="0.1 s")
    if args.sources != "all":
        keep = set(args.sources.split(","))
        base = base.with_overrides(torques={k: v for k, v in base.raw["torques"].items() if k in keep})
    n_src = len(base.torques)

    def windowed(window: float):
        return base.with_overrides(step=f"{window} s", plant={**base.raw.get("plant", {}), "exchange": "stages"})

    print(f"ARRS, {args.duration:g} s simulated, RK4 at 0.1 s, {n_src} torque sources: "
          f"{', '.join(sorted(base.torques))}")
    t0 = time.perf_counter()
    ref_s = windowed(60.0).with_overrides(integration_step="0.01 s")
    reference, ref_twin = simulate(ref_s), simulate(ref_s, sources=[])
    marks = [int(round(60.0 * m / 0.01)) for m in MARKS_MIN if 60.0 * m <= args.duration + 1e-9]
    ref_dev = deviations(reference.t[marks], reference.q[marks], ref_twin.q[marks])
    twin = simulate(windowed(60.0), sources=[])  # every run's own twin: the same RK4 step, no torque
    print(f"(converged reference: plain loop, windowed, RK4 at 0.01 s; {time.perf_counter() - t0:.0f} s to compute)")

    rows: list[tuple[str, float, float | None]] = []  # name, wall, Table-2 error
    basilisk = None
    if not args.no_basilisk:
        try:
            from bench_basilisk import run_basilisk

            b = run_basilisk(args.duration, 0.1, dipole=True)
            basilisk = b["wall_s"]
            rows.append(("Basilisk 2.12: gravity gradient + dipole", basilisk, None))
        except ImportError as e:
            print(f"(Basilisk not measured: {e})")

    def plain(scenario, name):
        start = time.perf_counter()
        traj = simulate(scenario)
        rows.append((name, time.perf_counter() - start, table2_error(traj.t, traj.q, twin.t, twin.q, ref_dev)))

    def graph(scenario, layout, name):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            res = run(scenario, Path(tmp) / "bag", layout=layout, progress=False)
            total = time.perf_counter() - start
            if not res.ok:
                print(f"{name}: FAILED: {res.message}", file=sys.stderr)
                return False
            rec = load_run(Path(tmp) / "bag")
            err = table2_error(rec.t, rec.q, twin.t, twin.q, ref_dev)
            rows.append((f"{name} (process {total:.1f} s)", res.wall_time, err))
        return True

    if not args.no_before:
        held = base.with_overrides(step="0.1 s", plant={**base.raw.get("plant", {}), "exchange": "held"})
        plain(held, "before: plain loop, per-step 0.1 s")
        if not graph(held, "single", "before: graph single, per-step 0.1 s"):
            return 1
    plain(windowed(60.0), "plain loop, windowed 60 s")
    for layout in [x for x in args.layouts.split(",") if x]:
        for w in (float(x) for x in args.windows.split(",") if x):
            if not graph(windowed(w), layout, f"graph {layout}, window {w:g} s"):
                return 1

    print(f"{'configuration':<58} {'wall s':>8} {'RT factor':>10} {'vs Basilisk':>12} {'Table 2 err':>13}")
    for name, wall, err in rows:
        vs = f"{basilisk / wall:>11.3f}x" if basilisk else f"{'-':>12}"
        e = f"{err:>13.4f}" if err is not None else f"{'-':>13}"
        print(f"{name:<58} {wall:>8.2f} {args.duration / wall:>9.0f}x {vs} {e}")
    print("Table 2 err: largest difference (arcsec) of the deviations from the untorqued twin at 5..45 min "
          "against the converged reference; vs Basilisk: its wall time / this row's (> 1: faster than Basilisk)")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS of this process: {peak:.0f} MiB")
    return 0


def memory(scenario_path: str, window: float, record_step: float = 1.0) -> int:
    import subprocess

    import psutil
    import yaml

    rows = []
    for hours in (1, 24):
        with tempfile.TemporaryDirectory() as tmp:
            d = yaml.safe_load(Path(scenario_path).read_text())
            d.update(duration=f"{hours} h", step=f"{window} s")
            d.setdefault("plant", {})["exchange"] = "stages"
            d.setdefault("recorder", {}).update(record_step=f"{record_step} s", windows="none")
            path = Path(tmp) / "scenario.yaml"
            path.write_text(yaml.safe_dump(d))
            cmd = [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(path), "--bag", f"{tmp}/bag",
                   "--no-progress"]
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
    print(f"memory, ARRS recorded in one process, windowed exchange, window {window:g} s, "
          f"samples every {record_step:g} s, window messages not written")
    print(f"{'simulated':>10} {'peak RSS MiB':>13} {'bag MiB':>9} {'wall s':>8}")
    for hours, peak, bag_mb, wall in rows:
        print(f"{hours:>8} h {peak:>13.0f} {bag_mb:>9.0f} {wall:>8.0f}")
    print(f"ratio of peak RSS, 24 h / 1 h: {rows[1][1] / rows[0][1]:.2f} (bag grew {rows[1][2] / rows[0][2]:.0f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
