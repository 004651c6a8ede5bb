"""The mass-spring chain: rate and mass, modes, harmonic response, energy, errors."""
import math

import numpy as np
import pytest

import coilspring as cs
from coilspring.models.chain import Contact
from coilspring.excitation import FixedSine, LinearSweep


@pytest.fixture(scope="module")
def paper():
    return cs.presets.paper()


def test_rate_mass_and_choices(paper):
    f = cs.classical_figures(paper)
    chain = cs.ChainModel(paper, n_masses=20)
    assert chain.static_stiffness() == pytest.approx(f.rate_textbook, rel=1e-10)
    assert chain.element_stiffness == pytest.approx(19 * f.rate_textbook)
    assert chain.node_mass == pytest.approx(f.mass_active / 20)
    assert chain.seat_mass == pytest.approx(0.5 * (f.mass_total - f.mass_active))
    assert cs.ChainModel(paper, rate="corrected").static_stiffness() == pytest.approx(f.rate_corrected)
    total = cs.ChainModel(paper, mass="total")
    assert total.active_mass == pytest.approx(f.mass_total) and total.seat_mass == 0.0
    assert cs.ChainModel(paper, rate=5e5, mass=30.0, seat_mass=1.0).static_stiffness() == pytest.approx(5e5)
    assert len(chain.positions) == 20 and chain.positions[-1] == pytest.approx(paper.free_height)


def test_modes_are_expansion_and_converge_to_surge_frequency(paper):
    f1 = cs.classical_figures(paper).surge_frequency
    errors = []
    for n in (10, 40, 160):
        modes = cs.ChainModel(paper, n_masses=n).modes(count=3)
        assert modes.labels == ["expansion"] * 3
        assert np.allclose(modes.energy_fractions[:, 0], 1.0)
        assert modes.shapes.shape == (n, 3)
        errors.append(abs(modes.frequencies[0] / f1 - 1))
    assert errors[0] > 3.5 * errors[1] > 3.5 * 3.5 * errors[2]  # first order in 1/N
    assert errors[2] < 0.005
    assert len(cs.ChainModel(paper, n_masses=20).modes(max_frequency=140.0)) == 2


def test_harmonic_tends_to_rate_and_follows_the_wave_formula(paper):
    f = cs.classical_figures(paper)
    chain = cs.ChainModel(paper, n_masses=200, seat_mass=0.0)
    freqs = np.array([0.5, 20.0, 45.0, 100.0])
    h = chain.harmonic(freqs, loss_factor=0.0)
    beta = np.pi * freqs / f.surge_frequency
    assert np.allclose(h.point.real, f.rate_textbook * beta / np.tan(beta), rtol=0.01)
    assert np.allclose(h.transfer.real, f.rate_textbook * beta / np.sin(beta), rtol=0.01)
    # Loss factor: K(1 + i eta) at low frequency.
    h = cs.ChainModel(paper).harmonic([0.1])
    assert h.point[0].imag / h.point[0].real == pytest.approx(paper.damping.loss_factor, rel=1e-3)
    # Viscous: the time-domain dampers, no loss factor.
    hv = cs.ChainModel(paper).harmonic([0.0, 30.0], damping="viscous")
    assert hv.point[0].imag == pytest.approx(0.0, abs=1e-6) and hv.point[1].imag > 0


def test_linear_spring_simulates_k_times_s(paper):
    spring = cs.LinearSpring(paper)
    r = spring.simulate(FixedSine(2e-3, 10.0, 0.5, preload=-0.01), sample_rate=1000)
    assert len(r.t) == 501
    assert np.allclose(r.force_top, spring.rate * (-0.01 + 2e-3 * np.sin(2 * np.pi * 10 * r.t)))
    assert np.allclose(r.force_bottom, r.force_top) and r.events == []


def test_undamped_chain_conserves_energy(paper):
    """Energy error of a free, undamped run stays within the accumulated local tolerance
    (rtol per step) and shrinks with the tolerance. BDF is slightly dissipative (about
    0.3 rtol per step here); Adams much less."""
    chain = cs.ChainModel(paper, n_masses=12, damping_ratio=0.0)
    system = chain.system
    q0 = 1e-3 * np.sin(np.pi * np.arange(1, 11) / 11) + 2e-4 * np.sin(3 * np.pi * np.arange(1, 11) / 11)
    drift = {}
    for method in ("bdf", "adams"):
        for rtol in (1e-7, 1e-9):
            r = chain.simulate(None, duration=0.2, rtol=rtol, store_states=True, initial_displacement=q0,
                               initial_velocity=np.zeros(10), sample_rate=2000, method=method)
            q, v = r.states, r.velocities
            e = 0.5 * np.einsum("ij,jk,ik->i", v, system.M_ff, v) + 0.5 * np.einsum("ij,jk,ik->i", q, system.K_ff, q)
            drift[method, rtol] = np.max(np.abs(e / e[0] - 1))
            assert drift[method, rtol] < rtol * r.stats["steps"] * (1.0 if method == "bdf" else 0.1)
        assert drift[method, 1e-9] < drift[method, 1e-7] / 20


def test_chain_errors_name_the_parameter(paper):
    with pytest.raises(cs.InvalidParameterError, match="^n_masses"):
        cs.ChainModel(paper, n_masses=2)
    with pytest.raises(cs.InvalidParameterError, match="^n_masses"):
        cs.ChainModel(paper, n_masses=7.5)
    with pytest.raises(cs.InvalidParameterError, match="^rate"):
        cs.ChainModel(paper, rate="stiff")
    with pytest.raises(cs.InvalidParameterError, match="^mass"):
        cs.ChainModel(paper, mass=-3.0)
    with pytest.raises(cs.InvalidParameterError, match="^damping"):
        cs.ChainModel(paper, damping="rayleigh")
    with pytest.raises(cs.InvalidParameterError, match="^contact.stiffness"):
        cs.ChainModel(paper, contact=Contact(stiffness=-1.0))
    with pytest.raises(cs.InvalidParameterError, match="^contact_tolerance"):
        cs.ChainModel(paper, contact=Contact(tolerance=0.5))
    with pytest.raises(cs.InvalidParameterError, match="^frequencies"):
        cs.ChainModel(paper).harmonic([np.nan])
    with pytest.raises(cs.InvalidParameterError, match="^excitation"):
        cs.ChainModel(paper).simulate("sine")
    with pytest.raises(cs.InvalidParameterError, match="^sample_rate"):
        cs.ChainModel(paper).simulate(FixedSine(1e-3, 10, 0.1), sample_rate=0)
