#include "coilspring/modal/reduced_harmonic.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <cmath>
#include <optional>
#include <string>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
using cd = std::complex<double>;

// Free coordinates (complement of `prescribed`) and the checks shared by both solvers.
std::vector<int> free_coordinates(Eigen::Index n, const HarmonicDrive& d, double eta, const Eigen::VectorXd& f) {
    if (!std::isfinite(eta) || eta < 0.0) throw InvalidParameter("loss_factor", "must be finite and >= 0");
    for (Eigen::Index k = 0; k < f.size(); ++k)
        if (!std::isfinite(f(k)) || f(k) < 0.0) throw InvalidParameter("frequencies", "must be finite and >= 0 Hz");
    std::vector<char> held(n, 0);
    for (int p : d.prescribed) {
        if (p < 0 || p >= n) throw InvalidParameter("prescribed", "index " + std::to_string(p) + " outside [0, " + std::to_string(n) + ")");
        if (held[p]++) throw InvalidParameter("prescribed", "index " + std::to_string(p) + " given twice");
    }
    if (d.drive < 0 || d.drive >= n || !held[d.drive]) throw InvalidParameter("drive", "must be one of the prescribed coordinates");
    if (d.bottom < 0 || d.bottom >= n || !held[d.bottom]) throw InvalidParameter("bottom", "must be one of the prescribed coordinates");
    std::vector<int> free;
    for (int j = 0; j < n; ++j)
        if (!held[j]) free.push_back(j);
    if (free.empty()) throw InvalidParameter("prescribed", "leaves no free coordinates");
    return free;
}

// The free block in modal form, when it has one: T^T M_ff T = I, T^T K_ff T = diag(stiffness),
// T^T C_ff T = diag(damping). Then D_ff(w) = T^-T diag((1 + i eta) stiffness + i w damping - w^2) T^-1
// and every frequency costs two small products instead of a dense complex LU. The flexible
// model's free block (the fixed-interface modal coordinates) is already in that form (M_ff = I,
// K_ff, C_ff diagonal: T = I exactly); other symmetric models are diagonalised once. Not used
// (std::nullopt) when a matrix is not symmetric, M_ff is not positive definite, or C_ff does not
// become diagonal (non-modal damping).
struct ModalForm {
    Eigen::MatrixXd T;              // empty: the identity
    Eigen::VectorXd stiffness, damping;
};

bool symmetric(const Eigen::MatrixXd& A) {
    const double scale = A.cwiseAbs().maxCoeff();
    return (A - A.transpose()).cwiseAbs().maxCoeff() <= 1e-13 * scale;
}

bool is_diagonal(const Eigen::MatrixXd& A) {
    for (Eigen::Index j = 0; j < A.cols(); ++j)
        for (Eigen::Index i = 0; i < A.rows(); ++i)
            if (i != j && A(i, j) != 0.0) return false;
    return true;
}

std::optional<ModalForm> modal_form(const Eigen::MatrixXd& Mff, const Eigen::MatrixXd& Kff, const Eigen::MatrixXd& Cff) {
    const Eigen::Index nf = Mff.rows();
    ModalForm m;
    if (Mff.isIdentity(0.0) && is_diagonal(Kff) && is_diagonal(Cff)) {
        m.stiffness = Kff.diagonal();
        m.damping = Cff.diagonal();
        return m;
    }
    if (!symmetric(Mff) || !symmetric(Kff) || !symmetric(Cff)) return std::nullopt;
    const Eigen::LLT<Eigen::MatrixXd> llt(Mff);
    if (llt.info() != Eigen::Success) return std::nullopt;
    // L^-1 K L^-T = V diag V^T, T = L^-T V.
    Eigen::MatrixXd A = Kff;
    llt.matrixL().solveInPlace(A);
    A = A.transpose().eval();
    llt.matrixL().solveInPlace(A);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
    if (es.info() != Eigen::Success) return std::nullopt;
    m.T = es.eigenvectors();
    llt.matrixU().solveInPlace(m.T);
    m.stiffness = es.eigenvalues();
    const Eigen::MatrixXd Cm = m.T.transpose() * Cff * m.T;
    const double scale = Cm.cwiseAbs().maxCoeff();
    for (Eigen::Index j = 0; j < nf; ++j)
        for (Eigen::Index i = 0; i < nf; ++i)
            if (i != j && std::abs(Cm(i, j)) > 1e-12 * scale) return std::nullopt;
    m.damping = Cm.diagonal();
    return m;
}

// The result of both harmonic solvers before the frequency loop fills it: n states per frequency.
HarmonicSolution empty_solution(const Eigen::VectorXd& f, Eigen::Index n) {
    HarmonicSolution out;
    out.frequencies_hz = f;
    out.point.resize(f.size());
    out.transfer.resize(f.size());
    out.states = Eigen::MatrixXcd::Zero(n, f.size());
    return out;
}

}  // namespace

HarmonicSolution harmonic_reduced(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C,
                                  double eta, const HarmonicDrive& d, const Eigen::VectorXd& f,
                                  const ProgressCallback& progress) {
    const Eigen::Index n = K.rows();
    if (K.cols() != n || M.rows() != n || M.cols() != n || (C.size() != 0 && (C.rows() != n || C.cols() != n)))
        throw InvalidParameter("M, K, C", "must be square and of the same size (C may be empty)");
    const std::vector<int> fr = free_coordinates(n, d, eta, f);
    const Eigen::Index nf = static_cast<Eigen::Index>(fr.size());
    const Eigen::MatrixXd Cz = C.size() ? C : Eigen::MatrixXd::Zero(n, n);
    // Blocks once: free-free and free-drive columns.
    Eigen::MatrixXd Kff(nf, nf), Mff(nf, nf), Cff(nf, nf);
    Eigen::VectorXd kfd(nf), mfd(nf), cfd(nf);
    for (Eigen::Index a = 0; a < nf; ++a) {
        for (Eigen::Index b = 0; b < nf; ++b) {
            Kff(a, b) = K(fr[a], fr[b]);
            Mff(a, b) = M(fr[a], fr[b]);
            Cff(a, b) = Cz(fr[a], fr[b]);
        }
        kfd(a) = K(fr[a], d.drive);
        mfd(a) = M(fr[a], d.drive);
        cfd(a) = Cz(fr[a], d.drive);
    }
    HarmonicSolution out = empty_solution(f, n);
    const cd ks(1.0, eta);
    const std::optional<ModalForm> modal = modal_form(Mff, Kff, Cff);
    // Drive terms in the modal coordinates (T^T times them) for the elementwise solve.
    Eigen::VectorXd km = kfd, cm = cfd, mm = mfd;
    if (modal && modal->T.size()) km = modal->T.transpose() * kfd, cm = modal->T.transpose() * cfd, mm = modal->T.transpose() * mfd;
    const Eigen::MatrixXcd Kc = Kff.cast<cd>(), Cc = Cff.cast<cd>(), Mc = Mff.cast<cd>();
    const Eigen::MatrixXcd Tc = modal ? Eigen::MatrixXcd(modal->T.cast<cd>()) : Eigen::MatrixXcd();
    // Rows of K, C, M at the two reactions.
    const Eigen::RowVectorXcd Kd = K.row(d.drive).cast<cd>(), Cd = Cz.row(d.drive).cast<cd>(),
                              Md = M.row(d.drive).cast<cd>(), Kb = K.row(d.bottom).cast<cd>(),
                              Cb = Cz.row(d.bottom).cast<cd>(), Mb = M.row(d.bottom).cast<cd>();
    Eigen::VectorXcd sf(nf), y(nf), s(n);
    for (Eigen::Index k = 0; k < f.size(); ++k) {
        const double w = kTwoPi * f(k);
        if (modal) {
            for (Eigen::Index j = 0; j < nf; ++j) {
                const cd dj = ks * modal->stiffness(j) + cd(0, w * modal->damping(j)) - w * w;
                y(j) = -(ks * km(j) + cd(0, w * cm(j)) - (w * w) * mm(j)) / dj;
            }
            if (Tc.size()) sf.noalias() = Tc * y;
            else sf = y;
        } else {
            const Eigen::MatrixXcd D = ks * Kc + cd(0, w) * Cc - (w * w) * Mc;
            const Eigen::VectorXcd rhs = -(ks * kfd.cast<cd>() + cd(0, w) * cfd.cast<cd>() - (w * w) * mfd.cast<cd>());
            sf = Eigen::PartialPivLU<Eigen::MatrixXcd>(D).solve(rhs);
        }
        if (!sf.allFinite()) throw SolverError("harmonic_reduced: singular dynamic stiffness at " + std::to_string(f(k)) + " Hz");
        s.setZero();
        for (Eigen::Index a = 0; a < nf; ++a) s(fr[a]) = sf(a);
        s(d.drive) = 1.0;
        // Reactions at the two prescribed coordinates of interest: rows of D s.
        out.point(k) = ks * (Kd * s).value() + cd(0, w) * (Cd * s).value() - (w * w) * (Md * s).value();
        out.transfer(k) = -(ks * (Kb * s).value() + cd(0, w) * (Cb * s).value() - (w * w) * (Mb * s).value());
        out.states.col(k) = s;
        if (k % 256 == 0) report_progress(progress, double(k) / f.size(), "harmonic");
    }
    report_progress(progress, 1.0, "harmonic");
    return out;
}

HarmonicSolution harmonic_full(const SparseMatrix& M_in, const SparseMatrix& K_in, double eta, const HarmonicDrive& d,
                               const Eigen::VectorXd& f, const ProgressCallback& progress) {
    const Eigen::Index n = K_in.rows();
    if (K_in.cols() != n || M_in.rows() != n || M_in.cols() != n)
        throw InvalidParameter("M, K", "must be square and of the same size");
    const std::vector<int> fr = free_coordinates(n, d, eta, f);
    const int nf = static_cast<int>(fr.size());
    const SparseMatrix K = K_in.selfadjointView<Eigen::Lower>(), M = M_in.selfadjointView<Eigen::Lower>();
    std::vector<int> map(n, -1);
    for (int a = 0; a < nf; ++a) map[fr[a]] = a;
    using CSparse = Eigen::SparseMatrix<cd>;
    HarmonicSolution out = empty_solution(f, n);
    const cd ks(1.0, eta);
    for (Eigen::Index k = 0; k < f.size(); ++k) {
        report_progress(progress, double(k) / f.size(), "full-order harmonic");
        const double w = kTwoPi * f(k);
        const CSparse D = ks * K.cast<cd>() - cd(w * w) * M.cast<cd>();
        std::vector<Eigen::Triplet<cd>> t;
        Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(nf);
        for (int c = 0; c < D.outerSize(); ++c)
            for (CSparse::InnerIterator it(D, c); it; ++it) {
                const int r = map[it.row()];
                if (r < 0) continue;
                if (map[c] >= 0) t.emplace_back(r, map[c], it.value());
                else if (c == d.drive) rhs(r) -= it.value();
            }
        CSparse Dff(nf, nf);
        Dff.setFromTriplets(t.begin(), t.end());
        Eigen::SparseLU<CSparse> lu;
        lu.compute(Dff);
        if (lu.info() != Eigen::Success) throw SolverError("harmonic_full: factorization failed at " + std::to_string(f(k)) + " Hz");
        const Eigen::VectorXcd sf = lu.solve(rhs);
        Eigen::VectorXcd s = Eigen::VectorXcd::Zero(n);
        for (int a = 0; a < nf; ++a) s(fr[a]) = sf(a);
        s(d.drive) = 1.0;
        const Eigen::VectorXcd R = D * s;
        out.point(k) = R(d.drive);
        out.transfer(k) = -R(d.bottom);
        out.states.col(k) = s;
    }
    report_progress(progress, 1.0, "full-order harmonic");
    return out;
}

}  // namespace coilspring
