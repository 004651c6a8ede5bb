"""Rosette and single-gauge conversion against hand-worked values and Hooke's law."""
import numpy as np
import pytest

from coilspring import InvalidParameterError
from coilspring.workbench.rosette import rosette_stress, single_gauge_stress, von_mises_plane

E, NU = 200e9, 0.3


def test_hand_worked_rosette():
    # e0 = 500, e45 = 300, e90 = -100 microstrain, E = 200 GPa, nu = 0.3, by hand:
    # (e0 + e90)/(1 - nu) = 400/0.7 = 571.429 ue; sqrt(600^2 + 200^2)/1.3 = 486.504 ue
    # sigma_1 = 1e11 (571.429 + 486.504) ue = 105.793 MPa, sigma_2 = 8.492 MPa,
    # von Mises = sqrt((105.793^2 + 97.301^2 + 8.492^2)/2) = 101.81 MPa,
    # angle = 0.5 atan2(200, 600) = 9.217 deg.
    r = rosette_stress(500e-6, 300e-6, -100e-6, E, NU)
    assert r.sigma_1 == pytest.approx(105.793e6, rel=1e-5)
    assert r.sigma_2 == pytest.approx(8.4925e6, rel=1e-4)
    assert r.von_mises == pytest.approx(101.81e6, rel=1e-4)
    assert r.angle_deg == pytest.approx(9.2175, abs=1e-3)


def test_uniaxial_and_pure_shear():
    s = 300e6
    r = rosette_stress(s / E, (1 - NU) * s / (2 * E), -NU * s / E, E, NU)
    assert r.sigma_1 == pytest.approx(s) and abs(r.sigma_2) < 1e-3 and r.von_mises == pytest.approx(s)
    tau = 100e6  # pure shear in the gauge frame: e0 = e90 = 0, e45 = gamma/2 = tau (1 + nu)/E
    r = rosette_stress(0.0, tau * (1 + NU) / E, 0.0, E, NU)
    assert r.sigma_1 == pytest.approx(tau) and r.sigma_2 == pytest.approx(-tau)
    assert r.von_mises == pytest.approx(np.sqrt(3) * tau) and r.angle_deg == pytest.approx(45.0)


def test_arrays_match_hookes_law_and_mohrs_circle():
    rng = np.random.default_rng(0)
    sx, sy, txy = rng.normal(0, 200e6, (3, 50))
    G = E / (2 * (1 + NU))
    ex, ey, gxy = (sx - NU * sy) / E, (sy - NU * sx) / E, txy / G
    e45 = 0.5 * (ex + ey) + 0.5 * gxy  # strain transformation to 45 degrees
    r = rosette_stress(ex, e45, ey, E, NU)
    centre, radius = 0.5 * (sx + sy), np.hypot(0.5 * (sx - sy), txy)
    np.testing.assert_allclose(r.sigma_1, centre + radius, rtol=1e-9, atol=1e-3)
    np.testing.assert_allclose(r.sigma_2, centre - radius, rtol=1e-9, atol=1e-3)
    np.testing.assert_allclose(r.von_mises, np.sqrt(sx ** 2 - sx * sy + sy ** 2 + 3 * txy ** 2), rtol=1e-9)
    assert r.sigma_1.shape == (50,)


def test_single_gauge_and_von_mises_helper():
    np.testing.assert_allclose(single_gauge_stress([1e-3, -2e-4], E), [200e6, -40e6])
    assert von_mises_plane(100.0, 0.0) == pytest.approx(100.0)


@pytest.mark.parametrize("call, message", [
    (lambda: rosette_stress(np.nan, 0, 0, E, NU), "e0: must be finite"),
    (lambda: rosette_stress(0, 0, 0, -1.0, NU), "youngs_modulus: must be a finite number > 0"),
    (lambda: rosette_stress(0, 0, 0, E, 0.5), r"poisson_ratio: must be in \(-1, 0.5\)"),
    (lambda: rosette_stress([0, 1], [0, 1, 2], 0, E, NU), "e0, e45, e90: must have the same shape"),
    (lambda: single_gauge_stress("x", E), "strain: must be a number"),
])
def test_bad_input(call, message):
    with pytest.raises(InvalidParameterError, match=message):
        call()
