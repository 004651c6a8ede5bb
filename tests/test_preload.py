"""Preload with geometric stiffness (issue 18, part 1): the TET10 model compressed to its
installed height by geometrically nonlinear statics, and its modes about that state, against
CalculiX (*STEP, NLGEOM static, then *STEP, PERTURBATION *FREQUENCY) on the same mesh."""
import numpy as np
import pytest

import coilspring as cs
from coilspring.io import calculix
from coilspring.models.preload import parse_preload
from coilspring.models.solid import MeshOptions, SolidModel

COARSE = MeshOptions(section_divisions=6, segments_per_coil=16)
DEFLECTION = 0.05  # 50 mm, the paper spring's installed compression scale


def test_parse_preload():
    assert parse_preload("50mm") == ("displacement", pytest.approx(0.05))
    assert parse_preload("40kN") == ("force", pytest.approx(4e4))
    assert parse_preload({"force": 1.5e4}) == ("force", 1.5e4)
    assert parse_preload(None) is None
    for bad in ("50", "-3mm", "50 furlongs", {"weight": 3}, "0mm"):
        with pytest.raises(cs.InvalidParameterError, match="preload"):
            parse_preload(bad)


@pytest.fixture(scope="module")
def models():
    spec = cs.presets.paper()
    free = SolidModel(spec, mesh=COARSE)
    loaded = SolidModel(spec, mesh=COARSE, preload=f"{DEFLECTION * 1e3:g}mm")
    return free, loaded


def test_preload_path_and_force_target(models):
    free, loaded = models
    p = loaded.preload
    k = free.static_stiffness()
    assert p["displacement"] == pytest.approx(DEFLECTION, rel=1e-12)
    # Geometric nonlinearity of a 16 % compression: close to, but not equal to, k delta.
    assert p["force"] == pytest.approx(k * DEFLECTION, rel=0.05)
    assert p["force"] != pytest.approx(k * DEFLECTION, rel=1e-4)
    assert len(p["path_force"]) == p["steps"] and np.all(np.diff(p["path_force"]) > 0)
    # A force target lands on the same state: the deflection to the Newton tolerance (1e-9 of the
    # seat force) divided by the tangent stiffness.
    by_force = SolidModel(cs.presets.paper(), mesh=COARSE, preload={"force": p["force"]})
    assert by_force.preload["displacement"] == pytest.approx(DEFLECTION, rel=1e-7)
    with pytest.raises(cs.InvalidParameterError, match="preload"):
        SolidModel(cs.presets.paper(), mesh=COARSE, preload="400mm")


def test_a_failing_load_step_is_cut_back_and_lands_on_the_same_state(models):
    # One 50 mm step with at most 2 Newton iterations does not converge: it starts again from the
    # free state at half the size, sub-steps grow again after each success, and the last one lands
    # on the equilibrium that four ordinary steps reach. Both are solved to the Newton tolerance
    # (1e-9 of the seat force); 100x that on the force.
    _, loaded = models
    cut = SolidModel(cs.presets.paper(), mesh=COARSE)._core.apply_preload("displacement", DEFLECTION, 1,
                                                                            max_iterations=2)
    assert loaded.preload["cutbacks"] == 0 and cut["cutbacks"] >= 1
    assert cut["steps"] == 1 and cut["path_displacement"] == [pytest.approx(DEFLECTION, rel=1e-12)]
    assert cut["force"] == pytest.approx(loaded.preload["force"], rel=1e-7)


@pytest.mark.skipif(calculix.ccx_executable() is None, reason="CalculiX (ccx) not installed")
def test_preload_against_calculix_on_the_same_mesh(models, tmp_path):
    free, loaded = models
    ref = calculix.run_preload_frequencies(free, DEFLECTION, 8, workdir=tmp_path)
    # Force-deflection within 0.1 % (issue 18): both solve the same discrete equations (C3D10,
    # total Lagrangian, linear elastic = St. Venant-Kirchhoff, the same quadrature), so the
    # difference is ccx's Newton tolerance and its 7 printed digits.
    assert loaded.preload["force"] == pytest.approx(ref["force"], rel=1e-3)
    # Preloaded frequencies within 0.05 %.
    ours = loaded.modes(8).frequencies
    np.testing.assert_allclose(ours, ref["frequencies"], rtol=5e-4)
    # ... and the preload moves them by more than that (the check has teeth).
    unloaded = free.modes(8).frequencies
    assert np.max(np.abs(ours / unloaded - 1)) > 10 * 5e-4


def test_cli_rejects_a_bad_preload_for_every_model(capsys):
    from coilspring.cli import main

    code = main(["modes", "--models", "chain", "--mesh", "coarse", "--preload", "50furlongs", "--quiet"])
    assert code == 2 and "preload" in capsys.readouterr().err
