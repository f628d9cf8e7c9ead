"""The compiled geometry of a surface model: what the closed-form pressure torques integrate over.

:func:`compile_geometry` turns the parts (:mod:`spacecraft_sim.surfaces.parts`) into flat receiving
faces (convex polygons and disks), the curved walls of circular cylinders, and the occluders that cast
shadows (plates, prisms, round cylinders and disks), each face tagged with the item it belongs to (a
face is never shadowed by its own item).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .parts import Cylinder, Disk, FlatPanel, Optics, PanelRing, Part, SurfaceModelError, azimuth_frame


@dataclass(frozen=True, eq=False)
class FlatFace:
    """A flat receiving face: a convex polygon (``poly`` in the in-plane frame, counter-clockwise) or a
    disk of ``disc_radius`` centred at ``origin``.  ``item``: the occluder it belongs to (a face is never
    shadowed by its own item)."""

    item: int
    name: str
    origin: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    normal: np.ndarray
    optics: Optics
    poly: tuple[tuple[float, float], ...] | None
    disc_radius: float | None
    bound_radius: float

    @property
    def area(self) -> float:
        if self.poly is None:
            return math.pi * self.disc_radius**2  # type: ignore[operator]
        p = self.poly
        q = p[1:] + p[:1]
        return 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(p, q, strict=True))


@dataclass(frozen=True, eq=False)
class CircularWall:
    """The lateral wall of a circular cylinder: points ``origin + radius e(phi) + y a``, ``y0 <= y <= y1``."""

    item: int
    name: str
    origin: np.ndarray
    u: np.ndarray
    w: np.ndarray
    a: np.ndarray
    radius: float
    y0: float
    y1: float
    optics: Optics

    @property
    def bound_centre(self) -> np.ndarray:
        return self.origin + 0.5 * (self.y0 + self.y1) * self.a

    @property
    def bound_radius(self) -> float:
        return math.hypot(self.radius, 0.5 * (self.y1 - self.y0))


@dataclass(frozen=True, eq=False)
class PolygonOccluder:
    """A flat convex polygon that casts shadows (a panel), vertices counter-clockwise about ``normal``."""

    item: int
    vertices: np.ndarray
    normal: np.ndarray
    centre: np.ndarray
    bound_radius: float


@dataclass(frozen=True, eq=False)
class PrismOccluder:
    """A convex polyhedron (a polygonal cylinder): its faces, their outward normals and its vertices."""

    item: int
    faces: tuple[PolygonOccluder, ...]
    vertices: np.ndarray
    centre: np.ndarray
    bound_radius: float


@dataclass(frozen=True, eq=False)
class RoundOccluder:
    """A circular cylinder (``length > 0``) or a disk (``length = 0``): the base circle of ``radius``
    centred at ``base`` perpendicular to ``axis``, swept ``length`` along it."""

    item: int
    base: np.ndarray
    u: np.ndarray
    w: np.ndarray
    axis: np.ndarray
    radius: float
    length: float
    centre: np.ndarray
    bound_radius: float


Occluder = PolygonOccluder | PrismOccluder | RoundOccluder


@dataclass(frozen=True, eq=False)
class Geometry:
    faces: tuple[FlatFace, ...]
    walls: tuple[CircularWall, ...]
    occluders: tuple[Occluder, ...]
    scale: float
    """Largest bounding radius about the centre of mass, m (for tolerances)."""


def _polygon_face(item: int, name: str, verts: np.ndarray, normal: np.ndarray, optics: Optics) -> FlatFace:
    origin = verts.mean(axis=0)
    e1 = verts[1] - verts[0]
    e1 = e1 - (e1 @ normal) * normal
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    rel = verts - origin
    poly = tuple((float(p @ e1), float(p @ e2)) for p in rel)
    return FlatFace(item, name, origin, e1, e2, normal.copy(), optics, poly, None,
                    float(np.max(np.linalg.norm(rel, axis=1))))


def _disc_face(item: int, name: str, centre: np.ndarray, normal: np.ndarray, radius: float,
               optics: Optics) -> FlatFace:
    e1 = azimuth_frame(normal)[0]
    e2 = np.cross(normal, e1)
    return FlatFace(item, name, centre.copy(), e1, e2, normal.copy(), optics, None, radius, radius)


def _plate_occluder(item: int, verts: np.ndarray, normal: np.ndarray) -> PolygonOccluder:
    c = verts.mean(axis=0)
    return PolygonOccluder(item, verts.copy(), normal.copy(), c, float(np.max(np.linalg.norm(verts - c, axis=1))))


def compile_geometry(parts: Sequence[Part]) -> Geometry:
    faces: list[FlatFace] = []
    walls: list[CircularWall] = []
    occ: list[Occluder] = []
    item = 0
    reach = 0.0
    for p in parts:
        if isinstance(p, Cylinder):
            u, w, a = p.frame
            c = np.asarray(p.centre)
            h = 0.5 * p.length
            cap_opt = p.cap_optics or p.optics
            if p.sides:
                n = p.sides
                ang = p.phase + 2.0 * np.pi * np.arange(n) / n
                vang = ang - np.pi / n  # vertex k lies between faces k-1 and k
                ring = np.array([p.radius * (math.cos(t) * u + math.sin(t) * w) for t in vang])
                low, high = c - h * a + ring, c + h * a + ring
                plates = []
                for k in range(n):
                    k1 = (k + 1) % n
                    nrm = math.cos(ang[k]) * u + math.sin(ang[k]) * w
                    # counter-clockwise about the outward normal: low_k, low_k1, high_k1, high_k
                    v = np.array([low[k], low[k1], high[k1], high[k]])
                    faces.append(_polygon_face(item, f"{p.name}.side{k}", v, nrm, p.optics))
                    plates.append(_plate_occluder(item, v, nrm))
                if p.caps:
                    faces.append(_polygon_face(item, f"{p.name}.cap+", high, a, cap_opt))
                    faces.append(_polygon_face(item, f"{p.name}.cap-", low[::-1].copy(), -a, cap_opt))
                plates.append(_plate_occluder(item, high, a))
                plates.append(_plate_occluder(item, low[::-1].copy(), -a))
                verts = np.vstack([low, high])
                occ.append(PrismOccluder(item, tuple(plates), verts, c.copy(),
                                         float(np.max(np.linalg.norm(verts - c, axis=1)))))
            else:
                walls.append(CircularWall(item, f"{p.name}.wall", c.copy(), u, w, a, p.radius, -h, h, p.optics))
                if p.caps:
                    faces.append(_disc_face(item, f"{p.name}.cap+", c + h * a, a, p.radius, cap_opt))
                    faces.append(_disc_face(item, f"{p.name}.cap-", c - h * a, -a, p.radius, cap_opt))
                occ.append(RoundOccluder(item, c - h * a, u, w, a, p.radius, p.length, c.copy(),
                                         math.hypot(p.radius, h)))
            reach = max(reach, float(np.linalg.norm(c)) + math.hypot(p.radius, h))
            item += 1
        elif isinstance(p, PanelRing):
            back = p.back_optics or p.front_optics
            for k in range(p.n):
                v = p.panel_corners(k)
                nrm = np.cross(v[1] - v[0], v[3] - v[0])
                nrm /= np.linalg.norm(nrm)
                faces.append(_polygon_face(item, f"{p.name}[{k}].front", v, nrm, p.front_optics))
                faces.append(_polygon_face(item, f"{p.name}[{k}].back", v[::-1].copy(), -nrm, back))
                occ.append(_plate_occluder(item, v, nrm))
                reach = max(reach, float(np.max(np.linalg.norm(v, axis=1))))
                item += 1
        elif isinstance(p, FlatPanel):
            v = p.corners()
            nrm = np.asarray(p.normal)
            faces.append(_polygon_face(item, f"{p.name}.front", v, nrm, p.front_optics))
            if p.two_sided:
                faces.append(_polygon_face(item, f"{p.name}.back", v[::-1].copy(), -nrm,
                                           p.back_optics or p.front_optics))
            occ.append(_plate_occluder(item, v, nrm))
            reach = max(reach, float(np.max(np.linalg.norm(v, axis=1))))
            item += 1
        elif isinstance(p, Disk):
            c, nrm = np.asarray(p.centre), np.asarray(p.normal)
            faces.append(_disc_face(item, f"{p.name}.front", c, nrm, p.radius, p.optics))
            if p.two_sided:
                faces.append(_disc_face(item, f"{p.name}.back", c, -nrm, p.radius, p.back_optics or p.optics))
            u, w, a = azimuth_frame(nrm)
            occ.append(RoundOccluder(item, c.copy(), u, w, a, p.radius, 0.0, c.copy(), p.radius))
            reach = max(reach, float(np.linalg.norm(c)) + p.radius)
            item += 1
        else:  # pragma: no cover - guarded by SurfaceModel
            raise SurfaceModelError(f"unknown part {p!r}")
    return Geometry(tuple(faces), tuple(walls), tuple(occ), max(reach, 1e-6))


__all__ = ["CircularWall", "FlatFace", "Geometry", "Occluder", "PolygonOccluder", "PrismOccluder", "RoundOccluder",
           "compile_geometry"]
