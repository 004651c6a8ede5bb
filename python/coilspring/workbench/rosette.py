"""Strain gauges to stress: 0/45/90 degree rosettes and single gauges (plane stress, linear
isotropic material). Formulas in shared physics notes and docs/workbench.md.

Every function takes scalars or arrays (one value per sample) and returns the same shape.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coilspring.errors import InvalidParameterError


@dataclass
class RosetteStress:
    """Principal stresses sigma_1 >= sigma_2 [Pa], von Mises stress [Pa] and the angle [deg]
    from the 0-degree gauge to the sigma_1 direction (counter-clockwise towards the 45 and
    90-degree gauges)."""

    sigma_1: np.ndarray
    sigma_2: np.ndarray
    von_mises: np.ndarray
    angle_deg: np.ndarray


def _strain(name, values) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name}: must be a number or an array of numbers (strain, m/m)") from None
    if not np.all(np.isfinite(a)):
        raise InvalidParameterError(f"{name}: must be finite (strain, m/m); found NaN or inf")
    return a


def _elastic(youngs_modulus, poisson_ratio):
    E, nu = youngs_modulus, poisson_ratio
    if not (isinstance(E, (int, float)) and np.isfinite(E) and E > 0):
        raise InvalidParameterError(f"youngs_modulus: must be a finite number > 0 Pa, got {E!r}")
    if not (isinstance(nu, (int, float)) and np.isfinite(nu) and -1 < nu < 0.5):
        raise InvalidParameterError(f"poisson_ratio: must be in (-1, 0.5), got {nu!r}")
    return float(E), float(nu)


def von_mises_plane(sigma_1, sigma_2):
    """Von Mises stress of a plane stress state from its principal stresses."""
    s1, s2 = np.asarray(sigma_1, dtype=float), np.asarray(sigma_2, dtype=float)
    return np.sqrt(0.5 * (s1 ** 2 + (s1 - s2) ** 2 + s2 ** 2))


def rosette_stress(e0, e45, e90, youngs_modulus: float, poisson_ratio: float) -> RosetteStress:
    """Principal and von Mises stress from a rectangular (0/45/90 degree) strain rosette.

    sigma_1,2 = E/2 [ (e0 + e90)/(1 - nu) +- sqrt((e0 - e90)^2 + (2 e45 - e0 - e90)^2)/(1 + nu) ]
    """
    E, nu = _elastic(youngs_modulus, poisson_ratio)
    e0, e45, e90 = _strain("e0", e0), _strain("e45", e45), _strain("e90", e90)
    try:
        e0, e45, e90 = np.broadcast_arrays(e0, e45, e90)
    except ValueError:
        raise InvalidParameterError(
            f"e0, e45, e90: must have the same shape, got {e0.shape}, {e45.shape}, {e90.shape}") from None
    mean = (e0 + e90) / (1 - nu)
    radius = np.hypot(e0 - e90, 2 * e45 - e0 - e90) / (1 + nu)
    s1 = 0.5 * E * (mean + radius)
    s2 = 0.5 * E * (mean - radius)
    # Principal strain direction = principal stress direction (isotropic material).
    angle = 0.5 * np.degrees(np.arctan2(2 * e45 - e0 - e90, e0 - e90))
    return RosetteStress(sigma_1=s1, sigma_2=s2, von_mises=von_mises_plane(s1, s2), angle_deg=angle)


def single_gauge_stress(strain, youngs_modulus: float):
    """Uniaxial stress sigma = E eps from one gauge along the load path."""
    E, _ = _elastic(youngs_modulus, 0.0)
    return E * _strain("strain", strain)


#: The gauge angles of a rectangular rosette, from the wire axis [deg].
ROSETTE_ANGLES_DEG = (0.0, 45.0, 90.0)


def gauge_strains(stress, axis, hoop, youngs_modulus: float, poisson_ratio: float,
                  angles_deg=ROSETTE_ANGLES_DEG) -> np.ndarray:
    """Strains that surface gauges read, from a simulated 3D stress state: the simulated rosette.

    stress: (..., 6) components xx, yy, zz, xy, yz, zx [Pa] at the gauge point; axis, hoop:
    the unit wire-axis direction and the surface direction 90 degrees from it (the axis turned
    about the outward normal), shape (3,) or (..., 3). Each gauge at angle a reads the normal
    strain along e = cos(a) axis + sin(a) hoop of the linear isotropic strain tensor
    eps = ((1 + nu) sigma - nu tr(sigma) I) / E. Returns (..., len(angles_deg)) strains [m/m];
    with the default angles they go straight into :func:`rosette_stress` like measured ones.
    """
    E, nu = _elastic(youngs_modulus, poisson_ratio)
    s = np.asarray(stress, dtype=float)
    if s.shape[-1:] != (6,) or not np.all(np.isfinite(s)):
        raise InvalidParameterError(f"stress: must be finite with 6 components in the last axis, got shape {s.shape}")
    a, h = np.asarray(axis, dtype=float), np.asarray(hoop, dtype=float)
    for name, v in (("axis", a), ("hoop", h)):
        if v.shape[-1:] != (3,) or not np.all(np.isfinite(v)) or np.any(np.abs(np.linalg.norm(v, axis=-1) - 1) > 1e-9):
            raise InvalidParameterError(f"{name}: must be unit vectors (3 components in the last axis)")
    if np.any(np.abs(np.sum(a * h, axis=-1)) > 1e-9):
        raise InvalidParameterError("axis, hoop: must be perpendicular")
    sig = np.empty(s.shape[:-1] + (3, 3))
    sig[..., 0, 0], sig[..., 1, 1], sig[..., 2, 2] = s[..., 0], s[..., 1], s[..., 2]
    sig[..., 0, 1] = sig[..., 1, 0] = s[..., 3]
    sig[..., 1, 2] = sig[..., 2, 1] = s[..., 4]
    sig[..., 2, 0] = sig[..., 0, 2] = s[..., 5]
    eps = ((1 + nu) * sig - nu * np.trace(sig, axis1=-2, axis2=-1)[..., None, None] * np.eye(3)) / E
    out = []
    for deg in angles_deg:
        r = np.radians(float(deg))
        e = np.cos(r) * a + np.sin(r) * h
        out.append(np.einsum("...i,...ij,...j->...", e, eps, e))
    return np.stack(out, axis=-1)
