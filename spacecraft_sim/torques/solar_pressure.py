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
:class:`SolarTorqueTable`.  The same table over the whole sphere of directions,
:meth:`SolarTorqueTable.sphere` (built once from the closed form using the symmetries the surface model
is checked to have, kept in the user's cache directory), is what the batch evaluation of the torque
sources uses in place of the closed form (:meth:`SolarTorqueTable.many`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from ..surfaces import SurfaceModel, azimuth_frame
from .pressure_cache import CACHE_ENV, _sphere_values, cache_directory
from .pressure_integrals import pressure_force_torque
from .pressure_symmetry import _node_orbits, _unit_torques, model_symmetries

log = logging.getLogger(__name__)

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


_SPHERE_TABLES: dict[tuple[str, bool], SolarTorqueTable] = {}
"""The full-sphere tables made in this process, by cache key and law."""


# ------------------------------------------------------------------------------------------------
# fast mode
# ------------------------------------------------------------------------------------------------

SPHERE_STEP_DEG = 0.5
"""Grid step (degrees, azimuth and elevation) of :meth:`SolarTorqueTable.sphere`."""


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

    ``symmetric=True`` computes the closed form only at the nodes the model's symmetries about the
    axis do not give (:func:`model_symmetries`; the same values to rounding, up to ``2 n`` times fewer
    evaluations).  :meth:`sphere` is the table over every direction, disk-cached; :meth:`many` evaluates
    any table at many directions at once.
    """

    def __init__(self, model: SurfaceModel, elevation: float | Sequence[float], n_azimuth: int = 360,
                 axis: ArrayLike = (0.0, 1.0, 0.0), reference: ArrayLike | None = None,
                 absorbing: bool = False, *, symmetric: bool = False) -> None:
        if n_azimuth < 8:
            raise ValueError("n_azimuth: at least 8")
        frame = azimuth_frame(axis, reference)
        el = self._elevation_grid(elevation)
        self._setup(model, frame, el, n_azimuth, absorbing)
        orbits = _node_orbits(model, frame, self.n_azimuth) if symmetric else None
        self._fit(_unit_torques(model, frame, el, self.n_azimuth, (self.absorbing,), orbits)[self.absorbing])

    @staticmethod
    def _elevation_grid(elevation: float | Sequence[float]) -> np.ndarray:
        el = np.atleast_1d(np.asarray(elevation, dtype=float))
        if el.ndim != 1 or (len(el) > 1 and np.any(np.diff(el) <= 0)):
            raise ValueError("elevation: a number or an increasing sequence")
        if np.any(np.abs(el) > 0.5 * math.pi):
            raise ValueError("elevation: within [-pi/2, pi/2]")
        return el

    def _setup(self, model: SurfaceModel, frame: np.ndarray, el: np.ndarray, n_azimuth: int, absorbing: bool) -> None:
        self.model = model
        self.absorbing = bool(absorbing)
        self.frame = frame
        self.elevations = el
        self.outside = 0
        """Calls outside the elevation grid (answered by the full model)."""
        self.n_azimuth = int(n_azimuth)
        self.step = 2.0 * math.pi / self.n_azimuth

    def _fit(self, values: np.ndarray, fft: bool = False) -> None:
        """Periodic cubic splines in azimuth through the node values ``(n_elevation, n_azimuth, 3)``:
        scipy's, row by row, or (``fft``) the same splines from one FFT solve of every row's slopes."""
        n = self.n_azimuth
        cells = np.empty((len(values), n, 4, 3))
        if fft:
            # C2 periodic cubic on a uniform grid: m[j-1] + 4 m[j] + m[j+1] = 3 (y[j+1] - y[j-1]) / h
            h = self.step
            y0 = values
            y1 = np.roll(values, -1, axis=1)
            rhs = (3.0 / h) * (y1 - np.roll(values, 1, axis=1))
            lam = 4.0 + 2.0 * np.cos(2.0 * math.pi * np.arange(n // 2 + 1) / n)
            m0 = np.fft.irfft(np.fft.rfft(rhs, axis=1) / lam[None, :, None], n, axis=1)
            m1 = np.roll(m0, -1, axis=1)
            d = (y1 - y0) / h
            cells[:, :, 0] = (m0 + m1 - 2.0 * d) / (h * h)
            cells[:, :, 1] = (3.0 * d - 2.0 * m0 - m1) / h
            cells[:, :, 2] = m0
            cells[:, :, 3] = y0
        else:
            az = self.step * np.arange(n + 1)
            for i, T in enumerate(values):
                T = np.vstack([T, T[:1]])
                cells[i] = CubicSpline(az, T, bc_type="periodic", axis=0).c.transpose(1, 0, 2)
        self._power = np.ascontiguousarray(cells.transpose(2, 0, 1, 3)).reshape(4, -1, 3)
        """Per power of the azimuth offset (cubic first), the coefficients of every (row, interval)."""
        self._coef = self._power.reshape(4, len(values), n, 3).transpose(1, 0, 2, 3)  # (n_el, 4, n, 3) view

    @classmethod
    def sphere(cls, model: SurfaceModel, absorbing: bool = False, step_deg: float = SPHERE_STEP_DEG,
               axis: ArrayLike = (0.0, 1.0, 0.0), reference: ArrayLike | None = None,
               cache: bool = True) -> SolarTorqueTable:
        """The table over the whole sphere: elevations from -90 to +90 degrees and azimuths every
        ``step_deg`` (``90 / step_deg`` a whole number; 0 and the poles are nodes), so that no direction
        is outside.  The stand-in for the closed form in the sources' batch evaluation.

        The node values of both laws (the model's optics and all absorbing) come from one evaluation of
        the lit integrals per direction, only at the nodes the model's symmetries about the axis do not
        give (:func:`model_symmetries`): for the ARRS, 361 x 61 directions of 361 x 720, ~10 s.  They
        are built once and kept in :func:`cache_directory` under a hash of the surface model, the grid
        and the closed forms' code (``cache=False``: memory only), with a log line (warning level) when
        they are built.  Tables are shared within the process.

        Accuracy on the ARRS at 0.5 degrees, relative to the peak torque (all node midpoints of a
        0.25-degree sweep; tests/physics/test_pressure_batch.py): 1.35e-3 at most anywhere, where shadow
        edges run parallel to panel edges (elevations 44 to 56 degrees either side), 9e-5 within 40
        degrees of the spin plane, 4.1e-4 over the sun elevations of seed 000's flight (-47 to -41),
        3e-6 within 5 degrees of the poles; the mean over a spin cycle, what precesses the spin axis,
        within 8e-7 (the spin-axis and radial means exactly zero, as the mirror symmetry makes them)."""
        k = round(90.0 / float(step_deg))
        if k < 2 or abs(k * float(step_deg) - 90.0) > 1e-9:
            raise ValueError(f"step_deg: 90 / step_deg must be a whole number >= 2, got {step_deg!r}")
        el = np.radians(np.arange(-k, k + 1) * 90.0 / k)
        frame = azimuth_frame(axis, reference)
        key, values = _sphere_values(model, frame, el, 4 * k, cache)
        hit = _SPHERE_TABLES.get((key, bool(absorbing)))
        if hit is None:
            hit = cls.__new__(cls)
            hit._setup(model, frame, el, 4 * k, absorbing)
            hit._fit(values[bool(absorbing)], fft=True)
            _SPHERE_TABLES[(key, bool(absorbing))] = hit
        return hit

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

    # -- many directions at once ------------------------------------------------------------------

    def many(self, sun_dir_body: ArrayLike, pressure_pa: ArrayLike) -> np.ndarray:
        """:meth:`__call__` at ``N`` directions at once: ``sun_dir_body`` ``(N, 3)``, ``pressure_pa``
        ``(N,)`` or one number -> ``(N, 3)`` N m (zero where the pressure is 0).

        The same interpolant (the same rows, weights and splines as :meth:`torque_at`, to rounding),
        evaluated with numpy element by element: a row's torque depends on that row's inputs alone, not
        on the other rows of the batch.  Directions outside the elevation grid get the full model, one
        by one (never, for :meth:`sphere` tables)."""
        s = np.asarray(sun_dir_body, dtype=float).reshape(-1, 3)
        p = np.broadcast_to(np.asarray(pressure_pa, dtype=float), (len(s),))
        out = np.zeros((len(s), 3))
        on = np.nonzero(p != 0.0)[0]
        if len(on):
            out[on] = p[on, None] * self._unit_many(s[on])
        return out

    def _unit_many(self, s: np.ndarray) -> np.ndarray:
        u, w, a = self.frame
        x, y, z = (np.ascontiguousarray(s[:, i]) for i in range(3))
        su = x * u[0] + y * u[1] + z * u[2]
        sw = x * w[0] + y * w[1] + z * w[2]
        sa = x * a[0] + y * a[1] + z * a[2]
        az = np.arctan2(sw, su)
        el = np.arcsin(np.clip(sa / np.sqrt(x * x + y * y + z * z), -1.0, 1.0))
        return self.unit_torque_at(az, el)

    def unit_torque_at(self, azimuth: ArrayLike, elevation: ArrayLike) -> np.ndarray:
        """:meth:`torque_at` per unit pressure at ``N`` (azimuth, elevation) pairs: ``(N, 3)``."""
        az = np.ascontiguousarray(np.asarray(azimuth, dtype=float).reshape(-1))
        e = np.ascontiguousarray(np.asarray(elevation, dtype=float).reshape(-1))
        N = len(az)
        el = self.elevations
        n_el = len(el)
        n = self.n_azimuth
        # azimuth interval and offset (as _row)
        x = np.mod(az, 2.0 * math.pi)
        kf = np.floor(x / self.step)
        kf[~np.isfinite(kf)] = 0.0
        k = np.minimum(kf.astype(np.intp), n - 1)
        t = x - k * self.step
        # elevation rows and weights (as torque_at): rows i0 .. i0 + 3 (cubic) or j, j + 1 (linear)
        outside = np.zeros(N, dtype=bool)
        rows: list[np.ndarray] = [k]
        wts: list = [1.0]
        if n_el > 1:
            outside = (e < el[0]) | (e > el[-1])
            j = np.clip(np.searchsorted(el, e, side="right") - 1, 0, n_el - 2)
            lo = np.zeros(N, dtype=np.intp)
            hi = np.full(N, n_el - 1, dtype=np.intp)
            linear = np.zeros(N, dtype=bool)
            if el[0] < 0.0 < el[-1]:
                k0 = int(np.searchsorted(el, 0.0))
                if el[k0] == 0.0:
                    pos = e >= 0.0
                    lo = np.where(pos, k0, 0)
                    hi = np.where(pos, n_el - 1, k0)
                else:
                    up = e >= el[k0]
                    down = ~up & (e <= el[k0 - 1])
                    lo = np.where(up, k0, 0)
                    hi = np.where(down, k0 - 1, n_el - 1)
                    linear = ~up & ~down
            linear |= hi - lo < 3
            i0 = np.where(linear, j, np.minimum(np.maximum(j - 1, lo), hi - 3))
            nodes = [el[np.minimum(i0 + q, n_el - 1)] for q in range(4)]
            wts = []
            with np.errstate(divide="ignore", invalid="ignore"):  # the linear points' unused nodes
                for m in range(4):
                    lm = np.ones(N)
                    for q in range(4):
                        if q != m:
                            lm = lm * ((e - nodes[q]) / (nodes[m] - nodes[q]))
                    wts.append(lm)
            if linear.any():
                f = (e - nodes[0]) / (nodes[1] - nodes[0])
                wts = [np.where(linear, lin, lm) for lin, lm in zip((1.0 - f, f, 0.0, 0.0), wts, strict=True)]
            rows = [np.minimum(i0 + q, n_el - 1) * n + k for q in range(4)]
        # the spline's four powers, summed over the rows first, then Horner in t
        cp = []
        for p in range(4):
            acc = np.zeros((N, 3))
            for r, wt in zip(rows, wts, strict=True):
                acc = acc + (wt if np.ndim(wt) == 0 else wt[:, None]) * np.take(self._power[p], r, axis=0)
            cp.append(acc)
        tt = t[:, None]
        out = ((cp[0] * tt + cp[1]) * tt + cp[2]) * tt + cp[3]
        for i in np.nonzero(outside)[0]:
            out[i] = self._full_unit(float(az[i]), float(e[i]))
        self.outside += int(np.count_nonzero(outside))
        return out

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


__all__ = [
    "CACHE_ENV",
    "SPHERE_STEP_DEG",
    "SolarTorqueTable",
    "TableErrorReport",
    "cache_directory",
    "model_symmetries",
    "solar_pressure_force_torque",
    "solar_pressure_torque",
]
