"""The bag tools: ``spacecraft-sim bag check DIR [--recover [--out DIR]]``."""

from __future__ import annotations

import argparse
import sys

from .startup import end_start_up


def bag_check(args: argparse.Namespace) -> int:
    """0 fine or recovered, 1 damaged or unfinished (also: not an MCAP at all), 2 cannot work: one
    line on stderr for every problem that is not a report of the bag."""
    from mcap.exceptions import McapError

    from spacecraft_sim.bag import BagWriteError, NotMcapError, check_bag, recover_bag

    end_start_up()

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
