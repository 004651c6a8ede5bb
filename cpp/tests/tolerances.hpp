#pragma once
// Tolerances for comparing floating-point results of solvers, each derived from what the
// algorithm promises, so that the tests hold on any x86-64 CPU (AVX-512, AVX2 or the portable
// solve kernels; OpenBLAS picks its kernels by CPU too) and at any thread count. Tolerances
// that bound a discretisation error (a mesh against a closed form) are not of this kind: they
// stay next to their test with the reason. docs/validation.md states the rule.
#include <limits>

#include "coilspring/linalg/sparse_eigen.hpp"

namespace coilspring::test {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Eigen solves stop when every Ritz pair of the shift-inverted pencil has a residual
// ||A x - theta x||_M <= tau |theta| (tau = EigenRequest::tolerance). For a symmetric-definite
// pencil that bounds the relative error of the eigenvalue by tau (the error is quadratic in the
// residual, so usually far smaller). The operator is applied through a Cholesky factor whose
// rounding differs with the kernels, the factor's layout and the thread count; it perturbs the
// computed eigenvalues by a few eps times the pencil's condition number, which for the
// matrices of these tests stays below tau. The stop test uses a residual estimate, not the true
// residual: safety factor 10.
constexpr double kEigenSafety = 10.0;
inline double default_eigen_tolerance() { return EigenRequest{}.tolerance; }

// Relative error of an eigenvalue against its exact value.
inline double eigenvalue_tolerance(double tau = default_eigen_tolerance()) { return kEigenSafety * tau; }
// f = sqrt(lambda) / (2 pi): half the relative error of lambda.
inline double frequency_tolerance(double tau = default_eigen_tolerance()) { return 0.5 * eigenvalue_tolerance(tau); }
// Two eigen solves compared with each other: each is within its bound of the exact value.
inline double eigenvalue_agreement(double tau = default_eigen_tolerance()) { return 2 * eigenvalue_tolerance(tau); }
inline double frequency_agreement(double tau = default_eigen_tolerance()) { return 2 * frequency_tolerance(tau); }

// A Cholesky solve is backward stable: the relative error of x is at most c eps kappa(A). The
// constant c grows with the size and the fill; 1000 covers the matrices of these tests (up to
// 10^5 rows). Two solves through different factorizations each satisfy it.
constexpr double kSolveSafety = 1000.0;
inline double direct_solve_tolerance(double condition_number) { return kSolveSafety * kEps * condition_number; }

}  // namespace coilspring::test
