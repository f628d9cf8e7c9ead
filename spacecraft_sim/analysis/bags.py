"""Runs read back from bags, for analysis of any recorded run (ours or a user's).

Decoding uses the ``rosbags`` library with only the schemas embedded in the bag (no ROS needed),
so a bag recorded elsewhere, by another tool, reads the same way as far as it holds the
documented topics (``msgs_doc/``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..contract import DIPOLE_COMMAND as DIPOLE
from ..contract import MAGNETIC_FIELD as FIELD
from ..contract import ORBIT, STATE, TORQUE_PREFIX, TORQUE_TYPE


@dataclass
class RecordedRun:
    """A run's attitude, rates and torques on its step grid (SI; body frame for vectors)."""

    path: str
    t_ns: np.ndarray  # (N,) int64 stamps
    q: np.ndarray  # (N, 4) [w, x, y, z], body -> eci
    omega: np.ndarray  # (N, 3) rad/s
    torques: dict[str, np.ndarray] = field(default_factory=dict)  # source -> (N, 3) N m
    b_eci: np.ndarray | None = None  # (N, 3) T
    scenario_text: str = ""
    r: np.ndarray | None = None  # (N, 3) m, eci
    v: np.ndarray | None = None  # (N, 3) m/s, eci
    dipole: np.ndarray | None = None  # (N, 3) A m^2, body: the command stamped t_k

    @property
    def t(self) -> np.ndarray:
        return self.t_ns * 1e-9


def load_run(path: str | Path) -> RecordedRun:
    """Read ``/plant/state``, every ``/torque/*`` and ``/env/magnetic_field`` of a bag."""
    from rosbags.highlevel import AnyReader

    path = Path(path)
    states: dict[int, tuple[list[float], list[float]]] = {}
    torques: dict[str, dict[int, list[float]]] = {}
    field_: dict[int, list[float]] = {}
    orbit: dict[int, list[float]] = {}
    dipole: dict[int, list[float]] = {}
    with AnyReader([path]) as reader:
        wanted = (STATE, FIELD, ORBIT, DIPOLE)
        conns = [c for c in reader.connections if c.topic in wanted
                 or c.topic.startswith(TORQUE_PREFIX) and c.msgtype == TORQUE_TYPE]
        if not any(c.topic == STATE for c in reader.connections):
            raise ValueError(f"{path}: no {STATE} topic in the bag")
        for con, _ts, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, con.msgtype)
            stamp = int(m.header.stamp.sec) * 1_000_000_000 + int(m.header.stamp.nanosec)
            if con.topic == STATE:
                o, w = m.pose.pose.orientation, m.twist.twist.angular
                states[stamp] = ([o.w, o.x, o.y, o.z], [w.x, w.y, w.z])
            elif con.topic == FIELD:
                b = m.magnetic_field
                field_[stamp] = [b.x, b.y, b.z]
            elif con.topic == ORBIT:
                p, u = m.pose.pose.position, m.twist.twist.linear
                orbit[stamp] = [p.x, p.y, p.z, u.x, u.y, u.z]
            elif con.topic == DIPOLE:
                dipole[stamp] = [m.vector.x, m.vector.y, m.vector.z]
            else:
                tq = m.wrench.torque
                torques.setdefault(con.topic[len(TORQUE_PREFIX) :], {})[stamp] = [tq.x, tq.y, tq.z]
    stamps = np.array(sorted(states), dtype=np.int64)
    q = np.array([states[s][0] for s in stamps])
    omega = np.array([states[s][1] for s in stamps])
    tau = {name: np.array([d.get(s, [np.nan] * 3) for s in stamps]) for name, d in torques.items()}
    b = np.array([field_.get(s, [np.nan] * 3) for s in stamps]) if field_ else None
    rv = np.array([orbit.get(s, [np.nan] * 6) for s in stamps]) if orbit else None
    m = np.array([dipole.get(s, [np.nan] * 3) for s in stamps]) if dipole else None
    text = ""
    meta = path / "metadata.yaml"
    if meta.exists():
        import yaml

        info = yaml.safe_load(meta.read_text()).get("rosbag2_bagfile_information", {})
        text = (info.get("custom_data") or {}).get("spacecraft_sim.scenario", "")
    return RecordedRun(str(path), stamps, q, omega, tau, b, text,
                       None if rv is None else rv[:, :3], None if rv is None else rv[:, 3:], m)


def align(runs: list[RecordedRun]) -> tuple[np.ndarray, list[RecordedRun]]:
    """Restrict runs to their common stamps (simulated time), so they can be differenced."""
    common = runs[0].t_ns
    for r in runs[1:]:
        common = np.intersect1d(common, r.t_ns)
    out = []
    for r in runs:
        idx = np.searchsorted(r.t_ns, common)
        out.append(
            RecordedRun(
                r.path, common, r.q[idx], r.omega[idx], {k: v[idx] for k, v in r.torques.items()},
                None if r.b_eci is None else r.b_eci[idx], r.scenario_text,
                *(None if a is None else a[idx] for a in (r.r, r.v, r.dipole)),
            )
        )
    return common, out


def read_topics(path: str | Path, wanted: tuple[str, ...]) -> tuple[dict[str, list[tuple[int, object]]], str]:
    """Every message of the ``wanted`` topics (header stamp in ns, decoded message), in stamp order,
    and the scenario text of the bag's ``custom_data`` (for graphs other than the rigid body's,
    e.g. seed 001's tether: ``/tether/state``, ``/control/tension``)."""
    from rosbags.highlevel import AnyReader

    path = Path(path)
    out: dict[str, list[tuple[int, object]]] = {t: [] for t in wanted}
    with AnyReader([path]) as reader:
        conns = [c for c in reader.connections if c.topic in wanted]
        missing = set(wanted) - {c.topic for c in conns}
        if missing:
            raise ValueError(f"{path}: no {', '.join(sorted(missing))} in the bag")
        for con, _ts, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, con.msgtype)
            stamp = int(m.header.stamp.sec) * 1_000_000_000 + int(m.header.stamp.nanosec)
            out[con.topic].append((stamp, m))
    for msgs in out.values():
        msgs.sort(key=lambda sm: sm[0])
    text = ""
    meta = path / "metadata.yaml"
    if meta.exists():
        import yaml

        info = yaml.safe_load(meta.read_text()).get("rosbag2_bagfile_information", {})
        text = (info.get("custom_data") or {}).get("spacecraft_sim.scenario", "")
    return out, text
