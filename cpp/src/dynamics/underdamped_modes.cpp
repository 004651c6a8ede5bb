// The complex modes of a lightly damped symmetric system from its undamped modes
// (underdamped_modes.hpp). In the mass-normalised undamped modes the problem reads
// (lambda^2 I + lambda D + W2) x = 0, W2 = diag(w_j^2), D = U^T C~ U: light damping leaves D
// small against the frequency gaps, so mode k's shape is e_k plus a small correction. Each sweep
// solves row j for x_j with the other rows held (a Jacobi iteration on the off-diagonal damping),
// and lambda comes from the two-sided Rayleigh functional x^T Q(lambda) x = 0 (Q is complex
// symmetric: left and right eigenvectors coincide, so lambda converges at twice the rate of x).
// Modes whose coupling is strong against their gap (the same contact mode at two contacts far
// apart: nearly equal frequencies) form a cluster solved together by Rayleigh-Ritz on its
// columns. A dense 2n x 2n eigendecomposition costs about 25 (2n)^3 flops; this costs one
// n x n symmetric eigendecomposition and a few n x n x n products.
#include "dynamics/underdamped_modes.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <vector>

#include "linalg/small_gemv.hpp"

namespace coilspring::detail {
namespace {
using cplx = std::complex<double>;
constexpr int kMaxIterations = 40;
constexpr int kMaxCluster = 8;
// Two modes are solved together when the Jacobi sweep's local contraction between them,
// |lambda_k D_jk| / |lambda_k^2 + lambda_k D_jj + w_j^2|, exceeds this.
constexpr double kCoupling = 0.01;

// Groups of modes coupled above kCoupling (union-find), and each mode's group (-1: alone).
struct Clusters {
    std::vector<int> of;
    std::vector<std::vector<int>> members;
};

Clusters find_clusters(const Eigen::MatrixXd& D, const Eigen::VectorXd& w2, const Eigen::VectorXcd& lambda) {
    const int n = static_cast<int>(w2.size());
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](int i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    };
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j) {
            if (j == k) continue;
            const cplx l = lambda(k);
            if (std::norm(l * D(j, k)) > kCoupling * kCoupling * std::norm(l * l + l * D(j, j) + w2(j)))
                parent[root(j)] = root(k);
        }
    std::vector<std::vector<int>> by_root(n);
    for (int j = 0; j < n; ++j) by_root[root(j)].push_back(j);
    Clusters c;
    c.of.assign(n, -1);
    for (auto& group : by_root)
        if (group.size() > 1) {
            for (int j : group) c.of[j] = static_cast<int>(c.members.size());
            c.members.push_back(std::move(group));
        }
    return c;
}

// The root of a lambda^2 + b lambda + c = 0 nearest `near`.
cplx nearest_root(cplx a, cplx b, cplx c, cplx near) {
    const cplx s = std::sqrt(b * b - 4.0 * a * c);
    const cplx r1 = (-b + s) / (2.0 * a), r2 = (-b - s) / (2.0 * a);
    return std::norm(r1 - near) <= std::norm(r2 - near) ? r1 : r2;
}

// Rayleigh-Ritz of the cluster's columns: the projected problem
// (lambda^2 Y^T Y + lambda Y^T D Y + Y^T W2 Y) z = 0 by its 2s x 2s linearisation; the s Ritz
// values with the largest imaginary parts (the others approximate the conjugates) replace the
// columns, each scaled to 1 at its largest entry in the cluster's rows. False if degenerate.
bool ritz_step(const std::vector<int>& members, const Eigen::VectorXd& w2, Eigen::MatrixXd& Xr, Eigen::MatrixXd& Xi,
               const Eigen::MatrixXd& Wr, const Eigen::MatrixXd& Wi, Eigen::VectorXcd& lambda) {
    const Eigen::Index s = static_cast<Eigen::Index>(members.size()), n = Xr.rows();
    Eigen::MatrixXcd Y(n, s), DY(n, s);
    for (Eigen::Index i = 0; i < s; ++i) {
        const int k = members[i];
        Y.col(i).real() = Xr.col(k), Y.col(i).imag() = Xi.col(k);
        DY.col(i).real() = Wr.col(k), DY.col(i).imag() = Wi.col(k);
    }
    // In mu = lambda / w_c (w_c^2 the cluster's mean w^2) every term is of order 1: the dense
    // solver's round-off is then relative to the cluster's own frequency.
    double w_c = 0.0;
    for (int j : members) w_c += w2(j);
    w_c = std::sqrt(w_c / static_cast<double>(s));
    const Eigen::MatrixXcd Mp = Y.transpose() * Y, Dp = Y.transpose() * DY / w_c,
                           Kp = Y.transpose() * ((w2 / (w_c * w_c)).cast<cplx>().asDiagonal() * Y);
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(Mp);
    if (!(lu.rcond() > 1e-8)) return false;
    Eigen::MatrixXcd L = Eigen::MatrixXcd::Zero(2 * s, 2 * s);
    L.topRightCorner(s, s).setIdentity();
    L.bottomLeftCorner(s, s) = -lu.solve(Kp);
    L.bottomRightCorner(s, s) = -lu.solve(Dp);
    const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(L);
    if (es.info() != Eigen::Success) return false;
    std::vector<Eigen::Index> order(2 * s);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](Eigen::Index a, Eigen::Index b) { return es.eigenvalues()(a).imag() > es.eigenvalues()(b).imag(); });
    order.resize(s);
    std::sort(order.begin(), order.end(),
              [&](Eigen::Index a, Eigen::Index b) { return es.eigenvalues()(a).imag() < es.eigenvalues()(b).imag(); });
    for (Eigen::Index i = 0; i < s; ++i) {
        const cplx mu = w_c * es.eigenvalues()(order[i]);
        if (!(mu.imag() > 0.0)) return false;
        Eigen::VectorXcd x = Y * es.eigenvectors().col(order[i]).head(s);
        Eigen::Index peak = members[0];
        for (int j : members)
            if (std::abs(x(j)) > std::abs(x(peak))) peak = j;
        if (!(std::abs(x(peak)) > 0.0)) return false;
        x /= x(peak);
        Xr.col(members[i]) = x.real(), Xi.col(members[i]) = x.imag();
        lambda(members[i]) = mu;
    }
    return true;
}
}  // namespace

bool underdamped_modes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, double tolerance, Eigen::VectorXcd& lambda,
                       Eigen::MatrixXcd& shapes) {
    FactoredModes modes;
    if (!underdamped_modes(K, C, tolerance, modes)) return false;
    lambda = std::move(modes.lambda);
    shapes.resize(modes.U.rows(), modes.U.cols());
    shapes.real() = modes.U * modes.X_re;
    shapes.imag() = modes.U * modes.X_im;
    return true;
}

bool underdamped_modes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, double tolerance, FactoredModes& modes) {
    const Eigen::Index n = K.rows();
    if (n == 0) return false;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> undamped(K);
    if (undamped.info() != Eigen::Success) return false;
    const Eigen::VectorXd& w2 = undamped.eigenvalues();
    const Eigen::MatrixXd& U = undamped.eigenvectors();
    if (!(w2.minCoeff() > 0.0)) return false;  // a free body or unstable: the general solver says so
    // D = U^T C U by the small-product kernel (Eigen's general product costs more at this size).
    Eigen::MatrixXd CU(n, n), D(n, n);
    small::gemm(CU, C, U);
    small::gemm(D, U.transpose(), CU);
    Eigen::VectorXcd& lambda = modes.lambda;
    const Eigen::VectorXd d = D.diagonal();
    lambda.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
        const double discriminant = w2(k) - 0.25 * d(k) * d(k);
        if (!(discriminant > 0.0)) return false;  // overdamped in its own coordinate
        lambda(k) = cplx(-0.5 * d(k), std::sqrt(discriminant));
    }
    const Clusters clusters = find_clusters(D, w2, lambda);
    for (const auto& m : clusters.members)
        if (static_cast<int>(m.size()) > kMaxCluster) return false;
    const Eigen::VectorXd row_size = D.cwiseAbs().rowwise().sum();

    // The shapes X and D X as real and imaginary parts: the products stay real.
    Eigen::MatrixXd& Xr = modes.X_re;
    Eigen::MatrixXd& Xi = modes.X_im;
    Xr.setIdentity(n, n), Xi.setZero(n, n);
    Eigen::MatrixXd Wr = D, Wi = Eigen::MatrixXd::Zero(n, n);
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
        // Jacobi sweep: row j of column k from the others (rows inside k's cluster are Ritz's).
        // In real arithmetic (std::complex's products check for NaN at every step):
        // x_j = -l off_j conj(den_j) / |den_j|^2, off_j = (D x)_j - d_j x_j, den_j = l^2 + l d_j + w_j^2.
        for (Eigen::Index k = 0; k < n; ++k) {
            const double lr = lambda(k).real(), li = lambda(k).imag();
            const double l2r = lr * lr - li * li, l2i = 2.0 * lr * li;
            const int ck = clusters.of[k];
            double* xr = Xr.col(k).data();
            double* xi = Xi.col(k).data();
            const double* wr = Wr.col(k).data();
            const double* wi = Wi.col(k).data();
            for (Eigen::Index j = 0; j < n; ++j) {
                if (j == k && ck < 0) continue;
                if (ck >= 0 && clusters.of[j] == ck) continue;
                const double offr = wr[j] - d(j) * xr[j], offi = wi[j] - d(j) * xi[j];
                const double denr = l2r + lr * d(j) + w2(j), deni = l2i + li * d(j);
                const double nr = li * offi - lr * offr, ni = -(lr * offi + li * offr);
                const double inverse = 1.0 / (denr * denr + deni * deni);
                xr[j] = (nr * denr + ni * deni) * inverse, xi[j] = (ni * denr - nr * deni) * inverse;
            }
        }
        small::gemm(Wr, D, Xr);
        small::gemm(Wi, D, Xi);
        // lambda from x^T Q(lambda) x = 0: a lambda^2 + b lambda + c.
        for (Eigen::Index k = 0; k < n; ++k) {
            if (clusters.of[k] >= 0) continue;
            double ar = 0.0, ai = 0.0, br = 0.0, bi = 0.0, cr = 0.0, ci = 0.0;
            for (Eigen::Index j = 0; j < n; ++j) {
                const double xr = Xr(j, k), xi = Xi(j, k), xxr = xr * xr - xi * xi, xxi = 2.0 * xr * xi;
                ar += xxr, ai += xxi;
                br += xr * Wr(j, k) - xi * Wi(j, k), bi += xr * Wi(j, k) + xi * Wr(j, k);
                cr += w2(j) * xxr, ci += w2(j) * xxi;
            }
            lambda(k) = nearest_root(cplx(ar, ai), cplx(br, bi), cplx(cr, ci), lambda(k));
        }
        for (const auto& members : clusters.members) {
            if (!ritz_step(members, w2, Xr, Xi, Wr, Wi, lambda)) return false;
            for (int k : members) {
                small::gemv(D, Xr.col(k).data(), Wr.col(k).data());
                small::gemv(D, Xi.col(k).data(), Wi.col(k).data());
            }
        }
        // Residual row by row against the size of its terms (squared: no library abs).
        double worst = 0.0;
        for (Eigen::Index k = 0; k < n && worst <= tolerance * tolerance; ++k) {
            const double lr = lambda(k).real(), li = lambda(k).imag();
            const double l2r = lr * lr - li * li, l2i = 2.0 * lr * li, l_norm = lr * lr + li * li;
            const double l_abs = std::sqrt(l_norm);
            double size = 0.0;
            for (Eigen::Index j = 0; j < n; ++j) size = std::max(size, Xr(j, k) * Xr(j, k) + Xi(j, k) * Xi(j, k));
            for (Eigen::Index j = 0; j < n; ++j) {
                // r = (l^2 + w_j^2) x_j + l (D x)_j
                const double pr = l2r + w2(j), xr = Xr(j, k), xi = Xi(j, k), wr = Wr(j, k), wi = Wi(j, k);
                const double rr = pr * xr - l2i * xi + lr * wr - li * wi, ri = pr * xi + l2i * xr + lr * wi + li * wr;
                const double scale = l_norm + w2(j) + l_abs * row_size(j);
                worst = std::max(worst, (rr * rr + ri * ri) / (scale * scale * size));
            }
        }
        if (!std::isfinite(worst)) return false;
        if (worst <= tolerance * tolerance) {
            modes.U = U;
            return true;
        }
    }
    return false;
}

}  // namespace coilspring::detail
