// Craig-Bampton reduction against systems whose full-order answers are known exactly.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "coilspring/modal/craig_bampton.hpp"
#include "coilspring/common/errors.hpp"
#include "modal/spring_mass_chain.hpp"
#include "tolerances.hpp"

using namespace coilspring;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Fixed-fixed chain with n-2 moving masses: w_j = 2 sqrt(k/m) sin(j pi / (2 (n-1))).
double fixed_fixed_hz(int n, double k, double m, int j) {
    return 2.0 * std::sqrt(k / m) * std::sin(j * kPi / (2.0 * (n - 1))) / (2 * kPi);
}

// Dense generalized eigenvalues of the matrices restricted to `keep`.
Eigen::VectorXd dense_frequencies(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M, const std::vector<int>& keep) {
    const int m = static_cast<int>(keep.size());
    Eigen::MatrixXd k(m, m), mm(m, m);
    for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b) {
            k(a, b) = K(keep[a], keep[b]);
            mm(a, b) = M(keep[a], keep[b]);
        }
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(k, mm);
    return es.eigenvalues().cwiseMax(0.0).cwiseSqrt() / (2 * kPi);
}

std::vector<int> range(int begin, int end) {
    std::vector<int> r;
    for (int i = begin; i < end; ++i) r.push_back(i);
    return r;
}
}  // namespace

TEST_CASE("CB of a chain: exact static condensation and fixed-interface frequencies", "[craig-bampton]") {
    const int n = 41;
    const double k = 1e6, m = 0.5;
    const SpringMassChain c = spring_mass_chain(n, k, m);
    CraigBamptonOptions o;
    o.max_frequency_hz = 0.0;
    o.mode_count = 10;  // dense path (39 interior DOFs)
    const auto r = craig_bampton(c.K, c.M, {0, n - 1}, o);
    REQUIRE(r.boundary_count() == 2);
    REQUIRE(r.mode_count() == 10);
    // Series springs: k / (n - 1) between the two ends.
    const double ke = k / (n - 1);
    CHECK(r.stiffness(0, 0) == Approx(ke).epsilon(1e-12));
    CHECK(r.stiffness(0, 1) == Approx(-ke).epsilon(1e-12));
    CHECK(r.stiffness(1, 1) == Approx(ke).epsilon(1e-12));
    for (int j = 0; j < 10; ++j) CHECK(r.frequencies_hz(j) == Approx(fixed_fixed_hz(n, k, m, j + 1)).epsilon(test::frequency_tolerance()));
    // Constraint modes of a chain are linear interpolations between the ends.
    for (int i = 0; i < n; ++i) {
        CHECK(r.basis(i, 0) == Approx(1.0 - double(i) / (n - 1)).margin(1e-12));
        CHECK(r.basis(i, 1) == Approx(double(i) / (n - 1)).margin(1e-12));
    }
    // Rigid translation carries the total mass; modal block is the identity.
    CHECK(r.mass.topLeftCorner(2, 2).sum() == Approx(n * m).epsilon(1e-12));
    CHECK((r.mass.bottomRightCorner(10, 10) - Eigen::MatrixXd::Identity(10, 10)).norm() < 1e-12);
    // K_hat is Phi^T K Phi (the coupling block vanishes), M_hat is Phi^T M Phi.
    const Eigen::MatrixXd Kd(c.K), Md(c.M);
    const Eigen::MatrixXd KPP = r.basis.transpose() * Kd * r.basis;
    CHECK((KPP - r.stiffness).norm() < 1e-8 * r.stiffness.norm());
    CHECK((r.basis.transpose() * Md * r.basis - r.mass).norm() < 1e-12 * r.mass.norm());
}

TEST_CASE("CB with every interior mode reproduces the full model under any boundary condition", "[craig-bampton]") {
    const int n = 30;
    const SpringMassChain c = spring_mass_chain(n, 2e5, 0.1);
    CraigBamptonOptions o;
    o.max_frequency_hz = 0.0;
    o.mode_count = n - 2;
    const auto r = craig_bampton(c.K, c.M, {0, n - 1}, o);
    const Eigen::MatrixXd Kd(c.K), Md(c.M);
    // Bottom fixed, top free: reduced coordinates 1.. (top boundary + modes) vs full DOFs 1..n-1.
    const Eigen::VectorXd full = dense_frequencies(Kd, Md, range(1, n));
    const Eigen::VectorXd red = dense_frequencies(r.stiffness, r.mass, range(1, r.size()));
    REQUIRE(full.size() == red.size());
    for (int j = 0; j < full.size(); ++j) CHECK(red(j) == Approx(full(j)).epsilon(1e-9));
}

TEST_CASE("CB truncated at a cutoff: a different boundary condition within 1 % up to half the cutoff",
          "[craig-bampton]") {
    // Sparse path (interior larger than the dense limit): shift-invert Lanczos on CHOLMOD.
    const int n = 402;
    const double k = 1e8, m = 0.02;  // fixed-fixed f_j ~ 88 j Hz for small j
    const SpringMassChain c = spring_mass_chain(n, k, m);
    CraigBamptonOptions o;
    o.max_frequency_hz = 1000.0;
    const auto r = craig_bampton(c.K, c.M, {0, n - 1}, o);
    REQUIRE(r.mode_count() >= 5);
    for (int j = 0; j < r.mode_count(); ++j) {
        CHECK(r.frequencies_hz(j) == Approx(fixed_fixed_hz(n, k, m, j + 1)).epsilon(1e-8));
        CHECK(r.frequencies_hz(j) < 1000.0);
    }
    CHECK(fixed_fixed_hz(n, k, m, int(r.mode_count()) + 1) > 1000.0);  // none missing below the cutoff
    CHECK(r.stiffness(1, 1) == Approx(k / (n - 1)).epsilon(1e-10));
    // Fixed-free chain (top interface released): full vs reduced below 500 Hz.
    const Eigen::MatrixXd Kd(c.K), Md(c.M);
    const Eigen::VectorXd full = dense_frequencies(Kd, Md, range(1, n));
    const Eigen::VectorXd red = dense_frequencies(r.stiffness, r.mass, range(1, r.size()));
    int compared = 0;
    for (int j = 0; j < red.size() && full(j) < 500.0; ++j, ++compared) {
        CHECK(std::abs(red(j) / full(j) - 1.0) < 0.01);
        CHECK(red(j) >= full(j) * (1 - 1e-10));  // Rayleigh-Ritz: the reduced model is stiffer
    }
    CHECK(compared >= 4);
}

TEST_CASE("CB fixed DOFs and Guyan condensation", "[craig-bampton]") {
    const int n = 11;
    const SpringMassChain c = spring_mass_chain(n, 1000.0, 1.0);
    CraigBamptonOptions o;
    o.max_frequency_hz = 0.0;  // no modes: static condensation only
    o.fixed = {0};
    const auto r = craig_bampton(c.K, c.M, {n - 1}, o);
    REQUIRE(r.size() == 1);
    CHECK(r.stiffness(0, 0) == Approx(100.0).epsilon(1e-12));
    CHECK(r.basis(0, 0) == 0.0);
    CHECK(r.basis(5, 0) == Approx(0.5).epsilon(1e-12));
    CHECK(r.interior.size() == std::size_t(n - 2));
}

TEST_CASE("diagonalise gives a mass-orthonormal modal form", "[craig-bampton]") {
    const int n = 20;
    const SpringMassChain c = spring_mass_chain(n, 1e4, 0.3);
    CraigBamptonOptions o;
    o.max_frequency_hz = 0.0;
    o.mode_count = 6;
    const auto r = craig_bampton(c.K, c.M, {0, n - 1}, o);
    const std::vector<int> free = range(1, int(r.size()));  // bottom held, top and modes free
    const ModalTransform t = diagonalise(r.mass, r.stiffness, free);
    Eigen::MatrixXd Mf(free.size(), free.size()), Kf(free.size(), free.size());
    for (std::size_t a = 0; a < free.size(); ++a)
        for (std::size_t b = 0; b < free.size(); ++b) {
            Mf(a, b) = r.mass(free[a], free[b]);
            Kf(a, b) = r.stiffness(free[a], free[b]);
        }
    const Eigen::MatrixXd I = t.transform.transpose() * Mf * t.transform;
    const Eigen::MatrixXd L = t.transform.transpose() * Kf * t.transform;
    CHECK((I - Eigen::MatrixXd::Identity(I.rows(), I.cols())).norm() < 1e-10);
    CHECK((L - Eigen::MatrixXd(t.eigenvalues.asDiagonal())).norm() < 1e-9 * t.eigenvalues.maxCoeff());
}

TEST_CASE("CB rejects bad input with the parameter's name", "[craig-bampton]") {
    const SpringMassChain c = spring_mass_chain(10, 1.0, 1.0);
    using Catch::Matchers::Contains;
    CHECK_THROWS_WITH(craig_bampton(c.K, c.M, {}), Contains("boundary"));
    CHECK_THROWS_WITH(craig_bampton(c.K, c.M, {0, 10}), Contains("boundary") && Contains("outside"));
    CHECK_THROWS_WITH(craig_bampton(c.K, c.M, {0, 0}), Contains("twice"));
    CraigBamptonOptions o;
    o.mode_count = -1;
    CHECK_THROWS_WITH(craig_bampton(c.K, c.M, {0}, o), Contains("mode_count"));
    o = {};
    o.max_frequency_hz = std::nan("");
    CHECK_THROWS_WITH(craig_bampton(c.K, c.M, {0}, o), Contains("max_frequency_hz"));
    o = {};
    o.fixed = {0};
    CHECK_THROWS_WITH(craig_bampton(c.K, c.M, {0}, o), Contains("fixed"));
    SparseMatrix small(3, 3);
    CHECK_THROWS_AS(craig_bampton(small, c.M, {0}), InvalidParameter);
    // A chain held at one interior point only floats: K_ii is singular -> SolverError.
    SpringMassChain two = spring_mass_chain(10, 1.0, 1.0);
    two.K.coeffRef(4, 5) = 0.0;
    two.K.coeffRef(5, 4) = 0.0;
    two.K.coeffRef(4, 4) -= 1.0;
    two.K.coeffRef(5, 5) -= 1.0;  // cut the chain between 4 and 5: DOFs 5..9 float
    CHECK_THROWS_AS(craig_bampton(two.K, two.M, {0}), SolverError);
    CHECK_THROWS_WITH(diagonalise(Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(2, 2), {2}),
                      Contains("free"));
}

TEST_CASE("CB progress callback can cancel", "[craig-bampton]") {
    const SpringMassChain c = spring_mass_chain(10, 1.0, 1.0);
    int calls = 0;
    ProgressCallback stop = [&calls](double, const std::string&) { return ++calls < 2; };
    CHECK_THROWS_AS(craig_bampton(c.K, c.M, {0, 9}, {}, stop), Cancelled);
}

TEST_CASE("CB from blocks equals CB from the whole matrices; a bad partition falls back", "[craig-bampton]") {
    using Catch::Matchers::Contains;
    const int n = 400;  // Lanczos path (interior above the dense limit)
    const double k = 1e6, m = 0.5;
    const SpringMassChain c = spring_mass_chain(n, k, m);
    CraigBamptonOptions o;
    o.max_frequency_hz = 2.0 * fixed_fixed_hz(n, k, m, 12);
    const auto whole = craig_bampton(c.K, c.M, {0, n - 1}, o);
    // Blocks: interior 1..n-2, boundary {0, n-1}; K_ii given with both triangles.
    const std::vector<int> interior = range(1, n - 1), boundary = {0, n - 1};
    const Eigen::MatrixXd Kd(c.K), Md(c.M);
    auto sub = [&](const Eigen::MatrixXd& A, const std::vector<int>& r, const std::vector<int>& cl) {
        Eigen::MatrixXd B(r.size(), cl.size());
        for (std::size_t a = 0; a < r.size(); ++a)
            for (std::size_t b = 0; b < cl.size(); ++b) B(a, b) = A(r[a], cl[b]);
        return B;
    };
    // A "partition" that does not separate (every interior DOF on side 0 except one on side 1
    // next to it): refused by the factorization, which then splits by METIS or not at all.
    o.partition.assign(n, 0);
    o.partition[n / 2] = 1;
    const auto blocks = craig_bampton_blocks(sub(Kd, interior, interior).sparseView(), sub(Md, interior, interior).sparseView(),
                                             sub(Kd, interior, boundary).sparseView(), sub(Md, interior, boundary).sparseView(),
                                             sub(Kd, boundary, boundary), sub(Md, boundary, boundary), interior, boundary, n,
                                             o);
    CHECK_FALSE(blocks.partition_used);
    REQUIRE(blocks.size() == whole.size());
    REQUIRE(whole.mode_count() >= 12);
    CHECK((blocks.stiffness - whole.stiffness).cwiseAbs().maxCoeff() < 1e-9 * whole.stiffness.cwiseAbs().maxCoeff());
    CHECK((blocks.mass - whole.mass).cwiseAbs().maxCoeff() < 1e-9 * whole.mass.cwiseAbs().maxCoeff());
    for (int j = 0; j < whole.mode_count(); ++j)
        CHECK(blocks.frequencies_hz(j) == Approx(whole.frequencies_hz(j)).epsilon(1e-10));
    // The static columns (constraint modes) are the same; modal columns up to sign.
    CHECK((blocks.basis.leftCols(2) - whole.basis.leftCols(2)).cwiseAbs().maxCoeff() < 1e-10);
    // Every mode below the cutoff, although more lie below it (about 24) than the first Lanczos
    // request (16) asks for, and none above.
    for (int j = 0; j < whole.mode_count(); ++j)
        CHECK(whole.frequencies_hz(j) == Approx(fixed_fixed_hz(n, k, m, j + 1)).epsilon(1e-8));
    CHECK(whole.frequencies_hz(whole.mode_count() - 1) <= o.max_frequency_hz);
    CHECK(fixed_fixed_hz(n, k, m, static_cast<int>(whole.mode_count()) + 1) > o.max_frequency_hz);
    // Bad block input.
    CHECK_THROWS_WITH(craig_bampton_blocks(c.K, c.M, c.K, c.M, Kd, Md, interior, boundary, n),
                      Contains("sizes"));
    o.partition = {0, 1};
    CHECK_THROWS_WITH(craig_bampton(c.K, c.M, {0, n - 1}, o), Contains("partition"));
}
