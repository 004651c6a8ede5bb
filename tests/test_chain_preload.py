"""Preload of the mass-spring chain (issue 18, part 1): the installed state with the contact
elements' gaps closing, against the series-spring closed form, and the verbs linearised about it."""
import numpy as np
import pytest
import scipy.linalg

import coilspring as cs
from coilspring.excitation import FixedSine
from coilspring.models.chain import Contact

# Five elements with unequal gaps (smaller at the ends, like end coils): they close in the
# order 0, 4, 1, then 2 and 3 together.
GAPS = np.array([1.0, 3.0, 5.0, 5.0, 2.0]) * 1e-3


@pytest.fixture(scope="module")
def paper():
    return cs.presets.paper()


def _closed_form(chain, force):
    """Series elements under one force F: element i shortens by F/k while open (F <= k g_i),
    by (F + k_N g_i)/(k + k_N) once closed (spring and contact in parallel)."""
    k, kn, g = chain.element_stiffness, chain.contact_stiffness, chain.gaps
    closed = k * g < force
    c = np.where(closed, (force + kn * g) / (k + kn), force / k)
    tangent = 1.0 / np.sum(1.0 / np.where(closed, k + kn, k))
    return float(c.sum()), list(np.flatnonzero(closed)), tangent


def test_known_gaps_close_in_sequence_along_the_closed_form(paper):
    chain = cs.ChainModel(paper, n_masses=6, gaps=GAPS, contact=Contact(stiffness=4e7))
    k = chain.element_stiffness
    assert chain.contact_stiffness == 4e7
    np.testing.assert_array_equal(chain.gaps, GAPS)
    sequence = []
    for force in k * np.array([0.5, 1.5, 2.5, 4.0, 6.0]) * 1e-3:  # between the breakpoints k g_i
        delta, closed, tangent = _closed_form(chain, force)
        by_force = chain.static_state({"force": force})
        # Piecewise-linear: exact once the active set is right (rounding of a 4x4 solve).
        assert by_force["displacement"] == pytest.approx(delta, rel=1e-10)
        assert by_force["closed"] == closed
        assert by_force["tangent_stiffness"] == pytest.approx(tangent, rel=1e-10)
        by_deflection = chain.static_state({"displacement": delta})
        assert by_deflection["force"] == pytest.approx(force, rel=1e-10)
        assert by_deflection["closed"] == closed
        sequence.append(closed)
    assert sequence == [[], [0], [0, 4], [0, 1, 4], [0, 1, 2, 3, 4]]


def test_preloaded_chain_is_linearised_about_the_installed_state(paper):
    force = 4.0e-3 * cs.ChainModel(paper, n_masses=6, gaps=GAPS).element_stiffness  # 0, 1, 4 closed
    chain = cs.ChainModel(paper, n_masses=6, gaps=GAPS, contact=Contact(stiffness=4e7), preload={"force": force})
    delta, closed, tangent = _closed_form(chain, force)
    assert chain.preload["closed"] == closed == [0, 1, 4]
    assert chain.preload["displacement"] == pytest.approx(delta, rel=1e-10)
    # Static stiffness and K_p(0) are the tangent of the closed form.
    assert chain.static_stiffness() == pytest.approx(tangent, rel=1e-10)
    assert chain.harmonic([0.0]).point[0].real == pytest.approx(tangent, rel=1e-10)
    # Modes: the chain with each closed element stiffened by k_N (independent dense eigenproblem).
    k_el = np.where(np.isin(np.arange(5), closed), chain.element_stiffness + 4e7, chain.element_stiffness)
    K = np.zeros((6, 6))
    for i, ki in enumerate(k_el):
        K[np.ix_([i, i + 1], [i, i + 1])] += ki * np.array([[1, -1], [-1, 1]])
    w2 = scipy.linalg.eigh(K[1:5, 1:5], chain.node_mass * np.eye(4), eigvals_only=True)
    np.testing.assert_allclose(chain.modes().frequencies, np.sqrt(w2) / (2 * np.pi), rtol=1e-10)
    # The open elements keep their remaining gap, the closed ones are no longer gaps.
    assert len(chain.contacts) == 2
    # Time domain on increments about the installed state: the run starts quasi-statically,
    # so the first sample's force is the tangent times the seat's extra motion.
    r = chain.simulate(FixedSine(1e-4, 2.0, 0.05, preload=-5e-5), sample_rate=1000)
    assert r.force_top[0] == pytest.approx(tangent * r.displacement[0], rel=1e-9)


def test_uniform_chain_closes_nothing_before_solid(paper):
    chain = cs.ChainModel(paper, n_masses=12)
    travel = 11 * chain.solid_gap
    below = chain.static_state({"displacement": 0.99 * travel})
    assert below["closed"] == [] and below["force"] == pytest.approx(chain.rate * 0.99 * travel, rel=1e-12)
    beyond = chain.static_state({"displacement": 1.01 * travel})
    assert beyond["closed"] == list(range(11))
    c = 1.01 * travel / 11  # every element shortens alike
    k, kn = chain.element_stiffness, chain.contact_stiffness
    assert beyond["force"] == pytest.approx(k * c + kn * (c - chain.solid_gap), rel=1e-10)
    # 50 mm on the paper spring (114 mm to solid): the preloaded chain is the unloaded one.
    loaded = cs.ChainModel(paper, n_masses=12, preload="50mm")
    assert loaded.preload["closed"] == [] and loaded.static_stiffness() == pytest.approx(chain.static_stiffness())
    np.testing.assert_allclose(loaded.modes().frequencies, chain.modes().frequencies, rtol=1e-12)
    assert cs.ChainModel(paper, n_masses=12).preload is None


def test_chain_preload_bad_input(paper):
    with pytest.raises(cs.InvalidParameterError, match="gaps"):
        cs.ChainModel(paper, n_masses=6, gaps=[1e-3] * 4)
    with pytest.raises(cs.InvalidParameterError, match="gaps"):
        cs.ChainModel(paper, n_masses=6, gaps=[1e-3, 0, 1e-3, 1e-3, 1e-3])
    with pytest.raises(cs.InvalidParameterError, match="preload"):
        cs.ChainModel(paper, n_masses=6, preload="-3mm")
    with pytest.raises(cs.InvalidParameterError, match="preload"):
        cs.ChainModel(paper, n_masses=6, preload="400mm")
