"""Runs a study: variants from the design, finished ones skipped, the rest on local worker
processes, in this process (workers=0) or on a Dask cluster; each result written at once.

Folder layout (``out``): study.json (the resolved definition), variants/<hash>.json (one record
per variant), results.csv (+ results.parquet with pyarrow), and the report (index.html,
sensitivities.csv, candidates.csv; report/study.py).
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, List, Optional

from coilspring.cli.progressbar import CountBar
from coilspring.errors import InvalidParameterError
from coilspring.spec import atomic_write_bytes
from coilspring.study import design, table
from coilspring.study.definition import StudyDefinition
from coilspring.study.evaluate import evaluate_variant
from coilspring.study.store import VariantStore, variant_hash


@dataclass
class StudyResult:
    out: Path
    rows: List[dict]
    computed: List[str]  # hashes computed in this run
    skipped: List[str]  # hashes found done in the folder
    seconds: float
    executor: str
    files: List[str] = field(default_factory=list)

    def count(self, status: str) -> int:
        return sum(r["status"] == status for r in self.rows)


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _tasks(definition: StudyDefinition, variants, hashes, done):
    settings = definition.settings()
    tasks, seen = [], set()
    for v, key in zip(variants, hashes):
        if v.error is None and key not in done and key not in seen:
            seen.add(key)
            tasks.append({"hash": key, "index": v.index, "spec": v.spec, **settings})
    return tasks


def run_study(definition: StudyDefinition, out, *, workers: Optional[int] = None, scheduler=None,
              quiet: bool = False, report: bool = True, max_attempts: int = 2,
              evaluate: Callable = evaluate_variant, on_record: Optional[Callable] = None,
              on_start: Optional[Callable] = None, stream=None) -> StudyResult:
    """``scheduler``: None (local processes), a Dask address ``tcp://host:8786`` or a Client.
    ``workers``: local worker processes (default: the CPUs this process may use; 0 = in this
    process). ``on_record(record)`` is called after each record is written; ``on_start(hash,
    pid, pool)`` when a local worker begins a variant (tests use both)."""
    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(out / "study.json", (json.dumps(definition.to_dict(), indent=2) + "\n").encode())
    variants = design.variants(definition)
    settings = definition.settings()
    hashes = [variant_hash(v.spec, settings) for v in variants]
    store = VariantStore(out / "variants")
    done = store.done()

    warned = {key: v.warnings for v, key in zip(variants, hashes) if v.warnings}

    def write(record, task_spec):
        record.setdefault("spec", task_spec)
        if warned.get(record["hash"]):
            record["warnings"] = warned[record["hash"]]  # the validator's warnings (valid but unusual)
        record["settings"] = settings
        store.write(record)
        done_now[record["hash"]] = record
        if on_record is not None:
            on_record(record)

    done_now = {}
    for v, key in zip(variants, hashes):  # invalid variants: recorded with the validator's message
        if v.error is not None and key not in done and key not in done_now:
            write({"hash": key, "status": "invalid", "error": v.error, "outputs": {}, "seconds": None,
                   "attempts": None, "retries": None}, v.spec)
    tasks = _tasks(definition, variants, hashes, done)
    specs = {t["hash"]: t["spec"] for t in tasks}
    computed = [t["hash"] for t in tasks]
    bar = CountBar(len(tasks), "variants", stream=stream, enabled=not quiet and bool(tasks))

    def finished(record):
        write(record, specs[record["hash"]])
        bar.update(failed=record["status"] != "ok")

    if tasks:
        table.preload_parquet()  # pyarrow's import (~0.5 s) overlaps the variants instead of following them
    executor = _execute(tasks, finished, workers, scheduler, max_attempts, evaluate, on_start)
    bar.close()
    records = {**done, **done_now}
    rows = table.rows(variants, hashes, records)
    result = StudyResult(out, rows, computed, sorted(set(hashes) & set(done)), 0.0, executor)
    table.write_csv(rows, out / "results.csv")
    if table.write_parquet(rows, out / "results.parquet") is None:
        (out / "results.parquet").unlink(missing_ok=True)
    result.seconds = time.perf_counter() - start
    if report:
        from coilspring.report.study import write_study_report

        write_study_report(definition, result)
    result.files = sorted(p.name for p in out.iterdir())
    return result


def _execute(tasks, finished, workers, scheduler, max_attempts, evaluate, on_start) -> str:
    if not tasks:
        return "nothing to compute"
    if scheduler is not None:
        from coilspring.study import dask_runner

        client = dask_runner.connect(scheduler) if isinstance(scheduler, str) else scheduler
        try:
            dask_runner.run_on_dask(client, tasks, finished, evaluate=evaluate)
        finally:
            if isinstance(scheduler, str):
                client.close()
        return f"Dask scheduler {getattr(client, 'scheduler', None) and client.scheduler.address}"
    workers = default_workers() if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise InvalidParameterError(f"--workers: must be an integer >= 0 (0 = in this process), got {workers!r}")
    if workers == 0:
        for t in tasks:
            record = evaluate(t)
            record["attempts"], record["retries"] = 1, 0
            finished(record)
        return "in this process"
    from coilspring.study.local_pool import LocalPool

    LocalPool(workers, max_attempts=max_attempts, evaluate=evaluate).run(tasks, finished, on_start)
    return f"{min(workers, len(tasks))} local worker processes"
