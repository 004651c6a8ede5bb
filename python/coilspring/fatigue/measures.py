"""Scalar stress measures of a stress history, for rainflow counting.

Components are (xx, yy, zz, xy, yz, zx) [Pa] along the last axis. von Mises and the maximum
shear are signed with the principal stress of largest magnitude, so that a history that
reverses keeps its reversals (an unsigned measure would fold them into twice the cycles).
"""
from __future__ import annotations

import numpy as np

from coilspring.errors import InvalidParameterError


def _tensor(components) -> np.ndarray:
    c = np.asarray(components, dtype=float)
    if c.shape[-1] != 6:
        raise InvalidParameterError(f"components: last axis must hold 6 stress components, got shape {c.shape}")
    T = np.empty(c.shape[:-1] + (3, 3))
    T[..., 0, 0], T[..., 1, 1], T[..., 2, 2] = c[..., 0], c[..., 1], c[..., 2]
    T[..., 0, 1] = T[..., 1, 0] = c[..., 3]
    T[..., 1, 2] = T[..., 2, 1] = c[..., 4]
    T[..., 2, 0] = T[..., 0, 2] = c[..., 5]
    return T


def principal(components) -> np.ndarray:
    """Principal stresses, descending, shape (..., 3)."""
    return np.linalg.eigvalsh(_tensor(components))[..., ::-1]


def stress_measures(components) -> dict:
    """{'von_mises', 'max_principal', 'max_shear'} of components (..., 6) [Pa]."""
    p = principal(components)
    s1, s2, s3 = p[..., 0], p[..., 1], p[..., 2]
    sign = np.where(np.abs(s1) >= np.abs(s3), 1.0, -1.0)
    vm = np.sqrt(0.5 * ((s1 - s2) ** 2 + (s2 - s3) ** 2 + (s3 - s1) ** 2))
    return {"von_mises": sign * vm, "max_principal": s1, "max_shear": sign * 0.5 * (s1 - s3)}


def pure_shear_measures(tau) -> dict:
    """The same measures for a pure shear stress tau (the wire surface of a spring rated by
    its corrected shear stress): von Mises sqrt(3) tau, max principal |tau|, max shear tau."""
    t = np.asarray(tau, dtype=float)
    return {"von_mises": np.sqrt(3.0) * t, "max_principal": np.abs(t), "max_shear": t}


__all__ = ["principal", "stress_measures", "pure_shear_measures"]
