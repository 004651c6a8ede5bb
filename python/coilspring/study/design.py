"""The variants of a study: a full factorial over the levels, or a space-filling sample of the
unit cube (Latin hypercube or scrambled Sobol, scipy.stats.qmc) scaled to the ranges.

Each variant is (index, values, spec dict or None, validation error or None): a variant whose
spring definition is invalid (coils overlapping, D/d out of range) keeps its row with the
validator's message; it is never dropped.
"""
from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from coilspring.spec import SpringSpec
from coilspring.study.definition import StudyDefinition, apply_values


@dataclass
class Variant:
    index: int
    values: Dict[str, object]  # varied field -> value
    spec: dict  # the variant's spring definition (as given; validated or not)
    error: Optional[str] = None  # the validator's message if the definition is invalid
    warnings: List[str] = field(default_factory=list)


def unit_sample(definition: StudyDefinition):
    """samples x fields points in [0, 1) from the space-filling design."""
    from scipy.stats import qmc

    d = len(definition.variables)
    if definition.design == "latin-hypercube":
        return qmc.LatinHypercube(d=d, seed=definition.seed).random(definition.samples)
    engine = qmc.Sobol(d=d, scramble=True, seed=definition.seed)
    with warnings.catch_warnings():  # Sobol's balance note for n not a power of 2 (docs/study.md)
        warnings.simplefilter("ignore", UserWarning)
        return engine.random(definition.samples)


def points(definition: StudyDefinition) -> List[Dict[str, object]]:
    names = [v.name for v in definition.variables]
    if definition.design == "full-factorial":
        grids = [v.levels() for v in definition.variables]
        return [dict(zip(names, combo)) for combo in itertools.product(*grids)]
    return [{v.name: v.at(float(u)) for v, u in zip(definition.variables, row)} for row in unit_sample(definition)]


def variants(definition: StudyDefinition) -> List[Variant]:
    out = []
    for i, values in enumerate(points(definition)):
        spec = apply_values(definition.base, values)
        v = Variant(i, values, spec)
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                v.spec = SpringSpec.from_dict(spec).to_dict()  # the completed, validated definition
            v.warnings = [str(w.message) for w in caught]
        except (ValueError, TypeError) as err:  # InvalidParameterError is a ValueError
            v.error = str(err)
        out.append(v)
    return out
