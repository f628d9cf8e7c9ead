"""Closed-loop figures of merit from a recorded run: pointing error, spin error, settling time
and dipole energy (seed 002, second paper: spin axis to the orbit normal, spin speed held)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import quaternion as quat
from .bags import RecordedRun

SPIN_AXIS = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class ControlSummary:
    settling_time: float  # s: from then on the angle < 1 deg and |spin error| < 1 % (inf if never)
    energy_sq: float  # int |m|^2 dt until settling (or the end), A^2 m^4 s
    energy_abs: float  # int |m| dt until settling (or the end), A m^2 s
    final_angle_deg: float
    final_spin_error: float  # relative


def pointing_angle(run: RecordedRun) -> np.ndarray:
    """Angle (rad) between the body spin axis (+y) and the orbit normal, per sample."""
    if run.r is None or run.v is None:
        raise ValueError(f"{run.path}: no /env/orbit in the bag")
    n = np.cross(run.r, run.v)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    s = np.array([quat.rotate(q, SPIN_AXIS) for q in run.q])
    return np.arccos(np.clip(np.einsum("ij,ij->i", s, n), -1.0, 1.0))


def summarize(run: RecordedRun, nominal_spin_rate: float, angle_tol: float = math.radians(1.0),
              spin_tol: float = 0.01) -> ControlSummary:
    angle = pointing_angle(run)
    spin_err = run.omega[:, 1] / nominal_spin_rate - 1.0
    ok = (angle < angle_tol) & (np.abs(spin_err) < spin_tol)
    t = run.t
    if ok[-1]:
        bad = np.nonzero(~ok)[0]
        settle = float(t[0] if bad.size == 0 else t[bad[-1] + 1])
    else:
        settle = math.inf
    m = run.dipole if run.dipole is not None else np.zeros((len(t), 3))
    dt = np.diff(t, append=t[-1])
    until = t < (settle if math.isfinite(settle) else np.inf)
    mag = np.linalg.norm(np.nan_to_num(m), axis=1)
    return ControlSummary(settle, float(np.sum(mag[until] ** 2 * dt[until])), float(np.sum(mag[until] * dt[until])),
                          float(np.degrees(angle[-1])), float(spin_err[-1]))
