"""Run a campaign's missing cases, serially or on Dask, writing one part per batch.

Executors: ``serial`` (this process), a Dask ``LocalCluster`` of worker processes on this
machine (one per core, one thread each, every port bound to 127.0.0.1, dashboard on
127.0.0.1 at a free port), or an existing Dask scheduler (``tcp://HOST:PORT``; its workers
must have the same packages: :func:`.workers.check_worker_packages`, before any case runs).
A worker lost mid-campaign is said on stderr (:func:`.workers.reporting_lost_workers`); Dask
runs its batches again on the others.
Each task is a batch of consecutive cases (same vehicle and terrain mostly: one model, one
limit): Dask costs about a millisecond a task, a frequency-domain case 2-3 ms, so a case per
task would spend a third of the time on scheduling. The rows do not depend on the executor:
each case is a pure function of its frozen dataclass, computed by the same code.
"""
from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from threadpoolctl import threadpool_limits

from .evaluate import run_batch
from .spec import Campaign, CampaignError, SweepCase
from .store import ResultStore
from .workers import check_worker_packages, reporting_lost_workers

if TYPE_CHECKING:  # dask.distributed is imported where a client is made (~1 s)
    from distributed import Client

SERIAL, LOCAL = 'serial', 'local'


@dataclass
class SweepOutcome:
    cases: int
    already_done: int
    run_now: int
    batches: int
    executor: str
    workers: int
    wall_s: float
    table: object = None                   # pyarrow.Table of the whole grid
    table_path: str | None = None
    timings: dict = field(default_factory=dict)


def batches_of(cases: list[tuple[int, SweepCase]], size: int) -> list[list[tuple[int, SweepCase]]]:
    return [cases[i:i + size] for i in range(0, len(cases), size)]


def check_scheduler(address: str) -> str:
    scheme, sep, rest = address.partition('://')
    host, colon, port = rest.rpartition(':')
    if not sep or scheme not in ('tcp', 'tls') or not colon or not host or not port.isdigit():
        raise CampaignError(f'--scheduler: expected tcp://HOST:PORT (a running dask '
                            f'scheduler), got {address!r}')
    return address


def run_campaign(campaign: Campaign, out: str, executor: str = LOCAL, workers: int | None = None,
                 progress: bool | None = None, client: Client | None = None,
                 connect_timeout_s: float = 10.0) -> SweepOutcome:
    """Run what is missing from ``out``; write ``results.parquet``; the outcome.

    ``executor``: ``'serial'``, ``'local'`` or a scheduler address. ``progress``: a tqdm bar
    (None: only on a terminal). ``client``: a Dask client to use (left open), instead of
    one made for ``executor``; ``connect_timeout_s``: how long to try a scheduler.
    """
    start = time.perf_counter()
    store = ResultStore(out)
    grid = campaign.cases()
    keys = [case.key() for case in grid]
    done = store.done_keys()
    todo = [(i, case) for i, (case, key) in enumerate(zip(grid, keys, strict=True))
            if key not in done]
    batches = batches_of(todo, campaign.run.batch_size)
    name = executor if executor in (SERIAL, LOCAL) else f'scheduler {executor}'
    outcome = SweepOutcome(cases=len(grid), already_done=len(grid) - len(todo),
                           run_now=len(todo), batches=len(batches), executor=name,
                           workers=1, wall_s=0.0)
    bar = _bar(len(grid), len(grid) - len(todo), progress, campaign.name)
    try:
        if batches:
            if executor == SERIAL:
                # One BLAS thread: the cases multiply 28 x 28 matrices, where BLAS threads
                # only spin against each other (a 1000-case campaign ran 7x slower with two
                # OpenBLAS threads on 2 cores); Dask workers get OPENBLAS_NUM_THREADS=1.
                with threadpool_limits(limits=1, user_api='blas'):
                    _store(((batch, run_batch(batch)) for batch in batches), store, bar)
            else:
                outcome.workers = _run_dask(batches, store, bar, executor, workers,
                                            outcome.timings, client, connect_timeout_s)
    finally:
        if bar is not None:
            bar.close()
    path, table = store.write_table(keys)
    outcome.table, outcome.table_path = table, str(path)
    outcome.wall_s = time.perf_counter() - start
    return outcome


def _bar(total: int, initial: int, progress: bool | None, name: str):
    if progress is False or (progress is None and not sys.stderr.isatty()):
        return None
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, unit='case', desc=name, file=sys.stderr)


def _store(results: Iterator[tuple[list, list[dict]]], store: ResultStore, bar) -> None:
    for batch, rows in results:
        store.write_part(rows)
        if bar is not None:
            bar.update(len(batch))


def make_client(executor: str, workers: int | None, timings: dict,
                connect_timeout_s: float = 10.0) -> Client:
    """A Dask client: a LocalCluster on 127.0.0.1, or the scheduler at ``executor``."""
    import logging

    # Deferred: dask.distributed takes ~1 s to import; --serial runs never need it.
    from distributed import Client

    t0 = time.perf_counter()
    if executor == LOCAL:
        count = workers or os.cpu_count() or 1
        client = Client(n_workers=count, threads_per_worker=1, processes=True,
                        host='127.0.0.1', dashboard_address='127.0.0.1:0',
                        # A worker's own error reaches us as the task's exception; what is
                        # left to log is shutdown noise (heartbeats racing the close).
                        silence_logs=logging.CRITICAL)
    else:
        try:
            client = Client(check_scheduler(executor), timeout=f'{connect_timeout_s}s')
        except OSError as exc:
            raise CampaignError(f'--scheduler: cannot reach the dask scheduler at {executor} '
                                f'in {connect_timeout_s:g} s ({type(exc).__name__}); start it '
                                'or tunnel to it, or run without --scheduler') from None
        try:
            check_worker_packages(client, executor)
        except CampaignError:
            client.close()
            raise
    timings['cluster_start_s'] = time.perf_counter() - t0
    return client


def _run_dask(batches, store: ResultStore, bar, executor: str, workers: int | None,
              timings: dict, given=None, connect_timeout_s: float = 10.0) -> int:
    if given is not None:
        return _submit(given, batches, store, bar, timings)
    client = make_client(executor, workers, timings, connect_timeout_s)
    try:
        return _submit(client, batches, store, bar, timings)
    finally:
        t0 = time.perf_counter()
        cluster = getattr(client, 'cluster', None)
        client.close()
        if cluster is not None and executor == LOCAL:
            cluster.close()
        timings['cluster_stop_s'] = time.perf_counter() - t0


def _submit(client, batches, store: ResultStore, bar, timings: dict) -> int:
    from distributed import as_completed  # deferred, as in _client

    t0 = time.perf_counter()
    with reporting_lost_workers(client):
        # pure=False: each batch is its own task, even if two were equal.
        futures = client.map(run_batch, batches, pure=False)
        index = {future.key: batch for future, batch in zip(futures, batches, strict=True)}
        _store(((index[f.key], rows) for f, rows in as_completed(futures, with_results=True)),
               store, bar)
    timings['tasks_s'] = time.perf_counter() - t0
    return len(client.nthreads())


def noop(_: object) -> None:
    """A task that does nothing (the bench measures the scheduling overhead with it)."""


__all__ = ['LOCAL', 'SERIAL', 'SweepOutcome', 'batches_of', 'check_scheduler', 'make_client',
           'noop', 'run_campaign']
