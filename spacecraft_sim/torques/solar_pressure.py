"""Solar radiation pressure torque (seed 000, "Electromagnetic Radiation", Eqs. 6-8).

Seed 000 takes from Beletskii, for a surface of reflection coefficient ``eps0`` and the unit vector
``tau`` towards the sun (the OCR's "directed from sun" contradicts its own panel result; the closed
form ``m+ = (-c0 b0 L2 S, 0, a0 b0 L2 S)`` for panels at ``+L2`` facing ``+y`` needs ``tau`` towards the
sun)::

    m+ = tau x Int r (n . tau) ds,   m- = 2 Int (n x r)(n . tau)^2 ds,   T = P [(1 - eps0) m+ + eps0 m-]

over the sunlit surface.  Here each surface has its own optics (absorbed, specular, diffuse; Eq. 8 is
the case diffuse = 0, specular = eps0) and the integrals are evaluated in closed form over the lit part
of every surface, with the shadows the parts cast on one another -- the panel ring on the cylinder
wall (the paper's ``Phi1, Phi2`` limits between panels and the shaded length along the wall), and the
body on the panels when the sun is on the other side (which the paper assumes never happens).  See
:mod:`spacecraft_sim.torques.pressure_integrals` for the derivation.

Fast mode (the paper's "compute and store torque over one spin cycle and interpolate"):
:class:`SolarTorqueTable`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from ..surfaces import SurfaceModel, azimuth_frame
from .pressure_integrals import pressure_force_torque


def solar_pressure_force_torque(sun_dir_body: ArrayLike, pressure_pa: float,
                                model: SurfaceModel) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and torque (N m), body frame, of solar pressure ``pressure_pa`` (Pa; 0 in eclipse)
    arriving from ``sun_dir_body`` (unit vector spacecraft -> sun, body frame)."""
    if pressure_pa == 0.0:
        return np.zeros(3), np.zeros(3)
    return pressure_force_torque(model, sun_dir_body, pressure_pa)


def solar_pressure_torque(sun_dir_body: ArrayLike, pressure_pa: float, model: SurfaceModel) -> np.ndarray:
    """Solar radiation pressure torque, N m, body frame -- seed 000, Eqs. (6)-(8), in closed form
    with per-surface optics and the shadows the parts cast on each other.

    ``sun_dir_body``: unit vector from the spacecraft to the sun in the body frame; ``pressure_pa``:
    the radiation pressure on a surface normal to the sun line (``E0 / c`` scaled by distance and
    the eclipse fraction; 0 in eclipse).  Seed 000 uses ``P = 1e-7 lb/ft^2 = 4.788e-6 Pa``."""
    return solar_pressure_force_torque(sun_dir_body, pressure_pa, model)[1]


# ------------------------------------------------------------------------------------------------
# fast mode
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TableErrorReport:
    """Fast mode against the full model at sun directions between the table's nodes."""

    pressure_pa: float
    samples: int
    max_abs_error: float
    """Largest |T_table - T_full|, N m."""
    rms_error: float
    """RMS of |T_table - T_full|, N m."""
    max_torque: float
    """Largest |T_full| over the samples, N m."""
    worst_azimuth: float
    worst_elevation: float

    @property
    def max_relative_error(self) -> float:
        """``max_abs_error / max_torque``."""
        return self.max_abs_error / self.max_torque if self.max_torque > 0 else 0.0


class SolarTorqueTable:
    """Solar torque tabulated over one spin cycle and interpolated (seed 000's fast mode).

    The torque per unit pressure is computed by the full closed form at ``n_azimuth`` sun azimuths
    about the spin axis (``axis``, default body +y; azimuth measured from ``reference``, default body
    +x, right-handed about the axis), at the sun elevation(s) ``elevation`` (rad above the spin plane,
    positive towards +axis), and interpolated with a periodic cubic spline in azimuth.

    With one elevation (the paper's mode) the sun's actual elevation is ignored: the table stands for
    a spinner whose spin axis keeps its angle to the sun.  With a sequence of elevations (increasing,
    at least two) the torque is also interpolated in elevation (cubic through the four nearest rows,
    linear with two or three); outside the grid the full model is evaluated instead.

    ``absorbing=True`` tabulates the absorbing law (every surface absorbs): the aerodynamic torque's
    fast mode, :class:`spacecraft_sim.torques.aerodynamic.AerodynamicTorqueTable`.
    """

    def __init__(self, model: SurfaceModel, elevation: float | Sequence[float], n_azimuth: int = 360,
                 axis: ArrayLike = (0.0, 1.0, 0.0), reference: ArrayLike | None = None,
                 absorbing: bool = False) -> None:
        if n_azimuth < 8:
            raise ValueError("n_azimuth: at least 8")
        self.model = model
        self.absorbing = bool(absorbing)
        self.frame = azimuth_frame(axis, reference)
        el = np.atleast_1d(np.asarray(elevation, dtype=float))
        if el.ndim != 1 or (len(el) > 1 and np.any(np.diff(el) <= 0)):
            raise ValueError("elevation: a number or an increasing sequence")
        if np.any(np.abs(el) > 0.5 * math.pi):
            raise ValueError("elevation: within [-pi/2, pi/2]")
        self.elevations = el
        self.outside = 0
        """Calls outside the elevation grid (answered by the full model)."""
        self.n_azimuth = int(n_azimuth)
        self.step = 2.0 * math.pi / self.n_azimuth
        az = self.step * np.arange(self.n_azimuth + 1)
        rows = []
        for e in el:
            T = np.array([self._full_unit(a_, e) for a_ in az[:-1]])
            T = np.vstack([T, T[:1]])
            rows.append(CubicSpline(az, T, bc_type="periodic", axis=0).c)  # (4, n, 3)
        self._coef = np.array(rows)  # (n_el, 4, n, 3)

    def _direction(self, azimuth: float, elevation: float) -> np.ndarray:
        u, w, a = self.frame
        ce = math.cos(elevation)
        return ce * math.cos(azimuth) * u + ce * math.sin(azimuth) * w + math.sin(elevation) * a

    def _full_unit(self, azimuth: float, elevation: float) -> np.ndarray:
        return pressure_force_torque(self.model, self._direction(azimuth, elevation), 1.0, self.absorbing)[1]

    def _row(self, i: int, azimuth: float) -> np.ndarray:
        x = azimuth % (2.0 * math.pi)
        k = min(int(x / self.step), self.n_azimuth - 1)
        t = x - k * self.step
        c = self._coef[i, :, k]
        return ((c[0] * t + c[1]) * t + c[2]) * t + c[3]

    def torque_at(self, azimuth: float, elevation: float | None = None, pressure_pa: float = 1.0) -> np.ndarray:
        """Interpolated torque, N m, for the sun at ``azimuth`` (and ``elevation``) in the body."""
        el = self.elevations
        if len(el) == 1 or elevation is None:
            return pressure_pa * self._row(0, azimuth)
        e = float(elevation)
        if e < el[0] or e > el[-1]:
            self.outside += 1
            return pressure_pa * self._full_unit(azimuth, e)
        j = int(np.searchsorted(el, e, side="right")) - 1
        j = min(max(j, 0), len(el) - 2)
        # the cubic's four rows stay on one side of elevation 0, where faces perpendicular to the spin
        # axis turn from lit to dark and the torque has a kink
        lo_i, hi_i = 0, len(el) - 1
        linear = False
        if el[0] < 0.0 < el[-1]:
            k0 = int(np.searchsorted(el, 0.0))  # first row at or above 0
            if el[k0] == 0.0:
                lo_i, hi_i = (k0, hi_i) if e >= 0.0 else (lo_i, k0)
            elif e >= el[k0]:
                lo_i = k0
            elif e <= el[k0 - 1]:
                hi_i = k0 - 1
            else:
                linear = True  # between the two rows that bracket 0
        if linear or hi_i - lo_i < 3:
            f = (e - el[j]) / (el[j + 1] - el[j])
            return pressure_pa * ((1.0 - f) * self._row(j, azimuth) + f * self._row(j + 1, azimuth))
        i0 = min(max(j - 1, lo_i), hi_i - 3)
        nodes = el[i0:i0 + 4]
        out = np.zeros(3)
        for m in range(4):
            lm = 1.0
            for q in range(4):
                if q != m:
                    lm *= (e - nodes[q]) / (nodes[m] - nodes[q])
            out += lm * self._row(i0 + m, azimuth)
        return pressure_pa * out

    def __call__(self, sun_dir_body: ArrayLike, pressure_pa: float) -> np.ndarray:
        """Torque, N m, body frame -- the drop-in for :func:`solar_pressure_torque`."""
        if pressure_pa == 0.0:
            return np.zeros(3)
        s = np.asarray(sun_dir_body, dtype=float)
        u, w, a = self.frame
        az = math.atan2(float(s @ w), float(s @ u))
        el = math.asin(max(-1.0, min(1.0, float(s @ a) / float(np.linalg.norm(s)))))
        return self.torque_at(az, el, pressure_pa)

    def error_report(self, pressure_pa: float = 4.788e-6, n_samples: int = 720,
                     elevations: ArrayLike | None = None) -> TableErrorReport:
        """Compare with the full closed form at azimuths half-way between the nodes (the worst place for
        the spline), at ``elevations`` (default: the table's own; midpoints too when it has several)."""
        if elevations is None:
            el = self.elevations
            if len(el) > 1:
                el = np.concatenate([el, 0.5 * (el[1:] + el[:-1])])
        else:
            el = np.atleast_1d(np.asarray(elevations, dtype=float))
        per = max(1, n_samples // len(el))
        az = (np.arange(per) + 0.5) * (2.0 * math.pi / per)
        az = np.round(az / self.step - 0.5) * self.step + 0.5 * self.step  # node midpoints
        errs, mags, where = [], [], []
        for e in el:
            for a_ in az:
                full = pressure_pa * self._full_unit(float(a_), float(e))
                fast = self.torque_at(float(a_), float(e), pressure_pa)
                errs.append(float(np.linalg.norm(fast - full)))
                mags.append(float(np.linalg.norm(full)))
                where.append((float(a_), float(e)))
        errs_a = np.array(errs)
        k = int(np.argmax(errs_a))
        return TableErrorReport(pressure_pa, len(errs), float(errs_a.max()), float(np.sqrt(np.mean(errs_a**2))),
                                float(max(mags)), where[k][0], where[k][1])


__all__ = ["SolarTorqueTable", "TableErrorReport", "solar_pressure_force_torque", "solar_pressure_torque"]
