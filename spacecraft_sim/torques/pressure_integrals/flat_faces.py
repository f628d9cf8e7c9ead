"""Flat faces: the lit part of each face (the face minus the shadows of the other parts) and its
optical and dissipative integrals."""

from __future__ import annotations

import numpy as np

from ...surfaces import FlatFace
from .layout import NCOMP, NCOMP_DISS, _cross, _Plan, _round_extent_along
from .polygons import Poly, _hull, _piece_moments
from .shadows import _round_shadow_moments, _shadow_of, _subtract


def _flat_face_moments(face: FlatFace, s: np.ndarray, p1, p2, cands, proj, pl: _Plan,
                       eps: float) -> np.ndarray:
    """Moments (face 2-D frame) of the lit part of a flat face shadowed by the occluders ``cands``.

    ``proj``: every occluder vertex moved along ``s`` onto the face's plane, ``(x, y, height above the
    plane)``."""
    origin, n = face.origin, face.normal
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
            if hi - float(n @ origin) > eps:  # not wholly behind the face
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
        sub, replaced = _round_shadow_moments(pieces, round_occ, s, origin, face.e1, face.e2, p1, p2, n, eps, disc)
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
    origin, e1, e2, n = pl.fo[idx], pl.fe1[idx], pl.fe2[idx], pl.fn[idx]
    A = m2[:, 0:1]
    mvec = e1 * m2[:, 1:2] + e2 * m2[:, 2:3]
    M = origin * A + mvec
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

        S = (A[:, :, None] * outer(origin, origin) + outer(origin, mvec) + outer(mvec, origin)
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
