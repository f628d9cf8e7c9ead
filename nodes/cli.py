"""``spacecraft-sim``: run scenarios headless, start single nodes, check bags.

    spacecraft-sim run SCENARIO [--bag DIR] [--duration SECONDS] [--layout single|multi]
    spacecraft-sim graph SCENARIO            # the nodes and ROS parameters a launch file would use
    spacecraft-sim node NAME [--ros-args ...] # one node alone (environment, plant, recorder, torque_*)
    spacecraft-sim bag check DIR [--recover [--out DIR]]
    spacecraft-sim deviations SCENARIO --out DIR [--combo a,b] [--jobs N]   # seed 000 Tables 2-3
    spacecraft-sim deviations --from-bags BAG... --reference BAG --out DIR  # any recorded runs

Signals: from the first line of :func:`main` until the command has started its work, SIGINT or
SIGTERM end the process at once with one line ("interrupted during start-up") and exit code 130 /
143 -- an interrupt inside an import would otherwise end in a traceback, or in rclpy's misleading
"C extension ... isn't present" (pybind11 turns the KeyboardInterrupt into an ImportError).  Once
``run`` or ``node`` has installed its own handlers (``runner._Stop``, ``main.run_node``) those
replace these; any other command ends its start-up itself, after which an interrupt is a
KeyboardInterrupt that ends the command (its clean-up runs) with one line and 130 / 143.
A reader that goes away (``spacecraft-sim graph ... | head``) ends the command quietly with 141.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import signal
import sys
from pathlib import Path

NODE_MODULES = {
    "environment": "environment",
    "plant": "plant",
    "plant_windowed": "plant_windowed",  # the plant of plant.exchange: stages (node name "plant")
    "plant_tether": "plant_tether",  # seed 001's tether plant (kind: tether; node name "plant")
    "controller_tether": "controller_tether",  # its tension controller (node name "controller")
    "plant_agena": "plant_agena",  # seed 002's Agena with CMGs (kind: agena; node name "plant")
    "controller_agena": "controller_agena",  # its compensation controller (node name "controller")
    **{f"agena_torque_{s}": f"agena_torque_{s}" for s in ("aerodynamic", "solar_series", "residual_magnetic")},
    **{f"agena_sensor_{s}": f"agena_sensor_{s}" for s in ("horizon", "gimbals", "sun_yaw")},
    "recorder": "recorder",
    "foxglove_bridge": "foxglove_bridge",  # the live view (msgs_doc/foxglove.md)
    "torque_residual_magnetic": "torque_residual_magnetic",
    "torque_eddy_current": "torque_eddy_current",
    "torque_gravity_gradient": "torque_gravity_gradient",
    "torque_magnetic_actuator": "torque_magnetic_actuator",
    "torque_solar_pressure": "torque_solar_pressure",
    "torque_aerodynamic": "torque_aerodynamic",
    "controller": "controller",
    "estimator": "estimator",  # issue 12: the EKF on the mappers' transits
    **{f"sensor_{s}": f"sensor_{s}" for s in
       ("magnetometer", "horizon", "spinner_horizon", "sun_sensor", "sun_mapper", "star_mapper", "gyro")},
}


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="spacecraft-sim", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scenario's node graph headless and record a bag")
    run.add_argument("scenario", help="scenario YAML file (e.g. scenarios/arrs.yaml)")
    run.add_argument("--bag", help="bag folder to write (default runs/<name>-<time>); must not exist")
    run.add_argument("--duration", type=float, help="simulated seconds (overrides the scenario)")
    run.add_argument("--layout", choices=("single", "multi"), default="single",
                     help="single: all nodes in one process (default); multi: one process per node")
    run.add_argument("--controller", choices=("kalman", "simple", "external", "compensation", "none"),
                     help="override the scenario's controller; external: run without ours and wait for "
                     "commands on /control/dipole (msgs_doc/topics/control_dipole.md); compensation, none: "
                     "an Agena scenario's (kind: agena; none is the uncompensated baseline)")
    run.add_argument("--no-bag", action="store_true", help="run without recording")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument("--domain-id", type=_domain_id, metavar="N",
                     help="run in ROS domain N, 0 to 232 -- exactly N: an error if another run holds it "
                     "(default: the first free one of 101-232); the domain and the environment a node "
                     "needs to join are printed on stderr (a line 'export ROS_DOMAIN_ID=...')")
    run.add_argument("--without", action="append", default=[], metavar="NODE",
                     help="run the graph without this node (repeatable; e.g. torque_solar_pressure) and wait "
                     "for a replacement: its params file is written and the command to start it printed")
    run.add_argument("--replacement-timeout", type=float, default=120.0, metavar="S",
                     help="with --without: how long the plant waits at start-up for the replacements (default 120)")
    run.add_argument("--foxglove", type=_port, nargs="?", const=8765, metavar="PORT",
                     help="serve the running graph live to Foxglove on ws://127.0.0.1:PORT (default 8765, this "
                     "machine only; best-effort: it never slows the run, samples may be missing from the live view, "
                     "never from the bag); layout: foxglove/layout.json, msgs_doc/foxglove.md")
    run.add_argument("--foxglove-period", type=float, default=1.0, metavar="S",
                     help="with --foxglove: simulated seconds between the samples sent live (default 1; 0: all)")
    g = sub.add_parser("graph", help="print the nodes and their ROS parameters for a scenario, or write them "
                       "(--out) as params files with a launch script")
    g.add_argument("scenario", help="scenario YAML file")
    g.add_argument("--out", metavar="DIR", help="write DIR/<node>.yaml for every node, DIR/external_controller.yaml "
                   "(what an external controller reads) and DIR/launch.sh")
    g.add_argument("--bag", help="with --out: the bag folder the recorder writes (default runs/<name>-<time>)")
    g.add_argument("--duration", type=float, help="simulated seconds (overrides the scenario)")
    n = sub.add_parser("node", help="run one node alone, e.g. to replace it by hand",
                       description="Run one node of the graph in this process.  'spacecraft-sim node NAME --help' "
                       "lists NAME's ROS parameters (SI) with their defaults; 'spacecraft-sim graph SCENARIO --out "
                       "DIR' writes a scenario's as params files.")
    n.add_argument("name", choices=sorted(NODE_MODULES), help="the node (its module in spacecraft_sim_nodes)")
    n.add_argument("ros_args", nargs=argparse.REMAINDER,
                   help="--ros-args --params-file FILE, or -p key:=value ...; --help: the node's parameters")
    d = sub.add_parser("deviations", help="attitude deviations of each torque against an untorqued twin")
    d.add_argument("scenario", nargs="?", help="scenario to run the campaign for")
    d.add_argument("--out", required=True, help="report folder (bags go in OUT/bags)")
    d.add_argument("--combo", action="append", default=[], help="extra combination, e.g. residual_magnetic,eddy_current")
    d.add_argument("--jobs", type=int, help="runs in parallel (default: the machine's cores)")
    d.add_argument("--layout", choices=("single", "multi"), default="single",
                   help="process layout of each run (single: one process, the default; multi: one per node)")
    d.add_argument("--duration", type=float, help="simulated seconds (overrides the scenario)")
    d.add_argument("--from-bags", nargs="+", metavar="BAG", help="analyse recorded bags instead of running")
    d.add_argument("--reference", help="with --from-bags: the untorqued bag (default: the one named untorqued)")
    d.add_argument("--tolerance", type=float, default=14.0, help="prediction-time tolerance, arcsec (default 14)")
    d.add_argument("--sensitivity", action="store_true",
                   help="add the table of how the end deviations move with each of the paper's unknowns")
    d.add_argument("--no-progress", action="store_true", help="no progress bar")
    d.add_argument("--convention", choices=("paper", "native"), default="paper",
                   help="read phi and psi in seed 000's inertial frame (paper, the default: eci turned "
                   "180 deg about X, docs/table2.md) or in eci (native)")
    cr = sub.add_parser("control-report", help="settling time and dipole energy of closed-loop bags",
                        description="One row per bag: the settling time (from when the spin axis stays within "
                        "1 deg of the orbit normal and the spin within 1 percent of nominal to the end), the applied "
                        "dipole's integrals up to it (the whole run if it never settles: a warning says so), "
                        "and the final errors.  Read from /plant/state and /control/dipole (the commanded dipole).")
    cr.add_argument("bags", nargs="+", help="bag folders of closed-loop runs (spinner_magnetic_control.yaml and kin)")
    est = sub.add_parser("estimate", help="attitude determination on a bag's mapper transits, scored against its truth")
    est.add_argument("bag", help="bag folder of a run with the mappers (e.g. scenarios/arrs_mappers.yaml)")
    est.add_argument("--torques", help="the model's torque subset (none, 1+2, 1+2+5, all five; default the scenario's)")
    est.add_argument("--process-noise", metavar="Q", help="white angular acceleration, e.g. '1e-16 rad^2/s^3' "
                     "(default the scenario's estimator.process_noise)")
    from .campaign_engine import add_parser as _campaign_parser  # spacecraft-sim campaign SPEC

    _campaign_parser(sub)
    for kind, what in (("electromagnet", "sin(psi) against time (Figs. 4-5), amplitude, frequency, pendulum factor, "
                        "hold torque"), ("tether", "sigma and tau_sigma against Eqs. (7)-(10), the quadrant rule, "
                                         "reel-in's drift")):
        rp = sub.add_parser(f"{kind}-report", help=f"seed 001 {kind} bags: {what}")
        rp.add_argument("bags", nargs="+", help=f"bag folders of {kind} runs")
        rp.add_argument("--plot-dir", metavar="DIR", help="where the figures go (default: beside each bag)")
    ar = sub.add_parser("agena-report", help="seed 002 Agena bags: libration amplitudes before and after the "
                        "magnetic compensation, the small-angle eigenvalues, wall time, and Figs. 3-4",
                        description="Half peak-to-peak and max of roll, pitch, yaw and the gimbal angles over "
                        "orbits 3-30 counted from the data orbit's start (controller.data_start), the "
                        "small-angle eigenvalues (hand and numerical Jacobian), the wall time and real-time "
                        "factor from /plant/wall_clock, and a figure of the angles against orbits.")
    ar.add_argument("bag", help="bag folder of an Agena run (kind: agena), e.g. the compensated one")
    ar.add_argument("bag_before", nargs="?", metavar="BAG_BEFORE",
                    help="bag folder of the same craft without compensation (--controller none): the report "
                    "then compares the two and gives the cut (before / after) per angle")
    ar.add_argument("--plot-dir", metavar="DIR", help="where the figure goes (default: beside BAG)")
    sub.add_parser("schema", help="print the JSON Schema of scenario files (for editors: "
                   "spacecraft-sim schema > scenario.schema.json)")
    b = sub.add_parser("bag", help="bag tools")
    bsub = b.add_subparsers(dest="bag_command", required=True)
    c = bsub.add_parser(
        "check", help="verify a bag; --recover finishes an unfinished file",
        description="exit codes: 0 the bag is fine (or was recovered), 1 the bag is damaged or unfinished, "
        "2 no bag at the path or nowhere to write the recovered bag",
    )
    c.add_argument("path", help="bag folder (or its .mcap file)")
    c.add_argument("--recover", action="store_true",
                   help="finish an unfinished or damaged bag from its intact chunks (the original is kept)")
    c.add_argument("--out", metavar="DIR",
                   help="with --recover: write the recovered bag to the folder DIR and leave the original untouched")
    return ap


def _load(path: str, duration: float | None = None):  # type: ignore[no-untyped-def]
    from spacecraft_sim.scenario import ScenarioError, load

    try:
        scenario = load(path)
        if duration is not None:
            scenario = scenario.with_overrides(duration=f"{duration} s")
    except ScenarioError as exc:
        print(f"error: scenario {path}: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    return scenario


def _domain_id(text: str) -> int:
    """``--domain-id``: a whole number in the range Fast DDS maps to ports (0 to ``domain.LAST``)."""
    from .domain import LAST

    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= LAST:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a ROS domain id (allowed: a whole number from 0 to {LAST})"
        )
    return value


def _port(text: str) -> int:
    """``--foxglove PORT``: a TCP port, 1 to 65535."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a TCP port (allowed: a whole number from 1 to 65535)")
    return value


def _port_free(port: int) -> bool:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


# --- signals and pipes at the entry point --------------------------------------------------------


class _Terminated(BaseException):
    """SIGTERM after start-up, raised like KeyboardInterrupt so that clean-up code runs."""


_start_up = {"over": False}


def _on_signal(signum: int, _frame: object) -> None:
    if not _start_up["over"]:
        # Nothing is running yet that needs clean-up, and an exception could be swallowed or
        # rewritten by the import it lands in: say so and leave.
        name = signal.Signals(signum).name
        try:
            os.write(2, f"spacecraft-sim: interrupted during start-up ({name})\n".encode())
        finally:
            os._exit(128 + signum)
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise _Terminated(signum)


def _guard_start_up() -> None:
    """Install :func:`_on_signal` for SIGINT and SIGTERM, and watch (a daemon thread, 100 Hz) for
    the moment other handlers replace it: start-up is over then."""
    import threading
    import time

    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, _on_signal)

    def watch() -> None:
        while not _start_up["over"]:
            if signal.getsignal(signal.SIGINT) is not _on_signal:
                _start_up["over"] = True
            time.sleep(0.01)

    threading.Thread(target=watch, name="spacecraft-sim start-up", daemon=True).start()


def _end_start_up() -> None:
    """For commands without handlers of their own: from here an interrupt is an exception."""
    _start_up["over"] = True


def main(argv: list[str] | None = None) -> int:
    """The entry point: :func:`_main` with the start-up signal guard (only as the process's own entry
    point, ``argv`` None: a caller in-process keeps its handlers) and quiet broken pipes."""
    if argv is None:
        _guard_start_up()  # first of all: the imports below take seconds
    try:
        try:
            return _main(argv)
        finally:
            sys.stdout.flush()  # a reader that left shows here, not in the interpreter's exit
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # nothing more to flush at exit
        return 128 + signal.SIGPIPE
    except KeyboardInterrupt:
        print("spacecraft-sim: interrupted", file=sys.stderr)
        return 128 + signal.SIGINT
    except _Terminated:
        print("spacecraft-sim: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM


class BagLocationError(Exception):
    """Where the bag cannot go, in one line."""


MIN_FREE_BYTES = 64 << 20
"""A bag location with less free space than this is refused before anything starts."""


def safe_name(name: str, limit: int = 100) -> str:
    """A scenario name as a folder name: letters, digits and ``._+-`` only (no path, no NUL), at
    most ``limit`` characters, never empty or hidden."""
    clean = "".join(c if c.isascii() and (c.isalnum() or c in "._+-") else "_" for c in name)
    return clean.lstrip("._")[:limit] or "run"


def bag_location(bag: str | None, scenario_name: str, runs: Path = Path("runs")) -> Path:
    """The bag folder of a run, checked and reserved before any node starts.

    ``bag`` given: it must not hold anything yet, its location must be creatable and writable with
    at least ``MIN_FREE_BYTES`` free.  Not given: ``runs/<name>-<date>-<time>``, with ``-2``, ``-3``...
    when runs start in the same second (the folder is created here, atomically, so two runs never
    share it)."""
    try:
        if bag is not None:
            path = Path(bag)
            if path.exists() and (not path.is_dir() or any(path.iterdir())):
                raise BagLocationError(f"bag folder {bag} exists already; choose another --bag")
            path.mkdir(parents=True, exist_ok=True)
        else:
            runs.mkdir(parents=True, exist_ok=True)
            base = f"{safe_name(scenario_name)}-{_dt.datetime.now().strftime('%Y%m%d-%H%M%S')}"
            for n in range(1, 1000):
                path = runs / (base if n == 1 else f"{base}-{n}")
                try:
                    path.mkdir()
                    break
                except FileExistsError:
                    continue
            else:
                raise BagLocationError(f"no free bag name under {runs}/{base}-N")
        probe = path / ".spacecraft-sim-probe"
        probe.write_bytes(b"")
        probe.unlink()
        import shutil

        free = shutil.disk_usage(path).free
    except BagLocationError:
        raise
    except (OSError, ValueError) as exc:  # ValueError: a NUL in the path
        where = bag if bag is not None else str(runs)
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise BagLocationError(f"cannot write the bag at {where!r}: {reason}") from None
    if free < MIN_FREE_BYTES:
        raise BagLocationError(f"only {free / 2**20:.0f} MiB free at {path}; a bag needs room (free some, or --bag elsewhere)")
    return path


def _main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "run":
        scenario = _load(args.scenario, args.duration)
        if args.controller:
            if scenario.controller is None:
                print(f"error: scenario {args.scenario}: --controller needs a controller section", file=sys.stderr)
                return 2
            raw_ctl = dict(scenario.raw["controller"], type=args.controller)
            raw_plant = dict(scenario.raw.get("plant") or {})
            if args.controller == "external":  # a person may start it by hand: wait longer for it
                raw_plant.setdefault("input_timeout", "120 s")
            scenario = scenario.with_overrides(controller=raw_ctl, plant=raw_plant)
        from .runner import run

        if getattr(scenario, "torques", None):
            from spacecraft_sim.torques import warm_up

            warm_up(scenario)  # the pressure-torque tables: read, or built once per geometry (not in the run's time)

        if args.foxglove is not None:
            if not _port_free(args.foxglove):
                print(f"error: --foxglove {args.foxglove}: the port is in use on 127.0.0.1; choose another",
                      file=sys.stderr)
                return 2
            print(f"Foxglove: open a connection to ws://localhost:{args.foxglove} (layout: foxglove/layout.json)",
                  file=sys.stderr, flush=True)
        bag = None
        if not args.no_bag:
            try:
                bag = str(bag_location(args.bag, scenario.name))
            except BagLocationError as exc:
                print(f"error: {exc}", file=sys.stderr)
                return 2
        if scenario.controller is not None and scenario.controller["type"] == "external":
            print(
                f"waiting up to {scenario.plant['input_timeout']:g} s per step for an external controller on "
                + ("/control/tension (ROS domain: see below; msgs_doc/topics/tether.md)"
                   if getattr(scenario, "kind", "") == "tether" else
                   "/control/gimbal_torque and /control/dipole (ROS domain: see below; msgs_doc/topics/agena.md)"
                   if getattr(scenario, "kind", "") == "agena" else
                   "/control/dipole (ROS domain: see below; msgs_doc/topics/control_dipole.md)"),
                file=sys.stderr, flush=True,
            )
        try:
            result = run(scenario, bag, layout=args.layout, progress=not args.no_progress, domain_id=args.domain_id,
                         without=args.without, replacement_timeout=args.replacement_timeout,
                         foxglove=args.foxglove, foxglove_period=args.foxglove_period)
        except (FileExistsError, RuntimeError, ValueError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(result.summary())
        return result.exit_code
    if args.command == "schema":
        import json

        from spacecraft_sim.scenario import json_schema

        print(json.dumps(json_schema(), indent=2))
        return 0
    if args.command == "graph":
        import yaml

        from .graph import graph

        scenario = _load(args.scenario, args.duration)
        _end_start_up()
        if args.out:
            from .domain import LOOPBACK_PROFILE
            from .launch_files import write_graph

            try:
                bag = str(bag_location(args.bag, scenario.name))
            except BagLocationError as exc:
                print(f"error: {exc}", file=sys.stderr)
                return 2
            script = write_graph(graph(scenario, bag), scenario, Path(args.out), str(LOOPBACK_PROFILE))
            print(f"wrote {script} and the params files beside it; the bag goes to {bag}")
            return 0
        for spec in graph(scenario, "BAG"):
            print(f"# spacecraft-sim node {spec.module} --ros-args --params-file {spec.name}.yaml")
            print(yaml.safe_dump({spec.name: {"ros__parameters": spec.params}}, sort_keys=False))
        return 0
    if args.command == "node":
        import importlib

        module = importlib.import_module(f"spacecraft_sim_nodes.{NODE_MODULES[args.name]}")
        if args.ros_args[:1] in (["--help"], ["-h"]):
            _end_start_up()
            print(_node_parameters(args.name, module))
            return 0
        return int(module.main([sys.argv[0], *args.ros_args]))
    if args.command == "control-report":
        return _control_report(args.bags)
    if args.command == "estimate":  # issue 12: spacecraft_sim/determination/bag.py
        _end_start_up()
        from spacecraft_sim.determination.bag import estimate_bag

        try:
            print(estimate_bag(args.bag, args.torques, args.process_noise).report())
        except (OSError, ValueError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        return 0
    if args.command == "campaign":
        from .campaign_engine import main as _campaign_main

        _end_start_up()
        return _campaign_main(args)
    if args.command == "agena-report":
        return _agena_report(args.bag, args.bag_before, args.plot_dir)
    if args.command in ("electromagnet-report", "tether-report"):
        return _seed001_report(args.command.split("-")[0], args.bags, args.plot_dir)
    if args.command == "deviations":
        return _deviations(args)
    if args.command == "bag":
        return _bag_check(args)
    return 2


def _bag_check(args: argparse.Namespace) -> int:
    """0 fine or recovered, 1 damaged or unfinished (also: not an MCAP at all), 2 cannot work: one
    line on stderr for every problem that is not a report of the bag."""
    from mcap.exceptions import McapError

    from spacecraft_sim.bag.check import BagWriteError, NotMcapError, check_bag, recover_bag

    _end_start_up()

    if args.out is not None and not args.recover:
        print("error: --out needs --recover (it is where the recovered bag goes)", file=sys.stderr)
        return 2
    try:
        report = recover_bag(args.path, out=args.out) if args.recover else check_bag(args.path)
    except NotMcapError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except (FileNotFoundError, NotImplementedError, BagWriteError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"error: {exc.filename or args.path}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except McapError as exc:  # damaged beyond what the recovery reads
        print(f"error: {args.path}: {exc}", file=sys.stderr)
        return 1
    if report.not_mcap:
        print(f"error: {report.problems[0]}", file=sys.stderr)
        return 1
    print(report)
    return 0 if report.ok else 1


def _seed001_report(kind: str, bags: list[str], plot_dir: str | None) -> int:
    """Seed 001's reports (``spacecraft_sim.analysis.seed001``): text on stdout, a figure per bag."""
    from spacecraft_sim.analysis import seed001

    _end_start_up()
    for path in bags:
        try:
            if kind == "electromagnet":
                report, s = seed001.magnet_report_from_bag(path)
                text, plot, suffix = seed001.magnet_text(report, s.name), seed001.magnet_plot, "sin_psi"
            else:
                report, s = seed001.tether_report_from_bag(path)
                text, plot, suffix = seed001.tether_text(report, s.name), seed001.tether_plot, "sigma_theta"
        except ValueError as exc:  # names the bag
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except OSError as exc:
            print(f"error: {path}: {exc.strerror or exc}", file=sys.stderr)
            return 2
        bag = Path(path).resolve()
        figure = (Path(plot_dir) if plot_dir else bag.parent) / f"{bag.name}-{suffix}.png"
        figure.parent.mkdir(parents=True, exist_ok=True)
        plot(report, figure, s.description or s.name)
        print(f"{text}figure: {figure}\n")
    return 0


def _agena_report(bag: str, before: str | None, plot_dir: str | None) -> int:
    """Seed 002's Agena report (``spacecraft_sim.analysis.agena``): text on stdout, one figure."""
    from spacecraft_sim.analysis import agena

    _end_start_up()
    try:
        after = agena.read_agena_bag(bag)
        base = agena.read_agena_bag(before) if before else None
        text = agena.report_text(after, base)
    except ValueError as exc:  # names the bag
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"error: {exc.filename or bag}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    path = Path(bag).resolve()
    figure = (Path(plot_dir) if plot_dir else path.parent) / f"{path.name}-librations.png"
    figure.parent.mkdir(parents=True, exist_ok=True)
    agena.plot(after, base, figure, after.scenario.description or after.scenario.name)
    print(f"{text}figure: {figure}")
    return 0


def _node_parameters(name: str, module: object) -> str:
    """The ROS parameters a node module declares with their defaults (its ``DEFAULTS`` and
    ``EXTRA`` tables, SI), and its docstring's first paragraph."""
    from . import sensor_node, torque_node

    params: dict[str, object] = {}
    for table in ("DEFAULTS", "EXTRA"):
        params.update(getattr(module, table, None) or {})
    for base, cls in ((torque_node, "TorqueNode"), (sensor_node, "SensorNode")):
        if getattr(module, cls, None) is getattr(base, cls):
            params.update(base.BASE_PARAMETERS)
    head = (getattr(module, "__doc__", "") or "").strip().split("\n\n")[0]
    lines = [f"spacecraft-sim node {name}: {head}", "", "ROS parameters (SI) and defaults:"]
    width = max((len(k) for k in params), default=0)
    lines += [f"  {k:<{width}}  {v!r}" for k, v in params.items()]
    lines += ["", f"start it: spacecraft-sim node {name} --ros-args --params-file FILE  (or -p key:=value ...)"]
    return "\n".join(lines)


def _control_report(bags: list[str]) -> int:
    import math

    from spacecraft_sim.analysis.bags import load_run
    from spacecraft_sim.analysis.control import summarize
    from spacecraft_sim.scenario import loads

    _end_start_up()
    print("| bag | controller | settling time, s (1 deg, 1 %) | int |m|^2 dt, A^2 m^4 s | int |m| dt, A m^2 s "
          "| final angle, deg | final spin error, % |")
    print("|---|---|---:|---:|---:|---:|---:|")
    unsettled = []
    for path in bags:
        run = load_run(path)
        s = loads(run.scenario_text)
        if s.controller is None:
            print(f"error: {path}: the bag's scenario has no controller", file=sys.stderr)
            return 2
        r = summarize(run, s.controller["nominal_spin_rate"])
        settle = "not settled" if math.isinf(r.settling_time) else f"{r.settling_time:.0f}"
        if math.isinf(r.settling_time):
            unsettled.append(f"warning: {path} did not settle: at the end (t = {run.t[-1]:.0f} s) the spin axis is "
                             f"{r.final_angle_deg:.3f} deg from the orbit normal and the spin {100 * r.final_spin_error:+.2f} % "
                             "off (settled: within 1 deg and 1 % to the end); its energy is integrated over the whole run")
        print(f"| {path} | {s.controller['type']} | {settle} | {r.energy_sq:.3e} | {r.energy_abs:.3e} "
              f"| {r.final_angle_deg:.3f} | {100 * r.final_spin_error:+.2f} |")
    for line in unsettled:
        print(line, file=sys.stderr)
    print("(one sample per stamp: a message re-sent for a stamp counts once, the last one recorded)")
    return 0


def _deviations(args: argparse.Namespace) -> int:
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
        _load(args.scenario, args.duration)  # validate before starting anything
        from .campaign import run_campaign

        combos = [tuple(c.split(",")) for c in args.combo]
        _end_start_up()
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
    _end_start_up()
    report = write_report(bags, out, reference=reference, tolerance_arcsec=args.tolerance,
                          scenario_path=args.scenario, convention=args.convention)
    if args.sensitivity and args.scenario:
        from spacecraft_sim.analysis.sensitivity import sensitivity, to_markdown

        scenario = _load(args.scenario, args.duration)
        table = to_markdown(sensitivity(scenario, jobs=args.jobs or 2, convention=args.convention),
                            scenario.duration / 60)
        with report.open("a") as f:
            f.write("\n## Sensitivity to the paper's unknowns\n\n"
                    "Plain-loop runs (the same physics as the graph), one unknown moved at a time:\n\n" + table)
    print(report.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
