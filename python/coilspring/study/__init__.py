"""Design studies: many variants of a spring, run on local worker processes or a Dask cluster.

definition (the study file and --vary shorthand), design (the variants), evaluate (one variant,
in a worker), store (one record per variant under its hash), local_pool and dask_runner
(execution), runner (the study), table (CSV / Parquet). See docs/study.md.
"""
from coilspring.study.definition import StudyDefinition, Variable, Limit, load_study, make_definition, parse_vary
from coilspring.study.runner import StudyResult, run_study

__all__ = ["StudyDefinition", "Variable", "Limit", "load_study", "make_definition", "parse_vary",
           "StudyResult", "run_study"]
