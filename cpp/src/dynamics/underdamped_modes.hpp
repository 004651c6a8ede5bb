#pragma once
// The complex modes of a lightly damped symmetric system, M q'' + C q' + K q = 0 with M positive
// definite and K, C symmetric, from its undamped modes: the exact integrator's fast path for the
// contact states (modal_states.cpp), where the open chain's damping is not proportional to a
// closed state's stiffness. docs/chain.md, "Contact states from the undamped modes".
#include <Eigen/Core>

namespace coilspring::detail {

// In mass-normalised coordinates (M = I; K and C symmetric, n x n), every mode underdamped: the
// n eigenvalues lambda_k with Im > 0 (the others are their conjugates) and shapes x_k (n x n,
// columns) with (lambda^2 I + lambda C + K) x = 0, each column's residual within `tolerance` of
// the size of its terms, row by row. Returns false, leaving the outputs unspecified, where the
// path does not apply or does not converge: a K-eigenvalue <= 0, a mode overdamped in its own
// coordinate, a cluster of strongly coupled modes larger than 8, or no convergence in 40
// sweeps. The caller then takes a general eigensolver.
bool underdamped_modes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, double tolerance, Eigen::VectorXcd& lambda,
                       Eigen::MatrixXcd& shapes);

// The same, with the shapes left factored as U (X_re + i X_im): U the undamped modes (K's
// orthonormal eigenvectors), X the shapes in them. The caller multiplies U by what it needs
// first (the contact states: L^-T U) and takes real products only.
struct FactoredModes {
    Eigen::VectorXcd lambda;
    Eigen::MatrixXd U, X_re, X_im;
};
bool underdamped_modes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, double tolerance, FactoredModes& modes);

}  // namespace coilspring::detail
