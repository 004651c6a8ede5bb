#include "coilspring/modal/craig_bampton.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "coilspring/common/errors.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"

namespace coilspring {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

// Sub-block A(rows, cols) of a full-storage sparse matrix, with rows/cols given as maps from
// the full index to the block index (-1 = not in the block). One pass over the nonzeros.
SparseMatrix block(const SparseMatrix& A, const std::vector<int>& row_map, int rows, const std::vector<int>& col_map,
                   int cols) {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(A.nonZeros()));
    for (int c = 0; c < A.outerSize(); ++c) {
        const int bc = col_map[c];
        if (bc < 0) continue;
        for (SparseMatrix::InnerIterator it(A, c); it; ++it) {
            const int br = row_map[it.row()];
            if (br >= 0) t.emplace_back(br, bc, it.value());
        }
    }
    SparseMatrix B(rows, cols);
    B.setFromTriplets(t.begin(), t.end());
    return B;
}

void check_finite(const SparseMatrix& A, const char* name) {
    for (Eigen::Index k = 0; k < A.nonZeros(); ++k)
        if (!std::isfinite(A.valuePtr()[k])) throw InvalidParameter(name, "entries must be finite");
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
NormalModes interior_modes(const SparseMatrix& Kii, const SparseMatrix& Mii, const CraigBamptonOptions& o,
                           const ProgressCallback& progress) {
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
        const Eigen::MatrixXd Kd(Kii), Md(Mii);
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
        // Lanczos by count. For a cutoff the count is not known: solve_eigen would double its
        // request from 12 until a mode lies above the cutoff, repeating Lanczos each time.
        // Instead extrapolate from the highest mode found (a coil spring's mode count grows
        // about linearly with frequency) with a 10 % margin: usually two runs.
        ProgressCallback sub;
        if (progress)
            sub = [&progress](double f, const std::string& stage) { return progress(0.3 + 0.5 * f, stage); };
        const int limit = o.mode_count > 0 ? std::min(o.mode_count, ni - 2) : ni - 2;
        const double lmax = o.max_frequency_hz > 0.0 ? std::pow(kTwoPi * o.max_frequency_hz, 2) : 0.0;
        EigenRequest r;
        r.count = o.max_frequency_hz > 0.0 ? std::min(limit, std::max(1, o.initial_mode_guess)) : limit;
        EigenSolution s;
        for (;;) {
            s = solve_eigen(Kii, Mii, r, sub);
            const double top = s.eigenvalues.size() ? s.eigenvalues.maxCoeff() : 0.0;
            if (lmax == 0.0 || top > lmax || r.count >= limit) break;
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

CraigBamptonReduction craig_bampton(const SparseMatrix& K_in, const SparseMatrix& M_in,
                                    const std::vector<int>& boundary, const CraigBamptonOptions& o,
                                    const ProgressCallback& progress) {
    const Eigen::Index n = K_in.rows();
    if (K_in.rows() != K_in.cols() || M_in.rows() != M_in.cols() || M_in.rows() != n || n == 0)
        throw InvalidParameter("K, M", "must be square, non-empty and of the same size; got K " +
                                           std::to_string(K_in.rows()) + " x " + std::to_string(K_in.cols()) +
                                           ", M " + std::to_string(M_in.rows()) + " x " + std::to_string(M_in.cols()));
    if (boundary.empty()) throw InvalidParameter("boundary", "needs at least one DOF index");
    if (o.mode_count < 0) throw InvalidParameter("mode_count", "must be >= 0");
    if (!std::isfinite(o.max_frequency_hz) || o.max_frequency_hz < 0.0)
        throw InvalidParameter("max_frequency_hz", "must be finite and >= 0 (0: no cutoff)");
    if (o.dense_limit < 0) throw InvalidParameter("dense_limit", "must be >= 0");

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

    // Full symmetric storage from the lower triangle (the CHOLMOD convention).
    SparseMatrix K = K_in.selfadjointView<Eigen::Lower>();
    SparseMatrix M = M_in.selfadjointView<Eigen::Lower>();
    K.makeCompressed();
    M.makeCompressed();
    check_finite(K, "K");
    check_finite(M, "M");

    std::vector<int> imap(n, -1), bmap(n, -1);
    for (int d = 0; d < n; ++d) {
        if (kind[d] == 0) imap[d] = position[d];
        if (kind[d] == 1) bmap[d] = position[d];
    }
    const SparseMatrix Kii = block(K, imap, ni, imap, ni), Mii = block(M, imap, ni, imap, ni);
    const Eigen::MatrixXd Kib = Eigen::MatrixXd(block(K, imap, ni, bmap, nb));
    const Eigen::MatrixXd Kbb = Eigen::MatrixXd(block(K, bmap, nb, bmap, nb));

    report_progress(progress, 0.0, "factorizing K_ii");
    Eigen::MatrixXd Psi;
    try {
        CholmodSolver solver(Kii, CholmodSolver::Kind::llt);
        report_progress(progress, 0.2, "constraint modes");
        Psi = -solver.solve(Kib);
    } catch (const SolverError& e) {
        throw SolverError(std::string("interior stiffness K_ii is singular: the boundary and fixed DOFs do not hold "
                                      "every rigid-body motion of the interior (") +
                          e.what() + ")");
    }
    report_progress(progress, 0.3, "fixed-interface modes");
    NormalModes modes = interior_modes(Kii, Mii, o, progress);
    const int nq = static_cast<int>(modes.lambda.size());
    report_progress(progress, 0.8, "reduced matrices");

    out.basis = Eigen::MatrixXd::Zero(n, nb + nq);
    for (int j = 0; j < nb; ++j) out.basis(boundary[j], j) = 1.0;
    for (int r = 0; r < ni; ++r) {
        const int d = out.interior[r];
        out.basis.row(d).head(nb) = Psi.row(r);
        out.basis.row(d).tail(nq) = modes.vectors.row(r);
    }

    // K_hat: exact structure. Boundary block = static condensation K_bb + K_ib^T Psi.
    out.stiffness = Eigen::MatrixXd::Zero(nb + nq, nb + nq);
    Eigen::MatrixXd Kc = Kbb + Kib.transpose() * Psi;
    out.stiffness.topLeftCorner(nb, nb) = 0.5 * (Kc + Kc.transpose());
    out.stiffness.bottomRightCorner(nq, nq) = modes.lambda.asDiagonal();
    // M_hat = Phi^T M Phi, with the modal block set to the identity its normalisation makes it.
    const Eigen::MatrixXd MPhi = sparse_times_dense(M, out.basis);
    Eigen::MatrixXd Mh = out.basis.transpose() * MPhi;
    out.mass = 0.5 * (Mh + Mh.transpose());
    out.mass.bottomRightCorner(nq, nq).setIdentity();

    out.frequencies_hz = modes.frequencies_hz;
    out.residuals = modes.residuals;
    report_progress(progress, 1.0, "Craig-Bampton reduction done");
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
