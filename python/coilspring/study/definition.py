"""The study definition: base spring, varied fields, design, models and analyses, limits.

Read from a TOML file (docs/study.md) or built from the command line's shorthand
(``--vary wire_diameter=0.038:0.042:5``). Everything is checked here, before any variant runs,
so that a typo costs nothing: errors name the TOML key and the allowed values.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from coilspring.errors import InvalidParameterError
from coilspring.models import registry
from coilspring.presets import PRESETS, by_name
from coilspring.spec import END_TYPES, Damping, Material, SpringSpec, load_spec
from coilspring.study import ride as study_ride

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

DESIGNS = ("full-factorial", "latin-hypercube", "sobol")
#: What each variant computes per model: static k, the first modes (f1-f10 with labels), the
#: first |K_t| peak, and the stress per mm at the model's stress points (models that recover stress).
ANALYSES = ("stiffness", "modes", "kt_peak", "stress")
DEFAULT_MODELS = ("chain", "wave")
DEFAULT_BAND = (1.0, 200.0)
#: Spec fields a study may vary: the sizes, the end type, and material/damping constants by dotted name.
SIZE_FIELDS = ("wire_diameter", "mean_diameter", "total_coils", "active_coils", "free_height", "active_pitch")
VARIABLE_FIELDS = (SIZE_FIELDS + ("ends", "ground_arc")
                   + tuple(f"material.{f.name}" for f in dataclasses.fields(Material))
                   + tuple(f"damping.{f.name}" for f in dataclasses.fields(Damping)))
#: Varying one elastic constant drops this one from the base, so that the other two define it
#: (Material accepts any two of E, G, nu and checks a third against them).
_DERIVED_CONSTANT = {"material.shear_modulus": "youngs_modulus", "material.youngs_modulus": "shear_modulus",
                     "material.poisson_ratio": "youngs_modulus"}
_ELASTIC = {"youngs_modulus", "shear_modulus", "poisson_ratio"}


@dataclass(frozen=True)
class Variable:
    """One varied field: a range (low, high) with ``count`` levels for a full factorial, or a list
    of ``values`` (numbers or, for ``ends``, names)."""

    name: str
    low: Optional[float] = None
    high: Optional[float] = None
    count: Optional[int] = None
    values: Optional[Tuple] = None

    @property
    def categorical(self) -> bool:
        return self.values is not None and any(isinstance(v, str) for v in self.values)

    def levels(self) -> List:
        """The full-factorial levels (evenly spaced, both ends included)."""
        if self.values is not None:
            return list(self.values)
        if self.count is None:
            raise InvalidParameterError(f"vary.{self.name}.count: a full-factorial design needs a level count >= 1")
        if self.count == 1:
            return [self.low]
        step = (self.high - self.low) / (self.count - 1)
        return [self.low + i * step for i in range(self.count)]

    def at(self, u: float):
        """The value at the unit-cube coordinate u in [0, 1) (space-filling designs)."""
        if self.values is not None:
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        return self.low + u * (self.high - self.low)


@dataclass(frozen=True)
class Limit:
    """A limit on one table column: low <= value <= high (either may be None)."""

    column: str
    low: Optional[float] = None
    high: Optional[float] = None

    def holds(self, value) -> bool:
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return False
        return (self.low is None or value >= self.low) and (self.high is None or value <= self.high)

    def text(self) -> str:
        lo = "" if self.low is None else f"{self.low:g} <= "
        hi = "" if self.high is None else f" <= {self.high:g}"
        return f"{lo}{self.column}{hi}"


@dataclass(frozen=True)
class StudyDefinition:
    base: dict  # a complete spring definition (SpringSpec.to_dict form)
    variables: Tuple[Variable, ...]
    design: str = "full-factorial"
    samples: Optional[int] = None  # latin-hypercube / sobol
    seed: int = 0
    models: Tuple[str, ...] = DEFAULT_MODELS
    mesh: str = "coarse"
    analyses: Tuple[str, ...] = ANALYSES
    band: Tuple[float, float] = DEFAULT_BAND
    limits: Tuple[Limit, ...] = ()
    ride: Optional[dict] = None  # resolved ride settings (study/ride.py): fatigue damage per km
    name: str = "study"
    # The spring as installed (docs/study.md, "Installed springs"): the models' preload ("50mm",
    # "40kN"; None: unloaded) and the solid model's seats ("tied" or "contact").
    preload: Optional[str] = None
    seats: str = "tied"

    def settings(self) -> dict:
        """What every variant's result depends on besides its spec (part of its hash). The
        installed settings only when given, so that the hashes of unloaded studies stay."""
        out = {"models": list(self.models), "mesh": self.mesh, "analyses": list(self.analyses),
               "band": list(self.band), "ride": self.ride}
        if self.preload is not None:
            out["preload"] = self.preload
        if self.seats != "tied":
            out["seats"] = self.seats
        return out

    def to_dict(self) -> dict:
        return {"name": self.name, "base": self.base, "design": self.design, "samples": self.samples,
                "seed": self.seed, "variables": [dataclasses.asdict(v) for v in self.variables],
                "limits": [dataclasses.asdict(l) for l in self.limits], **self.settings()}


def _number(key, value, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidParameterError(f"{key}: must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise InvalidParameterError(f"{key}: must be > 0, got {value!r}")
    return float(value)


def _integer(key, value, minimum=1):
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InvalidParameterError(f"{key}: must be an integer >= {minimum}, got {value!r}")
    return value


def make_variable(name: str, low=None, high=None, count=None, values=None) -> Variable:
    key = f"vary.{name}"
    if name not in VARIABLE_FIELDS:
        raise InvalidParameterError(f"{key}: not a field a study can vary; allowed: {', '.join(VARIABLE_FIELDS)}")
    if values is not None:
        if low is not None or high is not None or count is not None:
            raise InvalidParameterError(f"{key}: give either values or min/max(/count), not both")
        if not isinstance(values, (list, tuple)) or not values:
            raise InvalidParameterError(f"{key}.values: must be a non-empty list")
        if name == "ends":
            bad = [v for v in values if v not in END_TYPES]
            if bad:
                raise InvalidParameterError(f"{key}.values: ends are {', '.join(map(repr, END_TYPES))}, got {bad[0]!r}")
            return Variable(name, values=tuple(values))
        return Variable(name, values=tuple(_number(f"{key}.values", v) for v in values))
    if name == "ends":
        raise InvalidParameterError(f"{key}: the end type takes values = {list(END_TYPES)!r}, not a range")
    if low is None or high is None:
        raise InvalidParameterError(f"{key}: needs min and max (and count for a full factorial), or values")
    low, high = _number(f"{key}.min", low), _number(f"{key}.max", high)
    if not high >= low:
        raise InvalidParameterError(f"{key}: max must be >= min, got min={low!r}, max={high!r}")
    if count is not None:
        count = _integer(f"{key}.count", count)
    return Variable(name, low=low, high=high, count=count)


def parse_vary(text: str) -> Variable:
    """The command-line shorthand: FIELD=MIN:MAX:COUNT, FIELD=MIN:MAX (space-filling designs),
    or FIELD=V1,V2,... (a list of values; ``ends=closed,open``)."""
    name, sep, rhs = text.partition("=")
    name, rhs = name.strip(), rhs.strip()
    if not sep or not name or not rhs:
        raise InvalidParameterError(f"--vary: expected FIELD=MIN:MAX:COUNT or FIELD=V1,V2,..., got {text!r}")
    try:
        if ":" in rhs:
            parts = rhs.split(":")
            if len(parts) not in (2, 3):
                raise ValueError
            count = int(parts[2]) if len(parts) == 3 else None
            return make_variable(name, float(parts[0]), float(parts[1]), count)
        items = [v.strip() for v in rhs.split(",") if v.strip()]
        return make_variable(name, values=items if name == "ends" else [float(v) for v in items])
    except ValueError as err:
        if isinstance(err, InvalidParameterError):
            raise
        raise InvalidParameterError(f"--vary {name}: expected MIN:MAX:COUNT (numbers, integer count) "
                                    f"or V1,V2,..., got {rhs!r}") from None


def _base_spec(table: dict, where: Path) -> dict:
    """[base]: preset = NAME or file = PATH (relative to the study file), then field overrides;
    or a complete inline spring definition."""
    table = dict(table)
    preset, path = table.pop("preset", None), table.pop("file", None)
    if preset is not None and path is not None:
        raise InvalidParameterError("base: give preset or file, not both")
    if preset is not None:
        if preset not in PRESETS:
            raise InvalidParameterError(f"base.preset: unknown preset {preset!r}; allowed: {', '.join(PRESETS)}")
        data = by_name(preset).to_dict()
    elif path is not None:
        p = Path(path)
        data = load_spec(p if p.is_absolute() else where / p).to_dict()
    else:
        data = {}
    for key, value in table.items():
        if key in ("material", "damping") and isinstance(value, dict):
            data[key] = {**data.get(key, {}), **value}
            given = set(value) & _ELASTIC
            if key == "material" and given:
                # the overrides define the constants: drop the base ones they would contradict
                drop = _ELASTIC - given if len(given) >= 2 else {_DERIVED_CONSTANT[f"material.{next(iter(given))}"]}
                for c in drop:
                    data[key].pop(c, None)
        else:
            data[key] = value
    return SpringSpec.from_dict(data).to_dict()  # validates the base (names the bad field)


def apply_values(base: dict, values: Dict[str, object]) -> dict:
    """The spring definition of one variant: the base with the varied fields set."""
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    for name, value in values.items():
        if "." in name:
            group, key = name.split(".", 1)
            data[group][key] = value
            drop = _DERIVED_CONSTANT.get(name)
            if drop and not any(f"{group}.{drop}" == n for n in values):
                data[group].pop(drop, None)
        else:
            data[name] = value
    if data.get("ends") != "closed_ground":
        data.pop("ground_arc", None)  # a ground arc applies to ground ends only (ends varied)
    return data


def make_definition(base: dict, variables: Sequence[Variable], *, design="full-factorial", samples=None, seed=0,
                    models=DEFAULT_MODELS, mesh="coarse", analyses=ANALYSES, band=DEFAULT_BAND, limits=(),
                    ride=None, name="study", preload=None, seats="tied") -> StudyDefinition:
    """Checks every setting and returns the definition (errors name the TOML key)."""
    if design not in DESIGNS:
        raise InvalidParameterError(f"study.design: unknown design {design!r}; allowed: {', '.join(DESIGNS)}")
    names = [v.name for v in variables]
    if not variables:
        raise InvalidParameterError("vary: a study needs at least one varied field (TOML [vary] or --vary)")
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise InvalidParameterError(f"vary.{dup}: given twice")
    if design == "full-factorial":
        for v in variables:
            if v.values is None and v.count is None:
                raise InvalidParameterError(f"vary.{v.name}.count: a full-factorial design needs a level count")
        if samples is not None:
            raise InvalidParameterError("study.samples: only for latin-hypercube and sobol designs "
                                        "(a full factorial has the product of the level counts)")
    else:
        if samples is None:
            raise InvalidParameterError(f"study.samples: a {design} design needs the number of variants (>= 1)")
        samples = _integer("study.samples", samples)
    seed = _integer("study.seed", seed, minimum=0)
    if "ground_arc" in names and "ends" not in names and base.get("ends") != "closed_ground":
        raise InvalidParameterError(f"vary.ground_arc: the base spring's ends are {base.get('ends')!r}; a ground arc "
                                    "needs ends = 'closed_ground' ([base] ends, or vary ends)")
    models = tuple(models)
    if not models:
        raise InvalidParameterError("study.models: at least one model")
    for m in models:
        if m not in registry.MODEL_NAMES:
            raise InvalidParameterError(f"study.models: unknown model {m!r}; allowed: {', '.join(registry.MODEL_NAMES)}")
    registry.check_mesh_level(mesh)
    analyses = tuple(analyses)
    for a in analyses:
        if a not in ANALYSES:
            raise InvalidParameterError(f"study.analyses: unknown analysis {a!r}; allowed: {', '.join(ANALYSES)}")
    if "stress" in analyses and "kt_peak" not in analyses:
        raise InvalidParameterError("study.analyses: 'stress' needs 'kt_peak' (stress is also given at the peak)")
    if len(band) != 2:
        raise InvalidParameterError(f"study.band: [f_low, f_high] in Hz, got {band!r}")
    band = (_number("study.band", band[0]), _number("study.band", band[1]))
    if not (0 < band[0] < band[1]):
        raise InvalidParameterError(f"study.band: need 0 < f_low < f_high Hz, got {list(band)!r}")
    for limit in limits:
        check_limit_column(limit.column, models, analyses, ride)
    if ride is not None:
        ride = study_ride.normalise(ride)
    preload, seats = _installed(preload, seats, models)
    return StudyDefinition(base=base, variables=tuple(variables), design=design, samples=samples, seed=seed,
                           models=models, mesh=mesh, analyses=analyses, band=band, limits=tuple(limits),
                           ride=ride, name=str(name), preload=preload, seats=seats)


def _installed(preload, seats, models):
    """Checks study.preload and study.seats: (the preload as given, or None; the seats)."""
    from coilspring.models.preload import parse_preload
    from coilspring.models.solid import SEATS

    if preload is not None:
        if not isinstance(preload, str):
            raise InvalidParameterError(f"study.preload: an installed deflection or force such as '50mm' or '40kN', "
                                        f"got {preload!r}")
        try:
            parse_preload(preload)
        except InvalidParameterError as err:
            raise InvalidParameterError(f"study.{err}") from None
        if not set(models) & set(registry.PRELOAD_MODELS):
            raise InvalidParameterError(f"study.preload: none of the models {', '.join(models)} has a preload; "
                                        f"these do: {', '.join(registry.PRELOAD_MODELS)}")
    if seats not in SEATS:
        raise InvalidParameterError(f"study.seats: must be one of {', '.join(SEATS)}, got {seats!r}")
    if seats != "tied":
        if preload is None:
            raise InvalidParameterError("study.seats: contact seats need study.preload (the free spring touches "
                                        "its plates at points only)")
        if not set(models) & {"solid", "flexible"}:
            raise InvalidParameterError(f"study.seats: only the solid and flexible models have contact seats, "
                                        f"not {', '.join(models)}")
    return preload, seats


def check_limit_column(column: str, models, analyses, ride) -> None:
    """A limit must name a column the study will have (stress columns: any stress point)."""
    allowed = list(VARIABLE_FIELDS)
    for m in models:
        if "stiffness" in analyses:
            allowed.append(f"{m}.k_N_per_m")
        if "modes" in analyses:
            allowed += [f"{m}.f{j}_Hz" for j in range(1, 11)]
        if "kt_peak" in analyses:
            allowed += [f"{m}.kt_peak_Hz", f"{m}.kt_peak_N_per_m"]
    stress = [f"{m}.stress_{w}_MPa_per_mm." for m in models for w in ("static", "kt_peak")] if "stress" in analyses else []
    if ride is not None:
        allowed += [study_ride.COLUMN, study_ride.LIFE_COLUMN]
        stress += list(study_ride.GAUGE_PREFIXES)
    if column in allowed or any(column.startswith(p) and len(column) > len(p) for p in stress):
        return
    raise InvalidParameterError(f"limits.{column}: not a column of this study; allowed: {', '.join(allowed)}"
                                + (f", or {stress[0]}<stress point> and the like" if stress else ""))


def _limits(table) -> List[Limit]:
    out = []
    if not isinstance(table, dict):
        raise InvalidParameterError("limits: must be a table of COLUMN = {min = ..., max = ...}")
    for column, rule in table.items():
        if not isinstance(rule, dict) or not rule or set(rule) - {"min", "max"}:
            raise InvalidParameterError(f"limits.{column}: must be {{min = X}}, {{max = Y}} or both")
        lo = _number(f"limits.{column}.min", rule["min"]) if "min" in rule else None
        hi = _number(f"limits.{column}.max", rule["max"]) if "max" in rule else None
        out.append(Limit(column, lo, hi))
    return out


_STUDY_KEYS = {"name", "design", "samples", "seed", "models", "mesh", "analyses", "band", "preload", "seats"}
_TOP_KEYS = {"study", "base", "vary", "limits", "ride"}


def load_study(path, extra_variables: Sequence[Variable] = (), **overrides) -> StudyDefinition:
    """Reads STUDY.toml; ``extra_variables`` (from --vary) replace or add varied fields, and
    ``overrides`` (design, samples, models, ...) replace [study] settings."""
    path = Path(path)
    if not path.is_file():
        raise InvalidParameterError(f"study: no such file {str(path)!r}")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise InvalidParameterError(f"study: {path.name} is not valid TOML: {err}") from None
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise InvalidParameterError(f"{unknown[0]}: unknown table; allowed: {', '.join(sorted(_TOP_KEYS))}")
    study = dict(data.get("study", {}))
    bad = sorted(set(study) - _STUDY_KEYS)
    if bad:
        raise InvalidParameterError(f"study.{bad[0]}: unknown key; allowed: {', '.join(sorted(_STUDY_KEYS))}")
    base = _base_spec(data.get("base", {"preset": "paper"}), path.parent)
    variables = {}
    for name, rule in data.get("vary", {}).items():
        if not isinstance(rule, dict):
            raise InvalidParameterError(f"vary.{name}: must be {{min, max, count}} or {{values = [...]}}")
        extra = set(rule) - {"min", "max", "count", "values"}
        if extra:
            raise InvalidParameterError(f"vary.{name}.{sorted(extra)[0]}: unknown key; allowed: min, max, count, values")
        variables[name] = make_variable(name, rule.get("min"), rule.get("max"), rule.get("count"), rule.get("values"))
    for v in extra_variables:
        variables[v.name] = v
    study.update({k: v for k, v in overrides.items() if v is not None})
    study.setdefault("name", path.stem)
    ride = study_ride.normalise(data["ride"], path.parent) if "ride" in data else None
    return make_definition(base, list(variables.values()), limits=_limits(data.get("limits", {})),
                           ride=ride, **study)
