"""Gauges as the bench has them (issue 18, part 4): stress at the exact surface point, the
paper's three default gauges, and simulated rosettes through the measured-rosette code."""
import numpy as np
import pytest

import coilspring as cs
from coilspring.models.flexible import FlexibleModel, default_points
from coilspring.models.gauges import gauge_positions
from coilspring.models.solid import MeshOptions, SolidModel
from coilspring.workbench.rosette import gauge_strains, rosette_stress

E, NU = 204.1e9, 0.3


def _in_plane(stress, axis, hoop, normal):
    """Stress tensor components in the gauge frame: (s_aa, s_hh, s_ah, s_nn)."""
    s = np.array([[stress[0], stress[3], stress[5]], [stress[3], stress[1], stress[4]],
                  [stress[5], stress[4], stress[2]]])
    return axis @ s @ axis, hoop @ s @ hoop, axis @ s @ hoop, normal @ s @ normal


def test_simulated_rosette_of_a_plane_stress_state_is_exact():
    # A plane stress state in a tilted surface frame: the rosette code must return its
    # principal stresses (Mohr's circle) to rounding.
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    axis, hoop = q[:, 0], q[:, 1]
    normal = np.cross(axis, hoop)
    saa, shh, sah = 180e6, -40e6, 95e6
    S = saa * np.outer(axis, axis) + shh * np.outer(hoop, hoop) + sah * (np.outer(axis, hoop) + np.outer(hoop, axis))
    stress = np.array([S[0, 0], S[1, 1], S[2, 2], S[0, 1], S[1, 2], S[2, 0]])
    e = gauge_strains(stress, axis, hoop, E, NU)
    r = rosette_stress(*e, E, NU)
    centre, radius = 0.5 * (saa + shh), np.hypot(0.5 * (saa - shh), sah)
    assert r.sigma_1 == pytest.approx(centre + radius, rel=1e-12)
    assert r.sigma_2 == pytest.approx(centre - radius, rel=1e-12)
    assert r.angle_deg == pytest.approx(0.5 * np.degrees(np.arctan2(2 * sah, saa - shh)), abs=1e-9)
    with pytest.raises(cs.InvalidParameterError, match="axis, hoop"):
        gauge_strains(stress, axis, axis, E, NU)
    with pytest.raises(cs.InvalidParameterError, match="stress"):
        gauge_strains(stress[:5], axis, hoop, E, NU)


@pytest.fixture(scope="module")
def solid():
    return SolidModel(cs.presets.paper(), mesh=MeshOptions(12, 16))


def test_default_gauges_are_the_papers_three(solid):
    spec = cs.presets.paper()
    pos = gauge_positions(spec)
    assert [p[0] for p in pos] == [1.2, 0.5 * spec.total_coils, spec.total_coils - 1.2]
    assert all(p[1] == 0.0 for p in pos)  # inner side
    assert [(p.coils, p.angle) for p in default_points(spec)] == [(c, a) for c, a, _ in pos]


def test_solid_gauges_at_the_exact_point_through_the_rosette_code(solid):
    u = solid.static_cases()["axial_case"]["displacement"]
    g = solid.gauges(u)
    assert list(g) == [p[2] for p in gauge_positions(solid.spec)]
    for name, rec in g.items():
        sp = rec["point"]
        # Stress at the exact point: the shape-function mix of the element's nodal stress.
        nodal = solid.stress(u)[np.asarray(sp["nodes"])]
        np.testing.assert_allclose(rec["stress"], np.asarray(sp["weights"]) @ nodal, rtol=1e-10,
                                   atol=1e-10 * np.abs(nodal).max())
        # The rosette code gives the in-plane principal stresses, shifted by nu/(1 - nu) s_nn:
        # the plane-stress inversion of strains from a state whose normal stress s_nn is the
        # (small, discretisation) residue of the traction-free surface.
        saa, shh, sah, snn = _in_plane(rec["stress"], sp["axis"], sp["hoop"], sp["normal"])
        shift = NU / (1 - NU) * snn
        centre, radius = 0.5 * (saa + shh) - shift, np.hypot(0.5 * (saa - shh), sah)
        scale = np.abs(rec["stress"]).max()
        assert rec["rosette"].sigma_1 == pytest.approx(centre + radius, abs=1e-9 * scale)
        assert rec["rosette"].sigma_2 == pytest.approx(centre - radius, abs=1e-9 * scale)
        # Torsion dominates on the inner side: principal directions near +-45 degrees.
        assert abs(abs(float(rec["rosette"].angle_deg)) - 45.0) < 15.0
    # The spring is symmetric end to end (the point reflection of the paper geometry), so the
    # two end-coil gauges read the same von Mises stress to the mesh's asymmetry.
    lo, hi = g["lower_1.2coils_inner"]["rosette"].von_mises, g["upper_1.2coils_inner"]["rosette"].von_mises
    assert hi == pytest.approx(lo, rel=0.02)


def test_flexible_points_are_interpolated_in_the_element(solid):
    flex = FlexibleModel(solid, fmax=0.0, mode_count=2)
    assert flex.point_names == [p[2] for p in gauge_positions(solid.spec)]
    # Static stress is carried exactly by the constraint modes: the reduced model's stress at
    # the points equals the solid model's stress interpolated at the same exact points.
    dz = -0.01
    reduced = flex.stress(flex.static_state(dz))["components"]
    u = np.asarray(solid.static_cases()["axial_case"]["displacement"]) * dz
    for p, rec in enumerate(solid.gauges(u).values()):
        np.testing.assert_allclose(reduced[p], rec["stress"], rtol=1e-7, atol=1e-7 * np.abs(rec["stress"]).max())
