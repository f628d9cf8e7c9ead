"""Shared by the tests that write a shipped scenario with a few fields changed, and by those that
run the graph with a node started beside it."""

import subprocess
import sys
from typing import Any


def set_fields(d: dict[str, Any], changes: dict[str, Any]) -> dict[str, Any]:
    """Set ``changes`` in the scenario mapping ``d``, each key a path with ``__`` between the levels
    (``plant__exchange="held"``), making the missing levels; returns ``d``."""
    for dotted, value in changes.items():
        node = d
        keys = dotted.split("__")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = value
    return d


def run_beside(run_args: list[str], node_args: list[str], env: dict[str, str],
               timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    """``spacecraft-sim run_args`` with ``spacecraft-sim node node_args`` running beside it (a user's
    node, outside the run), both in ``env``; the node is stopped once the run has ended."""
    cli = [sys.executable, "-m", "spacecraft_sim_nodes.cli"]
    runner = subprocess.Popen([*cli, *run_args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=env)
    node = subprocess.Popen([*cli, *node_args], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        out, err = runner.communicate(timeout=timeout)
    finally:
        node.terminate()
        node.wait(timeout=30)
        if runner.poll() is None:
            runner.kill()
    return subprocess.CompletedProcess(runner.args, runner.returncode, out, err)
