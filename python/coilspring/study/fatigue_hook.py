"""Hook for the fatigue damage per km of a variant under ride settings ([ride] in STUDY.toml).

NOT WIRED: the ride model and the fatigue evaluation (track spectra, quarter-bogie response,
rainflow / spectral damage) are being built separately (coilspring.vehicle, coilspring.fatigue).
Until they exist a study with [ride] settings is refused before it runs, with this message,
rather than giving a table whose fatigue column is silently empty. To wire it, make
``damage_per_km`` compute the damage from the built models and the ride settings and have
``check_available`` validate the settings; the runner already calls both and writes the result
into the column ``fatigue_damage_per_km``.
"""
from __future__ import annotations

from coilspring.errors import InvalidParameterError

COLUMN = "fatigue_damage_per_km"
NOT_WIRED = ("ride: fatigue damage per km is not wired into studies yet (it needs the ride and fatigue "
             "modules, coilspring.vehicle and coilspring.fatigue); remove the [ride] table")


def check_available(ride: dict) -> None:
    """Called when the study is loaded: raises unless damage_per_km can run with these settings."""
    raise InvalidParameterError(NOT_WIRED)


def damage_per_km(built_models: dict, spec, ride: dict) -> float:
    """Fatigue damage per km of track for one variant (Palmgren-Miner sum / distance)."""
    raise NotImplementedError(NOT_WIRED)
