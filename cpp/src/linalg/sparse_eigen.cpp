#include "coilspring/linalg/sparse_eigen.hpp"

#include <Eigen/Eigenvalues>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <limits>
#include <optional>
#include <string>

#include "linalg/blas_products.hpp"
#include "coilspring/linalg/block_lanczos.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/linalg/symmetric_product.hpp"

namespace coilspring {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
constexpr double kMaxResidual = 1e-6;
// How many times the rounding of one product K x - lambda M x a residual may be and still count
// as converged (at_rounding_floor): the pair comes out of solves with the factor, the Lanczos
// recurrence and the Rayleigh-Ritz step, each adding rounding of that size.
constexpr double kRoundingFloorFactor = 1e3;

// Spectra operation y = (K - sigma M)^-1 x on a CHOLMOD factorization made beforehand.
// Spectra calls set_shift with the shift it was built with; the factorization must match.
class CholmodShiftInvert {
public:
    using Scalar = double;
    CholmodShiftInvert(const CholmodSolver& solver, double sigma, const ProgressCallback& progress)
        : solver_(solver), sigma_(sigma), progress_(progress) {}
    Eigen::Index rows() const { return solver_.rows(); }
    Eigen::Index cols() const { return solver_.rows(); }
    void set_shift(double sigma) {
        if (sigma != sigma_) throw SolverError("internal: shift differs from the factorized one");
    }
    void perform_op(const double* x_in, double* y_out) const {
        solver_.solve_in_place(x_in, y_out);
        if (++applications_ % 16 == 0) report_progress(progress_, 0.5, "Lanczos iterations");
    }
    int applications() const { return applications_; }

private:
    const CholmodSolver& solver_;
    double sigma_;
    const ProgressCallback& progress_;
    mutable int applications_ = 0;
};

void validate(const SparseMatrix& K, const SparseMatrix& M, const EigenRequest& r) {
    if (K.rows() != K.cols() || M.rows() != M.cols() || K.rows() != M.rows())
        throw InvalidParameter("K, M", "must be square and of the same size");
    if (K.rows() < 3) throw InvalidParameter("K", "needs at least 3 rows");
    if (r.count < 0) throw InvalidParameter("count", "must be >= 0");
    if (!(r.max_frequency_hz >= 0.0) || !std::isfinite(r.max_frequency_hz))
        throw InvalidParameter("max_frequency_hz", "must be finite and >= 0");
    if (r.count == 0 && r.max_frequency_hz == 0.0)
        throw InvalidParameter("count, max_frequency_hz", "give a mode count > 0 or a maximum frequency > 0 Hz");
    if (r.count > K.rows() - 2)
        throw InvalidParameter("count", "must be <= " + std::to_string(K.rows() - 2) + " (matrix size - 2)");
    if (!std::isfinite(r.shift_hz)) throw InvalidParameter("shift_hz", "must be finite");
    if (!(r.tolerance > 0.0 && r.tolerance < 1e-2)) throw InvalidParameter("tolerance", "must be in (0, 1e-2)");
    if (r.max_iterations < 1) throw InvalidParameter("max_iterations", "must be >= 1");
    if (r.block_size < 0) throw InvalidParameter("block_size", "must be >= 0 (0: automatic)");
}

struct RitzPairs {
    Eigen::VectorXd values;
    Eigen::MatrixXd vectors;
};

RitzPairs spectra_lanczos(CholmodShiftInvert& op, const SparseMatrix& M, double sigma, int nev, const EigenRequest& r) {
    using BOp = Spectra::SparseSymMatProd<double>;
    BOp bop(M);
    const int n = static_cast<int>(M.rows());
    const int ncv = std::min(n, std::max(2 * nev + 1, nev + 20));
    Spectra::SymGEigsShiftSolver<CholmodShiftInvert, BOp, Spectra::GEigsMode::ShiftInvert> eigs(op, bop, nev, ncv,
                                                                                               sigma);
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestMagn, r.max_iterations, r.tolerance, Spectra::SortRule::SmallestAlge);
    if (eigs.info() != Spectra::CompInfo::Successful)
        throw SolverError("shift-invert Lanczos did not converge for " + std::to_string(nev) + " modes in " +
                          std::to_string(r.max_iterations) + " restarts");
    return {eigs.eigenvalues(), eigs.eigenvectors()};
}

// Spectra's single-vector Lanczos: `count` modes, or a growing request (12, 24, 48, ...) until
// one lies above lambda_max.
RitzPairs spectra_path(CholmodShiftInvert& op, const SparseMatrix& M, double sigma, double lambda_max,
                       const EigenRequest& request) {
    const int n = static_cast<int>(M.rows());
    if (request.count > 0) return spectra_lanczos(op, M, sigma, request.count, request);
    int nev = std::min(12, n - 2);
    for (;;) {
        RitzPairs pairs = spectra_lanczos(op, M, sigma, nev, request);
        if (pairs.values.maxCoeff() > lambda_max || nev >= n - 2) return pairs;
        nev = std::min(2 * nev, n - 2);
    }
}

// Block 8: CHOLMOD solves 8 right-hand sides in about twice the time of one, 16 in three times
// (59k rows, 2 cores); for 20 modes of the solid spring block 8 needs 80 vectors in 10 solves,
// block 16 112 in 7, and is no faster. Larger requests grow faster with wider blocks.
int automatic_block_size(const EigenRequest& r) { return r.count > 30 ? 16 : 8; }

// |A| |x| for a symmetric A given by its lower triangle: the componentwise bound of the
// rounding in A x.
Eigen::VectorXd absolute_product(const SparseMatrix& A_lower, const Eigen::VectorXd& x) {
    Eigen::VectorXd y = Eigen::VectorXd::Zero(x.size());
    for (int j = 0; j < A_lower.outerSize(); ++j)
        for (SparseMatrix::InnerIterator it(A_lower, j); it; ++it) {
            const Eigen::Index i = it.row();
            if (i < j) continue;
            const double a = std::abs(it.value());
            y(i) += a * std::abs(x(j));
            if (i != j) y(j) += a * std::abs(x(i));
        }
    return y;
}

// True when the residual |K x - lambda M x| of a pair is no larger than the rounding that
// computing it commits, within kRoundingFloorFactor: eps (|K| |x| + |lambda| |M| |x|). For a
// mode far below the stiffest ones (a near-mechanism: |K x| = lambda |M x| tiny against
// |K| |x|) the residual relative to |K x| cannot be small, however exact the pair.
bool at_rounding_floor(const SparseMatrix& K, const SparseMatrix& M, const Eigen::VectorXd& x, double lambda,
                       double residual) {
    const double floor = std::numeric_limits<double>::epsilon() *
                         (absolute_product(K, x) + std::abs(lambda) * absolute_product(M, x)).norm();
    return residual <= kRoundingFloorFactor * floor;
}

// Rayleigh-Ritz on the span of X with K and M: exact M-orthonormality, also for clusters, and
// the residual |K x - w^2 M x| / |K x| of every pair. Fills `out`; returns false with the reason
// when the step fails or a residual exceeds kMaxResidual while it is above its rounding floor
// (at_rounding_floor).
bool rayleigh_ritz(const SparseMatrix& K, const SparseMatrix& M, const Eigen::MatrixXd& X, double lambda_max,
                   EigenSolution& out, std::string& failure) {
    const Eigen::MatrixXd KX = symmetric_product(K, X);
    const Eigen::MatrixXd MX = symmetric_product(M, X);
    Eigen::MatrixXd Kr = blas::at_b(X, KX), Mr = blas::at_b(X, MX);
    Kr = 0.5 * (Kr + Kr.transpose()).eval();
    Mr = 0.5 * (Mr + Mr.transpose()).eval();
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> small(Kr, Mr);
    if (small.info() != Eigen::Success) {
        failure = "Rayleigh-Ritz step failed (Ritz vectors dependent)";
        return false;
    }
    const Eigen::VectorXd lambda = small.eigenvalues();
    const Eigen::MatrixXd Y = small.eigenvectors();

    int keep = static_cast<int>(lambda.size());
    if (lambda_max > 0.0)
        keep = static_cast<int>(std::count_if(lambda.data(), lambda.data() + lambda.size(),
                                              [&](double l) { return l <= lambda_max; }));
    const Eigen::MatrixXd KV = blas::a_b(KX, Y.leftCols(keep)), MV = blas::a_b(MX, Y.leftCols(keep));
    Eigen::VectorXd residuals(keep), frequencies(keep);
    for (int j = 0; j < keep; ++j) {
        frequencies(j) = std::sqrt(std::max(lambda(j), 0.0)) / kTwoPi;
        const double kn = KV.col(j).norm();
        const double rn = (KV.col(j) - lambda(j) * MV.col(j)).norm();
        residuals(j) = kn > 0.0 ? rn / kn : rn;
    }
    for (int j = 0; j < keep; ++j)
        if (!(residuals(j) <= kMaxResidual) && std::abs(lambda(j)) > 1e-8 * std::abs(lambda(keep - 1)) &&
            !at_rounding_floor(K, M, X * Y.col(j), lambda(j), (KV.col(j) - lambda(j) * MV.col(j)).norm())) {
            // Name the likely causes (issue 20): a shifted matrix that is singular or nearly so
            // (a structure held by nothing: rigid-body modes at the shift), or more modes asked
            // for than the mass matrix carries (massless DOFs have no finite frequency).
            std::ostringstream msg;
            msg << "Lanczos did not converge to true modes: eigenpair " << j << " has residual "
                << std::setprecision(3) << residuals(j)
                << " > 1e-6 (and above the rounding of K x - w^2 M x); likely causes: K - sigma M singular or "
                   "nearly so at the shift (is the structure held? a spring with both seats free has rigid-body "
                   "modes at 0 Hz), or more modes asked for than the mass matrix carries (massless DOFs)";
            failure = msg.str();            return false;
        }
    out.eigenvalues = lambda.head(keep);
    out.vectors = blas::a_b(X, Y.leftCols(keep));
    out.frequencies_hz = frequencies;
    out.residuals = residuals;
    return true;
}

EigenSolution solve_on_factor(const SparseMatrix& K, const SparseMatrix& M, const CholmodSolver& solver, double sigma,
                              const EigenRequest& request, const ProgressCallback& progress) {
    const int n = static_cast<int>(K.rows());
    // Threads from one pool (blas_products.hpp): OpenBLAS's, or with a two-domain factor, whose
    // solves run on OpenMP threads with single-threaded BLAS, OpenMP's (OpenBLAS's threads would
    // spin against them between the products, which then split their rows over OpenMP threads).
    std::optional<blas::SingleThreadedBlas> serial_blas;
    if (solver.domains() == 2) serial_blas.emplace();
    const std::string factor_note = solver.domains() == 2 ? " on a two-domain LL^T" : "";
    const blas::OneThreadPool one_pool;
    EigenSolution out;
    out.shift = sigma;
    report_progress(progress, 0.3, "Lanczos iterations");
    const double lambda_max = request.max_frequency_hz > 0.0
                                  ? (kTwoPi * request.max_frequency_hz) * (kTwoPi * request.max_frequency_hz)
                                  : 0.0;
    using Method = EigenRequest::Method;
    const bool block = request.method == Method::block_lanczos ||
                       (request.method == Method::automatic && n >= kBlockLanczosMinRows);
    std::string block_failure;
    if (block) {
        BlockLanczosRequest br;
        br.sigma = sigma;
        br.count = request.count;
        br.max_eigenvalue = lambda_max;
        br.block_size = request.block_size > 0 ? request.block_size : automatic_block_size(request);
        br.tolerance = request.tolerance;
        ProgressCallback sub;
        if (progress) sub = [&](double f, const std::string& stage) { return progress(0.3 + 0.6 * f, stage); };
        BlockLanczosResult res;
        try {
            res = block_shift_invert_lanczos([&](const Eigen::MatrixXd& B) { return solver.solve(B); },
                                             [&](const Eigen::MatrixXd& X) { return symmetric_product(M, X); }, n,
                                             br, sub);
        } catch (const SolverError& e) {  // e.g. the basis could not be extended: try Spectra
            res.failure = e.what();
        }
        out.operator_applications = res.operator_applications;
        out.block_solves = res.block_solves;
        if (res.converged) {
            report_progress(progress, 0.9, "Rayleigh-Ritz refinement");
            // Rayleigh-Ritz on K and M over the images A x of the Ritz vectors (purification):
            // the Lanczos residual is small in the M-norm, but high-frequency content of the
            // random start block left in the Ritz vectors is amplified by K (|K x - w^2 M x| of
            // 1e-6..3e-6 measured on the solid spring). For y = A x,
            // K y - lambda M y = -(lambda - sigma) M (A x - theta x), which the Lanczos test bounds.
            // The images come from the Lanczos relation; should that be spoiled by rounding, the
            // operator is applied explicitly once (one block solve) and the step repeated.
            bool refined = rayleigh_ritz(K, M, res.images, lambda_max, out, block_failure);
            if (!refined) {
                const Eigen::MatrixXd Y = solver.solve(Eigen::MatrixXd(symmetric_product(M, res.vectors)));
                out.operator_applications += static_cast<int>(Y.cols());
                out.block_solves++;
                refined = rayleigh_ritz(K, M, Y, lambda_max, out, block_failure);
            }
            if (refined) {
                out.method = "block Lanczos (block " + std::to_string(br.block_size) + ", basis " +
                             std::to_string(res.basis_size) + ")" + factor_note;
                report_progress(progress, 1.0, "eigen analysis done");
                return out;
            }
            block_failure = "block Lanczos: " + block_failure;
        } else {
            block_failure = res.failure;
        }
        if (request.method == Method::block_lanczos) throw SolverError(block_failure);
    }

    CholmodShiftInvert op(solver, sigma, progress);
    RitzPairs pairs;
    try {
        pairs = spectra_path(op, M, sigma, lambda_max, request);
    } catch (const SolverError& e) {
        if (block_failure.empty()) throw;
        throw SolverError(block_failure + "; then Spectra Lanczos: " + e.what());
    }
    out.operator_applications += op.applications();
    out.block_solves += op.applications();
    report_progress(progress, 0.9, "Rayleigh-Ritz refinement");
    std::string failure;
    if (!rayleigh_ritz(K, M, pairs.vectors, lambda_max, out, failure))
        throw SolverError(block_failure.empty() ? failure : block_failure + "; then Spectra Lanczos: " + failure);
    out.method = (block_failure.empty() ? "Lanczos (Spectra)" : "Lanczos (Spectra) after " + block_failure) + factor_note;
    report_progress(progress, 1.0, "eigen analysis done");
    return out;
}

}  // namespace

EigenSolution solve_eigen(const SparseMatrix& K, const SparseMatrix& M, const EigenRequest& request,
                          const ProgressCallback& progress) {
    validate(K, M, request);
    report_progress(progress, 0.0, "factorizing K - sigma M");

    int factorizations = 0;
    std::optional<CholmodSolver> solver;
    double sigma = 0.0;
    if (request.shift_hz < 0.0) {
        try {
            solver.emplace(K, CholmodSolver::Kind::llt);
        } catch (const SolverError&) {
            // K singular (free body, rigid modes at 0): shift slightly below zero.
            sigma = -(kTwoPi * 1.0) * (kTwoPi * 1.0);
            solver.emplace(SparseMatrix(K - sigma * M), CholmodSolver::Kind::llt);
            factorizations++;
        }
    } else {
        sigma = (kTwoPi * request.shift_hz) * (kTwoPi * request.shift_hz);
        solver.emplace(SparseMatrix(K - sigma * M),
                       sigma == 0.0 ? CholmodSolver::Kind::llt : CholmodSolver::Kind::ldlt);
    }
    factorizations++;
    EigenSolution out = solve_on_factor(K, M, *solver, sigma, request, progress);
    out.factorizations = factorizations;
    return out;
}

EigenSolution solve_eigen(const SparseMatrix& K, const SparseMatrix& M, const CholmodSolver& factor, double sigma,
                          const EigenRequest& request, const ProgressCallback& progress) {
    validate(K, M, request);
    if (factor.rows() != K.rows())
        throw InvalidParameter("factor", "has " + std::to_string(factor.rows()) + " rows, K has " +
                                             std::to_string(K.rows()));
    if (!std::isfinite(sigma)) throw InvalidParameter("sigma", "must be finite");
    return solve_on_factor(K, M, factor, sigma, request, progress);
}

}  // namespace coilspring
