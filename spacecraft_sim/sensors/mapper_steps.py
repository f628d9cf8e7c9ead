"""The mappers' transits along a trajectory sampled at every integration step (issue 12).

A slit mapper finds transits between two successive attitude samples by slerp (exact for a
constant-rate rotation about a fixed axis, :mod:`.transit`).  Over one 0.1 s integration step of
the ARRS spinner the attitude turns by 0.03 rad and slerp errs by ``~ h^2 |d(omega_eci)/dt| / 8``
(0.3 arcsec with its 0.61 deg cone); over a 60 s exchange window it would follow the shorter arc
of three spin turns and give wrong transits.  So with the windowed exchange the mapper nodes, the
plain loop (:mod:`spacecraft_sim.simulate`) and the determination library read every step of the
converged window (``/plant/trajectory``, ``msgs_doc/topics/windows.md``): :func:`mapper_steps`
calls the sensor model's own ``measure`` on every interval ``[t_i, t_{i+1})`` with the environment
of the interval's end -- but only on the intervals where a direction can cross a slit plane.

The screen (:func:`crossing_intervals`) evaluates ``g = n_k . C(q_i)^T u`` and the along-slit
angle at the samples for every direction and slit, vectorised over the window, and keeps the
intervals with a sign change of ``g`` (or ``|g| < 1e-9``) at their ends for a direction near the
slit's field (along-slit angle within the half length plus twice the interval's turn), and every
interval that turns by more than half the model's root-finding piece.  An interval it drops has, for
every direction and slit, the same nonzero sign of ``g`` at both ends or a crossing far outside the
field, where ``measure`` reports nothing and draws no random number; so the transits, and the random
streams, equal those of ``measure`` called on every interval (tested), at a fraction of the cost
(10 simulated minutes of ARRS: 0.3 s instead of 5 s).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import quaternion as quat
from ..constants import AU
from .star_mapper import StarMapper
from .sun_sensor import SunMapper

Array = NDArray[np.float64]

SCREEN = 1e-9
"""|g| below which an interval end counts as on the slit plane (a rounding margin: slerp's end
points differ from the samples by ~1e-16)."""

SUN_MAGNITUDE = -26.74
"""V magnitude reported for the Sun (the mapper rows' ``magnitude``)."""


def crossing_intervals(q: Array, directions: Array, slits: tuple, max_angle: float,
                       per_interval: bool = False) -> NDArray[np.int64]:
    """Indices ``i`` of the intervals ``[q_i, q_{i+1}]`` of ``q`` (n + 1, 4) in which one of the eci
    ``directions`` may cross one of ``slits`` inside its field (module doc).

    ``directions`` is (N, 3), or with ``per_interval`` (n, 3): one direction per interval.  An
    interval is kept when ``g`` changes sign (or is within ``SCREEN`` of 0) at its ends for a
    direction whose along-slit angle at either end is within the half length plus twice the
    interval's turn (the direction moves by at most the turn over the interval)."""
    n = len(q) - 1
    if n < 1:
        return np.zeros(0, dtype=np.int64)
    dots = np.abs(np.einsum("ij,ij->i", q[:-1], q[1:]))
    turn = 2.0 * np.arccos(np.minimum(1.0, dots))  # (n,)
    if per_interval:
        ub0 = quat.rotate_inverse_many(q[:-1], directions)[:, None, :]
        ub1 = quat.rotate_inverse_many(q[1:], directions)[:, None, :]
    else:
        ub = quat.rotate_inverse_many(q[:, None, :], directions[None, :, :])  # (n + 1, N, 3)
        ub0, ub1 = ub[:-1], ub[1:]
    flagged = turn > 0.5 * max_angle  # measure() splits such an interval: leave it to measure()
    for slit in slits:
        g0, g1 = ub0 @ slit.normal, ub1 @ slit.normal
        cross = (g0 * g1 <= 0.0) | (np.abs(g0) < SCREEN) | (np.abs(g1) < SCREEN)
        a0 = np.abs(np.arctan2(ub0 @ slit.along, ub0 @ slit.boresight))
        a1 = np.abs(np.arctan2(ub1 @ slit.along, ub1 @ slit.boresight))
        near = np.minimum(a0, a1) <= slit.half_length + 2.0 * turn[:, None] + 1e-3
        flagged |= (cross & near).any(axis=1)
    return np.flatnonzero(flagged)


def mapper_steps(sensor: StarMapper | SunMapper, t: Array, q: Array, r: Array,
                 sun_direction: Array) -> list[tuple[float, int, int, float]]:
    """Transits of ``sensor`` in ``[t_0, t_n)`` along the samples ``t`` (n + 1,), ``q`` (n + 1, 4),
    with the orbit position ``r`` (n + 1, 3, m, eci) and the Sun's unit direction from the Earth
    (n + 1, 3): rows ``(time s, slit id, star id (0 for the Sun), magnitude)``, in the order
    ``measure`` reports them interval by interval, then sorted by reported time (stable)."""
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    sun_pos = np.asarray(r) + AU * np.asarray(sun_direction)
    rows: list[tuple[float, int, int, float]] = []
    if isinstance(sensor, StarMapper):
        for i in crossing_intervals(q, sensor.catalogue.unit_vectors, sensor.actual_slits,
                                    sensor.max_substep_angle):
            for h in sensor.measure(t[i], q[i], t[i + 1], q[i + 1], sun_pos[i + 1], r[i + 1]):
                rows.append((float(h.time), int(h.slit_id), int(h.star_id), float(h.magnitude)))
    else:
        line = sun_pos[1:] - r[1:]
        line = line / np.linalg.norm(line, axis=1)[:, None]
        for i in crossing_intervals(q, line, sensor.actual_slits, sensor.max_substep_angle, per_interval=True):
            for h in sensor.measure(t[i], q[i], t[i + 1], q[i + 1], sun_pos[i + 1], r[i + 1]):
                rows.append((float(h.time), int(h.slit_id), 0, SUN_MAGNITUDE))
    rows.sort(key=lambda row: row[0])
    return rows


def window_transits(read_steps: Any, t0_ns: int, h_ns: int, states: Array, env_rows_: Any) -> list[tuple]:
    """:func:`mapper_steps` over one converged window as the node and the plain loop see it:
    ``states`` the window's ``M + 1`` grid states (``/plant/trajectory`` rows), ``env_rows_`` its
    ``/env/stages`` table (``2 M + 1`` half-step rows; the grid point ``i`` is row ``2 i``)."""
    from ..window import ENV_FIELDS

    m = len(states) - 1
    t = (t0_ns + h_ns * np.arange(m + 1)) * 1e-9
    rows = np.asarray(env_rows_)[0:2 * m + 1:2]
    c_r, c_s = ENV_FIELDS["r"], ENV_FIELDS["sun_direction"]
    return read_steps(t, states[:, :4], rows[:, c_r:c_r + 3], rows[:, c_s:c_s + 3])
