#pragma once
// Generalized symmetric eigenproblem K x = w^2 M x by shift-invert Lanczos on a CHOLMOD
// factorization of K - sigma M: block Lanczos (block_lanczos.hpp) for all but tiny problems,
// Spectra 1.0's single-vector Lanczos for those and as the fallback.
#include <Eigen/Core>
#include <string>

#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/common/progress.hpp"

namespace coilspring {

struct EigenRequest {
    int count = 0;                 // first `count` modes (0: not used)
    double max_frequency_hz = 0.0; // every mode below this (0: not used)
    // Shift in Hz. < 0 (default): automatic, sigma = 0 (LL^T), or sigma = -(2 pi 1 Hz)^2 when
    // K is singular (free body). >= 0: sigma = (2 pi shift)^2, factorized by LDL^T, and the
    // `count` modes NEAREST the shift are returned (max_frequency_hz then only filters).
    double shift_hz = -1.0;
    double tolerance = 1e-10;      // relative tolerance on the Ritz pairs (both methods)
    int max_iterations = 1000;     // Spectra restarts
    // automatic: block Lanczos from kBlockLanczosMinRows rows on, Spectra below, and Spectra
    // when block Lanczos does not converge within its basis limit. The other two force a method
    // (block_lanczos then has no fallback).
    enum class Method { automatic, block_lanczos, spectra_lanczos };
    Method method = Method::automatic;
    int block_size = 0;            // block Lanczos block size; 0: automatic (8, or 16 above 30 modes)
};

constexpr int kBlockLanczosMinRows = 200;

struct EigenSolution {
    Eigen::VectorXd frequencies_hz;  // ascending
    Eigen::VectorXd eigenvalues;     // w^2 [rad^2/s^2]
    Eigen::MatrixXd vectors;         // n x modes, M-orthonormal (X^T M X = I)
    Eigen::VectorXd residuals;       // |K x - w^2 M x| / |K x| per pair
    double shift = 0.0;              // sigma used [rad^2/s^2]
    int factorizations = 0;
    int operator_applications = 0;   // vectors solved with K - sigma M
    int block_solves = 0;            // solves with a block of vectors (= operator_applications for Spectra)
    std::string method;              // which method gave the result (and why a fallback was used)
};

// Shift-invert Lanczos on CHOLMOD: the first `count` modes, or all below
// max_frequency_hz (whichever is given; both -> the smaller set). The Ritz vectors are
// refined by a final Rayleigh-Ritz step on K and M, so they are M-orthonormal to rounding
// even for repeated eigenvalues. Throws InvalidParameter for bad requests and SolverError
// when Lanczos does not converge or a residual exceeds 1e-6 (relative to |K x|) while it is
// more than 1e3 times the rounding of K x - w^2 M x (eps (|K| |x| + w^2 |M| |x|)): a mode far
// below the stiffest ones, as at a near-mechanism, cannot get below 1e-6 relative to its
// small |K x| however exact it is.
EigenSolution solve_eigen(const SparseMatrix& K, const SparseMatrix& M, const EigenRequest& request,
                          const ProgressCallback& progress = {});

// The same on a factorization of K - sigma M made by the caller (e.g. the LL^T of K kept for
// static solves, sigma = 0); request.shift_hz is not used, the modes nearest sigma are
// returned. A factor of another matrix shows as residuals above 1e-6 (SolverError), not as a
// wrong answer. `factorizations` of the result is 0.
EigenSolution solve_eigen(const SparseMatrix& K, const SparseMatrix& M, const CholmodSolver& factor, double sigma,
                          const EigenRequest& request, const ProgressCallback& progress = {});

}  // namespace coilspring
