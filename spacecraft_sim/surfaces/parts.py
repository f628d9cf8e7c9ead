"""The parts of a surface model (seed 000's pressure torques): optics, cylinders, panel rings, plates, disks.

A :class:`SurfaceModel` is a tuple of parts -- :class:`Cylinder` (circular or polygonal, with or without
end caps), :class:`PanelRing` (n rectangular panels radiating from an axis), :class:`FlatPanel` and
:class:`Disk` -- each with its dimensions, its position relative to the centre of mass (body frame, m),
its orientation and its optical properties (:class:`Optics`).  Everything is SI; the scenario loader
converts the papers' units (:mod:`spacecraft_sim.surfaces.spec`, the typed part descriptions).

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

The geometry the torque models integrate over is compiled once per model (:attr:`SurfaceModel.geometry`,
:mod:`spacecraft_sim.surfaces.geometry`): flat receiving faces, curved circular walls, and the occluders
that cast shadows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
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
