"""The Agena report (seed 002, first paper): libration amplitudes before and after the magnetic
compensation, the small-angle eigenvalues, the run's wall time, and the plots of Figs. 3-4.

ROS-free: bags are read with rosbags (:func:`spacecraft_sim.analysis.bags.read_topics`); the same
functions take the plain loop's :class:`~spacecraft_sim.agena.simulate.AgenaRun`.  Orbits are
counted from the start of the controller's data orbit (``controller.data_start``, the paper's
"orbit 1"); the measures are over orbits 3 to 30 (:func:`~spacecraft_sim.agena.closed_loop.libration_measures`),
or to the last whole orbit of a shorter run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..agena.closed_loop import libration_measures
from ..agena.plant import AgenaPlant
from ..contract import DIPOLE_COMMAND, GIMBALS, ORBIT_ATTITUDE, WALL_CLOCK

Array = NDArray[np.float64]
ANGLES_TOPICS = (ORBIT_ATTITUDE, GIMBALS, DIPOLE_COMMAND, WALL_CLOCK)


@dataclass
class AgenaHistory:
    """What the report reads of one run: times (s), states ``[q body->orbit, omega, sigma]``, the
    commanded dipole, the wall clock at each step (s, NaN when unknown) and the scenario."""

    t: Array
    x: Array
    dipole: Array
    wall: Array
    scenario: Any

    def angles(self) -> Array:
        return np.column_stack([AgenaPlant.angles(self.x), self.x[:, 7:]])

    @property
    def data_start(self) -> float:
        """s: the start of the data orbit (orbit 1 of the measures)."""
        return self.scenario.controller.data_start * self.scenario.period

    @property
    def wall_time(self) -> float:
        return float(self.wall[-1] - self.wall[0]) if np.all(np.isfinite(self.wall[[0, -1]])) else math.nan


def read_agena_bag(path: str | Path) -> AgenaHistory:
    """``/plant/orbit_attitude``, ``/plant/gimbals``, ``/control/dipole`` and ``/plant/wall_clock`` of
    a recorded Agena run, on their common stamps, with the bag's scenario."""
    from ..scenario import loads
    from .bags import read_topics

    msgs, text = read_topics(path, ANGLES_TOPICS)
    s = loads(text)
    if getattr(s, "kind", "") != "agena":
        raise ValueError(f"{path}: not an Agena run (kind: agena)")
    by = {topic: {ts: m for ts, m in rows} for topic, rows in msgs.items()}
    stamps = sorted(set.intersection(*(set(v) for v in by.values())))
    if len(stamps) < 2:
        raise ValueError(f"{path}: fewer than two complete steps in the bag")
    rows = []
    for ts in stamps:
        a, g = by[ORBIT_ATTITUDE][ts], by[GIMBALS][ts]
        o, w = a.pose.pose.orientation, a.twist.twist.angular
        rows.append([o.w, o.x, o.y, o.z, w.x, w.y, w.z, *g.position])
    dip = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in (by[DIPOLE_COMMAND][ts] for ts in stamps)])
    wall = np.array([m.time_ref.sec + 1e-9 * m.time_ref.nanosec for m in (by[WALL_CLOCK][ts] for ts in stamps)])
    return AgenaHistory(np.array(stamps, dtype=float) * 1e-9, np.array(rows), dip, wall, s)


def history_of_run(run: Any, scenario: Any) -> AgenaHistory:
    """The plain loop's :class:`~spacecraft_sim.agena.simulate.AgenaRun` as a history (no wall clock per step)."""
    wall = np.full(len(run.t), math.nan)
    wall[0], wall[-1] = 0.0, run.wall_time
    return AgenaHistory(run.t, run.x, run.dipole, wall, scenario)


def measures(h: AgenaHistory, first: int = 3, last: int = 30) -> tuple[dict[str, Array], int]:
    """Half peak-to-peak, max and mean (rad) of roll, pitch, yaw and the gimbals over orbits
    ``first``..``last`` from the data orbit's start; ``last`` is cut to the run's last whole orbit."""
    period = h.scenario.period
    t = h.t - h.data_start
    whole = math.floor((t[-1] + h.scenario.step) / period)  # the last step is within one step of the end
    last = min(last, whole)
    if last < first:
        raise ValueError(f"the run has {whole} whole orbits after the data orbit's start: orbits {first}-{last} "
                         "cannot be measured")
    return libration_measures(t, h.angles(), period, first, last), last


def eigenvalue_lines(scenario: Any) -> list[str]:
    """The small-angle eigenvalues of the scenario's craft on a circular orbit of the same radius:
    hand linearisation and numerical Jacobian of the plant, paired, with frequency and damping."""
    from dataclasses import replace

    from ..agena import linear

    craft = scenario.craft.with_(orbit=replace(scenario.craft.orbit, e=0.0))
    plant = AgenaPlant(craft)
    w0 = plant.omega0
    lines = ["small-angle eigenvalues (circular orbit of the same semi-major axis), 1/s:"]
    try:
        hand, jac = linear.matched_eigenvalues(plant)
    except ValueError as exc:  # products of inertia, or CMG momenta with a yaw part
        jac = np.linalg.eigvals(linear.numerical_jacobian(plant))
        jac = jac[np.lexsort((jac.real, jac.imag))]
        lines.append(f"  hand linearisation not available: {exc}")
        hand = None
    lines.append("  hand                       Jacobian                   |rel diff|   w/w0    damping ratio")
    for i, lam in enumerate(jac):
        m = linear.modes(np.array([lam]), w0)[0]
        if hand is not None:
            diff = abs(hand[i] - lam) / max(abs(lam), 1e-30)
            left = f"{hand[i].real:+.4e} {hand[i].imag:+.4e}j"
            rel = f"{diff:.1e}"
        else:
            left, rel = "-" * 24, "-"
        lines.append(f"  {left:26s} {lam.real:+.4e} {lam.imag:+.4e}j  {rel:>9s}  {m['omega_over_omega0']:6.3f}  "
                     f"{m['damping_ratio']:.4f}")
    stable = bool(np.all(jac.real < 0.0))
    lines.append("  every mode damped" if stable else "  NOT every mode damped (an eigenvalue with Re >= 0)")
    return lines


def report_text(after: AgenaHistory, before: AgenaHistory | None = None) -> str:
    s = after.scenario
    m_after, last = measures(after)
    lines = [(f"{s.name}: controller {s.controller.type}, {len(s.craft.cmgs)} CMGs, step {s.step:g} s, "
              f"{(after.t[-1] - after.t[0]) / s.period:.2f} orbits")]
    d = after.dipole[-1]
    if np.any(d != 0.0):
        k = int(np.argmax(np.any(after.dipole != 0.0, axis=1)))
        lines.append(f"compensating moment commanded from t = {after.t[k]:.0f} s (orbit "
                     f"{(after.t[k] - after.data_start) / s.period + 1:.2f}): "
                     + ", ".join(f"{v:.3f}" for v in d) + " A m^2 (body x, y, z)")
    labels = ["roll", "pitch", "yaw"] + [f"gimbal{i + 1}" for i in range(after.x.shape[1] - 7)]
    first = 3
    if before is not None:
        m_before, last_b = measures(before)
        last = min(last, last_b)
        m_after, _ = measures(after, first, last)
        m_before, _ = measures(before, first, last)
        lines.append(f"orbits {first}-{last} from the data orbit's start, deg   half peak-to-peak"
                     "            max |angle|")
        lines.append("            before    after   cut            before    after")
        for i, lab in enumerate(labels):
            b, a = math.degrees(m_before["half_pp"][i]), math.degrees(m_after["half_pp"][i])
            cut = f"{b / a:5.2f}x" if a > 0 else "  inf"
            lines.append(f"  {lab:8s} {b:8.3f} {a:8.3f}  {cut}       {math.degrees(m_before['max'][i]):8.3f} "
                         f"{math.degrees(m_after['max'][i]):8.3f}")
    else:
        lines.append(f"orbits {first}-{last} from the data orbit's start, deg   half peak-to-peak   max |angle|")
        for i, lab in enumerate(labels):
            lines.append(f"  {lab:8s} {math.degrees(m_after['half_pp'][i]):10.4f} "
                         f"{math.degrees(m_after['max'][i]):14.4f}")
    lines += eigenvalue_lines(s)
    for name, h in (("this run", after), ("before", before)):
        if h is None:
            continue
        wall, sim = h.wall_time, h.t[-1] - h.t[0]
        if math.isfinite(wall) and wall > 0:
            lines.append(f"{name}: wall time {wall:.1f} s for {sim:.0f} s simulated, real-time factor {sim / wall:.0f}")
    return "\n".join(lines) + "\n"


def plot(after: AgenaHistory, before: AgenaHistory | None, path: str | Path, title: str = "") -> Path:
    """Roll, pitch, yaw and the gimbal angles against orbits from the data orbit's start, with and
    without compensation (Figs. 3-4: one panel per angle, the two runs overlaid)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n_g = after.x.shape[1] - 7
    labels = ["roll", "pitch", "yaw"] + [f"gimbal {i + 1}" for i in range(n_g)]
    fig, axes = plt.subplots(len(labels), 1, sharex=True, figsize=(9, 1.6 * len(labels) + 1))
    for h, name, style in ((before, "without compensation", dict(color="0.55", lw=0.8)),
                           (after, "with compensation" if before is not None else "run", dict(color="C0", lw=0.8))):
        if h is None:
            continue
        orbits = (h.t - h.data_start) / h.scenario.period
        ang = np.degrees(h.angles())
        for i, ax in enumerate(axes):
            ax.plot(orbits, ang[:, i], label=name, **style)
    for ax, lab in zip(axes, labels, strict=True):
        ax.set_ylabel(f"{lab}, deg")
        ax.axvspan(0.0, 1.0, color="C1", alpha=0.12, lw=0)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("orbits from the data orbit's start (shaded: the data orbit)")
    fig.suptitle(title or after.scenario.name)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
