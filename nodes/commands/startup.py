"""Signals at the entry point: from the first line of ``main`` until a command has started its work,
SIGINT or SIGTERM end the process at once with one line (see :mod:`spacecraft_sim_nodes.cli`)."""

from __future__ import annotations

import os
import signal


class Terminated(BaseException):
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
    raise Terminated(signum)


def guard_start_up() -> None:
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


def end_start_up() -> None:
    """For commands without handlers of their own: from here an interrupt is an exception."""
    _start_up["over"] = True
