"""S-N curve of the spring wire: Basquin with a fatigue limit, Goodman mean-stress correction.

    N(S_a) = N_ref (S_eq / S_ref)^(-k)  for S_eq > S_D,  infinite below (the fatigue limit S_D);
    S_eq = S_a / (1 - S_m / S_u)    (Goodman, mean S_m, strength S_u in the same stress measure).

No public S-N data for hot-coiled railway spring steel could be found (shared wave2 facts,
section 4), so every constant is an input. ILLUSTRATIVE_SN is a made-up but plausible set for
the shear stress of a shot-peened hot-formed spring; it is labelled illustrative wherever used.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coilspring.errors import InvalidParameterError

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

MEASURES = ("max_shear", "von_mises", "max_principal")


@dataclass(frozen=True)
class SNCurve:
    """Basquin S-N line N = N_ref (S_eq / S_ref)^(-k), infinite life for S_eq <= S_D.

    reference_amplitude S_ref [Pa, zero-mean stress amplitude] at reference_cycles N_ref,
    slope k (inverse slope, > 0), fatigue_limit S_D [Pa amplitude; 0 = none: pure Basquin,
    used by the spectral cross-checks], ultimate_strength S_u [Pa] for Goodman (same stress
    measure), measure: which stress measure the curve rates ("max_shear" as EN 13906-1 rates
    springs, "von_mises", "max_principal").
    """

    reference_amplitude: float
    reference_cycles: float
    slope: float
    fatigue_limit: float
    ultimate_strength: float
    measure: str = "max_shear"
    label: str = ""

    def __post_init__(self):
        for name in ("reference_amplitude", "reference_cycles", "slope", "fatigue_limit", "ultimate_strength"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InvalidParameterError(f"sn.{name}: must be a finite number, got {v!r}")
        if not self.reference_amplitude > 0:
            raise InvalidParameterError(f"sn.reference_amplitude: must be > 0 Pa, got {self.reference_amplitude}")
        if not self.reference_cycles >= 1:
            raise InvalidParameterError(f"sn.reference_cycles: must be >= 1, got {self.reference_cycles}")
        if not 1 <= self.slope <= 30:
            raise InvalidParameterError(f"sn.slope: must be in [1, 30], got {self.slope}")
        if self.fatigue_limit < 0:
            raise InvalidParameterError(f"sn.fatigue_limit: must be >= 0 Pa, got {self.fatigue_limit}")
        if not self.ultimate_strength > 0:
            raise InvalidParameterError(f"sn.ultimate_strength: must be > 0 Pa, got {self.ultimate_strength}")
        if self.measure not in MEASURES:
            raise InvalidParameterError(f"sn.measure: must be one of {', '.join(MEASURES)}, got {self.measure!r}")

    def basquin_constant(self) -> float:
        """C of N = C S^-k (S amplitude in Pa): C = N_ref S_ref^k."""
        return self.reference_cycles * self.reference_amplitude ** self.slope

    def goodman_factor(self, mean) -> np.ndarray:
        """1 / (1 - S_m / S_u): equivalent zero-mean amplitude per unit amplitude. Compressive
        means are not credited (factor 1), the usual conservative choice."""
        m = np.maximum(np.asarray(mean, dtype=float), 0.0)
        if np.any(m >= self.ultimate_strength):
            raise InvalidParameterError(f"mean stress: reaches sn.ultimate_strength = {self.ultimate_strength:.4g} Pa "
                                        "(Goodman undefined)")
        return 1.0 / (1.0 - m / self.ultimate_strength)

    def cycles_to_failure(self, amplitude_eq) -> np.ndarray:
        """N for zero-mean equivalent amplitudes [Pa]; inf at or below the fatigue limit."""
        s = np.asarray(amplitude_eq, dtype=float)
        with np.errstate(divide="ignore"):
            n = self.reference_cycles * (s / self.reference_amplitude) ** (-self.slope)
        return np.where(s > self.fatigue_limit, n, np.inf)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


#: ILLUSTRATIVE values only (not data): shear stress of a shot-peened hot-formed spring.
ILLUSTRATIVE_SN = SNCurve(reference_amplitude=180e6, reference_cycles=2e6, slope=6.0, fatigue_limit=180e6,
                          ultimate_strength=1000e6, measure="max_shear", label="ILLUSTRATIVE (not material data)")


def sn_from_dict(data: dict) -> SNCurve:
    if not isinstance(data, dict):
        raise InvalidParameterError(f"sn: must be a table, got {type(data).__name__}")
    allowed = {f.name for f in dataclasses.fields(SNCurve)}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise InvalidParameterError(f"sn.{unknown[0]}: unknown field; allowed: {', '.join(sorted(allowed))}")
    missing = [k for k in ("reference_amplitude", "reference_cycles", "slope", "fatigue_limit", "ultimate_strength")
               if k not in data]
    if missing:
        raise InvalidParameterError(f"sn.{missing[0]}: required field missing")
    return SNCurve(**data)


def load_sn(path) -> SNCurve:
    """Reads an S-N curve from a TOML file (a [sn] table or top-level fields, SI units)."""
    path = Path(path)
    if not path.is_file():
        raise InvalidParameterError(f"--sn: no such file {str(path)!r}")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise InvalidParameterError(f"--sn: {path.name} is not valid TOML: {err}") from None
    return sn_from_dict(data.get("sn", data))


__all__ = ["SNCurve", "ILLUSTRATIVE_SN", "MEASURES", "sn_from_dict", "load_sn"]
