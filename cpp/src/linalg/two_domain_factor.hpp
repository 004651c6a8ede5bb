#pragma once
// LL^T of a sparse SPD matrix as two subdomains and their separator, factorized and solved on
// two threads at once (the top level of nested dissection). Internal to CholmodSolver.
//
// Why: on the 2-core machine CHOLMOD's supernodal factorization of a solid spring (a long thin
// tube: thousands of small supernodes) gets little from OpenBLAS's two threads, and a single
// thread with the other core idle runs at half speed. Split by METIS's node bisector into
// A = [A1 0 B1; 0 A2 B2; B1' B2' C], each domain p factorizes [Ap Bp; Bp' C] with the separator
// ordered last, on its own thread; the last block of its factor, Lp,ss, gives
// C - Bp' Ap^-1 Bp = Lp,ss Lp,ss', so the separator's Schur complement is
// S = L1,ss L1,ss' + L2,ss L2,ss' - C (dense, small). A solve is a forward substitution in both
// domains, a dense solve with S, and a back substitution in both (see solve()).
// Measured on the paper spring, mesh (a) (38,769 rows, separator 192): the two domain
// factorizations 0.10-0.15 s (with bisection and analyses 0.18-0.20 s) against 0.35-0.45 s
// whole; a solve with 8 right-hand sides 12-15 ms (supernodal_solve.hpp) against 30-35 ms.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"

namespace coilspring {

class TwoDomainFactor {
public:
    // Separator limits: larger separators (compact 3-D meshes rather than tubes) make the dense
    // Schur complement cost more than the parallel factorization saves.
    static constexpr int kMaxSeparator = 1500;
    static constexpr double kMaxSeparatorFraction = 0.05;  // of the rows
    static constexpr double kMinDomainFraction = 0.25;     // each domain at least this share

    // Analysis and factorization of the lower triangle of A (rows >= 2), split by METIS's
    // bisection or by the caller's `partition` (0 or 1 for the two sides, 2 for the separator,
    // one per row; InvalidParameter when an entry of A joins sides 0 and 1). Returns nullptr when
    // A does not split well (separator too large, a domain too small, METIS unavailable); throws
    // SolverError when A is not positive definite.
    static std::unique_ptr<TwoDomainFactor> factorize(const SparseMatrix& A, bool metis,
                                                      const std::vector<int>& partition = {});
    ~TwoDomainFactor();
    TwoDomainFactor(const TwoDomainFactor&) = delete;
    TwoDomainFactor& operator=(const TwoDomainFactor&) = delete;

    // Whether OpenMP can run the two domains at once: two threads, not inside a parallel region
    // (there the domains run one after the other).
    static bool parallel_available();

    // X = A^-1 B for `columns` right-hand sides, column-major with leading dimension rows().
    void solve(const double* B, double* X, int columns) const;

    int rows() const { return n_; }
    int separator_size() const { return static_cast<int>(separator_.size()); }
    double factor_nonzeros() const;  // entries of both domain factors and of S's factor

private:
    struct Domain;
    TwoDomainFactor();

    int n_ = 0;
    std::vector<int> separator_;  // global rows of the separator, ascending
    std::array<std::unique_ptr<Domain>, 2> domains_;
    Eigen::LLT<Eigen::MatrixXd> schur_;
};

}  // namespace coilspring
