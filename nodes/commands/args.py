"""What the commands share: reading a scenario (one line and exit 2 on an error) and the option types."""

from __future__ import annotations

import argparse
import sys


def load_scenario(path: str, duration: float | None = None):  # type: ignore[no-untyped-def]
    from spacecraft_sim.scenario import ScenarioError, load

    try:
        scenario = load(path)
        if duration is not None:
            scenario = scenario.with_overrides(duration=f"{duration} s")
    except ScenarioError as exc:
        print(f"error: scenario {path}: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    return scenario


def domain_id(text: str) -> int:
    """``--domain-id``: a whole number in the range Fast DDS maps to ports (0 to ``domain.LAST``)."""
    from ..domain import LAST

    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= LAST:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a ROS domain id (allowed: a whole number from 0 to {LAST})"
        )
    return value


def tcp_port(text: str) -> int:
    """``--foxglove PORT``: a TCP port, 1 to 65535."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a TCP port (allowed: a whole number from 1 to 65535)")
    return value


def port_free(port: int) -> bool:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True
