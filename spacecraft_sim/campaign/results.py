"""The results table of a campaign: one row per sample, appended as each arrives.

``OUT/results.csv`` grows by one line per finished (or failed) sample, flushed and synced at once,
so a campaign killed at any moment keeps every row it had; a line cut short by the kill is dropped
when the campaign resumes.  A sample can have several rows (a failed one redone on resume): the
last one counts.  ``OUT/campaign.json`` holds the spec's fingerprint and the mode, so a restart
with another spec or mode is refused instead of mixing tables.  ``OUT/results.parquet`` is
written from the CSV once the campaign ends (floats are written with ``repr``, so both hold the
same values to the bit).
"""

from __future__ import annotations

import csv
import io
import json
import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np

META = ("sample", "status", "attempts", "mode", "engine", "worker", "wall_s", "error")
OK, FAILED = "ok", "failed"


class ResumeError(RuntimeError):
    """OUT holds another campaign."""


def columns(spec: Any) -> list[str]:
    from .quantities import quantity_names

    return [*META, *(p.name for p in spec.parameters), *quantity_names(spec)]


def numeric_parameter(series: Any) -> np.ndarray:
    """A parameter column as numbers (choice texts as their option index, in order of appearance)."""
    import pandas as pd

    s = pd.Series(series)
    if pd.api.types.is_numeric_dtype(s):
        return s.to_numpy(dtype=float)
    codes, _ = pd.factorize(s)
    return codes.astype(float)


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


class ResultTable:
    """Append-only CSV of one campaign under ``out``."""

    def __init__(self, out: str | Path, spec: Any, mode: str) -> None:
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.csv = self.out / "results.csv"
        self.columns = columns(spec)
        meta = {"name": spec.name, "digest": spec.digest(), "mode": mode, "samples": spec.samples,
                "columns": self.columns}
        info = self.out / "campaign.json"
        if info.exists():
            old = json.loads(info.read_text())
            if old.get("digest") != meta["digest"] or old.get("mode") != mode:
                raise ResumeError(f"{self.out} holds another campaign ({old.get('name')}, mode {old.get('mode')}, "
                                  f"spec {old.get('digest')}); give another --out to start this one")
        else:
            info.write_text(json.dumps(meta, indent=1) + "\n")
        self._repair()
        if not self.csv.exists():
            with self.csv.open("w", newline="") as f:
                csv.writer(f).writerow(self.columns)

    def _repair(self) -> None:
        """Drop a last line cut short by a kill (no trailing newline)."""
        if not self.csv.exists():
            return
        data = self.csv.read_bytes()
        if data and not data.endswith(b"\n"):
            with self.csv.open("r+b") as f:
                f.truncate(data.rfind(b"\n") + 1)

    def append(self, row: dict[str, Any]) -> None:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([_cell(row.get(c)) for c in self.columns])
        with self.csv.open("a", newline="") as f:
            f.write(buf.getvalue())
            f.flush()
            os.fsync(f.fileno())

    def frame(self):  # type: ignore[no-untyped-def]
        """The table as a pandas DataFrame: the last row of each sample, sorted by sample."""
        import pandas as pd

        with warnings.catch_warnings():
            # pandas 3 deprecates float_precision, but its default parser does not read our floats back
            # to the bit (tests/physics/test_campaign_engine.py fails without it): kept until it does
            warnings.filterwarnings("ignore", message=".*float_precision.*")
            df = pd.read_csv(self.csv, float_precision="round_trip", keep_default_na=True,
                             dtype={"error": "string", "worker": "string", "status": "string"})
        return df.drop_duplicates("sample", keep="last").sort_values("sample").reset_index(drop=True)

    def done(self) -> set[int]:
        """Samples with a finished row (failed ones are redone on resume)."""
        df = self.frame()
        return {int(s) for s in df.loc[df["status"] == OK, "sample"]}

    def write_parquet(self) -> Path:
        path = self.out / "results.parquet"
        self.frame().to_parquet(path, index=False)
        return path
