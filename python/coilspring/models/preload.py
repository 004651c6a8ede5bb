"""Preload of the installed spring: the top seat compressed by a deflection or a force
(docs/solid.md, "Preload"). ``parse_preload("50mm")`` -> ("displacement", 0.05);
``parse_preload("40kN")`` -> ("force", 40000.0)."""
from __future__ import annotations

import re
from typing import Optional, Tuple

from coilspring.errors import InvalidParameterError

_UNITS = {"m": ("displacement", 1.0), "mm": ("displacement", 1e-3), "n": ("force", 1.0), "kn": ("force", 1e3),
          "mn": ("force", 1e6)}


def parse_preload(value) -> Optional[Tuple[str, float]]:
    """None, "50mm", "0.05m", "40kN", "40000N", {"displacement": m} or {"force": N}, or a
    (kind, value) pair -> (kind, SI value) with kind "displacement" (compression of the top
    seat, m) or "force" (compressive force, N); the value must be > 0."""
    if value is None:
        return None
    if isinstance(value, dict) and len(value) == 1:
        (kind, v), = value.items()
    elif isinstance(value, (tuple, list)) and len(value) == 2:
        kind, v = value
    elif isinstance(value, str):
        m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*([a-zA-Z]+)\s*", value)
        if not m or m.group(2).lower() not in _UNITS:
            raise InvalidParameterError(f"preload: {value!r} is not a deflection or force such as '50mm' or '40kN' "
                                        f"(units: m, mm, N, kN, MN)")
        kind, scale = _UNITS[m.group(2).lower()]
        v = float(m.group(1)) * scale
    else:
        raise InvalidParameterError(f"preload: must be e.g. '50mm', '40kN' or {{'force': 4e4}}, got {value!r}")
    if kind not in ("displacement", "force"):
        raise InvalidParameterError(f"preload: the kind must be 'displacement' or 'force', got {kind!r}")
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"preload: the value must be a number, got {v!r}") from None
    if not (v > 0.0 and v < float("inf")):
        raise InvalidParameterError(f"preload: must be a compression > 0, got {v!r}")
    return kind, v
