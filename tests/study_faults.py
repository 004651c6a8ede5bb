"""Worker-side helpers for tests/test_study.py: evaluate functions that kill their own worker
process, as the OOM killer would, imported by name in the worker processes."""
import os
import signal

from coilspring.study.evaluate import evaluate_variant

#: The variant whose worker is killed every time it runs it (wire 40 mm, 3.65 active coils).
DOOMED = {"wire_diameter": 0.040, "active_coils": 3.65}


def is_doomed(spec) -> bool:
    return all(abs(spec[k] - v) < 1e-12 for k, v in DOOMED.items())


def evaluate_or_die(task):
    if is_doomed(task["spec"]):
        os.kill(os.getpid(), signal.SIGKILL)
    return evaluate_variant(task)
