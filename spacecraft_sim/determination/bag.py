"""``spacecraft-sim estimate BAG``: the estimator's code on a recorded bag's transit topics, scored
against the bag's own truth (``/plant/state``).

The bag's ``/sensors/star_mapper`` and ``/sensors/sun_mapper`` events (``msgs_doc/topics/transits.md``)
go through the same :class:`~spacecraft_sim.determination.stream.TransitStream` as in the
estimator node, with the filter the bag's scenario (its ``custom_data``) builds, so the estimates are
the live node's; when the bag holds the node's ``/estimator/attitude`` they are compared one by one.

Scores (:class:`Summary`), over the used updates from convergence on -- the first update from which
the filter's own 3 sigma stays below 14 arcsec on every axis for the rest of the run: the attitude
error (body axes, arcsec; max and rms), the largest 3 sigma, the mean NEES (6 dof per update) and its
two-sided 95 % chi-square bounds (updates taken as independent), and the identification: transits
identified, of those with the wrong star (a silent misidentification), and not used by status.
"""

from __future__ import annotations

import math
import struct
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.stats import chi2

from ..contract import ESTIMATE, STATE, sensor
from ..scenario import Scenario, loads
from .run import error_state
from .stream import MAPPERS, Output, TransitStream, build_filter, covariance_from_odometry

Array = NDArray[np.float64]
ARCSEC = math.pi / (180.0 * 3600.0)
BUDGET = 14.0 * ARCSEC  # seed 000: the attitude to 14 arcsec
TRANSIT = struct.Struct("<dIIf")


@dataclass(frozen=True)
class Summary:
    """Errors of a list of estimates against the truth (module doc); angles in rad."""

    n: int
    converged_s: float  # s; NaN: never
    n_converged: int
    max_error: float
    rms_error: float
    max_3sigma: float
    nees_mean: float
    nees_bounds: tuple[float, float]

    def lines(self, label: str) -> list[str]:
        if self.n_converged == 0:
            return [f"{label}: {self.n} estimates, the 3 sigma never stays below 14 arcsec"]
        return [
            (f"{label}: {self.n} estimates; converged (3 sigma < 14 arcsec on every axis from then on) at "
             f"t = {self.converged_s:.1f} s"),
            (f"  attitude error after convergence: max {self.max_error / ARCSEC:.2f} arcsec, rms "
             f"{self.rms_error / ARCSEC:.2f} arcsec (any axis); 3 sigma max {self.max_3sigma / ARCSEC:.2f} arcsec"),
            (f"  NEES mean {self.nees_mean:.2f} over {self.n_converged} updates; 95 % bounds "
             f"[{self.nees_bounds[0]:.2f}, {self.nees_bounds[1]:.2f}] (updates taken as independent; one run's "
             "errors are correlated over minutes, the Monte Carlo check is determination.consistency)"),
        ]


def summarize(stamps: Array, q: Array, omega: Array, cov: Array, truth_q: Array, truth_omega: Array) -> Summary:
    """Score estimates ``(stamps ns, q, omega, 6x6 cov)`` against the truth at the same stamps."""
    err = error_state(q, omega, truth_q, truth_omega)
    sig = np.sqrt(np.einsum("kii->ki", cov))
    bad = np.flatnonzero(np.max(3.0 * sig[:, :3], axis=1) >= BUDGET)
    first = 0 if bad.size == 0 else int(bad[-1]) + 1
    late = slice(first, len(stamps))
    n = len(stamps) - first
    if n <= 0:
        return Summary(len(stamps), float("nan"), 0, *(float("nan"),) * 4, (float("nan"), float("nan")))
    e = err[late, :3]
    nees = np.einsum("ki,ki->k", err[late], np.linalg.solve(cov[late], err[late][:, :, None])[:, :, 0])
    lo, hi = chi2.ppf([0.025, 0.975], 6 * n) / n
    return Summary(len(stamps), float(stamps[first] * 1e-9), n, float(np.max(np.abs(e))),
                   float(np.sqrt(np.mean(e ** 2))), float(np.max(3.0 * sig[late, :3])), float(np.mean(nees)),
                   (float(lo), float(hi)))


@dataclass
class BagEstimate:
    scenario: Scenario
    outputs: list[Output]  # the reduction's estimates (used updates, then the end)
    stream: TransitStream
    truth: dict[int, tuple[Array, Array]]  # stamp -> (q, omega)
    recorded: list[tuple[int, Array, Array, Array]]  # /estimator/attitude: stamp, q, omega, 6x6 (block-diagonal)
    wall_time: float  # s, the reduction alone

    def used(self) -> list[Output]:
        return [o for o in self.outputs if o.result is not None]

    def summary(self) -> Summary:
        u = [o for o in self.used() if o.stamp_ns in self.truth]
        return _score([(o.stamp_ns, o.q, o.omega, o.covariance) for o in u], self.truth)

    def recorded_summary(self) -> Summary | None:
        rec = self.recorded[:-1] if len(self.recorded) == len(self.outputs) else self.recorded
        rec = [r for r in rec if r[0] in self.truth]
        return _score(rec, self.truth) if rec else None

    def identification(self) -> tuple[int, int, int, Counter]:
        """(transits, identified correctly, identified wrongly, not used by status)."""
        correct = wrong = 0
        unused: Counter = Counter()
        for _obs, true_id, res in self.stream.log:
            if res.star_id is None:
                unused[res.status] += 1
            elif res.star_id == true_id:
                correct += 1
            else:
                wrong += 1
        return len(self.stream.log), correct, wrong, unused

    def recorded_difference(self) -> float | None:
        """Largest attitude difference (rad) between the recorded and the reduced estimates, or None
        when their counts differ (the node's bag is not this reduction's)."""
        if len(self.recorded) != len(self.outputs):
            return None
        a = sorted(self.recorded, key=lambda r: (r[0], tuple(r[1])))
        b = sorted(((o.stamp_ns, o.q, o.omega, o.covariance) for o in self.outputs), key=lambda r: (r[0], tuple(r[1])))
        if [r[0] for r in a] != [r[0] for r in b]:
            return None
        if all(np.array_equal(x[1], y[1]) and np.array_equal(x[2], y[2]) for x, y in zip(a, b, strict=True)):
            return 0.0
        d = error_state(np.array([r[1] for r in a]), np.array([r[2] for r in a]),
                        np.array([r[1] for r in b]), np.array([r[2] for r in b]))
        return float(np.max(np.abs(d[:, :3]))) if len(d) else 0.0

    def report(self) -> str:
        n, correct, wrong, unused = self.identification()
        steps = self.scenario.duration
        torques = self.scenario.estimator.torques if self.scenario.estimator is not None else "all five"
        out = [(f"{self.scenario.name}: {n} transits over {steps:.0f} s, reduced in {self.wall_time:.2f} s "
                f"({steps / max(self.wall_time, 1e-9):.0f} x real time); model torques: {torques}")]
        ident = correct + wrong
        not_used = ", ".join(f"{k} {v}" for k, v in sorted(unused.items())) or "none"
        out.append(f"identified {ident} of {n} ({100.0 * ident / max(n, 1):.2f} %): {correct} correctly, "
                   f"{wrong} with the wrong star; not used: {not_used}")
        out += self.summary().lines("this reduction")
        rec = self.recorded_summary()
        if rec is not None:
            diff = self.recorded_difference()
            out += rec.lines(f"recorded {ESTIMATE} (block-diagonal covariance)")
            out.append("  recorded estimates: not this reduction's (counts or stamps differ)" if diff is None else
                       "  recorded estimates equal this reduction's, to the bit" if diff == 0.0 else
                       f"  recorded estimates differ from this reduction's: max {diff / ARCSEC:.3g} arcsec")
        return "\n".join(out)


def _score(rows: list[tuple[int, Array, Array, Array]], truth: dict[int, tuple[Array, Array]]) -> Summary:
    stamps = np.array([r[0] for r in rows], dtype=np.int64)
    tq = np.array([truth[int(s)][0] for s in stamps]).reshape(-1, 4)
    tw = np.array([truth[int(s)][1] for s in stamps]).reshape(-1, 3)
    return summarize(stamps, np.array([r[1] for r in rows]).reshape(-1, 4),
                     np.array([r[2] for r in rows]).reshape(-1, 3), np.array([r[3] for r in rows]).reshape(-1, 6, 6),
                     tq, tw)


def _stamp(m: object) -> int:
    st = m.header.stamp  # type: ignore[attr-defined]
    return int(st.sec) * 1_000_000_000 + int(st.nanosec)


def estimate_bag(path: str | Path, torques: str | None = None, process_noise: str | None = None) -> BagEstimate:
    """Reduce a bag's transits with the estimator of its scenario (``torques``: another subset for
    the model, e.g. ``"1+2"``; ``process_noise``: another white angular acceleration, with its unit)."""
    from rosbags.highlevel import AnyReader

    path = Path(path)
    import yaml

    meta = yaml.safe_load((path / "metadata.yaml").read_text()).get("rosbag2_bagfile_information", {})
    text = (meta.get("custom_data") or {}).get("spacecraft_sim.scenario", "")
    if not text:
        raise ValueError(f"{path}: no scenario in the bag's metadata (custom_data)")
    scenario = loads(text)
    raw_est = dict(scenario.raw.get("estimator") or {})
    if torques is not None:
        raw_est["torques"] = torques
    if process_noise is not None:
        raw_est["process_noise"] = process_noise
    if torques is not None or process_noise is not None or scenario.estimator is None:
        scenario = scenario.with_overrides(estimator=raw_est)
    mappers = tuple(m for m in MAPPERS if m in scenario.sensors)
    topics = {sensor(m): m for m in mappers}
    events: list[tuple[int, int, str, list]] = []
    truth: dict[int, tuple[Array, Array]] = {}
    recorded: list[tuple[int, Array, Array, Array]] = []
    with AnyReader([path]) as reader:
        conns = [c for c in reader.connections if c.topic in topics or c.topic in (STATE, ESTIMATE)]
        if not any(c.topic == STATE for c in conns):
            raise ValueError(f"{path}: no {STATE} (the truth) in the bag")
        for n, (con, _ts, raw) in enumerate(reader.messages(connections=conns)):
            m = reader.deserialize(raw, con.msgtype)
            stamp = _stamp(m)
            if con.topic == STATE:
                o, w = m.pose.pose.orientation, m.twist.twist.angular
                truth[stamp] = (np.array([o.w, o.x, o.y, o.z]), np.array([w.x, w.y, w.z]))
            elif con.topic == ESTIMATE:
                o, w = m.pose.pose.orientation, m.twist.twist.angular
                q = np.array([o.w, o.x, o.y, o.z])
                recorded.append((stamp, q, np.array([w.x, w.y, w.z]),
                                 covariance_from_odometry(q, np.asarray(m.pose.covariance),
                                                          np.asarray(m.twist.covariance))))
            else:
                data = bytes(m.data)
                rows = [TRANSIT.unpack_from(data, i * TRANSIT.size) for i in range(int(m.width))]
                events.append((stamp, n, topics[con.topic], rows))
    if not events:
        raise ValueError(f"{path}: no mapper transits ({', '.join(topics) or 'no mapper in the scenario'})")
    stream = TransitStream(build_filter(scenario), mappers, scenario.end_ns)
    outputs: list[Output] = []
    start = time.perf_counter()
    for stamp, _n, mapper, rows in sorted(events, key=lambda e: (e[0], e[1])):
        if rows:
            for row in rows:
                stream.transit(mapper, row)
        else:
            outputs += stream.end_mark(mapper, stamp)
    wall = time.perf_counter() - start
    return BagEstimate(scenario, outputs, stream, truth, recorded, wall)
