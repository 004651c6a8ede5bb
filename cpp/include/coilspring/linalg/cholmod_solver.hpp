#pragma once
// One CHOLMOD factorization of a sparse symmetric matrix, reused for many solves.
//  Kind::llt  supernodal LL^T (BLAS-3, fastest); the matrix must be positive definite.
//  Kind::ldlt simplicial LDL^T without pivoting; works for symmetric indefinite matrices
//             such as K - sigma M with a shift inside the spectrum, and gives the inertia
//             (number of negative pivots = number of eigenvalues below sigma, Sylvester).
// CHOLMOD reads only the lower triangle, so a full or a lower-stored matrix both work.
//
// Fill-reducing ordering (Ordering::automatic): AMD below kMetisMinRows rows, METIS from there
// on. Measured on the solid spring (2 cores): at 59k rows AMD's analysis takes 0.15 s against
// 0.5 s for METIS and the factors cost the same (13.7 vs 13.1 GFlop, 1.0-1.2 s); at 164k rows
// METIS halves the work (94 vs 189 GFlop, 4.7 vs 8.4 s, 95M vs 128M entries in L). CHOLMOD's
// default tries both (AMD, then METIS when AMD's flop count per entry is high) and pays both
// analyses. METIS here runs on the compressed graph: consecutive columns with the same pattern
// (the 3 DOFs of a node) become one vertex, which makes it 2x cheaper (1.0 vs 1.6 s at 164k).
//
// Two domains (Domains::automatic, LL^T from kTwoDomainMinRows rows with two threads): METIS
// bisects the graph and the two subdomains are factorized and solved on a thread each, with a
// dense Schur complement on the separator (src/two_domain_factor.hpp). It is used only when the
// separator is small (tube-like meshes such as a spring's wire); otherwise, and for LDL^T, the
// matrix is factorized whole. Measured at 38,769 rows (solid spring, mesh (a)): factorization
// 0.18-0.20 vs 0.40-0.50 s with the analysis, solves with 8 right-hand sides 12-15 vs 30-35 ms.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace coilspring {

using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major, int indices

class CholmodSolver {
public:
    enum class Kind { llt, ldlt };
    enum class Ordering { automatic, amd, metis };
    static constexpr int kMetisMinRows = 100000;
    // automatic: two domains where they pay (see above); one: always whole; two: two domains
    // whenever the matrix splits well (any size, also on one thread), else whole.
    enum class Domains { automatic, one, two };
    // Solid springs, factorization + 20 modes, whole vs two domains: 17k rows 0.27-0.34 vs
    // 0.11-0.18 s, 28k rows 0.38-0.40 vs 0.19-0.25 s; at 8.6k rows 0.11-0.14 vs 0.07-0.14 s.
    static constexpr int kTwoDomainMinRows = 10000;

    // Throws InvalidParameter for a non-square or non-finite matrix, SolverError when the
    // factorization fails (not positive definite for llt, zero pivot for ldlt).
    // `partition` (optional): where two domains are tried, the caller's split instead of METIS's
    // bisection, e.g. a cross-section of a swept mesh: 0 or 1 for the two sides, 2 for the
    // separator, one entry per row (InvalidParameter for another length, other values, or an
    // entry of A that joins sides 0 and 1). Not used for a whole factorization.
    explicit CholmodSolver(const SparseMatrix& A_symmetric, Kind kind = Kind::llt,
                           Ordering ordering = Ordering::automatic, Domains domains = Domains::automatic,
                           const std::vector<int>& partition = {});
    ~CholmodSolver();
    CholmodSolver(CholmodSolver&&) noexcept;
    CholmodSolver& operator=(CholmodSolver&&) noexcept;
    CholmodSolver(const CholmodSolver&) = delete;
    CholmodSolver& operator=(const CholmodSolver&) = delete;

    Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
    Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;  // many right-hand sides
    // Raw form for iterative solvers: y = A^-1 x, both of length rows().
    void solve_in_place(const double* x, double* y) const;

    Kind kind() const;
    int rows() const;
    double factor_nonzeros() const;  // entries of L (both domains and the separator's for two)
    Ordering ordering() const;       // the one used (amd or metis)
    int domains() const;             // 1 (whole) or 2 (two domains on two threads)
    // ldlt only: number of negative entries of D (inertia); throws SolverError for llt.
    int negative_pivots() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace coilspring
