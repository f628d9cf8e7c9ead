"""Closed-form integrals of a directed pressure over the lit surfaces of a :class:`SurfaceModel`.

Solar radiation (seed 000, Eqs. 6-8) and free-molecular aerodynamic pressure (Eqs. 11-12) are both a
flux arriving along one direction ``s`` (unit, towards the sun / the direction the spacecraft moves
into the air).  Their torque is a sum, over the *lit* region ``S`` of every surface (facing ``s`` and
not shadowed by another part), of integrals of low-degree polynomials of the position ``r``::

    m+   = s x Int_S r (n.s) dA                         (seed 000, Eq. 6)
    m-   = 2 Int_S (n x r) (n.s)^2 dA                   (Eq. 7)
    m_d  = 2/3 Int_S (n x r) (n.s) dA                   (the diffuse term)
    T    = P [(1 - specular) m+ + specular m- + diffuse m_d]     (Eq. 8 generalised)

This package evaluates those integrals exactly -- no quadrature -- for three kinds of receiving surface:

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

Limits (raise ``NotImplementedError``; the facet model of the tests, ``tests/support/facets.py``, handles
any layout): at most one round part (circular cylinder or disk) per model.  Parts must not
interpenetrate (touching is fine).

The modules: :mod:`.polygons` (2-D convex polygons and their moments), :mod:`.layout` (the per-model
plan: the geometry as arrays), :mod:`.shadows` (shadows on a face's plane), :mod:`.flat_faces`,
:mod:`.walls` (circular cylinder walls); this one holds the public functions.  The whole package's
source is part of the key of the cached pressure-torque tables (:mod:`..solar_pressure`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...surfaces import SurfaceModel
from .flat_faces import _flat_all
from .layout import NCOMP, NCOMP_DISS, _cross, _cross3, plan
from .walls import _wall_components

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


def pressure_force_torque(model: SurfaceModel, s, pressure: float,
                          absorbing: bool = False) -> tuple[np.ndarray, np.ndarray]:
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
