// The reachable subspace of the exact integrator (reachable_subspace.hpp) on systems whose
// unreachable part is known by construction.
#include <catch2/catch.hpp>
#include <Eigen/Dense>

#include "dynamics/reachable_subspace.hpp"

using namespace coilspring::detail;

namespace {
// Two decoupled damped oscillators per block, in first-order form: block b (4 states) is
// [[0, I], [-diag(w^2), -diag(2 zeta w)]] with its own frequencies.
Eigen::MatrixXd two_blocks() {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(8, 8);
    const double w[4] = {3.0, 7.0, 11.0, 17.0};
    for (int b = 0; b < 2; ++b)
        for (int i = 0; i < 2; ++i) {
            const int q = 4 * b + i, v = q + 2;
            const double wi = w[2 * b + i];
            A(q, v) = 1.0, A(v, q) = -wi * wi, A(v, v) = -0.02 * wi;
        }
    return A;
}
}  // namespace

TEST_CASE("reachable subspace: forcing in one block reaches that block only", "[dynamics][reach]") {
    const Eigen::MatrixXd A = two_blocks();
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(8, 1);
    S(2, 0) = 1.0, S(3, 0) = 0.5;  // velocity rows of the first block
    ReachableSubspace r;
    REQUIRE(reachable_subspace(A, S, 8, 1e-9, r));
    REQUIRE(r.Q.cols() == 4);
    // Orthonormal, inside the first block, invariant: A Q = Q H to round-off.
    CHECK((r.Q.transpose() * r.Q - Eigen::MatrixXd::Identity(4, 4)).norm() < 1e-13);
    CHECK(r.Q.bottomRows(4).norm() < 1e-14);
    CHECK((A * r.Q - r.Q * r.H).norm() < 1e-12 * A.norm());
    // H has the first block's eigenvalues.
    Eigen::EigenSolver<Eigen::MatrixXd> whole(A.topLeftCorner(4, 4)), part(r.H);
    for (int i = 0; i < 4; ++i) {
        double nearest = 1e300;
        for (int j = 0; j < 4; ++j) nearest = std::min(nearest, std::abs(part.eigenvalues()(j) - whole.eigenvalues()(i)));
        CHECK(nearest < 1e-12 * 17.0 * 17.0);
    }
}

TEST_CASE("reachable subspace: refused when it would pass the allowed dimension", "[dynamics][reach]") {
    const Eigen::MatrixXd A = two_blocks();
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(8, 1);
    S(2, 0) = S(3, 0) = S(6, 0) = S(7, 0) = 1.0;  // every oscillator (distinct frequencies): all 8 states
    ReachableSubspace r;
    CHECK_FALSE(reachable_subspace(A, S, 4, 1e-9, r));
    REQUIRE(reachable_subspace(A, S, 8, 1e-9, r));
    CHECK(r.Q.cols() == 8);
}

TEST_CASE("reachable subspace: identical oscillators in parallel leave their difference at rest", "[dynamics][reach]") {
    // Two identical oscillators (states q1, q2, v1, v2) driven by the same force: q1 - q2 is never excited.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4);
    A(0, 2) = A(1, 3) = 1.0;
    A(2, 0) = A(3, 1) = -25.0;
    A(2, 2) = A(3, 3) = -0.1;
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(4, 1);
    S(2, 0) = S(3, 0) = 1.0;
    ReachableSubspace r;
    REQUIRE(reachable_subspace(A, S, 4, 1e-9, r));
    REQUIRE(r.Q.cols() == 2);
    Eigen::Vector4d difference(1.0, -1.0, 0.0, 0.0), rate(0.0, 0.0, 1.0, -1.0);
    CHECK((r.Q.transpose() * difference).norm() < 1e-14);
    CHECK((r.Q.transpose() * rate).norm() < 1e-14);
}
