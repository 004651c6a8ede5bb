"""coilspring: dynamic behaviour of helical coil springs.

Models of one spring definition (:class:`SpringSpec`) with the same verbs
(``static_stiffness()``, ``modes()``, ``harmonic(freqs)``, ``simulate(excitation)``):

- :class:`LinearSpring`    massless linear force element (the multibody default)
- :class:`ChainModel`      mass-spring chain with coil contact
- :class:`BeamModel`       Timoshenko beam elements along the helix
- :class:`WaveModel`       exact dynamic stiffness (wave method) of the helix
- :class:`SolidModel`      10-node tetrahedral solid model of the wire
- :class:`FlexibleModel`   Craig-Bampton reduction of the solid model with stress recovery
"""
from importlib import import_module

from coilspring import presets
from coilspring.classical import classical_figures
from coilspring.errors import Cancelled, CoilspringError, InsufficientMemoryError, InvalidParameterError, SolverError
from coilspring.models.linear import LinearSpring
from coilspring.results import HarmonicResponse, Modes
from coilspring.spec import Damping, Material, SpringSpec, load_spec, save_spec

__version__ = "0.1.0"

# Models that live in their own modules, imported on first use to keep start-up fast.
_LAZY = {
    "ChainModel": "coilspring.models.chain",
    "BeamModel": "coilspring.models.beam",
    "WaveModel": "coilspring.models.wave",
    "SolidModel": "coilspring.models.solid",
    "FlexibleModel": "coilspring.models.flexible",
    "FittedSpring": "coilspring.models.fitted",
    "FitError": "coilspring.fitting",
    "fit_seat_matrix": "coilspring.fitting.seat_matrix",
}


def __getattr__(name):
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'coilspring' has no attribute {name!r}")


__all__ = [
    "SpringSpec", "Material", "Damping", "load_spec", "save_spec", "presets", "classical_figures",
    "LinearSpring", "Modes", "HarmonicResponse",
    "CoilspringError", "InvalidParameterError", "InsufficientMemoryError", "SolverError", "Cancelled", *_LAZY,
]

# Design studies (coilspring.study, docs/study.md): its public names, imported on first use.
_STUDY_NAMES = ("StudyDefinition", "Variable", "Limit", "load_study", "make_definition", "parse_vary",
                "StudyResult", "run_study")
_LAZY.update({name: "coilspring.study" for name in _STUDY_NAMES})
__all__ += list(_STUDY_NAMES)
