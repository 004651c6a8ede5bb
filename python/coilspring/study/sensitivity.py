"""Sensitivities of a study's outputs to its varied inputs, from the table alone.

For each output y and the numeric varied inputs x_1..x_p (over the variants that ran):
- elasticity: the coefficient of ln x_i in the joint least-squares fit ln y = c + sum_i a_i ln x_i
  (d ln y / d ln x_i: +4 means y grows as x^4); given where every x and y is > 0;
- SRC: the standardised coefficient b_i std(x_i) / std(y) of the joint linear fit y = c + sum b_i x_i;
- Spearman's rank correlation of y with x_i (monotone trends, any design);
- r2_log, r2_linear: how much of y's variation each fit explains (a low value says the
  elasticities or SRCs are a poor summary, e.g. when the first K_t peak jumps to another mode).
"""
from __future__ import annotations

import math
from typing import Dict, List, Sequence

import numpy as np


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values)


def output_columns(rows: Sequence[dict], models: Sequence[str]) -> List[str]:
    """Numeric output columns (model outputs and fatigue), in table order."""
    ok = [r for r in rows if r["status"] == "ok"]
    cols = []
    for c in (ok[0] if ok else {}):
        if (any(c.startswith(f"{m}.") for m in models) or c == "fatigue_damage_per_km") and not c.endswith("_label"):
            vals = [r.get(c) for r in ok if r.get(c) is not None]
            if vals and _numeric(vals):
                cols.append(c)
    return cols


def _fit(X, y):
    A = np.column_stack([np.ones(len(y)), X])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    ss = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid ** 2)) / ss if ss > 0 else float("nan")
    return coef[1:], r2


def sensitivities(rows: Sequence[dict], inputs: Sequence[str], outputs: Sequence[str]) -> List[Dict[str, object]]:
    """One dict per (output, input): elasticity, src, spearman, r2_log, r2_linear, n."""
    from scipy.stats import spearmanr

    ok = [r for r in rows if r["status"] == "ok"]
    inputs = [c for c in inputs if len({r.get(c) for r in ok}) > 1]  # inputs that did vary
    out = []
    for y_name in outputs:
        use = [r for r in ok if r.get(y_name) is not None and all(r.get(c) is not None for c in inputs)]
        n = len(use)
        y = np.array([r[y_name] for r in use], dtype=float)
        X = np.array([[r[c] for c in inputs] for r in use], dtype=float).reshape(n, len(inputs))
        enough = n > len(inputs) + 1 and np.ptp(y) > 0 if n else False
        elast, r2_log = [None] * len(inputs), None
        src, r2_lin = [None] * len(inputs), None
        if enough:
            b, r2_lin = _fit(X, y)
            src = list(b * X.std(axis=0) / y.std())
            if np.all(X > 0) and np.all(y > 0):
                a, r2_log = _fit(np.log(X), np.log(y))
                elast = list(a)
        for i, x_name in enumerate(inputs):
            rho = None
            if n > 2 and np.ptp(y) > 0 and np.ptp(X[:, i]) > 0:
                rho = float(spearmanr(X[:, i], y).statistic)
            out.append({"output": y_name, "input": x_name, "n": n,
                        "elasticity": None if elast[i] is None else float(elast[i]),
                        "src": None if src[i] is None else float(src[i]), "spearman": rho,
                        "r2_log": r2_log, "r2_linear": r2_lin})
    return out


def candidates(rows: Sequence[dict], limits) -> List[dict]:
    """The variants that ran and satisfy every limit."""
    return [r for r in rows if r["status"] == "ok" and all(l.holds(r.get(l.column)) for l in limits)]
