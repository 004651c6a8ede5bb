// Arnoldi with deflation for the reachable subspace (reachable_subspace.hpp).
#include "dynamics/reachable_subspace.hpp"

#include <deque>

namespace coilspring::detail {
namespace {
// A new direction is dropped when less than this share of it is left after orthogonalization
// against the basis. Round-off leaves up to ~1e-10 of a direction the system cannot reach
// (the unexcited modes of identical springs: 2e-11 at 298 states); a direction it reaches
// keeps far more (1e-3 and up there). The invariance check, not this threshold, decides whether
// the subspace is used.
constexpr double kDeflation = 1e-8;
}  // namespace

bool reachable_subspace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& S, Eigen::Index max_dimension,
                        double tolerance, ReachableSubspace& out) {
    const Eigen::Index N = A.rows();
    Eigen::MatrixXd Q(N, max_dimension);
    Eigen::Index r = 0;
    std::deque<Eigen::VectorXd> pending;
    for (Eigen::Index j = 0; j < S.cols(); ++j) pending.emplace_back(S.col(j));
    Eigen::VectorXd x, c;
    while (!pending.empty()) {
        x = std::move(pending.front());
        pending.pop_front();
        const double norm = x.norm();
        if (!(norm > 0.0)) continue;
        for (int pass = 0; pass < 2; ++pass) {  // classical Gram-Schmidt, twice: orthogonal to round-off
            c.noalias() = Q.leftCols(r).transpose() * x;
            x.noalias() -= Q.leftCols(r) * c;
        }
        const double left = x.norm();
        if (!(left > kDeflation * norm)) continue;
        if (r == max_dimension) return false;
        Q.col(r) = x / left;
        pending.emplace_back(A * Q.col(r));
        ++r;
    }
    out.Q = Q.leftCols(r);
    const Eigen::MatrixXd AQ = A * out.Q;
    out.H.noalias() = out.Q.transpose() * AQ;
    const double residual = (AQ - out.Q * out.H).norm();
    return residual <= tolerance * A.norm();
}

}  // namespace coilspring::detail
