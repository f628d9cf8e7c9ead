"""Seed 001's reports: the orbiting electromagnet (Figs. 4-5) and the extensible tether (Eqs. 7-10).

ROS-free: the figures are computed from arrays (a recorded bag read by
:mod:`spacecraft_sim.analysis.bags`, or a plain-loop run), against the notes' closed forms in
:mod:`spacecraft_sim.electromagnet` and :mod:`spacecraft_sim.tether`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import electromagnet as em
from .. import tether as te
from ..constants import DEG, GAUSS

Array = NDArray[np.float64]
KGF_M = 9.80665
"""N m per kilogram-force metre (the note's "kg-m")."""
NOTE_HOLD_KGF_M = 23.0
"""The note's "23 kg-m/rad" for small misalignments."""
NOTE_HOLD_FIELD = 0.7 * GAUSS
"""The field scale behind it: Eq. (1)'s 0.7 G of ``H_yo``."""


# --- the electromagnet ----------------------------------------------------------------------------


@dataclass(frozen=True)
class MagnetReport:
    """The figures of one electromagnet run (SI; angles rad, frequencies rad/s)."""

    t: Array
    psi: Array
    field: Array  # |B|, T, per sample
    psi0: float
    amplitude: float  # largest peak of psi
    amplitude_ratio: float  # largest |peak / psi0 - 1|
    frequency: float  # pi over the mean interval between psi maxima (mean swing frequency)
    natural_frequency: float  # sqrt(M |B| / I1) at the mean |B| of the swings
    pendulum_factor: float  # 2 K(k) / pi at psi0
    swing_ratio_max: float  # largest |swing frequency / (local sqrt(M|B|/I1) / factor) - 1|
    swing_ratio_mean: float  # mean of swing frequency / (local sqrt(M|B|/I1) / factor)
    hold_note_field: float  # M x 0.7 G, N m/rad (the note's 23 kg-m/rad)
    hold_max: float  # M max|B| along the run, N m/rad


def magnet_report(t: Array, x: Array, b_eci: Array, moment: float, inertia: Array, psi0: float) -> MagnetReport:
    """Figures from states ``x`` (N, 7) and fields ``b_eci`` (N, 3) at times ``t``.

    ``moment`` is the signed dipole along body y (A m^2), ``inertia`` the body tensor (the
    transverse ``I1`` is ``inertia[0, 0]``).  A swing's frequency is ``2 pi`` over the time between
    every second maximum of ``psi`` (it peaks at both ends of a swing), compared with the local
    ``sqrt(M |B| / I1)`` at mid-swing, divided by :func:`~spacecraft_sim.electromagnet.pendulum_factor`.
    """
    t, x, b_eci = np.asarray(t, float), np.asarray(x, float), np.asarray(b_eci, float)
    psi = em.misalignment(x, moment, b_eci)
    field = np.linalg.norm(b_eci, axis=1)
    i1 = float(inertia[0, 0])
    osc = em.oscillation(t, psi)
    factor = em.pendulum_factor(psi0)
    start, end = osc.peak_times[:-2], osc.peak_times[2:]
    if start.size == 0:
        raise ValueError("fewer than three maxima of psi: the run is shorter than a swing")
    measured = 2.0 * math.pi / (end - start)
    local = np.sqrt(abs(moment) * np.interp(0.5 * (start + end), t, field) / i1) / factor
    ratio = measured / local
    span = (t >= osc.peak_times[0]) & (t <= osc.peak_times[-1])
    return MagnetReport(
        t=t, psi=psi, field=field, psi0=psi0, amplitude=osc.amplitude,
        amplitude_ratio=float(np.abs(osc.peak_values / psi0 - 1.0).max()) if psi0 > 0 else math.inf,
        frequency=osc.frequency, natural_frequency=em.natural_frequency(moment, float(field[span].mean()), i1),
        pendulum_factor=factor, swing_ratio_max=float(np.abs(ratio - 1.0).max()), swing_ratio_mean=float(ratio.mean()),
        hold_note_field=em.hold_stiffness(moment, NOTE_HOLD_FIELD),
        hold_max=em.hold_stiffness(moment, float(field.max())),
    )


def magnet_text(r: MagnetReport, name: str = "") -> str:
    deg = 1.0 / DEG
    lines = [
        f"# Orbiting electromagnet{': ' + name if name else ''} (seed 001, Cohen and Savet)",
        "",
        f"initial misalignment psi0:  {r.psi0 * deg:.4f} deg (sin psi0 = {math.sin(r.psi0):.5f})",
        (f"oscillation amplitude:      {r.amplitude * deg:.4f} deg (largest peak of psi); "
         f"peaks within {100 * r.amplitude_ratio:.1f} % of psi0") if r.psi0 >= 1.0 * DEG else
        (f"oscillation amplitude:      {r.amplitude * deg:.4f} deg (largest peak of psi) against psi0 "
         f"{r.psi0 * deg:.4f} deg: aligned, it still swings (conclusion 2)"),
        f"swing frequency (mean):     {r.frequency:.5e} rad/s",
        f"sqrt(M |B| / I1):           {r.natural_frequency:.5e} rad/s at the mean |B| = "
        f"{np.mean(r.field) / GAUSS:.4f} G (the note: 3.2e-2 rad/s)",
        f"pendulum factor 2K(k)/pi:   {r.pendulum_factor:.5f} (k = sin(psi0/2)); predicted "
        f"{r.natural_frequency / r.pendulum_factor:.5e} rad/s",
        f"swing by swing:             frequency / (local sqrt(M|B|/I1) / factor) = {r.swing_ratio_mean:.4f} mean, "
        f"{100 * r.swing_ratio_max:.2f} % largest deviation",
        f"inertial hold stiffness:    M x 0.7 G = {r.hold_note_field:.1f} N m/rad = "
        f"{r.hold_note_field / KGF_M:.2f} kgf m/rad "
        f"(the note: {NOTE_HOLD_KGF_M:g} kg-m/rad, {100 * (r.hold_note_field / KGF_M / NOTE_HOLD_KGF_M - 1):+.1f} %); "
        f"M max|B| = {r.hold_max:.1f} N m/rad = {r.hold_max / KGF_M:.2f} kgf m/rad along this run",
        f"  an inertial hold sees psi sweep through every angle each orbit and must supply up to M |B| = "
        f"{r.hold_max:.0f} N m itself",
    ]
    return "\n".join(lines) + "\n"


def magnet_plot(r: MagnetReport, path: str | Path, title: str = "") -> Path:
    """sin(psi) against time, as the note's Figs. 4-5."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(r.t / 60.0, np.sin(r.psi), lw=0.8)
    ax.set_xlabel("time, min")
    ax.set_ylabel("sin psi")
    ax.set_title(title or f"sin psi0 = {math.sin(r.psi0):.5g}", fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def magnet_report_from_bag(path: str | Path) -> tuple[MagnetReport, Any]:
    """The report of a recorded electromagnet run (its scenario from the bag)."""
    from ..scenario import loads
    from .bags import load_run

    run = load_run(path)
    s = loads(run.scenario_text)
    mis = s.spacecraft.initial_misalignment
    if mis is None or "residual_magnetic" not in s.torques or run.b_eci is None:
        raise ValueError(f"{path}: not an electromagnet run (spacecraft.initial_misalignment, "
                         "torques.residual_magnetic and /env/magnetic_field)")
    x = np.hstack((run.q, run.omega))
    moment = float(s.torques["residual_magnetic"].moment[1])
    return magnet_report(run.t, x, run.b_eci, moment, s.spacecraft.inertia, math.asin(mis.sine)), s


# --- the tether ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class TetherReport:
    """The figures of one tether run against Eqs. (7)-(10)."""

    phi: Array  # orbit angle from the start, rad
    sigma: Array
    theta: Array
    sigma_law: Array  # Eq. (7)
    tau_sigma: Array  # recorded command, Eq. (6b)
    theta_set: float
    k_sigma: float
    k_tau: float
    sigma_error: float  # max |sigma / sigma_law - 1|
    theta_error: float  # max |theta - theta_set|, rad
    tau_law_error: float  # max |tau_sigma / (K_tau sigma) - 1|: the controller follows Eq. (8)
    tau_closed_error: float  # max |tau_sigma / (K_tau sigma_law) - 1|: against Eqs. (7)+(8)
    rate_error: float  # max |sigma' / (K_sigma sigma) - 1|, Eq. (10)
    eq9: list[tuple[float, float, float]]  # (sigma level, time reached, Eq. (9) time), s
    direction_rule: int  # quadrant rule at theta_set: -1 reel-in, +1 reel-out
    direction_seen: int  # sign of the length change in the run
    roots: Array  # of the deviation cubic, per radian of orbit
    leaves: list[tuple[float, float, float]]  # (|theta - theta_set| bound rad, phi, sigma) first exceeded
    orbit_rate: float


def tether_report(t: Array, length: Array, angle: Array, length_rate: Array, tension: Array,
                  scenario: Any) -> TetherReport:
    s = scenario
    n, l_max = s.orbit_rate, s.max_length
    t = np.asarray(t, float)
    phi = n * t
    sigma = np.asarray(length, float) / l_max
    theta = np.asarray(angle, float)
    theta_set = s.controller.angle
    k_s, k_t = float(te.k_sigma(theta_set)), float(te.k_tau(theta_set))
    law = te.length_law(phi, sigma[0], theta_set)
    tau = np.asarray(tension, float) / (s.reduced_mass * n * n * l_max)
    d_sigma = np.asarray(length_rate, float) / (l_max * n)
    dev = np.abs(theta - theta_set)
    eq9 = []
    levels = (0.1, 0.3, 0.5, 0.9) if k_s > 0 else (0.9, 0.5, 0.3, 0.1)
    for level in levels:
        if (level - sigma[0]) * k_s <= 0:
            continue
        crossed = np.nonzero((sigma - level) * np.sign(k_s) >= 0)[0]
        if crossed.size == 0 or crossed[0] == 0:
            continue
        j = crossed[0]  # linear between the samples either side of the crossing
        t_reached = float(t[j - 1] + (level - sigma[j - 1]) * (t[j] - t[j - 1]) / (sigma[j] - sigma[j - 1]))
        eq9.append((level, t_reached, float(te.time_to_length(level, sigma[0], theta_set, n))))
    leaves = []
    for bound in (0.05 * DEG, 1.0 * DEG, 10.0 * DEG):
        i = np.nonzero(dev > bound)[0]
        if i.size:
            leaves.append((bound, float(phi[i[0]]), float(sigma[i[0]])))
    change = sigma[-1] - sigma[0]
    return TetherReport(
        phi=phi, sigma=sigma, theta=theta, sigma_law=law, tau_sigma=tau, theta_set=theta_set, k_sigma=k_s, k_tau=k_t,
        sigma_error=float(np.abs(sigma / law - 1.0).max()), theta_error=float(dev.max()),
        tau_law_error=float(np.abs(tau / (k_t * sigma) - 1.0).max()),
        tau_closed_error=float(np.abs(tau / (k_t * law) - 1.0).max()),
        rate_error=float(np.abs(d_sigma / (k_s * sigma) - 1.0).max()),
        eq9=eq9, direction_rule=te.reel_direction(theta_set), direction_seen=int(np.sign(change)) if change else 0,
        roots=te.deviation_roots(theta_set), leaves=leaves, orbit_rate=n,
    )


def tether_text(r: TetherReport, name: str = "") -> str:
    deg = 1.0 / DEG
    word = {-1: "reel-in", 0: "held length", 1: "reel-out"}
    quadrant = int((r.theta_set % (2 * math.pi)) // (0.5 * math.pi)) + 1
    p = float(r.roots.real.max())
    lines = [
        f"# Extensible tether{': ' + name if name else ''} (seed 001, Eades)",
        "",
        f"theta_set {r.theta_set * deg:+.2f} deg (quadrant {quadrant}): K_sigma = {r.k_sigma:+.5f}, "
        f"K_tau = {r.k_tau:.5f}",
        f"quadrant rule (Discussion): {word[r.direction_rule]}; the run: {word[r.direction_seen]} "
        f"(sigma {r.sigma[0]:.4f} -> {r.sigma[-1]:.4f} over {r.phi[-1]:.3f} rad of orbit)"
        + ("" if r.direction_rule == r.direction_seen else "  DIFFERS"),
        "  rule: reel-in only in the first and third quadrants, reel-out in the second and fourth "
        "(45 deg: in, 135: out, 225: in, 315: out)",
        f"Eq. (7)  sigma = sigma0 exp(K_sigma phi):  max |sigma / law - 1| = {r.sigma_error:.3e}",
        f"theta held:                              max |theta - theta_set| = {r.theta_error * deg:.4f} deg",
        f"Eq. (8)  tau_sigma = K_tau sigma:          the commands, max |tau / (K_tau sigma) - 1| = "
        f"{r.tau_law_error:.3e}; "
        f"against Eqs. (7)+(8) in phi: {r.tau_closed_error:.3e}",
        f"Eq. (10) sigma' = K_sigma sigma:           max |sigma' / (K_sigma sigma) - 1| = {r.rate_error:.3e}",
        "Eq. (9)  t = ln(sigma / sigma0) / (K_sigma phi1_dot)  (the printed 1/(K_sigma phi) is the rate):",
    ]
    for level, t_run, t_eq9 in r.eq9:
        lines.append(f"  sigma = {level:.2f}: reached at {t_run:9.1f} s, Eq. (9) {t_eq9:9.1f} s "
                     f"({100 * (t_run / t_eq9 - 1):+.3f} %)")
    if not r.eq9:
        lines.append("  (no level between sigma0 and the end reached)")
    roots = ", ".join(f"{z.real:+.3f}{z.imag:+.3f}i" if abs(z.imag) > 1e-12 else f"{z.real:+.3f}" for z in r.roots)
    stable = p < 0
    lines.append(f"stability of the law (deviation cubic, per radian of orbit): roots {roots}: "
                 + ("stable -- the O(lambda) terms Eqs. (7)-(8) neglect leave O(lambda) errors that decay"
                    if stable else f"UNSTABLE -- deviations grow as exp({p:.3f} phi)"))
    if not stable:
        lines.append("  why: on reel-in K_sigma < 0 and the roots sum to -4 K_sigma > 0; the law is exact only to "
                     "first order in lambda = l / r1, and the neglected terms of Delta^-3 seed a deviation the law "
                     "amplifies")
    for bound, phi_at, sigma_at in r.leaves:
        lines.append(f"  leaves the law by {bound * deg:g} deg at phi = {phi_at:.3f} rad "
                     f"(t = {phi_at / r.orbit_rate:.0f} s, sigma = {sigma_at:.4f})")
    if not r.leaves:
        lines.append("  theta stays within 0.05 deg of theta_set throughout")
    return "\n".join(lines) + "\n"


def tether_plot(r: TetherReport, path: str | Path, title: str = "") -> Path:
    """sigma against the law of Eq. (7), and theta - theta_set, against the orbit angle."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    a.semilogy(r.phi, r.sigma, label="run")  # Eq. (7) is a straight line
    a.semilogy(r.phi, r.sigma_law, "--", label="Eq. (7)")
    a.set_ylabel("sigma = l / l_max")
    a.legend()
    a.grid(alpha=0.3)
    b.plot(r.phi, (r.theta - r.theta_set) / DEG)
    b.set_ylabel("theta - theta_set, deg")
    b.set_xlabel("orbit angle phi, rad")
    b.grid(alpha=0.3)
    a.set_title(title or f"theta_set = {r.theta_set / DEG:g} deg", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def tether_report_from_bag(path: str | Path) -> tuple[TetherReport, Any]:
    """The report of a recorded tether run (``/tether/state``, ``/control/tension``, its scenario)."""
    from ..contract import TENSION_COMMAND, TETHER_STATE
    from ..scenario import loads
    from .bags import read_topics

    msgs, text = read_topics(path, (TETHER_STATE, TENSION_COMMAND))
    s = loads(text)
    if getattr(s, "kind", "") != "tether":
        raise ValueError(f"{path}: not a tether run (kind: tether)")
    state = {ts: m for ts, m in msgs[TETHER_STATE]}
    tension = {ts: m.wrench.force.x for ts, m in msgs[TENSION_COMMAND]}
    stamps = np.array(sorted(set(state) & set(tension)), dtype=np.int64)
    pos = np.array([state[k].position for k in stamps])
    vel = np.array([state[k].velocity for k in stamps])
    return tether_report(stamps * 1e-9, pos[:, 0], pos[:, 1], vel[:, 0], np.array([tension[k] for k in stamps]), s), s
