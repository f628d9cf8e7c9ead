"""Where a run's bag goes: checked and reserved before any node starts."""

from __future__ import annotations

import datetime as _dt
from pathlib import Path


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
        raise BagLocationError(f"only {free / 2**20:.0f} MiB free at {path}; a bag needs room "
                               "(free some, or --bag elsewhere)")
    return path
