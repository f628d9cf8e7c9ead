"""2-D convex polygons and their area moments: clipping, differences, hulls, and the moments of
polygons and of polygon-disk intersections (Green's theorem with closed-form arc integrals).

Pure Python: a few vertices each."""

from __future__ import annotations

import math

import numpy as np

_EPS_AREA = 1e-16  # m^2: pieces smaller than this are dropped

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
