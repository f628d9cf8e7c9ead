"""What a run reports: its result and summary (:class:`RunResult`, the physics the plant reported
measured against the orbit normal and the initial attitude) and its progress (a tqdm bar on a
terminal, :class:`ProgressLines` in a log)."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from spacecraft_sim.scenario import Scenario


@dataclass
class RunResult:
    ok: bool
    message: str
    layout: str
    sim_time: float
    steps: int
    wall_time: float
    bag: str | None
    counts: dict[str, int] = field(default_factory=dict)
    sent: dict[str, int] = field(default_factory=dict)
    exit_code: int = 0
    domain_id: int = -1
    derived: set[str] = field(default_factory=set)
    """Per-sample topics the recorder wrote from the windowed exchange (nobody sent them as such)."""
    physics: dict[str, Any] = field(default_factory=dict)
    """The plant's final state and each source's largest torque (``PlantBase.physics``), with the
    orbit normal and the start's spin axis (:func:`physics_report`)."""

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")

    def summary(self) -> str:
        lines = [
            f"{'finished' if self.ok else 'FAILED'}: {self.message}" if self.message else "finished",
            f"layout:            {self.layout} (ROS domain {self.domain_id}, localhost only)",
            f"simulated time:    {self.sim_time:.1f} s",
            f"steps:             {self.steps}",
            f"wall time:         {self.wall_time:.2f} s",
            f"real-time factor:  {self.real_time_factor:.1f}x",
        ]
        lines += self._physics_lines()
        if self.bag:
            lines.append(f"bag:               {self.bag}")
        if self.counts:
            both = bool(self.sent)
            lines.append("messages per topic (recorded" + (" / sent):" if both else "):"))
            width = max(len(t) for t in self.counts)
            for t in sorted(self.counts):
                extra = ""
                if t in self.derived:
                    extra = "  (written from the windows)"
                elif both and t not in self.sent:
                    extra = "  (from a node outside the run)"  # e.g. --controller external
                elif both:
                    s = self.sent[t]
                    extra = f" / {s}"
                    if s != self.counts[t] and not self.ok and self.counts[t] < s:
                        # the run stopped early: its nodes published on while the recorder closed
                        extra += f"  ({s - self.counts[t]} in flight when the run stopped)"
                    elif s != self.counts[t]:
                        extra += "  MISMATCH"  # a finished run: every message sent must be in the bag
                lines.append(f"  {t:<{width}}  {self.counts[t]}{extra}")
        return "\n".join(lines)


    def _physics_lines(self) -> list[str]:
        p = self.physics
        if not p.get("q"):
            return []
        import math

        import numpy as np

        from spacecraft_sim import quaternion as quat

        w = np.array(p["omega"])
        rpm = 60.0 / (2.0 * math.pi)
        lines = [f"spin rate:         {w[1] * rpm:.4f} rpm about body +y at t = {p['t']:.1f} s "
                 f"(|omega| {np.linalg.norm(w) * rpm:.4f} rpm)"]
        if p.get("orbit_normal") is not None:
            n = np.array(p["orbit_normal"])

            def angle(q: Any) -> float:
                cos = float(quat.rotate(np.array(q), [0.0, 1.0, 0.0]) @ n)
                return math.degrees(math.acos(max(-1.0, min(1.0, cos))))

            lines.append(f"spin axis:         {angle(p['q']):.4f} deg from the orbit normal "
                         f"({angle(p['q0']):.4f} deg at t = 0)")
        if p.get("largest_torque"):
            worst = sorted(p["largest_torque"].items(), key=lambda kv: -kv[1])
            lines.append("largest torque:    " + ", ".join(f"{k} {v:.3g} N m" for k, v in worst))
        return lines


def physics_report(scenario: Scenario, reported: dict[str, Any]) -> dict[str, Any]:
    """The plant's report plus what the summary measures it against: the orbit normal at the epoch
    (unit ``r x v``, eci) and the initial attitude."""
    if not reported or getattr(scenario, "kind", "") == "tether":
        return reported
    import numpy as np

    from spacecraft_sim.initial import initial_state
    from spacecraft_sim.orbit import elements_to_state

    r, v = elements_to_state(scenario.orbit.elements(), scenario.orbit.gravitational_parameter)
    n = np.cross(r, v)
    q0, _ = initial_state(scenario)
    return {**reported, "orbit_normal": [float(x) for x in n / np.linalg.norm(n)], "q0": [float(x) for x in q0]}


PROGRESS_INTERVAL_S = 10.0
"""Wall seconds between the progress lines printed when stderr is not a terminal (a log, CI)."""


class ProgressLines:
    """Progress for a log: one line every ``interval`` wall seconds -- simulated time, real-time
    factor, estimated time left -- with the same ``update``/``close`` as tqdm's bar."""

    def __init__(self, total_s: float, interval: float = PROGRESS_INTERVAL_S, stream: Any = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.total, self.interval, self.stream, self.clock = total_s, interval, stream or sys.stderr, clock
        self.t0 = self.last = clock()
        self.sim = 0.0

    def update(self, delta_s: float) -> None:
        self.sim += delta_s
        now = self.clock()
        if now - self.last >= self.interval:
            self.last = now
            wall = now - self.t0
            factor = self.sim / wall if wall > 0 else float("inf")
            left = (self.total - self.sim) / factor if factor > 0 else float("inf")
            print(f"progress: t = {self.sim:.1f} / {self.total:.1f} s ({100 * self.sim / self.total:.0f} %), "
                  f"{factor:.1f}x real time, about {left:.0f} s left", file=self.stream, flush=True)

    def close(self) -> None:
        pass


def progress_bar(total_s: float, enabled: bool) -> Any:
    """A tqdm bar on a terminal, progress lines in a log (stderr not a terminal), or nothing."""
    if not enabled:
        return None
    if not sys.stderr.isatty():
        return ProgressLines(total_s)
    from tqdm import tqdm

    return tqdm(total=round(total_s, 1), unit="sim s", dynamic_ncols=True, file=sys.stderr, leave=False, disable=None)
