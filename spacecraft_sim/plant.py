"""The plant: the one copy of the step from one exchange time to the next.

The plant node (``spacecraft_sim_nodes.plant``), the plain loop (:func:`spacecraft_sim.simulate.simulate`)
and the closed-loop harness (:func:`spacecraft_sim.control.closed_loop.run_closed_loop`) all step
the rigid body with :class:`Plant`, so they cannot disagree on the physics of a step.

Per exchange interval ``[t_k, t_{k+1})`` the plant integrates ``substeps`` RK4 steps with two kinds
of torque:

- **Exchanged torques** (every torque node's ``/torque/<source>``): evaluated once at ``t_k`` from
  the state and environment of ``t_k``, summed in the order of the source names, and held across the
  interval by the scenario's ``plant.torque_hold`` (:func:`spacecraft_sim.dynamics.torque_hold`).
- **Held-input torques**, exact and cheap given a held input, formed inside the integrator at each
  RK4 stage: the magnetic actuator's applied dipole ``m`` (body axes, A m^2) is held over the
  interval, as ``msgs_doc/topics/control_dipole.md`` promises, and the torque is
  ``m x B_body(s)`` with the stage's own attitude.  The field is carried in eci and extrapolated
  linearly from the two last exchange times (``B(t_k) + (B(t_k) - B(t_{k-1})) s / dt``; held at
  ``k = 0``), second order like the default torque hold and using only values already known (the
  lock-step never waits on the future).

Sampling one torque ``m x B`` per interval and extrapolating it, as the graph did before, mixes two
commands across each command change and misses the spin-phase dependence within the interval
(about 9 % of the spin change at 9 rpm with a 0.5 s step).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import quaternion as quat
from .dynamics import HOLDS, RigidBody, TorqueFn, torque_hold
from .torques.magnetic_actuator import magnetic_torque

Array = NDArray[np.float64]

NONFINITE = ("the attitude state stopped being finite at t = {t:.3f} s: the integration step is too long "
             "for the body's rates, or a torque too large for its inertia (shorten integration_step)")
"""The error of a step whose result is not finite (the plant stops: a NaN never recovers)."""

HELD_INPUT_SOURCES = ("magnetic_actuator",)
"""Torque sources the plant forms itself at every RK4 stage from a held input (their nodes publish
the held input, and their torque at ``t_k`` for the record)."""


def exchanged_sources(sources: Iterable[str]) -> list[str]:
    """The sources whose torques the plant sums and holds, in summation order."""
    return sorted(s for s in sources if s and s not in HELD_INPUT_SOURCES)


def sum_torques(torques: Mapping[str, ArrayLike], order: Iterable[str]) -> Array:
    """Sum in a fixed order (floating-point addition is not associative: every caller sums alike)."""
    total = np.zeros(3)
    for name in order:
        total = total + np.asarray(torques[name], dtype=float)
    return total


@dataclass
class HeldDipole:
    """The magnetic actuator's input over one interval: the applied dipole (body, A m^2) and the
    field (eci, T) at the interval's start."""

    dipole: Array
    b_eci: Array


class Plant:
    """Rigid body stepped over exchange intervals of ``step_ns`` with ``substeps`` RK4 steps each.

    ``x`` is ``[q_w, q_x, q_y, q_z, w_x, w_y, w_z]`` (attitude body -> eci, body rate rad/s) at
    ``t_ns = k * step_ns``.
    """

    def __init__(self, inertia: ArrayLike, q0: ArrayLike, omega0: ArrayLike, step_ns: int, substeps: int = 1,
                 hold: str = "linear") -> None:
        if hold not in HOLDS:
            raise ValueError(f"torque hold must be one of {HOLDS}, got {hold!r}")
        if int(step_ns) <= 0 or int(substeps) < 1:
            raise ValueError("step_ns must be > 0 and substeps >= 1")
        self.body = RigidBody(np.asarray(inertia, dtype=float).reshape(3, 3))
        self.x = np.concatenate((quat.normalize(q0), np.asarray(omega0, dtype=float)))
        self.step_ns = int(step_ns)
        self.substeps = int(substeps)
        self.hold = hold
        self.k = 0
        self._previous_torque: tuple[Array, Array] | None = None
        self._previous_field: Array | None = None

    @property
    def t_ns(self) -> int:
        return self.k * self.step_ns

    @property
    def q(self) -> Array:
        return self.x[:4]

    @property
    def omega(self) -> Array:
        return self.x[4:]

    def _field(self, b_now: Array, dt: float):  # type: ignore[no-untyped-def]
        prev = self._previous_field
        if prev is None:
            return lambda _s: b_now
        slope = (b_now - prev) / dt
        return lambda s: b_now + slope * s

    def advance(self, exchanged: ArrayLike, held: HeldDipole | None = None) -> Array:
        """Step from ``t_k`` to ``t_{k+1}``.

        ``exchanged``: the sum (body, N m) of the exchanged torques at ``t_k``
        (:func:`sum_torques`); ``held``: the magnetic actuator's held input, if it flies.
        Returns the new state.
        """
        dt = self.step_ns * 1e-9
        current = (np.asarray(exchanged, dtype=float), self.x[:4].copy())
        fn: TorqueFn = torque_hold(self.hold, self._previous_torque, current, dt)
        self._previous_torque = current
        if held is not None:
            m = np.asarray(held.dipole, dtype=float)
            b_now = np.asarray(held.b_eci, dtype=float)
            field = self._field(b_now, dt)
            base = fn

            def fn(s: float, q: Array) -> Array:
                return base(s, q) + magnetic_torque(m, quat.rotate_inverse(q, field(s)))

            self._previous_field = b_now
        x = self.body.propagate(self.x, dt, self.substeps, fn)
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(NONFINITE.format(t=self.t_ns * 1e-9))
        self.x = x
        self.k += 1
        return self.x
