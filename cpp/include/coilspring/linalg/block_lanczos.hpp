#pragma once
// Block shift-invert Lanczos for K x = lambda M x, on a factorization of K - sigma M made by
// the caller. The operator A = (K - sigma M)^-1 M is symmetric in the M inner product; its
// eigenvalues theta = 1 / (lambda - sigma) are largest in magnitude for the lambda nearest sigma.
//
// Why blocks: one sparse triangular solve with a single vector is memory bound (BLAS-2); a block
// of 8-16 vectors costs only 2-3 times one (BLAS-3), so the Krylov space grows several times
// faster per second than with single-vector Lanczos (Spectra).
//
// The method (no restarts; the basis grows block by block until the wanted pairs converge):
//  - start block: random (fixed seed), M-orthonormalised;
//  - each step solves with the newest block, W = A V_j, and takes the column block j of the
//    projected matrix H = V^T M A V explicitly from it (H_ij = (M V_i)^T W_j, i <= j, mirrored);
//  - full M-reorthogonalisation of W against the whole basis, classical Gram-Schmidt twice
//    (CGS2), then SVQB inside the block (eigen-decomposition of its M-Gram matrix). Directions
//    whose M-norm fell below 1e-12 of the raw block's (rank-deficient block: an invariant
//    subspace was found) are replaced by random vectors. When SVQB amplified some direction by
//    more than 100, the block is orthogonalised once more (CGS2 + SVQB) with an explicit M product;
//  - Rayleigh-Ritz on H: Ritz values theta, vectors V y; the residual of a Ritz pair is
//    A x - theta x = W_orth y_last (the part of the newest block's image outside the basis), so
//    its M-norm comes from the block's Gram matrix, without extra solves. A pair has converged
//    when that M-norm is <= tolerance * |theta|.
// M V is kept next to V (two n x m arrays), so that every M inner product is a dense product and
// the sparse M product runs once per block (twice when the second orthogonalisation is needed).
#include <Eigen/Core>
#include <functional>
#include <string>

#include "coilspring/common/progress.hpp"

namespace coilspring {

// A linear map applied to a block of vectors (n x b -> n x b).
using BlockMap = std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>;

struct BlockLanczosRequest {
    double sigma = 0.0;           // the factorized shift [rad^2/s^2]
    int count = 0;                // the `count` eigenvalues nearest sigma (0: not used)
    // > 0: the eigenvalues nearest sigma up to and including the first one above this value
    // (every eigenvalue <= max_eigenvalue nearest sigma, plus one to prove that none is left);
    // with count > 0 too: at most `count`.
    double max_eigenvalue = 0.0;
    int block_size = 16;
    int max_basis = 0;            // basis vectors allowed; 0: automatic (4 wanted + 10 blocks, >= 16 blocks)
    double tolerance = 1e-10;     // ||A x - theta x||_M <= tolerance |theta|
    unsigned seed = 20261214;     // of the random start block (results are reproducible)
};

struct BlockLanczosResult {
    bool converged = false;
    std::string failure;                 // why not, when not converged
    Eigen::VectorXd eigenvalues;         // lambda = sigma + 1/theta of the wanted pairs, nearest sigma first
    Eigen::MatrixXd vectors;             // their Ritz vectors (n x wanted), M-orthonormal
    // A x of each Ritz vector, from the Lanczos relation A V = V H + W_orth E^T (no solve):
    // theta x + W_orth y_last. Its high-frequency content is damped by A, which the Rayleigh-Ritz
    // step on K and M needs (K amplifies what the M-norm residual test does not see).
    Eigen::MatrixXd images;
    Eigen::VectorXd residual_estimates;  // ||A x - theta x||_M / |theta| per pair
    int operator_applications = 0;       // vectors solved with K - sigma M
    int block_solves = 0;                // solves with a block of vectors
    int basis_size = 0;
    int replaced_directions = 0;         // dependent directions replaced by random vectors
};

// `solve` applies (K - sigma M)^-1, `mass` applies M; n is the problem size. Throws
// InvalidParameter for a bad request; returns converged = false (with the reason) when the
// basis limit is reached first. Cancellable through `progress` (checked once per block).
BlockLanczosResult block_shift_invert_lanczos(const BlockMap& solve, const BlockMap& mass, int n,
                                              const BlockLanczosRequest& request,
                                              const ProgressCallback& progress = {});

}  // namespace coilspring
