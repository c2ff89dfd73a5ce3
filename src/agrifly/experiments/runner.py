"""Running the missing runs of many configurations on an executor, recording each batch.

Executors: ``local`` (a process pool of ``jobs`` workers; ``jobs=1`` runs in this
process) and ``dask`` (Dask distributed: a running scheduler at ``scheduler``, or a
local cluster started here).  Results do not depend on the executor or on ``jobs``:
a run depends only on its configuration and seed.  The main process is the only
writer of the store; Ctrl-C loses at most the batches in flight.
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from ..errors import AgriflyInputError, needs_extra
from .configs import RunConfig, execute
from .store import RunStore

#: Seeds per task: small enough to balance two workers, large enough to batch.
CHUNK = 10
#: The most worker processes a reproduction starts.
MAX_JOBS = 256


class Progress:
    """A one-line progress bar on a terminal (silent elsewhere)."""

    def __init__(self, total: int, label: str, stream=None, enabled: bool | None = None):
        self.total, self.done, self.label = total, 0, label
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.began = time.perf_counter()

    def advance(self, n: int) -> None:
        self.done += n
        if not self.enabled or not self.total:
            return
        width = 30
        filled = int(width * self.done / self.total)
        elapsed = time.perf_counter() - self.began
        self.stream.write(f"\r{self.label:<12} [{'#' * filled}{'.' * (width - filled)}] "
                          f"{self.done}/{self.total} runs {elapsed:5.1f} s")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.total:
            self.stream.write("\n")
            self.stream.flush()


def _tasks(store: RunStore, configs: list[RunConfig], seeds: list[int]):
    """(config, missing seeds) chunks, and the records already stored."""
    tasks, have = [], {}
    for cfg in configs:
        stored = store.load(cfg)
        have[cfg] = stored
        missing = [s for s in seeds if s not in stored]
        for i in range(0, len(missing), CHUNK):
            tasks.append((cfg, missing[i : i + CHUNK]))
    return tasks, have


def run_all(store: RunStore, configs: list[RunConfig], seeds: list[int], *, jobs: int = 1,
            executor: str = "local", scheduler: str | None = None, label: str = "runs",
            progress: bool | None = None) -> tuple[dict, int]:
    """Make sure every (config, seed) run is in the store; return ({config: {seed: record}}, runs computed)."""
    configs = list(dict.fromkeys(configs))  # shared configurations run once
    tasks, have = _tasks(store, configs, seeds)
    bar = Progress(sum(len(s) for _, s in tasks), label, enabled=progress)
    computed = 0

    def record(cfg, recs):
        nonlocal computed
        store.append(cfg, recs)
        have[cfg].update({r["seed"]: r for r in recs})
        computed += len(recs)
        bar.advance(len(recs))

    try:
        if not tasks:
            pass
        elif executor == "dask":
            _run_dask(tasks, record, scheduler, jobs)
        elif executor != "local":
            raise AgriflyInputError(f"executor must be local or dask, got {executor!r}")
        elif jobs <= 1 or len(tasks) == 1:
            for cfg, chunk in tasks:
                record(cfg, execute(cfg, chunk))
        else:
            _run_pool(tasks, record, jobs)
    finally:
        bar.close()
    return have, computed


def _run_pool(tasks, record, jobs: int) -> None:
    pool = ProcessPoolExecutor(max_workers=jobs)
    try:
        pending = {pool.submit(execute, cfg, chunk): cfg for cfg, chunk in tasks}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                record(pending.pop(fut), fut.result())
    except BaseException:
        for fut in pending:
            fut.cancel()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


def _run_dask(tasks, record, scheduler: str | None, jobs: int) -> None:
    try:
        from dask.distributed import (  # lazy: the extra dask
            Client,
            LocalCluster,
            as_completed,
        )
    except ImportError:
        raise needs_extra("the Dask executor needs Dask distributed", "dask") from None
    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout=10)
        except (ValueError, OSError, TimeoutError) as exc:  # a bad address, or no scheduler there
            raise AgriflyInputError(f"cannot reach the Dask scheduler {scheduler!r}: {exc}") from None
    else:
        cluster = LocalCluster(n_workers=max(1, jobs), threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
        client = Client(cluster)
    try:
        futures = {client.submit(execute, cfg, chunk, pure=False): cfg for cfg, chunk in tasks}
        for fut in as_completed(list(futures)):
            record(futures[fut], fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def default_jobs() -> int:
    return max(1, os.cpu_count() or 1)
