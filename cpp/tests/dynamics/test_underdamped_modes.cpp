// The undamped-mode path for the contact states (underdamped_modes.hpp) against Eigen's dense
// EigenSolver on the first-order state matrix of the same system.
#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <complex>
#include <random>
#include <vector>

#include "dynamics/underdamped_modes.hpp"

using namespace coilspring::detail;
namespace {
using cplx = std::complex<double>;

// n masses in a line between fixed ends, springs k, modal damping zeta in every open-chain mode
// (C = M Phi diag(2 zeta w) Phi^T M: not proportional once contacts stiffen K), equal masses:
// a chain symmetric end to end, whose mirror contacts give modes of nearly equal frequency.
struct Chain {
    Eigen::MatrixXd M, K, C;
    std::vector<Eigen::VectorXd> contacts;  // a_i: the gap between masses i-1 and i (ends fixed)
    double kN = 0.0;
};

Chain chain(int n, double zeta) {
    Chain c;
    const double k = 1.8e7, m = 0.2;
    c.M = Eigen::MatrixXd::Zero(n, n), c.K = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) c.M(i, i) = m, c.K(i, i) = 2.0 * k;
    for (int i = 0; i + 1 < n; ++i) c.K(i, i + 1) = c.K(i + 1, i) = -k;
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> open(c.K, c.M);
    const Eigen::MatrixXd MPhi = c.M * open.eigenvectors();
    c.C = MPhi * (2.0 * zeta * open.eigenvalues().cwiseSqrt()).asDiagonal() * MPhi.transpose();
    for (int i = 0; i <= n; ++i) {
        Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
        if (i < n) a(i) += 1.0;
        if (i > 0) a(i - 1) -= 1.0;
        c.contacts.push_back(a);
    }
    c.kN = 50.0 * k;
    return c;
}

// The mass-normalised stiffness with the contacts in `closed` closed, and the damping: M^-1/2 X M^-1/2 (M diagonal).
Eigen::MatrixXd normalised(const Chain& c, const Eigen::MatrixXd& X) {
    const Eigen::VectorXd s = c.M.diagonal().cwiseSqrt().cwiseInverse();
    return s.asDiagonal() * X * s.asDiagonal();
}

Eigen::MatrixXd closed_stiffness(const Chain& c, const std::vector<int>& closed) {
    Eigen::MatrixXd K = c.K;
    for (int i : closed) K += c.kN * c.contacts[i] * c.contacts[i].transpose();
    return normalised(c, K);
}

// Row by row, |(lambda^2 + lambda C + K) x|_j against (|lambda|^2 + |lambda| |C|_j + |K|_j) |x|_inf:
// the measure underdamped_modes converges on.
double worst_residual(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::VectorXcd& lambda,
                      const Eigen::MatrixXcd& X) {
    double worst = 0.0;
    for (Eigen::Index k = 0; k < lambda.size(); ++k) {
        const cplx l = lambda(k);
        const Eigen::VectorXcd r = (l * l) * X.col(k) + l * (C.cast<cplx>() * X.col(k)) + K.cast<cplx>() * X.col(k);
        const double size = X.col(k).cwiseAbs().maxCoeff();
        for (Eigen::Index j = 0; j < r.size(); ++j) {
            const double scale = std::norm(l) + std::abs(l) * C.row(j).cwiseAbs().sum() + K.row(j).cwiseAbs().sum();
            worst = std::max(worst, std::abs(r(j)) / (scale * size));
        }
    }
    return worst;
}

// Eigenvalues with Im > 0 of [[0, I], [-K, -C]] (mass-normalised) by the dense solver, on the
// matrix balanced by diag(w I, I) as modal_states.cpp does (unbalanced, 1e9 stands against 1).
Eigen::VectorXcd dense_upper(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C) {
    const Eigen::Index n = K.rows();
    const double w = std::sqrt(K.diagonal().maxCoeff());
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    A.topRightCorner(n, n).setIdentity() *= w;
    A.bottomLeftCorner(n, n) = -K / w;
    A.bottomRightCorner(n, n) = -C;
    const Eigen::VectorXcd all = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    std::vector<cplx> upper;
    for (Eigen::Index i = 0; i < all.size(); ++i)
        if (all(i).imag() > 0.0) upper.push_back(all(i));
    return Eigen::Map<Eigen::VectorXcd>(upper.data(), static_cast<Eigen::Index>(upper.size()));
}

// Largest distance from a value of `a` to the nearest of `b`, relative to its modulus.
double worst_match(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
    double worst = 0.0;
    for (Eigen::Index i = 0; i < a.size(); ++i) {
        double nearest = 1e300;
        for (Eigen::Index j = 0; j < b.size(); ++j) nearest = std::min(nearest, std::abs(a(i) - b(j)));
        worst = std::max(worst, nearest / std::abs(a(i)));
    }
    return worst;
}
}  // namespace

TEST_CASE("underdamped modes: a chain's contact states as the dense solver has them", "[dynamics][underdamped]") {
    const Chain c = chain(18, 0.005);
    const Eigen::MatrixXd C = normalised(c, c.C);
    // Open; one contact; the same contact mode at two contacts far apart (nearly equal
    // frequencies: solved as a cluster); mirror pairs; neighbours closed together; and random sets.
    std::vector<std::vector<int>> cases = {{}, {0}, {9}, {3, 12}, {2, 16}, {0, 18}, {4, 5, 15, 16}, {2, 6, 7, 17}, {1, 8, 15}};
    std::mt19937 rng(7);
    for (int r = 0; r < 30; ++r) {
        std::vector<int> closed;
        for (int i = 0; i < 19; ++i)
            if (rng() % 5 == 0) closed.push_back(i);
        cases.push_back(closed);
    }
    for (const auto& closed : cases) {
        INFO("closed contacts: " << Eigen::Map<const Eigen::VectorXi>(closed.data(), static_cast<Eigen::Index>(closed.size())).transpose());
        const Eigen::MatrixXd K = closed_stiffness(c, closed);
        Eigen::VectorXcd lambda;
        Eigen::MatrixXcd X;
        REQUIRE(underdamped_modes(K, C, 1e-14, lambda, X));
        REQUIRE(lambda.size() == 18);
        // The convergence test recomputed from the original matrices: its own round-off (n eps of
        // the terms) on top of the 1e-14 converged to.
        CHECK(worst_residual(K, C, lambda, X) < 1e-13);
        // The same eigenvalues as the dense solver, one to one: both are backward stable, so they
        // agree to a few hundred round-offs of the largest |lambda| (well-separated, nearly normal modes).
        const Eigen::VectorXcd dense = dense_upper(K, C);
        REQUIRE(dense.size() == 18);
        const double largest = dense.cwiseAbs().maxCoeff();
        CHECK(worst_match(lambda, dense) * lambda.cwiseAbs().minCoeff() < 1e-12 * largest);
        CHECK(worst_match(dense, lambda) * dense.cwiseAbs().minCoeff() < 1e-12 * largest);
        // Distinct modes: no two columns found the same one.
        double closest = 1e300;
        for (Eigen::Index i = 0; i < 18; ++i)
            for (Eigen::Index j = i + 1; j < 18; ++j) closest = std::min(closest, std::abs(lambda(i) - lambda(j)));
        CHECK(closest > 1e-9 * largest);
    }
}

TEST_CASE("underdamped modes: refused where the path does not apply", "[dynamics][underdamped]") {
    Eigen::VectorXcd lambda;
    Eigen::MatrixXcd X;
    SECTION("a mode overdamped in its own coordinate") {
        const Chain c = chain(6, 1.5);
        CHECK_FALSE(underdamped_modes(closed_stiffness(c, {}), normalised(c, c.C), 1e-14, lambda, X));
    }
    SECTION("a free body: K singular") {
        Eigen::MatrixXd K(2, 2);
        K << 1e6, -1e6, -1e6, 1e6;
        CHECK_FALSE(underdamped_modes(K, 1e-3 * K, 1e-14, lambda, X));
    }
    SECTION("nothing to solve") {
        CHECK_FALSE(underdamped_modes(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 0), 1e-14, lambda, X));
    }
}
