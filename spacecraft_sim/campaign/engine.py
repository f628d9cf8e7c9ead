"""Running a campaign's samples: on local processes or on a Dask cluster, retrying each failure once.

``run_campaign(spec, out, runner, mode)`` runs every sample not yet in ``OUT/results.csv``
(:class:`~spacecraft_sim.campaign.results.ResultTable`) and appends its row the moment it
arrives.  ``runner(spec, index, workdir)`` returns one sample's quantities; it must be a
module-level function (it is pickled to the workers): the plain loop's
:func:`spacecraft_sim.campaign.plain.run_sample` or the recorded graph's
``spacecraft_sim_nodes.campaign_engine.run_sample``.  Each worker recomputes its sample's
parameters from the spec and the index alone (:meth:`CampaignSpec.sample`), so the values do not
depend on which worker runs what, or how many there are.

* ``engine="local"``: a ``ProcessPoolExecutor`` (spawned processes, ``workers`` of them, default the
  machine's cores).  A worker that dies takes the pool down: the pool is started again and the
  samples it held are redone (counted as an attempt each).
* ``engine="dask"``: ``dask.distributed`` -- ``scheduler`` an address (``tcp://host:8786``) of a
  running scheduler, else a ``LocalCluster`` of ``workers`` processes with one thread each.  A
  worker that dies has its task redone by the scheduler elsewhere; a task that kills three workers
  ends as a ``KilledWorker``, i.e. a failed attempt.

An attempt that raises is retried once; a second failure is written as a ``failed`` row with its
error (and redone when the campaign is started again).  Progress: runs done, failed and the
estimated time left (tqdm).
"""

from __future__ import annotations

import os
import socket
import sys
import time
import traceback
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .results import FAILED, OK, ResultTable
from .spec import CampaignSpec

Runner = Callable[[CampaignSpec, int, str], dict[str, float]]
MAX_ATTEMPTS = 2
"""The first try and one retry."""


def attempt(runner: Runner, spec: CampaignSpec, index: int, workdir: str) -> dict[str, Any]:
    """One try at one sample, on a worker; never raises (the error is in the result)."""
    t0 = time.perf_counter()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        q = runner(spec, index, workdir)
        return {"status": OK, "quantities": q, "wall_s": time.perf_counter() - t0, "worker": worker}
    except Exception as exc:  # reported in the table, and retried once
        last = traceback.extract_tb(exc.__traceback__)[-1:] or [None]
        where = f" ({Path(last[0].filename).name}:{last[0].lineno})" if last[0] is not None else ""
        return {"status": FAILED, "error": f"{type(exc).__name__}: {exc}{where}"[:800],
                "wall_s": time.perf_counter() - t0, "worker": worker}


class _Progress:
    def __init__(self, spec: CampaignSpec, done: int, enabled: bool) -> None:
        from tqdm import tqdm

        self.failed = 0
        self.bar = tqdm(total=spec.samples, initial=done, unit="run", desc=spec.name, file=sys.stderr,
                        disable=None if enabled else True, dynamic_ncols=True)

    def update(self, status: str) -> None:
        self.failed += status == FAILED
        self.bar.update(1)
        self.bar.set_postfix_str(f"failed {self.failed}")

    def close(self) -> None:
        self.bar.close()


def run_campaign(spec: CampaignSpec, out: str | Path, runner: Runner, mode: str, *, engine: str = "local",
                 workers: int | None = None, scheduler: str | None = None, client: Any = None,
                 progress: bool = True, on_row: Callable[[dict[str, Any]], None] | None = None) -> ResultTable:
    """Run the samples missing from ``OUT/results.csv``; returns the table (Parquet written too).

    ``client``: a ``distributed.Client`` to use as it is (``engine="dask"``); ``on_row`` is called
    with each row once it is written."""
    table = ResultTable(out, spec, mode)
    done = table.done()
    todo = [i for i in range(spec.samples) if i not in done]
    workdir = str(Path(out).resolve() / "work")
    tries: dict[int, int] = {}
    bar = _Progress(spec, len(done), progress)

    def finish(index: int, res: dict[str, Any], engine_name: str) -> bool:
        """Write the row of a finished attempt; False if the sample is to be tried again."""
        tries[index] = tries.get(index, 0) + 1
        if res["status"] != OK and tries[index] < MAX_ATTEMPTS:
            return False
        row = {"sample": index, "status": res["status"], "attempts": tries[index], "mode": mode,
               "engine": engine_name, "worker": res.get("worker"), "wall_s": res.get("wall_s"),
               "error": res.get("error"), **spec.sample(index), **(res.get("quantities") or {})}
        table.append(row)
        bar.update(res["status"])
        if on_row is not None:
            on_row(row)
        return True

    try:
        if todo:
            if engine == "local":
                _local(spec, runner, todo, workdir, workers, finish)
            elif engine == "dask":
                _dask(spec, runner, todo, workdir, workers, scheduler, client, finish)
            else:
                raise ValueError(f"engine must be local or dask, not {engine!r}")
    finally:
        bar.close()
    table.write_parquet()
    return table


def _local(spec: CampaignSpec, runner: Runner, todo: list[int], workdir: str, workers: int | None,
           finish: Callable[[int, dict[str, Any], str], bool]) -> None:
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    n = max(1, workers or os.cpu_count() or 1)
    queue = list(todo)
    ctx = mp.get_context("spawn")
    while queue:
        pool = ProcessPoolExecutor(max_workers=min(n, len(queue)), mp_context=ctx)
        try:
            running = {pool.submit(attempt, runner, spec, i, workdir): i for i in queue}
            queue = []
            broken = False
            while running:
                ready, _ = wait(running, return_when=FIRST_COMPLETED)
                for fut in ready:
                    i = running.pop(fut)
                    try:
                        res = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        res = {"status": FAILED, "error": "the worker process died (BrokenProcessPool)"}
                    if not finish(i, res, "local"):  # a broken pool fails every sample it held
                        if broken:
                            queue.append(i)
                        else:
                            running[pool.submit(attempt, runner, spec, i, workdir)] = i
        except BaseException:  # Ctrl-C, SIGTERM, an on_row that raises: drop the queued samples, now
            procs = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                proc.terminate()  # the samples running are lost; a restart redoes them
            raise
        pool.shutdown(wait=True)


def _dask(spec: CampaignSpec, runner: Runner, todo: list[int], workdir: str, workers: int | None,
          scheduler: str | None, client: Any, finish: Callable[[int, dict[str, Any], str], bool]) -> None:
    import logging

    from distributed import Client, LocalCluster, as_completed

    own_cluster = own_client = None
    try:
        if client is None:
            if scheduler:
                client = own_client = Client(scheduler, timeout="30s")
            else:
                own_cluster = LocalCluster(n_workers=max(1, workers or os.cpu_count() or 1), threads_per_worker=1,
                                           processes=True, dashboard_address=None, silence_logs=logging.ERROR)
                client = own_client = Client(own_cluster)
        token = uuid.uuid4().hex[:8]

        def submit(i: int, n: int) -> Any:
            fut = client.submit(attempt, runner, spec, i, workdir, key=f"{spec.name}-{token}-s{i}-a{n}", pure=False)
            keys[fut.key] = i
            return fut

        keys: dict[str, int] = {}
        pending = as_completed([submit(i, 1) for i in todo])
        for fut in pending:
            i = keys.pop(fut.key)
            try:
                res = fut.result()
            except Exception as exc:  # KilledWorker, a lost scheduler, ...
                res = {"status": FAILED, "error": f"{type(exc).__name__}: {exc}"[:800]}
            fut.release()
            if not finish(i, res, "dask"):
                pending.add(submit(i, 2))
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
