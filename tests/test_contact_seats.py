"""Contact seats (issue 18, part 2): the preloaded spring between two rigid plates in unilateral,
sticking contact, with unground (closed) and ground ends; the contact state is a contact
solution, and the state it settles on, frozen (its closed nodes held where they are), gives
CalculiX the same force and preloaded modes."""
import dataclasses

import numpy as np
import pytest

import coilspring as cs
from coilspring.io import calculix
from coilspring.models.solid import MeshOptions, SolidModel

COARSE = MeshOptions(section_divisions=6, segments_per_coil=16)
DEFLECTION = 0.05
NEWTON_TOLERANCE = 1e-9  # PreloadRequest.tolerance: the free residual relative to the seat force


GROUND = dataclasses.replace(cs.presets.paper(), ends="closed_ground", ground_arc=0.25, name="paper-ground")
_SEATED = {}


def _seated(ends):
    if ends not in _SEATED:
        spec = cs.presets.paper() if ends == "closed" else GROUND
        _SEATED[ends] = SolidModel(spec, mesh=COARSE, preload=f"{DEFLECTION * 1e3:g}mm", seats="contact")
    return _SEATED[ends]


@pytest.fixture(scope="module", params=["closed", "closed_ground"])
def seated(request):
    return _seated(request.param)


@pytest.fixture(scope="module")
def tied():
    return SolidModel(cs.presets.paper(), mesh=COARSE)


def test_the_contact_state_is_a_contact_solution(seated):
    _assert_contact_solution(seated)


def test_the_default_mesh_settles_on_the_same_contact_points():
    # The report's mesh (12/24), where the first guess once tilted the spring into an indefinite
    # tangent: the linear active-set passes settle it (about 60 s), on a contact solution that
    # closes the coarse mesh's points, the wire tip and 0.4 turn from it on each plate.
    fine = SolidModel(cs.presets.paper(), mesh="default", preload=f"{DEFLECTION * 1e3:g}mm", seats="contact")
    _assert_contact_solution(fine)
    coarse = _seated("closed")
    for side in ("bottom", "top"):
        turns = [np.sort(m.mesh.theta[m.preload[f"{side}_contact"]]) / (2 * np.pi) for m in (fine, coarse)]
        np.testing.assert_allclose(*turns, atol=1e-9)


def _assert_contact_solution(seated):
    p = seated.preload
    spec = seated.spec
    force = p["force"]
    assert p["displacement"] == pytest.approx(DEFLECTION, rel=1e-12)
    # No open node below its plate by more than the gap tolerance (1e-6 of the wire diameter).
    assert p["max_penetration"] <= 1e-6 * spec.wire_diameter
    # Every closed node presses (the active set opens pulling ones down to 10x the Newton tolerance).
    for side in ("bottom", "top"):
        assert len(p[f"{side}_contact"]) >= 2
        assert min(p[f"{side}_contact_force"]) >= -10 * NEWTON_TOLERANCE * force
        # Each plate carries the seat force: the free residual is below the tolerance.
        assert sum(p[f"{side}_contact_force"]) == pytest.approx(force, rel=100 * NEWTON_TOLERANCE)
    # Closed nodes lie on their plates.
    u = p["displacement_field"].reshape(-1, 3)
    z = seated.mesh.nodes[:, 2] + u[:, 2]
    np.testing.assert_allclose(z[p["bottom_contact"]], 0.0, atol=1e-12)
    np.testing.assert_allclose(z[p["top_contact"]], spec.free_height - DEFLECTION, rtol=1e-12)
    assert np.all(np.diff(p["path_force"]) > 0)
    assert all(p["path_seated"])  # every load step's state is a contact solution too (12.5 mm on)


def test_contact_seats_are_softer_than_rigid_ties(seated, tied):  # tied: the closed spring's ties
    # The end coils, free to deflect between their contacts, add flexibility that the rigid ties
    # of the whole end zones remove; so both the secant and the tangent stiffness drop.
    assert seated.preload["force"] < tied.static_stiffness() * DEFLECTION
    assert seated.static_stiffness() < tied.static_stiffness()


def test_a_ground_end_seats_on_its_flat():
    # The flat lies in the seat plane, the lowest part of a ground end: the plate closes on it.
    ground = _seated("closed_ground")
    for side in ("bottom", "top"):
        assert set(ground.preload[f"{side}_contact"]) & set(ground.mesh.node_sets[f"{side}_flat"])


@pytest.mark.skipif(calculix.ccx_executable() is None, reason="CalculiX (ccx) not installed")
def test_the_settled_contact_state_against_calculix(seated, tied, tmp_path):
    p = seated.preload
    held = np.concatenate([p["bottom_contact"], p["top_contact"]])
    u = p["displacement_field"].reshape(-1, 3)
    free = tied if seated.spec.ends == "closed" else SolidModel(seated.spec, mesh=COARSE)
    ref = calculix.run_held_preload_frequencies(free, held, u[held], p["top_contact"], 10, workdir=tmp_path)
    # The same discrete equations (C3D10 total Lagrangian, the same held DOFs): the issue's
    # 0.1 % on the force and 0.05 % on the frequencies hold with a wide margin (ccx prints 7 digits).
    assert p["force"] == pytest.approx(ref["force"], rel=1e-3)
    np.testing.assert_allclose(seated.modes(10).frequencies, ref["frequencies"], rtol=5e-4)


def test_a_spring_that_is_not_seated_yet_is_marked_and_refused_as_the_final_state():
    # Unground ends at 10 mm: the spring stands on its wire tips, where one point per plate would
    # let it roll; the plate keeps a second closed node, which pulls. That load step is marked
    # not seated; 20 mm is seated (both closed nodes of each plate press).
    path = SolidModel(cs.presets.paper(), mesh=COARSE, preload="20mm", preload_steps=2, seats="contact").preload
    assert path["path_seated"] == [False, True]
    assert min(path["bottom_contact_force"] + path["top_contact_force"]) > 0
    # Such a state as the installed one is no contact solution: an error that says so.
    with pytest.raises(cs.SolverError, match="at 10 mm the spring is not seated.*give a larger preload"):
        SolidModel(cs.presets.paper(), mesh=COARSE, preload="10mm", preload_steps=1, seats="contact")


def test_modes_near_a_mechanism_are_returned_and_equal_scipys():
    # Frictionless plates at 12.5 mm: the ground-end spring is seated, yet close to leaning over
    # between its plates (lowest mode 1.25 Hz against 30 Hz and up). |K x| of that mode is tiny
    # against |K| |x|, so its residual relative to |K x| cannot reach 1e-6 (rounding alone gives
    # about 5e-5 here); modes() used to refuse such pairs as unconverged. The pairs must
    # come out and agree with scipy's shift-invert eigsh (SuperLU) on the same tangent matrices.
    scipy_linalg = pytest.importorskip("scipy.sparse.linalg")
    import scipy.sparse as sp

    m = SolidModel(GROUND, mesh=COARSE, preload="12.5mm", preload_steps=5, seats="contact", friction="frictionless")
    assert m.preload["path_seated"][-1]
    modes = m.modes(10)
    K, M = (sp.csc_matrix(a)[:m._core.free_dof_count, :m._core.free_dof_count] for a in m.reduced_matrices())
    K, M = (a + sp.tril(a, -1).T for a in (sp.tril(K), sp.tril(M)))  # the lower triangle is the matrix
    w = scipy_linalg.eigsh(K.tocsc(), 10, M.tocsc(), sigma=0.0, return_eigenvectors=False)
    # Separated modes (> 10 % apart) have eigenvalues accurate to the square of the residual in
    # both solvers: 1e-6 is a wide bound of both errors (measured: 5e-8 on the 1.25 Hz mode).
    np.testing.assert_allclose(modes.frequencies, np.sort(np.sqrt(w)) / (2 * np.pi), rtol=1e-6)
    assert modes.frequencies[0] < 0.1 * modes.frequencies[1]  # the near-mechanism mode is among them


def test_contact_seats_need_a_preload_and_valid_options():
    for kwargs, word in (({"seats": "contact"}, "preload"), ({"seats": "glued", "preload": "5mm"}, "seats"),
                         ({"seats": "contact", "preload": "5mm", "friction": "greasy"}, "friction")):
        with pytest.raises(cs.InvalidParameterError, match=word):
            SolidModel(cs.presets.paper(), mesh=COARSE, **kwargs)


def test_cli_passes_the_seats_to_the_solid_model_only(capsys):
    from coilspring.cli import main

    assert main(["modes", "--models", "chain", "--mesh", "coarse", "--seats", "nailed", "--quiet"]) == 2
    # The solid model gets them (and says that contact seats need a preload) ...
    assert main(["modes", "--models", "solid", "--mesh", "coarse", "--seats", "contact", "--quiet"]) == 2
    assert "needs a preload" in capsys.readouterr().err
    # ... a model without contact seats says it keeps its own.
    assert main(["modes", "--models", "chain", "--mesh", "coarse", "--seats", "contact", "--count", "2"]) == 0
    assert "--seats: the chain model has no contact seats" in capsys.readouterr().err
    assert main(["export-fmu", "--model", "chain", "--seats", "contact", "--out", "x.fmu", "--quiet"]) == 2
