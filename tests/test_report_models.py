"""The report with the real models on the coarse mesh: each model's section is produced
through its public verbs, its files parse and hold finite numbers, and its figures are sane
against the classical ones."""
import csv
import json

import numpy as np
import pytest

import coilspring
from coilspring.models import registry as model_registry
from coilspring.report import build_report
from coilspring.report.compute import SweepSettings

REAL_MODELS = [n for n in model_registry.MODEL_NAMES if n != "linear"]


@pytest.fixture(scope="module")
def coarse_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("models")
    result = build_report(coilspring.presets.paper(), out, models=("linear", *REAL_MODELS), mesh="coarse", quiet=True,
                          sweep=SweepSettings(duration=2.0, f_end=100.0))
    return result


@pytest.mark.parametrize("name", REAL_MODELS)
def test_model_section_from_public_verbs(coarse_report, name):
    s = next(s for s in coarse_report.sections if s.name == name)
    assert s.available, s.unavailable_reason
    assert not s.problems, s.problems
    k_classical = coilspring.classical_figures(coilspring.presets.paper()).rate_textbook
    assert s.static_stiffness == pytest.approx(k_classical, rel=0.15)
    out = coarse_report.out_dir
    if s.modes is not None and len(s.modes):
        assert set(s.modes.labels) <= {"expansion", "twist", "bending"}
        assert np.all(np.diff(s.modes.frequencies) >= 0) and s.modes.frequencies[0] > 20
    if s.harmonic is not None:
        with open(out / f"dynamic_stiffness_{name}.csv") as fh:
            rows = list(csv.reader(fh))
        data = np.array(rows[1:], dtype=float)
        assert np.all(np.isfinite(data))
        assert data[0, rows[0].index("K_t_abs")] == pytest.approx(s.static_stiffness, rel=0.02)
    summary = json.loads((out / "report.json").read_text())
    assert summary["models"][name]["available"] is True
