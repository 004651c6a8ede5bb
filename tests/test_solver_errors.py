"""Singular and indefinite systems give a SolverError (or, where the input itself is the cause,
an InvalidParameterError) that names the cause (issue 20)."""
import numpy as np
import pytest
import scipy.sparse as sp

import coilspring
from coilspring import InvalidParameterError, SolverError, _core, presets
from coilspring.dynamics import gap_contact, harmonic_partitioned, partitioned_system, simulate_partitioned
from coilspring.excitation import LinearSweep
from coilspring.models.chain import Contact


def free_floating_chain(n=4, k=1e5, m=1.0):
    """n masses joined by springs, tied to nothing: a spring with both seats free (K_ff singular)."""
    K = np.zeros((n, n))
    for i in range(n - 1):
        K[i:i + 2, i:i + 2] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return K, m * np.eye(n)


def test_both_seats_free_static_equilibrium_names_the_singular_stiffness():
    K, M = free_floating_chain()
    system = partitioned_system(M_ff=M, K_ff=K, K_fp=np.zeros((4, 2)), M_fp=np.zeros((4, 2)), M_pp=np.eye(2),
                                K_pp=np.zeros((2, 2)))
    with pytest.raises(SolverError, match="K_ff is singular"):
        simulate_partitioned(system, LinearSweep(amplitude=1e-3, f_start=1.0, f_end=10.0, duration=0.2), top=1, bottom=0)


def test_both_seats_free_eigen_solve_at_zero_shift_names_the_indefinite_matrix():
    """Shift-invert at sigma = 0 needs K itself factorized: a free-floating K is singular."""
    K, M = free_floating_chain(30)
    with pytest.raises(SolverError, match="not positive definite|Lanczos did not converge.*K - sigma M singular or "
                                          "nearly so.*both seats free"):
        _core.solve_eigen(sp.csc_matrix(K), sp.csc_matrix(M), count=3, shift=0.0)


def test_indefinite_stiffness_names_the_column():
    K, M = free_floating_chain(30)
    K = K + np.diag(np.full(30, 10.0))
    K[5, 5] = -1e6  # negative stiffness: indefinite
    with pytest.raises(SolverError, match=r"not positive definite \(CHOLMOD stopped at column \d+ of 30\)"):
        _core.solve_eigen(sp.csc_matrix(K), sp.csc_matrix(M), count=3, shift=0.0)


def test_contact_stiffness_zero_is_named():
    with pytest.raises(InvalidParameterError, match="contact.stiffness: must be > 0"):
        coilspring.ChainModel(presets.paper(), n_masses=10, contact=Contact(stiffness=0.0))
    K, M = free_floating_chain()
    K[0, 0] += 1e5
    system = partitioned_system(M_ff=M, K_ff=K, K_fp=np.zeros((4, 1)), M_fp=np.zeros((4, 1)), M_pp=np.eye(1),
                                K_pp=np.zeros((1, 1)))
    contact = gap_contact(1e-3, np.array([1.0, -1.0, 0.0, 0.0]), None, 0.0)
    with pytest.raises(InvalidParameterError, match=r"stiffness: must be finite and > 0"):
        simulate_partitioned(system, LinearSweep(amplitude=1e-3, f_start=1.0, f_end=10.0, duration=0.2), top=0, contacts=[contact])


def test_failing_lanczos_names_the_eigen_solver_and_the_causes():
    """Only 5 of 40 DOFs carry mass: asking for 6 modes cannot converge (the 6th has no finite
    frequency). Lanczos returns a spurious pair; the residual check turns it into a SolverError
    that says Lanczos did not converge and names the likely causes."""
    n = 40
    K, _ = free_floating_chain(n)
    K += np.eye(n) * 1e3
    M = np.zeros((n, n))
    M[:5, :5] = np.eye(5)
    with pytest.raises(SolverError, match=r"Lanczos did not converge to true modes: eigenpair \d+ has residual .*"
                                          r"massless DOFs"):
        _core.solve_eigen(sp.csc_matrix(K), sp.csc_matrix(M), count=6)


def test_more_modes_than_the_system_has_is_refused_naming_count():
    n = 12
    K, M = free_floating_chain(n)
    K += np.eye(n) * 1e3
    with pytest.raises(InvalidParameterError, match=r"count: must be <= 10"):
        _core.solve_eigen(sp.csc_matrix(K), sp.csc_matrix(M), count=n + 5)
