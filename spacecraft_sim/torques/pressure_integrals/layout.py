"""The plan of a surface model for the closed forms: checked once, with the geometry laid out in
arrays (kept in the frozen model's ``__dict__``); the component counts; small vector helpers."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...surfaces import (
    Geometry,
    Optics,
    PolygonOccluder,
    PrismOccluder,
    RoundOccluder,
    SurfaceModel,
)
from .polygons import _bbox, _piece_moments

NCOMP = 16
"""Components of the optical integrals: Int k dA, Int k r, Int k n x r, Int k^2 n x r, Int k n, Int k^2 n."""
NCOMP_DISS = 23
"""With the dissipative integrals: + Int r (r.(n x w)), Int k (r (w.r) - w |r|^2), Int r.(n x w)."""


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product along the last axis (numpy's np.cross is slow for small arrays)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _cross3(a, b) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@dataclass(frozen=True, eq=False)
class _Plan:
    geom: Geometry
    round_occ: RoundOccluder | None
    # receiving flat faces
    fn: np.ndarray  # (F, 3) normals
    fo: np.ndarray  # (F, 3) origins
    fe1: np.ndarray
    fe2: np.ndarray
    fr: np.ndarray  # (F,) bounding radii
    fitem: np.ndarray  # (F,)
    fopt: np.ndarray  # (F, 3) absorbed, specular, diffuse
    ffull: np.ndarray  # (F, 6) moments of the whole face
    fbox: np.ndarray  # (F, 4) x0, x1, y0, y1 of the face in its frame
    # occluders (for culling)
    qc: np.ndarray  # (Q, 3) centres
    qr: np.ndarray  # (Q,) bounding radii
    qitem: np.ndarray
    # every flat polygon that can shadow a circular wall (panels and prism faces), padded to K vertices
    pv: np.ndarray  # (NP, K, 3)
    pn: np.ndarray  # (NP, 3)
    pc: np.ndarray  # (NP,) offsets n . v
    pg: np.ndarray  # (NP, K, 3) inward edge normals n x (v_{i+1} - v_i) (0 on padding)
    pgv: np.ndarray  # (NP, K) g_i . v_i
    pitem: np.ndarray
    pprism: np.ndarray  # (NP,) bool: a face of a prism (casts only when facing the source)
    pcen: np.ndarray
    prad: np.ndarray
    wopt: np.ndarray  # (W, 3)
    # vertices of every polygon and prism occluder, concatenated; per occluder its slice (or None)
    qverts: np.ndarray  # (NV, 3)
    qslice: tuple
    prism_faces: tuple  # per occluder: None or tuple of (vertex indices into its slice, normal)
    qstarts: np.ndarray  # start of each vertex slice (occluders with vertices, in order)
    qorder: tuple  # per occluder: its index among those with vertices (or -1)


_PLAN_KEY = "_pressure_integrals_plan"  # the plan is kept in the (frozen) model's __dict__


def _round_extent_along(occ: RoundOccluder, n: np.ndarray) -> tuple[float, float]:
    """min and max of n . X over the round solid."""
    na = float(n @ occ.axis)
    nperp = math.sqrt(max(0.0, 1.0 - na * na))
    b = float(n @ occ.base)
    ends = (b, b + na * occ.length)
    return min(ends) - occ.radius * nperp, max(ends) + occ.radius * nperp


def _optics_row(o: Optics) -> list[float]:
    return [o.absorbed, o.specular, o.diffuse]


def _occluder_vertices(g: Geometry):
    chunks, slices, pfaces = [], [], []
    start = 0
    for o in g.occluders:
        if isinstance(o, RoundOccluder):
            slices.append(None)
            pfaces.append(None)
            continue
        V = o.vertices
        chunks.append(V)
        slices.append((start, start + len(V)))
        start += len(V)
        if isinstance(o, PrismOccluder):
            fl = []
            for fc in o.faces:
                ids = tuple(int(np.argmin(np.linalg.norm(V - v, axis=1))) for v in fc.vertices)
                fl.append((ids, fc.normal))
            pfaces.append(tuple(fl))
        else:
            pfaces.append(None)
    qv = np.vstack(chunks) if chunks else np.zeros((0, 3))
    starts = np.array([sl[0] for sl in slices if sl is not None], dtype=int)
    order, k = [], 0
    for sl in slices:
        order.append(k if sl is not None else -1)
        k += sl is not None
    return qv, tuple(slices), tuple(pfaces), starts, tuple(order)


def plan(model: SurfaceModel) -> _Plan:
    """Check once that the closed forms cover ``model`` (else ``NotImplementedError``) and lay its
    geometry out in arrays."""
    hit = model.__dict__.get(_PLAN_KEY)
    if hit is not None:
        return hit
    g = model.geometry
    rounds = [o for o in g.occluders if isinstance(o, RoundOccluder)]
    if len(rounds) > 1:
        raise NotImplementedError(
            f"closed-form pressure torques: at most one round part (circular cylinder or disk) per model, "
            f"got {len(rounds)}; the facet model (tests/support/facets.py) handles any layout"
        )
    r = rounds[0] if rounds else None
    faces = g.faces
    ffull = np.array([_piece_moments(list(f.poly), None) if f.poly is not None
                      else np.array([math.pi * f.disc_radius**2, 0, 0, math.pi * f.disc_radius**4 / 4, 0,
                                     math.pi * f.disc_radius**4 / 4]) for f in faces]).reshape(-1, 6)
    polys = []
    for o in g.occluders:
        if isinstance(o, PolygonOccluder):
            polys.append((o, False))
        elif isinstance(o, PrismOccluder):
            polys.extend((fc, True) for fc in o.faces)
    K = max([len(o.vertices) for o, _ in polys], default=3)
    NP = len(polys)
    pv = np.zeros((NP, K, 3))
    pg = np.zeros((NP, K, 3))
    pgv = np.zeros((NP, K))
    for j, (o, _) in enumerate(polys):
        V = o.vertices
        k = len(V)
        pv[j, :k] = V
        pv[j, k:] = V[-1]
        for i in range(k):
            gv = np.cross(o.normal, V[(i + 1) % k] - V[i])
            pg[j, i] = gv
            pgv[j, i] = gv @ V[i]
    p = _Plan(
        g, r,
        np.array([f.normal for f in faces]).reshape(-1, 3),
        np.array([f.origin for f in faces]).reshape(-1, 3),
        np.array([f.e1 for f in faces]).reshape(-1, 3),
        np.array([f.e2 for f in faces]).reshape(-1, 3),
        np.array([f.bound_radius for f in faces]),
        np.array([f.item for f in faces], dtype=int),
        np.array([_optics_row(f.optics) for f in faces]).reshape(-1, 3),
        ffull,
        np.array([_bbox(list(f.poly)) if f.poly is not None else
                  (-f.disc_radius, f.disc_radius, -f.disc_radius, f.disc_radius) for f in faces]).reshape(-1, 4),
        np.array([o.centre for o in g.occluders]).reshape(-1, 3),
        np.array([o.bound_radius for o in g.occluders]),
        np.array([o.item for o in g.occluders], dtype=int),
        pv,
        np.array([o.normal for o, _ in polys]).reshape(-1, 3),
        np.array([float(o.normal @ o.vertices[0]) for o, _ in polys]),
        pg, pgv,
        np.array([o.item for o, _ in polys], dtype=int),
        np.array([pr for _, pr in polys], dtype=bool),
        np.array([o.centre for o, _ in polys]).reshape(-1, 3),
        np.array([o.bound_radius for o, _ in polys]),
        np.array([_optics_row(w.optics) for w in g.walls]).reshape(-1, 3),
        *_occluder_vertices(g),
    )
    model.__dict__[_PLAN_KEY] = p
    return p
