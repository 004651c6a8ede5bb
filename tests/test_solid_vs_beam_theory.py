"""Why the solid spring is stiffer than the beam and wave models: the curved-bar correction.

The Timoshenko beam and wave models use the section constants of a straight bar, so their axial
compliance has a direct-shear part, L cos^2(a) / (kappa G A), which is 1 / (2 kappa C^2) of the
torsion part (C = D / d). The exact elasticity solution of a curved bar of circular section
(Goehner; the curvature term of Ancker and Goodier 1958) has no such term: shear and curvature
together make the torsion compliance (1 - 3 / (16 C^2)) times the straight-bar one. So, with the
same bending and axial parts P, the solid (3D elasticity) must be stiffer than the wave model by

    k_solid / k_wave = (T + S + P) / (T (1 - 3 / (16 C^2)) + P)

(T, S, P: Castigliano's torsion, shear and bending + axial compliances of the helix). That is
2.08 % at C = 6 (the paper spring) and 0.75 % at C = 10; shear alone would give 1.56 % and
0.56 %. Both helices are uniform with the wire end sections tied to the masters (the "helix"
preset), so both models have the same geometry and boundary conditions.
"""
import math

import pytest

import coilspring as cs
from coilspring.models.solid import MeshOptions, SolidModel
from coilspring.models.wave import WaveModel


def helix_with_index(C):
    base = cs.presets.helix()
    d = base.wire_diameter
    return base.replace(mean_diameter=C * d, free_height=base.active_coils * base.active_pitch + d)


def curved_bar_ratio(spec):
    """k_solid / k_wave predicted by the curved-bar correction of the beam's compliance."""
    m = spec.material
    d, D, n, p = spec.wire_diameter, spec.mean_diameter, spec.active_coils, spec.active_pitch
    R, C = D / 2, D / d
    alpha = math.atan(p / (math.pi * D))
    L = n * math.hypot(math.pi * D, p)
    A, I = math.pi * d**2 / 4, math.pi * d**4 / 64
    kappa = 6 * (1 + m.poisson_ratio) / (7 + 6 * m.poisson_ratio)  # the beam models' shear coefficient
    T = L * R**2 * math.cos(alpha) ** 2 / (m.shear_modulus * 2 * I)
    S = L * math.cos(alpha) ** 2 / (kappa * m.shear_modulus * A)
    P = L * R**2 * math.sin(alpha) ** 2 / (m.youngs_modulus * I) + L * math.sin(alpha) ** 2 / (m.youngs_modulus * A)
    return (T + S + P) / (T * (1 - 3 / (16 * C**2)) + P)


# Section divisions 12 and the paper mesh's element length along the wire (48 segments per coil
# at C = 6): there the solid stiffness is within 0.05 % of its converged value (12/48 -> 18/48:
# 485.37 -> 485.27 N/mm at C = 6, 104.21 -> 104.18 at C = 10), hence the 0.1-point tolerance on
# effects of 2.08 and 0.75 points (0.53 and 0.19 points above shear alone).
@pytest.mark.parametrize("C", [6.0, 10.0])
def test_solid_over_wave_stiffness_is_the_curved_bar_correction(C):
    spec = helix_with_index(C)
    segments = round(48 * C / 6)
    k_solid = SolidModel(spec, mesh=MeshOptions(section_divisions=12, segments_per_coil=segments)).static_stiffness()
    k_wave = WaveModel(spec).static_stiffness()
    measured = 100 * (k_solid / k_wave - 1)
    predicted = 100 * (curved_bar_ratio(spec) - 1)
    assert measured == pytest.approx(predicted, abs=0.1)
    # The classical figure that the report quotes is this prediction.
    assert cs.classical_figures(spec).rate_ratio_3d_to_rod == pytest.approx(curved_bar_ratio(spec), rel=1e-12)
