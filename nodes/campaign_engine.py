"""``spacecraft-sim campaign SPEC``: Monte Carlo campaigns whose runs are recorded graph runs.

A sample's runs (:func:`spacecraft_sim.campaign.quantities.runs_needed`: e.g. the untorqued twin
and each torque alone for Table 2) are each ``spacecraft-sim run VARIANT.yaml --bag DIR`` in a
child process, as the deviations campaign (:mod:`.campaign`) runs them: the variant (the sample's
scenario with the run's torques) is written to a file, the run leases a ROS domain of its own on
its worker (``runner``'s lock files), and its bag is read back (``analysis.bags.load_run``) for the
quantities.  Each attempt writes under ``OUT/work/s<sample>-<id>/``; with ``keep_bags`` the bags end
in ``OUT/bags/s<sample>/<run>``.  The child gets SIGTERM if its worker dies (``PR_SET_PDEATHSIG``),
so a killed worker leaves no run behind holding a domain.  With a remote scheduler OUT must be on a
filesystem the workers share (or ``keep_bags: false``: only the scratch of running attempts is
there).  ``--plain`` runs :func:`spacecraft_sim.campaign.plain.run_sample` instead (the same
values, no ROS), and the table's ``mode`` column says which.
"""

from __future__ import annotations

import argparse
import functools
import os
import shutil
import subprocess
import sys
import uuid
from pathlib import Path
from typing import Any

import yaml

MODE = "graph"
RUN_TIMEOUT = 3600.0
"""Default wall-clock bound on one recorded run, s (``--run-timeout``)."""

_CHILD = (
    "import ctypes, os, signal, sys\n"
    "ppid = int(sys.argv[1])\n"
    "ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM))  # PR_SET_PDEATHSIG\n"
    "if os.getppid() != ppid: sys.exit(143)  # the worker died before prctl\n"
    "os.execv(sys.executable, [sys.executable, '-m', 'spacecraft_sim_nodes.cli', *sys.argv[2:]])\n"
)


def _run_graph(variant: Path, bag: Path, timeout: float) -> None:
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)  # each run leases its own
    cmd = [sys.executable, "-c", _CHILD, str(os.getpid()), "run", str(variant), "--bag", str(bag), "--no-progress"]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"{variant.stem}: the recorded run did not end within {timeout:g} s") from None
    if res.returncode != 0:
        tail = (res.stderr or res.stdout).strip().splitlines()[-1:] or ["(no output)"]
        raise RuntimeError(f"{variant.stem}: spacecraft-sim run exited {res.returncode}: {tail[0]}")


def run_sample(spec: Any, index: int, workdir: str, timeout: float = RUN_TIMEOUT) -> dict[str, float]:
    """Quantities of sample ``index`` from recorded graph runs (one child process per run)."""
    from spacecraft_sim.analysis.bags import load_run
    from spacecraft_sim.campaign.quantities import extract, runs_needed
    from spacecraft_sim.torques import warm_up

    scenario = spec.scenario(index)
    warm_up(scenario)  # the pressure-torque tables (on disk after the first time on a machine)
    scratch = Path(workdir) / f"s{index:05d}-{uuid.uuid4().hex[:8]}"
    scratch.mkdir(parents=True)
    runs = {}
    for name, sources in runs_needed(spec, scenario).items():
        raw = dict(scenario.raw)
        if sources is not None:
            raw["torques"] = {s: scenario.raw["torques"][s] for s in sources}
        raw["name"] = f"{scenario.name}-{name}"
        variant = scratch / f"{name}.yaml"
        variant.write_text(yaml.safe_dump(raw, sort_keys=False))
        bag = scratch / name
        _run_graph(variant, bag, timeout)
        runs[name] = load_run(bag)
    values = extract(spec, scenario, runs)
    if spec.keep_bags:
        dest = Path(workdir).parent / "bags" / f"s{index:05d}"
        shutil.rmtree(dest, ignore_errors=True)
        dest.mkdir(parents=True)
        for name in runs:
            shutil.move(str(scratch / name), dest / name)
    for old in Path(workdir).glob(f"s{index:05d}-*"):  # this attempt's and any interrupted one's
        shutil.rmtree(old, ignore_errors=True)
    return values


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """The ``campaign`` subcommand's options (called by ``cli._parser``)."""
    p = sub.add_parser(
        "campaign", help="Monte Carlo campaign / parameter sweep over a scenario (campaigns/*.yaml)",
        description="Run every sample of a campaign file not yet in OUT/results.csv (a campaign started "
        "again resumes), then write OUT/results.parquet, OUT/summary.md and OUT/plots/.")
    p.add_argument("spec", help="campaign YAML file (e.g. campaigns/table2.yaml)")
    p.add_argument("--out", help="results folder (default runs/campaign-<name>); an existing one is resumed")
    p.add_argument("--engine", choices=("local", "dask"), default="local",
                   help="local: processes on this machine (default); dask: dask.distributed")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="with --engine dask: a running scheduler, e.g. tcp://10.0.0.5:8786 (default: a LocalCluster)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local processes or LocalCluster workers (default: the machine's cores)")
    p.add_argument("--plain", action="store_true",
                   help="run the plain loop (spacecraft_sim.simulate, the same values, no ROS) instead of "
                   "recorded graph runs; the table says which")
    p.add_argument("--samples", type=int, metavar="N",
                   help="run the first N samples (default the file's samples; more extends a campaign)")
    p.add_argument("--run-timeout", type=float, default=RUN_TIMEOUT, metavar="SECONDS",
                   help=f"wall-clock bound on one recorded run (default {RUN_TIMEOUT:g} s)")
    p.add_argument("--no-plots", action="store_true", help="write the table and summary only")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(args: argparse.Namespace) -> int:
    """``spacecraft-sim campaign``: 0 all samples finished, 1 some failed, 2 a bad spec or OUT."""
    import dataclasses

    from spacecraft_sim.campaign import CampaignError, load
    from spacecraft_sim.campaign.engine import run_campaign
    from spacecraft_sim.campaign.results import ResumeError
    from spacecraft_sim.campaign.summary import write_summary

    try:
        spec = load(args.spec)
    except CampaignError as exc:
        print(f"error: campaign {args.spec}: {exc}", file=sys.stderr)
        return 2
    if args.samples is not None:
        if args.samples < 1:
            print("error: --samples must be at least 1", file=sys.stderr)
            return 2
        spec = dataclasses.replace(spec, samples=args.samples)
    if args.scheduler and args.engine != "dask":
        print("error: --scheduler needs --engine dask", file=sys.stderr)
        return 2
    if args.workers is not None and args.workers < 1:
        print("error: --workers must be at least 1", file=sys.stderr)
        return 2
    from .commands.bag_location import safe_name

    out = Path(args.out) if args.out else Path("runs") / f"campaign-{safe_name(spec.name)}"
    if args.plain:
        from spacecraft_sim.campaign.plain import MODE as mode
        from spacecraft_sim.campaign.plain import run_sample as runner
    else:
        mode, runner = MODE, functools.partial(run_sample, timeout=args.run_timeout)
    try:
        table = run_campaign(spec, out, runner, mode, engine=args.engine, workers=args.workers,
                             scheduler=args.scheduler, progress=not args.no_progress)
    except ResumeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    summary = write_summary(table, spec, plots=not args.no_plots)
    df = table.frame()
    n_failed = int((df["status"] != "ok").sum())
    print(f"{len(df) - n_failed} of {spec.samples} samples ok, {n_failed} failed ({mode}); table {table.csv} "
          f"and {out / 'results.parquet'}; summary {summary}")
    return 1 if n_failed else 0
