"""Shared by the reliability and fuzz tests (issue 20): a small saved flexible model, built once
per test process, and a runner for the CLI in a subprocess under a memory limit."""
from __future__ import annotations

import functools
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: The coarsest paper-spring mesh the solid model takes (as tests/test_flexible.py).
COARSE = dict(section_divisions=6, segments_per_coil=10, outer_ring_layers=0)


@functools.lru_cache(maxsize=1)
def saved_flexible_model() -> Path:
    """A saved FlexibleModel of the paper spring on the coarsest mesh (about 30 kB)."""
    import coilspring
    from coilspring import presets

    solid = coilspring.SolidModel(presets.paper(), mesh=COARSE)
    flex = coilspring.FlexibleModel(solid, fmax=300.0)
    folder = Path(tempfile.mkdtemp(prefix="coilspring-test-model-"))
    return flex.save(folder / "flex.npz")


def _limit_address_space(limit_bytes):
    def apply():
        resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))
    return apply


def run_python(code: str, *, address_space: int = None, timeout: float = 120, cwd=None, env_extra=None):
    """Runs ``python -c code`` (one BLAS thread), optionally under RLIMIT_AS (ulimit -v)."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH=str(ROOT / "python"))
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, env=env,
                          cwd=cwd, preexec_fn=None if address_space is None else _limit_address_space(address_space))


def run_cli(*argv, address_space: int = None, timeout: float = 120, cwd=None):
    """``python -m coilspring argv...`` in a subprocess; returns the CompletedProcess."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH=str(ROOT / "python"))
    return subprocess.run([sys.executable, "-m", "coilspring", *argv], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=cwd,
                          preexec_fn=None if address_space is None else _limit_address_space(address_space))
