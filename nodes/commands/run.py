"""The graph commands: ``run`` (the node graph headless, with a bag), ``graph`` (its nodes and ROS
parameters, or params files and a launch script) and ``node`` (one node alone)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .args import load_scenario, port_free
from .bag_location import BagLocationError, bag_location
from .startup import end_start_up


def run_command(args: argparse.Namespace) -> int:
    """``spacecraft-sim run``."""
    scenario = load_scenario(args.scenario, args.duration)
    if args.controller:
        if scenario.controller is None:
            print(f"error: scenario {args.scenario}: --controller needs a controller section", file=sys.stderr)
            return 2
        raw_ctl = dict(scenario.raw["controller"], type=args.controller)
        raw_plant = dict(scenario.raw.get("plant") or {})
        if args.controller == "external":  # a person may start it by hand: wait longer for it
            raw_plant.setdefault("input_timeout", "120 s")
        scenario = scenario.with_overrides(controller=raw_ctl, plant=raw_plant)
    from ..runner import run

    if args.foxglove is not None:
        if not port_free(args.foxglove):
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
    # the pressure-torque tables: read, or built once per geometry (not in the run's time); after the
    # checks above, so that a bad bag location or a busy port is refused before minutes of building
    if getattr(scenario, "torques", None):
        from spacecraft_sim.torques import warm_up

        warm_up(scenario)
    if scenario.controller is not None and scenario.controller.type == "external":
        print(
            f"waiting up to {scenario.plant.input_timeout:g} s per step for an external controller on "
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


def graph_command(args: argparse.Namespace) -> int:
    """``spacecraft-sim graph``."""
    import yaml

    from ..graph import graph

    scenario = load_scenario(args.scenario, args.duration)
    end_start_up()
    if args.out:
        from ..domain import LOOPBACK_PROFILE
        from ..launch_files import write_graph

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


def node_command(args: argparse.Namespace) -> int:
    """``spacecraft-sim node``: one node alone (``--ros-args --help``: its parameters)."""
    from .. import node

    if args.ros_args[:1] in (["--help"], ["-h"]):
        end_start_up()
        print(node.describe(args.name))
        return 0
    return node.run(args.name, [sys.argv[0], *args.ros_args])
