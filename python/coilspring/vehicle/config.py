"""The ride's TOML file: [vehicle] (VehicleParameters), [primary.<model>] (how each spring
model is built), [track] (TrackSpec), [ride] (sampling, tolerance, Welch segment), [sn] (the
S-N curve; default the ILLUSTRATIVE set). Every table is optional. examples/ride.toml."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Dict, Optional

from coilspring.errors import InvalidParameterError
from coilspring.fatigue import ILLUSTRATIVE_SN, SNCurve, sn_from_dict
from coilspring.vehicle.bogie import VehicleParameters
from coilspring.vehicle.springs import MODEL_NAMES, beam_block, chain_block, flexible_block, linear_block
from coilspring.vehicle.track import Roughness, TrackSpec

#: How each spring model is built by default (the flexible one on the solid model's coarse
#: mesh, every constrained mode below 1 kHz).
PRIMARY_DEFAULTS = {
    "linear": {"rate": "textbook"},
    "chain": {"n_masses": 20, "contact": True},
    "beam": {"elements_per_coil": 12, "contact": False},
    "flexible": {"mesh": "coarse", "fmax": 1000.0, "contact": False, "contact_per_coil": 12},
}
SOLID_MESHES = {"coarse": dict(section_divisions=6, segments_per_coil=16), "default": "medium", "fine": "fine"}


@dataclass(frozen=True)
class RideSettings:
    sample_rate: float = 2000.0   # output samples per second [Hz]
    rtol: float = 1e-5            # the engine's relative tolerance on the drive interpolation
    welch_segment: float = 2.0    # Welch segment [s] (Hann, 50 % overlap)
    skip: float = 2.0             # start-up time left out of spectra and fatigue [s]

    def __post_init__(self):
        for name in ("sample_rate", "rtol", "welch_segment"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
                raise InvalidParameterError(f"ride.{name}: must be a number > 0, got {v!r}")
        if not self.skip >= 0:
            raise InvalidParameterError(f"ride.skip: must be >= 0 s, got {self.skip}")


@dataclass
class RideConfig:
    vehicle: VehicleParameters = field(default_factory=VehicleParameters)
    primary: Dict[str, dict] = field(default_factory=lambda: {k: dict(v) for k, v in PRIMARY_DEFAULTS.items()})
    track: TrackSpec = field(default_factory=TrackSpec)
    ride: RideSettings = field(default_factory=RideSettings)
    sn: SNCurve = ILLUSTRATIVE_SN

    def to_dict(self) -> dict:
        return {"vehicle": self.vehicle.to_dict(), "primary": self.primary,
                "track": dataclasses.asdict(self.track), "ride": dataclasses.asdict(self.ride), "sn": self.sn.to_dict()}


def _table(data, name):
    value = data.get(name, {})
    if not isinstance(value, dict):
        raise InvalidParameterError(f"{name}: must be a table, got {type(value).__name__}")
    return value


def _fields(cls, data, where):
    allowed = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise InvalidParameterError(f"{where}.{unknown[0]}: unknown field; allowed: {', '.join(sorted(allowed))}")
    return data


def config_from_dict(data: dict) -> RideConfig:
    known = {"vehicle", "primary", "track", "ride", "sn"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise InvalidParameterError(f"{unknown[0]}: unknown table; allowed: {', '.join(sorted(known))}")
    cfg = RideConfig()
    cfg.vehicle = VehicleParameters.from_dict(_table(data, "vehicle"))
    primary = _table(data, "primary")
    for model, settings in primary.items():
        if model not in MODEL_NAMES:
            raise InvalidParameterError(f"primary.{model}: unknown spring model; allowed: {', '.join(MODEL_NAMES)}")
        if not isinstance(settings, dict):
            raise InvalidParameterError(f"primary.{model}: must be a table")
        bad = sorted(set(settings) - set(PRIMARY_DEFAULTS[model]))
        if bad:
            raise InvalidParameterError(f"primary.{model}.{bad[0]}: unknown field; allowed: "
                                        f"{', '.join(sorted(PRIMARY_DEFAULTS[model]))}")
        cfg.primary[model].update(settings)
    track = dict(_table(data, "track"))
    if "roughness" in track:
        track["roughness"] = Roughness(**_fields(Roughness, _table(track, "roughness"), "track.roughness"))
    cfg.track = TrackSpec(**_fields(TrackSpec, track, "track"))
    cfg.ride = RideSettings(**_fields(RideSettings, _table(data, "ride"), "ride"))
    if "sn" in data:
        cfg.sn = sn_from_dict(_table(data, "sn"))
    return cfg


def spring_blocks(model: str, spec, cfg: RideConfig, progress=None):
    """The vehicle's springs of one model: spring_count blocks. Identical springs share one
    model build (the flexible reduction is done once); each block is its own copy."""
    if model not in MODEL_NAMES:
        raise InvalidParameterError(f"--models: unknown spring model {model!r}; allowed: {', '.join(MODEL_NAMES)}")
    s = dict(cfg.primary[model])
    n = cfg.vehicle.spring_count
    if model == "linear":
        block = linear_block(spec, rate=s["rate"])
    elif model == "chain":
        block = chain_block(spec, n_masses=int(s["n_masses"]), contact=bool(s["contact"]))
    elif model == "beam":
        block = beam_block(spec, elements_per_coil=int(s["elements_per_coil"]), contact=bool(s["contact"]))
    else:
        from coilspring.models.flexible import FlexibleModel
        from coilspring.models.solid import SolidModel

        mesh = s["mesh"]
        if mesh not in SOLID_MESHES:
            raise InvalidParameterError(f"primary.flexible.mesh: must be one of {', '.join(SOLID_MESHES)}, got {mesh!r}")
        solid = SolidModel(spec, mesh=SOLID_MESHES[mesh], progress=progress)
        flex = FlexibleModel(solid, fmax=float(s["fmax"]), progress=progress)
        contacts = ()
        if s["contact"]:
            k_n = 100.0 * flex.static_stiffness()
            contacts = flex.contact_elements(flex.contact_pairs(per_coil=int(s["contact_per_coil"])), k_n)
        block = flexible_block(flex, contacts)
    return [_copy(block) for _ in range(n)]


def _copy(block):
    return dataclasses.replace(block)


__all__ = ["RideConfig", "RideSettings", "PRIMARY_DEFAULTS", "config_from_dict", "spring_blocks"]
