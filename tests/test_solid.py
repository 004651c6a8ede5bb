"""Python face of the solid model, VTU export read back with meshio, and the CalculiX cross-check."""
import numpy as np
import pytest

import coilspring as cs
from coilspring.io import calculix
from coilspring.models.solid import MeshOptions, SolidModel
from tolerances import eigenvalue_tolerance

COARSE = MeshOptions(section_divisions=6, segments_per_coil=16)  # ~19k DOFs, fast


@pytest.fixture(scope="module")
def model():
    return SolidModel(cs.presets.paper(), mesh=COARSE)


def test_mesh_face(model):
    mesh = model.mesh
    assert mesh.nodes.shape[1] == 3 and mesh.elements.shape[1] == 10
    assert mesh.elements.min() == 0 and mesh.elements.max() == len(mesh.nodes) - 1
    assert mesh.statistics["dofs"] == 3 * len(mesh.nodes)
    assert mesh.statistics["min_jacobian_ratio"] > 0
    for name in ("bottom_seat", "top_seat", "surface"):
        assert len(mesh.node_sets[name]) > 0
    assert not set(mesh.node_sets["bottom_seat"]) & set(mesh.node_sets["top_seat"])
    i = mesh.nearest_surface_node(10.0, 0.0)
    assert abs(mesh.rho[i] - 0.02) < 1e-12 and abs(mesh.psi[i]) < np.pi / 6


def test_static_and_modes(model):
    k = model.static_stiffness()
    assert k == pytest.approx(cs.classical_figures(cs.presets.paper()).rate_textbook, rel=0.06)  # coarse mesh
    modes = model.modes(4)
    assert modes.labels == ["expansion", "twist", "bending", "bending"]
    assert np.all(modes.residuals < 1e-6)
    # M-orthonormal shapes over the full DOFs.
    M = model.mass_matrix()
    G = modes.shapes.T @ (M @ modes.shapes)
    assert np.allclose(G, np.eye(4), atol=1e-9)
    below = model.modes(fmax=0.5 * (modes.frequencies[1] + modes.frequencies[2]))
    assert len(below) == 2
    cases = model.static_cases()
    assert cases["lateral"] > 0
    r = model.static_response(np.r_[np.zeros(8), 1.0, np.zeros(3)])  # top uz = 1
    assert r["reactions"][8] == pytest.approx(k)


def test_reduced_matrices_for_reduction(model):
    Kr, Mr = model.reduced_matrices()
    T = model.tie_transformation()
    K = model.stiffness_matrix()
    x = np.random.default_rng(1).standard_normal(Kr.shape[0])
    assert np.allclose(Kr @ x, T.T @ (K @ (T @ x)), rtol=1e-10, atol=1e-6 * abs(K).max())
    assert model.master_dofs == list(range(Kr.shape[0] - 12, Kr.shape[0]))


def test_stress_operator_matches_nodal_stress(model):
    modes = model.modes(1)
    u = modes.shapes[:, 0]
    nodes = model.mesh.node_sets["surface"][:20]
    S = model.stress_operator(nodes)
    assert S.shape == (6 * len(nodes), 3 * len(model.mesh.nodes))
    assert np.allclose((S @ u).reshape(-1, 6), model.stress(u)[nodes], rtol=1e-10, atol=1e-6)
    vm = model.von_mises(model.stress(u))
    assert vm.shape == (len(model.mesh.nodes),) and np.all(vm >= 0)
    s = model.surface_stress(12.0, 0.0, u)
    assert s.shape == (6,)


def test_vtu_export_reads_back_with_meshio(model, tmp_path):
    meshio = pytest.importorskip("meshio")
    modes = model.modes(1)
    u = modes.shapes[:, 0]
    stress = model.stress(u)
    path = tmp_path / "spring.vtu"
    model.export_vtu(path, {"displacement": u, "stress": stress, "von_mises": model.von_mises(stress)})
    back = meshio.read(path)
    assert np.allclose(back.points, model.mesh.nodes, rtol=0, atol=1e-15)
    cells = back.cells_dict["tetra10"]
    assert np.array_equal(cells, model.mesh.elements)
    assert np.allclose(back.point_data["displacement"], u.reshape(-1, 3))
    assert np.allclose(back.point_data["stress"], stress)
    with pytest.raises(cs.InvalidParameterError):
        model.export_vtu(tmp_path / "bad.vtu", {"x": np.zeros(5)})


def test_bad_input_is_rejected():
    with pytest.raises(cs.InvalidParameterError, match="section_divisions"):
        SolidModel(cs.presets.paper(), mesh=MeshOptions(section_divisions=10))
    with pytest.raises(cs.InvalidParameterError, match="mesh"):
        SolidModel(cs.presets.paper(), mesh="huge")
    with pytest.raises(cs.InvalidParameterError, match="spec"):
        SolidModel("paper")


def test_bad_requests_are_rejected(model):
    with pytest.raises(cs.InvalidParameterError):
        model.modes()
    with pytest.raises(cs.InvalidParameterError):
        model.modes(-2)
    with pytest.raises(cs.InvalidParameterError):
        model.modes(fmax=float("nan"))
    with pytest.raises(cs.InvalidParameterError):
        model.stress(np.zeros(7))
    with pytest.raises(cs.InvalidParameterError):
        model.surface_stress(-1.0, 0.0, np.zeros(3 * len(model.mesh.nodes)))


def test_progress_callback_can_cancel(model):
    with pytest.raises(cs.Cancelled):
        model.modes(4, progress=lambda fraction, stage: False)


def test_solve_eigen_binding_on_scipy_matrices():
    import scipy.sparse as sp

    n = 200
    h = 1.0 / (n + 1)
    K = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csc") / h
    M = sp.identity(n, format="csc") * h
    r = cs._core.solve_eigen(K, M, count=3)
    k = np.arange(1, 4)
    exact = (4 / h**2) * np.sin(k * np.pi * h / 2) ** 2
    np.testing.assert_allclose(r["eigenvalues"], exact, rtol=eigenvalue_tolerance())


@pytest.mark.skipif(calculix.ccx_executable() is None, reason="CalculiX (ccx) not installed")
def test_calculix_cross_check_on_the_same_mesh(model, tmp_path):
    """CalculiX C3D10 on our mesh: first 8 constrained frequencies and the static axial stiffness.

    Issue 4 asks for 0.5 %; both codes integrate the same element the same way and agree to the
    7 digits ccx prints, so the test holds them to 1e-4."""
    ours = model.modes(8).frequencies
    ref = calculix.run_frequencies(model, 8, workdir=tmp_path)["frequencies"]
    assert np.allclose(ours, ref, rtol=1e-4), (ours, ref)
    k_ref = calculix.run_static_axial(model, workdir=tmp_path)["stiffness"]
    assert model.static_stiffness() == pytest.approx(k_ref, rel=1e-4)
