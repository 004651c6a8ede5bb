// CHOLMOD wrapper and shift-invert Lanczos against matrices whose eigenvalues are known in closed form.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"
#include "tolerances.hpp"

using namespace coilspring;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Fixed-fixed bar of length 1 (E = A = rho = 1) with n_el linear elements, consistent mass:
// the discrete eigenvalues are lambda_k = (6/h^2) (1 - cos k pi h) / (2 + cos k pi h).
struct Bar {
    SparseMatrix K, M;
    int n;
    double h;
};

Bar fixed_fixed_bar(int n_el) {
    Bar b;
    b.n = n_el - 1;
    b.h = 1.0 / n_el;
    std::vector<Eigen::Triplet<double>> tk, tm;
    for (int e = 0; e < n_el; ++e) {
        const int dofs[2] = {e - 1, e};  // node e-1 .. e, interior numbering; -1 and n are fixed
        const double ke[2][2] = {{1 / b.h, -1 / b.h}, {-1 / b.h, 1 / b.h}};
        const double me[2][2] = {{b.h / 3, b.h / 6}, {b.h / 6, b.h / 3}};
        for (int a = 0; a < 2; ++a)
            for (int c = 0; c < 2; ++c)
                if (dofs[a] >= 0 && dofs[a] < b.n && dofs[c] >= 0 && dofs[c] < b.n) {
                    tk.emplace_back(dofs[a], dofs[c], ke[a][c]);
                    tm.emplace_back(dofs[a], dofs[c], me[a][c]);
                }
    }
    b.K.resize(b.n, b.n);
    b.M.resize(b.n, b.n);
    b.K.setFromTriplets(tk.begin(), tk.end());
    b.M.setFromTriplets(tm.begin(), tm.end());
    return b;
}

double bar_lambda(const Bar& b, int k) {
    const double c = std::cos(k * kPi * b.h);
    return 6.0 / (b.h * b.h) * (1 - c) / (2 + c);
}

// Dirichlet 5-point Laplacian on an N x N grid: lambda = 4 sin^2(i pi / 2(N+1)) + 4 sin^2(j pi / 2(N+1)),
// with repeated eigenvalues for i != j.
SparseMatrix laplacian_2d(int N) {
    std::vector<Eigen::Triplet<double>> t;
    auto id = [N](int i, int j) { return i * N + j; };
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            t.emplace_back(id(i, j), id(i, j), 4.0);
            if (i > 0) t.emplace_back(id(i, j), id(i - 1, j), -1.0);
            if (i + 1 < N) t.emplace_back(id(i, j), id(i + 1, j), -1.0);
            if (j > 0) t.emplace_back(id(i, j), id(i, j - 1), -1.0);
            if (j + 1 < N) t.emplace_back(id(i, j), id(i, j + 1), -1.0);
        }
    SparseMatrix A(N * N, N * N);
    A.setFromTriplets(t.begin(), t.end());
    return A;
}

std::vector<double> laplacian_2d_eigenvalues(int N) {
    std::vector<double> v;
    for (int i = 1; i <= N; ++i)
        for (int j = 1; j <= N; ++j) {
            const double a = std::sin(i * kPi / (2.0 * (N + 1))), b = std::sin(j * kPi / (2.0 * (N + 1)));
            v.push_back(4 * a * a + 4 * b * b);
        }
    std::sort(v.begin(), v.end());
    return v;
}

SparseMatrix identity(int n) {
    SparseMatrix I(n, n);
    I.setIdentity();
    return I;
}

double hz(double lambda) { return std::sqrt(lambda) / (2 * kPi); }

double max_m_orthonormality_error(const Eigen::MatrixXd& X, const SparseMatrix& M) {
    const Eigen::MatrixXd G = X.transpose() * (M * X);
    return (G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff();
}
}  // namespace

TEST_CASE("CholmodSolver LL^T solves an SPD system", "[sparse]") {
    const Bar b = fixed_fixed_bar(200);
    CholmodSolver solver(b.K);
    Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(b.n, 0.0, 1.0).array().sin();
    const Eigen::VectorXd rhs = b.K * x_true;
    const Eigen::VectorXd x = solver.solve(rhs);
    CHECK((x - x_true).norm() / x_true.norm() < 1e-10);
    Eigen::MatrixXd B(b.n, 3);
    B << rhs, 2 * rhs, -rhs;
    const Eigen::MatrixXd X = solver.solve(B);
    CHECK((X.col(1) - 2 * x_true).norm() / x_true.norm() < 1e-10);
    CHECK((X.col(2) + x_true).norm() / x_true.norm() < 1e-10);
    CHECK(solver.factor_nonzeros() >= b.n);
}

TEST_CASE("CholmodSolver reads only the lower triangle", "[sparse]") {
    const Bar b = fixed_fixed_bar(50);
    const SparseMatrix lower = b.K.triangularView<Eigen::Lower>();
    const Eigen::VectorXd rhs = Eigen::VectorXd::Ones(b.n);
    CHECK((CholmodSolver(lower).solve(rhs) - CholmodSolver(b.K).solve(rhs)).norm() < 1e-12 * b.n * b.n);
}

TEST_CASE("CholmodSolver LL^T rejects an indefinite matrix; LDL^T solves it and counts eigenvalues below", "[sparse]") {
    const Bar b = fixed_fixed_bar(100);
    // sigma between the 3rd and 4th eigenvalues: K - sigma M has exactly 3 negative eigenvalues.
    const double sigma = 0.5 * (bar_lambda(b, 3) + bar_lambda(b, 4));
    const SparseMatrix A = b.K - sigma * b.M;
    CHECK_THROWS_AS(CholmodSolver(A, CholmodSolver::Kind::llt), SolverError);
    CholmodSolver ldlt(A, CholmodSolver::Kind::ldlt);
    CHECK(ldlt.negative_pivots() == 3);
    const Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(b.n, -1.0, 2.0);
    CHECK((ldlt.solve(Eigen::VectorXd(A * x_true)) - x_true).norm() / x_true.norm() < 1e-9);
    CHECK_THROWS_AS(CholmodSolver(b.K).negative_pivots(), SolverError);
}

TEST_CASE("CholmodSolver: AMD and METIS (on the node graph) orderings give the same solution", "[sparse]") {
    // 3 DOFs per node with full 3x3 blocks (as in solid FE matrices): kron(Laplacian, B).
    const int N = 25;
    const SparseMatrix L = laplacian_2d(N);
    const double B[3][3] = {{4, 1, 1}, {1, 4, 1}, {1, 1, 4}};  // SPD
    std::vector<Eigen::Triplet<double>> t;
    for (int c = 0; c < L.outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(L, c); it; ++it)
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) t.emplace_back(3 * it.row() + a, 3 * c + b, it.value() * B[a][b]);
    SparseMatrix A(3 * N * N, 3 * N * N);
    A.setFromTriplets(t.begin(), t.end());
    const Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 1.0);
    const Eigen::VectorXd rhs = A * x_true;
    const CholmodSolver amd(A, CholmodSolver::Kind::llt, CholmodSolver::Ordering::amd);
    const CholmodSolver metis(A, CholmodSolver::Kind::llt, CholmodSolver::Ordering::metis);
    const CholmodSolver automatic(A);
    CHECK(amd.ordering() == CholmodSolver::Ordering::amd);
    CHECK(metis.ordering() == CholmodSolver::Ordering::metis);
    CHECK(automatic.ordering() == CholmodSolver::Ordering::amd);  // below kMetisMinRows
    CHECK((amd.solve(rhs) - x_true).norm() < 1e-10 * x_true.norm());
    CHECK((metis.solve(rhs) - x_true).norm() < 1e-10 * x_true.norm());
    // LDL^T with METIS: the inertia is the closed-form count (eigenvalues of kron(L, B) are
    // lambda_L * {6, 3, 3}), whatever the ordering.
    const double sigma = 6.1234;
    int below = 0;
    for (double l : laplacian_2d_eigenvalues(N)) below += (6 * l < sigma) + 2 * (3 * l < sigma);
    const SparseMatrix shifted = A - sigma * identity(static_cast<int>(A.rows()));
    CHECK(CholmodSolver(shifted, CholmodSolver::Kind::ldlt, CholmodSolver::Ordering::metis).negative_pivots() == below);
    CHECK(CholmodSolver(shifted, CholmodSolver::Kind::ldlt, CholmodSolver::Ordering::amd).negative_pivots() == below);
}

TEST_CASE("CholmodSolver rejects bad input", "[sparse]") {
    SparseMatrix rect(3, 4);
    CHECK_THROWS_AS(CholmodSolver(rect), InvalidParameter);
    SparseMatrix I = identity(4);
    I.coeffRef(1, 1) = NAN;
    CHECK_THROWS_AS(CholmodSolver(I), InvalidParameter);
    CholmodSolver ok(identity(4));
    CHECK_THROWS_AS(ok.solve(Eigen::VectorXd(Eigen::VectorXd::Ones(3))), InvalidParameter);
}

TEST_CASE("solve_eigen: first modes of a consistent-mass bar match the discrete closed form", "[sparse]") {
    const Bar b = fixed_fixed_bar(400);
    EigenRequest r;
    r.count = 10;
    const EigenSolution s = solve_eigen(b.K, b.M, r);
    REQUIRE(s.frequencies_hz.size() == 10);
    for (int k = 1; k <= 10; ++k) CHECK(s.eigenvalues(k - 1) == Approx(bar_lambda(b, k)).epsilon(test::eigenvalue_tolerance()));
    for (int k = 1; k <= 10; ++k) CHECK(s.frequencies_hz(k - 1) == Approx(hz(bar_lambda(b, k))).epsilon(test::frequency_tolerance()));
    CHECK(max_m_orthonormality_error(s.vectors, b.M) < 1e-10);
    CHECK(s.residuals.maxCoeff() < 1e-9);
    CHECK(s.shift == 0.0);
}

TEST_CASE("solve_eigen: repeated eigenvalues (2D Laplacian) come out complete and M-orthonormal", "[sparse]") {
    const int N = 30;
    const SparseMatrix A = laplacian_2d(N);
    const SparseMatrix I = identity(N * N);
    const auto exact = laplacian_2d_eigenvalues(N);
    EigenRequest r;
    r.count = 12;
    const EigenSolution s = solve_eigen(A, I, r);
    for (int k = 0; k < 12; ++k) CHECK(s.eigenvalues(k) == Approx(exact[k]).epsilon(test::eigenvalue_tolerance()));
    CHECK(max_m_orthonormality_error(s.vectors, I) < 1e-10);
}

TEST_CASE("solve_eigen: every mode below a maximum frequency", "[sparse]") {
    const Bar b = fixed_fixed_bar(300);
    // 25.5 modes' worth: the first 25 lie below (eigenvalues grow ~ (k pi)^2).
    const double fmax = hz(0.5 * (bar_lambda(b, 25) + bar_lambda(b, 26)));
    EigenRequest r;
    r.max_frequency_hz = fmax;
    const EigenSolution s = solve_eigen(b.K, b.M, r);
    REQUIRE(s.frequencies_hz.size() == 25);
    CHECK(s.eigenvalues(24) == Approx(bar_lambda(b, 25)).epsilon(test::eigenvalue_tolerance()));
    // Both given: the smaller set.
    r.count = 5;
    CHECK(solve_eigen(b.K, b.M, r).frequencies_hz.size() == 5);
    r.count = 40;
    CHECK(solve_eigen(b.K, b.M, r).frequencies_hz.size() == 25);
}

TEST_CASE("solve_eigen: a shift inside the spectrum returns the modes nearest to it (LDL^T)", "[sparse]") {
    const Bar b = fixed_fixed_bar(300);
    EigenRequest r;
    r.count = 4;
    const double sigma = bar_lambda(b, 20) + 0.3 * (bar_lambda(b, 21) - bar_lambda(b, 20));
    r.shift_hz = hz(sigma);
    const EigenSolution s = solve_eigen(b.K, b.M, r);
    // The 4 eigenvalues nearest sigma, ascending.
    std::vector<double> all;
    for (int k = 1; k <= b.n; ++k) all.push_back(bar_lambda(b, k));
    std::sort(all.begin(), all.end(), [&](double x, double y) { return std::abs(x - sigma) < std::abs(y - sigma); });
    std::vector<double> expect(all.begin(), all.begin() + 4);
    std::sort(expect.begin(), expect.end());
    for (int k = 0; k < 4; ++k) CHECK(s.eigenvalues(k) == Approx(expect[k]).epsilon(test::eigenvalue_tolerance()));
    CHECK(max_m_orthonormality_error(s.vectors, b.M) < 1e-9);
}

TEST_CASE("solve_eigen: a free body (singular K) gets an automatic negative shift", "[sparse]") {
    // Free-free bar: K singular with one rigid mode at 0; the elastic ones are lambda_k of a
    // fixed-fixed bar with the same element size.
    const int n_el = 100;
    const double h = 1.0 / n_el;
    std::vector<Eigen::Triplet<double>> tk, tm;
    for (int e = 0; e < n_el; ++e)
        for (int a = 0; a < 2; ++a)
            for (int c = 0; c < 2; ++c) {
                tk.emplace_back(e + a, e + c, (a == c ? 1.0 : -1.0) / h);
                tm.emplace_back(e + a, e + c, (a == c ? h / 3 : h / 6));
            }
    SparseMatrix K(n_el + 1, n_el + 1), M(n_el + 1, n_el + 1);
    K.setFromTriplets(tk.begin(), tk.end());
    M.setFromTriplets(tm.begin(), tm.end());
    EigenRequest r;
    r.count = 3;
    const EigenSolution s = solve_eigen(K, M, r);
    CHECK(s.shift < 0.0);
    CHECK(std::abs(s.eigenvalues(0)) < 1e-8);
    const Bar ref = fixed_fixed_bar(n_el);
    CHECK(s.eigenvalues(1) == Approx(bar_lambda(ref, 1)).epsilon(test::eigenvalue_tolerance()));
    CHECK(s.eigenvalues(2) == Approx(bar_lambda(ref, 2)).epsilon(test::eigenvalue_tolerance()));
}

TEST_CASE("solve_eigen rejects bad requests", "[sparse]") {
    const Bar b = fixed_fixed_bar(20);
    EigenRequest r;
    CHECK_THROWS_AS(solve_eigen(b.K, b.M, r), InvalidParameter);  // neither count nor fmax
    r.count = -1;
    CHECK_THROWS_AS(solve_eigen(b.K, b.M, r), InvalidParameter);
    r.count = 100;
    CHECK_THROWS_AS(solve_eigen(b.K, b.M, r), InvalidParameter);
    r.count = 2;
    r.max_frequency_hz = NAN;
    CHECK_THROWS_AS(solve_eigen(b.K, b.M, r), InvalidParameter);
    r.max_frequency_hz = 0.0;
    CHECK_THROWS_AS(solve_eigen(b.K, identity(5), r), InvalidParameter);
}

TEST_CASE("solve_eigen stops when the progress callback asks", "[sparse]") {
    const Bar b = fixed_fixed_bar(50);
    EigenRequest r;
    r.count = 3;
    CHECK_THROWS_AS(solve_eigen(b.K, b.M, r, [](double, const std::string&) { return false; }), Cancelled);
}
