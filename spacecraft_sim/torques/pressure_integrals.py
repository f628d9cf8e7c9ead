"""Closed-form integrals of a directed pressure over the lit surfaces of a :class:`SurfaceModel`.

Solar radiation (seed 000, Eqs. 6-8) and free-molecular aerodynamic pressure (Eqs. 11-12) are both a
flux arriving along one direction ``s`` (unit, towards the sun / the direction the spacecraft moves
into the air).  Their torque is a sum, over the *lit* region ``S`` of every surface (facing ``s`` and
not shadowed by another part), of integrals of low-degree polynomials of the position ``r``::

    m+   = s x Int_S r (n.s) dA                         (seed 000, Eq. 6)
    m-   = 2 Int_S (n x r) (n.s)^2 dA                   (Eq. 7)
    m_d  = 2/3 Int_S (n x r) (n.s) dA                   (the diffuse term)
    T    = P [(1 - specular) m+ + specular m- + diffuse m_d]     (Eq. 8 generalised)

This module evaluates those integrals exactly -- no quadrature -- for three kinds of receiving surface:

*Flat faces* (polygonal-cylinder sides and caps, panels, plates, disks).  ``n.s`` is constant, so only
the area, first and second moments of the lit region are needed.  The lit region is the face minus
the shadows of the other parts, projected along ``s`` onto the face's plane: convex polygons (panels,
the faces of a polygonal cylinder; each clipped first to the half-space in front of the face) and at
most one round shadow (a circular cylinder projects to the convex hull of two translated ellipses, a
disk to one ellipse; an affine map makes them a "stadium" of two circles and a rectangle).  The face
minus the polygons is kept as disjoint convex pieces; moments of polygons are the shoelace sums, those
of polygon-circle intersections come from Green's theorem with closed-form arc integrals.

*Circular cylinder walls* (seed 000's assumption 3).  On the wall ``r = O + R e(phi) + y a``, the
lit part faces ``s`` for ``cos(phi - phi_s) > 0`` (the paper's limits ``Phi1, Phi2`` between which the
sunlight passes between two panels), and a panel (any flat convex polygon) shadows, at each ``phi``, an
interval of ``y`` whose ends are *affine in cos(phi), sin(phi)*: the ray from the wall point crosses the
panel's plane at a point affine in ``(cos phi, sin phi, y)``, and each edge of the panel (and
"in front of the wall") is a linear inequality in those.  So the lit length at ``phi`` is a union of
intervals ``[g(phi), h(phi)]`` with ``g, h`` of the form ``c0 + c1 cos phi + c2 sin phi``.  Between the
angles where two such bounds cross (closed-form roots of ``A cos phi + B sin phi = C``) the structure is
fixed, the ``y`` integral is a polynomial in ``g, h`` and the remaining ``phi`` integrand is a
trigonometric polynomial of degree <= 5; its coefficients follow exactly from 16 equally spaced
values (the discrete Fourier identity for band-limited functions) and it is integrated in closed form,
``Int e^{ik phi} = (e^{ikb} - e^{ika}) / (ik)``.

This is the paper's piecewise closed form between the limits ``Phi1, Phi2``, re-derived: the printed
one (with its ``K1``) is garbled beyond use -- see ``docs/pressure_torques.md``; the tests check it
against an independent facet model and against the unshadowed closed forms.  The same machinery gives
the second moments the dissipative term of Eq. (11) needs (``y`` to the third power, degree <= 5).

Limits (raise ``NotImplementedError``; :mod:`spacecraft_sim.facets` handles any layout): at most one
round part (circular cylinder or disk) per model.  Parts must not interpenetrate (touching is fine).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..surfaces import (
    CircularWall,
    FlatFace,
    Geometry,
    Optics,
    PolygonOccluder,
    PrismOccluder,
    RoundOccluder,
    SurfaceModel,
)

NCOMP = 16
"""Components of the optical integrals: Int k dA, Int k r, Int k n x r, Int k^2 n x r, Int k n, Int k^2 n."""
NCOMP_DISS = 23
"""With the dissipative integrals: + Int r (r.(n x w)), Int k (r (w.r) - w |r|^2), Int r.(n x w)."""

_EPS_AREA = 1e-16  # m^2: pieces smaller than this are dropped

# ------------------------------------------------------------------------------------------------
# 2-D convex polygons (pure Python: a few vertices each)
# ------------------------------------------------------------------------------------------------

Poly = list  # list of (x, y) tuples, counter-clockwise


def _clip(poly: Poly, a: float, b: float, c: float) -> Poly:
    """Part of a convex polygon with ``a x + b y + c >= 0``."""
    out = []
    n = len(poly)
    if n == 0:
        return out
    px, py = poly[-1]
    pv = a * px + b * py + c
    for x, y in poly:
        v = a * x + b * y + c
        if v >= 0.0:
            if pv < 0.0:
                t = pv / (pv - v)
                out.append((px + t * (x - px), py + t * (y - py)))
            out.append((x, y))
        elif pv >= 0.0:
            t = pv / (pv - v)
            out.append((px + t * (x - px), py + t * (y - py)))
        px, py, pv = x, y, v
    return out


def _area(poly: Poly) -> float:
    s = 0.0
    px, py = poly[-1]
    for x, y in poly:
        s += px * y - x * py
        px, py = x, y
    return 0.5 * s


def _bbox(poly: Poly) -> tuple[float, float, float, float]:
    xs = [p[0] for p in poly]
    ys = [p[1] for p in poly]
    return min(xs), max(xs), min(ys), max(ys)


def _difference(P: Poly, Q: Poly) -> list[Poly]:
    """Convex polygon ``P`` minus convex polygon ``Q`` (both counter-clockwise): disjoint convex pieces."""
    pieces = []
    rest = P
    n = len(Q)
    for i in range(n):
        x0, y0 = Q[i]
        x1, y1 = Q[(i + 1) % n]
        # inside Q: left of the edge, (x1-x0)(y-y0) - (y1-y0)(x-x0) >= 0
        a, b = -(y1 - y0), (x1 - x0)
        c = -(a * x0 + b * y0)
        outside = _clip(rest, -a, -b, -c)
        if len(outside) >= 3 and _area(outside) > _EPS_AREA:
            pieces.append(outside)
        rest = _clip(rest, a, b, c)
        if len(rest) < 3 or _area(rest) <= _EPS_AREA:
            return pieces
    return pieces


def _hull(points: list[tuple[float, float]]) -> Poly:
    """Convex hull, counter-clockwise (monotone chain)."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _poly_moments(poly: Poly) -> np.ndarray:
    """``[A, Int x, Int y, Int x^2, Int xy, Int y^2]`` of a counter-clockwise polygon (shoelace sums)."""
    A = mx = my = mxx = mxy = myy = 0.0
    x0, y0 = poly[-1]
    for x1, y1 in poly:
        cr = x0 * y1 - x1 * y0
        A += cr
        mx += (x0 + x1) * cr
        my += (y0 + y1) * cr
        mxx += (x0 * x0 + x0 * x1 + x1 * x1) * cr
        myy += (y0 * y0 + y0 * y1 + y1 * y1) * cr
        mxy += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * cr
        x0, y0 = x1, y1
    return np.array([A / 2.0, mx / 6.0, my / 6.0, mxx / 12.0, mxy / 24.0, myy / 12.0])


def _qdy_segment(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """Int Q dy along a segment for Q = x, x^2/2, xy, x^3/3, x^2 y/2, x y^2 (Simpson: exact for cubics)."""
    dy = y1 - y0
    xm, ym = 0.5 * (x0 + x1), 0.5 * (y0 + y1)

    def q(x, y):
        return np.array([x, 0.5 * x * x, x * y, x * x * x / 3.0, 0.5 * x * x * y, x * y * y])

    return (q(x0, y0) + 4.0 * q(xm, ym) + q(x1, y1)) * (dy / 6.0)


def _qdy_arc(R: float, t0: float, t1: float) -> np.ndarray:
    """Int Q dy along the circle x = R cos t, y = R sin t from t0 to t1 (closed-form antiderivatives)."""

    def F(t):
        c, s = math.cos(t), math.sin(t)
        s2, s4 = math.sin(2 * t), math.sin(4 * t)
        return np.array([
            R**2 * (t / 2 + s2 / 4),
            R**3 / 2 * (s - s**3 / 3),
            R**3 * (-(c**3) / 3),
            R**4 / 3 * (3 * t / 8 + s2 / 4 + s4 / 32),
            R**4 / 2 * (-(c**4) / 4),
            R**4 * (t / 8 - s4 / 32),
        ])

    return F(t1) - F(t0)


def _shift_moments(m: np.ndarray, cx: float, cy: float) -> np.ndarray:
    """Moments about the origin of a region whose moments about (cx, cy) are ``m``."""
    A, mx, my, mxx, mxy, myy = m
    return np.array([
        A,
        mx + cx * A,
        my + cy * A,
        mxx + 2 * cx * mx + cx * cx * A,
        mxy + cx * my + cy * mx + cx * cy * A,
        myy + 2 * cy * my + cy * cy * A,
    ])


def _poly_disc_moments(poly: Poly, cx: float, cy: float, R: float) -> np.ndarray:
    """Moments of (convex polygon) intersected with the disk of radius R centred at (cx, cy)."""
    P = [(x - cx, y - cy) for x, y in poly]
    R2 = R * R
    # quick cases
    inside = [x * x + y * y <= R2 for x, y in P]
    if all(inside):
        return _poly_moments(poly)
    acc = np.zeros(6)
    angles: list[float] = []
    n = len(P)
    for i in range(n):
        x0, y0 = P[i]
        x1, y1 = P[(i + 1) % n]
        dx, dy = x1 - x0, y1 - y0
        a = dx * dx + dy * dy
        if a == 0.0:
            continue
        b = x0 * dx + y0 * dy
        c = x0 * x0 + y0 * y0 - R2
        disc = b * b - a * c
        if disc <= 0.0:
            continue
        sq = math.sqrt(disc)
        ta, tb = (-b - sq) / a, (-b + sq) / a
        lo, hi = max(ta, 0.0), min(tb, 1.0)
        if lo < hi:
            acc += _qdy_segment(x0 + lo * dx, y0 + lo * dy, x0 + hi * dx, y0 + hi * dy)
        for t in (ta, tb):
            if 0.0 <= t <= 1.0:
                angles.append(math.atan2(y0 + t * dy, x0 + t * dx))

    def in_poly(x, y):
        for i in range(n):
            x0, y0 = P[i]
            x1, y1 = P[(i + 1) % n]
            if (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0) < 0.0:
                return False
        return True

    if not angles:
        if in_poly(R, 0.0):
            acc += _qdy_arc(R, 0.0, 2.0 * math.pi)
    else:
        angles.sort()
        m = len(angles)
        for k in range(m):
            t0 = angles[k]
            t1 = angles[(k + 1) % m] + (2.0 * math.pi if k == m - 1 else 0.0)
            if t1 - t0 <= 1e-15:
                continue
            tm = 0.5 * (t0 + t1)
            if in_poly(R * math.cos(tm), R * math.sin(tm)):
                acc += _qdy_arc(R, t0, t1)
    return _shift_moments(acc, cx, cy)


def _piece_moments(piece: Poly, disc: float | None) -> np.ndarray:
    return _poly_moments(piece) if disc is None else _poly_disc_moments(piece, 0.0, 0.0, disc)


# ------------------------------------------------------------------------------------------------
# the plan: per model, checked once, with the geometry as arrays
# ------------------------------------------------------------------------------------------------


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product along the last axis (numpy's np.cross is slow for small arrays)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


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
            f"got {len(rounds)}; use spacecraft_sim.facets"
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


# ------------------------------------------------------------------------------------------------
# flat faces
# ------------------------------------------------------------------------------------------------


def _project_polygon(verts: np.ndarray, O, n, p1, p2, eps: float) -> Poly | None:
    """Shadow (along s) on the face plane of the part of a 3-D convex polygon in front of the plane.

    ``x = p1 . (X - O)``, ``y = p2 . (X - O)`` are the in-plane coordinates of ``X`` moved along ``s``
    onto the plane; the polygon is first clipped to ``n . (X - O) >= eps``."""
    rel = verts - O
    d = rel @ n
    if d.max() <= eps:
        return None
    xs = rel @ p1
    ys = rel @ p2
    return _shadow_of(list(zip(xs.tolist(), ys.tolist(), d.tolist())), eps)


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


def _round_shadow_moments(pieces: list[Poly], occ: RoundOccluder, s: np.ndarray, O, e1, e2, p1, p2, n,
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
        sh = _project_polygon(quad, O, n, p1, p2, -eps)
        if sh is None:
            return np.zeros(6), None
        return np.zeros(6), _subtract(pieces, _hull(sh))
    if disc is not None:
        raise NotImplementedError("closed-form pressure torques: a round shadow on a disk; use spacecraft_sim.facets")

    def qv(v):  # linear part of the map (face plane -> base plane, along s)
        return v - (float(a @ v) / a_s) * s

    u_o, w_o = occ.u, occ.w
    z0 = qv(O - occ.base)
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
    clip_h = (float(n @ u_o), float(n @ w_o), float(n @ (occ.base - O)) - eps) if L == 0.0 else None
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
            if mk[0] > 0.0 and (L == 0.0 or _in_front(mk, occ, s, O, e1, e2, H, zeta0)):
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
        if mk[0] > 0.0 and _in_front(mk, occ, s, O, e1, e2, H, zeta0):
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


def _in_front(mk: np.ndarray, occ: RoundOccluder, s, O, e1, e2, H, zeta0) -> bool:
    """Whether the ray along ``s`` from the face point under the centroid of ``mk`` (cap space) meets
    the cylinder in front of the face (t > 0)."""
    zc = np.array([mk[1] / mk[0], mk[2] / mk[0]])
    xy = H @ (zc - zeta0)
    X = O + xy[0] * e1 + xy[1] * e2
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


def _flat_face_moments(face: FlatFace, s: np.ndarray, p1, p2, cands, proj, pl: _Plan,
                       eps: float) -> np.ndarray:
    """Moments (face 2-D frame) of the lit part of a flat face shadowed by the occluders ``cands``.

    ``proj``: every occluder vertex moved along ``s`` onto the face's plane, ``(x, y, height above the
    plane)``."""
    O, n = face.origin, face.normal
    disc = face.disc_radius
    if disc is None:
        pieces: list[Poly] = [list(face.poly)]  # type: ignore[arg-type]
    else:
        pieces = [[(-disc, -disc), (disc, -disc), (disc, disc), (-disc, disc)]]
    occs = pl.geom.occluders
    round_occ = None
    for q in cands:
        sl = pl.qslice[q]
        if sl is None:
            occ = occs[q]
            hi = _round_extent_along(occ, n)[1]
            if hi - float(n @ O) > eps:  # not wholly behind the face
                round_occ = occ
            continue
        pts = proj[sl[0]:sl[1]]
        pf = pl.prism_faces[q]
        if pf is None:
            shadows = [_shadow_of(pts, eps)]
        else:
            ds = [p[2] for p in pts]
            if max(ds) <= eps:
                continue
            if min(ds) >= -eps:  # wholly in front: the shadow is the hull of the projected vertices
                shadows = [_hull([(p[0], p[1]) for p in pts])]
            else:  # cut by the face's plane: its faces towards the source, clipped
                shadows = [_shadow_of([pts[i] for i in ids], eps) for ids, nrm in pf if float(nrm @ s) > 0.0]
        for sh in shadows:
            if sh is not None and len(sh) >= 3:
                pieces = _subtract(pieces, sh)
        if not pieces:
            return np.zeros(6)
    total = np.zeros(6)
    if round_occ is not None:
        sub, replaced = _round_shadow_moments(pieces, round_occ, s, O, face.e1, face.e2, p1, p2, n, eps, disc)
        if replaced is not None:
            pieces = replaced
        else:
            total -= sub
    for pc in pieces:
        total += _piece_moments(pc, disc)
    return total


def _flat_components(pl: _Plan, idx: np.ndarray, kap: np.ndarray, m2: np.ndarray,
                     omega: np.ndarray | None) -> np.ndarray:
    """The optical (and dissipative) integrals of the lit regions (2-D moments ``m2``) of faces ``idx``."""
    O, e1, e2, n = pl.fo[idx], pl.fe1[idx], pl.fe2[idx], pl.fn[idx]
    A = m2[:, 0:1]
    mvec = e1 * m2[:, 1:2] + e2 * m2[:, 2:3]
    M = O * A + mvec
    nxM = _cross(n, M)
    k = kap[:, None]
    out = np.empty((len(idx), NCOMP_DISS if omega is not None else NCOMP))
    out[:, 0] = kap * m2[:, 0]
    out[:, 1:4] = k * M
    out[:, 4:7] = k * nxM
    out[:, 7:10] = k * k * nxM
    out[:, 10:13] = k * A * n
    out[:, 13:16] = k * k * A * n
    if omega is not None:
        def outer(x, y):
            return x[:, :, None] * y[:, None, :]

        S = (A[:, :, None] * outer(O, O) + outer(O, mvec) + outer(mvec, O)
             + m2[:, 3, None, None] * outer(e1, e1) + m2[:, 4, None, None] * (outer(e1, e2) + outer(e2, e1))
             + m2[:, 5, None, None] * outer(e2, e2))
        nxw = _cross(n, np.broadcast_to(omega, n.shape))
        out[:, 16:19] = np.einsum("fij,fj->fi", S, nxw)
        tr = np.trace(S, axis1=1, axis2=2)
        out[:, 19:22] = k * (S @ omega - tr[:, None] * omega)
        out[:, 22] = np.einsum("fi,fi->f", M, nxw)
    return out


def _flat_all(pl: _Plan, s: np.ndarray, omega: np.ndarray | None, eps: float) -> tuple[np.ndarray, np.ndarray]:
    kap_all = pl.fn @ s
    idx = np.nonzero(kap_all > 1e-12)[0]
    if len(idx) == 0:
        return np.zeros((0, NCOMP_DISS if omega is not None else NCOMP)), np.zeros((0, 3))
    kap = kap_all[idx]
    n = pl.fn[idx]
    P1 = pl.fe1[idx] - ((pl.fe1[idx] @ s) / kap)[:, None] * n
    P2 = pl.fe2[idx] - ((pl.fe2[idx] @ s) / kap)[:, None] * n
    rel = pl.qc[None, :, :] - pl.fo[idx][:, None, :]  # (L, Q, 3)
    dc = np.einsum("lqk,lk->lq", rel, n)
    xc = np.einsum("lqk,lk->lq", rel, P1)
    yc = np.einsum("lqk,lk->lq", rel, P2)
    cand = ((dc + pl.qr[None, :] > eps)
            & (np.hypot(xc, yc) <= pl.fr[idx][:, None] + pl.qr[None, :] / kap[:, None])
            & (pl.qitem[None, :] != pl.fitem[idx][:, None]))
    if len(pl.qverts):
        # the occluders' vertices projected onto each face; the box of an occluder's projected vertices
        # must meet the face's box, and some vertex must be in front of the face
        M = np.stack([P1, P2, n], axis=2)  # (L, 3, 3)
        Pv = np.einsum("lvk,lkj->lvj", pl.qverts[None, :, :] - pl.fo[idx][:, None, :], M)  # (L, NV, 3)
        st = pl.qstarts
        fb = pl.fbox[idx]
        hit = ((np.maximum.reduceat(Pv[:, :, 0], st, axis=1) > fb[:, 0:1])
               & (np.minimum.reduceat(Pv[:, :, 0], st, axis=1) < fb[:, 1:2])
               & (np.maximum.reduceat(Pv[:, :, 1], st, axis=1) > fb[:, 2:3])
               & (np.minimum.reduceat(Pv[:, :, 1], st, axis=1) < fb[:, 3:4])
               & (np.maximum.reduceat(Pv[:, :, 2], st, axis=1) > eps))
        has_v = np.array([o >= 0 for o in pl.qorder])
        cand[:, has_v] &= hit
    m2 = pl.ffull[idx].copy()
    faces = pl.geom.faces
    for r in np.nonzero(cand.any(axis=1))[0]:
        f = int(idx[r])
        proj = Pv[r].tolist() if len(pl.qverts) else []
        m2[r] = _flat_face_moments(faces[f], s, P1[r], P2[r], np.nonzero(cand[r])[0].tolist(), proj, pl, eps)
    keep = m2[:, 0] > 0.0
    return _flat_components(pl, idx[keep], kap[keep], m2[keep], omega), pl.fopt[idx[keep]]


# ------------------------------------------------------------------------------------------------
# circular walls
# ------------------------------------------------------------------------------------------------

_NS = 16  # samples of a trigonometric polynomial of degree <= 7
_PHI_S = 2.0 * np.pi * np.arange(_NS) / _NS
_COS_S, _SIN_S = np.cos(_PHI_S), np.sin(_PHI_S)
_K = np.arange(1, _NS // 2)  # the Nyquist term vanishes for degree < NS/2


def _wall_conditions(wall: CircularWall, s: np.ndarray, pl: _Plan, sel: np.ndarray) -> np.ndarray:
    """Shadow conditions ``l0 + l1 cos(phi) + l2 sin(phi) + l3 y >= 0`` of the polygons ``sel``: (J, K+1, 4).

    The ray from the wall point ``P`` along ``s`` meets polygon ``j`` (plane ``m . X = c``) at
    ``t = (c - m . P) / (m . s)``; the point is shadowed when ``t > 0`` and the crossing point is inside
    every edge, ``g_i . (P + t s - v_i) >= 0`` with ``g_i = m x (v_{i+1} - v_i)``.  Multiplied by
    ``|m . s|``, each condition is linear in ``P = O + R cos(phi) u + R sin(phi) w + y a``."""
    m = pl.pn[sel]  # (J, 3)
    c = pl.pc[sel]
    G = pl.pg[sel]  # (J, K, 3)
    ms = m @ s
    sg = np.where(ms > 0, 1.0, -1.0)
    gs = G @ s  # (J, K)
    lvec = sg[:, None, None] * (ms[:, None, None] * G - gs[:, :, None] * m[:, None, :])
    l0 = sg[:, None] * (-ms[:, None] * pl.pgv[sel] + c[:, None] * gs)
    lvec = np.concatenate([(-sg[:, None] * m)[:, None, :], lvec], axis=1)  # (J, K+1, 3): t > 0 first
    l0 = np.concatenate([(sg * c)[:, None], l0], axis=1)
    pad = np.concatenate([np.zeros((len(sel), 1), bool), np.all(G == 0.0, axis=2)], axis=1)
    C = np.empty(lvec.shape[:2] + (4,))
    C[..., 0] = l0 + lvec @ wall.origin
    C[..., 1] = wall.radius * (lvec @ wall.u)
    C[..., 2] = wall.radius * (lvec @ wall.w)
    C[..., 3] = lvec @ wall.a
    C[pad] = 0.0
    return C


_PAIRS: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    hit = _PAIRS.get(n)
    if hit is None:
        hit = _PAIRS[n] = np.triu_indices(n, 1)
    return hit


def _wall_pieces(wall: CircularWall, phis: float, C: np.ndarray):
    """Lit pieces of the wall on its sunward half ``|phi - phi_s| < pi/2``: arrays
    (phi_a, phi_b, g (P, 3), h (P, 3)), the piece being ``g(phi) <= y <= h(phi)`` for ``phi_a < phi <
    phi_b`` with ``g, h = c0 + c1 cos(phi) + c2 sin(phi)``."""
    y0, y1 = wall.y0, wall.y1
    lo_dom, hi_dom = phis - 0.5 * math.pi, phis + 0.5 * math.pi
    J = C.shape[0]
    if J == 0:
        return (np.array([lo_dom]), np.array([hi_dom]), np.array([[y0, 0.0, 0.0]]), np.array([[y1, 0.0, 0.0]]))
    flat = C.reshape(-1, 4)
    allc = np.vstack([flat, [[-y0, 0.0, 0.0, 1.0], [y1, 0.0, 0.0, -1.0]]])
    L = allc[np.max(np.abs(allc), axis=1) > 0]
    # crossings of every pair of bounds: l3_i (l_j . trig) - l3_j (l_i . trig) = 0
    ii, jj = _pairs(len(L))
    D = L[ii, 3:4] * L[jj, :3] - L[jj, 3:4] * L[ii, :3]
    rho = np.hypot(D[:, 1], D[:, 2])
    ok = rho > 1e-14 * (np.abs(D[:, 0]) + 1e-300)
    D, rho = D[ok], rho[ok]
    x = -D[:, 0] / rho
    ok = np.abs(x) <= 1.0
    psi = np.arctan2(D[ok, 2], D[ok, 1])
    acx = np.arccos(x[ok])
    roots = np.concatenate([psi + acx, psi - acx])
    roots = lo_dom + np.mod(roots - lo_dom, 2.0 * np.pi)
    roots = roots[roots < hi_dom]
    br = np.unique(np.concatenate([[lo_dom, hi_dom], roots]))
    a_, b_ = br[:-1], br[1:]
    good = b_ - a_ > 1e-13
    a_, b_ = a_[good], b_[good]
    mid = 0.5 * (a_ + b_)
    cm, sm = np.cos(mid), np.sin(mid)
    M = len(mid)
    # the structure at each sub-interval's midpoint
    Nv = C[None, :, :, 0] + C[None, :, :, 1] * cm[:, None, None] + C[None, :, :, 2] * sm[:, None, None]  # (M,J,K)
    l3 = C[None, :, :, 3]
    tiny = 1e-13 * (np.abs(C[..., :3]).max(axis=2) + 1e-300)[None]
    is_lo = l3 > tiny
    is_hi = l3 < -tiny
    is_phi = ~(is_lo | is_hi)
    with np.errstate(divide="ignore", invalid="ignore"):
        yb = -Nv / np.where(is_phi, 1.0, l3)
    lower = np.where(is_lo, yb, -np.inf)
    upper = np.where(is_hi, yb, np.inf)
    feas = np.all(np.where(is_phi, Nv >= 0.0, True), axis=2)  # (M, J)
    lo_k = np.argmax(lower, axis=2)
    hi_k = np.argmin(upper, axis=2)
    lo_v = lower.max(axis=2)
    hi_v = upper.min(axis=2)
    K = C.shape[1]
    ID_Y0, ID_Y1 = J * K, J * K + 1
    jidx = np.arange(J)[None, :]
    lo_id = np.where(lo_v > y0, jidx * K + lo_k, ID_Y0)
    hi_id = np.where(hi_v < y1, jidx * K + hi_k, ID_Y1)
    lo_v = np.maximum(lo_v, y0)
    hi_v = np.minimum(hi_v, y1)
    shaded = feas & (lo_v < hi_v)
    lo_v = np.where(shaded, lo_v, np.inf)
    order = np.argsort(lo_v, axis=1)
    rr = np.arange(M)[:, None]
    lo_s, hi_s = lo_v[rr, order], hi_v[rr, order]
    loid_s, hiid_s, sh_s = lo_id[rr, order], hi_id[rr, order], shaded[rr, order]
    # lit = [y0, y1] minus the union of the shadows, swept in order of their lower ends
    cur = np.full(M, y0)
    cur_id = np.full(M, ID_Y0)
    pa, pb, gi, hi_ = [], [], [], []
    rows = np.arange(M)
    for k in range(J):
        if not sh_s[:, k].any():
            break
        emit = sh_s[:, k] & (lo_s[:, k] > cur)
        if emit.any():
            r = rows[emit]
            pa.append(a_[r]); pb.append(b_[r]); gi.append(cur_id[r]); hi_.append(loid_s[r, k])
        adv = sh_s[:, k] & (hi_s[:, k] > cur)
        cur = np.where(adv, hi_s[:, k], cur)
        cur_id = np.where(adv, hiid_s[:, k], cur_id)
    r = rows[cur < y1]
    pa.append(a_[r]); pb.append(b_[r]); gi.append(cur_id[r]); hi_.append(np.full(len(r), ID_Y1))
    pa, pb, gi, hi_ = (np.concatenate(v) for v in (pa, pb, gi, hi_))
    # merge neighbouring sub-intervals whose piece has the same end functions (same integrand)
    if len(pa) > 1:
        o = np.lexsort((pa, hi_, gi))
        pa, pb, gi, hi_ = pa[o], pb[o], gi[o], hi_[o]
        start = np.ones(len(pa), dtype=bool)
        start[1:] = (gi[1:] != gi[:-1]) | (hi_[1:] != hi_[:-1]) | (pa[1:] != pb[:-1])
        first = np.nonzero(start)[0]
        last = np.append(first[1:], len(pa)) - 1
        pa, pb, gi, hi_ = pa[first], pb[last], gi[first], hi_[first]
    with np.errstate(divide="ignore", invalid="ignore"):
        fun = -flat[:, :3] / flat[:, 3:4]  # y = -(l0 + l1 cos + l2 sin) / l3
    fun = np.vstack([fun, [[y0, 0.0, 0.0], [y1, 0.0, 0.0]]])
    return pa, pb, fun[gi], fun[hi_]


def _wall_samples(wall: CircularWall) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``e(phi), A = O + R e, e x O, e x a`` at the sample angles (geometry only, kept on the wall)."""
    hit = wall.__dict__.get("_samples")
    if hit is None:
        e = _COS_S[:, None] * wall.u + _SIN_S[:, None] * wall.w
        hit = (e, wall.origin + wall.radius * e, _cross(e, np.broadcast_to(wall.origin, e.shape)),
               _cross(e, np.broadcast_to(wall.a, e.shape)))
        wall.__dict__["_samples"] = hit
    return hit


def _wall_components(wall: CircularWall, s: np.ndarray, pl: _Plan, omega: np.ndarray | None) -> np.ndarray | None:
    O, u, w, a, R = wall.origin, wall.u, wall.w, wall.a, wall.radius
    su, sw = float(s @ u), float(s @ w)
    sigma = math.hypot(su, sw)
    if sigma < 1e-12:
        return None
    phis = math.atan2(sw, su)
    if len(pl.pn):
        ms = pl.pn @ s
        rel = wall.bound_centre - pl.pcen
        t = np.maximum(-(rel @ s), 0.0)
        dist = np.linalg.norm(rel + t[:, None] * s, axis=1)  # from the wall to the polygon swept along -s
        # the ray from a wall point moves along the axis towards +s_a and sideways towards +s_h:
        # polygons wholly beyond the wall's ends on the other side, or wholly behind the wall, are out
        # (lit wall points have 0 <= h . (X - O) <= R and |l . (X - O)| <= R, with h = s_h / |s_h| and
        # l = a x h; along the ray h . X grows and l . X stays)
        rel_v = pl.pv - O
        va = rel_v @ a  # (NP, K)
        sa = float(s @ a)
        vs = (rel_v @ s - va * sa) / sigma
        vl = rel_v @ (_cross3(a, s) / sigma)
        reach = np.where(sa > 1e-12, va.max(axis=1) > wall.y0,
                         np.where(sa < -1e-12, va.min(axis=1) < wall.y1, True))
        reach &= (vs.max(axis=1) > 0.0) & (vl.max(axis=1) > -R) & (vl.min(axis=1) < R)
        sel = np.nonzero((pl.pitem != wall.item) & (np.abs(ms) > 1e-12) & (~pl.pprism | (ms > 0.0))
                         & (dist <= wall.bound_radius + pl.prad) & reach)[0]
    else:
        sel = np.zeros(0, dtype=int)
    C = _wall_conditions(wall, s, pl, sel) if len(sel) else np.zeros((0, 1, 4))
    pa, pb, g, h = _wall_pieces(wall, phis, C)
    if len(pa) == 0:
        return None
    # y-moments of each piece at the sample angles: Y_j = (h^(j+1) - g^(j+1)) / (j+1)
    gs = g[:, 0:1] + g[:, 1:2] * _COS_S + g[:, 2:3] * _SIN_S  # (P, NS)
    hs = h[:, 0:1] + h[:, 1:2] * _COS_S + h[:, 2:3] * _SIN_S
    nj = 3 if omega is not None else 2
    Y = np.empty((len(pa), nj, _NS))
    Y[:, 0] = hs - gs
    Y[:, 1] = 0.5 * (hs * hs - gs * gs)
    if nj == 3:
        Y[:, 2] = (hs**3 - gs**3) / 3.0
    # the integrands' coefficients of y^j, f_j(phi), at the samples: (nj, ncomp, NS).  On the wall
    # r = A + y a with A = O + R e, n = e, dA = R dphi dy, n.s = kappa = e . s.
    e, A, exO, exa = _wall_samples(wall)
    kap = e @ s
    ncomp = NCOMP_DISS if omega is not None else NCOMP
    f = np.zeros((nj, ncomp, _NS))
    Rk, Rk2 = R * kap, R * kap * kap
    f[0, 0] = Rk
    f[0, 1:4] = (Rk[:, None] * A).T
    f[1, 1:4] = np.outer(a, Rk)
    f[0, 4:7] = (Rk[:, None] * exO).T
    f[1, 4:7] = (Rk[:, None] * exa).T
    f[0, 7:10] = (Rk2[:, None] * exO).T
    f[1, 7:10] = (Rk2[:, None] * exa).T
    f[0, 10:13] = (Rk[:, None] * e).T
    f[0, 13:16] = (Rk2[:, None] * e).T
    if omega is not None:
        exw = _cross(e, np.broadcast_to(omega, e.shape))
        b0 = exw @ O  # r . (n x w) = b0 + y b1
        b1 = exw @ a
        f[0, 16:19] = (R * A * b0[:, None]).T
        f[1, 16:19] = (R * (A * b1[:, None] + a * b0[:, None])).T
        f[2, 16:19] = np.outer(a, R * b1)
        wA = A @ omega
        wa = float(omega @ a)
        AA = np.einsum("ij,ij->i", A, A)
        Aa = A @ a
        f[0, 19:22] = (Rk[:, None] * (A * wA[:, None] - omega * AA[:, None])).T
        f[1, 19:22] = (Rk[:, None] * (A * wa + a * wA[:, None] - 2.0 * omega * Aa[:, None])).T
        f[2, 19:22] = np.outer(a * wa - omega, Rk)
        f[0, 22] = R * b0
        f[1, 22] = R * b1
    integrand = np.einsum("pjn,jcn->pcn", Y, f)  # (P, ncomp, NS)
    coef = np.fft.rfft(integrand, axis=2)[:, :, : _NS // 2] / _NS  # exact: the degree is <= 5 < NS/2
    ea = np.exp(1j * np.outer(pa, _K))
    eb = np.exp(1j * np.outer(pb, _K))
    E = (eb - ea) / (1j * _K)  # (P, nk): Int_a^b e^{ik phi} dphi
    out = coef[:, :, 0].real * (pb - pa)[:, None] + 2.0 * np.einsum("pck,pk->pc", coef[:, :, 1:], E).real
    return out.sum(axis=0)


# ------------------------------------------------------------------------------------------------
# public
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class LitIntegrals:
    """Per lit surface: its optics (absorbed, specular, diffuse) and the integrals over its lit part."""

    optics: np.ndarray  # (n, 3)
    comps: np.ndarray  # (n, NCOMP or NCOMP_DISS)


def lit_components(model: SurfaceModel, s, omega=None) -> LitIntegrals:
    """The integrals over the lit part of every surface facing the unit direction ``s``: components
    ``0..15`` as in :data:`NCOMP`, and ``16..22`` (:data:`NCOMP_DISS`) when ``omega`` is given."""
    s = np.asarray(s, dtype=float)
    s = s / math.sqrt(float(s @ s))
    om = None if omega is None else np.asarray(omega, dtype=float)
    pl = plan(model)
    eps = 1e-9 * pl.geom.scale
    comps, opt = _flat_all(pl, s, om, eps)
    rows, orows = [comps], [opt]
    for i, wall in enumerate(pl.geom.walls):
        c = _wall_components(wall, s, pl, om)
        if c is not None:
            rows.append(c[None, :])
            orows.append(pl.wopt[i:i + 1])
    return LitIntegrals(np.vstack(orows), np.vstack(rows))


def _cross3(a, b) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def optical_force_torque(lit: LitIntegrals, s: np.ndarray, pressure: float,
                         absorbing: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Force and torque of pressure ``pressure`` from the integrals (Eq. 8 with per-surface optics):
    ``T = P sum[(1 - spec) s x Int k r + 2 spec Int k^2 n x r + 2/3 diff Int k n x r]``,
    ``F = -P sum[(1 - spec) s Int k + 2 spec Int k^2 n + 2/3 diff Int k n]``."""
    c = lit.comps
    if absorbing:
        tot = c[:, :4].sum(axis=0)
        return (-pressure * tot[0]) * s, pressure * _cross3(s, tot[1:4])
    w = np.empty((3, len(c)))
    w[0] = 1.0 - lit.optics[:, 1]
    w[1] = 2.0 * lit.optics[:, 1]
    w[2] = (2.0 / 3.0) * lit.optics[:, 2]
    a = w[0] @ c[:, :4]  # (1 - spec) [Int k, Int k r]
    b = w[1] @ c[:, 7:16]  # 2 spec [Int k^2 n x r, Int k n, Int k^2 n]
    d = w[2] @ c[:, 4:13]  # 2/3 diff [Int k n x r, Int k^2 n x r, Int k n]
    T = _cross3(s, a[1:4]) + b[0:3] + d[0:3]
    F = -(a[0] * s + b[6:9] + d[6:9])
    return pressure * F, pressure * T


def dissipative_force_torque(lit: LitIntegrals, s: np.ndarray, omega: np.ndarray,
                             coeff: float) -> tuple[np.ndarray, np.ndarray]:
    """The second term of seed 000's Eq. (11) with ``coeff = 1/2 C rho V``:
    ``T = coeff [s x Int r (r . (n x w)) + Int k ((w . r) r - |r|^2 w)]``,
    ``F = -coeff [Int r . (n x w) s + w x Int k r]``."""
    c = lit.comps.sum(axis=0)
    T = _cross(s, c[16:19]) + c[19:22]
    F = -(c[22] * s + _cross(omega, c[1:4]))
    return coeff * F, coeff * T


def pressure_force_torque(model: SurfaceModel, s, pressure: float, absorbing: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and torque (N m) in the body frame of a pressure from the unit direction ``s``."""
    s = np.asarray(s, dtype=float)
    s = s / math.sqrt(float(s @ s))
    return optical_force_torque(lit_components(model, s), s, pressure, absorbing)


__all__ = [
    "NCOMP",
    "NCOMP_DISS",
    "LitIntegrals",
    "dissipative_force_torque",
    "lit_components",
    "optical_force_torque",
    "plan",
    "pressure_force_torque",
]
