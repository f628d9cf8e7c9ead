"""Symmetries of a surface model about a table's axis, and the node values of a torque table built
with them: the closed form at one node per orbit of the symmetry group, the rest by the map
``T(g s) = det(g) g T(s)`` (see :func:`model_symmetries`)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from ..surfaces import (
    CircularWall,
    Geometry,
    PolygonOccluder,
    PrismOccluder,
    RoundOccluder,
    SurfaceModel,
)
from .pressure_integrals import lit_components, optical_force_torque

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
