"""The fitting's dense problems are small (hundreds of rows, tens of columns): a multi-threaded
BLAS only adds contention there (a 1600 x 40 QR took 1 s instead of 1 ms on a loaded 2-core
machine), so they run with BLAS limited to one thread."""
from __future__ import annotations

import contextlib

_controller = None


def single_threaded_blas():
    """Context manager: BLAS/LAPACK on one thread (threadpoolctl), a no-op without it. The
    controller (which finds the loaded BLAS libraries, ~15 ms) is made once."""
    global _controller
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover - threadpoolctl is in the fitting extra
        return contextlib.nullcontext()
    if _controller is None:
        _controller = ThreadpoolController()
    return _controller.limit(limits=1, user_api="blas")
