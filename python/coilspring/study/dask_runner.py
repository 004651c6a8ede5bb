"""Variants on a Dask cluster (dask.distributed, an optional dependency: pip install 'coilspring[study]').

Each variant is one task, ``evaluate_variant(task_dict)``: the workers import coilspring and build
the models themselves. A worker that dies while running a variant is noticed by the scheduler,
which runs the variant again on another worker; after ``distributed.scheduler.allowed-failures``
deaths (Dask's default 3) the future raises KilledWorker and the variant is recorded as failed
with that reason. The scheduler's count of such restarts is the variant's ``retries``
(TaskState.suspicious: it also counts a variant that was waiting on the dead worker, not yet
running). Dask's nannies start workers with OMP/OPENBLAS/MKL_NUM_THREADS=1
(``distributed.nanny.pre-spawn-environ``) but not OMP_THREAD_LIMIT=1, which the C++ core's
CHOLMOD needs (evaluate.THREAD_VARIABLES): local_cluster() sets all four, and docs/study.md
shows how to set them on a cluster.
"""
from __future__ import annotations

import uuid
from typing import Callable

from coilspring.errors import InvalidParameterError
from coilspring.study.evaluate import THREAD_VARIABLES, evaluate_variant


def _distributed():
    try:
        import distributed
    except ImportError:
        raise InvalidParameterError("--scheduler: dask.distributed is not installed "
                                    "(pip install 'dask[distributed]' or 'coilspring[study]')") from None
    return distributed


def connect(address: str):
    """A client of a running scheduler, e.g. tcp://host:8786."""
    distributed = _distributed()
    if not isinstance(address, str) or "://" not in address:
        raise InvalidParameterError(f"--scheduler: expected an address like tcp://host:8786, got {address!r}")
    try:
        return distributed.Client(address, timeout=30)
    except OSError as err:
        raise InvalidParameterError(f"--scheduler: cannot reach {address}: {err}") from None


def local_cluster(n_workers: int = 2):
    """A Dask cluster of worker processes on this machine (127.0.0.1, no dashboard), one thread each."""
    distributed = _distributed()
    return distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", dashboard_address=None,
                                    env={v: "1" for v in THREAD_VARIABLES})


def _reschedules(dask_scheduler, key):
    """Runs on the scheduler: how often the task was rescheduled because its worker died
    (TaskState.suspicious, the count the scheduler compares with allowed-failures)."""
    ts = dask_scheduler.tasks.get(key)
    return None if ts is None else int(ts.suspicious)


def retries_of(client, key):
    """The scheduler's count of restarts of one task (None if it cannot say)."""
    try:
        return client.run_on_scheduler(_reschedules, key=key)
    except Exception:  # an old scheduler without the attribute, a lost connection
        return None


def run_on_dask(client, tasks, on_result: Callable, evaluate: Callable = evaluate_variant):
    """Submits every task and calls on_result(record) as each finishes. Each record gets
    ``retries``: how often the scheduler restarted the variant after its worker died (asked
    while the future is still held, so the scheduler still knows the task)."""
    distributed = _distributed()
    run_id = uuid.uuid4().hex[:8]
    futures = {client.submit(evaluate, t, key=f"coilspring-variant-{t['hash']}-{run_id}", pure=False): t
               for t in tasks}
    try:
        for future in distributed.as_completed(futures):
            task = futures[future]
            retries = retries_of(client, future.key)
            try:
                record = future.result()
                record.setdefault("attempts", None if retries is None else retries + 1)
            except distributed.KilledWorker as err:
                record = {"hash": task["hash"], "status": "failed", "attempts": retries, "outputs": {},
                          "seconds": None, "error": f"Dask worker died running it each time it was tried "
                                                    f"(KilledWorker: {err})"}
                retries = None if retries is None else retries - 1
            except Exception as err:  # a worker that cannot import coilspring, a lost connection
                record = {"hash": task["hash"], "status": "failed", "attempts": None, "outputs": {},
                          "seconds": None, "error": f"Dask: {type(err).__name__}: {err}"}
            record["retries"] = retries
            on_result(record)
    finally:
        client.cancel(list(futures))
