"""Shadows on a flat face's plane: of convex polygons (clipped to the half-space in front of the
face) and the moments of the part of a face in the shadow of the round occluder (a stadium after an
affine map)."""

from __future__ import annotations

import math

import numpy as np

from ...surfaces import RoundOccluder
from .polygons import (
    _EPS_AREA,
    Poly,
    _area,
    _bbox,
    _clip,
    _difference,
    _hull,
    _poly_disc_moments,
    _poly_moments,
)


def _project_polygon(verts: np.ndarray, origin, n, p1, p2, eps: float) -> Poly | None:
    """Shadow (along s) on the face plane of the part of a 3-D convex polygon in front of the plane.

    With ``O = origin``, ``x = p1 . (X - O)``, ``y = p2 . (X - O)`` are the in-plane coordinates of
    ``X`` moved along ``s`` onto the plane; the polygon is first clipped to ``n . (X - O) >= eps``."""
    rel = verts - origin
    d = rel @ n
    if d.max() <= eps:
        return None
    xs = rel @ p1
    ys = rel @ p2
    return _shadow_of(list(zip(xs.tolist(), ys.tolist(), d.tolist(), strict=True)), eps)


def _subtract(pieces: list[Poly], shadow: Poly) -> list[Poly]:
    bx0, bx1, by0, by1 = _bbox(shadow)
    out = []
    for pc in pieces:
        x0, x1, y0, y1 = _bbox(pc)
        if x1 <= bx0 or x0 >= bx1 or y1 <= by0 or y0 >= by1:
            out.append(pc)
        else:
            out.extend(_difference(pc, shadow))
    return out


def _round_shadow_moments(pieces: list[Poly], occ: RoundOccluder, s: np.ndarray, origin, e1, e2, p1, p2, n,
                          eps: float, disc: float | None) -> tuple[np.ndarray, list[Poly] | None]:
    """Moments (face 2-D frame) of the parts of ``pieces`` in the round occluder's shadow.

    The shadow is mapped along ``s`` onto the occluder's base plane, where it is the stadium
    hull(disk(0, R), disk(delta, R)) = rectangle + two half-disks (disjoint).  Returns (moments, None),
    or (zeros, replacement pieces) when a cylinder is seen side-on and its shadow is a polygon."""
    a = occ.axis
    a_s = float(a @ s)
    L = occ.length
    if abs(a_s) < 1e-7:
        if L == 0.0:
            return np.zeros(6), None  # a disk seen edge-on casts no shadow
        q = np.cross(a, s)
        q /= np.linalg.norm(q)
        R = occ.radius
        quad = np.array([occ.base - R * q, occ.base + R * q, occ.base + L * a + R * q, occ.base + L * a - R * q])
        sh = _project_polygon(quad, origin, n, p1, p2, -eps)
        if sh is None:
            return np.zeros(6), None
        return np.zeros(6), _subtract(pieces, _hull(sh))
    if disc is not None:
        raise NotImplementedError("closed-form pressure torques: a round shadow on a disk; the facet model "
                                  "(tests/support/facets.py) handles it")

    def qv(v):  # linear part of the map (face plane -> base plane, along s)
        return v - (float(a @ v) / a_s) * s

    u_o, w_o = occ.u, occ.w
    z0 = qv(origin - occ.base)
    zeta0 = np.array([u_o @ z0, w_o @ z0])
    qe1, qe2 = qv(e1), qv(e2)
    G = np.array([[u_o @ qe1, u_o @ qe2], [w_o @ qe1, w_o @ qe2]])
    det = float(G[0, 0] * G[1, 1] - G[0, 1] * G[1, 0])
    if abs(det) < 1e-300:
        return np.zeros(6), None
    H = np.array([[G[1, 1], -G[0, 1]], [-G[1, 0], G[0, 0]]]) / det
    R = occ.radius
    delta = -(L / a_s) * np.array([float(u_o @ s), float(w_o @ s)])
    dl = float(math.hypot(delta[0], delta[1]))
    g00, g01, g10, g11 = G[0, 0], G[0, 1], G[1, 0], G[1, 1]
    z0x, z0y = float(zeta0[0]), float(zeta0[1])
    sx0, sx1 = min(0.0, delta[0]) - R, max(0.0, delta[0]) + R
    sy0, sy1 = min(0.0, delta[1]) - R, max(0.0, delta[1]) + R
    mc = np.zeros(6)
    # Only the part of the occluder in front of the face's plane casts a shadow.  A disk: clip to the
    # half-plane of its points in front (in disk coordinates).  A cylinder: each convex piece meets the
    # stadium in one convex set, whose lines cross the cylinder either all in front of the face or all
    # behind it (the face does not enter the solid); one ray from its centroid decides.
    clip_h = (float(n @ u_o), float(n @ w_o), float(n @ (occ.base - origin)) - eps) if L == 0.0 else None
    for pc in pieces:
        mp = [(z0x + g00 * x + g01 * y, z0y + g10 * x + g11 * y) for x, y in pc]
        if det < 0:
            mp = mp[::-1]
        if clip_h is not None:
            mp = _clip(mp, *clip_h)
            if len(mp) < 3:
                continue
        x0, x1, y0, y1 = _bbox(mp)
        if x1 <= sx0 or x0 >= sx1 or y1 <= sy0 or y0 >= sy1:
            continue
        if dl < 1e-12 * R:
            mk = _poly_disc_moments(mp, 0.0, 0.0, R)
            if mk[0] > 0.0 and (L == 0.0 or _in_front(mk, occ, s, origin, e1, e2, H, zeta0)):
                mc += mk
            continue
        mk = np.zeros(6)
        dx, dy = delta[0] / dl, delta[1] / dl
        rect = [(R * dy, -R * dx), (delta[0] + R * dy, delta[1] - R * dx),
                (delta[0] - R * dy, delta[1] + R * dx), (-R * dy, R * dx)]
        inter = mp
        for i in range(4):
            xa, ya = rect[i]
            xb, yb = rect[(i + 1) % 4]
            aa, bb = -(yb - ya), (xb - xa)
            inter = _clip(inter, aa, bb, -(aa * xa + bb * ya))
            if len(inter) < 3:
                break
        if len(inter) >= 3:
            mk += _poly_moments(inter)
        h0 = _clip(mp, -dx, -dy, 0.0)  # zeta . d <= 0: the half-disk at 0
        if len(h0) >= 3:
            mk += _poly_disc_moments(h0, 0.0, 0.0, R)
        h1 = _clip(mp, dx, dy, -dl)  # zeta . d >= |delta|: the half-disk at delta
        if len(h1) >= 3:
            mk += _poly_disc_moments(h1, delta[0], delta[1], R)
        if mk[0] > 0.0 and _in_front(mk, occ, s, origin, e1, e2, H, zeta0):
            mc += mk
    if mc[0] <= 0.0:
        return np.zeros(6), None
    # back to face coordinates: x = H zeta + x0 with x0 = -H zeta0, dx dy = dzeta / |det G|
    Ac, mcv = mc[0], np.array([mc[1], mc[2]])
    Sc = np.array([[mc[3], mc[4]], [mc[4], mc[5]]])
    x0v = -H @ zeta0
    Hm = H @ mcv
    jac = abs(1.0 / det)
    m = jac * (Hm + x0v * Ac)
    S = jac * (H @ Sc @ H.T + np.outer(Hm, x0v) + np.outer(x0v, Hm) + np.outer(x0v, x0v) * Ac)
    return np.array([jac * Ac, m[0], m[1], S[0, 0], S[0, 1], S[1, 1]]), None


def _in_front(mk: np.ndarray, occ: RoundOccluder, s, origin, e1, e2, H, zeta0) -> bool:
    """Whether the ray along ``s`` from the face point under the centroid of ``mk`` (cap space) meets
    the cylinder in front of the face (t > 0)."""
    zc = np.array([mk[1] / mk[0], mk[2] / mk[0]])
    xy = H @ (zc - zeta0)
    X = origin + xy[0] * e1 + xy[1] * e2
    a = occ.axis
    rel = X - occ.base
    sa = float(a @ s)
    ra = float(a @ rel)
    t_ax = sorted(((0.0 - ra) / sa, (occ.length - ra) / sa))
    dp = s - sa * a
    rp = rel - ra * a
    A = float(dp @ dp)
    if A < 1e-300:
        t_mid = 0.5 * (t_ax[0] + t_ax[1])
    else:
        B = float(rp @ dp)
        C = float(rp @ rp) - occ.radius**2
        disc = max(B * B - A * C, 0.0)
        sq = math.sqrt(disc)
        lo, hi = max((-B - sq) / A, t_ax[0]), min((-B + sq) / A, t_ax[1])
        t_mid = 0.5 * (lo + hi)
    return t_mid > 0.0


def _shadow_of(pts: list, eps: float) -> Poly | None:
    """Shadow polygon from projected vertices ``(x, y, d)`` (``d`` the height above the face plane):
    the part with ``d >= eps`` (in front of the face), oriented counter-clockwise."""
    dmin = min(p[2] for p in pts)
    if dmin < eps:
        if max(p[2] for p in pts) <= eps:
            return None
        out = []
        px, py, pd = pts[-1]
        for x, y, dd in pts:
            if dd >= eps:
                if pd < eps:
                    t = (pd - eps) / (pd - dd)
                    out.append((px + t * (x - px), py + t * (y - py), eps))
                out.append((x, y, dd))
            elif pd >= eps:
                t = (pd - eps) / (pd - dd)
                out.append((px + t * (x - px), py + t * (y - py), eps))
            px, py, pd = x, y, dd
        pts = out
        if len(pts) < 3:
            return None
    poly = [(x, y) for x, y, _ in pts]
    a = _area(poly)
    if abs(a) <= _EPS_AREA:
        return None
    return poly if a > 0 else poly[::-1]
