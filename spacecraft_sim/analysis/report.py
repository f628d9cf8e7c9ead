"""The deviation report of seed 000, from bags: Tables 2 and 3, the additive property, prediction
times, spin-rate change, momentum precession, and figures.

``write_report(bags, out, reference="untorqued")`` reads every bag (any recorded run holding the
documented topics), aligns them on simulated time, differences each against the reference and
writes ``OUT/report.md``, ``OUT/table2.csv``, ``OUT/table3.csv`` and ``OUT/figures/*.png``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..constants import ARCSEC, FT_LBF, RPM
from .bags import RecordedRun, align, load_run
from .deviations import (
    CONVENTIONS,
    PAPER_SUSPECT,
    PAPER_TABLE2,
    PAPER_TABLE3,
    PAPER_TIMES_MIN,
    Deviations,
    additive_residual,
    deviations,
    in_convention,
    momentum_precession,
    prediction_time,
    ripple_periods,
    spin_averaged,
    spin_rate_change,
    table,
    to_csv,
    to_markdown,
)

PAPER_ORDER = ("residual_magnetic", "eddy_current", "gravity_gradient", "aerodynamic", "solar_pressure")
"""Seed 000's numbering 1-5 of the torques."""
PAPER_NAME = {"solar_pressure": "solar"}
COMBO_PAPER_NAME = {
    "residual_magnetic+eddy_current": "sum_1_2",
    "residual_magnetic+eddy_current+solar_pressure": "sum_1_2_5",
}

CONVENTION_TEXT = {
    "paper": "phi and psi are read in seed 000's inertial frame, the project's eci turned 180 deg about "
             "X (its Y, Z = eci -Y, -Z): every delta-phi and delta-psi is the native one negated, "
             "delta-theta unchanged (docs/table2.md: the one reading that gives the paper's delta-phi "
             "signs of every column together)",
    "native": "phi and psi are read in the project's eci frame (Z to the pole)",
}

CONVENTION_NOTES = """\
- Angles are seed 000's 3-1-2 sequence from inertial to body: psi about the inertial Z axis,
  phi about the first-displaced x axis, theta about the second-displaced y axis (the spin axis).
- Every deviation is **run minus untorqued reference**, on the same simulated-time grid, in arcsec
  (a spin decay is a negative delta-theta, as in the paper).
- "sum of singles" is the sum of each torque's deviation alone (the paper's "Sum, 1-5"); the
  additive residual is max |total - sum of singles| over the run.
- Prediction time: the first time at which a reduced model (a combination run, and the sum of its
  singles) departs from the all-torque run by more than the tolerance in delta-theta or delta-phi.
- Momentum precession: angle between the inertial angular-momentum vectors of run and reference.
"""


def _paper_name(name: str) -> str:
    return PAPER_NAME.get(name, name)


def write_report(
    bags: dict[str, Path],
    out: str | Path,
    *,
    reference: str = "untorqued",
    tolerance_arcsec: float = 14.0,
    scenario_path: str | Path | None = None,
    convention: str = "paper",
) -> Path:
    """Write ``OUT/report.md`` (and CSVs, figures) for ``bags`` (name -> path); ``convention``
    (:data:`~spacecraft_sim.analysis.deviations.CONVENTIONS`) is how phi and psi are read."""
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    names = list(bags)
    runs = {n: load_run(bags[n]) for n in names}
    _, aligned = align([runs[n] for n in names])
    runs = dict(zip(names, aligned, strict=True))
    ref = runs[reference]
    inertia = _inertia(ref)
    t = ref.t
    devs: dict[str, Deviations] = {}
    for n, r in runs.items():
        if n != reference:
            devs[n] = in_convention(deviations(t, r.q, ref.q), convention)
    periods = ripple_periods(inertia, float(ref.omega[0, 1])) if abs(ref.omega[0, 1]) > 0 else ()
    smooth = {n: spin_averaged(d, periods) for n, d in devs.items()}
    singles = [n for n in PAPER_ORDER if n in devs] + [
        n for n in devs if n not in PAPER_ORDER and "+" not in n and n != "total"
    ]
    lines = [f"# Attitude deviations against the untorqued twin ({reference})", ""]
    scenario_line = _scenario_line(ref)
    if scenario_line:
        lines += [scenario_line, ""]
    lines += ["## Conventions", "", f"**Convention printed: {convention}** -- {CONVENTION_TEXT[convention]} "
              f"(`--convention {'native' if convention == 'paper' else 'paper'}` for the other).", "",
              CONVENTION_NOTES, f"Runs: {', '.join(names)}; {len(t)} samples, "
              f"{t[-1] / 60:.1f} min.", ""]

    # --- Table 2 ------------------------------------------------------------------------------
    t2 = {_paper_name(n): devs[n] for n in singles}
    if "total" in devs:
        t2["total"] = devs["total"]
    sum_singles = None
    if singles:
        sum_singles = devs[singles[0]]
        for n in singles[1:]:
            sum_singles = sum_singles + devs[n]
        t2["sum_1_5"] = sum_singles
    times = [m for m in PAPER_TIMES_MIN if m * 60 <= t[-1] + 1e-9] or [t[-1] / 60]
    rows2 = table(t2, times)
    lines += ["## Table 2: each torque, the total, the sum of singles (arcsec)", "",
              to_markdown(rows2, paper=PAPER_TABLE2), ""]
    lines += _difference_block(rows2, PAPER_TABLE2, times)
    to_csv(rows2, out / "table2.csv")
    s2 = {_paper_name(n): smooth[n] for n in singles}
    if "total" in smooth:
        s2["total"] = smooth["total"]
    if sum_singles is not None:
        s2["sum_1_5"] = spin_averaged(sum_singles, periods)
    rows2s = table(s2, times)
    if periods:
        lines += ["### The same, spin-averaged", "",
                  f"Centred running means over the spin period ({periods[0]:.2f} s) and the coning period "
                  f"({periods[1]:.2f} s): the ripple the paper's 5-min samples caught at random phases "
                  "(its eddy-current delta-phi column) removed, the trends kept.", "",
                  to_markdown(rows2s, paper=PAPER_TABLE2), ""]
    lines += comparison_block(dict(t2), dict(s2), times)

    # --- Table 3: combinations --------------------------------------------------------------------
    combos = [n for n in devs if "+" in n]
    if combos or "total" in devs:
        t3: dict[str, Deviations] = {}
        for c in combos:
            parts = [devs[p] for p in c.split("+") if p in devs]
            if len(parts) == len(c.split("+")):
                acc = parts[0]
                for p in parts[1:]:
                    acc = acc + p
                t3[COMBO_PAPER_NAME.get(c, c)] = acc
            t3[f"{c} (run)"] = devs[c]
        if "total" in devs:
            t3["total"] = devs["total"]
        rows3 = table(t3, times)
        lines += ["## Table 3: combinations against the total (arcsec)", "",
                  "Columns `sum_*` add the single-torque runs (the paper's Table 3); `(run)` columns are "
                  "runs with that combination together.", "", to_markdown(rows3, paper=PAPER_TABLE3), ""]
        to_csv(rows3, out / "table3.csv")

    # --- Additive property and prediction times -----------------------------------------------
    if "total" in devs and len(singles) > 1:
        res = additive_residual(devs["total"], [devs[n] for n in singles])
        lines += ["## Additive property", "",
                  "max over the run of |total - sum of singles|, arcsec (the paper: 1.1 in delta-theta, "
                  "1.0 in delta-phi, 0.5 in delta-psi over 45 min):", "",
                  "| angle | max residual |", "|---|---:|"]
        lines += [f"| {a} | {v:.3f} |" for a, v in res.items()] + [""]
    if "total" in devs:
        lines += [f"## Prediction time (tolerance {tolerance_arcsec:g} arcsec, delta-theta or delta-phi)", "",
                  "| model | run | sum of its singles |", "|---|---:|---:|"]
        for c in combos + singles:
            run_t = prediction_time(devs[c], devs["total"], tolerance_arcsec * ARCSEC)
            parts = [devs[p] for p in c.split("+") if p in devs]
            sum_t = math.nan
            if "+" in c and len(parts) == len(c.split("+")):
                acc = parts[0]
                for p in parts[1:]:
                    acc = acc + p
                sum_t = prediction_time(acc, devs["total"], tolerance_arcsec * ARCSEC)
            lines.append(f"| {c} | {_minutes(run_t)} | {_minutes(sum_t)} |")
        lines.append("")

    # --- Spin rate and momentum -----------------------------------------------------------------
    lines += ["## Spin-rate change and angular-momentum precession at the end", "",
              "| run | delta spin rate, rpm | H precession, arcsec |", "|---|---:|---:|"]
    for n, r in runs.items():
        if n == reference:
            continue
        dw = spin_rate_change(r.omega, ref.omega)[-1] / RPM
        prec = momentum_precession(r.q, r.omega, inertia, ref.q, ref.omega)[-1] / ARCSEC
        lines.append(f"| {n} | {dw:+.3e} | {prec:.2f} |")
    lines.append("")

    # --- Figures --------------------------------------------------------------------------------
    figures = _figures(runs, devs, reference, out / "figures", smooth)
    if figures:
        lines += ["## Figures", ""] + [f"![{f.stem}](figures/{f.name})" for f in figures] + [""]

    if scenario_path is not None:
        assumed = [ln.strip() for ln in Path(scenario_path).read_text().splitlines()
                   if "ASSUMED" in ln or "FITTED" in ln]
        if assumed:
            lines += ["## Assumptions that differ from or go beyond the paper", "",
                      f"From `{scenario_path}` (each line marked ASSUMED or FITTED there; the reasons are in the "
                      "README, 'What the ARRS scenario assumes'):", ""]
            lines += [f"- `{ln}`" for ln in assumed] + [""]
    lines += ["## Where the paper's printed values are suspect", ""]
    lines += [f"- {k[0]} {k[1]} {k[2]} at {k[3]} min: {v}" for k, v in PAPER_SUSPECT.items()] + [""]
    report = out / "report.md"
    report.write_text("\n".join(lines))
    return report


STATUS: dict[tuple[str, str], tuple[str, str]] = {
    ("d_theta", "residual_magnetic"): ("predicted", ""),
    ("d_phi", "residual_magnetic"): ("predicted", ""),
    ("d_theta", "eddy_current"): ("fitted", "time of day: least squares over 5..45 min"),
    ("d_phi", "eddy_current"): ("predicted", "coning ripple of +-40 arcsec: compare spin-averaged"),
    ("d_theta", "gravity_gradient"): ("fitted", "tilt azimuth: least squares with GG delta-phi"),
    ("d_phi", "gravity_gradient"): ("fitted", "tilt azimuth: least squares with GG delta-theta"),
    ("d_theta", "aerodynamic"): ("predicted", "C fitted to the paper's 3.0e-6 ft-lb peak, not to this"),
    ("d_phi", "aerodynamic"): ("predicted", "C fitted to the paper's 3.0e-6 ft-lb peak, not to this"),
    ("d_theta", "solar"): ("fitted at 45 min", "panel cant; 5..40 min predicted (the t^2 shape)"),
    ("d_phi", "solar"): ("predicted", "torque magnitude set to the paper's 2.75e-6 ft-lb"),
    ("d_theta", "total"): ("predicted", "holds the fitted columns"),
    ("d_phi", "total"): ("predicted", "holds the fitted columns"),
    ("d_theta", "sum_1_5"): ("predicted", "holds the fitted columns"),
    ("d_phi", "sum_1_5"): ("predicted", "holds the fitted columns"),
    ("d_theta", "sum_1_2"): ("predicted", "Table 3; holds the fitted eddy column"),
    ("d_phi", "sum_1_2"): ("predicted", "Table 3"),
    ("d_theta", "sum_1_2_5"): ("predicted", "Table 3; holds the fitted eddy and solar columns"),
    ("d_phi", "sum_1_2_5"): ("predicted", "Table 3"),
}
"""Seed 000's Table 2 and 3 columns (angle, column): whether the project's number is *fitted* (an
unknown was chosen to match it) or *predicted* (no unknown was chosen on it), and why
(``scenarios/arrs.yaml``, ``docs/table2.md``)."""


def status(angle: str, column: str, minute: float) -> str:
    """``fitted`` or ``predicted`` for one entry of :data:`STATUS` (the solar delta-theta is fitted
    at 45 min only)."""
    label = STATUS.get((angle, column), ("predicted", ""))[0]
    if label == "fitted at 45 min":
        return "fitted" if minute == 45 else "predicted"
    return label


def comparison_block(raw: dict[str, Deviations], avg: dict[str, Deviations], times: list[float]) -> list[str]:
    """Every Table 2 and Table 3 column against the paper: at 45 min (one table), then at each 5-min
    mark; raw samples (as the paper's) and spin-averaged, the difference of each from the paper and
    whether it is fitted or predicted.  ``raw``/``avg``: deviations by the paper's column names."""
    for d in (raw, avg):
        if all(k in d for k in ("residual_magnetic", "eddy_current")):
            d.setdefault("sum_1_2", d["residual_magnetic"] + d["eddy_current"])
            if "solar" in d:
                d.setdefault("sum_1_2_5", d["sum_1_2"] + d["solar"])
    papers = {**{k: PAPER_TABLE2 for k in PAPER_TABLE2["d_theta"]}, "sum_1_2": PAPER_TABLE3,
              "sum_1_2_5": PAPER_TABLE3}
    cols = [c for c in papers if c in raw]
    marks = [m for m in times if m in PAPER_TIMES_MIN]
    if not cols or not marks:
        return []
    r = {c: raw[c].at(np.array(marks) * 60.0) for c in cols}
    a = {c: avg[c].at(np.array(marks) * 60.0) for c in cols}

    def row(c: str, ang: str, k: int) -> str | None:
        m = marks[k]
        pv = papers[c][ang][c][PAPER_TIMES_MIN.index(m)]
        if math.isnan(pv):
            return None
        ours, sm = r[c][ang][k] / ARCSEC, a[c][ang][k] / ARCSEC
        rel = f"{(sm - pv) / abs(pv):+.1%}" if abs(pv) >= 1.0 else ""
        note = STATUS.get((ang, c), ("", ""))[1]
        return (f"| {c} | {ang} | {m:g} | {pv:+.2f} | {ours:+.2f} | {sm:+.2f} | {ours - pv:+.2f} | "
                f"{sm - pv:+.2f} | {rel} | {status(ang, c, m)} | {note} |")

    head = ["| column | angle | t, min | paper | ours | ours, spin-averaged | ours - paper | "
            "averaged - paper | (averaged - paper) / paper | fitted or predicted | why |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    last = len(marks) - 1
    out = ["## Paper against project: fitted and predicted", "",
           "*Fitted*: an open unknown was chosen to match that number; *predicted*: no unknown was "
           "chosen on it.  The paper's entries are raw 5-min samples; the spin-averaged column removes "
           "the spin and coning ripple.", "", f"At {marks[last]:g} min (Table 3's delta-phi at the last "
           "time it prints):", ""] + head
    for ang in ("d_theta", "d_phi"):
        for c in cols:
            k = last
            while k > 0 and math.isnan(papers[c][ang][c][PAPER_TIMES_MIN.index(marks[k])]):
                k -= 1
            line = row(c, ang, k)
            if line:
                out.append(line)
    out += ["", "Every 5-min mark:", ""] + head
    for ang in ("d_theta", "d_phi"):
        for c in cols:
            out += [ln for ln in (row(c, ang, k) for k in range(len(marks))) if ln]
    return out + [""]


def _difference_block(rows, paper, times) -> list[str]:  # type: ignore[no-untyped-def]
    lines = ["Differences from the paper at the last time, arcsec (ours - paper):", ""]
    last = rows[-1]
    if last.time_min not in PAPER_TIMES_MIN:
        return []
    i = list(PAPER_TIMES_MIN).index(last.time_min)
    lines += ["| column | delta-theta | delta-phi |", "|---|---:|---:|"]
    for name in last.d_theta:
        if name in paper["d_theta"]:
            dt = last.d_theta[name] - paper["d_theta"][name][i]
            dp = last.d_phi[name] - paper["d_phi"][name][i] if name in paper["d_phi"] else math.nan
            lines.append(f"| {name} | {dt:+.1f} | {dp:+.1f} |")
    return lines + [""]


def _minutes(t_s: float) -> str:
    if math.isnan(t_s):
        return ""
    return "beyond the run" if math.isinf(t_s) else f"{t_s / 60:.1f} min"


def _inertia(run: RecordedRun) -> np.ndarray:
    if run.scenario_text:
        from ..scenario import loads

        try:
            return loads(run.scenario_text).spacecraft.inertia
        except Exception:  # a user's bag with another scenario format: fall back below
            pass
    return np.eye(3)


def _scenario_line(run: RecordedRun) -> str:
    if not run.scenario_text:
        return ""
    from ..scenario import loads

    try:
        s = loads(run.scenario_text)
    except Exception:
        return ""
    return (f"Scenario `{s.name}`: epoch {s.epoch}, step {s.step:g} s, RK4 integration step "
            f"{s.step / s.integration_substeps:g} s, field {s.environment.magnetic_field}.")


def _figures(runs: dict[str, RecordedRun], devs: dict[str, Deviations], reference: str, folder: Path,
             smooth: dict[str, Deviations] | None = None) -> list[Path]:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    out = []
    # Each torque's body components and magnitude (the paper's Figs. 2-8), from its single run.
    for name, run in runs.items():
        for source, tau in run.torques.items():
            if source != name:
                continue
            fig, ax = plt.subplots(figsize=(8, 4))
            tt = run.t / 60
            for k, lab in enumerate("xyz"):
                ax.plot(tt, tau[:, k] / FT_LBF, lw=0.6, label=f"T{lab}")
            ax.plot(tt, np.linalg.norm(tau, axis=1) / FT_LBF, "k", lw=0.8, label="|T|")
            ax.set_xlabel("time, min")
            ax.set_ylabel("torque, ft-lb (body axes)")
            ax.set_title(f"{source} torque")
            ax.legend(loc="upper right", fontsize=8)
            fig.tight_layout()
            path = folder / f"torque_{source}.png"
            fig.savefig(path, dpi=110)
            plt.close(fig)
            out.append(path)
    # Deviations: one panel per torque and the total, the raw curve, the spin-averaged one over it
    # and the paper's 5-min values as markers (seed 000's Table 2), one figure per angle.
    panels = [n for n in (*PAPER_ORDER, "total") if n in devs] + [
        n for n in devs if n not in PAPER_ORDER and n != "total" and "+" not in n]
    if panels:
        paper_t = np.array(PAPER_TIMES_MIN, dtype=float)
        for a, label in (("d_theta", "delta-theta"), ("d_phi", "delta-phi"), ("d_psi", "delta-psi")):
            ncol = 2
            nrow = (len(panels) + ncol - 1) // ncol
            fig, axes = plt.subplots(nrow, ncol, figsize=(10, 2.6 * nrow), sharex=True, squeeze=False)
            for ax, name in zip(axes.flat, panels, strict=False):
                d = devs[name]
                ax.plot(d.t / 60, d.angle(a) / ARCSEC, color="0.7", lw=0.5, label="raw")
                if smooth is not None and name in smooth:
                    ax.plot(d.t / 60, smooth[name].angle(a) / ARCSEC, color="C0", lw=1.4, label="spin-averaged")
                pv = PAPER_TABLE2.get(a, {}).get(_paper_name(name))
                if pv is not None:
                    ax.plot(paper_t, pv, "o", color="C3", ms=4, label="paper, Table 2")
                ax.set_title(name, fontsize=9)
                ax.grid(alpha=0.3)
                ax.set_ylabel(f"{label}, arcsec", fontsize=8)
            for ax in axes.flat[len(panels):]:
                ax.set_visible(False)
            for ax in axes[-1]:
                ax.set_xlabel("time, min")
            axes.flat[0].legend(fontsize=7)
            fig.suptitle(f"{label} against {reference}")
            fig.tight_layout()
            path = folder / f"deviations_{a}.png"
            fig.savefig(path, dpi=110)
            plt.close(fig)
            out.append(path)
    return out
