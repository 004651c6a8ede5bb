#pragma once
// The invariant subspace a linear system x' = A x + S u can reach from its start: what the
// exact integrator's contact state needs when identical springs in parallel leave most of their
// modes unexcited (docs/chain.md, "Modes at rest").
#include <Eigen/Core>

namespace coilspring::detail {

struct ReachableSubspace {
    Eigen::MatrixXd Q;   // N x r, orthonormal columns: span of S, A S, A^2 S, ...
    Eigen::MatrixXd H;   // r x r: Q^T A Q, A on the subspace
};

// Arnoldi with deflation from the columns of S. Returns false when the subspace would have more
// than max_dimension columns, or when it is not invariant to `tolerance`:
// |A Q - Q H|_F <= tolerance |A|_F is what makes the restricted system the same system.
bool reachable_subspace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& S, Eigen::Index max_dimension,
                        double tolerance, ReachableSubspace& out);

}  // namespace coilspring::detail
