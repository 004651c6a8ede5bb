"""Fatigue of the spring wire: stress measures, S-N curve with Goodman, rainflow and spectral
(Dirlik, Tovo-Benasciutti, narrow-band) Miner damage, life in km. docs/fatigue.md."""
from coilspring.fatigue.damage import (SPECTRAL_METHODS, DamageResult, narrowband_damage_closed_form,
                                       rainflow_cycles, rainflow_damage, spectral_damage)
from coilspring.fatigue.material import ILLUSTRATIVE_SN, MEASURES, SNCurve, load_sn, sn_from_dict
from coilspring.fatigue.measures import principal, pure_shear_measures, stress_measures

__all__ = ["SNCurve", "ILLUSTRATIVE_SN", "MEASURES", "load_sn", "sn_from_dict", "principal", "stress_measures",
           "pure_shear_measures", "DamageResult", "SPECTRAL_METHODS", "rainflow_cycles", "rainflow_damage",
           "spectral_damage", "narrowband_damage_closed_form"]
