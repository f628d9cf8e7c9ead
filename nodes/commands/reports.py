"""The report commands: ``electromagnet-report`` and ``tether-report`` (seed 001), ``agena-report``
(seed 002), ``control-report`` (closed-loop bags), ``estimate`` (attitude determination on a bag) and
``deviations`` (seed 000's Tables 2-3: a campaign, or recorded bags).

They share one way of failing and one way of placing figures: a bag that cannot be read ends the
command with one line on stderr and exit code 2 (:func:`reading`, :func:`report_command`), and a
figure goes beside its bag or into ``--plot-dir`` as ``<bag name>-<suffix>.png``
(:func:`figure_path`)."""

from __future__ import annotations

import argparse
import functools
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from .args import load_scenario
from .startup import end_start_up


class ReportError(Exception):
    """What keeps a report from being made, in one line (the command prints it and exits 2)."""


@contextmanager
def reading(path: str) -> Iterator[None]:
    """Reading the bag at ``path``: a ValueError (the readers' messages name the bag) or an OSError
    (named by the file the system names, else by ``path``) becomes one :class:`ReportError`."""
    try:
        yield
    except ValueError as exc:
        raise ReportError(str(exc)) from None
    except OSError as exc:
        raise ReportError(f"{exc.filename or path}: {exc.strerror or exc}") from None


def report_command(fn: Callable[..., int]) -> Callable[..., int]:
    """A report command: its start-up ends first (an interrupt is then a KeyboardInterrupt), and a
    :class:`ReportError` is one ``error:`` line on stderr and exit code 2."""

    @functools.wraps(fn)
    def command(*args: object, **kwargs: object) -> int:
        end_start_up()
        try:
            return fn(*args, **kwargs)
        except ReportError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2

    return command


def figure_path(bag: str, plot_dir: str | None, suffix: str) -> Path:
    """Where the figure of ``bag`` goes: ``<plot_dir or the bag's folder>/<bag name>-<suffix>.png``
    (its folder created)."""
    path = Path(bag).resolve()
    figure = (Path(plot_dir) if plot_dir else path.parent) / f"{path.name}-{suffix}.png"
    with reading(str(figure.parent)):
        figure.parent.mkdir(parents=True, exist_ok=True)
    return figure


@report_command
def seed001_report(kind: str, bags: list[str], plot_dir: str | None) -> int:
    """Seed 001's reports (``spacecraft_sim.analysis.seed001``): text on stdout, a figure per bag."""
    from spacecraft_sim.analysis import seed001

    for path in bags:
        with reading(path):
            if kind == "electromagnet":
                report, s = seed001.magnet_report_from_bag(path)
                text, plot, suffix = seed001.magnet_text(report, s.name), seed001.magnet_plot, "sin_psi"
            else:
                report, s = seed001.tether_report_from_bag(path)
                text, plot, suffix = seed001.tether_text(report, s.name), seed001.tether_plot, "sigma_theta"
        figure = figure_path(path, plot_dir, suffix)
        plot(report, figure, s.description or s.name)
        print(f"{text}figure: {figure}\n")
    return 0


@report_command
def agena_report(bag: str, before: str | None, plot_dir: str | None) -> int:
    """Seed 002's Agena report (``spacecraft_sim.analysis.agena``): text on stdout, one figure."""
    from spacecraft_sim.analysis import agena

    with reading(bag):
        after = agena.read_agena_bag(bag)
    base = None
    if before:
        with reading(before):
            base = agena.read_agena_bag(before)
    with reading(bag):
        text = agena.report_text(after, base)
    figure = figure_path(bag, plot_dir, "librations")
    agena.plot(after, base, figure, after.scenario.description or after.scenario.name)
    print(f"{text}figure: {figure}")
    return 0


@report_command
def control_report(bags: list[str]) -> int:
    """Settling time and dipole energy of closed-loop bags: a Markdown table on stdout."""
    import math

    from spacecraft_sim.analysis.bags import load_run
    from spacecraft_sim.analysis.control import summarize
    from spacecraft_sim.scenario import loads

    print("| bag | controller | settling time, s (1 deg, 1 %) | int |m|^2 dt, A^2 m^4 s | int |m| dt, A m^2 s "
          "| final angle, deg | final spin error, % |")
    print("|---|---|---:|---:|---:|---:|---:|")
    unsettled = []
    for path in bags:
        with reading(path):
            run = load_run(path)
            s = loads(run.scenario_text)
        if s.controller is None:
            raise ReportError(f"{path}: the bag's scenario has no controller")
        r = summarize(run, s.controller.nominal_spin_rate)
        settle = "not settled" if math.isinf(r.settling_time) else f"{r.settling_time:.0f}"
        if math.isinf(r.settling_time):
            unsettled.append(f"warning: {path} did not settle: at the end (t = {run.t[-1]:.0f} s) the spin axis is "
                             f"{r.final_angle_deg:.3f} deg from the orbit normal and the spin "
                             f"{100 * r.final_spin_error:+.2f} % off (settled: within 1 deg and 1 % to the end); "
                             "its energy is integrated over the whole run")
        print(f"| {path} | {s.controller.type} | {settle} | {r.energy_sq:.3e} | {r.energy_abs:.3e} "
              f"| {r.final_angle_deg:.3f} | {100 * r.final_spin_error:+.2f} |")
    for line in unsettled:
        print(line, file=sys.stderr)
    print("(one sample per stamp: a message re-sent for a stamp counts once, the last one recorded)")
    return 0


@report_command
def estimate_report(bag: str, torques: str | None, process_noise: str | None) -> int:
    """Attitude determination on a bag's mapper transits (``spacecraft_sim/determination/bag.py``)."""
    from spacecraft_sim.determination.bag import estimate_bag

    with reading(bag):
        print(estimate_bag(bag, torques, process_noise).report())
    return 0


def deviations(args: argparse.Namespace) -> int:
    """Seed 000's deviations report: a campaign run for a scenario, or recorded bags (``--from-bags``)."""
    from spacecraft_sim.analysis.report import write_report

    out = Path(args.out)
    if args.from_bags:
        bags = {Path(b).name: Path(b) for b in args.from_bags}
        reference = Path(args.reference).name if args.reference else "untorqued"
        if args.reference:
            bags.setdefault(reference, Path(args.reference))
        if reference not in bags:
            print("error: name the untorqued bag with --reference BAG", file=sys.stderr)
            return 2
    elif args.scenario:
        load_scenario(args.scenario, args.duration)  # validate before starting anything
        from ..campaign import run_campaign

        combos = [tuple(c.split(",")) for c in args.combo]
        end_start_up()
        try:
            bags = run_campaign(args.scenario, out, combos=combos, jobs=args.jobs, layout=args.layout,
                                duration=args.duration, progress=not args.no_progress)
        except (ValueError, RuntimeError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        reference = "untorqued"
    else:
        print("error: give a SCENARIO or --from-bags BAG...", file=sys.stderr)
        return 2
    end_start_up()
    report = write_report(bags, out, reference=reference, tolerance_arcsec=args.tolerance,
                          scenario_path=args.scenario, convention=args.convention)
    if args.sensitivity and args.scenario:
        from spacecraft_sim.analysis.sensitivity import sensitivity, to_markdown

        scenario = load_scenario(args.scenario, args.duration)
        table = to_markdown(sensitivity(scenario, jobs=args.jobs or 2, convention=args.convention),
                            scenario.duration / 60)
        with report.open("a") as f:
            f.write("\n## Sensitivity to the paper's unknowns\n\n"
                    "Plain-loop runs (the same physics as the graph), one unknown moved at a time:\n\n" + table)
    print(report.read_text())
    return 0
