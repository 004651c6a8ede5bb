// The modal form of each contact state of a piecewise-linear system (modal_states.hpp).
#include "dynamics/modal_states.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <string>

#include "coilspring/common/errors.hpp"
#include "dynamics/dynamics_internal.hpp"
#include "dynamics/phi_functions.hpp"
#include "dynamics/reachable_subspace.hpp"
#include "dynamics/underdamped_modes.hpp"
#include "linalg/small_gemv.hpp"

namespace coilspring::detail {
namespace {
using cplx = std::complex<double>;
constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kMaxCondition = 1e8;   // eigenvector basis condition number accepted
constexpr double kErrorShare = 0.1;     // interpolation error allowed per step, x rtol x scale
// The reachable subspace (reachable_subspace.hpp) is tried from this many states on (below, the
// whole decomposition is cheap) and used when invariant to kInvariance |A|: no more departure
// from the whole system than the round-off of a whole eigenbasis of the condition accepted
// (kMaxCondition x 1e-16). Round-off alone leaves ~1e-11 (identical springs, 298 states).
constexpr Eigen::Index kMinReducedStates = 100;
constexpr double kInvariance = 1e-9;
// The undamped-mode path's residual, row by row against the size of its terms (a few hundred
// round-offs: about what a dense eigensolver leaves on the same matrix), and how far its basis
// may depart from V^-1 V = I (a mode found twice departs by order 1).
constexpr double kResidual = 1e-14;
constexpr double kBiorthogonality = 1e-6;
constexpr double kSeparation = 1e-4;

// A B for real matrices through the small-product kernel (small_gemv.hpp).
Eigen::MatrixXd times(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B) {
    Eigen::MatrixXd out(A.rows(), B.cols());
    small::gemm(out, A, B);
    return out;
}
}  // namespace

ModalSystem::ModalSystem(const PartitionedSystem& system, const std::vector<Drive>& drives,
                         const std::vector<GapContact>& contacts, double rtol)
    : sys_(system), drives_(drives), contacts_(contacts), n_(system.free_count()), m_(system.prescribed_count()),
      nd_(static_cast<int>(drives.size())), nc_(static_cast<int>(contacts.size())), mass_(system.M_ff) {
    if (mass_.info() != Eigen::Success) throw InvalidParameter("M_ff", "must be symmetric positive definite");
    const double c_scale = sys_.C_ff.cwiseAbs().maxCoeff();
    symmetric_damping_ = (sys_.C_ff - sys_.C_ff.transpose()).cwiseAbs().maxCoeff() <= 1e-13 * c_scale;
    const double k_scale = sys_.K_ff.cwiseAbs().maxCoeff();
    symmetric_ = symmetric_damping_ && (sys_.K_ff - sys_.K_ff.transpose()).cwiseAbs().maxCoeff() <= 1e-13 * k_scale;
    if (symmetric_ && n_ > 0) {  // mass-normalised once: L^-1 K L^-T, L^-1 C L^-T, L^-1 a_c (M = L L^T)
        const auto L = mass_.matrixL();
        K_tilde_ = L.solve(Eigen::MatrixXd(L.solve(sys_.K_ff).transpose()));
        C_tilde_ = L.solve(Eigen::MatrixXd(L.solve(sys_.C_ff).transpose()));
        K_tilde_ = 0.5 * (K_tilde_ + K_tilde_.transpose()).eval();
        C_tilde_ = 0.5 * (C_tilde_ + C_tilde_.transpose()).eval();
        contact_tilde_.resize(n_, nc_);
        for (int c = 0; c < nc_; ++c) contact_tilde_.col(c) = L.solve(contacts_[c].a_free);
        inverse_LT_ = mass_.matrixU().solve(Eigen::MatrixXd::Identity(n_, n_));
    }
    ap_shape_.setZero(nc_, nd_);
    contact_rows_.resize(nc_, n_);
    for (int c = 0; c < nc_; ++c) contact_rows_.row(c) = contacts_[c].a_free.transpose();
    for (int c = 0; c < nc_; ++c)
        for (int d = 0; d < nd_; ++d)
            if (contacts_[c].a_prescribed.size()) ap_shape_(c, d) = contacts_[c].a_prescribed.dot(drives_[d].shape);
    make_signals(rtol);
    // The contact states' state-independent parts (build()): M^-1 C, M^-1 K, M^-1 a_c, M^-1 of
    // each signal's force, and the reactions' share of all but the closed contacts.
    minv_C_ = mass_.solve(sys_.C_ff);
    minv_K_ = mass_.solve(sys_.K_ff);
    minv_contact_.resize(n_, nc_);
    for (int c = 0; c < nc_; ++c) minv_contact_.col(c) = mass_.solve(contacts_[c].a_free);
    minv_signal_.resize(n_, static_cast<Eigen::Index>(signals_.size()));
    for (std::size_t s = 0; s < signals_.size(); ++s) minv_signal_.col(static_cast<Eigen::Index>(s)) = mass_.solve(signals_[s].force);
    const Eigen::MatrixXd Mpf = sys_.M_fp.transpose();
    mpf_minv_contact_ = Mpf * minv_contact_;
    Rq_base_ = sys_.K_fp.transpose() - Mpf * minv_K_;
    Rv_ = sys_.C_fp.transpose() - Mpf * minv_C_;
    Ru_base_.setZero(m_, 3 * nd_);
    for (int d = 0; d < nd_; ++d) {
        const Eigen::VectorXd& shape = drives_[d].shape;
        Ru_base_.col(3 * d) = sys_.K_pp * shape - Mpf * mass_.solve(Eigen::VectorXd(sys_.K_fp * shape));
        Ru_base_.col(3 * d + 1) = sys_.C_pp * shape - Mpf * mass_.solve(Eigen::VectorXd(sys_.C_fp * shape));
        Ru_base_.col(3 * d + 2) = sys_.M_pp * shape - Mpf * mass_.solve(Eigen::VectorXd(sys_.M_fp * shape));
    }
}

void ModalSystem::make_signals(double rtol) {
    double f_ref = 1.0;
    for (const Drive& d : drives_) f_ref = std::max(f_ref, d.motion->max_frequency());
    const double w = kTwoPi * f_ref;
    for (int d = 0; d < nd_; ++d) {
        const Eigen::VectorXd& shape = drives_[d].shape;
        const double scale = std::max(drives_[d].motion->max_abs_value(), 1e-300);
        const Eigen::VectorXd forces[3] = {-(sys_.K_fp * shape), -(sys_.C_fp * shape), -(sys_.M_fp * shape)};
        for (int order = 0; order < 3; ++order) {
            const bool through_contacts = order == 0 && nc_ && ap_shape_.col(d).cwiseAbs().maxCoeff() > 0.0;
            if (!through_contacts && forces[order].cwiseAbs().maxCoeff() == 0.0) continue;
            const double tolerance = kErrorShare * rtol * scale * std::pow(w, order);
            signals_.push_back({d, order, tolerance, forces[order]});
        }
    }
}

Eigen::MatrixXcd ModalSystem::l1_orthogonal_rows(const Eigen::MatrixXcd& V) const {
    const Eigen::Index n = n_;
    return l1_orthogonal_rows(V.topRows(n).real(), V.topRows(n).imag(), V.bottomRows(n).real(), V.bottomRows(n).imag());
}

Eigen::MatrixXcd ModalSystem::l1_orthogonal_rows(const Eigen::MatrixXd& Xr, const Eigen::MatrixXd& Xi, const Eigen::MatrixXd& Yr,
                                                 const Eigen::MatrixXd& Yi) const {
    // A = -L1^-1 L0 with the symmetric L1 = [[C, M], [M, 0]], L0 = [[K_A, 0], [0, -M]]: the
    // eigenvectors v = [x; y] are L1-orthogonal (v_i^T L1 v_j = 0), so row j of V^-1 is
    // (L1 v_j)^T / (v_j^T L1 v_j), without inverting V. L1 v = [C x + M y; M x] of every mode
    // in six real products.
    const Eigen::Index n = n_, K = Xr.cols();
    const Eigen::MatrixXd top_r = times(sys_.C_ff, Xr) + times(sys_.M_ff, Yr), top_i = times(sys_.C_ff, Xi) + times(sys_.M_ff, Yi);
    const Eigen::MatrixXd bottom_r = times(sys_.M_ff, Xr), bottom_i = times(sys_.M_ff, Xi);
    Eigen::MatrixXcd Vinv(K, 2 * n);
    for (Eigen::Index k = 0; k < K; ++k) {
        // d = v^T L1 v, no conjugate; one division per mode, not per entry
        double dr = 0.0, di = 0.0;
        for (Eigen::Index i = 0; i < n; ++i) {
            dr += Xr(i, k) * top_r(i, k) - Xi(i, k) * top_i(i, k) + Yr(i, k) * bottom_r(i, k) - Yi(i, k) * bottom_i(i, k);
            di += Xr(i, k) * top_i(i, k) + Xi(i, k) * top_r(i, k) + Yr(i, k) * bottom_i(i, k) + Yi(i, k) * bottom_r(i, k);
        }
        const double norm = dr * dr + di * di, ir = dr / norm, ii = -di / norm;  // 1 / d
        for (Eigen::Index i = 0; i < n; ++i) {
            Vinv(k, i) = cplx(top_r(i, k) * ir - top_i(i, k) * ii, top_r(i, k) * ii + top_i(i, k) * ir);
            Vinv(k, n + i) = cplx(bottom_r(i, k) * ir - bottom_i(i, k) * ii, bottom_r(i, k) * ii + bottom_i(i, k) * ir);
        }
    }
    return Vinv;
}

namespace {
// V^-1 V = I for the whole basis (the kept modes and their conjugates): the rows of the kept
// modes against both, to kBiorthogonality.
bool biorthogonal(const Eigen::MatrixXcd& Vinv, const Eigen::MatrixXcd& V) {
    // With A = Vinv, B = V: A B = (ArBr - AiBi) + i (ArBi + AiBr), A conj(B) = (ArBr + AiBi) + i (AiBr - ArBi).
    const Eigen::MatrixXd Ar = Vinv.real(), Ai = Vinv.imag(), Br = V.real(), Bi = V.imag();
    const Eigen::MatrixXd rr = times(Ar, Br), ii = times(Ai, Bi), ri = times(Ar, Bi), ir = times(Ai, Br);
    const Eigen::Index K = V.cols();
    const double same = ((rr - ii - Eigen::MatrixXd::Identity(K, K)).cwiseAbs() + (ri + ir).cwiseAbs()).maxCoeff();
    const double other = ((rr + ii).cwiseAbs() + (ir - ri).cwiseAbs()).maxCoeff();
    return same <= kBiorthogonality && other <= kBiorthogonality;
}

// Every pair of the n kept eigenvalues apart by kSeparation of the larger: with each mode's
// residual at kResidual (underdamped_modes), they are n distinct eigenpairs, none found twice,
// and V^-1 V = I holds to about kResidual / kSeparation, far inside kBiorthogonality: the
// product check is needed only for close pairs (mirror-image contacts).
bool well_separated(const Eigen::VectorXcd& lambda) {
    const Eigen::Index K = lambda.size();
    for (Eigen::Index j = 0; j < K; ++j)
        for (Eigen::Index k = j + 1; k < K; ++k) {
            const double larger = std::max(std::norm(lambda(j)), std::norm(lambda(k)));
            if (!(std::norm(lambda(j) - lambda(k)) > kSeparation * kSeparation * larger)) return false;
        }
    return true;
}
}  // namespace

bool ModalSystem::undamped_path(const std::vector<char>& active, Modes& modes) const {
    const Eigen::Index n = n_;
    Eigen::MatrixXd K_tilde = K_tilde_;
    for (int c = 0; c < nc_; ++c)
        if (active[c]) K_tilde.noalias() += contacts_[c].stiffness * contact_tilde_.col(c) * contact_tilde_.col(c).transpose();
    FactoredModes f;
    if (!underdamped_modes(K_tilde, C_tilde_, kResidual, f)) return false;
    // x = L^-T U X (q = U X in the mass-normalised coordinates): P = L^-T U, then real products.
    Eigen::MatrixXd P(n, n), X_re(n, n), X_im(n, n);
    small::gemm(P, inverse_LT_, f.U);
    small::gemm(X_re, P, f.X_re);
    small::gemm(X_im, P, f.X_im);
    modes.lambda = f.lambda;
    // y = lambda x, column by column
    const Eigen::ArrayXd lr = f.lambda.real(), li = f.lambda.imag();
    const Eigen::MatrixXd Y_re = (X_re.array().rowwise() * lr.transpose() - X_im.array().rowwise() * li.transpose()).matrix();
    const Eigen::MatrixXd Y_im = (X_im.array().rowwise() * lr.transpose() + X_re.array().rowwise() * li.transpose()).matrix();
    modes.V.resize(2 * n, n);
    modes.V.topRows(n).real() = X_re, modes.V.topRows(n).imag() = X_im;
    modes.V.bottomRows(n).real() = Y_re, modes.V.bottomRows(n).imag() = Y_im;
    modes.weight.assign(n, 2.0);
    modes.Vinv = l1_orthogonal_rows(X_re, X_im, Y_re, Y_im);
    modes.states = 2 * n;
    return well_separated(modes.lambda) || biorthogonal(modes.Vinv, modes.V);
}

void ModalSystem::dense_path(const Eigen::MatrixXd& H, const ReachableSubspace* reach, double w, Modes& modes) const {
    const Eigen::Index n = n_, N = 2 * n_;
    Eigen::EigenSolver<Eigen::MatrixXd> es;
    es.setMaxIterations(200 * H.rows());
    es.compute(H, true);
    if (es.info() != Eigen::Success)
        throw NotDiagonalizable("exact integrator: eigen decomposition of the system matrix failed (" +
                                std::string(H.allFinite() ? "no convergence" : "non-finite entries") + ")");
    const Eigen::VectorXcd all = es.eigenvalues();
    Eigen::MatrixXcd V_all;
    if (reach) V_all.noalias() = reach->Q.cast<cplx>() * es.eigenvectors();
    else V_all = es.eigenvectors();
    V_all.topRows(n) /= w;  // undo the balancing: eigenvectors of A itself
    const Eigen::Index R = all.size();
    modes.states = R;
    const double scale = all.cwiseAbs().maxCoeff();
    std::vector<int> kept;
    modes.weight.clear();
    std::vector<char> used(R, 0);
    for (Eigen::Index j = 0; j < R; ++j) {
        if (used[j]) continue;
        used[j] = 1;
        if (std::abs(all(j).imag()) <= 1e-12 * scale) {
            kept.push_back(static_cast<int>(j)), modes.weight.push_back(1.0);
            continue;
        }
        Eigen::Index partner = -1;
        for (Eigen::Index k = j + 1; k < R && partner < 0; ++k)
            if (!used[k] && std::abs(all(k) - std::conj(all(j))) <= 1e-10 * scale) partner = k;
        if (partner < 0) throw NotDiagonalizable("exact integrator: complex eigenvalue without its conjugate");
        used[partner] = 1;
        kept.push_back(static_cast<int>(all(j).imag() > 0 ? j : partner)), modes.weight.push_back(2.0);
    }
    const Eigen::Index kept_count = static_cast<Eigen::Index>(kept.size());
    modes.lambda.resize(kept_count);
    modes.V.resize(N, kept_count);
    for (Eigen::Index k = 0; k < kept_count; ++k) modes.lambda(k) = all(kept[k]), modes.V.col(k) = V_all.col(kept[k]);
    modes.Vinv.resize(kept_count, N);
    if (reach) {
        // z = Vr^-1 Q^T D y with D = diag(w I, I): the balancing on the displacement columns.
        const Eigen::MatrixXcd Vinv_reduced =
            Eigen::PartialPivLU<Eigen::MatrixXcd>(es.eigenvectors()).inverse() * reach->Q.transpose().cast<cplx>();
        for (Eigen::Index k = 0; k < kept_count; ++k) modes.Vinv.row(k) = Vinv_reduced.row(kept[k]);
        modes.Vinv.leftCols(n) *= w;
    } else if (symmetric_damping_) {
        modes.Vinv = l1_orthogonal_rows(modes.V);
    } else {
        const Eigen::MatrixXcd inverse = Eigen::PartialPivLU<Eigen::MatrixXcd>(V_all).inverse();  // square: the whole
        for (Eigen::Index k = 0; k < kept_count; ++k) modes.Vinv.row(k) = inverse.row(kept[k]);
    }
}

ContactState ModalSystem::build(const std::vector<char>& active, const Eigen::VectorXd* start) const {
    ContactState cs;
    const Eigen::Index n = n_, N = 2 * n_;
    // What the closed contacts add to the state-independent parts (ModalSystem()): with M^-1 a_c
    // and M_pf M^-1 a_c made once, no solve with M is left here.
    Eigen::VectorXd minv_constant = Eigen::VectorXd::Zero(n);        // M^-1 (-sum k gap0 a)
    Eigen::MatrixXd minv_contact_drive = Eigen::MatrixXd::Zero(n, nd_);  // M^-1 (-sum k (ap.shape_d) a)
    Eigen::MatrixXd Rq = Rq_base_;                                     // d R / d q
    Eigen::MatrixXd Ru = Ru_base_;
    Eigen::VectorXd R0 = Eigen::VectorXd::Zero(m_);
    for (int c = 0; c < nc_; ++c) {
        if (!active[c]) continue;
        const GapContact& g = contacts_[c];
        const double k = g.stiffness;
        minv_constant -= k * g.gap0 * minv_contact_.col(c);
        R0 -= k * g.gap0 * mpf_minv_contact_.col(c);
        for (int d = 0; d < nd_; ++d) {
            minv_contact_drive.col(d) -= k * ap_shape_(c, d) * minv_contact_.col(c);
            Ru.col(3 * d) -= k * ap_shape_(c, d) * mpf_minv_contact_.col(c);
        }
        // K_pf q'' reaction: R = M_pf M^-1 (f - K_A q) + K_pf q + sum k a_p a_f^T q.
        Rq.noalias() -= k * mpf_minv_contact_.col(c) * g.a_free.transpose();
        if (g.a_prescribed.size()) {  // the reaction includes the contact force on the prescribed DOFs
            Rq.noalias() += k * g.a_prescribed * g.a_free.transpose();
            R0 += k * g.gap0 * g.a_prescribed;
            for (int d = 0; d < nd_; ++d) Ru.col(3 * d) += k * ap_shape_(c, d) * g.a_prescribed;
        }
    }
    // M^-1 K_A and the balancing weight: only where the state matrix itself is decomposed.
    const auto minv_stiffness = [&] {
        Eigen::MatrixXd MinvK = minv_K_;
        for (int c = 0; c < nc_; ++c)
            if (active[c]) MinvK.noalias() += contacts_[c].stiffness * minv_contact_.col(c) * contacts_[c].a_free.transpose();
        return MinvK;
    };
    // Balanced as D A D^-1 with D = diag(w I, I), w^2 ~ the largest stiffness/mass ratio: the
    // QR iteration converges reliably (unbalanced, stiff contacts put 1e9 against 1).
    // Made only where it is decomposed (reachable subspace, dense path), not on the undamped path.
    const auto balancing = [](const Eigen::MatrixXd& MinvK) {
        return std::sqrt(std::max(MinvK.diagonal().cwiseAbs().maxCoeff(), 1e-300));
    };
    const auto balanced_state_matrix = [&](const Eigen::MatrixXd& MinvK, double w) {
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
        A.topRightCorner(n, n).setIdentity() *= w;
        A.bottomLeftCorner(n, n) = -MinvK / w;
        A.bottomRightCorner(n, n) = -minv_C_;
        return A;
    };
    // The forcing of the velocity equations per signal and the constant one: M^-1 f.
    const Eigen::Index ns = static_cast<Eigen::Index>(signals_.size());
    Eigen::MatrixXd accelerations(n, ns + 1);
    for (Eigen::Index s = 0; s < ns; ++s) {
        accelerations.col(s) = minv_signal_.col(s);
        if (signals_[s].order == 0) accelerations.col(s) += minv_contact_drive.col(signals_[s].drive);
    }
    accelerations.col(ns) = minv_constant;

    // The eigen decomposition A V = V diag(lambda): on the subspace the forcing and the start
    // reach when that is much smaller than the whole (identical springs in parallel); else, with
    // C symmetric and every mode underdamped, from the undamped modes (underdamped_modes.hpp);
    // else (or where that path does not converge) by Eigen's EigenSolver on the whole.
    ReachableSubspace reach;
    bool reduced = false;
    Modes modes;
    if (start && N >= kMinReducedStates) {
        const Eigen::MatrixXd MinvK = minv_stiffness();
        const double w = balancing(MinvK);
        Eigen::MatrixXd S = Eigen::MatrixXd::Zero(N, ns + 2);
        S.bottomLeftCorner(n, ns + 1) = accelerations;
        S.col(ns + 1).head(n) = w * start->head(n), S.col(ns + 1).tail(n) = start->tail(n);
        reduced = reachable_subspace(balanced_state_matrix(MinvK, w), S, N / 2, kInvariance, reach);
        if (reduced) dense_path(reach.H, &reach, w, modes);
    }
    if (!reduced && (!symmetric_ || !undamped_path(active, modes))) {
        const Eigen::MatrixXd MinvK = minv_stiffness();
        const double w = balancing(MinvK);
        dense_path(balanced_state_matrix(MinvK, w), nullptr, w, modes);
    }
    cs.states = modes.states;
    const Eigen::VectorXcd& lambda = modes.lambda;
    const Eigen::MatrixXcd& V = modes.V;
    const std::vector<double>& weight = modes.weight;
    const Eigen::Index K_modes = lambda.size();
    cs.lambda = lambda;
    cs.Vq.resize(n, K_modes), cs.Vv.resize(n, K_modes);
    for (Eigen::Index k = 0; k < K_modes; ++k)
        cs.Vq.col(k) = weight[k] * V.col(k).head(n), cs.Vv.col(k) = weight[k] * V.col(k).tail(n);
    cs.Vinv = std::move(modes.Vinv);
    cs.omega_max = cs.lambda.cwiseAbs().maxCoeff();
    // Condition number |V|_1 |V^-1|_1 (the rows left out are the conjugates of kept ones), with
    // |z| as sqrt(re^2 + im^2): no library call per entry.
    const auto magnitude = [](const cplx& z) { return std::sqrt(z.real() * z.real() + z.imag() * z.imag()); };
    Eigen::VectorXd column_sums = Eigen::VectorXd::Zero(N);
    for (Eigen::Index i = 0; i < N; ++i)
        for (Eigen::Index k = 0; k < K_modes; ++k) column_sums(i) += weight[k] * magnitude(cs.Vinv(k, i));
    double largest_column = 0.0;
    for (Eigen::Index k = 0; k < K_modes; ++k) {
        double sum = 0.0;
        for (Eigen::Index i = 0; i < V.rows(); ++i) sum += magnitude(V(i, k));
        largest_column = std::max(largest_column, sum);
    }
    const double condition = largest_column * column_sums.maxCoeff();
    if (!(condition < kMaxCondition))
        throw NotDiagonalizable("exact integrator: the system matrix has no well-conditioned eigenbasis (condition " +
                                std::to_string(condition) +
                                "; a free body or a critically damped mode); use method 'bdf'");
    // Forcing enters the velocity equations through M^-1: z' = ... + Vinv [0; M^-1 f].
    // As one real product: Vinv's columns are contiguous, so its right block is (2 kept) x n
    // interleaved (re, im) reals, and the product's columns are complex columns of G.
    Eigen::MatrixXcd G(K_modes, ns + 1);
    small::gemm(Eigen::Map<Eigen::MatrixXd>(reinterpret_cast<double*>(G.data()), 2 * K_modes, ns + 1),
                Eigen::Map<const Eigen::MatrixXd>(reinterpret_cast<const double*>(cs.Vinv.rightCols(n).data()), 2 * K_modes, n),
                accelerations);
    cs.G = G.leftCols(ns);
    cs.g0 = G.col(ns);

    // Reactions R = M_pf q'' + C_pf v + K_pf q + M_pp x'' + C_pp x' + K_pp x + sum_closed k g a_p,
    // with q'' = M^-1 (f - K_A q - C v): Rq, Ru and R0 above, Rv = C_pf - M_pf M^-1 C (ModalSystem()).
    cs.Ru = std::move(Ru);
    cs.R0 = std::move(R0);
    // Everything read from the modes acts on z as interleaved (re, im) reals, Re(X z) =
    // [Re X, -Im X] z: the state, and from its rows the reactions and the gaps.
    cs.state_reals.resize(2 * n, 2 * K_modes);
    for (Eigen::Index j = 0; j < K_modes; ++j) {
        cs.state_reals.col(2 * j) << cs.Vq.col(j).real(), cs.Vv.col(j).real();
        cs.state_reals.col(2 * j + 1) << -cs.Vq.col(j).imag(), -cs.Vv.col(j).imag();
    }
    const auto q_rows = cs.state_reals.topRows(n), v_rows = cs.state_reals.bottomRows(n);
    cs.Rz_reals = (times(Rq, q_rows) + times(Rv_, v_rows)).transpose();
    const Eigen::MatrixXd gap_q = times(contact_rows_, q_rows), gap_v = times(contact_rows_, v_rows);
    cs.gaps.resize(2 * nc_, 2 * K_modes);
    for (int c = 0; c < nc_; ++c) cs.gaps.row(2 * c) = gap_q.row(c), cs.gaps.row(2 * c + 1) = gap_v.row(c);
    return cs;
}

std::vector<char> unforced_modes(const ContactState& cs, double tolerance) {
    const Eigen::Index K = cs.lambda.size();
    std::vector<char> unforced(K, 1);
    const Eigen::MatrixXd G_abs = cs.G.cwiseAbs();
    for (Eigen::Index s = 0; s < G_abs.cols(); ++s) {
        const double limit = tolerance * G_abs.col(s).maxCoeff();
        for (Eigen::Index j = 0; j < K; ++j)
            if (G_abs(j, s) > limit) unforced[j] = 0;
    }
    const double limit = tolerance * (K ? cs.g0.cwiseAbs().maxCoeff() : 0.0);
    for (Eigen::Index j = 0; j < K; ++j)
        if (std::abs(cs.g0(j)) > limit) unforced[j] = 0;
    return unforced;
}

ContactState restricted(const ContactState& cs, const std::vector<Eigen::Index>& keep) {
    const Eigen::Index K = static_cast<Eigen::Index>(keep.size());
    ContactState r;
    r.lambda.resize(K), r.Vq.resize(cs.Vq.rows(), K), r.Vv.resize(cs.Vv.rows(), K);
    r.Vinv.resize(K, cs.Vinv.cols()), r.G.resize(K, cs.G.cols()), r.g0.resize(K);
    r.Rz_reals.resize(2 * K, cs.Rz_reals.cols()), r.gaps.resize(cs.gaps.rows(), 2 * K);
    r.state_reals.resize(cs.state_reals.rows(), 2 * K);
    for (Eigen::Index k = 0; k < K; ++k) {
        const Eigen::Index j = keep[k];
        r.lambda(k) = cs.lambda(j), r.g0(k) = cs.g0(j);
        r.Vq.col(k) = cs.Vq.col(j), r.Vv.col(k) = cs.Vv.col(j);
        r.Vinv.row(k) = cs.Vinv.row(j), r.G.row(k) = cs.G.row(j);
        r.Rz_reals.middleRows(2 * k, 2) = cs.Rz_reals.middleRows(2 * j, 2);
        r.gaps.middleCols(2 * k, 2) = cs.gaps.middleCols(2 * j, 2);
        r.state_reals.middleCols(2 * k, 2) = cs.state_reals.middleCols(2 * j, 2);
    }
    r.Ru = cs.Ru, r.R0 = cs.R0;
    r.omega_max = K ? r.lambda.cwiseAbs().maxCoeff() : 0.0;
    r.states = cs.states;
    return r;
}

StepWeights ModalSystem::weights(const ContactState& cs, double h) const {
    const Eigen::Index K = cs.lambda.size(), ns = static_cast<Eigen::Index>(signals_.size());
    StepWeights w;
    w.decay.resize(K), w.forcing.resize(K, kNodes * ns), w.constant.resize(K);
    cplx phi[kNodes + 1];
    for (Eigen::Index j = 0; j < K; ++j) {
        phi_functions(cs.lambda(j) * h, kNodes, phi);
        w.decay(j) = phi[0];
        double factorial = 1.0;
        for (int i = 0; i < kNodes; ++i) {
            if (i > 0) factorial *= i;
            const cplx omega = h * factorial * phi[i + 1];
            for (Eigen::Index s = 0; s < ns; ++s) w.forcing(j, i * ns + s) = omega * cs.G(j, s);
        }
        w.constant(j) = h * phi[1] * cs.g0(j);
    }
    return w;
}

CubicWeights ModalSystem::cubic_weights(const ContactState& cs, double h) const {
    const StepWeights w = weights(cs, h);
    const Eigen::Index ns = static_cast<Eigen::Index>(signals_.size());
    // The cubic p(sigma) = c0 + c1 sigma + c2 sigma^2 + c3 sigma^3, sigma = r / h, of each unit
    // Hermite datum (x0, v0, x1, v1), and the monomial coefficients of s, s', s'' it gives.
    const double c[4][4] = {{1.0, 0.0, -3.0, 2.0}, {0.0, h, -2.0 * h, h}, {0.0, 0.0, 3.0, -2.0}, {0.0, 0.0, -h, h}};
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(kNodes * ns, 4 * nd_);
    for (Eigen::Index s = 0; s < ns; ++s) {
        const int d = signals_[s].drive, order = signals_[s].order;
        for (int k = 0; k < 4; ++k) {
            const double* p = c[k];
            const double mono[3][4] = {{p[0], p[1], p[2], p[3]},
                                       {p[1] / h, 2.0 * p[2] / h, 3.0 * p[3] / h, 0.0},
                                       {2.0 * p[2] / (h * h), 6.0 * p[3] / (h * h), 0.0, 0.0}};
            for (int i = 0; i < 4; ++i) T(i * ns + s, 4 * d + k) = mono[order][i];
        }
    }
    CubicWeights out;
    out.decay = w.decay;
    out.constant = w.constant;
    // forcing (complex) x T (real) as one real product on forcing's interleaved (re, im) rows
    const Eigen::Index K = w.forcing.rows();
    out.data.resize(K, T.cols());
    small::gemm(Eigen::Map<Eigen::MatrixXd>(reinterpret_cast<double*>(out.data.data()), 2 * K, T.cols()),
                Eigen::Map<const Eigen::MatrixXd>(reinterpret_cast<const double*>(w.forcing.data()), 2 * K, w.forcing.cols()), T);
    return out;
}

}  // namespace coilspring::detail
