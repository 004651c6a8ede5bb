"""The installed-spring comparison (issue 18): each effect is the change between two of the four
cases, and the section writes its tables and data (synthetic cases: the models themselves are
tested in test_contact_seats.py, test_preload.py and test_ground_ends.py)."""
import csv

import numpy as np
import pytest

import coilspring as cs
from coilspring.report import write_csv
from coilspring.report.html import Page
from coilspring.report.installed import (EFFECTS, KT_FREQUENCIES, KT_READ_HZ, MODE_COUNT, InstalledCase,
                                         effect_rows, installed_cases, write_installed_section)


def _case(name, k, f1):
    freqs = f1 * np.arange(1, MODE_COUNT + 1)
    return InstalledCase(name, name, k, None, freqs, ["bending"] * MODE_COUNT,
                         k * (1 + (KT_FREQUENCIES / (2 * f1)) ** 2) + 0j)


CASES = [_case("tied", 500e3, 64.0), _case("preloaded", 495e3, 63.0), _case("contact", 410e3, 54.0),
         _case("ground", 460e3, 59.0)]
for _c, _f in zip(CASES[1:], (25.08e3, 18.80e3, 18.79e3)):
    _c.force, _c.path = _f, (np.array([0.025, 0.05]), np.array([0.49 * _f, _f]))
CASES[2].seated = np.array([False, True])  # contact seats: the first step not yet seated


def test_each_effect_is_the_change_between_its_two_cases():
    rows = {r[0]: r for r in effect_rows(CASES)}
    by = {c.name: c for c in CASES}
    assert [e for e, *_ in EFFECTS] == list(rows)
    for effect, a, b in EFFECTS:
        _, dk, df, kt = rows[effect]
        assert dk == pytest.approx(by[b].static_stiffness / by[a].static_stiffness - 1, rel=1e-12)
        np.testing.assert_allclose(df, by[b].frequencies / by[a].frequencies - 1, rtol=1e-12)
        for f, x in zip(KT_READ_HZ, kt):
            i = np.argmin(np.abs(KT_FREQUENCIES - f))
            assert x == pytest.approx(abs(by[b].transfer[i]) / abs(by[a].transfer[i]) - 1, rel=1e-12)


def test_the_section_writes_its_tables(tmp_path):
    page = Page("installed")
    write_installed_section(page, CASES, tmp_path, write_csv)
    html = page.render()
    assert "contact seats" in html and "ground ends" in html
    assert "25.08 kN" in html and "50.0" in html  # the force-deflection table
    assert f"{0.49 * 18.80:.2f} kN (not seated)" in html and "18.80 kN (not seated)" not in html
    assert html.count("(not seated)") == 1
    with open(tmp_path / "installed.csv") as fh:
        rows = list(csv.reader(fh))
    assert [r[0] for r in rows[1:]] == [c.name for c in CASES]
    assert float(rows[3][1]) == pytest.approx(410e3)
    assert (tmp_path / "installed_transfer.csv").stat().st_size > 0


def test_bad_input_is_refused():
    with pytest.raises(cs.InvalidParameterError, match="preload"):
        installed_cases(cs.presets.paper(), preload=None)
    with pytest.raises(cs.InvalidParameterError, match="ends"):
        installed_cases(cs.presets.helix())


def test_a_failing_installed_comparison_is_reported_not_fatal(tmp_path, monkeypatch):
    import coilspring.report.installed as installed
    from coilspring.report import build_report

    def fails(*args, **kwargs):
        raise cs.SolverError("matrix is not positive definite")

    monkeypatch.setattr(installed, "installed_cases", fails)
    result = build_report(cs.presets.paper(), tmp_path, models=("linear",), quiet=True, simulate=False,
                          installed=True)
    html = (tmp_path / "index.html").read_text()
    assert "not available: SolverError" in html and result.sections
