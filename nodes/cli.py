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

This module is the command line (its options and the dispatch); the commands are in
:mod:`spacecraft_sim_nodes.commands`: ``run``, ``graph``, ``node`` in :mod:`~.commands.run`, the bag
tools in :mod:`~.commands.bag`, the reports in :mod:`~.commands.reports`.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys

from .commands.args import domain_id, tcp_port
from .commands.bag import bag_check
from .commands.bag_location import MIN_FREE_BYTES, BagLocationError, bag_location, safe_name
from .commands.reports import agena_report, control_report, deviations, estimate_report, seed001_report
from .commands.run import graph_command, node_command, run_command
from .commands.startup import Terminated, end_start_up, guard_start_up
from .node import NODES as NODE_MODULES  # every node by name (nodes/node.py)

__all__ = ["MIN_FREE_BYTES", "NODE_MODULES", "BagLocationError", "bag_location", "main", "safe_name"]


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
    run.add_argument("--domain-id", type=domain_id, metavar="N",
                     help="run in ROS domain N, 0 to 232 -- exactly N: an error if another run holds it "
                     "(default: the first free one of 101-232); the domain and the environment a node "
                     "needs to join are printed on stderr (a line 'export ROS_DOMAIN_ID=...')")
    run.add_argument("--without", action="append", default=[], metavar="NODE",
                     help="run the graph without this node (repeatable; e.g. torque_solar_pressure) and wait "
                     "for a replacement: its params file is written and the command to start it printed")
    run.add_argument("--replacement-timeout", type=float, default=120.0, metavar="S",
                     help="with --without: how long the plant waits at start-up for the replacements (default 120)")
    run.add_argument("--foxglove", type=tcp_port, nargs="?", const=8765, metavar="PORT",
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
    d.add_argument("--combo", action="append", default=[],
                   help="extra combination, e.g. residual_magnetic,eddy_current")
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
    for kind, what in (("electromagnet", ("sin(psi) against time (Figs. 4-5), amplitude, frequency, pendulum factor, "
                                          "hold torque")),
                       ("tether", "sigma and tau_sigma against Eqs. (7)-(10), the quadrant rule, reel-in's drift")):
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


def main(argv: list[str] | None = None) -> int:
    """The entry point: :func:`_main` with the start-up signal guard (only as the process's own entry
    point, ``argv`` None: a caller in-process keeps its handlers) and quiet broken pipes."""
    if argv is None:
        guard_start_up()  # first of all: the imports below take seconds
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
    except Terminated:
        print("spacecraft-sim: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM


def _main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "run":
        return run_command(args)
    if args.command == "schema":
        import json

        from spacecraft_sim.scenario import json_schema

        print(json.dumps(json_schema(), indent=2))
        return 0
    if args.command == "graph":
        return graph_command(args)
    if args.command == "node":
        return node_command(args)
    if args.command == "control-report":
        return control_report(args.bags)
    if args.command == "estimate":  # issue 12: spacecraft_sim/determination/bag.py
        return estimate_report(args.bag, args.torques, args.process_noise)
    if args.command == "campaign":
        from .campaign_engine import main as _campaign_main

        end_start_up()
        return _campaign_main(args)
    if args.command == "agena-report":
        return agena_report(args.bag, args.bag_before, args.plot_dir)
    if args.command in ("electromagnet-report", "tether-report"):
        return seed001_report(args.command.split("-")[0], args.bags, args.plot_dir)
    if args.command == "deviations":
        return deviations(args)
    if args.command == "bag":
        return bag_check(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
