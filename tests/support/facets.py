"""Independent numerical check of the pressure torques: facets and ray casting.

The parts of a :class:`~spacecraft_sim.surfaces.SurfaceModel` are cut into many small facets (centre,
outward normal, area) directly from the parts' parameters -- not from the compiled geometry the closed
forms use.  For a source direction ``s`` (unit, towards the sun, or against the flow) a facet is lit when
it faces ``s`` and the ray from its centre along ``s`` meets no part (exact ray tests against convex
polygons, regular prisms, finite circular cylinders and disks).  Each lit facet takes the pressure force
of the same optics law as the closed form, and the torques ``r x dF`` are summed.

The error is the tessellation's: a facet cut by a shadow edge counts wholly lit or wholly dark, so the
torque error is of order ``P h x (length of the shadow edges) x (lever arm)`` for facet size ``h``
(:func:`tessellation_error_bound`), plus ``O(h^2)`` from the midpoint rule.

Everything is vectorised with numpy; 100 000 facets take a few tens of milliseconds per direction.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from spacecraft_sim.surfaces import Cylinder, Disk, FlatPanel, Optics, PanelRing, SurfaceModel

RAY_OFFSET = 1e-9
"""Ray origins are pushed this far (m) along the facet normal, off the facet's own surface."""


@dataclass(frozen=True, eq=False)
class Facets:
    centres: np.ndarray  # (N, 3) area centroids, m
    normals: np.ndarray  # (N, 3) outward unit normals
    areas: np.ndarray  # (N,) m^2
    optics: np.ndarray  # (N, 3): absorbed, specular, diffuse
    samples: np.ndarray  # (N, k, 3) stratified random points of each facet for the shadow test
    size: float  # nominal facet size h, m

    def __len__(self) -> int:
        return len(self.areas)


# ------------------------------------------------------------------------------------------------
# tessellation
# ------------------------------------------------------------------------------------------------


def _frame(axis, reference=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    if reference is None:
        ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    else:
        ref = np.asarray(reference, float)
    u = ref - (ref @ a) * a
    u /= np.linalg.norm(u)
    return u, np.cross(a, u), a


def _opt(o: Optics) -> np.ndarray:
    return np.array([o.absorbed, o.specular, o.diffuse])


class _Builder:
    """Collects facets; each gets ``m^2`` stratified random sample points (``m = sqrt(k)``)."""

    def __init__(self, h: float, k: int, seed: int) -> None:
        self.h = h
        self.m = max(1, round(math.sqrt(k)))
        self.rng = np.random.default_rng(seed)
        self.c: list[np.ndarray] = []
        self.n: list[np.ndarray] = []
        self.a: list[np.ndarray] = []
        self.o: list[np.ndarray] = []
        self.s: list[np.ndarray] = []

    def _uv(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """Stratified uniform points of the unit square, shape (count, m^2) each."""
        m = self.m
        p, q = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
        U = (p.reshape(1, -1) + self.rng.random((count, m * m))) / m
        V = (q.reshape(1, -1) + self.rng.random((count, m * m))) / m
        return U, V

    def add(self, c, n, a, optics: Optics, samples) -> None:
        c = np.atleast_2d(c)
        self.c.append(c)
        self.n.append(np.array(np.broadcast_to(n, c.shape)))
        self.a.append(np.broadcast_to(a, (len(c),)).astype(float))
        self.o.append(np.broadcast_to(_opt(optics), (len(c), 3)))
        self.s.append(samples)

    def parallelogram(self, p0, eu, ev, normal, optics, back: Optics | None = None) -> None:
        """Facets of the parallelogram p0 + s eu + t ev (s, t in [0, 1])."""
        lu, lv = np.linalg.norm(eu), np.linalg.norm(ev)
        nu, nv = max(1, math.ceil(lu / self.h)), max(1, math.ceil(lv / self.h))
        iu, jv = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
        iu, jv = iu.reshape(-1), jv.reshape(-1)
        c = p0 + ((iu + 0.5) / nu)[:, None] * eu + ((jv + 0.5) / nv)[:, None] * ev
        U, V = self._uv(len(iu))
        smp = p0 + ((iu[:, None] + U) / nu)[..., None] * eu + ((jv[:, None] + V) / nv)[..., None] * ev
        area = np.linalg.norm(np.cross(eu, ev)) / (nu * nv)
        self.add(c, normal, area, optics, smp)
        if back is not None:
            self.add(c, -normal, area, back, smp)

    def triangle(self, p0, p1, p2, normal, optics) -> None:
        """Facets of a triangle cut into m^2 similar triangles (centroids)."""
        m = max(1, math.ceil(max(np.linalg.norm(p1 - p0), np.linalg.norm(p2 - p0), np.linalg.norm(p2 - p1)) / self.h))
        e1, e2 = (p1 - p0) / m, (p2 - p0) / m
        base, sign = [], []
        for i in range(m):
            for j in range(m - i):
                base.append((i, j))
                sign.append(1.0)
                if i + j < m - 1:
                    base.append((i + 1, j + 1))
                    sign.append(-1.0)
        B = np.array(base, float)
        S = np.array(sign)
        c = p0 + (B[:, 0] + S / 3.0)[:, None] * e1 + (B[:, 1] + S / 3.0)[:, None] * e2
        U, V = self._uv(len(B))
        fold = U + V > 1.0  # uniform in the unit triangle
        U, V = np.where(fold, 1.0 - U, U), np.where(fold, 1.0 - V, V)
        smp = p0 + (B[:, 0:1] + S[:, None] * U)[..., None] * e1 + (B[:, 1:2] + S[:, None] * V)[..., None] * e2
        area = 0.5 * np.linalg.norm(np.cross(e1, e2))
        self.add(c, normal, area, optics, smp)

    def disc(self, centre, normal, radius, optics, u=None, w=None) -> None:
        """Facets of a disk: rings of annular sectors (area centroids)."""
        if u is None:
            u, w, _ = _frame(normal)
        nr = max(1, math.ceil(radius / self.h))
        edges = np.linspace(0.0, radius, nr + 1)
        for r1, r2 in itertools.pairwise(edges):
            nphi = max(3, math.ceil(2.0 * math.pi * 0.5 * (r1 + r2) / self.h))
            dphi = 2.0 * math.pi / nphi
            phi = (np.arange(nphi) + 0.5) * dphi
            rc = (2.0 / 3.0) * (r2**3 - r1**3) / (r2**2 - r1**2) * math.sin(dphi / 2) / (dphi / 2)
            c = centre + rc * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * w)
            U, V = self._uv(nphi)
            rr = np.sqrt(r1**2 + U * (r2**2 - r1**2))
            pp = phi[:, None] + (V - 0.5) * dphi
            smp = centre + (rr * np.cos(pp))[..., None] * u + (rr * np.sin(pp))[..., None] * w
            self.add(c, normal, np.full(nphi, 0.5 * (r2**2 - r1**2) * dphi), optics, smp)

    def wall(self, centre, u, w, a, radius, length, optics) -> None:
        """Facets of a circular cylinder's wall: (phi, y) patches, centred on the surface."""
        nphi = max(8, math.ceil(2 * math.pi * radius / self.h))
        ny = max(1, math.ceil(length / self.h))
        dphi, dy = 2 * math.pi / nphi, length / ny
        iphi, jy = np.meshgrid(np.arange(nphi), np.arange(ny), indexing="ij")
        iphi, jy = iphi.reshape(-1), jy.reshape(-1)
        phi = (iphi + 0.5) * dphi
        y = -0.5 * length + (jy + 0.5) * dy
        e = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * w
        cen = centre + radius * e + y[:, None] * a
        U, V = self._uv(len(iphi))
        ps = (iphi[:, None] + U) * dphi
        ys = -0.5 * length + (jy[:, None] + V) * dy
        smp = centre + radius * (np.cos(ps)[..., None] * u + np.sin(ps)[..., None] * w) + ys[..., None] * a
        self.add(cen, e, radius * dphi * dy, optics, smp)

    def result(self) -> Facets:
        return Facets(np.vstack(self.c), np.vstack(self.n), np.concatenate(self.a), np.vstack(self.o),
                      np.concatenate(self.s, axis=0), self.h)


def _surface_area(model: SurfaceModel) -> float:
    total = 0.0
    for p in model.parts:
        if isinstance(p, Cylinder):
            if p.sides:
                n = p.sides
                side = 2 * p.radius * math.sin(math.pi / n)
                total += n * side * p.length
                if p.caps:
                    total += 2 * 0.5 * n * p.radius**2 * math.sin(2 * math.pi / n)
            else:
                total += 2 * math.pi * p.radius * p.length + (2 * math.pi * p.radius**2 if p.caps else 0.0)
        elif isinstance(p, PanelRing):
            total += 2 * p.n * p.width * p.length
        elif isinstance(p, FlatPanel):
            total += (2 if p.two_sided else 1) * p.width * p.length
        elif isinstance(p, Disk):
            total += (2 if p.two_sided else 1) * math.pi * p.radius**2
    return total


def tessellate(model: SurfaceModel, n_facets: int = 100_000, samples: int = 1, seed: int = 1) -> Facets:
    """Cut every exposed surface of ``model`` into about ``n_facets`` facets of equal size, each with
    ``samples`` (a square number) stratified random points for the shadow test (seeded: reproducible)."""
    h = 1.05 * math.sqrt(_surface_area(model) / n_facets)
    b = _Builder(h, samples, seed)
    for p in model.parts:
        if isinstance(p, Cylinder):
            u, w, a = _frame(p.axis, p.reference)
            c = np.asarray(p.centre, float)
            half = 0.5 * p.length
            cap_opt = p.cap_optics or p.optics
            if p.sides:
                n = p.sides
                for k in range(n):
                    th = p.phase + 2 * math.pi * k / n
                    t0, t1 = th - math.pi / n, th + math.pi / n
                    v0 = p.radius * (math.cos(t0) * u + math.sin(t0) * w)
                    v1 = p.radius * (math.cos(t1) * u + math.sin(t1) * w)
                    nrm = math.cos(th) * u + math.sin(th) * w
                    b.parallelogram(c - half * a + v0, v1 - v0, p.length * a, nrm, p.optics)
                    if p.caps:
                        for sgn in (1.0, -1.0):
                            cc = c + sgn * half * a
                            b.triangle(cc, cc + v0, cc + v1, sgn * a, cap_opt)
            else:
                b.wall(c, u, w, a, p.radius, p.length, p.optics)
                if p.caps:
                    b.disc(c + half * a, a, p.radius, cap_opt, u, w)
                    b.disc(c - half * a, -a, p.radius, cap_opt, u, w)
        elif isinstance(p, PanelRing):
            u, w, a = _frame(p.axis, p.reference)
            back = p.back_optics or p.front_optics
            for k in range(p.n):
                th = p.phase + 2 * math.pi * k / p.n
                radial = math.cos(th) * u + math.sin(th) * w
                tang = math.cos(th) * w - math.sin(th) * u
                out = math.cos(p.tilt) * radial + math.sin(p.tilt) * a
                nrm = np.cross(out, tang)
                p0 = np.asarray(p.centre, float) + p.inner_radius * radial - 0.5 * p.width * tang
                b.parallelogram(p0, p.length * out, p.width * tang, nrm, p.front_optics, back)
        elif isinstance(p, FlatPanel):
            u, w, nrm = _frame(p.normal, p.width_direction)
            p0 = np.asarray(p.centre, float) - 0.5 * p.width * u - 0.5 * p.length * w
            b.parallelogram(p0, p.width * u, p.length * w, nrm, p.front_optics,
                            (p.back_optics or p.front_optics) if p.two_sided else None)
        elif isinstance(p, Disk):
            nrm = np.asarray(p.normal, float)
            b.disc(np.asarray(p.centre, float), nrm, p.radius, p.optics)
            if p.two_sided:
                b.disc(np.asarray(p.centre, float), -nrm, p.radius, p.back_optics or p.optics)
    return b.result()


# ------------------------------------------------------------------------------------------------
# ray tests
# ------------------------------------------------------------------------------------------------


class RayScene:
    """Every part of a model as an exact ray-test primitive."""

    def __init__(self, model: SurfaceModel) -> None:
        # convex polygons: (normal, offset, e1, e2, 2-D vertices (k, 2) counter-clockwise, centre, radius)
        self.polys: list[tuple] = []
        self.prisms: list[tuple] = []  # (plane normals (m,3), offsets (m,), centre, bounding radius)
        self.cylinders: list[tuple[np.ndarray, np.ndarray, float, float]] = []  # base, axis, radius, length
        self.disks: list[tuple[np.ndarray, np.ndarray, float]] = []
        for p in model.parts:
            if isinstance(p, Cylinder):
                u, w, a = _frame(p.axis, p.reference)
                c = np.asarray(p.centre, float)
                if p.sides:
                    ap = p.radius * math.cos(math.pi / p.sides)
                    th = p.phase + 2 * math.pi * np.arange(p.sides) / p.sides
                    nrm = np.cos(th)[:, None] * u + np.sin(th)[:, None] * w
                    normals = np.vstack([nrm, a, -a])
                    offs = np.concatenate([nrm @ c + ap, [a @ c + 0.5 * p.length, -(a @ c) + 0.5 * p.length]])
                    self.prisms.append((normals, offs, c, math.hypot(p.radius, 0.5 * p.length)))
                else:
                    self.cylinders.append((c - 0.5 * p.length * a, a, p.radius, p.length))
            elif isinstance(p, PanelRing):
                u, w, a = _frame(p.axis, p.reference)
                for k in range(p.n):
                    th = p.phase + 2 * math.pi * k / p.n
                    radial = math.cos(th) * u + math.sin(th) * w
                    tang = math.cos(th) * w - math.sin(th) * u
                    out = math.cos(p.tilt) * radial + math.sin(p.tilt) * a
                    p0 = np.asarray(p.centre, float) + p.inner_radius * radial - 0.5 * p.width * tang
                    v = np.array([p0, p0 + p.length * out, p0 + p.length * out + p.width * tang, p0 + p.width * tang])
                    self._add_poly(v, np.cross(out, tang))
            elif isinstance(p, FlatPanel):
                u, w, nrm = _frame(p.normal, p.width_direction)
                c = np.asarray(p.centre, float)
                hu, hw = 0.5 * p.width * u, 0.5 * p.length * w
                self._add_poly(np.array([c - hu - hw, c + hu - hw, c + hu + hw, c - hu + hw]), nrm)
            elif isinstance(p, Disk):
                self.disks.append((np.asarray(p.centre, float), np.asarray(p.normal, float), p.radius))

    def _add_poly(self, verts: np.ndarray, nrm: np.ndarray) -> None:
        nrm = nrm / np.linalg.norm(nrm)
        e1 = verts[1] - verts[0]
        e1 = e1 / np.linalg.norm(e1)
        e2 = np.cross(nrm, e1)
        cen = verts.mean(axis=0)
        rad = float(np.max(np.linalg.norm(verts - cen, axis=1)))
        self.polys.append((nrm, float(verts[0] @ nrm), e1, e2, np.stack([verts @ e1, verts @ e2], axis=1), cen, rad))

    def blocked(self, origins: np.ndarray, s: np.ndarray, tmin: float = 0.0) -> np.ndarray:
        """Whether the ray ``origins + t s`` (``t > tmin``) meets any part."""
        N = len(origins)
        hit = np.zeros(N, dtype=bool)
        os_ = origins @ s
        oo = np.einsum("ij,ij->i", origins, origins)

        def near(c: np.ndarray, r: float) -> np.ndarray:
            """Rays (not yet blocked) that pass within r of c ahead of their origin."""
            co = origins @ c
            t = float(c @ s) - os_
            d2 = float(c @ c) - 2.0 * co + oo - t * t
            return np.nonzero((d2 <= r * r * (1 + 1e-9) + 1e-18) & (t > -r) & ~hit)[0]

        for nrm, off, e1, e2, v2, cen, rad in self.polys:
            ns = float(nrm @ s)
            if abs(ns) < 1e-15:
                continue
            idx = near(cen, rad)
            if len(idx) == 0:
                continue
            o = origins[idx]
            t = (off - o @ nrm) / ns
            ok = t > tmin
            x = o @ e1 + t * float(s @ e1)
            y = o @ e2 + t * float(s @ e2)
            k = len(v2)
            for i in range(k):
                (x0, y0), (x1, y1) = v2[i], v2[(i + 1) % k]
                ok &= (x - x0) * (y1 - y0) - (y - y0) * (x1 - x0) <= 0.0
            hit[idx[ok]] = True
        for normals, offs, cen, rad in self.prisms:
            idx = near(cen, rad)
            if len(idx) == 0:
                continue
            o = origins[idx]
            ns = normals @ s  # (m,)
            d = offs[None, :] - o @ normals.T  # (n, m): >= 0 inside
            t_in = np.full(len(idx), tmin)
            t_out = np.full(len(idx), np.inf)
            ok = np.ones(len(idx), dtype=bool)
            for j in range(len(ns)):
                if ns[j] > 1e-15:
                    t_out = np.minimum(t_out, d[:, j] / ns[j])
                elif ns[j] < -1e-15:
                    t_in = np.maximum(t_in, d[:, j] / ns[j])
                else:
                    ok &= d[:, j] >= 0
            hit[idx[ok & (t_out > t_in)]] = True
        for base, a, radius, length in self.cylinders:
            idx = near(base + 0.5 * length * a, math.hypot(radius, 0.5 * length))
            if len(idx) == 0:
                continue
            rel = origins[idx] - base
            sa = float(s @ a)
            ra = rel @ a
            dperp = s - sa * a
            rperp = rel - ra[:, None] * a
            A = float(dperp @ dperp)
            C = np.einsum("ij,ij->i", rperp, rperp) - radius**2
            if A < 1e-30:  # ray along the axis: inside the circle or not
                t1 = np.where(C <= 0, -np.inf, np.inf)
                t2 = np.where(C <= 0, np.inf, -np.inf)
            else:
                B = rperp @ dperp
                disc = B * B - A * C
                sq = np.sqrt(np.maximum(disc, 0.0))
                t1 = np.where(disc >= 0, (-B - sq) / A, np.inf)
                t2 = np.where(disc >= 0, (-B + sq) / A, -np.inf)
            if abs(sa) < 1e-15:
                inslab = (ra >= 0) & (ra <= length)
                c1 = np.where(inslab, -np.inf, np.inf)
                c2 = np.where(inslab, np.inf, -np.inf)
            else:
                ta, tb2 = -ra / sa, (length - ra) / sa
                c1, c2 = np.minimum(ta, tb2), np.maximum(ta, tb2)
            lo, hi = np.maximum(t1, c1), np.minimum(t2, c2)
            hit[idx[hi > np.maximum(lo, tmin)]] = True
        for centre, nrm, radius in self.disks:
            ns = float(nrm @ s)
            if abs(ns) < 1e-15:
                continue
            idx = near(centre, radius)
            if len(idx) == 0:
                continue
            o = origins[idx]
            t = (centre @ nrm - o @ nrm) / ns
            x = o + t[:, None] * s - centre
            hit[idx[(t > tmin) & (np.einsum("ij,ij->i", x, x) <= radius**2)]] = True
        return hit


def _scene(model: SurfaceModel) -> RayScene:
    """The model's ray scene, kept in the (frozen) model's ``__dict__``."""
    hit = model.__dict__.get("_facets_scene")
    if hit is None:
        hit = model.__dict__["_facets_scene"] = RayScene(model)
    return hit


def cached_facets(model: SurfaceModel, n_facets: int = 100_000, samples: int = 1) -> Facets:
    """:func:`tessellate`, memoised on the model."""
    cache = model.__dict__.setdefault("_facets_tessellations", {})
    key = (n_facets, samples)
    if key not in cache:
        cache[key] = tessellate(model, n_facets, samples)
    return cache[key]


def lit_facets(facets: Facets, s: np.ndarray, scene: RayScene | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Facets facing ``s`` with a lit sample: their indices, cosines and lit fractions (``scene=None``:
    no shadows)."""
    cos = facets.normals @ s
    idx = np.nonzero(cos > 0.0)[0]
    if scene is None:
        return idx, cos[idx], np.ones(len(idx))
    k = facets.samples.shape[1]
    free = np.empty(len(idx))
    step = max(1, 500_000 // k)  # rays in chunks (memory)
    for i in range(0, len(idx), step):
        j = idx[i:i + step]
        origins = (facets.samples[j] + RAY_OFFSET * facets.normals[j][:, None, :]).reshape(-1, 3)
        free[i:i + step] = (~scene.blocked(origins, s)).reshape(len(j), k).mean(axis=1)
    keep = free > 0
    return idx[keep], cos[idx[keep]], free[keep]


def facet_force_torque(model: SurfaceModel, s, pressure: float, *, absorbing: bool = False,
                       n_facets: int = 100_000, facets: Facets | None = None,
                       shadows: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Force and torque (N, N m, body) of a pressure ``pressure`` from the unit direction ``s``.

    ``absorbing=True`` ignores the optics (every facet absorbs: the aerodynamic law);
    ``shadows=False`` lights every facet that faces ``s`` (to show what the shadows change)."""
    s = np.asarray(s, float)
    s = s / np.linalg.norm(s)
    f = facets if facets is not None else cached_facets(model, n_facets)
    idx, cos, frac = lit_facets(f, s, _scene(model) if shadows else None)
    n = f.normals[idx]
    A = f.areas[idx] * frac
    if absorbing:
        dF = -(pressure * A * cos)[:, None] * s
    else:
        spec, diff = f.optics[idx, 1], f.optics[idx, 2]
        dF = -(pressure * A * cos)[:, None] * ((1.0 - spec)[:, None] * s
                                               + (2.0 * spec * cos + (2.0 / 3.0) * diff)[:, None] * n)
    r = f.centres[idx]
    return dF.sum(axis=0), np.cross(r, dF).sum(axis=0)


def facet_solar_pressure_torque(sun_dir_body, pressure_pa: float, model: SurfaceModel, *,
                                n_facets: int = 100_000, facets: Facets | None = None) -> np.ndarray:
    """The facet counterpart of :func:`spacecraft_sim.torques.solar_pressure.solar_pressure_torque`."""
    if pressure_pa == 0.0:
        return np.zeros(3)
    return facet_force_torque(model, sun_dir_body, pressure_pa, n_facets=n_facets, facets=facets)[1]


def facet_aerodynamic_torque(flow_velocity_body, density: float, model: SurfaceModel, omega_body=None,
                             dissipative: bool = False, *, exact: bool = False, n_facets: int = 100_000,
                             facets: Facets | None = None) -> np.ndarray:
    """The facet counterpart of :func:`spacecraft_sim.torques.aerodynamic.aerodynamic_torque`.

    ``dissipative=True`` adds the second term of seed 000's Eq. (11) per facet.  ``exact=True`` instead
    applies the Newtonian law ``dF = -1/2 C rho (n . u_rel) u_rel dA`` to each facet's own relative flow
    ``u_rel = u - omega x r`` (no linearisation; shadows still follow the mean flow), to check the
    linearised term."""
    u = np.asarray(flow_velocity_body, float)
    V = float(np.linalg.norm(u))
    if V == 0.0 or density == 0.0:
        return np.zeros(3)
    C = model.drag_coefficient
    s = -u / V  # the direction the air comes from = the spacecraft's velocity direction e_v
    f = facets if facets is not None else cached_facets(model, n_facets)
    scene = _scene(model)
    if exact:
        if omega_body is None:
            raise ValueError("exact=True needs omega_body")
        om = np.asarray(omega_body, float)
        cos0 = f.normals @ s
        idx = np.nonzero(cos0 > -0.05)[0]
        k = f.samples.shape[1]
        origins = (f.samples[idx] + RAY_OFFSET * f.normals[idx][:, None, :]).reshape(-1, 3)
        frac = (~scene.blocked(origins, s)).reshape(len(idx), k).mean(axis=1)
        r, n, A = f.centres[idx], f.normals[idx], f.areas[idx] * frac
        urel = u - np.cross(om, r)
        nu = np.einsum("ij,ij->i", n, urel)
        wind = nu < 0
        dF = -0.5 * C * density * (nu * A)[:, None] * urel
        return np.cross(r[wind], dF[wind]).sum(axis=0)
    idx, cos, frac = lit_facets(f, s, scene)
    r, n, A = f.centres[idx], f.normals[idx], f.areas[idx] * frac
    dF = -(0.5 * C * density * V * V * A * cos)[:, None] * s
    T = np.cross(r, dF).sum(axis=0)
    if dissipative:
        if omega_body is None:
            raise ValueError("dissipative=True needs omega_body")
        om = np.asarray(omega_body, float)
        wr = np.cross(om, r)
        term = (np.einsum("ij,ij->i", n, wr) * A)[:, None] * np.cross(s, r) + (cos * A)[:, None] * np.cross(wr, r)
        T = T + 0.5 * C * density * V * term.sum(axis=0)
    return T


def tessellation_noise(model: SurfaceModel, facets: Facets, pressure: float) -> float:
    """Expected size (one standard deviation, N m) of the facet model's torque error from the facets
    cut by shadow edges.

    A facet straddling a shadow edge counts as lit with the probability of its lit fraction ``f`` (its
    sample points are random), so it errs by ``P A cos`` times a variable of variance ``f (1 - f) / k
    <= 1 / (4 k)`` for ``k`` samples; an edge of length ``l`` crosses about ``l / h`` facets of area
    ``h^2``.  With the summed perimeter ``l`` of all faces as the length of the shadow edges and the
    model's reach ``R`` as the lever arm: ``sigma = P R h^(3/2) l^(1/2) / (2 k^(1/2))``."""
    g = model.geometry
    per = 0.0
    for fc in g.faces:
        if fc.poly is None:
            per += 2 * math.pi * fc.disc_radius
        else:
            p = np.asarray(fc.poly)
            per += float(np.sum(np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1)))
    for w in g.walls:
        per += 2 * (w.y1 - w.y0) + 4 * math.pi * w.radius
    k = facets.samples.shape[1]
    return pressure * g.scale * facets.size**1.5 * math.sqrt(per) / (2.0 * math.sqrt(k))


# ------------------------------------------------------------------------------------------------
# the check, as a function and a command
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FacetCheck:
    """Closed form against facets over a set of directions."""

    directions: int
    facets: int
    samples: int
    max_error: float
    """Largest |T_closed - T_facets|, N m."""
    max_relative_error: float
    """Largest |T_closed - T_facets| / |T_closed|."""
    median_relative_error: float
    noise: float
    """:func:`tessellation_noise`, N m."""
    failures: int
    """Directions with |dT| > 1 % |T| + noise / 4."""


def facet_check(model: SurfaceModel, directions, pressure: float, *, aerodynamic: bool = False,
                full: bool = False, n_facets: int | None = None, samples: int | None = None) -> FacetCheck:
    """Compare the closed-form torque with the facet torque at each of ``directions`` (unit vectors
    towards the source: the sun, or the direction the spacecraft moves into the air) for pressure
    ``pressure`` (Pa; for the flow ``1/2 C rho V^2``).  Coarse: 60 000 facets with one shadow sample;
    ``full=True``: 1.6 million facets with four (about 5 s a direction)."""
    from spacecraft_sim.torques.pressure_integrals import pressure_force_torque

    if n_facets is None:
        n_facets = 1_600_000 if full else 60_000
    if samples is None:
        samples = 4 if full else 1

    f = tessellate(model, n_facets, samples)
    sig = tessellation_noise(model, f, pressure)
    errs, rels, fails = [], [], 0
    for s in np.atleast_2d(np.asarray(directions, float)):
        s = s / np.linalg.norm(s)
        T = pressure_force_torque(model, s, pressure, absorbing=aerodynamic)[1]
        Tf = facet_force_torque(model, s, pressure, absorbing=aerodynamic, facets=f)[1]
        e = float(np.linalg.norm(T - Tf))
        errs.append(e)
        rels.append(e / max(float(np.linalg.norm(T)), 1e-300))
        fails += e > 0.01 * float(np.linalg.norm(T)) + 0.25 * sig
    return FacetCheck(len(errs), len(f), samples, max(errs), max(rels), float(np.median(rels)), sig, fails)


def check_directions(rng: np.random.Generator, n: int, *, aerodynamic: bool = False,
                     axis=(0.0, 1.0, 0.0)) -> np.ndarray:
    """``n`` test directions: half uniform on the sphere, half where the shadows matter -- for the sun,
    on the panel side (``+axis``) at 10 to 80 degrees elevation (the panels shade the cylinder); for the
    flow, within 15 degrees of the spin plane on either side (Fig. 7's two regimes at small angles of
    attack)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    u, w, _ = _frame(a)
    out = rng.standard_normal((n, 3))
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    k = n // 2
    az = rng.uniform(0, 2 * np.pi, k)
    el = np.radians(rng.uniform(10, 80, k)) if not aerodynamic else np.radians(rng.uniform(-15, 15, k))
    out[:k] = (np.cos(el) * np.cos(az))[:, None] * u + (np.cos(el) * np.sin(az))[:, None] * w + np.sin(el)[:, None] * a
    return out


def main(argv=None) -> int:
    """``python -m tests.support.facets [--full]`` (from the repository root): the closed forms against
    facets on the ARRS."""
    import argparse

    from spacecraft_sim.surfaces import arrs_surface_model

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("--full", action="store_true", help="1.6 million facets, 4 samples each (minutes)")
    ap.add_argument("--directions", type=int, default=200)
    args = ap.parse_args(argv)
    k = 4 if args.full else 1
    rng = np.random.default_rng(2024)
    P = 4.788e-6
    q = 0.5 * 2.0 * 6.967e-13 * 7612.6**2
    bad = 0
    for circular in (False, True):
        m = arrs_surface_model(circular=circular)
        for aero, pr in ((False, P), (True, q)):
            d = check_directions(rng, args.directions, aerodynamic=aero)
            r = facet_check(m, d, pr, aerodynamic=aero, full=args.full)
            bad += r.failures
            print(f"{m.name:16s} {'aero ' if aero else 'solar'} {r.directions} dirs, {r.facets} facets x {k}: "
                  f"max |dT| {r.max_error:.2e} N m, max rel {r.max_relative_error:.2e}, "
                  f"median rel {r.median_relative_error:.2e}, noise {r.noise:.2e}, failures {r.failures}",
                  flush=True)
    return 1 if bad else 0


__all__ = [
    "FacetCheck",
    "Facets",
    "RayScene",
    "cached_facets",
    "check_directions",
    "facet_aerodynamic_torque",
    "facet_check",
    "facet_force_torque",
    "facet_solar_pressure_torque",
    "lit_facets",
    "tessellate",
    "tessellation_noise",
]


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
