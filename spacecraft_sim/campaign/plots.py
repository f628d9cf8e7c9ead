"""A campaign's figures (matplotlib, PNG): for each plotted quantity a histogram with its 95 % band
and the paper's value, and its scatter against each dispersed parameter; one sensitivity chart
(|Spearman rho| of every plotted quantity with every parameter)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .results import numeric_parameter


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in name)


def write_plots(df: Any, spec: Any, names: list[str], stats: dict[str, Any], rho: dict[str, dict[str, float]],
                folder: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    params = list(spec.parameters)
    for q in names:
        y = df[q].to_numpy(dtype=float)
        fin = np.isfinite(y)
        fig, axes = plt.subplots(1, 1 + len(params), figsize=(3.2 * (1 + len(params)), 3.0), squeeze=False)
        ax = axes[0, 0]
        if fin.any():
            ax.hist(y[fin], bins=min(30, max(5, int(math.sqrt(fin.sum())))), color="C0", alpha=0.8)
        s = stats[q]
        if not math.isnan(s.p2_5):
            ax.axvspan(s.p2_5, s.p97_5, color="C0", alpha=0.12, label="95 % band")
        if not math.isnan(s.paper):
            ax.axvline(s.paper, color="C3", lw=1.5, label="paper")
        ax.set_xlabel(q)
        ax.set_ylabel("samples")
        ax.legend(fontsize=7)
        for k, p in enumerate(params, start=1):
            x = numeric_parameter(df[p.name])
            a = axes[0, k]
            a.scatter(x[fin], y[fin], s=6, alpha=0.7)
            r = rho.get(q, {}).get(p.name, math.nan)
            a.set_title(f"rho {r:+.2f}" if not math.isnan(r) else "", fontsize=8)
            a.set_xlabel(f"{p.name}" + (f", {p.unit}" if p.unit else ""))
        fig.tight_layout()
        path = folder / f"{_safe(q)}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    if params and names:
        m = np.array([[abs(rho[q].get(p.name, math.nan)) for p in params] for q in names])
        fig, ax = plt.subplots(figsize=(1.2 * len(params) + 3, 0.25 * len(names) + 1.5))
        im = ax.imshow(m, vmin=0, vmax=1, cmap="viridis", aspect="auto")
        ax.set_xticks(range(len(params)), [p.name for p in params], rotation=30, ha="right", fontsize=8)
        ax.set_yticks(range(len(names)), names, fontsize=7)
        fig.colorbar(im, label="|Spearman rho|")
        ax.set_title("sensitivity ranking")
        fig.tight_layout()
        path = folder / "sensitivity.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    return written
