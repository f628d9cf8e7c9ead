"""Magnetic torquers (coils or torque rods): dipole saturation and the torque ``T = m x B``.

Pure functions of their arguments; no state.  The actuator's **latency** is a number of control
steps and is the caller's business (a FIFO of commands, see
:class:`spacecraft_sim.control.closed_loop` and :func:`command_queue`).  The convention, used by the
closed-loop harness, the plain loop and the ROS controller/actuator nodes:

    a dipole command computed from measurements stamped ``t_k`` is applied, held constant in the
    body frame, over ``[t_{k+1+latency}, t_{k+2+latency})`` (control steps ``t_k = k dt``).

With ``latency_steps = 0`` a command computed at ``t_k`` acts over the next interval
``[t_{k+1}, t_{k+2})``: one step of computation delay is always present (the measurement at
``t_k`` cannot affect the torque over ``[t_k, t_{k+1})``, which is already committed).

Saturation (:meth:`MagneticActuator.saturate`): ``max_dipole`` is either a per-axis limit (a scalar
or a (3,) array, A m^2, the usual three orthogonal coils) or, with ``norm_limit=True``, a limit on
``|m|``.  ``mode="scale"`` (default) shrinks the whole vector by one factor so that every axis is
within its limit -- the dipole keeps its direction, so the torque keeps its direction;
``mode="clip"`` clips each axis separately.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .residual_magnetic import residual_magnetic_torque

Array = NDArray[np.float64]

__all__ = ["MagneticActuator", "command_queue", "magnetic_torque"]


magnetic_torque = residual_magnetic_torque
"""``T = m x B`` (N m) of a dipole ``m`` (A m^2) in the field ``B`` (T), both body frame: the one
formula, :func:`spacecraft_sim.torques.residual_magnetic.residual_magnetic_torque`, under the
actuator's name."""


@dataclass(frozen=True)
class MagneticActuator:
    """Three-axis magnetic torquer.

    ``max_dipole``: per-axis limit (scalar or (3,), A m^2) or the norm limit if ``norm_limit``.
    ``latency_steps``: whole control steps between a command's measurement stamp and the start of
    its application beyond the one-step computation delay (module doc); carried here so that a
    scenario has one place for it, applied by the caller.
    """

    max_dipole: float | ArrayLike
    latency_steps: int = 0
    norm_limit: bool = False
    mode: str = "scale"
    _limit: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lim = np.broadcast_to(np.asarray(self.max_dipole, dtype=float), (3,)).copy()
        if np.any(~np.isfinite(lim)) or np.any(lim <= 0.0):
            raise ValueError(f"max_dipole must be finite and > 0, got {self.max_dipole}")
        if self.norm_limit and np.ndim(self.max_dipole) != 0:
            raise ValueError("norm_limit needs a scalar max_dipole")
        if int(self.latency_steps) != self.latency_steps or self.latency_steps < 0:
            raise ValueError("latency_steps must be a non-negative integer")
        if self.mode not in ("scale", "clip"):
            raise ValueError("mode must be 'scale' or 'clip'")
        object.__setattr__(self, "_limit", lim)

    @property
    def limit(self) -> Array:
        """Per-axis limit (A m^2), (3,)."""
        return self._limit.copy()

    def saturate(self, m_cmd: ArrayLike) -> Array:
        """The dipole the coils can produce for the command ``m_cmd`` (body, A m^2)."""
        m = np.asarray(m_cmd, dtype=float)
        if m.shape != (3,) or not np.all(np.isfinite(m)):
            raise ValueError(f"m_cmd must be a finite (3,) vector, got {m_cmd!r}")
        if self.norm_limit:
            n = float(np.linalg.norm(m))
            lim = float(self._limit[0])
            return m * (lim / n) if n > lim else m.copy()
        if self.mode == "clip":
            return np.clip(m, -self._limit, self._limit)
        ratio = float(np.max(np.abs(m) / self._limit))
        return m / ratio if ratio > 1.0 else m.copy()

    def torque(self, m_applied: ArrayLike, b_body: ArrayLike) -> Array:
        """``T = m x B`` (N m, body) of the applied dipole in the body-frame field (T)."""
        return magnetic_torque(m_applied, b_body)


def command_queue(latency_steps: int) -> deque:
    """FIFO that realises the latency convention.

    Pre-filled with ``latency_steps + 1`` zero dipoles.  At control step ``k``: append the command
    computed from the measurements stamped ``t_k``, then ``popleft()`` the dipole to hold over
    ``[t_k, t_{k+1})`` -- the command of step ``k - 1 - latency_steps``.
    """
    if int(latency_steps) != latency_steps or latency_steps < 0:
        raise ValueError("latency_steps must be a non-negative integer")
    return deque(np.zeros(3) for _ in range(int(latency_steps) + 1))
