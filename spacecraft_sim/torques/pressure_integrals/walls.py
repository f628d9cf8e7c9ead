"""Circular cylinder walls: the lit pieces between panel shadows (bounds affine in cos, sin of the
wall angle) and their integrals, exact from 16 samples of a trigonometric polynomial."""

from __future__ import annotations

import math

import numpy as np

from ...surfaces import CircularWall
from .layout import NCOMP, NCOMP_DISS, _cross, _cross3, _Plan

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
            pa.append(a_[r])
            pb.append(b_[r])
            gi.append(cur_id[r])
            hi_.append(loid_s[r, k])
        adv = sh_s[:, k] & (hi_s[:, k] > cur)
        cur = np.where(adv, hi_s[:, k], cur)
        cur_id = np.where(adv, hiid_s[:, k], cur_id)
    r = rows[cur < y1]
    pa.append(a_[r])
    pb.append(b_[r])
    gi.append(cur_id[r])
    hi_.append(np.full(len(r), ID_Y1))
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
    origin, u, w, a, R = wall.origin, wall.u, wall.w, wall.a, wall.radius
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
        rel_v = pl.pv - origin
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
        b0 = exw @ origin  # r . (n x w) = b0 + y b1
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
