"""The disk cache of the full-sphere pressure-torque tables: the node values of both laws, under a
key of the surface model, the grid and the source of the code they come from (the surface model,
the closed forms, the symmetric build), so that a cached table never outlives a change to that code."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
import zipfile
from pathlib import Path
from types import ModuleType

import numpy as np

from ..surfaces import SurfaceModel
from .pressure_symmetry import _node_orbits, _unit_torques, model_symmetries

log = logging.getLogger(__name__)

CACHE_ENV = "SCSIM_CACHE_DIR"
"""Environment variable: the directory of the table cache (``off``: no disk cache)."""
_SPHERE_FORMAT = 1
_CODE_HASH: list[str] = []
_SPHERE_VALUES: dict[str, dict[bool, np.ndarray]] = {}


def cache_directory() -> Path | None:
    """The directory of the full-sphere tables: ``$SCSIM_CACHE_DIR`` if set (``off``: none), else
    ``pressure_tables`` in the user's cache directory (``platformdirs``; ``~/.cache/spacecraft_sim``)."""
    env = os.environ.get(CACHE_ENV)
    if env is not None:
        return None if env.strip().lower() in ("", "off", "none", "0") else Path(env)
    try:
        from platformdirs import user_cache_dir

        base = Path(user_cache_dir("spacecraft_sim"))
    except ImportError:  # pragma: no cover - platformdirs is installed with the toolchain
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "spacecraft_sim"
    return base / "pressure_tables"


def _source_bytes(mod: ModuleType) -> bytes:
    """The source of a module, or of every module of a package (sorted by path); without source, the
    compiled code of its functions."""
    paths = sorted(Path(p).rglob("*.py") for p in getattr(mod, "__path__", []))
    files = [f for group in paths for f in group] if paths else [Path(mod.__file__ or "")]
    try:
        return b"".join(f.read_bytes() for f in sorted(files))
    except OSError:
        return repr([(k, v.__code__.co_code) for k, v in sorted(vars(mod).items())
                     if hasattr(v, "__code__")]).encode()


def _code_hash() -> str:
    """Hash of the code the node values come from -- the surface model, the closed forms and the
    symmetric build -- so that the cache never outlives a change to it."""
    if not _CODE_HASH:
        from .. import surfaces
        from . import pressure_integrals, pressure_symmetry

        h = hashlib.sha256()
        for mod in (surfaces, pressure_integrals, pressure_symmetry):
            h.update(_source_bytes(mod))
        _CODE_HASH.append(h.hexdigest())
    return _CODE_HASH[0]


def _sphere_key(model: SurfaceModel, frame: np.ndarray, elevations: np.ndarray, n_azimuth: int) -> str:
    spec = {"format": _SPHERE_FORMAT, "model": repr(model), "frame": frame.tolist(),
            "elevations": elevations.tolist(), "n_azimuth": int(n_azimuth), "code": _code_hash()}
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


def _load_values(path: Path, key: str, shape: tuple[int, ...]) -> dict[bool, np.ndarray] | None:
    try:
        with np.load(path, allow_pickle=False) as z:
            if str(z["key"]) != key:
                return None
            out = {False: np.array(z["optics"]), True: np.array(z["absorbing"])}
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        log.warning("pressure-torque table cache %s unreadable (%s): building it again", path, exc)
        return None
    if any(v.shape != shape or not np.all(np.isfinite(v)) for v in out.values()):
        log.warning("pressure-torque table cache %s does not fit: building it again", path)
        return None
    return out


def _save_values(path: Path, key: str, values: dict[bool, np.ndarray]) -> bool:
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(tmp, "wb") as fh:
            np.savez(fh, key=np.array(key), optics=values[False], absorbing=values[True])
        os.replace(tmp, path)  # atomic: a concurrent reader sees the old file or the new one
        return True
    except OSError as exc:
        log.warning("could not cache the pressure-torque tables in %s: %s", path, exc)
        try:
            tmp.unlink()
        except OSError:
            pass
        return False


def _sphere_values(model: SurfaceModel, frame: np.ndarray, elevations: np.ndarray, n_azimuth: int,
                   cache: bool) -> tuple[str, dict[bool, np.ndarray]]:
    """The node values of both laws of a full-sphere table: from memory, the disk cache, or built."""
    key = _sphere_key(model, frame, elevations, n_azimuth)
    hit = _SPHERE_VALUES.get(key)
    if hit is not None:
        return key, hit
    directory = cache_directory() if cache else None
    path = None if directory is None else directory / f"{key[:40]}.npz"
    shape = (len(elevations), n_azimuth, 3)
    values = _load_values(path, key, shape) if path is not None else None
    name = model.name or "(unnamed)"
    if values is None:
        orbits = _node_orbits(model, frame, n_azimuth)
        n_rot, m = model_symmetries(model, frame, n_azimuth)
        n_dir = len(elevations) * int(np.sum(orbits[0] == np.arange(n_azimuth)))
        sym = f"{n_rot}-fold" + (" with mirror" if m is not None else "")
        log.warning("building the pressure-torque tables of surface model %r over the sphere (%d x %d "
                    "directions, %d closed forms by its %s symmetry); once: they are cached%s",
                    name, len(elevations), n_azimuth, n_dir, sym,
                    f" in {path}" if path is not None else " in memory only")
        t0 = time.perf_counter()
        values = _unit_torques(model, frame, elevations, n_azimuth, (False, True), orbits)
        saved = path is not None and _save_values(path, key, values)
        log.warning("pressure-torque tables of %r built in %.1f s%s", name, time.perf_counter() - t0,
                    f", saved to {path}" if saved else "")
    else:
        log.info("pressure-torque tables of %r loaded from %s", name, path)
    _SPHERE_VALUES[key] = values
    return key, values
