"""The flexible spring (Craig-Bampton of the solid model) against the full solid model.

Coarse paper-spring mesh (6 nodes around the wire, 10 layers per coil): the checks compare the
reduced model with the unreduced one on the same mesh, so a coarse mesh tests the same thing.
"""
import numpy as np
import pytest

import coilspring
from coilspring import InvalidParameterError, _core, presets
from coilspring.models.flexible import FlexibleModel, StressPoint
from tolerances import frequency_agreement


COARSE = dict(section_divisions=6, segments_per_coil=10, outer_ring_layers=0)


def coarse_solid():
    spec = presets.paper()
    return coilspring.SolidModel(spec, mesh=COARSE), spec


@pytest.fixture(scope="module")
def flex():
    solid, _ = coarse_solid()
    return coilspring.FlexibleModel(solid, fmax=1000.0)


def test_builtin_checks_pass(flex):
    c = flex.check()
    assert c["static_error"] < 1e-8
    red, full = c["constrained_hz"]
    assert len(red) == len(flex.frequencies) >= 6
    np.testing.assert_allclose(red, full, rtol=1e-7)
    red, full = c["top_free_hz"]
    assert len(full) >= 4 and np.all(full < 500.0)
    assert np.max(np.abs(red / full - 1)) < 0.01
    assert c["passed"]
    c2 = flex.check(other_boundary="lateral_guide")
    assert c2["other_error"] < 0.01
    with pytest.raises(InvalidParameterError, match="other_boundary"):
        flex.check(other_boundary="nonsense")


def test_modes_are_the_constrained_modes_with_labels(flex):
    m = flex.modes()
    assert np.all(np.diff(m.frequencies) >= 0) and m.frequencies[-1] < 1000.0
    assert set(m.labels) <= {"expansion", "twist", "bending"}
    assert "expansion" in m.labels
    np.testing.assert_allclose(m.energy_fractions.sum(axis=1), 1.0, rtol=1e-9)


def test_recovered_static_stress_equals_full_model(flex):
    # 0 Hz, no damping: the reduced solution is the constraint mode; the full-order solve is an
    # independent sparse LU of the unreduced model. Stress per unit top displacement.
    red = flex.harmonic([0.0], loss_factor=0.0)
    full = flex.full_order_harmonic([0.0], loss_factor=0.0)
    np.testing.assert_allclose(red.point, full.point, rtol=1e-9)
    for key in ("von_mises", "max_principal", "min_principal"):
        np.testing.assert_allclose(red.stress[key], full.stress[key], rtol=1e-7,
                                   atol=1e-9 * np.abs(full.stress["von_mises"]).max())
    # Static stress of a 10 mm compression from the reduced state: linear in the load.
    s = flex.stress(flex.static_state(-0.01))
    np.testing.assert_allclose(s["von_mises"], 0.01 * red.stress["von_mises"][:, 0], rtol=1e-9)
    # Von Mises from components; principal stresses sorted.
    assert np.all(np.diff(s["principal"], axis=1) <= 0)


def test_harmonic_matches_full_order_near_resonances(flex):
    f1 = flex.frequencies[0]
    freqs = np.array([1.0, 0.6 * f1, 0.97 * f1, f1, 1.02 * f1, 180.0])
    red = flex.harmonic(freqs)
    full = flex.full_order_harmonic(freqs)
    k = flex.static_stiffness()
    for a, b in ((red.point, full.point), (red.transfer, full.transfer)):
        err = np.abs(a - b) / np.maximum(np.abs(b), k)
        assert np.all(err < 0.01), err
    vm_red, vm_full = red.stress["von_mises"], full.stress["von_mises"]
    assert np.all(np.abs(vm_red - vm_full) <= 0.02 * np.maximum(vm_full, vm_full[:, :1])), (vm_red, vm_full)
    # Low frequency: K -> k (1 + i eta), the resonance peak far above it.
    assert red.point[0].real == pytest.approx(k, rel=2e-3)
    assert abs(red.point[3]) > 10 * k


def _s1_over_cycle(a, phi):
    """Largest principal stress of Re(a e^{i phi}) for the 6 complex components a (numpy's
    eigvalsh, an independent solver), one value per phase."""
    s = np.real(a[None, :] * np.exp(1j * np.asarray(phi))[:, None])
    t = np.empty((len(s), 3, 3))
    t[:, 0, 0], t[:, 1, 1], t[:, 2, 2] = s[:, 0], s[:, 1], s[:, 2]
    t[:, 0, 1] = t[:, 1, 0] = s[:, 3]
    t[:, 1, 2] = t[:, 2, 1] = s[:, 4]
    t[:, 0, 2] = t[:, 2, 0] = s[:, 5]
    return np.linalg.eigvalsh(t)


def test_harmonic_principal_peaks_against_a_dense_scan(flex):
    # Independent reference: the reduced harmonic state from a dense numpy solve, the amplitudes
    # at the points, s1 over 20 000 phases, then 2001 phases over the coarse step either side of
    # every coarse peak within cos(pi / 20000) of the best: the reference B is within
    # V (1 - cos(d / 2)) ~ 1e-14 V of the true peak V (d: the fine spacing). harmonic() promises
    # B / (1 + 1e-12) <= R <= V (modal_stress.hpp), with eps-sized rounding of both eigen solvers
    # (16 eps (|s| + p^2 / gap), p the deviatoric size).
    f1 = flex.frequencies[0]
    freqs = np.array([3.0, 0.97 * f1, f1, 1.5 * f1, 180.0])
    h = flex.harmonic(freqs)
    n, eta = flex.size, flex.loss_factor
    held, top, _ = flex._prescribed()
    free = np.arange(len(held), n)
    eps = np.finfo(float).eps
    coarse, fine = 20000, 1000
    for j, fr in enumerate(freqs):
        D = flex.stiffness * (1 + 1j * eta) - (2 * np.pi * fr) ** 2 * flex.mass
        x = np.zeros(n, complex)
        x[top] = 1.0
        x[free] = -np.linalg.solve(D[np.ix_(free, free)], D[np.ix_(free, held)] @ x[held])
        amplitudes = flex.point_stress_modes @ x
        for p in range(len(flex.points)):
            a = amplitudes[6 * p:6 * p + 6]
            phi = 2 * np.pi * np.arange(coarse) / coarse
            e = _s1_over_cycle(a, phi)
            s1 = e[:, 2]
            peaks = np.nonzero((s1 >= s1.max() * np.cos(np.pi / coarse)) & (s1 >= np.roll(s1, 1))
                               & (s1 >= np.roll(s1, -1)))[0]
            best, e_best = -np.inf, None
            for k in peaks:
                ef = _s1_over_cycle(a, phi[k] + 2 * np.pi / coarse * np.linspace(-1, 1, 2 * fine + 1))
                i = np.argmax(ef[:, 2])
                if ef[i, 2] > best:
                    best, e_best = ef[i, 2], ef[i]
            gap = min(e_best[2] - e_best[1], e_best[1] - e_best[0])
            half_range = 0.5 * (e_best[2] - e_best[0])
            allow = 16 * eps * (np.abs(e_best).max() + half_range ** 2 / max(gap, 1e-300))
            R = h.stress["max_principal"][p, j]
            assert best / (1 + 1e-12) - 2 * allow <= R <= (best + allow) / np.cos(np.pi / coarse / fine) + allow, \
                (fr, p, R / best - 1)
            assert h.stress["min_principal"][p, j] == -R
    # The product with the stress modes is formed in C++: the same as forming it here.
    with pytest.raises(InvalidParameterError, match="states"):
        _core.cyclic_stress_of_states(flex.point_stress_modes, np.zeros((3, 2), complex), 24)


def test_save_load_bit_identical(flex, tmp_path):
    path = flex.save(tmp_path / "flex.npz")
    back = FlexibleModel.load(path)
    for name in ("mass", "stiffness", "frequencies", "point_stress_modes", "point_nodes", "mesh_nodes",
                 "mesh_elements", "modal_ratios", "kept_master_dofs"):
        a, b = getattr(flex, name), getattr(back, name)
        assert a.dtype == b.dtype and np.array_equal(a, b), name
    assert np.array_equal(flex.damping_matrix(), back.damping_matrix())
    assert back.loss_factor == flex.loss_factor and back.point_names == flex.point_names
    assert back.spec == flex.spec
    f = np.linspace(1, 200, 11)
    h1, h2 = flex.harmonic(f), back.harmonic(f)
    assert np.array_equal(h1.point, h2.point) and np.array_equal(h1.stress["von_mises"], h2.stress["von_mises"])
    # Saving the loaded model writes the same arrays again.
    path2 = back.save(tmp_path / "again.npz")
    with np.load(path) as z1, np.load(path2) as z2:
        assert set(z1.files) == set(z2.files)
        for k in z1.files:
            assert np.array_equal(z1[k], z2[k]), k
    bad = tmp_path / "bad.npz"
    np.savez(bad, x=np.zeros(2))
    with pytest.raises(InvalidParameterError, match="path"):
        FlexibleModel.load(bad)
    with pytest.raises(InvalidParameterError, match="check"):
        back.check()


def test_vtu_export(flex, tmp_path):
    meshio = pytest.importorskip("meshio")
    path = flex.export_vtu(tmp_path / "flex.vtu", modes=[0, 1])
    m = meshio.read(path)
    assert m.points.shape == flex.mesh_nodes.shape
    assert any(k.startswith("mode1_") for k in m.point_data)
    assert m.point_data["static_stress"].shape == (len(flex.mesh_nodes), 6)
    assert np.max(m.point_data["static_von_mises"]) > 0


def test_points_and_options(flex):
    solid, spec = coarse_solid()
    f = FlexibleModel(solid, fmax=0.0, mode_count=3, points=[(2.3, np.pi, "mid_outer"), StressPoint(1.2, 0.0)],
                      spec=spec)
    assert len(f.frequencies) == 3 and f.point_names == ["mid_outer", "1.2coils_0deg"]
    np.testing.assert_allclose(f.frequencies, flex.frequencies[:3], rtol=frequency_agreement())
    assert f.point_nodes[1] == flex.point_nodes[0] != f.point_nodes[0]
    # Static stress does not depend on the modes kept (constraint modes carry it exactly).
    np.testing.assert_allclose(f.stress(f.static_state(-0.01))["components"][1],
                               flex.stress(flex.static_state(-0.01))["components"][0], rtol=1e-8, atol=1.0)
    with pytest.raises(InvalidParameterError, match="points"):
        FlexibleModel(solid, points=[StressPoint(9.0, 0.0)])
    with pytest.raises(InvalidParameterError, match="interface_dofs"):
        FlexibleModel(solid, interface_dofs=["top_uq"])
    with pytest.raises(InvalidParameterError, match="interface_master_dofs"):
        FlexibleModel(solid, interface_dofs=[14])
    with pytest.raises(InvalidParameterError, match="max_frequency_hz"):
        FlexibleModel(solid, fmax=-5.0)
    with pytest.raises(InvalidParameterError, match="solid_model"):
        FlexibleModel("not a model")
    with pytest.raises(InvalidParameterError, match="frequencies"):
        flex.harmonic([np.nan])
    with pytest.raises(InvalidParameterError, match="state"):
        flex.stress(np.zeros(3))
