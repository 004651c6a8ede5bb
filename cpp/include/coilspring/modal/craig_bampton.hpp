#pragma once
// Craig-Bampton (fixed-interface component mode synthesis) of a sparse structural model.
//
// The DOFs of K, M split into boundary (interface) DOFs b, interior DOFs i and, optionally,
// fixed DOFs held at zero. The basis is
//     u = Phi s,   Phi = [ I      0    ]  (boundary rows)
//                        [ Psi  Phi_N  ]  (interior rows),   s = [x_b; q]
// with the constraint modes Psi = -K_ii^-1 K_ib (one CHOLMOD LL^T of K_ii, one
// multi-right-hand-side solve) and the fixed-interface normal modes Phi_N
// (K_ii phi = w^2 M_ii phi, M_ii-orthonormal) up to a cutoff frequency or a count, by
// shift-invert Lanczos at sigma = 0 on the same factor (one factorization in all, two domains
// where K_ii splits well, freed before the reduced matrices are formed).
// Reduced matrices:
//     K_hat = [ K_bb + K_ib^T Psi   0         ]    (the coupling block vanishes exactly)
//             [ 0                  diag(w^2)  ]
//     M_hat = Phi^T M Phi          (dense, with M_qq = I)
// K_hat's boundary block is the exact static condensation of K on the boundary, so the
// reduced model has the full model's static stiffness for every boundary condition on b.
// Generic: used by the flexible solid spring (issue 5) and usable by any other FE model.
#include <Eigen/Core>
#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/common/progress.hpp"

namespace coilspring {

struct CraigBamptonOptions {
    // Fixed-interface normal modes: all below max_frequency_hz, or the first mode_count;
    // with both given the smaller set; mode_count = 0 and max_frequency_hz = 0 keeps none
    // (static / Guyan condensation only).
    int mode_count = 0;
    double max_frequency_hz = 1000.0;
    // DOFs held at zero (e.g. a clamped seat that is not needed as an interface): they get
    // zero rows in the basis and take part in nothing else. Must not overlap the boundary.
    std::vector<int> fixed;
    // Interior problems up to this size are solved densely (exact, all modes available);
    // larger ones by shift-invert Lanczos on CHOLMOD (solve_eigen).
    int dense_limit = 200;
    // With a cutoff: at most this many modes in the first Lanczos run (it stops earlier once the
    // modes below the cutoff and one above have converged); raised only when all lie below it.
    int initial_mode_guess = 16;
    // Optional split of the DOFs for the two-domain factorization of K_ii (cholmod_solver.hpp):
    // one entry per DOF of K, 0 or 1 for the two sides, 2 for the separator (boundary and fixed
    // DOFs are skipped), e.g. a cross-section of a swept mesh. Empty: METIS's bisection. A split
    // whose sides are joined by an entry of K_ii is not used (METIS instead).
    std::vector<int> partition;
};

struct CraigBamptonReduction {
    std::vector<int> boundary;   // full DOF index of reduced coordinate j < nb (given order)
    std::vector<int> interior;   // full DOF indices of the interior, ascending
    Eigen::MatrixXd basis;       // n x (nb + nq), rows in the full DOF order
    Eigen::MatrixXd stiffness;   // K_hat, (nb + nq)^2, symmetric
    Eigen::MatrixXd mass;        // M_hat, (nb + nq)^2, symmetric
    Eigen::VectorXd frequencies_hz;  // fixed-interface normal modes, ascending (nq)
    Eigen::VectorXd residuals;       // |K x - w^2 M x| / |K x| of those modes
    int factor_domains = 0;          // K_ii's LL^T: 1 whole, 2 two domains (cholmod_solver.hpp)
    bool partition_used = false;     // two domains split by options.partition (not METIS)
    Eigen::Index boundary_count() const { return static_cast<Eigen::Index>(boundary.size()); }
    Eigen::Index mode_count() const { return frequencies_hz.size(); }
    Eigen::Index size() const { return boundary_count() + mode_count(); }
};

// K, M: n x n symmetric (full or lower-triangle storage; only the lower triangle is read).
// boundary: distinct DOF indices in [0, n), at least one. Throws InvalidParameter for bad
// input, SolverError when K_ii is singular (the boundary and fixed DOFs do not hold every
// rigid-body motion of the interior) or the eigen solve fails; Cancelled via progress.
CraigBamptonReduction craig_bampton(const SparseMatrix& K, const SparseMatrix& M, const std::vector<int>& boundary,
                                    const CraigBamptonOptions& options = {}, const ProgressCallback& progress = {});

// The same reduction from blocks the caller already has, e.g. the solid spring's free blocks
// (no copies of them are made): K_ii, M_ii (ni x ni, symmetric, lower triangle read), K_ib, M_ib
// (ni x nb), K_bb, M_bb (nb x nb). interior / boundary: the DOF index in [0, n) of each block row
// (distinct); the result's basis has n rows, zero on the DOFs in neither list (held fixed).
// options.fixed must be empty; options.partition, when given, has n entries.
CraigBamptonReduction craig_bampton_blocks(const SparseMatrix& K_ii, const SparseMatrix& M_ii, const SparseMatrix& K_ib,
                                           const SparseMatrix& M_ib, const Eigen::MatrixXd& K_bb,
                                           const Eigen::MatrixXd& M_bb, const std::vector<int>& interior,
                                           const std::vector<int>& boundary, Eigen::Index n,
                                           const CraigBamptonOptions& options = {},
                                           const ProgressCallback& progress = {});

// Diagonalised ("modal") form of a reduced model on a subset of its coordinates: for the
// coordinates `free` (indices into s; the others are held or prescribed), s_free = T eta with
// T^T M_ff T = I and T^T K_ff T = diag(eigenvalues). Used by the time integrator when free
// interface DOFs couple to the modal coordinates.
struct ModalTransform {
    Eigen::MatrixXd transform;       // |free| x |free|, columns M_ff-orthonormal
    Eigen::VectorXd eigenvalues;     // w^2, ascending (>= 0 up to rounding)
    Eigen::VectorXd frequencies_hz;  // sqrt(max(w^2, 0)) / 2 pi
};
// Y = A X column by column (cache-friendly for tall dense X).
Eigen::MatrixXd sparse_times_dense(const SparseMatrix& A, const Eigen::MatrixXd& X);

ModalTransform diagonalise(const Eigen::MatrixXd& mass, const Eigen::MatrixXd& stiffness, const std::vector<int>& free);

}  // namespace coilspring
