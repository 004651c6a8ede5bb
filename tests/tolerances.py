"""Tolerances for comparing floating-point results of solvers, each derived from what the
algorithm promises, so that the tests hold on any x86-64 CPU (AVX-512, AVX2 or the portable
solve kernels) and any thread count. The same rule as cpp/tests/tolerances.hpp; see
docs/validation.md. Tolerances that bound a discretisation error stay next to their test.
"""

#: The eigen solver's stop criterion: every Ritz pair of the shift-inverted pencil has
#: ||A x - theta x||_M <= tau |theta| (coilspring::EigenRequest::tolerance, the default of every
#: model's modes()).
EIGEN_TOLERANCE = 1e-10
#: That bounds an eigenvalue's relative error by tau; rounding of the factor (other kernels,
#: factor layouts, thread counts) adds a few eps times the condition number, below tau for
#: these problems; the stop test uses a residual estimate: factor 10.
EIGEN_SAFETY = 10.0


def eigenvalue_tolerance(tau: float = EIGEN_TOLERANCE) -> float:
    """Relative error of an eigenvalue against its exact value."""
    return EIGEN_SAFETY * tau


def frequency_tolerance(tau: float = EIGEN_TOLERANCE) -> float:
    """f = sqrt(lambda) / 2 pi: half the relative error of lambda."""
    return 0.5 * eigenvalue_tolerance(tau)


def frequency_agreement(tau: float = EIGEN_TOLERANCE) -> float:
    """Two eigen solves of the same problem compared with each other."""
    return 2 * frequency_tolerance(tau)
