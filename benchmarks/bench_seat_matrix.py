"""The 12 x 12 seat-matrix fit (all six DOFs of both seats) of the paper spring's flexible model
(issue 16): how many states a stable, passive fit within 2 % over 1-200 Hz takes, against the
30 states of the axial target.

    .venv/bin/python benchmarks/bench_seat_matrix.py [--mesh coarse] [--pairs 16]

Prints the constrained modes in the band, the fit (states, per-pole ranks, max error on and
between the fitted frequencies, passive, time) with --pairs pole pairs (default: the automatic
order search), and the best error a fit within 30 states reaches.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from coilspring import presets
from coilspring.fitting import FitError
from coilspring.fitting.seat_matrix import fit_seat_matrix, seat_stiffness_matrix
from coilspring.models import registry


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", default="coarse", choices=registry.MESH_LEVELS)
    ap.add_argument("--pairs", type=int, default=None)
    ap.add_argument("--step", type=float, default=0.5, help="frequency grid step [Hz] (default 0.5)")
    args = ap.parse_args()
    flex = registry.build("flexible", presets.paper(), args.mesh).model
    f = np.arange(1.0, 200.0 + 0.5 * args.step, args.step)
    H, K0, labels = seat_stiffness_matrix(flex, f)
    fm = f[:-1] + 0.5 * args.step
    Hm, _, _ = seat_stiffness_matrix(flex, fm)
    print(f"flexible ({args.mesh} mesh): {np.sum(flex.frequencies <= 200.0)} constrained modes in 1-200 Hz, "
          f"{len(labels)} seat DOFs")
    t0 = time.perf_counter()
    fit = fit_seat_matrix(f, H, K0, labels, order=args.pairs, source="FlexibleModel")
    print(f"fit: {fit.order} states ({len(fit.poles)} poles, ranks {[Q.shape[1] for Q in fit.directions]}), "
          f"max error {fit.max_error():.3%} on the grid, {fit.errors(fm, Hm).max():.3%} between, "
          f"passive {fit.is_passive()} (enforced {fit.passivity_enforced}), {time.perf_counter() - t0:.0f} s")
    try:
        fit_seat_matrix(f, H, K0, labels, max_states=30)
        print("within 30 states: met")
    except FitError as e:
        print(f"within 30 states: NOT met ({e})")


if __name__ == "__main__":
    main()
