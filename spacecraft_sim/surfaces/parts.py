"""Surface model of a spacecraft for radiation- and aerodynamic-pressure torques (seed 000).

A :class:`SurfaceModel` is a tuple of parts -- :class:`Cylinder` (circular or polygonal, with or without
end caps), :class:`PanelRing` (n rectangular panels radiating from an axis), :class:`FlatPanel` and
:class:`Disk` -- each with its dimensions, its position relative to the centre of mass (body frame, m),
its orientation and its optical properties (:class:`Optics`).  Everything is SI; the scenario loader
converts the papers' units before calling :meth:`SurfaceModel.from_dict`.

Conventions
-----------
* A part with an ``axis`` carries an azimuth frame ``(u, w, a)``: ``a`` the unit axis, ``u`` the unit
  ``reference`` direction made perpendicular to ``a`` and ``w = a x u``; the azimuth ``phi`` of the
  direction ``cos(phi) u + sin(phi) w`` is right-handed about ``a``.  For the ARRS (``a`` = body +y,
  ``u`` = body +x) ``w = -z``, so ``phi`` runs from +x towards -z, as the paper's face normals
  ``n_i = cos(pi (i-1)/3) i - sin(pi (i-1)/3) k`` do.
* A polygonal cylinder's ``radius`` is its circumradius (centre to vertex); face ``i`` (``i = 0..n-1``)
  has its outward normal at azimuth ``phase + 2 pi i / n``.  For a hexagon the side width ``W`` of
  seed 000 equals the circumradius and the apothem is ``3^(1/2) W / 2``.
* Optics: the fractions of incident radiation absorbed, reflected specularly and reflected diffusely
  (Lambertian); they sum to 1.  Seed 000's single reflection coefficient ``eps0`` (Eq. 8) is the special
  case ``Optics.from_reflection_coefficient(eps0)`` = (1 - eps0, eps0, 0).

The geometry the torque models integrate over is compiled once per model (:attr:`SurfaceModel.geometry`):
flat receiving faces, curved circular walls, and the occluders that cast shadows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

Vec = tuple[float, float, float]


class SurfaceModelError(ValueError):
    """A surface model description is invalid; the message names the offending field."""


# ------------------------------------------------------------------------------------------------
# small helpers
# ------------------------------------------------------------------------------------------------


def _vec(value: Any, where: str) -> Vec:
    try:
        v = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise SurfaceModelError(f"{where}: expected three numbers, got {value!r}") from None
    if len(v) != 3 or not all(math.isfinite(x) for x in v):
        raise SurfaceModelError(f"{where}: expected three finite numbers, got {value!r}")
    return v  # type: ignore[return-value]


def _unit(value: Any, where: str) -> Vec:
    v = np.asarray(_vec(value, where))
    n = float(np.linalg.norm(v))
    if n < 1e-12:
        raise SurfaceModelError(f"{where}: must be a non-zero vector, got {value!r}")
    return tuple(float(x) for x in v / n)  # type: ignore[return-value]


def _positive(value: Any, where: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise SurfaceModelError(f"{where}: expected a number, got {value!r}") from None
    if not (math.isfinite(x) and x > 0.0):
        raise SurfaceModelError(f"{where}: must be positive, got {value!r}")
    return x


def _finite(value: Any, where: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise SurfaceModelError(f"{where}: expected a number, got {value!r}") from None
    if not math.isfinite(x):
        raise SurfaceModelError(f"{where}: must be finite, got {value!r}")
    return x


def azimuth_frame(axis: Sequence[float], reference: Sequence[float] | None = None) -> np.ndarray:
    """Rows ``(u, w, a)`` of the azimuth frame of a part (see the module docstring).

    Without ``reference`` the body x axis is used (the body z axis when the axis is within 25 degrees
    of x)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    if reference is None:
        ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    else:
        ref = np.asarray(reference, dtype=float)
    u = ref - (ref @ a) * a
    nu = np.linalg.norm(u)
    if nu < 1e-9:
        raise SurfaceModelError("reference: must not be parallel to the axis")
    u = u / nu
    w = np.cross(a, u)
    return np.array([u, w, a])


# ------------------------------------------------------------------------------------------------
# optics
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Optics:
    """Fractions of the incident flux absorbed, reflected specularly and reflected diffusely.

    The pressure force on a lit element ``dA`` with outward normal ``n`` and ``cos = n . s`` (``s`` the
    unit vector towards the source) is ``dF = -P dA cos [(1 - specular) s + (2 specular cos +
    2/3 diffuse) n]``; with ``diffuse = 0`` and ``specular = eps0`` this is seed 000's Eq. (8).
    """

    absorbed: float = 1.0
    specular: float = 0.0
    diffuse: float = 0.0

    def __post_init__(self) -> None:
        for name in ("absorbed", "specular", "diffuse"):
            x = getattr(self, name)
            if not (math.isfinite(x) and -1e-12 <= x <= 1.0 + 1e-12):
                raise SurfaceModelError(f"optics.{name}: must lie in [0, 1], got {x!r}")
        total = self.absorbed + self.specular + self.diffuse
        if abs(total - 1.0) > 1e-9:
            raise SurfaceModelError(
                f"optics: absorbed + specular + diffuse must be 1, got {total!r} "
                f"({self.absorbed!r} + {self.specular!r} + {self.diffuse!r})"
            )

    @classmethod
    def from_reflection_coefficient(cls, eps0: float) -> Optics:
        """Seed 000's surface: a fraction ``eps0`` reflected specularly, the rest absorbed (Eq. 8)."""
        return cls(absorbed=1.0 - float(eps0), specular=float(eps0), diffuse=0.0)

    @classmethod
    def from_dict(cls, d: Any, where: str = "optics") -> Optics:
        if isinstance(d, Optics):
            return d
        if not isinstance(d, Mapping):
            raise SurfaceModelError(f"{where}: expected a mapping, got {d!r}")
        keys = set(d)
        if "reflection_coefficient" in keys:
            if keys - {"reflection_coefficient"}:
                raise SurfaceModelError(
                    f"{where}: give either reflection_coefficient or absorbed/specular/diffuse, "
                    f"not both (got {sorted(keys)})"
                )
            eps0 = _finite(d["reflection_coefficient"], f"{where}.reflection_coefficient")
            if not 0.0 <= eps0 <= 1.0:
                raise SurfaceModelError(f"{where}.reflection_coefficient: must lie in [0, 1], got {eps0!r}")
            return cls.from_reflection_coefficient(eps0)
        unknown = keys - {"absorbed", "specular", "diffuse"}
        if unknown:
            raise SurfaceModelError(f"{where}.{min(unknown)}: unknown optics field")
        if not keys:
            raise SurfaceModelError(f"{where}: empty optics")
        vals = {k: _finite(d[k], f"{where}.{k}") for k in keys}
        # Missing fractions: absorbed takes the remainder.
        spec = vals.get("specular", 0.0)
        diff = vals.get("diffuse", 0.0)
        absb = vals.get("absorbed", 1.0 - spec - diff)
        try:
            return cls(absorbed=absb, specular=spec, diffuse=diff)
        except SurfaceModelError as exc:
            raise SurfaceModelError(str(exc).replace("optics", where, 1)) from None

    def as_dict(self) -> dict[str, float]:
        return {"absorbed": self.absorbed, "specular": self.specular, "diffuse": self.diffuse}


ABSORBING = Optics(1.0, 0.0, 0.0)


# ------------------------------------------------------------------------------------------------
# parts
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Cylinder:
    """A right cylinder, circular (``sides = 0``) or a regular prism (``sides >= 3``).

    ``radius``: circumradius (m); ``length`` (m) along ``axis``; ``centre``: mid-length point on the
    axis relative to the centre of mass (body frame, m).  ``caps``: whether the two end faces exist
    (they take ``cap_optics``, default ``optics``).  ``phase``: azimuth of the first face normal
    (polygonal cylinders) from ``reference``."""

    radius: float
    length: float
    axis: Vec = (0.0, 1.0, 0.0)
    centre: Vec = (0.0, 0.0, 0.0)
    sides: int = 0
    optics: Optics = ABSORBING
    cap_optics: Optics | None = None
    caps: bool = True
    reference: Vec | None = None
    phase: float = 0.0
    name: str = "cylinder"

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive(self.radius, f"{self.name}.radius"))
        object.__setattr__(self, "length", _positive(self.length, f"{self.name}.length"))
        object.__setattr__(self, "axis", _unit(self.axis, f"{self.name}.axis"))
        object.__setattr__(self, "centre", _vec(self.centre, f"{self.name}.centre"))
        if self.reference is not None:
            object.__setattr__(self, "reference", _vec(self.reference, f"{self.name}.reference"))
        if not isinstance(self.sides, (int, np.integer)) or (self.sides != 0 and self.sides < 3):
            raise SurfaceModelError(f"{self.name}.sides: must be 0 (circular) or an integer >= 3, got {self.sides!r}")
        object.__setattr__(self, "phase", _finite(self.phase, f"{self.name}.phase"))
        azimuth_frame(self.axis, self.reference)

    @property
    def apothem(self) -> float:
        """Distance from the axis to a face (polygonal) or the radius (circular)."""
        return self.radius * math.cos(math.pi / self.sides) if self.sides else self.radius

    @property
    def frame(self) -> np.ndarray:
        return azimuth_frame(self.axis, self.reference)


@dataclass(frozen=True)
class PanelRing:
    """``n`` flat rectangular panels radiating from an axis (seed 000's ring of six solar panels).

    Panel ``k`` has its root edge (length ``width``, m) at distance ``inner_radius`` (m) from the axis,
    centred at azimuth ``phase + 2 pi k / n``, in the plane through ``centre`` perpendicular to
    ``axis``; it extends ``length`` (m) outwards.  ``tilt`` (rad) turns each panel about its root edge,
    the tip towards ``+axis`` for ``tilt > 0``.  The front face (normal ``+axis`` at zero tilt) takes
    ``front_optics``, the back face ``back_optics`` (default: the front's).

    ``cant`` (rad) turns every panel by the same angle about its own centre line (the radial line from
    the middle of its root edge outwards), right-handed about the outward direction: the windmill
    twist.  It keeps the ring's ``n``-fold symmetry but breaks its mirror planes, so that a uniform
    flux from off the axis gives a mean torque about the axis (seed 000's solar spin-up); with
    ``cant > 0`` the front normal leans towards ``-(axis x radial)`` and light on the front spins the
    ring up about ``+axis``."""

    inner_radius: float
    width: float
    length: float
    centre: Vec = (0.0, 0.0, 0.0)
    axis: Vec = (0.0, 1.0, 0.0)
    n: int = 6
    tilt: float = 0.0
    phase: float = 0.0
    front_optics: Optics = ABSORBING
    back_optics: Optics | None = None
    reference: Vec | None = None
    name: str = "panels"
    cant: float = 0.0

    def __post_init__(self) -> None:
        nm = self.name
        if self.inner_radius < 0 or not math.isfinite(self.inner_radius):
            raise SurfaceModelError(f"{nm}.inner_radius: must be >= 0, got {self.inner_radius!r}")
        object.__setattr__(self, "inner_radius", float(self.inner_radius))
        object.__setattr__(self, "width", _positive(self.width, f"{nm}.width"))
        object.__setattr__(self, "length", _positive(self.length, f"{nm}.length"))
        object.__setattr__(self, "centre", _vec(self.centre, f"{nm}.centre"))
        object.__setattr__(self, "axis", _unit(self.axis, f"{nm}.axis"))
        if self.reference is not None:
            object.__setattr__(self, "reference", _vec(self.reference, f"{nm}.reference"))
        if not isinstance(self.n, (int, np.integer)) or self.n < 1:
            raise SurfaceModelError(f"{nm}.n: must be a positive integer, got {self.n!r}")
        tilt = _finite(self.tilt, f"{nm}.tilt")
        if abs(tilt) >= math.pi / 2:
            raise SurfaceModelError(f"{nm}.tilt: must lie in (-pi/2, pi/2), got {tilt!r}")
        object.__setattr__(self, "tilt", tilt)
        cant = _finite(self.cant, f"{nm}.cant")
        if abs(cant) >= math.pi / 2:
            raise SurfaceModelError(f"{nm}.cant: must lie in (-pi/2, pi/2), got {cant!r}")
        object.__setattr__(self, "cant", cant)
        object.__setattr__(self, "phase", _finite(self.phase, f"{nm}.phase"))
        azimuth_frame(self.axis, self.reference)

    @property
    def frame(self) -> np.ndarray:
        return azimuth_frame(self.axis, self.reference)

    def panel_corners(self, k: int) -> np.ndarray:
        """Corners (4, 3) of panel ``k``, counter-clockwise about its front normal."""
        u, w, a = self.frame
        th = self.phase + 2.0 * math.pi * k / self.n
        radial = math.cos(th) * u + math.sin(th) * w
        tang = np.cross(a, radial)
        out = math.cos(self.tilt) * radial + math.sin(self.tilt) * a
        if self.cant:  # about the centre line ``out``: tang -> cos(c) tang + sin(c) (out x tang)
            tang = math.cos(self.cant) * tang + math.sin(self.cant) * np.cross(out, tang)
        root = np.asarray(self.centre) + self.inner_radius * radial
        hw = 0.5 * self.width
        return np.array(
            [
                root - hw * tang,
                root - hw * tang + self.length * out,
                root + hw * tang + self.length * out,
                root + hw * tang,
            ]
        )

    @property
    def area(self) -> float:
        """One face of all panels, m^2."""
        return self.n * self.width * self.length


@dataclass(frozen=True)
class FlatPanel:
    """A flat rectangle (``width`` along ``width_direction``, ``length`` across it) centred at
    ``centre`` with front normal ``normal``; ``two_sided = False`` for a plate whose back is never
    exposed (mounted flush on a body)."""

    width: float
    length: float
    centre: Vec = (0.0, 0.0, 0.0)
    normal: Vec = (0.0, 1.0, 0.0)
    width_direction: Vec | None = None
    front_optics: Optics = ABSORBING
    back_optics: Optics | None = None
    two_sided: bool = True
    name: str = "plate"

    def __post_init__(self) -> None:
        nm = self.name
        object.__setattr__(self, "width", _positive(self.width, f"{nm}.width"))
        object.__setattr__(self, "length", _positive(self.length, f"{nm}.length"))
        object.__setattr__(self, "centre", _vec(self.centre, f"{nm}.centre"))
        object.__setattr__(self, "normal", _unit(self.normal, f"{nm}.normal"))
        if self.width_direction is not None:
            object.__setattr__(self, "width_direction", _vec(self.width_direction, f"{nm}.width_direction"))
        try:
            azimuth_frame(self.normal, self.width_direction)
        except SurfaceModelError:
            raise SurfaceModelError(f"{nm}.width_direction: must not be parallel to the normal") from None

    def corners(self) -> np.ndarray:
        """Corners (4, 3), counter-clockwise about the front normal."""
        u, w, _ = azimuth_frame(self.normal, self.width_direction)
        c = np.asarray(self.centre)
        hu, hw = 0.5 * self.width * u, 0.5 * self.length * w
        return np.array([c - hu - hw, c + hu - hw, c + hu + hw, c - hu + hw])


@dataclass(frozen=True)
class Disk:
    """A flat disk of ``radius`` centred at ``centre`` with front normal ``normal``."""

    radius: float
    centre: Vec = (0.0, 0.0, 0.0)
    normal: Vec = (0.0, 1.0, 0.0)
    optics: Optics = ABSORBING
    back_optics: Optics | None = None
    two_sided: bool = True
    name: str = "disk"

    def __post_init__(self) -> None:
        nm = self.name
        object.__setattr__(self, "radius", _positive(self.radius, f"{nm}.radius"))
        object.__setattr__(self, "centre", _vec(self.centre, f"{nm}.centre"))
        object.__setattr__(self, "normal", _unit(self.normal, f"{nm}.normal"))


Part = Cylinder | PanelRing | FlatPanel | Disk


# ------------------------------------------------------------------------------------------------
# compiled geometry (what the closed-form models integrate over)
# ------------------------------------------------------------------------------------------------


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
                faces.append(_polygon_face(item, f"{p.name}.back", v[::-1].copy(), -nrm, p.back_optics or p.front_optics))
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


# ------------------------------------------------------------------------------------------------
# the model
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SurfaceModel:
    """The spacecraft's exposed surfaces and its aerodynamic coefficient ``drag_coefficient`` (seed
    000's ``C`` in Eqs. 11-12: the force on a windward element is ``1/2 C rho V^2 cos dA``)."""

    parts: tuple[Part, ...]
    drag_coefficient: float = 2.0
    name: str = ""

    def __post_init__(self) -> None:
        parts = tuple(self.parts)
        if not parts:
            raise SurfaceModelError("parts: a surface model needs at least one part")
        for i, p in enumerate(parts):
            if not isinstance(p, (Cylinder, PanelRing, FlatPanel, Disk)):
                raise SurfaceModelError(f"parts[{i}]: not a surface part: {p!r}")
        object.__setattr__(self, "parts", parts)
        object.__setattr__(self, "drag_coefficient", _positive(self.drag_coefficient, "drag_coefficient"))

    @cached_property
    def geometry(self) -> Geometry:
        return compile_geometry(self.parts)

    @property
    def total_area(self) -> float:
        g = self.geometry
        return sum(f.area for f in g.faces) + sum(2 * math.pi * w.radius * (w.y1 - w.y0) for w in g.walls)

    # -- parsing ----------------------------------------------------------------------------------

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SurfaceModel:
        """Build a model from a plain mapping in SI units (see :data:`FROM_DICT_LAYOUT`)."""
        if not isinstance(d, Mapping):
            raise SurfaceModelError(f"surface model: expected a mapping, got {type(d).__name__}")
        unknown = set(d) - {"parts", "drag_coefficient", "name", "optics"}
        if unknown:
            raise SurfaceModelError(f"{min(unknown)}: unknown field of the surface model")
        if "parts" not in d:
            raise SurfaceModelError("parts: missing")
        raw_parts = d["parts"]
        if not isinstance(raw_parts, Sequence) or isinstance(raw_parts, (str, bytes)) or not raw_parts:
            raise SurfaceModelError("parts: expected a non-empty list of parts")
        default_optics = Optics.from_dict(d["optics"], "optics") if "optics" in d else None
        parts = tuple(_part_from_dict(p, f"parts[{i}]", default_optics) for i, p in enumerate(raw_parts))
        kw: dict[str, Any] = {}
        if "drag_coefficient" in d:
            kw["drag_coefficient"] = _positive(d["drag_coefficient"], "drag_coefficient")
        if "name" in d:
            kw["name"] = str(d["name"])
        return cls(parts, **kw)


_PART_FIELDS: dict[str, dict[str, str]] = {
    # field -> kind (pos = positive number, num = number, vec = 3-vector, int, bool, str, opt = optics)
    "cylinder": {"radius": "pos", "length": "pos", "axis": "vec", "centre": "vec", "sides": "int",
                 "optics": "opt", "cap_optics": "opt", "caps": "bool", "reference": "vec", "phase": "num",
                 "name": "str"},
    "panel_ring": {"inner_radius": "num", "width": "pos", "length": "pos", "centre": "vec", "axis": "vec",
                   "n": "int", "tilt": "num", "phase": "num", "front_optics": "opt", "back_optics": "opt",
                   "reference": "vec", "name": "str", "cant": "num"},
    "flat_panel": {"width": "pos", "length": "pos", "centre": "vec", "normal": "vec", "width_direction": "vec",
                   "front_optics": "opt", "back_optics": "opt", "two_sided": "bool", "name": "str"},
    "disk": {"radius": "pos", "centre": "vec", "normal": "vec", "optics": "opt", "back_optics": "opt",
             "two_sided": "bool", "name": "str"},
}
_PART_REQUIRED = {
    "cylinder": ("radius", "length"),
    "panel_ring": ("inner_radius", "width", "length"),
    "flat_panel": ("width", "length"),
    "disk": ("radius",),
}
_PART_CLASS = {"cylinder": Cylinder, "panel_ring": PanelRing, "flat_panel": FlatPanel, "disk": Disk}
_MAIN_OPTICS = {"cylinder": "optics", "panel_ring": "front_optics", "flat_panel": "front_optics", "disk": "optics"}

FROM_DICT_LAYOUT = """\
drag_coefficient: 2.0          # optional (default 2.0), seed 000's C
name: ARRS                     # optional
optics: {reflection_coefficient: 0.2}   # optional default for parts that give none
parts:                         # SI: m, rad
  - type: cylinder             # circular (sides: 0) or a regular prism (sides >= 3)
    radius: 0.75               # circumradius
    length: 1.2
    sides: 6
    axis: [0, 1, 0]            # default body +y
    centre: [0, 0, 0]          # mid-length point relative to the centre of mass
    reference: [1, 0, 0]       # azimuth zero (default body x), phase: 0.0 (first face normal)
    caps: true
    optics: {absorbed: 0.8, specular: 0.2, diffuse: 0.0}   # or {reflection_coefficient: 0.2}
    cap_optics: {...}          # optional
  - type: panel_ring
    n: 6
    inner_radius: 0.65
    width: 0.6
    length: 0.9
    centre: [0, 0.6, 0]        # on the axis, in the plane of the panel roots
    axis: [0, 1, 0]
    tilt: 0.0
    cant: 0.0                  # windmill twist of every panel about its centre line (rad)
    phase: 0.0
    front_optics: {...}
    back_optics: {...}         # optional
  - type: flat_panel           # width, length, centre, normal, width_direction, front_optics, back_optics, two_sided
  - type: disk                 # radius, centre, normal, optics, back_optics, two_sided
"""


def _part_from_dict(d: Any, where: str, default_optics: Optics | None) -> Part:
    if not isinstance(d, Mapping):
        raise SurfaceModelError(f"{where}: expected a mapping, got {d!r}")
    if "type" not in d:
        raise SurfaceModelError(f"{where}.type: missing (one of {sorted(_PART_FIELDS)})")
    kind = d["type"]
    if kind not in _PART_FIELDS:
        raise SurfaceModelError(f"{where}.type: unknown part type {kind!r} (one of {sorted(_PART_FIELDS)})")
    fields = _PART_FIELDS[kind]
    kw: dict[str, Any] = {}
    for key, value in d.items():
        if key == "type":
            continue
        if key not in fields:
            raise SurfaceModelError(f"{where}.{key}: unknown field of a {kind}")
        f = f"{where}.{key}"
        t = fields[key]
        if t == "pos":
            kw[key] = _positive(value, f)
        elif t == "num":
            kw[key] = _finite(value, f)
        elif t == "vec":
            kw[key] = _vec(value, f)
        elif t == "int":
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise SurfaceModelError(f"{f}: expected an integer, got {value!r}")
            kw[key] = int(value)
        elif t == "bool":
            if not isinstance(value, bool):
                raise SurfaceModelError(f"{f}: expected true or false, got {value!r}")
            kw[key] = value
        elif t == "str":
            kw[key] = str(value)
        else:
            kw[key] = Optics.from_dict(value, f)
    for key in _PART_REQUIRED[kind]:
        if key not in kw:
            raise SurfaceModelError(f"{where}.{key}: missing (required for a {kind})")
    main = _MAIN_OPTICS[kind]
    if main not in kw and default_optics is not None:
        kw[main] = default_optics
    kw.setdefault("name", f"{where}:{kind}")
    try:
        return _PART_CLASS[kind](**kw)
    except SurfaceModelError as exc:
        msg = str(exc)
        name = kw["name"]
        if msg.startswith(name + "."):
            msg = f"{where}." + msg[len(name) + 1:]
        raise SurfaceModelError(msg) from None


# ------------------------------------------------------------------------------------------------
# the ARRS of seed 000
# ------------------------------------------------------------------------------------------------

ARRS_SIDE = 0.8
"""Hexagon side width W = circumradius, m (assumed): 1.6 m across the corners, 1.39 m across flats."""
ARRS_CYLINDER_LENGTH = 1.0
"""Length L = L1 + L2 of the hexagonal cylinder, m (assumed)."""
ARRS_L2 = 0.5
"""Distance from the centre of mass to the solar-panel end, m: L1 = L2 (assumed) -- the cylinder's
side area is centred on the centre of mass, so that the aerodynamic torque vanishes at zero angle of
attack, as seed 000's Fig. 8 ("two periods of nulls over one orbit") requires."""
ARRS_PANEL_WIDTH = 0.6
"""Solar panel width d, m (assumed)."""
ARRS_PANEL_LENGTH = 0.81
"""Solar panel length h (radial, from the face at the apothem to 1.50 m from the axis), m (assumed)."""
ARRS_REFLECTION = 0.1
"""Seed 000's eps0, the specularly reflected fraction (assumed, every surface)."""


def arrs_surface_model(circular: bool = False, eps0: float = ARRS_REFLECTION,
                       drag_coefficient: float = 2.0, panel_cant: float = 0.0) -> SurfaceModel:
    """The ARRS of seed 000, Fig. 1: a hexagonal cylinder (spin axis body +y) with a ring of six
    rectangular solar panels in the plane of its +y end, one on each face, extending radially.

    ``circular=True`` gives the paper's assumption 3 (the sides a circular cylinder of the same
    perimeter, radius ``3 W / pi``, the panels starting at that radius).

    The dimensions are not in the paper and are assumed (module constants ``ARRS_*``; reasons in
    ``docs/pressure_torques.md``): W = 0.8 m, L = 1.0 m with the centre of mass at mid-length (so that
    the aerodynamic torque has Fig. 8's nulls at zero angle of attack), panels 0.6 m x 0.81 m, eps0 =
    0.1.  They give seed 000's solar torque, 2.75e-6 ft lb (3.76e-6 N m with P = 4.788e-6 Pa, the sun
    45 degrees above the spin plane on the panel side) and its aerodynamic peak, 3.0e-6 ft lb
    (4.03e-6 N m at 500 km: rho = 6.967e-13 kg/m^3, V = 7612.6 m/s, C = 2, angle of attack 5 degrees).

    ``panel_cant`` (rad): the windmill twist of every panel (:class:`PanelRing`'s ``cant``), zero in
    Fig. 1; ``scenarios/arrs.yaml`` fits it to the paper's solar spin-up (``docs/table2.md``).
    """
    optics = Optics.from_reflection_coefficient(eps0)
    W, L, L2 = ARRS_SIDE, ARRS_CYLINDER_LENGTH, ARRS_L2
    centre_y = L2 - 0.5 * L
    if circular:
        r3 = 3.0 * W / math.pi
        body = Cylinder(r3, L, (0, 1, 0), (0, centre_y, 0), 0, optics, name="body")
        inner = r3
    else:
        body = Cylinder(W, L, (0, 1, 0), (0, centre_y, 0), 6, optics, name="body")
        inner = body.apothem
    panels = PanelRing(inner, ARRS_PANEL_WIDTH, ARRS_PANEL_LENGTH, (0, L2, 0), (0, 1, 0), 6,
                       front_optics=optics, name="solar_panels", cant=panel_cant)
    return SurfaceModel((body, panels), drag_coefficient, name="ARRS" + (" (circular)" if circular else ""))


__all__ = [
    "ABSORBING",
    "ARRS_CYLINDER_LENGTH",
    "ARRS_L2",
    "ARRS_PANEL_LENGTH",
    "ARRS_PANEL_WIDTH",
    "ARRS_REFLECTION",
    "ARRS_SIDE",
    "FROM_DICT_LAYOUT",
    "CircularWall",
    "Cylinder",
    "Disk",
    "FlatFace",
    "FlatPanel",
    "Geometry",
    "Optics",
    "PanelRing",
    "PolygonOccluder",
    "PrismOccluder",
    "RoundOccluder",
    "SurfaceModel",
    "SurfaceModelError",
    "arrs_surface_model",
    "azimuth_frame",
    "compile_geometry",
]
