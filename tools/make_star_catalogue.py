"""Generate ``spacecraft_sim/data/bright_stars.csv`` from PyEphem's bright-star database.

Build-time tool only (``pip install ephem``); the simulator reads the CSV and never imports ephem.

Source: ``ephem.stars.db`` of PyEphem (https://pypi.org/project/ephem/), "A Catalog of 115 Bright
Stars": Hipparcos Catalogue (ESA 1997, CDS I/239) positions propagated by their proper motions from the
catalogue epoch J1991.25 to J2000.0, ICRS/J2000 axes, Johnson V magnitudes (Hipparcos field H5), names
from the IAU Catalog of Star Names.  Entries that PyEphem lists twice under two names (Adara/Adhara,
Agena/Hadar, ...) are merged; the IAU name is kept and the other one goes to ``aliases``.

Usage::

    python tools/make_star_catalogue.py [--output spacecraft_sim/data/bright_stars.csv]
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

# Names PyEphem gives twice for the same star -> the IAU-CSN name that we keep.
PREFERRED = {
    "Adara": "Adhara",
    "Agena": "Hadar",
    "Albereo": "Albireo",
    "Alcaid": "Alkaid",
    "Sirrah": "Alpheratz",
    "Etamin": "Eltanin",
    "Formalhaut": "Fomalhaut",
    "Gienah Corvi": "Gienah",
}

HEADER = ("id", "name", "ra_deg", "dec_deg", "vmag", "aliases")


def build_rows() -> list[tuple]:
    import ephem
    import ephem.stars

    by_position: dict[tuple[float, float], dict] = {}
    for line in ephem.stars.db.splitlines():
        if not line.strip():
            continue
        body = ephem.readdb(line)
        if abs(float(body._epoch) - float(ephem.J2000)) > 1e-9:
            raise RuntimeError(f"{body.name}: epoch {body._epoch} is not J2000")
        name = line.split(",", 1)[0]
        vmag = float(line.rsplit(",", 1)[1])
        key = (round(float(body._ra), 12), round(float(body._dec), 12))
        entry = by_position.setdefault(
            key, {"ra": math.degrees(body._ra), "dec": math.degrees(body._dec), "vmag": vmag, "names": []}
        )
        entry["names"].append(name)

    rows = []
    for entry in by_position.values():
        names = sorted(set(entry["names"]))
        if len(names) > 1:
            preferred = {PREFERRED.get(n, n) for n in names}
            if len(preferred) != 1:
                raise RuntimeError(f"no preferred name among {names}")
            name = preferred.pop()
        else:
            name = names[0]
        aliases = ";".join(n for n in names if n != name)
        rows.append((name, entry["ra"], entry["dec"], entry["vmag"], aliases))
    rows.sort(key=lambda r: r[0])
    return [(i + 1, *r) for i, r in enumerate(rows)]


def main(argv: list[str] | None = None) -> None:
    default = Path(__file__).resolve().parent.parent / "spacecraft_sim" / "data" / "bright_stars.csv"
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=default)
    args = parser.parse_args(argv)
    rows = build_rows()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    with args.output.open("w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(HEADER)
        for sid, name, ra, dec, vmag, aliases in rows:
            writer.writerow((sid, name, f"{ra:.8f}", f"{dec:.8f}", f"{vmag:.2f}", aliases))
    print(f"wrote {len(rows)} stars to {args.output}")


if __name__ == "__main__":
    main()
