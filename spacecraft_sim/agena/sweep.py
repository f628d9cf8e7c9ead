"""What the pitch libration left after magnetic compensation is made of, and how the achievable cut
depends on the assumptions seed 002 leaves open (docs/agena_compensation.md).

ROS-free and identification-free: the truth model of :mod:`.environment` flies the Table 2 craft
from the nominal state for ``warmup`` orbits, then ``orbits`` more, in one batch of rows that differ
only in their torque sources or their constant compensating moment (switched on at the end of the
run's orbit 1, the data orbit, as the controller does).  The angles respond to a constant moment
almost linearly (checked: :func:`verify`, and every moment is flown), so
with the three unit responses ``J`` the **best constant moment** for a libration measure over the
window is a linear programme: the half peak-to-peak of ``p0 + J m`` is convex in ``m``
(:func:`best_moment`).  That is the oracle the paper's procedure (Eqs. 20-24) can at best approach:
no identification error, no quadratic proxy; it bounds the cut any constant moment can give.
:func:`quadratic_moment` is the paper's own criterion (Eq. 23) on the same true responses.

    python -m spacecraft_sim.agena.sweep              # the docs tables (about 4 min on one core)
    python -m spacecraft_sim.agena.sweep --quick      # the two scenario rows only
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ..sun import sun_position_eci
from .environment import BULGE_LAG, EnvironmentTorque, OrbitEnvironment
from .identification import constrained_moment
from .parameters import Craft, table2_typical
from .plant import AgenaPlant

Array = NDArray[np.float64]
DM = 5.0
"""A m^2: the unit perturbation of each compensating-moment axis (about the residual moment)."""


@dataclass(frozen=True)
class Case:
    """One set of the open assumptions (the scenarios' values by default)."""

    altitude: float = 300.0
    bulge: float = 6.0
    field: str = "igrf"
    raan_deg: float = 0.0
    epoch: str = "2026-03-20T00:00:00Z"
    drag_coefficient: float = 2.0

    def geometry(self) -> tuple[float, float]:
        """(beta, bulge) in deg at the epoch: the sun's angle from the orbit plane, and that of the
        Harris-Priester bulge apex (30 deg east of the sun) -- 0: the orbit passes through the apex."""
        o = self.craft().orbit
        n = np.array([math.sin(o.raan) * math.sin(o.inclination), -math.cos(o.raan) * math.sin(o.inclination),
                      math.cos(o.inclination)])
        sun = sun_position_eci(0.0, o.epoch)
        sun = sun / np.linalg.norm(sun)
        ra, dec = math.atan2(sun[1], sun[0]) + BULGE_LAG, math.asin(sun[2])
        apex = np.array([math.cos(dec) * math.cos(ra), math.cos(dec) * math.sin(ra), math.sin(dec)])
        return (math.degrees(abs(math.asin(float(n @ sun)))), math.degrees(abs(math.asin(float(n @ apex)))))

    def craft(self) -> Craft:
        c = table2_typical(self.altitude)
        orbit = replace(c.orbit, raan=math.radians(self.raan_deg), epoch=self.epoch)
        return c.with_(orbit=orbit, drag_coefficient=self.drag_coefficient)


@dataclass(frozen=True)
class Responses:
    """Angles (rad; roll, pitch, yaw) at ``t`` (s from the end of the warm-up), over the run."""

    t: Array
    period: float
    base: Array  # (N, 3): the craft as it is
    unit: Array  # (3, N, 3): response to DM along body x, y, z (minus base)
    parts: dict[str, Array]  # per source (N, 3), each alone; "eccentricity": no torque at all


def _angles(xs: Array) -> Array:
    return AgenaPlant.angles(xs)[..., 0:3]


def responses(case: Case, *, orbits: int = 30, warmup: int = 8, step: float = 20.0,
              parts: bool = False, extra: Array | None = None, switch: float = 1.0, ramp: float = 0.0) -> Responses:
    """Fly the rows (module doc): base, base + DM e_j (j = x, y, z), and with ``parts`` each source
    alone (solar, aerodynamic, magnetic; eccentricity = none of them).  ``extra``: moments (k, 3) flown
    as further rows (returned in ``parts`` as ``"m0"``, ``"m1"`` ...).  ``switch``: orbits after the
    warm-up at which the moments come on: 1 (default) at the end of the data orbit, as the controller
    commands them; ``-warmup``: from the start (no switch-on transient left in the run).  ``ramp``:
    orbits over which they come on as a raised cosine (0: a step; ``controller.ramp``)."""
    craft = case.craft()
    plant = AgenaPlant(craft)
    period = craft.orbit.period
    n_w = round(warmup * period / step)
    n_r = round(orbits * period / step)
    env = OrbitEnvironment.build(plant, (n_w + n_r + 2) * step, 0.5 * step, field=case.field,
                                 bulge_exponent=case.bulge)
    m, a = craft.magnetic_moment, craft.area_moment
    z = np.zeros(3)
    # (magnetic, area, compensating, solar) per row
    rows = [(m, a, z, True)] + [(m, a, DM * e, True) for e in np.eye(3)]
    names = ["base", "ux", "uy", "uz"]
    if parts:
        rows += [(z, z, z, True), (m, z, z, False), (z, a, z, False), (z, z, z, False)]
        names += ["solar", "magnetic", "aerodynamic", "eccentricity"]
    for k, mk in enumerate(np.zeros((0, 3)) if extra is None else np.atleast_2d(extra)):
        rows.append((m, a, np.asarray(mk, float), True))
        names.append(f"m{k}")
    out: dict[str, Array] = {}
    for solar in (True, False):
        idx = [i for i, r in enumerate(rows) if r[3] == solar]
        if not idx:
            continue
        mags = np.array([rows[i][0] for i in idx])
        areas = np.array([rows[i][1] for i in idx])
        comps = np.array([rows[i][2] for i in idx])
        x0 = np.repeat(plant.nominal_state()[None, :], len(idx), axis=0)
        off = EnvironmentTorque(craft, env, magnetic_moment=mags, area_moment=areas, solar=solar)
        n_s = n_w + round(switch * period / step)  # the step at which the moments come on
        on = EnvironmentTorque(craft, env, magnetic_moment=mags, area_moment=areas, compensating_moment=comps,
                               solar=solar, ramp=(n_s * step, ramp * period) if ramp > 0 else None)
        if not 0 <= n_s <= n_w + n_r:
            raise ValueError("switch must lie between -warmup and orbits")
        _, xs1 = plant.propagate(0.0, x0, step, n_s, off)
        _, xs2 = plant.propagate(n_s * step, xs1[-1], step, n_w + n_r - n_s, on)
        xs = np.concatenate([xs1, xs2[1:]])[n_w:]
        ts = np.arange(n_w, n_w + n_r + 1) * step
        ang = _angles(xs)  # (N, B, 3)
        for j, i in enumerate(idx):
            out[names[i]] = ang[:, j]
        t = ts - n_w * step
    base = out["base"]
    unit = np.stack([out[k] - base for k in ("ux", "uy", "uz")])
    rest = {k: v for k, v in out.items() if k not in ("base", "ux", "uy", "uz")}
    if parts:  # each source alone = its row minus the torque-free row (the eccentricity forcing)
        ecc = rest["eccentricity"]
        for k in ("solar", "magnetic", "aerodynamic"):
            rest[k] = rest[k] - ecc
    return Responses(t, period, base, unit, rest)


def window(r: Responses, first: int = 3, last: int = 30) -> Array:
    """Samples of orbits ``first``..``last`` (1-based, inclusive, as ``libration_measures``)."""
    return (r.t >= (first - 1) * r.period - 1e-6) & (r.t <= last * r.period + 1e-6)


def half_pp(v: Array) -> Array:
    return 0.5 * (v.max(0) - v.min(0))


def per_orbit_half_pp(t: Array, v: Array, period: float) -> Array:
    """The mean over whole orbits of each orbit's half peak-to-peak: the oscillation about a bias
    that may drift from orbit to orbit (the paper's "oscillations ... about fixed biases")."""
    k = np.floor((t - t[0]) / period + 1e-9).astype(int)
    full = [i for i in range(k.max() + 1) if np.sum(k == i) > 1 and i < k.max()]
    return np.mean([half_pp(v[k == i]) for i in full], axis=0)


def best_moment(r: Responses, *, metric: str = "window", roll_growth: float | None = 1.1,
                yaw_growth: float | None = 1.0, first: int = 3, last: int = 30, thin: int = 3) -> Array:
    """The constant moment (A m^2) minimising pitch's ``metric`` ("window": half peak-to-peak over the
    window; "orbit": the mean per-orbit half peak-to-peak) for the linearised response ``base + J m``,
    with roll's and yaw's same measure kept within ``roll_growth`` and ``yaw_growth`` of their values
    without compensation (None: free).  A linear programme over every ``thin``-th sample
    (:func:`~.identification.constrained_moment`, which the controller's ``constrained`` criterion
    runs on its identified model)."""
    sel = window(r, first, last)
    t = r.t[sel][::thin]
    b = r.base[sel][::thin]
    jac = np.moveaxis(r.unit[:, sel][:, ::thin], 0, -1) / DM  # (N, 3 axes, 3 m)
    if metric == "window":
        groups = [np.ones(len(t), bool)]
    else:
        k = np.floor((t - t[0]) / r.period + 1e-9).astype(int)
        groups = [k == i for i in range(k.max()) if np.sum(k == i) > 1]
    roll_max = None if roll_growth is None else roll_growth * sum(np.ptp(b[grp, 0]) for grp in groups)
    yaw_max = None if yaw_growth is None else yaw_growth * sum(np.ptp(b[grp, 2]) for grp in groups)
    return constrained_moment(b, jac, groups, roll_max=roll_max, yaw_max=yaw_max)


def quadratic_moment(r: Responses, weights: tuple[float, float, float] = (1.0, 1.0, 1.0), first: int = 2,
                     last: int = 29) -> Array:
    """The moment of the paper's quadratic criterion (Eq. 23) on the truth: least squares of roll, pitch
    and yaw over the controller's prediction (orbits 2-29: 28 orbits from the command at the end of
    orbit 1), each orbit's mean removed (Eq. 23 drops the constant term of each orbit's
    Fourier fit; its five harmonics carry nearly all the rest), for the linearised response."""
    sel = window(r, first, last)
    t = r.t[sel]
    k = np.floor((t - t[0]) / r.period + 1e-9).astype(int)
    b = r.base[sel].copy()
    jac = np.moveaxis(r.unit[:, sel], 0, -1) / DM  # (N, 3 axes, 3 m)
    for i in range(k.max() + 1):
        g = k == i
        b[g] -= b[g].mean(0)
        jac[g] -= jac[g].mean(0)
    w = np.asarray(weights, dtype=float)
    a = (jac * w[None, :, None]).reshape(-1, 3)
    m, *_ = np.linalg.lstsq(a, -(b * w).reshape(-1), rcond=None)
    return m


def compensated(r: Responses, m: Array) -> Array:
    """The linearised angles with the constant moment ``m``."""
    return r.base + np.einsum("j,jnc->nc", np.asarray(m) / DM, r.unit)


def measure(r: Responses, v: Array, metric: str = "window", first: int = 3, last: int = 30) -> Array:
    sel = window(r, first, last)
    if metric == "window":
        return half_pp(v[sel])
    return per_orbit_half_pp(r.t[sel], v[sel], r.period)


def cut(r: Responses, m: Array, metric: str = "window", first: int = 3, last: int = 30) -> Array:
    """before / after of roll, pitch, yaw for the moment ``m`` (linearised)."""
    return measure(r, r.base, metric, first, last) / measure(r, compensated(r, m), metric, first, last)


# --- the residual, per source and per harmonic -------------------------------------------------------


def bands(r: Responses, v: Array, first: int = 3, last: int = 30, n_max: int = 4) -> dict[str, float]:
    """Amplitude (rad, ``sqrt(2)`` x rms: a sinusoid's amplitude) of ``v`` (N,) over the window in bands
    of the orbit rate: "drift" below 0.5 w0 (bias changes from orbit to orbit, daily terms), "1" for
    0.5-1.5 w0 (the orbit rate and its daily sidebands), ... ``n_max`` and above; the mean removed."""
    sel = window(r, first, last)
    t, y = r.t[sel][:-1], v[sel][:-1]  # whole orbits: N samples on a uniform grid
    y = y - y.mean()
    spec = np.fft.rfft(y)
    f = np.fft.rfftfreq(len(y), t[1] - t[0]) * r.period  # in units of the orbit rate
    power = np.abs(spec) ** 2
    power[1:] *= 2.0
    power /= len(y) ** 2
    edges = [0.0, 0.5] + [k + 0.5 for k in range(1, n_max)] + [np.inf]
    names = ["drift"] + [str(k) for k in range(1, n_max)] + [f">={n_max}"]
    out = {}
    for name, lo, hi in zip(names, edges[:-1], edges[1:], strict=True):
        sel_f = (f >= lo) & (f < hi)
        out[name] = float(np.sqrt(2.0 * power[sel_f].sum()))
    return out


def orbit_amplitudes(r: Responses, v: Array, harmonic: int = 1, first: int = 3, last: int = 30) -> Array:
    """Amplitude (rad) of ``v``'s ``harmonic`` of the orbit rate fitted orbit by orbit (with a mean
    and a trend) over the window: how much the orbit-rate term changes from orbit to orbit."""
    sel = window(r, first, last)
    t, y = r.t[sel], v[sel]
    k = np.floor((t - t[0]) / r.period + 1e-9).astype(int)
    w = 2 * np.pi / r.period * harmonic
    out = []
    for i in range(k.max()):
        g = k == i
        tt = t[g] - t[g][0]
        q = np.column_stack([np.ones_like(tt), tt, np.cos(w * tt), np.sin(w * tt)])
        c, *_ = np.linalg.lstsq(q, y[g], rcond=None)
        out.append(math.hypot(c[2], c[3]))
    return np.array(out)


def bias_drift(r: Responses, v: Array, first: int = 3, last: int = 30) -> float:
    """Half the range (rad) of ``v``'s orbit-by-orbit means over the window."""
    sel = window(r, first, last)
    t, y = r.t[sel], v[sel]
    k = np.floor((t - t[0]) / r.period + 1e-9).astype(int)
    means = [y[k == i].mean() for i in range(k.max())]
    return 0.5 * (max(means) - min(means))


def residual_parts(r: Responses, m: Array) -> dict[str, Array]:
    """The compensated pitch split by source (linearised): eccentricity, solar, aerodynamic, and the
    magnetic torque of the residual plus the compensating moment."""
    mag = r.parts["magnetic"] + np.einsum("j,jnc->nc", np.asarray(m) / DM, r.unit)
    return {"eccentricity": r.parts["eccentricity"], "solar": r.parts["solar"],
            "aerodynamic": r.parts["aerodynamic"], "magnetic + compensating": mag}


def verify(case: Case, m: Array, r: Responses, **kw: object) -> float:
    """max |nonlinear - linearised| pitch (rad) over the window with the moment ``m``."""
    rr = responses(case, extra=np.atleast_2d(m), **kw)  # type: ignore[arg-type]
    sel = window(r)
    return float(np.abs(rr.parts["m0"][sel, 1] - compensated(r, m)[sel, 1]).max())


# --- the command -----------------------------------------------------------------------------------

SWEEP: tuple[tuple[str, dict[str, object]], ...] = (
    ("scenario (2026-03-20, RAAN 0, n 6, IGRF)", {}),
    ("bulge exponent n = 2", {"bulge": 2.0}),
    ("bulge exponent n = 4", {"bulge": 4.0}),
    ("tilted dipole field", {"field": "dipole"}),
    ("RAAN 30 deg", {"raan_deg": 30.0}),
    ("RAAN 60 deg", {"raan_deg": 60.0}),
    ("RAAN 90 deg", {"raan_deg": 90.0}),
    ("RAAN 120 deg", {"raan_deg": 120.0}),
    ("RAAN 150 deg", {"raan_deg": 150.0}),
    ("epoch 2026-06-21 (RAAN 0)", {"epoch": "2026-06-21T00:00:00Z"}),
    ("epoch 2026-12-21 (RAAN 0)", {"epoch": "2026-12-21T00:00:00Z"}),
)


def _deg(v: float) -> str:
    return f"{math.degrees(v):.3f}"


def row(label: str, case: Case, **kw: object) -> str:
    """One line of the table: the best constant moments for the windows 3-30 and 6-30 and the Eq. 23
    moment (linearised), each flown (nonlinear, switched on at the end of orbit 1) and measured."""
    r = responses(case, **kw)  # type: ignore[arg-type]
    before = measure(r, r.base)
    moments = [best_moment(r), best_moment(r, first=6), quadratic_moment(r)]
    flown = responses(case, extra=np.array(moments), **kw)  # type: ignore[arg-type]
    sel = window(r)

    def real_cut(i: int, metric: str = "window", first: int = 3) -> Array:
        return measure(r, r.base, metric, first) / measure(r, flown.parts[f"m{i}"], metric, first)

    beta, apex = case.geometry()
    cells = [label, f"{case.altitude:g}", f"{beta:.0f} / {apex:.0f}", _deg(before[1]),
             _cell(real_cut(0)), _cell(real_cut(1, first=6)), _cell(real_cut(2)), _cell(real_cut(2, first=6)),
             _cell(real_cut(2, "orbit"))]
    err = max(float(np.abs(flown.parts[f"m{i}"][sel, 1] - compensated(r, m)[sel, 1]).max())
              for i, m in enumerate(moments))
    cells.append(f"{math.degrees(err):.3f}")
    return "| " + " | ".join(cells) + " |"


def _cell(c: Array) -> str:
    """``pitch (roll/yaw)`` cut, bold where the issue's three conditions hold (to the 0.5 % the
    linear programme's constraints carry through the nonlinear flight)."""
    ok = c[1] >= 2.0 and c[0] >= 1 / 1.1 - 5e-3 and c[2] >= 1.0 - 5e-3
    text = f"{c[1]:.2f} ({c[0]:.2f}/{c[2]:.2f})"
    return f"**{text}**" if ok else text


HEADER = ("| case | nmi | beta / bulge apex from the plane, deg | pitch half p-p before (orbits 3-30), deg | "
          "best moment: orbits 3-30 | best moment: orbits 6-30 | Eq. 23: orbits 3-30 | Eq. 23: orbits 6-30 | "
          "Eq. 23: per orbit, 3-30 | linearisation error, deg |\n" + "|---" * 10 + "|")


def decomposition_lines(case: Case, **kw: object) -> list[str]:
    """The pitch before and after the Eq. 23 moment, per source, per band of the orbit rate, and
    the switch-on transient (deg)."""
    r = responses(case, parts=True, **kw)  # type: ignore[arg-type]
    m = quadratic_moment(r)
    steady = responses(case, extra=m[None, :], switch=-8.0, **kw)  # type: ignore[arg-type]
    after = compensated(r, m)[:, 1]
    keys = list(bands(r, r.base[:, 1]))
    lines = [(f"{case.altitude:g} nmi: Eq. 23 moment (on the truth) {np.round(m, 2).tolist()} A m^2, "
              f"linearisation error {math.degrees(verify(case, m, r, **kw)):.1e} deg (pitch)"),
             ("| pitch, deg | " + " | ".join(f"amplitude {k}" for k in keys)
              + " | half p-p 3-30 | half p-p 6-30 | orbit-rate amplitude, orbit by orbit | bias drift |"),
             "|---" * (len(keys) + 5) + "|"]

    def line(label: str, v: Array) -> str:
        bb = bands(r, v)
        a1 = orbit_amplitudes(r, v)
        return (f"| {label} | " + " | ".join(_deg(bb[k]) for k in keys) + f" | {_deg(half_pp(v[window(r)]))} | "
                f"{_deg(half_pp(v[window(r, 6)]))} | {_deg(a1.min())}-{_deg(a1.max())} | {_deg(bias_drift(r, v))} |")

    lines.append(line("before compensation", r.base[:, 1]))
    for name in ("eccentricity", "solar", "aerodynamic", "magnetic"):
        lines.append(line(f"  before: {name}", r.parts[name][:, 1]))
    lines.append(line("after (moment on at the end of orbit 1)", after))
    lines.append(line("  after, had the moment been on from the start", steady.parts["m0"][:, 1]))
    lines.append(line("  the switch-on transient (the difference)", after - steady.parts["m0"][:, 1]))
    # the other sources' parts are the same before and after: only the magnetic one changes
    lines.append(line("  after: magnetic + compensating", residual_parts(r, m)["magnetic + compensating"][:, 1]))
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m spacecraft_sim.agena.sweep", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="the scenario rows only")
    ap.add_argument("--no-parts", action="store_true", help="skip the per-source decomposition")
    ap.add_argument("--step", type=float, default=20.0, help="RK4 step, s (20: < 1e-6 deg from 5 s)")
    a = ap.parse_args(argv)
    wall = time.perf_counter()
    kw = {"step": a.step}
    if not a.no_parts:
        for alt in (300.0, 500.0):
            print("\n".join(decomposition_lines(Case(altitude=alt), **kw)), "\n", flush=True)
    print(HEADER, flush=True)
    for alt in (300.0, 500.0):
        for label, changes in SWEEP[:1] if a.quick else SWEEP:
            print(row(label, Case(altitude=alt, **changes), **kw), flush=True)  # type: ignore[arg-type]
    print(f"wall time {time.perf_counter() - wall:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
