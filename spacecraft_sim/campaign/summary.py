"""A campaign's statistics: per quantity the mean, sigma, percentiles and the 95 % band (with the
paper's value against it where there is one), the fraction meeting each criterion, and the
sensitivity ranking (Spearman's rank correlation of each quantity with each dispersed parameter).

Statistics use the samples whose row is ``ok``; mean, sigma (``ddof=1``) and percentiles (numpy's
linear interpolation) are over the finite values, and ``n_inf`` counts the others (a run that never
settles has ``settling_time = inf``).  The 95 % band is the 2.5th to 97.5th percentile.  A
criterion's fraction is over every ok sample (inf and NaN fail it), with its 95 % Clopper-Pearson
interval.
"""

from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .quantities import paper_value, quantity_names
from .results import OK, numeric_parameter

PERCENTILES = (2.5, 50.0, 97.5)


@dataclass(frozen=True)
class Stats:
    name: str
    n: int
    n_inf: int
    mean: float
    std: float
    p2_5: float
    p50: float
    p97_5: float
    lo: float
    hi: float
    paper: float = math.nan

    @property
    def inside(self) -> bool | None:
        """The paper's value within the 95 % band (None where the paper has none)."""
        if math.isnan(self.paper):
            return None
        return bool(self.p2_5 <= self.paper <= self.p97_5)


def stats(name: str, values: Any, paper: float = math.nan) -> Stats:
    x = np.asarray(values, dtype=float)
    x = x[~np.isnan(x)]
    f = x[np.isfinite(x)]
    if f.size == 0:
        nan = math.nan
        return Stats(name, 0, int(x.size), nan, nan, nan, nan, nan, nan, nan, paper)
    p = np.percentile(f, PERCENTILES)
    return Stats(name, int(f.size), int(x.size - f.size), float(f.mean()),
                 float(f.std(ddof=1)) if f.size > 1 else math.nan, float(p[0]), float(p[1]), float(p[2]),
                 float(f.min()), float(f.max()), paper)


@dataclass(frozen=True)
class Fraction:
    name: str
    description: str
    k: int
    n: int
    ci: tuple[float, float]

    @property
    def value(self) -> float:
        return self.k / self.n if self.n else math.nan


def fraction(name: str, criterion: Any, values: Any) -> Fraction:
    from scipy.stats import binomtest

    ok = criterion.holds(np.asarray(values, dtype=float))
    k, n = int(ok.sum()), int(ok.size)
    ci = binomtest(k, n).proportion_ci(0.95) if n else None
    return Fraction(name, criterion.describe(), k, n, (ci.low, ci.high) if ci else (math.nan, math.nan))


def sensitivity(df: Any, spec: Any, names: list[str]) -> dict[str, dict[str, float]]:
    """Quantity -> parameter -> Spearman rho (NaN where a column is constant or too short)."""
    from scipy.stats import spearmanr

    out: dict[str, dict[str, float]] = {}
    for q in names:
        y = df[q].to_numpy(dtype=float)
        row = {}
        for p in spec.parameters:
            x = numeric_parameter(df[p.name])
            sel = np.isfinite(y) & np.isfinite(x)
            if sel.sum() < 3 or np.ptp(x[sel]) == 0 or np.ptp(y[sel]) == 0:
                row[p.name] = math.nan
                continue
            row[p.name] = float(spearmanr(x[sel], y[sel]).statistic)
        out[q] = row
    return out


def plotted(spec: Any, names: list[str], limit: int = 40) -> list[str]:
    return [n for n in names if any(fnmatch.fnmatchcase(n, pat) for pat in spec.plots)][:limit]


def _g(v: float) -> str:
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.4g}"


def write_summary(table: Any, spec: Any, plots: bool = True) -> Path:
    """``OUT/summary.md`` and ``OUT/summary.csv`` (and ``OUT/plots/``); returns the Markdown file."""
    import pandas as pd

    df = table.frame()
    ok = df[df["status"] == OK]
    failed = df[df["status"] != OK]
    names = quantity_names(spec)
    all_stats = [stats(q, ok[q], paper_value(q)) for q in names]
    pd.DataFrame([{**s.__dict__, "inside": s.inside} for s in all_stats]).to_csv(
        table.out / "summary.csv", index=False)
    modes = ", ".join(sorted(set(df["mode"].astype(str)))) if len(df) else "-"
    lines = [f"# Campaign {spec.name}", "",
             (f"{len(ok)} of {spec.samples} samples finished, {len(failed)} failed; runs: {modes} "
              f"({'recorded node graph' if modes == 'graph' else 'plain loop, the same physics as the graph'}); "
              f"seed {spec.seed}; base {Path(spec.base_path).name}."), "",
             "| quantity | n | not finite | mean | sigma | 2.5 % | median | 97.5 % | paper | paper in 95 % band |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|:---:|"]
    for s in all_stats:
        inside = "" if s.inside is None else ("yes" if s.inside else "**no**")
        lines.append(f"| {s.name} | {s.n} | {s.n_inf} | {_g(s.mean)} | {_g(s.std)} | {_g(s.p2_5)} | {_g(s.p50)} "
                     f"| {_g(s.p97_5)} | {_g(s.paper)} | {inside} |")
    if spec.criteria:
        lines += ["", "| criterion | fraction | 95 % interval | samples |", "|---|---:|---:|---:|"]
        for cname, c in spec.criteria.items():
            fr = fraction(cname, c, ok[c.quantity])
            lines.append(f"| {cname} ({fr.description}) | {fr.value:.3f} | {fr.ci[0]:.3f}-{fr.ci[1]:.3f} "
                         f"| {fr.k} / {fr.n} |")
    shown = plotted(spec, names)
    if spec.parameters and len(ok) >= 3:
        rho = sensitivity(ok, spec, shown)
        lines += ["", ("Sensitivity: Spearman's rank correlation of each quantity with each parameter "
                       "(the parameters ranked by |rho|):"), "",
                  "| quantity | " + " | ".join(p.name for p in spec.parameters) + " | ranking |",
                  "|---|" + "---:|" * len(spec.parameters) + "---|"]
        for q in shown:
            r = rho[q]
            rank = sorted((p for p in r if not math.isnan(r[p])), key=lambda p: -abs(r[p]))
            lines.append(f"| {q} | " + " | ".join(f"{r[p.name]:+.2f}" if not math.isnan(r[p.name]) else ""
                                                   for p in spec.parameters) + f" | {' > '.join(rank)} |")
        if plots:
            from .plots import write_plots

            write_plots(ok, spec, shown, dict(zip(names, all_stats, strict=True)), rho, table.out / "plots")
    if len(failed):
        lines += ["", "Failed samples:", ""] + [f"- {int(r['sample'])}: {r['error']}" for _, r in failed.iterrows()]
    path = table.out / "summary.md"
    path.write_text("\n".join(lines) + "\n")
    return path
