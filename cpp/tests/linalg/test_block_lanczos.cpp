// Block shift-invert Lanczos (block_lanczos.hpp) and its use in solve_eigen, against dense
// generalized eigen-decompositions (Eigen) and against the Spectra path.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "coilspring/linalg/block_lanczos.hpp"
#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"
#include "coilspring/linalg/symmetric_product.hpp"
#include "tolerances.hpp"

using namespace coilspring;

namespace {
constexpr double kTwoPi = 6.28318530717958647692;

// A random sparse SPD pair on an L x W grid (a strip, like the wire of a spring: a long
// structure whose low spectrum grows ~ k^2): K = grid stencil with random positive couplings and
// a small random grounding, M = random SPD "mass" with neighbour couplings.
struct Pair {
    SparseMatrix K, M;
};

Pair random_pair(int L, unsigned seed, int W = 4) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.5, 1.5);
    const int n = L * W;
    std::vector<Eigen::Triplet<double>> tk, tm;
    Eigen::VectorXd kd = Eigen::VectorXd::Zero(n), md = Eigen::VectorXd::Zero(n);
    auto id = [W](int i, int j) { return i * W + j; };
    auto couple = [&](int a, int b) {
        const double k = u(rng), m = 0.1 * u(rng);
        tk.emplace_back(a, b, -k), tk.emplace_back(b, a, -k);
        tm.emplace_back(a, b, m), tm.emplace_back(b, a, m);
        kd(a) += k, kd(b) += k, md(a) += m, md(b) += m;
    };
    for (int i = 0; i < L; ++i)
        for (int j = 0; j < W; ++j) {
            if (i + 1 < L) couple(id(i, j), id(i + 1, j));
            if (j + 1 < W) couple(id(i, j), id(i, j + 1));
        }
    for (int a = 0; a < n; ++a) {
        tk.emplace_back(a, a, kd(a) + 0.01 * u(rng));  // grounded: K positive definite
        tm.emplace_back(a, a, md(a) + u(rng));
    }
    Pair p;
    p.K.resize(n, n);
    p.M.resize(n, n);
    p.K.setFromTriplets(tk.begin(), tk.end());
    p.M.setFromTriplets(tm.begin(), tm.end());
    return p;
}

Eigen::VectorXd dense_eigenvalues(const SparseMatrix& K, const SparseMatrix& M) {
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(K), Eigen::MatrixXd(M)};
    REQUIRE(es.info() == Eigen::Success);
    return es.eigenvalues();
}

double m_orthonormality_error(const Eigen::MatrixXd& X, const SparseMatrix& M) {
    const Eigen::MatrixXd G = X.transpose() * (M * X);
    return (G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff();
}

double hz(double lambda) { return std::sqrt(lambda) / kTwoPi; }

EigenRequest block_request(int count, int block_size = 0) {
    EigenRequest r;
    r.count = count;
    r.method = EigenRequest::Method::block_lanczos;
    r.block_size = block_size;
    return r;
}

// Block Lanczos on a CHOLMOD factorization of K (sigma = 0), basis up to 200 vectors.
BlockLanczosResult lanczos_on(const SparseMatrix& K, const SparseMatrix& M, int count, int block) {
    const CholmodSolver solver(K);
    BlockLanczosRequest r;
    r.count = count;
    r.block_size = block;
    r.max_basis = 200;
    return block_shift_invert_lanczos([&](const Eigen::MatrixXd& B) { return solver.solve(B); },
                                      [&](const Eigen::MatrixXd& X) { return symmetric_product(M, X); },
                                      static_cast<int>(K.rows()), r);
}
}  // namespace

TEST_CASE("symmetric_product uses the lower triangle, as selfadjointView<Lower>", "[block-lanczos]") {
    const Pair p = random_pair(40, 3);
    const Eigen::MatrixXd X = Eigen::MatrixXd::Random(p.K.rows(), 5);
    const SparseMatrix lower = p.K.triangularView<Eigen::Lower>();
    const Eigen::MatrixXd ref = p.K.selfadjointView<Eigen::Lower>() * X;
    CHECK((symmetric_product(p.K, X) - ref).norm() < 1e-13 * ref.norm());
    CHECK((symmetric_product(lower, X) - ref).norm() < 1e-13 * ref.norm());
    SparseMatrix garbage_upper = p.K;  // entries above the diagonal are ignored
    for (int c = 0; c < garbage_upper.outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(garbage_upper, c); it; ++it)
            if (it.row() < c) it.valueRef() = 1e6;
    CHECK((symmetric_product(garbage_upper, X) - ref).norm() < 1e-13 * ref.norm());
    CHECK_THROWS_AS(symmetric_product(p.K, Eigen::MatrixXd::Ones(3, 2)), InvalidParameter);
}

TEST_CASE("symmetric_product is right on threads, and when OpenMP gives fewer than asked", "[block-lanczos]") {
    const Pair p = random_pair(2000, 4);  // 8000 rows: large enough for the threaded path
    const Eigen::MatrixXd X = Eigen::MatrixXd::Random(p.K.rows(), 6);
    const Eigen::MatrixXd ref = p.K.selfadjointView<Eigen::Lower>() * X;
    const int saved = Eigen::nbThreads();
    Eigen::setNbThreads(2);
    CHECK((symmetric_product(p.K, X) - ref).norm() < 1e-13 * ref.norm());
    // Inside a parallel region (nested parallelism off) the team has one thread, though
    // Eigen::nbThreads() still says 2: every column must still be done.
    double worst = 0.0;
#pragma omp parallel num_threads(2) reduction(max : worst)
    worst = std::max(worst, (symmetric_product(p.K, X) - ref).norm() / ref.norm());
    Eigen::setNbThreads(saved);
    CHECK(worst < 1e-13);
}

TEST_CASE("block Lanczos: first modes of a random sparse pair equal the dense solution", "[block-lanczos]") {
    const Pair p = random_pair(100, 7);  // n = 400
    const Eigen::VectorXd exact = dense_eigenvalues(p.K, p.M);
    for (int block : {2, 3, 8, 16}) {
        INFO("block size " << block);
        const EigenSolution s = solve_eigen(p.K, p.M, block_request(15, block));
        REQUIRE(s.eigenvalues.size() == 15);
        for (int k = 0; k < 15; ++k) CHECK(s.eigenvalues(k) == Approx(exact(k)).epsilon(test::eigenvalue_tolerance()));
        CHECK(m_orthonormality_error(s.vectors, p.M) < 1e-10);
        CHECK(s.residuals.maxCoeff() < 1e-8);
        CHECK(s.method.find("block Lanczos") != std::string::npos);
        CHECK(s.block_solves >= 2);
        CHECK(s.operator_applications >= 15);
    }
}

TEST_CASE("block Lanczos agrees with the Spectra path (values and subspaces)", "[block-lanczos]") {
    const Pair p = random_pair(150, 11);  // n = 600
    const EigenSolution b = solve_eigen(p.K, p.M, block_request(20));
    EigenRequest r;
    r.count = 20;
    r.method = EigenRequest::Method::spectra_lanczos;
    const EigenSolution s = solve_eigen(p.K, p.M, r);
    CHECK(s.method == "Lanczos (Spectra)");
    for (int k = 0; k < 20; ++k) CHECK(b.eigenvalues(k) == Approx(s.eigenvalues(k)).epsilon(test::eigenvalue_agreement()));
    // Same modes: |x_b^T M x_s| = 1 for each (simple eigenvalues here).
    const Eigen::MatrixXd C = b.vectors.transpose() * (p.M * s.vectors);
    for (int k = 0; k < 20; ++k) CHECK(std::abs(C(k, k)) == Approx(1.0).epsilon(1e-8));
}

TEST_CASE("block Lanczos: repeated eigenvalues, multiplicity up to the block size and beyond", "[block-lanczos]") {
    // Three identical uncoupled copies of a random pair: every eigenvalue has multiplicity 3.
    // A block Krylov space holds only as many copies as it has start directions: with block 2
    // the third copy comes from the random block added when a cluster fills the start directions.
    const Pair one = random_pair(25, 5);  // 100 rows
    const int n1 = static_cast<int>(one.K.rows());
    std::vector<Eigen::Triplet<double>> tk, tm;
    for (int c = 0; c < 3; ++c)
        for (int col = 0; col < n1; ++col) {
            for (SparseMatrix::InnerIterator it(one.K, col); it; ++it)
                tk.emplace_back(c * n1 + it.row(), c * n1 + col, it.value());
            for (SparseMatrix::InnerIterator it(one.M, col); it; ++it)
                tm.emplace_back(c * n1 + it.row(), c * n1 + col, it.value());
        }
    SparseMatrix K(3 * n1, 3 * n1), M(3 * n1, 3 * n1);
    K.setFromTriplets(tk.begin(), tk.end());
    M.setFromTriplets(tm.begin(), tm.end());
    const Eigen::VectorXd single = dense_eigenvalues(one.K, one.M);
    {
        const BlockLanczosResult res = lanczos_on(K, M, 6, 2);
        REQUIRE(res.converged);
        CHECK(res.replaced_directions > 0);
        std::vector<double> got(res.eigenvalues.data(), res.eigenvalues.data() + 6);
        std::sort(got.begin(), got.end());
        for (int k = 0; k < 6; ++k) CHECK(got[k] == Approx(single(k / 3)).epsilon(test::eigenvalue_tolerance()));
        CHECK(m_orthonormality_error(res.vectors, M) < 1e-10);
    }
    for (int block : {4, 8}) {
        INFO("block size " << block);
        const EigenSolution s = solve_eigen(K, M, block_request(12, block));
        REQUIRE(s.eigenvalues.size() == 12);
        for (int k = 0; k < 12; ++k) CHECK(s.eigenvalues(k) == Approx(single(k / 3)).epsilon(test::eigenvalue_tolerance()));
        CHECK(m_orthonormality_error(s.vectors, M) < 1e-10);
    }
}

TEST_CASE("block Lanczos replaces the directions of an exhausted Krylov space by random vectors", "[block-lanczos]") {
    // K diagonal with two distinct values, each 200 times, M = I: a block Krylov space of block
    // size 4 is invariant after two blocks (4 directions per eigenspace), with only 4 of the 10
    // wanted eigenvalues (all 1). The dependent new block is replaced by random vectors, and a
    // converged cluster as large as the start directions gets another random block.
    const int n = 400;
    SparseMatrix K(n, n), M(n, n);
    std::vector<Eigen::Triplet<double>> tk, tm;
    for (int i = 0; i < n; ++i) tk.emplace_back(i, i, 1.0 + (i % 2)), tm.emplace_back(i, i, 1.0);
    K.setFromTriplets(tk.begin(), tk.end());
    M.setFromTriplets(tm.begin(), tm.end());
    const BlockLanczosResult res = lanczos_on(K, M, 10, 4);
    REQUIRE(res.converged);
    CHECK(res.replaced_directions > 0);
    REQUIRE(res.eigenvalues.size() == 10);
    for (int k = 0; k < 10; ++k) CHECK(res.eigenvalues(k) == Approx(1.0).epsilon(test::eigenvalue_tolerance()));
    CHECK(m_orthonormality_error(res.vectors, M) < 1e-12);
    // Through solve_eigen as well.
    const EigenSolution s = solve_eigen(K, M, block_request(10, 4));
    REQUIRE(s.eigenvalues.size() == 10);
    for (int k = 0; k < 10; ++k) CHECK(s.eigenvalues(k) == Approx(1.0).epsilon(test::eigenvalue_tolerance()));
}

TEST_CASE("block Lanczos: every mode below a maximum frequency, alone and with a count", "[block-lanczos]") {
    const Pair p = random_pair(100, 13);
    const Eigen::VectorXd exact = dense_eigenvalues(p.K, p.M);
    const double fmax = hz(0.5 * (exact(26) + exact(27)));  // 27 modes below
    EigenRequest r = block_request(0);
    r.max_frequency_hz = fmax;
    const EigenSolution s = solve_eigen(p.K, p.M, r);
    REQUIRE(s.eigenvalues.size() == 27);
    for (int k = 0; k < 27; ++k) CHECK(s.eigenvalues(k) == Approx(exact(k)).epsilon(test::eigenvalue_tolerance()));
    r.count = 5;
    CHECK(solve_eigen(p.K, p.M, r).eigenvalues.size() == 5);
    r.count = 40;
    CHECK(solve_eigen(p.K, p.M, r).eigenvalues.size() == 27);
}

TEST_CASE("block Lanczos: a shift inside the spectrum (LDL^T) gives the modes nearest it", "[block-lanczos]") {
    const Pair p = random_pair(100, 17);
    const Eigen::VectorXd exact = dense_eigenvalues(p.K, p.M);
    const double sigma = exact(30) + 0.4 * (exact(31) - exact(30));
    EigenRequest r = block_request(6);
    r.shift_hz = hz(sigma);
    const EigenSolution s = solve_eigen(p.K, p.M, r);
    std::vector<double> all(exact.data(), exact.data() + exact.size());
    std::sort(all.begin(), all.end(), [&](double x, double y) { return std::abs(x - sigma) < std::abs(y - sigma); });
    std::vector<double> expect(all.begin(), all.begin() + 6);
    std::sort(expect.begin(), expect.end());
    REQUIRE(s.eigenvalues.size() == 6);
    for (int k = 0; k < 6; ++k) CHECK(s.eigenvalues(k) == Approx(expect[k]).epsilon(test::eigenvalue_tolerance()));
    CHECK(m_orthonormality_error(s.vectors, p.M) < 1e-10);
    CHECK(s.shift == Approx(sigma).epsilon(1e-12));
}

TEST_CASE("solve_eigen reuses a factorization made by the caller", "[block-lanczos]") {
    const Pair p = random_pair(100, 19);
    const CholmodSolver factor(p.K);
    EigenRequest r;
    r.count = 8;
    const EigenSolution reused = solve_eigen(p.K, p.M, factor, 0.0, r);
    const EigenSolution own = solve_eigen(p.K, p.M, r);
    CHECK(reused.factorizations == 0);
    CHECK(own.factorizations == 1);
    for (int k = 0; k < 8; ++k) CHECK(reused.eigenvalues(k) == Approx(own.eigenvalues(k)).epsilon(test::eigenvalue_agreement()));
    // A factor of another matrix is caught by the residual check, not returned as an answer.
    const Pair other = random_pair(100, 23);
    const CholmodSolver wrong(other.K);
    try {
        const EigenSolution s = solve_eigen(p.K, p.M, wrong, 0.0, r);
        FAIL("expected SolverError, got " << s.method);
    } catch (const SolverError& e) {
        // Both methods were tried and both failures are named.
        const std::string what = e.what();
        CHECK(what.find("block Lanczos") != std::string::npos);
        CHECK(what.find("Spectra") != std::string::npos);
    }
    CHECK_THROWS_AS(solve_eigen(p.K, p.M, CholmodSolver(random_pair(25, 1).K), 0.0, r), InvalidParameter);
}

TEST_CASE("block Lanczos reports non-convergence; forced, solve_eigen throws", "[block-lanczos]") {
    const Pair p = random_pair(100, 29);
    const CholmodSolver solver(p.K);
    BlockLanczosRequest br;
    br.count = 10;
    br.block_size = 4;
    br.max_basis = 12;  // far too small for 10 converged pairs
    const BlockLanczosResult res = block_shift_invert_lanczos(
        [&](const Eigen::MatrixXd& B) { return solver.solve(B); },
        [&](const Eigen::MatrixXd& X) { return symmetric_product(p.M, X); }, static_cast<int>(p.K.rows()), br);
    CHECK_FALSE(res.converged);
    CHECK(res.failure.find("did not converge") != std::string::npos);

    // An unreachable tolerance with the block method forced: SolverError, no fallback.
    EigenRequest r;
    r.count = 10;
    r.tolerance = 1e-300;
    r.method = EigenRequest::Method::block_lanczos;
    CHECK_THROWS_AS(solve_eigen(p.K, p.M, r), SolverError);
}

TEST_CASE("block Lanczos rejects bad requests and stops when the progress callback asks", "[block-lanczos]") {
    const Pair p = random_pair(100, 31);
    auto id = [](const Eigen::MatrixXd& X) { return X; };
    BlockLanczosRequest r;
    CHECK_THROWS_AS(block_shift_invert_lanczos(id, id, 400, r), InvalidParameter);  // no count, no maximum
    r.count = 5;
    r.block_size = 0;
    CHECK_THROWS_AS(block_shift_invert_lanczos(id, id, 400, r), InvalidParameter);
    r.block_size = 4;
    r.tolerance = 0.0;
    CHECK_THROWS_AS(block_shift_invert_lanczos(id, id, 400, r), InvalidParameter);
    EigenRequest e = block_request(5);
    e.block_size = -1;
    CHECK_THROWS_AS(solve_eigen(p.K, p.M, e), InvalidParameter);
    e.block_size = 4;
    auto stop_in_lanczos = [](double, const std::string& stage) { return stage.find("Lanczos") == std::string::npos; };
    CHECK_THROWS_AS(solve_eigen(p.K, p.M, e, stop_in_lanczos), Cancelled);
}
