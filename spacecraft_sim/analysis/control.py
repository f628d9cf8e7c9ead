"""Closed-loop figures of merit from a recorded run: pointing error, spin error, settling time
and dipole energy (seed 002, second paper: spin axis to the orbit normal, spin speed held)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .. import quaternion as quat
from .bags import RecordedRun

SPIN_AXIS = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class ControlSummary:
    settling_time: float  # s: from then on the angle < 1 deg and |spin error| < 1 % (inf if never)
    energy_sq: float  # int |m|^2 dt until settling (or the end), A^2 m^4 s (:func:`dipole_energy`)
    energy_abs: float  # int |m| dt until settling (or the end), A m^2 s
    final_angle_deg: float
    final_spin_error: float  # relative


def settling_time(t: ArrayLike, ok: ArrayLike) -> float:
    """The settling time of a run sampled at ``t`` (s): the first sample time from which ``ok`` (the
    error within its tolerances, per sample) holds at every sample to the end; ``t[0]`` if it holds
    throughout, ``inf`` if it fails at the last sample (the run ends unsettled)."""
    t = np.asarray(t, dtype=float)
    ok = np.asarray(ok, dtype=bool)
    if not ok[-1]:
        return math.inf
    bad = np.nonzero(~ok)[0]
    return float(t[0] if bad.size == 0 else t[bad[-1] + 1])


def dipole_energy(t: ArrayLike, dipole: ArrayLike, until: float = math.inf, run_end: float | None = None,
                  squared: bool = True) -> float:
    """``int |m|^2 dt`` (A^2 m^4 s; ``squared=False``: ``int |m| dt``, A m^2 s) of a dipole held from
    each sample ``t_k`` to the next, over the samples before ``until`` (s; a settling time: then the
    integral over ``[t_0, until)``).

    Edge handling: sample ``k`` counts with ``t_{k+1} - t_k``, and the last sample with
    ``run_end - t[-1]``.  The default ``run_end = t[-1]`` is a record that ends with the run (a bag,
    or :func:`spacecraft_sim.simulate.simulate`: the command stamped at the end never acts, so it
    counts zero); a loop that holds its last sample one more step before it stops (the closed-loop
    harness) passes that step's end.  Before a settling time the two agree: the edge only matters
    for a run that never settles.  NaN dipole components (no command yet) count as zero.
    """
    t = np.asarray(t, dtype=float)
    end = t[-1] if run_end is None else run_end
    dt = np.diff(t, append=end)
    mag = np.linalg.norm(np.nan_to_num(np.asarray(dipole, dtype=float)), axis=1)
    sel = t < until
    return float(np.sum((mag**2 if squared else mag)[sel] * dt[sel]))


def pointing_angle(run: RecordedRun) -> np.ndarray:
    """Angle (rad) between the body spin axis (+y) and the orbit normal, per sample."""
    if run.r is None or run.v is None:
        raise ValueError(f"{run.path}: no /env/orbit in the bag")
    n = np.cross(run.r, run.v)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    s = quat.rotate_many(run.q, SPIN_AXIS)
    return np.arccos(np.clip(np.einsum("ij,ij->i", s, n), -1.0, 1.0))


def summarize(run: RecordedRun, nominal_spin_rate: float, angle_tol: float = math.radians(1.0),
              spin_tol: float = 0.01) -> ControlSummary:
    angle = pointing_angle(run)
    spin_err = run.omega[:, 1] / nominal_spin_rate - 1.0
    ok = (angle < angle_tol) & (np.abs(spin_err) < spin_tol)
    t = run.t
    settle = settling_time(t, ok)
    m = run.dipole if run.dipole is not None else np.zeros((len(t), 3))
    return ControlSummary(settle, dipole_energy(t, m, settle), dipole_energy(t, m, settle, squared=False),
                          float(np.degrees(angle[-1])), float(spin_err[-1]))
