"""The report folder: files exist, parse, hold finite numbers, and say what is missing.

Model sections come from a stand-in model with closed-form answers (tests/fake_models.py),
registered under the names 'chain' and 'solid'; the real models' own reports are exercised in
test_report_models.py on the coarse mesh.
"""
import csv
import json
from dataclasses import replace

import numpy as np
import pytest

import coilspring
import fake_models
from coilspring.models import registry
from coilspring.report import build_report


def read_csv(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def _beam_not_buildable(spec, settings, progress, cache):
    raise ImportError("no beam model in this build")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    fake_models.install(mp)
    mp.setitem(registry.MODELS, "beam", replace(registry.MODELS["beam"], build=_beam_not_buildable))
    try:
        out = tmp_path_factory.mktemp("report")
        result = build_report(coilspring.presets.paper(), out, models=("linear", "chain", "solid", "beam"),
                              mesh="coarse", quiet=True)
    finally:
        mp.undo()
    return result


def test_report_files_exist_and_hold_finite_numbers(report):
    out = report.out_dir
    expected = {"index.html", "report.json", "spec.json", "classical.csv", "static_stiffness.csv", "modes.csv",
                "dynamic_stiffness_linear.csv", "dynamic_stiffness_chain.csv", "dynamic_stiffness_solid.csv",
                "sweep_chain.csv", "sweep_spectrum_chain.csv", "sweep_stiffness_chain.csv", "stress_chain.csv",
                "chain.vtu", "solid.vtu"}
    assert expected <= set(report.files)
    for name in report.files:
        if name.endswith(".csv"):
            header, rows = read_csv(out / name)
            assert rows, name
            numeric = [[float(v) for v in r if _is_number(v)] for r in rows]
            assert all(np.all(np.isfinite(r)) for r in numeric), name
    summary = json.loads((out / "report.json").read_text())
    assert summary["reference_model"] == "solid"
    assert summary["models"]["beam"]["available"] is False
    assert "building it failed" in summary["models"]["beam"]["unavailable_reason"]
    assert "no beam model in this build" in summary["models"]["beam"]["unavailable_reason"]
    assert json.loads((out / "spec.json").read_text())["wire_diameter"] == 0.04


def _is_number(v):
    try:
        float(v)
        return True
    except ValueError:
        return False


def test_report_numbers_are_the_models_numbers(report):
    out = report.out_dir
    fig = coilspring.classical_figures(coilspring.presets.paper())
    _, rows = read_csv(out / "static_stiffness.csv")
    static = {r[0]: (float(r[1]), float(r[2])) for r in rows}
    assert static["linear"][0] == pytest.approx(fig.rate_textbook)
    assert static["solid"][1] == 0.0
    _, rows = read_csv(out / "modes.csv")
    first = [float(r[2]) for r in rows if r[0] == "chain" and r[1] == "1"]
    assert first == [pytest.approx(fig.surge_frequency)] and len([r for r in rows if r[0] == "chain"]) >= 8
    header, rows = read_csv(out / "dynamic_stiffness_chain.csv")
    data = np.array(rows, dtype=float)
    f, kt = data[:, 0], data[:, header.index("K_t_abs")]
    assert f.min() == 1.0 and f.max() == 200.0
    assert kt[0] == pytest.approx(fig.rate_textbook, rel=1e-3)  # -> static stiffness at 1 Hz
    # The grid is refined around the first mode: the peak is resolved (half-power points inside).
    half_power = np.abs(f - fig.surge_frequency) < 0.5 * 0.01 * fig.surge_frequency  # eta = 0.01
    assert half_power.sum() >= 8
    # The K_t estimated from the simulated sweep matches harmonic() away from the ends.
    header, rows = read_csv(out / "sweep_stiffness_chain.csv")
    est = np.array(rows, dtype=float)
    ref = fake_models.AxialWaveModel(coilspring.presets.paper())._wave(est[:, 0], 0.0)
    assert np.median(np.abs(est[:, header.index("K_t_abs")] / np.abs(ref) - 1)) < 0.01


def test_html_is_self_contained_and_lists_missing_models(report):
    html = (report.out_dir / "index.html").read_text()
    assert html.count("data:image/png;base64,") >= 6
    assert 'src="http' not in html and "<script" not in html
    assert "not available" in html and "Timoshenko beam" in html
    for title in ("Static stiffness", "Constrained modes", "Transfer dynamic stiffness", "Point dynamic stiffness",
                  "Bottom reaction force under a sweep", "Dynamic von Mises stress", "Mesh and mode shapes"):
        assert title in html


def test_model_failure_is_reported_not_fatal(tmp_path, monkeypatch):
    fake_models.install(monkeypatch, names=("chain",))

    def broken(self, frequencies, progress=None):
        raise coilspring.SolverError("singular matrix at 65 Hz")

    monkeypatch.setattr(fake_models.AxialWaveModel, "harmonic", broken)
    result = build_report(coilspring.presets.paper(), tmp_path, models=("linear", "chain"), mesh="coarse",
                          quiet=True, simulate=False)
    chain = next(s for s in result.sections if s.name == "chain")
    assert chain.problems["harmonic"] == "SolverError: singular matrix at 65 Hz"
    assert "harmonic failed: SolverError: singular matrix" in (tmp_path / "index.html").read_text()
