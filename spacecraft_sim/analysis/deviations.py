r"""Attitude deviations of a torqued run against an untorqued twin (seed 000, Tables 2 and 3).

Seed 000 measures the effect of each environmental torque by integrating the ARRS spinner twice on
the same time grid, once with the torque and once without, and differencing the 3-1-2 attitude
angles (``psi`` about inertial Z, ``phi`` about the first-displaced x, ``theta`` about the
second-displaced y = the spin axis; :mod:`spacecraft_sim.quaternion`).  Its Table 2 lists
``delta-theta`` (spin decay) and ``delta-phi`` (precession) every 5 min to 45 min for each torque,
for all five together ("total") and for the sum of the five single-torque deviations ("sum, 1-5"):
the *additive property*.  Table 3 lists sums of subsets, and the *prediction time* is when a subset
model departs from the five-torque truth by the 14 arcsec accuracy budget.

Everything here is a pure function of arrays (SI: s, rad, rad/s, kg m^2); tables are in arcsec.

Sign convention: every deviation is **run minus reference** (``angle_run - angle_ref``), so a
spin decay gives a negative ``d_theta`` as in the paper's Table 2.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import quaternion as quat
from ..constants import ARCSEC

Array = NDArray[np.float64]

ANGLES = ("d_psi", "d_phi", "d_theta")
PAPER_TIMES_MIN = (5, 10, 15, 20, 25, 30, 35, 40, 45)
"""Sample times of seed 000's Tables 2 and 3, min."""



# --- 3-1-2 angles of a series ------------------------------------------------------------------


def euler312_series(q: ArrayLike) -> tuple[Array, Array, Array]:
    """``(psi, phi, theta)`` of an attitude series ``q`` (N, 4), body -> inertial, ``[w, x, y, z]``.

    :func:`spacecraft_sim.quaternion.euler312_from_quaternion` of every sample, with ``theta`` (the
    spin angle, 3 rpm for ARRS) and ``psi`` unwrapped along the series (``np.unwrap``), so the
    samples must be less than half a turn apart (10 s at 3 rpm); ``phi`` stays in [-pi/2, pi/2].
    The quaternions need not be normalised (each is divided by its norm).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    psi, phi, theta = quat.euler312_from_quaternion(q / np.linalg.norm(q, axis=1, keepdims=True))
    return np.unwrap(psi), phi, np.unwrap(theta)


# --- Deviations --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Deviations:
    """3-1-2 angle deviations (rad) of a run against a reference on the time grid ``t`` (s).

    Run minus reference.  ``+`` and ``-`` combine deviations on the same grid (wrapped again), as
    the paper's "sum" columns do.
    """

    t: Array
    d_psi: Array
    d_phi: Array
    d_theta: Array

    def _check(self, other: Deviations) -> None:
        if self.t.shape != other.t.shape or not np.allclose(self.t, other.t, rtol=0.0, atol=1e-9):
            raise ValueError("deviations are on different time grids")

    def __add__(self, other: Deviations) -> Deviations:
        self._check(other)
        return Deviations(
            self.t,
            quat.wrap_angle(self.d_psi + other.d_psi),
            quat.wrap_angle(self.d_phi + other.d_phi),
            quat.wrap_angle(self.d_theta + other.d_theta),
        )

    def __sub__(self, other: Deviations) -> Deviations:
        self._check(other)
        return Deviations(
            self.t,
            quat.wrap_angle(self.d_psi - other.d_psi),
            quat.wrap_angle(self.d_phi - other.d_phi),
            quat.wrap_angle(self.d_theta - other.d_theta),
        )

    def angle(self, name: str) -> Array:
        """One of ``"d_psi"``, ``"d_phi"``, ``"d_theta"``."""
        if name not in ANGLES:
            raise KeyError(f"angle must be one of {ANGLES}, got {name!r}")
        return getattr(self, name)

    def at(self, t_s: ArrayLike) -> dict[str, Array]:
        """The deviations linearly interpolated at the times ``t_s`` (s); NaN outside the run."""
        ts = np.asarray(t_s, dtype=float)
        return {a: np.interp(ts, self.t, self.angle(a), left=np.nan, right=np.nan) for a in ANGLES}


def deviations(t: ArrayLike, q_run: ArrayLike, q_ref: ArrayLike) -> Deviations:
    """``Deviations(t, d_psi, d_phi, d_theta)`` of ``q_run`` against ``q_ref`` (both (N, 4)), rad.

    Convention: **run minus reference**, angle by angle, of the 3-1-2 angles of
    :func:`euler312_series` (``psi`` and ``theta`` unwrapped along each run), the differences
    wrapped into (-pi, pi].  The two runs must share the time grid ``t`` (s), as seed 000's torqued
    and untorqued twins do.  A deviation beyond half a turn aliases (the paper's are < 0.02 rad).
    """
    t = np.asarray(t, dtype=float)
    q_run = np.atleast_2d(np.asarray(q_run, dtype=float))
    q_ref = np.atleast_2d(np.asarray(q_ref, dtype=float))
    if q_run.shape != q_ref.shape or q_run.shape != (t.size, 4):
        raise ValueError(f"q_run {q_run.shape}, q_ref {q_ref.shape} and t ({t.size},) disagree")
    run = euler312_series(q_run)
    ref = euler312_series(q_ref)
    d_psi, d_phi, d_theta = (quat.wrap_angle(a - b) for a, b in zip(run, ref, strict=True))
    return Deviations(t, d_psi, d_phi, d_theta)


CONVENTIONS = ("paper", "native")
"""How the report reads phi and psi: ``native`` in the project's ECI frame; ``paper`` in seed 000's
inertial frame, found to be ECI turned 180 deg about X (its Y, Z = our -Y, -Z; ``docs/table2.md``)."""


def in_convention(dev: Deviations, convention: str) -> Deviations:
    """``dev`` read in ``convention`` (:data:`CONVENTIONS`).

    Turning the inertial frame by 180 deg about X_I changes the 3-1-2 angles exactly to
    ``(pi - psi, -phi, theta + pi)``: the body y axis ``(x, y, z)`` becomes ``(x, -y, -z)``, so
    ``phi = asin(y_z)`` and ``psi = atan2(-y_x, y_y)`` change sign (``psi`` about pi) and ``theta``
    only shifts by pi.  Deviations of two runs read in that frame are therefore ``(-d_psi, -d_phi,
    d_theta)`` -- for every column at once, never delta-theta.
    """
    if convention == "native":
        return dev
    if convention != "paper":
        raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")
    return Deviations(dev.t, -dev.d_psi, -dev.d_phi, dev.d_theta.copy())


def running_mean(t: ArrayLike, x: ArrayLike, periods: float | Sequence[float]) -> Array:
    """``x`` averaged over centred windows of each of ``periods`` (s) in turn, on the uniform grid ``t``.

    Each window has trapezoid weights (``n + 1`` taps, half weight at both ends, ``n = period / dt``
    rounded), so a sinusoid of exactly that period averages to zero (to the rounding of ``n``); the
    windows are applied together (one convolution with their product kernel).  Within half the
    combined window of either end a centred mean does not exist: there the series is continued by the
    least-squares quadratic through its first (last) two combined windows of averaged values, so a
    trend (the deviations grow like t or t^2) is kept and the ripple is not.  Periods shorter than
    two samples are skipped; a series too short for the window is returned as it is.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    per = [float(periods)] if np.ndim(periods) == 0 else [float(p) for p in periods]  # type: ignore[arg-type]
    if t.size < 2:
        return x.copy()
    dt = (t[-1] - t[0]) / (t.size - 1)
    kernel = np.ones(1)
    for p in per:
        n = int(round(p / dt))
        if n >= 2:
            w = np.ones(n + 1)
            w[0] = w[-1] = 0.5
            kernel = np.convolve(kernel, w / w.sum())
    span = kernel.size - 1
    if span == 0:
        return x.copy()
    if 3 * span + 1 > t.size:
        return x.copy()
    valid = np.convolve(x, kernel, mode="valid")  # valid[k] is centred on t[k] + span dt / 2
    tv = t[: valid.size] + 0.5 * span * dt
    out = np.interp(t, tv, valid)
    m = min(2 * span + 1, valid.size)
    for idx, seg in ((t < tv[0], slice(0, m)), (t > tv[-1], slice(valid.size - m, valid.size))):
        if idx.any():
            c = np.polyfit(tv[seg] - tv[seg][0], valid[seg], 2)
            out[idx] = np.polyval(c, t[idx] - tv[seg][0])
    return out


def spin_averaged(dev: Deviations, periods: Sequence[float]) -> Deviations:
    """The deviations with the ripple of each of ``periods`` (s) removed (:func:`running_mean`), e.g.
    the spin period ``2 pi / omega_y`` (the cyclic torques) and the coning period
    ``2 pi I_x / (I_y omega_y)`` (the run's nutation phase drifting against the reference's as its
    spin changes: for the eddy current ~40 arcsec in delta-phi at 45 min)."""
    out = {a: running_mean(dev.t, dev.angle(a), periods) for a in ANGLES}
    return Deviations(dev.t, out["d_psi"], out["d_phi"], out["d_theta"])


def ripple_periods(inertia: ArrayLike, spin_rate: float) -> tuple[float, float]:
    """``(spin period, coning period)`` (s) of a spinner about body y: ``2 pi / |w_y|`` and
    ``2 pi I_x / (I_y |w_y|)`` (the inertial nutation rate ``H / I_x`` of an axisymmetric body)."""
    inertia = np.asarray(inertia, dtype=float)
    inertia = np.diag(inertia) if inertia.shape == (3,) else inertia.reshape(3, 3)
    w = abs(float(spin_rate))
    return 2.0 * math.pi / w, 2.0 * math.pi * inertia[0, 0] / (inertia[1, 1] * w)


def spin_rate_change(omega_run: ArrayLike, omega_ref: ArrayLike, axis: int = 1) -> Array:
    """``omega_run[:, axis] - omega_ref[:, axis]`` (rad/s): the change of the body spin rate.

    The ARRS spin axis is body y (``axis=1``).  ``d_theta`` is, to first order, its time integral
    (the 3-1-2 kinematics give ``theta_dot = omega_y - psi_dot sin(phi)``).
    """
    a = np.atleast_2d(np.asarray(omega_run, dtype=float))
    b = np.atleast_2d(np.asarray(omega_ref, dtype=float))
    return a[:, axis] - b[:, axis]


def inertial_momentum(q: ArrayLike, omega: ArrayLike, inertia: ArrayLike) -> Array:
    """Angular momentum in the inertial frame, ``rotate(q, I @ omega)`` (N m s), shape (N, 3), by
    :func:`spacecraft_sim.quaternion.rotate_many` (the quaternions need not be normalised)."""
    w = np.atleast_2d(np.asarray(omega, dtype=float))
    inertia = np.asarray(inertia, dtype=float)
    inertia = np.diag(inertia) if inertia.shape == (3,) else inertia.reshape(3, 3)
    return quat.rotate_many(q, w @ inertia.T)


def momentum_precession(
    q: ArrayLike, omega: ArrayLike, inertia: ArrayLike, q_ref: ArrayLike, omega_ref: ArrayLike
) -> Array:
    """Angle (rad) between the inertial angular momentum of the run and of the reference, vs time.

    ``inertia`` is the body inertia tensor (3x3, or its diagonal), kg m^2, shared by both runs.
    Computed as ``atan2(|h x h_ref|, h . h_ref)`` (accurate for small angles).
    """
    h = inertial_momentum(q, omega, inertia)
    h_ref = inertial_momentum(q_ref, omega_ref, inertia)
    return np.arctan2(np.linalg.norm(np.cross(h, h_ref), axis=1), np.sum(h * h_ref, axis=1))


# --- Tables ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TableRow:
    """One time of a deviation table: per run name, the deviations in **arcsec**."""

    time_min: float
    d_theta: dict[str, float] = field(default_factory=dict)
    d_phi: dict[str, float] = field(default_factory=dict)
    d_psi: dict[str, float] = field(default_factory=dict)


def table(
    dev_by_name: Mapping[str, Deviations], times_min: Iterable[float] = PAPER_TIMES_MIN
) -> list[TableRow]:
    """Seed 000's Table 2 layout: each run's deviations at ``times_min`` (min), in arcsec.

    Sampling: **linear interpolation** between the two grid samples around each time (exactly the
    sample when the time lies on the grid, as 5-min marks do on the 0.1 s grid); NaN for a time
    outside a run.  Rows keep the order of ``times_min``, columns the order of ``dev_by_name``.
    """
    times = [float(m) for m in times_min]
    sampled = {n: d.at(np.array(times) * 60.0) for n, d in dev_by_name.items()}
    rows = []
    for i, m in enumerate(times):
        per = {a: {n: float(s[a][i] / ARCSEC) for n, s in sampled.items()} for a in ANGLES}
        rows.append(TableRow(m, per["d_theta"], per["d_phi"], per["d_psi"]))
    return rows


def _names(rows: Sequence[TableRow], names: Sequence[str] | None) -> list[str]:
    if names is not None:
        return list(names)
    return list(rows[0].d_theta) if rows else []


def _fmt(v: float, digits: int) -> str:
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:+.{digits}f}"


def to_markdown(
    rows: Sequence[TableRow],
    names: Sequence[str] | None = None,
    angles: Sequence[str] = ("d_theta", "d_phi"),
    digits: int = 2,
    paper: Mapping[str, Mapping[str, Sequence[float]]] | None = None,
    paper_times_min: Sequence[float] = PAPER_TIMES_MIN,
) -> str:
    """A Markdown table per angle (the paper's two blocks), arcsec.

    With ``paper`` (e.g. :data:`PAPER_TABLE2`), each column whose name the paper also has is
    followed by a ``name (paper)`` column at the matching time (blank where the paper has none).
    """
    cols = _names(rows, names)
    out = []
    for a in angles:
        header = ["t, min"]
        for n in cols:
            header.append(n)
            if paper is not None and n in paper.get(a, {}):
                header.append(f"{n} (paper)")
        lines = [
            f"**{a}, arcsec** (run minus untorqued reference)",
            "",
            "| " + " | ".join(header) + " |",
            "|" + "|".join("---:" for _ in header) + "|",
        ]
        for r in rows:
            cells = [f"{r.time_min:g}"]
            for n in cols:
                cells.append(_fmt(getattr(r, a).get(n, math.nan), digits))
                if paper is not None and n in paper.get(a, {}):
                    pv = math.nan
                    if r.time_min in paper_times_min:
                        pv = paper[a][n][list(paper_times_min).index(r.time_min)]
                    cells.append(_fmt(pv, 2))
            lines.append("| " + " | ".join(cells) + " |")
        out.append("\n".join(lines))
    return "\n\n".join(out) + "\n"


def to_csv(
    rows: Sequence[TableRow],
    path: str | Path | None = None,
    names: Sequence[str] | None = None,
    angles: Sequence[str] = ("d_theta", "d_phi", "d_psi"),
) -> str:
    """Wide CSV, one line per time: ``time_min, <name>_<angle>_arcsec, ...``; written to ``path``
    if given; the text is returned either way."""
    cols = _names(rows, names)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["time_min"] + [f"{n}_{a}_arcsec" for a in angles for n in cols])
    for r in rows:
        w.writerow([f"{r.time_min:g}"] + [repr(getattr(r, a).get(n, math.nan)) for a in angles for n in cols])
    text = buf.getvalue()
    if path is not None:
        Path(path).write_text(text)
    return text


# --- Additive property and prediction time -----------------------------------------------------


def additive_residual(total: Deviations, parts: Sequence[Deviations]) -> dict[str, float]:
    """``max over the run of |total - sum(parts)|`` per angle, arcsec (seed 000's Delta(Delta)).

    ``total`` is the run with all the torques of ``parts`` together; each part is a run with one of
    them alone, all against the same untorqued reference on the same grid.
    """
    if not parts:
        raise ValueError("parts must not be empty")
    acc = parts[0]
    for p in parts[1:]:
        acc = acc + p
    diff = total - acc
    return {a: float(np.max(np.abs(diff.angle(a))) / ARCSEC) for a in ANGLES}


def prediction_time(
    model: Deviations,
    truth: Deviations,
    tolerance_rad: float = 14.0 * ARCSEC,
    angles: Sequence[str] = ("d_theta", "d_phi"),
) -> float:
    """First grid time (s) at which ``|model - truth|`` exceeds ``tolerance_rad`` in any of
    ``angles`` (default theta or phi, as seed 000's prediction time); ``inf`` if never.

    ``model`` is the deviation a reduced torque model predicts (e.g. the sum of torques 1 and 2),
    ``truth`` the five-torque deviation, both against the same untorqued reference.
    """
    diff = model - truth
    exceed = np.zeros(diff.t.shape, dtype=bool)
    for a in angles:
        exceed |= np.abs(diff.angle(a)) > tolerance_rad
    if not exceed.any():
        return math.inf
    return float(diff.t[int(np.argmax(exceed))])


# --- The paper's tables, as printed (seed 000, OCR text) ---------------------------------------

PAPER_TABLE2: dict[str, dict[str, tuple[float, ...]]] = {
    "d_theta": {
        "residual_magnetic": (-5.9, -10.6, -15.0, -19.3, -23.1, -27.5, -32.4, -37.3, -42.6),
        "eddy_current": (-20.6, -98.7, -269.1, -566.8, -1000.6, -1536.4, -2144.5, -2792.8, -3473.9),
        "gravity_gradient": (+0.24, -0.97, +1.40, +1.50, +2.00, +1.20, +1.08, +1.17, +0.10),
        "aerodynamic": (-0.02, -0.06, -0.44, -0.69, -0.24, -0.56, -0.44, -0.31, +0.52),
        "solar": (+1.6, +6.4, +14.2, +24.4, +38.6, +55.1, +74.1, -97.9, +122.6),
        "total": (-24.2, -102.0, -268.8, -560.8, -983.3, -1508.1, -2101.8, -2730.7, -3394.4),
        "sum_1_5": (-24.7, -102.0, -268.9, -560.9, -983.3, -1508.2, -2102.2, -2730.7, -3393.3),
    },
    "d_phi": {
        # 40 min printed "+-4.3" (sign lost in the scan): stored as +4.3, see PAPER_SUSPECT.
        "residual_magnetic": (+2.8, +8.4, +14.2, +16.9, +16.2, +12.4, +7.8, +4.3, +0.6),
        "eddy_current": (-0.17, -0.04, +2.1, -5.6, +5.8, +4.7, -22.4, +28.1, -10.8),
        "gravity_gradient": (+7.0, +11.7, +13.0, +16.4, +13.6, +15.0, +22.2, +21.3, +33.0),
        "aerodynamic": (+0.25, +1.1, +2.6, +8.7, +10.5, +14.2, +19.9, +14.7, +18.4),
        "solar": (+8.0, +16.3, +24.3, +32.6, +40.8, +48.4, +57.4, +64.7, +73.5),
        "total": (+18.0, +37.0, -56.5, +68.9, +87.0, +95.2, +84.8, +133.3, +114.7),
        "sum_1_5": (+17.9, +37.5, +56.3, +69.0, +86.9, +95.1, +84.9, +133.1, +115.7),
    },
}
"""Seed 000, Table 2, arcsec at :data:`PAPER_TIMES_MIN`, as printed.  Columns 1-5 are the
single-torque runs (residual magnetic moment, eddy current, gravity gradient, aerodynamic
pressure, solar pressure) against the untorqued craft; "total" is the five-torque run and
"sum_1_5" the sum of columns 1-5.  Suspect entries are listed in :data:`PAPER_SUSPECT`."""

_NAN = math.nan
PAPER_TABLE3: dict[str, dict[str, tuple[float, ...]]] = {
    "d_theta": {
        "sum_1_2": (-26.5, -109.3, -284.1, -586.1, -1023.7, -1563.9, -2176.9, -2830.1, -3516.5),
        "sum_1_2_5": (-24.9, -102.9, -269.9, -561.7, -985.1, -1508.8, -2102.8, -2732.2, -3393.9),
        "total": (-24.2, -102.0, -268.8, -560.8, -987.3, -1508.1, -2101.8, -2730.7, -3394.4),
    },
    "d_phi": {
        # The scan stops after 20 min: 25-45 min are NaN.  5 min "+-10.6" and 20 min "43.6"
        # (no sign) in sum_1_2_5 are stored as positive, see PAPER_SUSPECT.
        "sum_1_2": (+2.6, +8.4, +16.3, +11.3, _NAN, _NAN, _NAN, _NAN, _NAN),
        "sum_1_2_5": (+10.6, +24.7, +40.7, +43.6, _NAN, _NAN, _NAN, _NAN, _NAN),
        "total": (+18.0, +37.0, +56.5, +68.9, _NAN, _NAN, _NAN, _NAN, _NAN),
    },
}
"""Seed 000, Table 3, arcsec at :data:`PAPER_TIMES_MIN`: sums of the single-torque deviations of
Table 2 (1 + 2 = magnetic; 1 + 2 + 5 = magnetic + solar) and the five-torque "total"."""

PAPER_SUSPECT: dict[tuple[str, str, str, int], str] = {
    ("table2", "d_theta", "solar", 40): (
        "printed -97.9; the trend (+74.1 at 35, +122.6 at 45), the sum_1_5 column (-2730.7 needs "
        "+97.9: the printed parts sum to -2927.1) and Table 3 sum_1_2_5 (-2732.2 = -2830.1 + 97.9) "
        "all say +97.9"
    ),
    ("table2", "d_theta", "gravity_gradient", 10): (
        "printed -0.97 amid positive values; the parts then sum to -103.9 against the printed "
        "sum_1_5 -102.0, which +0.97 matches (-102.0): probably +0.97 (a dropped sign)"
    ),
    ("table2", "d_phi", "residual_magnetic", 40): (
        "printed '+-4.3' (sign lost); +4.3 makes the parts sum to the printed sum_1_5 +133.1 exactly"
    ),
    ("table2", "d_phi", "total", 15): (
        "printed -56.5; Table 3 prints the same total as +56.5 and sum_1_5 is +56.3: +56.5"
    ),
    ("table2", "d_phi", "sum_1_5", 45): (
        "printed +115.7; the printed parts sum to +114.7 (= the printed total); the paper's "
        "'at worst 1.0 arcsec' Delta(Delta phi) is this row, so it may be as printed"
    ),
    ("table3", "d_theta", "total", 25): (
        "printed -987.3; the same total in Table 2 is -983.3 (and sum_1_5 -983.3)"
    ),
    ("table3", "d_phi", "sum_1_2_5", 5): (
        "printed '+-10.6' (sign lost); Table 2 parts give +2.8 - 0.17 + 8.0 = +10.6"
    ),
    ("table3", "d_phi", "sum_1_2_5", 20): (
        "printed '43.6' without a sign; Table 2 parts give 16.9 - 5.6 + 32.6 = +43.9"
    ),
    ("table3", "d_phi", "*", 25): "the d_phi block of Table 3 ends after 20 min in the scan (NaN)",
}
"""OCR and print oddities of :data:`PAPER_TABLE2` / :data:`PAPER_TABLE3`, keyed by
``(table, angle, column, minute)``.  The tables keep the printed value (or, where the scan lost a
sign, the magnitude as positive); this dict says why each is suspect and what the row sums imply.
Row sums of the other rows agree with the printed "sum_1_5" within rounding (<= 0.5 arcsec)."""
