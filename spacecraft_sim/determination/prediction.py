"""Prediction-time study (seed 000, "Attitude Prediction Time" and Table 3).

Seed 000 defines the prediction time as "the time elapsed when the vehicle model attitude
propagation for different combinations of torque differs from the five-torque attitude propagation
by 14-arc sec", in the 3-1-2 angles theta (spin phase) and phi, and states: less than 5 min for phi
with torques 1+2 (residual magnetic + eddy current), at least 10 min with 1+2+5 (adding solar
pressure), "about 10 min using only the magnetic and solar pressure torques" (conclusions).

:func:`prediction_study` propagates the vehicle model of each torque subset, without updates, from
one starting state and compares it with the five-torque truth on the grid:

* ``start="truth"`` -- from the truth state (the paper's definition: model against truth from the
  same initial state);
* ``start=`` an :class:`~spacecraft_sim.determination.ekf.Estimate` -- from an EKF update, so the
  estimation error at the update is part of the prediction error.

Two measures: the paper's (first time ``|d theta|`` or ``|d phi|`` exceeds the tolerance, 3-1-2
angles of :mod:`spacecraft_sim.analysis.deviations`) and the total rotation angle between
predicted and true attitude (which also counts ``psi`` and the cross-spin axes).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..analysis.deviations import deviations
from ..scenario import Scenario
from ..scenario_estimator import SUBSETS
from ..simulate import Trajectory
from .model import VehicleModel

Array = NDArray[np.float64]
ARCSEC = math.pi / (180.0 * 3600.0)
TOLERANCE = 14.0 * ARCSEC

STUDY_SUBSETS: dict[str, tuple[tuple[str, ...], str | None]] = {
    **{name: (srcs, None) for name, srcs in SUBSETS.items()},
    "all five, 3-coefficient eddy": (SUBSETS["all five"], "three_coefficient"),
}
"""Subset name -> (sources, eddy model override) studied by default."""


@dataclass(frozen=True)
class PredictionRow:
    subset: str
    paper_time: float  # s: first |d theta| or |d phi| > tolerance (inf: not within the horizon)
    angle_time: float  # s: first total rotation angle > tolerance
    error_at_5min: float  # rad, total angle
    error_at_10min: float  # rad
    t: Array  # s since the start
    d_theta: Array  # rad
    d_phi: Array  # rad
    angle: Array  # rad


def _first_exceed(t: Array, *series: Array, tol: float) -> float:
    bad = np.zeros(t.shape, dtype=bool)
    for s in series:
        bad |= np.abs(s) > tol
    return float(t[int(np.argmax(bad))]) if bad.any() else math.inf


def _angle(q_a: Array, q_b: Array) -> Array:
    dots = np.abs(np.sum(q_a * q_b, axis=1))
    return 2.0 * np.arccos(np.clip(dots, -1.0, 1.0))


def prediction_study(scenario: Scenario, truth: Trajectory, i_start: int, horizon: float,
                     start: object = "truth", subsets: Mapping[str, tuple[tuple[str, ...], str | None]] | None = None,
                     tolerance: float = TOLERANCE, every: int = 10) -> list[PredictionRow]:
    """Prediction error of each subset's model over ``horizon`` s from grid index ``i_start``.

    ``start``: ``"truth"`` or an Estimate (its ``q``, ``omega``, ``parameters`` at the grid time of
    ``i_start``).  The comparison grid takes every ``every``-th integration step.
    """
    subsets = STUDY_SUBSETS if subsets is None else subsets
    h = truth.t[1] - truth.t[0]
    i_end = min(len(truth.t) - 1, i_start + round(horizon / h))
    if start == "truth":
        x0 = np.concatenate((truth.q[i_start], truth.omega[i_start]))
        params = None
    else:
        x0 = np.concatenate((start.q, start.omega))  # type: ignore[attr-defined]
        params = start.parameters  # type: ignore[attr-defined]
    sel = np.arange(i_start, i_end + 1, every)
    t = truth.t[sel] - truth.t[i_start]
    q_true = truth.q[sel]
    rows = []
    for name, (sources, eddy) in subsets.items():
        model = VehicleModel(scenario, sources, eddy_model=eddy)
        p = None if params is None or model.n_p != len(params) else params
        xs = model.trajectory(x0, i_start, i_end, p)[sel - i_start]
        dev = deviations(t, xs[:, :4], q_true)
        ang = _angle(xs[:, :4], q_true)
        at = np.interp([300.0, 600.0], t, ang, right=np.nan)
        rows.append(PredictionRow(name, _first_exceed(t, dev.d_theta, dev.d_phi, tol=tolerance),
                                  _first_exceed(t, ang, tol=tolerance), float(at[0]), float(at[1]),
                                  t, dev.d_theta, dev.d_phi, ang))
    return rows


def paper_prediction_times(tolerance_arcsec: float = 14.0) -> dict[str, float]:
    """The prediction times (s) seed 000's own Table 3 gives: the first tabulated time (5-min grid)
    at which ``|total - sum|`` exceeds the tolerance in d theta or d phi, for ``sum_1_2`` and
    ``sum_1_2_5`` (``inf`` if never within the printed rows; NaN rows, where the scan stops, are
    skipped)."""
    from ..analysis.deviations import PAPER_TABLE3, PAPER_TIMES_MIN

    out = {}
    for name, key in (("1+2", "sum_1_2"), ("1+2+5", "sum_1_2_5")):
        first = math.inf
        for k, t_min in enumerate(PAPER_TIMES_MIN):
            diffs = [PAPER_TABLE3[a]["total"][k] - PAPER_TABLE3[a][key][k] for a in ("d_theta", "d_phi")]
            if any(abs(d) > tolerance_arcsec for d in diffs if not math.isnan(d)):
                first = 60.0 * t_min
                break
        out[name] = first
    return out


def _minutes(s: float) -> str:
    return "> horizon" if math.isinf(s) else f"{s / 60.0:.1f}"


def to_markdown(rows: Sequence[PredictionRow], title: str = "") -> str:
    """The table: prediction time (min) by the paper's measure and by the total angle, and the
    total error after 5 and 10 min (arcsec)."""
    out = [f"**{title}**", ""] if title else []
    out += ["| model torques | prediction time, theta/phi (min) | prediction time, total angle (min) "
            "| error at 5 min (arcsec) | error at 10 min (arcsec) |", "|---|---:|---:|---:|---:|"]
    for r in rows:
        out.append(f"| {r.subset} | {_minutes(r.paper_time)} | {_minutes(r.angle_time)} "
                   f"| {r.error_at_5min / ARCSEC:.1f} | {r.error_at_10min / ARCSEC:.1f} |")
    return "\n".join(out)


def figure(rows: Sequence[PredictionRow], tolerance: float = TOLERANCE, path: str | None = None):  # type: ignore[no-untyped-def]
    """Matplotlib figure: |d theta|, |d phi| and the total angle of each subset's prediction
    against time, with the tolerance line; saved to ``path`` if given."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(7.5, 8.5), sharex=True)
    for r in rows:
        for ax, s in zip(axes, (r.d_theta, r.d_phi, r.angle), strict=True):
            ax.plot(r.t / 60.0, np.abs(s) / ARCSEC, label=r.subset)
    for ax, lab in zip(axes, ("|d theta| (arcsec)", "|d phi| (arcsec)", "total angle (arcsec)"), strict=True):
        ax.axhline(tolerance / ARCSEC, color="k", ls="--", lw=0.8)
        ax.set_ylabel(lab)
        ax.set_yscale("log")
        ax.set_ylim(1e-2, 1e4)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time since the update (min)")
    fig.suptitle("Prediction error of each torque model against the five-torque truth")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


__all__ = ["PredictionRow", "STUDY_SUBSETS", "TOLERANCE", "figure", "paper_prediction_times", "prediction_study",
           "to_markdown"]
