"""Deviation campaign: the untorqued twin, each torque alone, all together and the combinations,
each as a recorded node-graph run, in parallel up to the machine's cores.

Every run is ``spacecraft-sim run`` in a child process on a scenario variant (the same file with
a subset of ``torques``), so each takes its own ROS domain and writes its own bag:
``OUT/bags/<run>``; the variants are kept in ``OUT/scenarios/<run>.yaml``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

import yaml

UNTORQUED = "untorqued"
TOTAL = "total"
PAPER_COMBOS = (
    ("residual_magnetic", "eddy_current"),  # Table 3, "Sum, 1 + 2"
    ("residual_magnetic", "eddy_current", "solar_pressure"),  # "Sum, 1 + 2 + 5"
)


def combo_name(sources: tuple[str, ...] | list[str]) -> str:
    return "+".join(sources)


def plan(scenario_data: dict, combos: list[tuple[str, ...]] = ()) -> dict[str, tuple[str, ...]]:
    """Run name -> torque sources: untorqued, each alone, total, the paper's and the user's combos."""
    sources = tuple(scenario_data.get("torques") or {})
    runs: dict[str, tuple[str, ...]] = {UNTORQUED: ()}
    for s in sources:
        runs[s] = (s,)
    runs[TOTAL] = sources
    for combo in [*PAPER_COMBOS, *combos]:
        missing = [s for s in combo if s not in sources]
        if missing and combo in PAPER_COMBOS:
            continue  # a paper combination needs sources this scenario does not run
        if missing:
            raise ValueError(f"--combo {combo_name(combo)}: {', '.join(missing)} not among the scenario's torques "
                             f"({', '.join(sources)})")
        if len(combo) > 1 and tuple(combo) != sources:
            runs[combo_name(combo)] = tuple(combo)
    return runs


def run_campaign(
    scenario_path: str | Path,
    out: str | Path,
    *,
    combos: list[tuple[str, ...]] = (),
    jobs: int | None = None,
    layout: str = "single",
    duration: float | None = None,
    progress: bool = True,
) -> dict[str, Path]:
    """Run every planned run (skipping those whose bag exists already); returns run -> bag."""
    from tqdm import tqdm

    out = Path(out)
    (out / "scenarios").mkdir(parents=True, exist_ok=True)
    (out / "bags").mkdir(exist_ok=True)
    data = yaml.safe_load(Path(scenario_path).read_text())
    if duration is not None:
        data["duration"] = f"{duration} s"
    runs = plan(data, list(combos))
    todo = {}
    bags = {}
    for name, sources in runs.items():
        variant = dict(data)
        variant["torques"] = {s: data["torques"][s] for s in sources}
        variant["name"] = f"{data.get('name', 'run')}-{name}"
        path = out / "scenarios" / f"{name}.yaml"
        path.write_text(yaml.safe_dump(variant, sort_keys=False))
        bags[name] = out / "bags" / name
        if not (bags[name] / "metadata.yaml").exists():
            todo[name] = path
    if todo:
        from spacecraft_sim.scenario import loads
        from spacecraft_sim.torques import warm_up

        warm_up(loads(yaml.safe_dump(data)))  # the pressure-torque tables, once, before the parallel runs
    jobs = jobs or max(1, os.cpu_count() or 1)
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    failures = []
    with ThreadPoolExecutor(max_workers=jobs) as pool, tqdm(
        total=len(todo), unit="run", disable=None if progress else True, file=sys.stderr
    ) as bar:
        futures = {
            pool.submit(
                subprocess.run,
                [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(path), "--bag", str(bags[name]),
                 "--layout", layout, "--no-progress"],
                capture_output=True, text=True, env=env,
            ): name
            for name, path in todo.items()
        }
        for fut in as_completed(futures):
            name = futures[fut]
            res = fut.result()
            if res.returncode != 0:
                failures.append(f"{name}: {(res.stderr or res.stdout).strip().splitlines()[-1:]}")
            bar.update(1)
            bar.set_postfix_str(name)
    if failures:
        raise RuntimeError("campaign runs failed:\n" + "\n".join(failures))
    return bags
