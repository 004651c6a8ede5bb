"""Local worker processes that survive their workers' deaths.

concurrent.futures' process pool is broken for good when one worker dies (BrokenProcessPool),
so a study on one machine uses this small pool instead: N worker processes (worker.py), each
running one variant at a time over its own pipes. The parent waits on all result pipes at once;
a worker that is killed (SIGKILL, the OOM killer) closes its pipe, which is seen at once: its
variant is given to a fresh worker, up to ``max_attempts`` runs in all, and then recorded as
failed with the reason (the signal or exit code). The other variants go on.

Workers that finish early are stopped at once, and they leave with os._exit after their last
result (worker.py), so the end of a study does not wait for interpreter teardowns.

The workers are fresh interpreters (``python -m coilspring.study.worker``), not forks: they do
not copy the parent's BLAS thread pool, and they do not re-import the caller's main script (which
multiprocessing's spawn would). Their environment has OMP_NUM_THREADS, OMP_THREAD_LIMIT,
OPENBLAS_NUM_THREADS and MKL_NUM_THREADS = 1 (read by the libraries when they load), so N workers
use N cores, and the parent's sys.path as PYTHONPATH, so ``evaluate`` (a module-level function)
imports there as it does here.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections import deque
from multiprocessing.connection import Connection, wait
from typing import Callable, Optional

from coilspring.study.evaluate import THREAD_VARIABLES, evaluate_variant


#: glibc malloc in the workers: keep freed memory in the process. A variant builds and frees
#: matrices of 10-100 MB; by default glibc hands such blocks back to the kernel (mmap/munmap,
#: trim) and the next variant faults them in again, zeroed page by page: 15-20 % of a coarse
#: flexible variant here, and memory traffic that two workers on two cores contend for. A
#: worker's peak memory is unchanged (the largest variant's). The caller's own settings win.
ALLOCATOR_VARIABLES = {"MALLOC_MMAP_THRESHOLD_": str(1 << 32), "MALLOC_TRIM_THRESHOLD_": str(1 << 34),
                       "MALLOC_TOP_PAD_": str(1 << 28)}


def worker_environment() -> dict:
    env = dict(os.environ)
    env.update({v: "1" for v in THREAD_VARIABLES})
    for name, value in ALLOCATOR_VARIABLES.items():
        env.setdefault(name, value)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    return env


def death_reason(returncode) -> str:
    if returncode is not None and returncode < 0:
        try:
            name = signal.Signals(-returncode).name
        except ValueError:
            name = f"signal {-returncode}"
        hint = " (killed; the OOM killer sends SIGKILL)" if -returncode == signal.SIGKILL else ""
        return f"worker process died by {name}{hint}"
    return f"worker process exited with code {returncode}"


def _target(evaluate: Callable) -> str:
    return f"{evaluate.__module__}:{evaluate.__qualname__}"


class _Worker:
    def __init__(self, evaluate, env):
        task_r, task_w = os.pipe()
        result_r, result_w = os.pipe()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "coilspring.study.worker", str(task_r), str(result_w), _target(evaluate)],
            pass_fds=(task_r, result_w), env=env, stdin=subprocess.DEVNULL)
        os.close(task_r)
        os.close(result_w)
        self.tasks = Connection(task_w, readable=False)
        self.results = Connection(result_r, writable=False)
        self.task = None

    @property
    def pid(self):
        return self.process.pid

    def retire(self):
        """Tells an idle worker to stop (or kills a busy one: the study was interrupted);
        reap() waits for it, so that workers leave in parallel with the others' work."""
        if self.task is not None:
            self.process.kill()
        try:
            self.tasks.send(None)
        except (OSError, ValueError):
            pass
        self.tasks.close()
        self.results.close()

    def reap(self, timeout=5.0):
        try:
            self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


class LocalPool:
    """Runs tasks on ``workers`` spawned processes; ``evaluate`` must be a module-level function."""

    def __init__(self, workers: int, max_attempts: int = 2, evaluate: Callable = evaluate_variant):
        self.workers, self.max_attempts, self.evaluate = workers, max_attempts, evaluate
        self.active = []
        self.retired = []

    def busy_pids(self):
        return [w.pid for w in self.active if w.task is not None]

    def run(self, tasks, on_result: Callable, on_start: Optional[Callable] = None):
        """Calls on_result(record) for every task as it finishes (records of dead workers say
        status "failed"); on_start(hash, pid, pool) when a worker begins one. Each record has
        ``attempts`` (runs started) and ``retries`` (attempts - 1: runs lost to a worker's death).

        The parent sleeps in wait() on the result pipes. A worker that is done gets its next
        task before the parent writes the record, so that no worker waits for the disk, and a
        worker with nothing left to do is stopped at once, so that it leaves while the others
        still compute."""
        env = worker_environment()
        queue = deque(tasks)
        attempts = {t["hash"]: 0 for t in tasks}
        deaths = {}
        self.active = [_Worker(self.evaluate, env) for _ in range(min(self.workers, len(queue)))]
        try:
            while self.active:
                self._dispatch(queue, attempts)
                if not self.active:
                    break
                ready = wait([w.results for w in self.active])
                finished = []
                for w in list(self.active):
                    if w.results in ready and not self._drain(w, attempts, finished, on_start):
                        self._replace(w, queue, attempts, deaths, finished, env)
                self._dispatch(queue, attempts)
                for record in finished:
                    on_result(record)
        finally:
            for w in self.active:
                w.retire()
            for w in self.retired + self.active:
                w.reap()
            self.active, self.retired = [], []

    def _dispatch(self, queue, attempts):
        """The next task to every idle worker; idle workers with nothing left are stopped."""
        for w in list(self.active):
            if w.task is not None:
                continue
            if not queue:
                self.active.remove(w)
                w.retire()
                self.retired.append(w)
                continue
            w.task = queue.popleft()
            attempts[w.task["hash"]] += 1
            try:
                w.tasks.send(w.task)
            except OSError:  # died while idle: seen by wait() as a closed result pipe
                pass

    def _drain(self, w, attempts, finished, on_start):
        """Reads the messages waiting on a worker's pipe; False when the pipe is closed (it died)."""
        while True:
            try:
                if not w.results.poll():
                    return True
                kind, key, payload = w.results.recv()
            except (EOFError, OSError):
                return False
            if kind == "started":
                if on_start is not None:
                    on_start(key, payload, self)
            else:
                w.task = None
                payload["attempts"] = attempts[key]
                payload["retries"] = attempts[key] - 1
                finished.append(payload)

    def _replace(self, w, queue, attempts, deaths, finished, env):
        """A dead worker: its variant is queued again (first) or recorded as failed; a fresh
        worker takes its place while there is work left."""
        task, reason = w.task, death_reason(w.process.wait())
        w.tasks.close()
        w.results.close()
        self.active.remove(w)
        if task is not None:
            key = task["hash"]
            deaths.setdefault(key, []).append(reason)
            if attempts[key] < self.max_attempts:
                queue.appendleft(task)  # retried first, on a fresh worker
            else:
                finished.append({"hash": key, "status": "failed", "attempts": attempts[key],
                                 "retries": attempts[key] - 1, "outputs": {}, "seconds": None,
                                 "error": f"{reason}, on each of {attempts[key]} attempts"
                                 if len(set(deaths[key])) == 1 else "; ".join(deaths[key])})
        busy = sum(x.task is not None for x in self.active)
        if len(queue) > len(self.active) - busy:
            self.active.append(_Worker(self.evaluate, env))
