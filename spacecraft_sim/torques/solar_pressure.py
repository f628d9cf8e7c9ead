"""Solar radiation pressure torque (seed 000, "Electromagnetic Radiation", Eqs. 6-8).

Seed 000 takes from Beletskii, for a surface of reflection coefficient ``eps0`` and the unit vector
``tau`` towards the sun (the OCR's "directed from sun" contradicts its own panel result; the closed
form ``m+ = (-c0 b0 L2 S, 0, a0 b0 L2 S)`` for panels at ``+L2`` facing ``+y`` needs ``tau`` towards the
sun)::

    m+ = tau x Int r (n . tau) ds,   m- = 2 Int (n x r)(n . tau)^2 ds,   T = P [(1 - eps0) m+ + eps0 m-]

over the sunlit surface.  Here each surface has its own optics (absorbed, specular, diffuse; Eq. 8 is
the case diffuse = 0, specular = eps0) and the integrals are evaluated in closed form over the lit part
of every surface, with the shadows the parts cast on one another -- the panel ring on the cylinder
wall (the paper's ``Phi1, Phi2`` limits between panels and the shaded length along the wall), and the
body on the panels when the sun is on the other side (which the paper assumes never happens).  See
:mod:`spacecraft_sim.torques.pressure_integrals` for the derivation.

Fast mode (the paper's "compute and store torque over one spin cycle and interpolate"):
:class:`SolarTorqueTable`.  The same table over the whole sphere of directions,
:meth:`SolarTorqueTable.sphere` (built once from the closed form using the symmetries the surface model
is checked to have, kept in the user's cache directory), is what the batch evaluation of the torque
sources uses in place of the closed form (:meth:`SolarTorqueTable.many`).
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import time
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from ..surfaces import (
    CircularWall,
    Geometry,
    PolygonOccluder,
    PrismOccluder,
    RoundOccluder,
    SurfaceModel,
    azimuth_frame,
)
from .pressure_integrals import lit_components, optical_force_torque, pressure_force_torque

log = logging.getLogger(__name__)


def solar_pressure_force_torque(sun_dir_body: ArrayLike, pressure_pa: float,
                                model: SurfaceModel) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and torque (N m), body frame, of solar pressure ``pressure_pa`` (Pa; 0 in eclipse)
    arriving from ``sun_dir_body`` (unit vector spacecraft -> sun, body frame)."""
    if pressure_pa == 0.0:
        return np.zeros(3), np.zeros(3)
    return pressure_force_torque(model, sun_dir_body, pressure_pa)


def solar_pressure_torque(sun_dir_body: ArrayLike, pressure_pa: float, model: SurfaceModel) -> np.ndarray:
    """Solar radiation pressure torque, N m, body frame -- seed 000, Eqs. (6)-(8), in closed form
    with per-surface optics and the shadows the parts cast on each other.

    ``sun_dir_body``: unit vector from the spacecraft to the sun in the body frame; ``pressure_pa``:
    the radiation pressure on a surface normal to the sun line (``E0 / c`` scaled by distance and
    the eclipse fraction; 0 in eclipse).  Seed 000 uses ``P = 1e-7 lb/ft^2 = 4.788e-6 Pa``."""
    return solar_pressure_force_torque(sun_dir_body, pressure_pa, model)[1]


# ------------------------------------------------------------------------------------------------
# symmetries of a surface model about a table's axis
# ------------------------------------------------------------------------------------------------

_SYM_TOL = 1e-9
"""Relative tolerance (of the geometry's scale) of the symmetry check."""


def _rotation(frame: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` about the frame's axis ``a`` (``u`` towards ``w``), body coordinates."""
    u, w, a = frame
    c, s = math.cos(angle), math.sin(angle)
    return np.outer(a, a) + c * (np.outer(u, u) + np.outer(w, w)) + s * (np.outer(w, u) - np.outer(u, w))


def _mirror(frame: np.ndarray, azimuth: float) -> np.ndarray:
    """Reflection in the plane through the axis ``a`` and the azimuth ``azimuth``."""
    u, w, _ = frame
    t = -math.sin(azimuth) * u + math.cos(azimuth) * w
    return np.eye(3) - 2.0 * np.outer(t, t)


def _features(g: Geometry) -> dict[int, list[tuple]]:
    """Per item (the parts a face is never shadowed by), everything of it that the closed forms read:
    ``(kind, numbers, vector, signed, points)`` -- the numbers (optics, radii) must be equal, the vector
    (a receiving face's outward normal, ``signed``; an occluder's plane or axis, either sign) and the
    points (polygon vertices, a prism's vertices, a disk's centre, a cylinder's axis ends) must map."""
    items: dict[int, list[tuple]] = {}

    def add(item: int, f: tuple) -> None:
        items.setdefault(item, []).append(f)

    for f in g.faces:
        opt = (f.optics.absorbed, f.optics.specular, f.optics.diffuse)
        if f.poly is None:
            add(f.item, ("disc", opt + (float(f.disc_radius),), f.normal, True, f.origin[None, :]))
        else:
            pts = np.array([f.origin + x * f.e1 + y * f.e2 for x, y in f.poly])
            add(f.item, ("face", opt, f.normal, True, pts))
    for wl in g.walls:
        assert isinstance(wl, CircularWall)
        opt = (wl.optics.absorbed, wl.optics.specular, wl.optics.diffuse)
        add(wl.item, ("wall", opt + (wl.radius,), None, False,
                      np.array([wl.origin + wl.y0 * wl.a, wl.origin + wl.y1 * wl.a])))
    for o in g.occluders:
        if isinstance(o, PolygonOccluder):
            add(o.item, ("plate", (), o.normal, False, o.vertices))
        elif isinstance(o, PrismOccluder):
            add(o.item, ("prism", (), None, False, o.vertices))
        else:
            assert isinstance(o, RoundOccluder)
            add(o.item, ("round", (o.radius, o.length), o.axis, False,
                         np.array([o.base, o.base + o.length * o.axis])))
    return items


def _feature_maps(x: tuple, y: tuple, tol: float) -> bool:
    if x[0] != y[0] or len(x[1]) != len(y[1]) or any(abs(p - q) > 1e-12 for p, q in zip(x[1], y[1], strict=True)):
        return False
    if x[2] is not None:
        d = float(np.max(np.abs(x[2] - y[2])))
        if not x[3]:
            d = min(d, float(np.max(np.abs(x[2] + y[2]))))
        if d > 1e-9:
            return False
    P, Q = x[4], y[4]
    if P.shape != Q.shape:
        return False
    near = np.linalg.norm(P[:, None, :] - Q[None, :, :], axis=2) <= tol
    return bool(near.any(axis=1).all() and near.any(axis=0).all())


def _maps_onto_itself(items: dict[int, list[tuple]], m: np.ndarray, tol: float) -> bool:
    """Whether the linear map ``m`` (about the centre of mass) takes every item onto an item (a
    bijection of the items, each feature onto a feature)."""
    free = set(items)
    for feats in items.values():
        moved = [(k, nums, None if v is None else m @ v, sg, pts @ m.T) for k, nums, v, sg, pts in feats]
        for j in sorted(free):
            target = items[j]
            if len(target) != len(moved):
                continue
            used = [False] * len(target)
            for f in moved:
                for i, h in enumerate(target):
                    if not used[i] and _feature_maps(f, h, tol):
                        used[i] = True
                        break
                else:
                    break
            if all(used):
                free.discard(j)
                break
        else:
            return False
    return True


def model_symmetries(model: SurfaceModel, frame: np.ndarray, n_azimuth: int) -> tuple[int, int | None]:
    """The symmetries of ``model`` about the axis ``a`` of ``frame`` (rows ``u, w, a``, through the centre
    of mass) that an azimuth grid of ``n_azimuth`` nodes is closed under: ``(n, m)``, the model mapping
    onto itself under the rotations by ``2 pi / n`` (``n`` dividing ``n_azimuth``; 1 if none) and, unless
    ``m`` is None, under the mirror in the plane through the axis at azimuth ``m pi / n_azimuth``.

    The check is on the compiled geometry -- every receiving face with its optics and outward normal,
    every wall, every occluder, and the item each belongs to -- which is everything the closed forms of
    :mod:`~spacecraft_sim.torques.pressure_integrals` read besides the direction.  A map ``g`` that takes
    it onto itself therefore gives ``T(g s) = det(g) g T(s)`` for the torque (a pseudovector) of every
    direction ``s``.  For the ARRS (hexagonal body and six panels on its faces): ``(6, 0)``."""
    g = model.geometry
    items = _features(g)
    tol = _SYM_TOL * g.scale
    u, w, _ = frame
    n_rot = 1
    for n in range(12, 1, -1):
        if n_azimuth % n == 0 and _maps_onto_itself(items, _rotation(frame, 2.0 * math.pi / n), tol):
            n_rot = n
            break
    # a mirror plane through the axis takes the face farthest from the axis onto a face like it
    rho = [float(np.hypot(f.origin @ u, f.origin @ w)) for f in g.faces]
    cands: list[int] = []
    half = math.pi / n_azimuth  # mirror azimuths on the grid: multiples of half a step
    if not rho or max(rho) <= tol:
        cands = [0]
    else:
        f0 = int(np.argmax(rho))
        phi0 = math.atan2(float(g.faces[f0].origin @ w), float(g.faces[f0].origin @ u))
        for f, r in zip(g.faces, rho, strict=True):
            if abs(r - rho[f0]) <= tol and f.optics == g.faces[f0].optics:
                phi = 0.5 * (phi0 + math.atan2(float(f.origin @ w), float(f.origin @ u)))
                m = phi / half
                if abs(m - round(m)) < 1e-6:
                    cands.append(round(m) % n_azimuth)
    for m in sorted(set(cands)):
        if _maps_onto_itself(items, _mirror(frame, m * half), tol):
            return n_rot, m
    return n_rot, None


def _node_orbits(model: SurfaceModel, frame: np.ndarray, n_azimuth: int) -> tuple[np.ndarray, np.ndarray]:
    """For every azimuth node ``j`` of a grid of ``n_azimuth``: the node ``src[j]`` whose torque gives
    it, ``T_j = Q[j] @ T_src[j]`` at every elevation (``src[j] == j``: computed from the closed form)."""
    n_rot, m = model_symmetries(model, frame, n_azimuth)
    j = np.arange(n_azimuth)
    shift = n_azimuth // n_rot
    ops = []
    for k in range(n_rot):
        R = _rotation(frame, 2.0 * math.pi * k / n_rot)
        ops.append(((j + k * shift) % n_azimuth, R))
        if m is not None:
            ops.append(((m - j + k * shift) % n_azimuth, -(R @ _mirror(frame, m * math.pi / n_azimuth))))
    src = np.full(n_azimuth, -1)
    Q = np.zeros((n_azimuth, 3, 3))
    for c in range(n_azimuth):
        if src[c] >= 0:
            continue
        src[c] = c
        Q[c] = np.eye(3)
        for perm, G in ops:
            t = perm[c]
            if src[t] < 0:
                src[t] = c
                Q[t] = G
    return src, Q


def _unit_torque_rows(model: SurfaceModel, frame: np.ndarray, elevations: np.ndarray, n_azimuth: int,
                      laws: Sequence[bool], nodes: np.ndarray) -> dict[bool, np.ndarray]:
    """Rows of :func:`_unit_torques` (its elevations ``elevations``, its azimuth ``nodes``); a
    top-level function so that worker processes can run it."""
    step = 2.0 * math.pi / n_azimuth
    u, w, a = frame
    out = {bool(law): np.zeros((len(elevations), n_azimuth, 3)) for law in laws}
    for i, e in enumerate(elevations):
        ce = math.cos(e)
        for j in nodes:
            s = ce * math.cos(step * j) * u + ce * math.sin(step * j) * w + math.sin(e) * a
            s = s / math.sqrt(float(s @ s))
            lit = lit_components(model, s)
            for law, T in out.items():
                T[i, j] = optical_force_torque(lit, s, 1.0, law)[1]
    return out


PARALLEL_MIN_DIRECTIONS = 4000
"""A table with at least this many closed forms is built by one worker process per core."""


def _unit_torques(model: SurfaceModel, frame: np.ndarray, elevations: np.ndarray, n_azimuth: int,
                  laws: Sequence[bool], orbits: tuple[np.ndarray, np.ndarray] | None = None) -> dict[bool, np.ndarray]:
    """Torque per unit pressure, ``(n_elevation, n_azimuth, 3)``, at the nodes of a table, for each law
    (``absorbing`` False: the model's optics; True: every surface absorbing), from one evaluation of the
    lit integrals per direction; with ``orbits`` (:func:`_node_orbits`) only at the nodes they name.
    A large table is built in worker processes (``spawn``: safe whatever threads this process runs),
    row blocks in elevation; the values are the same as in one process, node for node."""
    nodes = np.arange(n_azimuth) if orbits is None else np.nonzero(orbits[0] == np.arange(n_azimuth))[0]
    workers = min(os.cpu_count() or 1, 8)
    if workers > 1 and len(elevations) * len(nodes) >= PARALLEL_MIN_DIRECTIONS:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        blocks = np.array_split(np.arange(len(elevations)), 4 * workers)
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            parts = list(pool.map(_unit_torque_rows, *zip(*[(model, frame, elevations[b], n_azimuth, laws, nodes)
                                                             for b in blocks], strict=True)))
        out = {bool(law): np.concatenate([p[bool(law)] for p in parts]) for law in laws}
    else:
        out = _unit_torque_rows(model, frame, elevations, n_azimuth, laws, nodes)
    if orbits is not None:
        src, Q = orbits
        rest = np.nonzero(src != np.arange(n_azimuth))[0]
        for T in out.values():
            T[:, rest] = np.einsum("jkl,ejl->ejk", Q[rest], T[:, src[rest]])
    return out


# ------------------------------------------------------------------------------------------------
# the disk cache of the full-sphere tables
# ------------------------------------------------------------------------------------------------

CACHE_ENV = "SCSIM_CACHE_DIR"
"""Environment variable: the directory of the table cache (``off``: no disk cache)."""
_SPHERE_FORMAT = 1
_CODE_HASH: list[str] = []
_SPHERE_VALUES: dict[str, dict[bool, np.ndarray]] = {}
_SPHERE_TABLES: dict[tuple[str, bool], SolarTorqueTable] = {}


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


def _code_hash() -> str:
    """Hash of the code the node values come from -- the surface model, the closed forms and the
    symmetric build -- so that the cache never outlives a change to it."""
    if not _CODE_HASH:
        import inspect

        from . import pressure_integrals
        from ..surfaces import geometry, model, parts

        h = hashlib.sha256()
        for mod in (parts, geometry, model, pressure_integrals):
            try:
                h.update(Path(mod.__file__ or "").read_bytes())
            except OSError:  # no source: the compiled code of its functions
                h.update(repr([(k, v.__code__.co_code) for k, v in sorted(vars(mod).items())
                               if hasattr(v, "__code__")]).encode())
        for fn in (_rotation, _mirror, _features, _feature_maps, _maps_onto_itself, model_symmetries,
                   _node_orbits, _unit_torques):
            try:
                h.update(inspect.getsource(fn).encode())
            except OSError:
                h.update(fn.__code__.co_code)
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


# ------------------------------------------------------------------------------------------------
# fast mode
# ------------------------------------------------------------------------------------------------

SPHERE_STEP_DEG = 0.5
"""Grid step (degrees, azimuth and elevation) of :meth:`SolarTorqueTable.sphere`."""


@dataclass(frozen=True)
class TableErrorReport:
    """Fast mode against the full model at sun directions between the table's nodes."""

    pressure_pa: float
    samples: int
    max_abs_error: float
    """Largest |T_table - T_full|, N m."""
    rms_error: float
    """RMS of |T_table - T_full|, N m."""
    max_torque: float
    """Largest |T_full| over the samples, N m."""
    worst_azimuth: float
    worst_elevation: float

    @property
    def max_relative_error(self) -> float:
        """``max_abs_error / max_torque``."""
        return self.max_abs_error / self.max_torque if self.max_torque > 0 else 0.0


class SolarTorqueTable:
    """Solar torque tabulated over one spin cycle and interpolated (seed 000's fast mode).

    The torque per unit pressure is computed by the full closed form at ``n_azimuth`` sun azimuths
    about the spin axis (``axis``, default body +y; azimuth measured from ``reference``, default body
    +x, right-handed about the axis), at the sun elevation(s) ``elevation`` (rad above the spin plane,
    positive towards +axis), and interpolated with a periodic cubic spline in azimuth.

    With one elevation (the paper's mode) the sun's actual elevation is ignored: the table stands for
    a spinner whose spin axis keeps its angle to the sun.  With a sequence of elevations (increasing,
    at least two) the torque is also interpolated in elevation (cubic through the four nearest rows,
    linear with two or three); outside the grid the full model is evaluated instead.

    ``absorbing=True`` tabulates the absorbing law (every surface absorbs): the aerodynamic torque's
    fast mode, :class:`spacecraft_sim.torques.aerodynamic.AerodynamicTorqueTable`.

    ``symmetric=True`` computes the closed form only at the nodes the model's symmetries about the
    axis do not give (:func:`model_symmetries`; the same values to rounding, up to ``2 n`` times fewer
    evaluations).  :meth:`sphere` is the table over every direction, disk-cached; :meth:`many` evaluates
    any table at many directions at once.
    """

    def __init__(self, model: SurfaceModel, elevation: float | Sequence[float], n_azimuth: int = 360,
                 axis: ArrayLike = (0.0, 1.0, 0.0), reference: ArrayLike | None = None,
                 absorbing: bool = False, *, symmetric: bool = False) -> None:
        if n_azimuth < 8:
            raise ValueError("n_azimuth: at least 8")
        frame = azimuth_frame(axis, reference)
        el = self._elevation_grid(elevation)
        self._setup(model, frame, el, n_azimuth, absorbing)
        orbits = _node_orbits(model, frame, self.n_azimuth) if symmetric else None
        self._fit(_unit_torques(model, frame, el, self.n_azimuth, (self.absorbing,), orbits)[self.absorbing])

    @staticmethod
    def _elevation_grid(elevation: float | Sequence[float]) -> np.ndarray:
        el = np.atleast_1d(np.asarray(elevation, dtype=float))
        if el.ndim != 1 or (len(el) > 1 and np.any(np.diff(el) <= 0)):
            raise ValueError("elevation: a number or an increasing sequence")
        if np.any(np.abs(el) > 0.5 * math.pi):
            raise ValueError("elevation: within [-pi/2, pi/2]")
        return el

    def _setup(self, model: SurfaceModel, frame: np.ndarray, el: np.ndarray, n_azimuth: int, absorbing: bool) -> None:
        self.model = model
        self.absorbing = bool(absorbing)
        self.frame = frame
        self.elevations = el
        self.outside = 0
        """Calls outside the elevation grid (answered by the full model)."""
        self.n_azimuth = int(n_azimuth)
        self.step = 2.0 * math.pi / self.n_azimuth

    def _fit(self, values: np.ndarray, fft: bool = False) -> None:
        """Periodic cubic splines in azimuth through the node values ``(n_elevation, n_azimuth, 3)``:
        scipy's, row by row, or (``fft``) the same splines from one FFT solve of every row's slopes."""
        n = self.n_azimuth
        cells = np.empty((len(values), n, 4, 3))
        if fft:
            # C2 periodic cubic on a uniform grid: m[j-1] + 4 m[j] + m[j+1] = 3 (y[j+1] - y[j-1]) / h
            h = self.step
            y0 = values
            y1 = np.roll(values, -1, axis=1)
            rhs = (3.0 / h) * (y1 - np.roll(values, 1, axis=1))
            lam = 4.0 + 2.0 * np.cos(2.0 * math.pi * np.arange(n // 2 + 1) / n)
            m0 = np.fft.irfft(np.fft.rfft(rhs, axis=1) / lam[None, :, None], n, axis=1)
            m1 = np.roll(m0, -1, axis=1)
            d = (y1 - y0) / h
            cells[:, :, 0] = (m0 + m1 - 2.0 * d) / (h * h)
            cells[:, :, 1] = (3.0 * d - 2.0 * m0 - m1) / h
            cells[:, :, 2] = m0
            cells[:, :, 3] = y0
        else:
            az = self.step * np.arange(n + 1)
            for i, T in enumerate(values):
                T = np.vstack([T, T[:1]])
                cells[i] = CubicSpline(az, T, bc_type="periodic", axis=0).c.transpose(1, 0, 2)
        self._power = np.ascontiguousarray(cells.transpose(2, 0, 1, 3)).reshape(4, -1, 3)
        """Per power of the azimuth offset (cubic first), the coefficients of every (row, interval)."""
        self._coef = self._power.reshape(4, len(values), n, 3).transpose(1, 0, 2, 3)  # (n_el, 4, n, 3) view

    @classmethod
    def sphere(cls, model: SurfaceModel, absorbing: bool = False, step_deg: float = SPHERE_STEP_DEG,
               axis: ArrayLike = (0.0, 1.0, 0.0), reference: ArrayLike | None = None,
               cache: bool = True) -> SolarTorqueTable:
        """The table over the whole sphere: elevations from -90 to +90 degrees and azimuths every
        ``step_deg`` (``90 / step_deg`` a whole number; 0 and the poles are nodes), so that no direction
        is outside.  The stand-in for the closed form in the sources' batch evaluation.

        The node values of both laws (the model's optics and all absorbing) come from one evaluation of
        the lit integrals per direction, only at the nodes the model's symmetries about the axis do not
        give (:func:`model_symmetries`): for the ARRS, 361 x 61 directions of 361 x 720, ~10 s.  They
        are built once and kept in :func:`cache_directory` under a hash of the surface model, the grid
        and the closed forms' code (``cache=False``: memory only), with a log line (warning level) when
        they are built.  Tables are shared within the process.

        Accuracy on the ARRS at 0.5 degrees, relative to the peak torque (all node midpoints of a
        0.25-degree sweep; tests/physics/test_pressure_batch.py): 1.35e-3 at most anywhere, where shadow
        edges run parallel to panel edges (elevations 44 to 56 degrees either side), 9e-5 within 40
        degrees of the spin plane, 4.1e-4 over the sun elevations of seed 000's flight (-47 to -41),
        3e-6 within 5 degrees of the poles; the mean over a spin cycle, what precesses the spin axis,
        within 8e-7 (the spin-axis and radial means exactly zero, as the mirror symmetry makes them)."""
        k = round(90.0 / float(step_deg))
        if k < 2 or abs(k * float(step_deg) - 90.0) > 1e-9:
            raise ValueError(f"step_deg: 90 / step_deg must be a whole number >= 2, got {step_deg!r}")
        el = np.radians(np.arange(-k, k + 1) * 90.0 / k)
        frame = azimuth_frame(axis, reference)
        key, values = _sphere_values(model, frame, el, 4 * k, cache)
        hit = _SPHERE_TABLES.get((key, bool(absorbing)))
        if hit is None:
            hit = cls.__new__(cls)
            hit._setup(model, frame, el, 4 * k, absorbing)
            hit._fit(values[bool(absorbing)], fft=True)
            _SPHERE_TABLES[(key, bool(absorbing))] = hit
        return hit

    def _direction(self, azimuth: float, elevation: float) -> np.ndarray:
        u, w, a = self.frame
        ce = math.cos(elevation)
        return ce * math.cos(azimuth) * u + ce * math.sin(azimuth) * w + math.sin(elevation) * a

    def _full_unit(self, azimuth: float, elevation: float) -> np.ndarray:
        return pressure_force_torque(self.model, self._direction(azimuth, elevation), 1.0, self.absorbing)[1]

    def _row(self, i: int, azimuth: float) -> np.ndarray:
        x = azimuth % (2.0 * math.pi)
        k = min(int(x / self.step), self.n_azimuth - 1)
        t = x - k * self.step
        c = self._coef[i, :, k]
        return ((c[0] * t + c[1]) * t + c[2]) * t + c[3]

    def torque_at(self, azimuth: float, elevation: float | None = None, pressure_pa: float = 1.0) -> np.ndarray:
        """Interpolated torque, N m, for the sun at ``azimuth`` (and ``elevation``) in the body."""
        el = self.elevations
        if len(el) == 1 or elevation is None:
            return pressure_pa * self._row(0, azimuth)
        e = float(elevation)
        if e < el[0] or e > el[-1]:
            self.outside += 1
            return pressure_pa * self._full_unit(azimuth, e)
        j = int(np.searchsorted(el, e, side="right")) - 1
        j = min(max(j, 0), len(el) - 2)
        # the cubic's four rows stay on one side of elevation 0, where faces perpendicular to the spin
        # axis turn from lit to dark and the torque has a kink
        lo_i, hi_i = 0, len(el) - 1
        linear = False
        if el[0] < 0.0 < el[-1]:
            k0 = int(np.searchsorted(el, 0.0))  # first row at or above 0
            if el[k0] == 0.0:
                lo_i, hi_i = (k0, hi_i) if e >= 0.0 else (lo_i, k0)
            elif e >= el[k0]:
                lo_i = k0
            elif e <= el[k0 - 1]:
                hi_i = k0 - 1
            else:
                linear = True  # between the two rows that bracket 0
        if linear or hi_i - lo_i < 3:
            f = (e - el[j]) / (el[j + 1] - el[j])
            return pressure_pa * ((1.0 - f) * self._row(j, azimuth) + f * self._row(j + 1, azimuth))
        i0 = min(max(j - 1, lo_i), hi_i - 3)
        nodes = el[i0:i0 + 4]
        out = np.zeros(3)
        for m in range(4):
            lm = 1.0
            for q in range(4):
                if q != m:
                    lm *= (e - nodes[q]) / (nodes[m] - nodes[q])
            out += lm * self._row(i0 + m, azimuth)
        return pressure_pa * out

    def __call__(self, sun_dir_body: ArrayLike, pressure_pa: float) -> np.ndarray:
        """Torque, N m, body frame -- the drop-in for :func:`solar_pressure_torque`."""
        if pressure_pa == 0.0:
            return np.zeros(3)
        s = np.asarray(sun_dir_body, dtype=float)
        u, w, a = self.frame
        az = math.atan2(float(s @ w), float(s @ u))
        el = math.asin(max(-1.0, min(1.0, float(s @ a) / float(np.linalg.norm(s)))))
        return self.torque_at(az, el, pressure_pa)

    # -- many directions at once ------------------------------------------------------------------

    def many(self, sun_dir_body: ArrayLike, pressure_pa: ArrayLike) -> np.ndarray:
        """:meth:`__call__` at ``N`` directions at once: ``sun_dir_body`` ``(N, 3)``, ``pressure_pa``
        ``(N,)`` or one number -> ``(N, 3)`` N m (zero where the pressure is 0).

        The same interpolant (the same rows, weights and splines as :meth:`torque_at`, to rounding),
        evaluated with numpy element by element: a row's torque depends on that row's inputs alone, not
        on the other rows of the batch.  Directions outside the elevation grid get the full model, one
        by one (never, for :meth:`sphere` tables)."""
        s = np.asarray(sun_dir_body, dtype=float).reshape(-1, 3)
        p = np.broadcast_to(np.asarray(pressure_pa, dtype=float), (len(s),))
        out = np.zeros((len(s), 3))
        on = np.nonzero(p != 0.0)[0]
        if len(on):
            out[on] = p[on, None] * self._unit_many(s[on])
        return out

    def _unit_many(self, s: np.ndarray) -> np.ndarray:
        u, w, a = self.frame
        x, y, z = (np.ascontiguousarray(s[:, i]) for i in range(3))
        su = x * u[0] + y * u[1] + z * u[2]
        sw = x * w[0] + y * w[1] + z * w[2]
        sa = x * a[0] + y * a[1] + z * a[2]
        az = np.arctan2(sw, su)
        el = np.arcsin(np.clip(sa / np.sqrt(x * x + y * y + z * z), -1.0, 1.0))
        return self.unit_torque_at(az, el)

    def unit_torque_at(self, azimuth: ArrayLike, elevation: ArrayLike) -> np.ndarray:
        """:meth:`torque_at` per unit pressure at ``N`` (azimuth, elevation) pairs: ``(N, 3)``."""
        az = np.ascontiguousarray(np.asarray(azimuth, dtype=float).reshape(-1))
        e = np.ascontiguousarray(np.asarray(elevation, dtype=float).reshape(-1))
        N = len(az)
        el = self.elevations
        n_el = len(el)
        n = self.n_azimuth
        # azimuth interval and offset (as _row)
        x = np.mod(az, 2.0 * math.pi)
        kf = np.floor(x / self.step)
        kf[~np.isfinite(kf)] = 0.0
        k = np.minimum(kf.astype(np.intp), n - 1)
        t = x - k * self.step
        # elevation rows and weights (as torque_at): rows i0 .. i0 + 3 (cubic) or j, j + 1 (linear)
        outside = np.zeros(N, dtype=bool)
        rows: list[np.ndarray] = [k]
        wts: list = [1.0]
        if n_el > 1:
            outside = (e < el[0]) | (e > el[-1])
            j = np.clip(np.searchsorted(el, e, side="right") - 1, 0, n_el - 2)
            lo = np.zeros(N, dtype=np.intp)
            hi = np.full(N, n_el - 1, dtype=np.intp)
            linear = np.zeros(N, dtype=bool)
            if el[0] < 0.0 < el[-1]:
                k0 = int(np.searchsorted(el, 0.0))
                if el[k0] == 0.0:
                    pos = e >= 0.0
                    lo = np.where(pos, k0, 0)
                    hi = np.where(pos, n_el - 1, k0)
                else:
                    up = e >= el[k0]
                    down = ~up & (e <= el[k0 - 1])
                    lo = np.where(up, k0, 0)
                    hi = np.where(down, k0 - 1, n_el - 1)
                    linear = ~up & ~down
            linear |= hi - lo < 3
            i0 = np.where(linear, j, np.minimum(np.maximum(j - 1, lo), hi - 3))
            nodes = [el[np.minimum(i0 + q, n_el - 1)] for q in range(4)]
            wts = []
            with np.errstate(divide="ignore", invalid="ignore"):  # the linear points' unused nodes
                for m in range(4):
                    lm = np.ones(N)
                    for q in range(4):
                        if q != m:
                            lm = lm * ((e - nodes[q]) / (nodes[m] - nodes[q]))
                    wts.append(lm)
            if linear.any():
                f = (e - nodes[0]) / (nodes[1] - nodes[0])
                wts = [np.where(linear, lin, lm) for lin, lm in zip((1.0 - f, f, 0.0, 0.0), wts, strict=True)]
            rows = [np.minimum(i0 + q, n_el - 1) * n + k for q in range(4)]
        # the spline's four powers, summed over the rows first, then Horner in t
        cp = []
        for p in range(4):
            acc = np.zeros((N, 3))
            for r, wt in zip(rows, wts, strict=True):
                acc = acc + (wt if np.ndim(wt) == 0 else wt[:, None]) * np.take(self._power[p], r, axis=0)
            cp.append(acc)
        tt = t[:, None]
        out = ((cp[0] * tt + cp[1]) * tt + cp[2]) * tt + cp[3]
        for i in np.nonzero(outside)[0]:
            out[i] = self._full_unit(float(az[i]), float(e[i]))
        self.outside += int(np.count_nonzero(outside))
        return out

    def error_report(self, pressure_pa: float = 4.788e-6, n_samples: int = 720,
                     elevations: ArrayLike | None = None) -> TableErrorReport:
        """Compare with the full closed form at azimuths half-way between the nodes (the worst place for
        the spline), at ``elevations`` (default: the table's own; midpoints too when it has several)."""
        if elevations is None:
            el = self.elevations
            if len(el) > 1:
                el = np.concatenate([el, 0.5 * (el[1:] + el[:-1])])
        else:
            el = np.atleast_1d(np.asarray(elevations, dtype=float))
        per = max(1, n_samples // len(el))
        az = (np.arange(per) + 0.5) * (2.0 * math.pi / per)
        az = np.round(az / self.step - 0.5) * self.step + 0.5 * self.step  # node midpoints
        errs, mags, where = [], [], []
        for e in el:
            for a_ in az:
                full = pressure_pa * self._full_unit(float(a_), float(e))
                fast = self.torque_at(float(a_), float(e), pressure_pa)
                errs.append(float(np.linalg.norm(fast - full)))
                mags.append(float(np.linalg.norm(full)))
                where.append((float(a_), float(e)))
        errs_a = np.array(errs)
        k = int(np.argmax(errs_a))
        return TableErrorReport(pressure_pa, len(errs), float(errs_a.max()), float(np.sqrt(np.mean(errs_a**2))),
                                float(max(mags)), where[k][0], where[k][1])


__all__ = [
    "CACHE_ENV",
    "SPHERE_STEP_DEG",
    "SolarTorqueTable",
    "TableErrorReport",
    "cache_directory",
    "model_symmetries",
    "solar_pressure_force_torque",
    "solar_pressure_torque",
]
