#include "coilspring/modal/craig_bampton.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "coilspring/common/errors.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"
#include "coilspring/linalg/symmetric_product.hpp"
#include "linalg/blas_products.hpp"

namespace coilspring {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

// The blocks of a symmetric matrix given by its lower triangle (entries above the diagonal are
// not read), split into interior rows i and boundary rows b in one pass: A_ii as a lower
// triangle (what CHOLMOD and symmetric_product read: half the memory of full storage), A_ib
// sparse and A_bb dense. kind: 0 interior, 1 boundary, 2 fixed (left out); position: the row's
// index in its block. Non-finite entries are refused.
struct SymmetricBlocks {
    SparseMatrix ii_lower, ib;
    Eigen::MatrixXd bb;
};

SymmetricBlocks split_blocks(const SparseMatrix& A, const std::vector<int>& kind, const std::vector<int>& position,
                             int ni, int nb, const char* name) {
    std::vector<Eigen::Triplet<double>> ii, ib;
    ii.reserve(static_cast<std::size_t>(A.nonZeros() / 2 + A.rows()));
    SymmetricBlocks out;
    out.bb = Eigen::MatrixXd::Zero(nb, nb);
    for (int c = 0; c < A.outerSize(); ++c) {
        const int kc = kind[c];
        for (SparseMatrix::InnerIterator it(A, c); it; ++it) {
            const int r = static_cast<int>(it.row());
            if (r < c) continue;
            const double v = it.value();
            if (!std::isfinite(v)) throw InvalidParameter(name, "entries must be finite");
            const int kr = kind[r];
            if (kr == 2 || kc == 2) continue;
            if (kr == 0 && kc == 0) ii.emplace_back(position[r], position[c], v);  // interior order is ascending
            else if (kr == 0) ib.emplace_back(position[r], position[c], v);
            else if (kc == 0) ib.emplace_back(position[c], position[r], v);
            else {
                out.bb(position[r], position[c]) += v;
                if (r != c) out.bb(position[c], position[r]) += v;
            }
        }
    }
    out.ii_lower.resize(ni, ni);
    out.ii_lower.setFromTriplets(ii.begin(), ii.end());
    out.ib.resize(ni, nb);
    out.ib.setFromTriplets(ib.begin(), ib.end());
    return out;
}

}  // namespace

// One sparse mat-vec per column: the vector stays in cache, unlike Eigen's row-scatter
// sparse x dense product over a tall basis.
Eigen::MatrixXd sparse_times_dense(const SparseMatrix& A, const Eigen::MatrixXd& X) {
    Eigen::MatrixXd Y(A.rows(), X.cols());
    for (Eigen::Index c = 0; c < X.cols(); ++c) Y.col(c).noalias() = A * X.col(c);
    return Y;
}

namespace {

struct NormalModes {
    Eigen::VectorXd lambda, frequencies_hz, residuals;
    Eigen::MatrixXd vectors;
};

// Fixed-interface modes of (K_ii, M_ii), dense for small problems, Lanczos otherwise.
NormalModes interior_modes(const SparseMatrix& Kii, const SparseMatrix& Mii, const CholmodSolver& factor,
                           const CraigBamptonOptions& o, const ProgressCallback& progress) {
    NormalModes out;
    const int ni = static_cast<int>(Kii.rows());
    if (o.mode_count == 0 && o.max_frequency_hz == 0.0) {
        out.vectors.resize(ni, 0);
        out.lambda.resize(0);
        out.frequencies_hz.resize(0);
        out.residuals.resize(0);
        return out;
    }
    if (ni <= o.dense_limit || o.mode_count > ni - 2) {
        const Eigen::MatrixXd Kd = SparseMatrix(Kii.selfadjointView<Eigen::Lower>()),
                              Md = SparseMatrix(Mii.selfadjointView<Eigen::Lower>());
        Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Kd, Md);
        if (es.info() != Eigen::Success) throw SolverError("dense fixed-interface eigen solve failed");
        int keep = ni;
        if (o.mode_count > 0) keep = std::min(keep, o.mode_count);
        if (o.max_frequency_hz > 0.0) {
            const double lmax = std::pow(kTwoPi * o.max_frequency_hz, 2);
            int below = 0;
            while (below < ni && es.eigenvalues()(below) <= lmax) ++below;
            keep = std::min(keep, below);
        }
        out.lambda = es.eigenvalues().head(keep);
        out.vectors = es.eigenvectors().leftCols(keep);
        out.residuals.resize(keep);
        for (int j = 0; j < keep; ++j) {
            const Eigen::VectorXd kx = Kd * out.vectors.col(j);
            out.residuals(j) = (kx - out.lambda(j) * (Md * out.vectors.col(j))).norm() / kx.norm();
        }
    } else {
        // Shift-invert Lanczos on the LL^T of K_ii that gave the constraint modes (sigma = 0: no
        // second factorization). With a cutoff, at most `count` modes: the Lanczos stops as soon
        // as every mode below the cutoff and one above it have converged. Only when `count` modes
        // all lie below it is the request raised, extrapolated from the highest mode found (a coil
        // spring's mode count grows about linearly with frequency) with a 10 % margin.
        ProgressCallback sub;
        if (progress)
            sub = [&progress](double f, const std::string& stage) { return progress(0.3 + 0.5 * f, stage); };
        const int limit = o.mode_count > 0 ? std::min(o.mode_count, ni - 2) : ni - 2;
        const double lmax = o.max_frequency_hz > 0.0 ? std::pow(kTwoPi * o.max_frequency_hz, 2) : 0.0;
        EigenRequest r;
        r.count = o.max_frequency_hz > 0.0 ? std::min(limit, std::max(1, o.initial_mode_guess)) : limit;
        r.max_frequency_hz = o.max_frequency_hz;
        EigenSolution s;
        for (;;) {
            s = solve_eigen(Kii, Mii, factor, 0.0, r, sub);
            const double top = s.eigenvalues.size() ? s.eigenvalues.maxCoeff() : 0.0;
            if (lmax == 0.0 || static_cast<int>(s.eigenvalues.size()) < r.count || r.count >= limit) break;
            const double ratio = top > 0.0 ? std::sqrt(lmax / top) : 2.0;
            r.count = std::min(limit, static_cast<int>(std::ceil(r.count * ratio * 1.1)) + 2);
        }
        int keep = static_cast<int>(s.eigenvalues.size());
        if (lmax > 0.0)
            keep = static_cast<int>(std::count_if(s.eigenvalues.data(), s.eigenvalues.data() + keep,
                                                  [&](double l) { return l <= lmax; }));
        out.lambda = s.eigenvalues.head(keep);
        out.vectors = s.vectors.leftCols(keep);
        out.residuals = s.residuals.head(keep);
    }
    out.frequencies_hz = out.lambda.cwiseMax(0.0).cwiseSqrt() / kTwoPi;
    return out;
}

}  // namespace

namespace {

void check_options(const CraigBamptonOptions& o) {
    if (o.mode_count < 0) throw InvalidParameter("mode_count", "must be >= 0");
    if (!std::isfinite(o.max_frequency_hz) || o.max_frequency_hz < 0.0)
        throw InvalidParameter("max_frequency_hz", "must be finite and >= 0 (0: no cutoff)");
    if (o.dense_limit < 0) throw InvalidParameter("dense_limit", "must be >= 0");
}

// The reduction from the blocks (interior i, boundary b). out.boundary and out.interior are set.
void reduce(const SparseMatrix& Kii, const SparseMatrix& Mii, const SparseMatrix& Kib, const SparseMatrix& Mib,
            const Eigen::MatrixXd& Kbb, const Eigen::MatrixXd& Mbb_in, Eigen::Index n, const CraigBamptonOptions& o,
            const ProgressCallback& progress, CraigBamptonReduction& out) {
    const std::vector<int>& boundary = out.boundary;
    const int nb = static_cast<int>(boundary.size());
    const int ni = static_cast<int>(out.interior.size());
    // The caller's two-domain split of the interior (see CraigBamptonOptions::partition).
    std::vector<int> partition;
    if (!o.partition.empty()) {
        if (static_cast<Eigen::Index>(o.partition.size()) != n)
            throw InvalidParameter("partition", "needs one entry per DOF (" + std::to_string(n) + "), got " +
                                                    std::to_string(o.partition.size()));
        for (int v : o.partition)
            if (v < 0 || v > 2) throw InvalidParameter("partition", "entries must be 0, 1 (sides) or 2 (separator)");
        partition.reserve(ni);
        for (int d : out.interior) partition.push_back(o.partition[d]);
    }

    report_progress(progress, 0.0, "factorizing K_ii");
    // One LL^T of K_ii serves the constraint modes and the fixed-interface modes (shift-invert
    // Lanczos at sigma = 0); it is freed when the reduction is done.
    std::optional<CholmodSolver> solver;
    Eigen::MatrixXd Psi;
    try {
        try {
            solver.emplace(Kii, CholmodSolver::Kind::llt, CholmodSolver::Ordering::automatic,
                           CholmodSolver::Domains::automatic, partition);
            out.partition_used = !partition.empty() && solver->domains() == 2;
        } catch (const InvalidParameter&) {
            if (partition.empty()) throw;
            // The given split does not separate K_ii: METIS's bisection instead.
            solver.emplace(Kii, CholmodSolver::Kind::llt);
        }
        out.factor_domains = solver->domains();
        report_progress(progress, 0.2, "constraint modes");
        Psi = -solver->solve(Eigen::MatrixXd(Kib));
    } catch (const SolverError& e) {
        throw SolverError(std::string("interior stiffness K_ii is singular: the boundary and fixed DOFs do not hold "
                                      "every rigid-body motion of the interior (") +
                          e.what() + ")");
    }
    report_progress(progress, 0.3, "fixed-interface modes");
    NormalModes modes = interior_modes(Kii, Mii, *solver, o, progress);
    solver.reset();
    const int nq = static_cast<int>(modes.lambda.size());
    report_progress(progress, 0.8, "reduced matrices");

    // K_hat: exact structure. Boundary block = static condensation K_bb + K_ib^T Psi.
    out.stiffness = Eigen::MatrixXd::Zero(nb + nq, nb + nq);
    const Eigen::MatrixXd Kc = Kbb + Kib.transpose() * Psi;
    out.stiffness.topLeftCorner(nb, nb) = 0.5 * (Kc + Kc.transpose());
    out.stiffness.bottomRightCorner(nq, nq) = modes.lambda.asDiagonal();
    // M_hat = Phi^T M Phi by blocks: with MPsi = M_ii Psi + M_ib,
    //   M_bb^ = M_bb + M_ib^T Psi + Psi^T MPsi,  M_bq^ = MPsi^T Phi_N,  M_qq^ = I (normalisation).
    const Eigen::MatrixXd MPsi = symmetric_product(Mii, Psi) + Eigen::MatrixXd(Mib);
    // The tall inner products through BLAS (blas_products.hpp): Eigen's OpenMP product stalled
    // here against OpenBLAS's spinning threads (4 s instead of 3 ms each at the fine mesh).
    Eigen::MatrixXd Mbb = Mbb_in + Mib.transpose() * Psi + blas::at_b(Psi, MPsi);
    out.mass = Eigen::MatrixXd::Zero(nb + nq, nb + nq);
    out.mass.topLeftCorner(nb, nb) = 0.5 * (Mbb + Mbb.transpose());
    if (nq > 0) {
        const Eigen::MatrixXd Mbq = blas::at_b(MPsi, modes.vectors);
        out.mass.topRightCorner(nb, nq) = Mbq;
        out.mass.bottomLeftCorner(nq, nb) = Mbq.transpose();
    }
    out.mass.bottomRightCorner(nq, nq).setIdentity();

    out.basis = Eigen::MatrixXd::Zero(n, nb + nq);
    for (int j = 0; j < nb; ++j) out.basis(boundary[j], j) = 1.0;
    for (int r = 0; r < ni; ++r) {
        const int d = out.interior[r];
        out.basis.row(d).head(nb) = Psi.row(r);
        out.basis.row(d).tail(nq) = modes.vectors.row(r);
    }

    out.frequencies_hz = modes.frequencies_hz;
    out.residuals = modes.residuals;
    report_progress(progress, 1.0, "Craig-Bampton reduction done");
}

}  // namespace



CraigBamptonReduction craig_bampton(const SparseMatrix& K_in, const SparseMatrix& M_in,
                                    const std::vector<int>& boundary, const CraigBamptonOptions& o,
                                    const ProgressCallback& progress) {
    const Eigen::Index n = K_in.rows();
    if (K_in.rows() != K_in.cols() || M_in.rows() != M_in.cols() || M_in.rows() != n || n == 0)
        throw InvalidParameter("K, M", "must be square, non-empty and of the same size; got K " +
                                           std::to_string(K_in.rows()) + " x " + std::to_string(K_in.cols()) +
                                           ", M " + std::to_string(M_in.rows()) + " x " + std::to_string(M_in.cols()));
    if (boundary.empty()) throw InvalidParameter("boundary", "needs at least one DOF index");
    check_options(o);

    // 0 interior, 1 boundary, 2 fixed
    std::vector<int> kind(n, 0), position(n, -1);
    for (std::size_t j = 0; j < boundary.size(); ++j) {
        const int d = boundary[j];
        if (d < 0 || d >= n)
            throw InvalidParameter("boundary", "DOF index " + std::to_string(d) + " outside [0, " + std::to_string(n) + ")");
        if (kind[d] != 0) throw InvalidParameter("boundary", "DOF index " + std::to_string(d) + " given twice");
        kind[d] = 1;
        position[d] = static_cast<int>(j);
    }
    for (int d : o.fixed) {
        if (d < 0 || d >= n)
            throw InvalidParameter("fixed", "DOF index " + std::to_string(d) + " outside [0, " + std::to_string(n) + ")");
        if (kind[d] == 1) throw InvalidParameter("fixed", "DOF index " + std::to_string(d) + " is also a boundary DOF");
        if (kind[d] == 2) throw InvalidParameter("fixed", "DOF index " + std::to_string(d) + " given twice");
        kind[d] = 2;
    }
    CraigBamptonReduction out;
    out.boundary = boundary;
    for (int d = 0; d < n; ++d)
        if (kind[d] == 0) {
            position[d] = static_cast<int>(out.interior.size());
            out.interior.push_back(d);
        }
    const int nb = static_cast<int>(boundary.size());
    const int ni = static_cast<int>(out.interior.size());
    if (ni == 0) throw InvalidParameter("boundary", "leaves no interior DOFs to reduce");

    // Blocks from the lower triangle (the CHOLMOD convention); no full symmetric copy of K or M.
    const SymmetricBlocks k = split_blocks(K_in, kind, position, ni, nb, "K");
    const SymmetricBlocks m = split_blocks(M_in, kind, position, ni, nb, "M");
    reduce(k.ii_lower, m.ii_lower, k.ib, m.ib, k.bb, m.bb, n, o, progress, out);
    return out;
}

CraigBamptonReduction craig_bampton_blocks(const SparseMatrix& Kii, const SparseMatrix& Mii, const SparseMatrix& Kib,
                                           const SparseMatrix& Mib, const Eigen::MatrixXd& Kbb,
                                           const Eigen::MatrixXd& Mbb, const std::vector<int>& interior,
                                           const std::vector<int>& boundary, Eigen::Index n,
                                           const CraigBamptonOptions& o, const ProgressCallback& progress) {
    const Eigen::Index ni = static_cast<Eigen::Index>(interior.size()), nb = static_cast<Eigen::Index>(boundary.size());
    if (nb == 0) throw InvalidParameter("boundary", "needs at least one DOF index");
    if (ni == 0) throw InvalidParameter("interior", "needs at least one DOF index");
    check_options(o);
    if (!o.fixed.empty()) throw InvalidParameter("fixed", "not used with blocks (DOFs in neither list are fixed)");
    if (Kii.rows() != ni || Kii.cols() != ni || Mii.rows() != ni || Mii.cols() != ni || Kib.rows() != ni ||
        Kib.cols() != nb || Mib.rows() != ni || Mib.cols() != nb || Kbb.rows() != nb || Kbb.cols() != nb ||
        Mbb.rows() != nb || Mbb.cols() != nb)
        throw InvalidParameter("K_ii, M_ii, K_ib, M_ib, K_bb, M_bb", "sizes must match the interior (" +
                                   std::to_string(ni) + ") and boundary (" + std::to_string(nb) + ") DOF lists");
    std::vector<char> seen(n, 0);
    for (const std::vector<int>* list : {&interior, &boundary})
        for (int d : *list) {
            if (d < 0 || d >= n)
                throw InvalidParameter("interior, boundary", "DOF index " + std::to_string(d) + " outside [0, " + std::to_string(n) + ")");
            if (seen[d]++) throw InvalidParameter("interior, boundary", "DOF index " + std::to_string(d) + " given twice");
        }
    for (const SparseMatrix* A : {&Kii, &Mii, &Kib, &Mib})
        for (int c = 0; c < A->outerSize(); ++c)
            for (SparseMatrix::InnerIterator it(*A, c); it; ++it)
                if (!std::isfinite(it.value())) throw InvalidParameter("K, M", "entries must be finite");
    if (!Kbb.allFinite() || !Mbb.allFinite()) throw InvalidParameter("K, M", "entries must be finite");
    CraigBamptonReduction out;
    out.boundary = boundary;
    out.interior = interior;
    reduce(Kii, Mii, Kib, Mib, Kbb, Mbb, n, o, progress, out);
    return out;
}

ModalTransform diagonalise(const Eigen::MatrixXd& mass, const Eigen::MatrixXd& stiffness, const std::vector<int>& free) {
    const Eigen::Index n = mass.rows();
    if (mass.cols() != n || stiffness.rows() != n || stiffness.cols() != n)
        throw InvalidParameter("mass, stiffness", "must be square and of the same size");
    if (free.empty()) throw InvalidParameter("free", "needs at least one coordinate");
    std::vector<char> seen(n, 0);
    for (int j : free) {
        if (j < 0 || j >= n) throw InvalidParameter("free", "index " + std::to_string(j) + " outside [0, " + std::to_string(n) + ")");
        if (seen[j]++) throw InvalidParameter("free", "index " + std::to_string(j) + " given twice");
    }
    const Eigen::Index m = static_cast<Eigen::Index>(free.size());
    Eigen::MatrixXd Mf(m, m), Kf(m, m);
    for (Eigen::Index a = 0; a < m; ++a)
        for (Eigen::Index b = 0; b < m; ++b) {
            Mf(a, b) = mass(free[a], free[b]);
            Kf(a, b) = stiffness(free[a], free[b]);
        }
    if (!Mf.allFinite() || !Kf.allFinite()) throw InvalidParameter("mass, stiffness", "entries must be finite");
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Kf + Kf.transpose()), 0.5 * (Mf + Mf.transpose()));
    if (es.info() != Eigen::Success) throw SolverError("diagonalise: mass block is not positive definite");
    ModalTransform t;
    t.transform = es.eigenvectors();
    t.eigenvalues = es.eigenvalues();
    t.frequencies_hz = t.eigenvalues.cwiseMax(0.0).cwiseSqrt() / kTwoPi;
    return t;
}

}  // namespace coilspring
