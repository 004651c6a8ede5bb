// Two-domain LL^T (CholmodSolver::Domains) against the whole factorization and closed forms, on
// a long strip (a tube-like graph, as the wire of a spring) with 3 coupled DOFs per node.
#include <catch2/catch.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "linalg/blas_products.hpp"
#include "linalg/supernodal_solve.hpp"
#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"
#include "tolerances.hpp"

using namespace coilspring;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kCoupling[3][3] = {{4, 1, 1}, {1, 4, 1}, {1, 1, 4}};  // SPD, eigenvalues 6, 3, 3

// kron(Dirichlet 5-point Laplacian on an nx x ny grid, kCoupling), full storage. Its
// eigenvalues are (4 sin^2(i pi / 2(nx+1)) + 4 sin^2(j pi / 2(ny+1))) * {6, 3, 3}.
SparseMatrix strip(int nx, int ny) {
    std::vector<Eigen::Triplet<double>> t;
    auto id = [ny](int i, int j) { return i * ny + j; };
    auto add = [&](int p, int q, double v) {
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) t.emplace_back(3 * p + a, 3 * q + b, v * kCoupling[a][b]);
    };
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) {
            add(id(i, j), id(i, j), 4.0);
            if (i > 0) add(id(i, j), id(i - 1, j), -1.0);
            if (i + 1 < nx) add(id(i, j), id(i + 1, j), -1.0);
            if (j > 0) add(id(i, j), id(i, j - 1), -1.0);
            if (j + 1 < ny) add(id(i, j), id(i, j + 1), -1.0);
        }
    SparseMatrix A(3 * nx * ny, 3 * nx * ny);
    A.setFromTriplets(t.begin(), t.end());
    return A;
}

std::vector<double> strip_eigenvalues(int nx, int ny) {
    std::vector<double> v;
    for (int i = 1; i <= nx; ++i)
        for (int j = 1; j <= ny; ++j) {
            const double a = std::sin(i * kPi / (2.0 * (nx + 1))), b = std::sin(j * kPi / (2.0 * (ny + 1)));
            const double l = 4 * a * a + 4 * b * b;
            v.insert(v.end(), {6 * l, 3 * l, 3 * l});
        }
    std::sort(v.begin(), v.end());
    return v;
}

SparseMatrix identity(Eigen::Index n) {
    SparseMatrix I(n, n);
    I.setIdentity();
    return I;
}

// OpenBLAS's thread count (0 without OpenBLAS), and a way to set it: the tests that check it is
// restored start from a known count of 2, whatever earlier tests left.
void* openblas_scope() {
    void* lib = dlopen("libopenblas.so.0", RTLD_LAZY | RTLD_NOLOAD);
    return lib ? lib : RTLD_DEFAULT;
}

int openblas_threads() {
    auto get = reinterpret_cast<int (*)()>(dlsym(openblas_scope(), "openblas_get_num_threads"));
    return get ? get() : 0;
}

int start_with_two_openblas_threads() {
    auto set = reinterpret_cast<void (*)(int)>(dlsym(openblas_scope(), "openblas_set_num_threads"));
    if (set) set(2);
    return openblas_threads();
}

using Domains = CholmodSolver::Domains;
using Kind = CholmodSolver::Kind;
using Ordering = CholmodSolver::Ordering;
}  // namespace

TEST_CASE("Two-domain LL^T solves as the whole factorization does, for both orderings and storages", "[sparse][two-domain]") {
    const SparseMatrix A = strip(400, 5);  // 6000 rows; separator: one grid column, 15 rows
    const SparseMatrix lower = A.triangularView<Eigen::Lower>();
    const int n = static_cast<int>(A.rows());
    Eigen::MatrixXd X_true(n, 11);  // a block of 8 and a zero-padded one of 3
    for (int j = 0; j < 11; ++j)
        X_true.col(j) = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0).array().sin() * (j + 1) + j;
    const Eigen::MatrixXd B = A * X_true;
    const std::vector<double> spectrum = strip_eigenvalues(400, 5);
    const double tol = test::direct_solve_tolerance(spectrum.back() / spectrum.front());
    const int blas_threads = start_with_two_openblas_threads();
    for (Ordering ordering : {Ordering::amd, Ordering::metis})
        for (const SparseMatrix* stored : {&A, &lower}) {
            const CholmodSolver split(*stored, Kind::llt, ordering, Domains::two);
            const CholmodSolver whole(*stored, Kind::llt, ordering, Domains::one);
            REQUIRE(split.domains() == 2);
            CHECK(whole.domains() == 1);
            CHECK(split.ordering() == ordering);
            const Eigen::MatrixXd X = split.solve(B);
            CHECK((X - X_true).norm() < tol * X_true.norm());
            CHECK((X - whole.solve(B)).norm() < 2 * tol * X_true.norm());  // both within tol of X_true
            const Eigen::VectorXd x = split.solve(Eigen::VectorXd(B.col(3)));
            CHECK((x - X_true.col(3)).norm() < tol * X_true.col(3).norm());
            // Same fill as the whole factor, to within the orderings' difference.
            CHECK(split.factor_nonzeros() > 0.5 * whole.factor_nonzeros());
            CHECK(split.factor_nonzeros() < 2.0 * whole.factor_nonzeros());
        }
    CHECK(openblas_threads() == blas_threads);  // OpenBLAS's thread count restored
}

TEST_CASE("Two-domain LL^T: shift-invert Lanczos finds the closed-form eigenvalues", "[sparse][two-domain]") {
    const int nx = 400, ny = 5;
    const SparseMatrix A = strip(nx, ny);
    const SparseMatrix I = identity(A.rows());
    const CholmodSolver split(A, Kind::llt, Ordering::automatic, Domains::two);
    REQUIRE(split.domains() == 2);
    EigenRequest r;
    r.count = 12;
    const EigenSolution s = solve_eigen(A, I, split, 0.0, r);
    const std::vector<double> expect = strip_eigenvalues(nx, ny);
    REQUIRE(s.eigenvalues.size() == 12);
    for (int k = 0; k < 12; ++k) CHECK(s.eigenvalues(k) == Approx(expect[k]).epsilon(test::eigenvalue_tolerance()));
    CHECK(s.residuals.maxCoeff() < 1e-8);
    CHECK_THAT(s.method, Catch::Contains("two-domain"));
}

TEST_CASE("Two-domain LL^T rejects a matrix that is not positive definite", "[sparse][two-domain]") {
    const int nx = 400, ny = 5;
    const SparseMatrix A = strip(nx, ny);
    const std::vector<double> eig = strip_eigenvalues(nx, ny);
    const SparseMatrix I = identity(A.rows());
    // Shift far inside the spectrum: a subdomain's own block is indefinite.
    CHECK_THROWS_AS(CholmodSolver(SparseMatrix(A - eig[200] * I), Kind::llt, Ordering::amd, Domains::two), SolverError);
    // Shift just above the smallest (double) eigenvalue: both subdomain blocks, strips of half
    // the length, are still positive definite (their smallest eigenvalue is near eig[2]), only
    // the separator's Schur complement is not.
    const double sigma = 0.5 * (eig[1] + eig[2]);
    try {
        CholmodSolver(SparseMatrix(A - sigma * I), Kind::llt, Ordering::amd, Domains::two);
        FAIL("an indefinite matrix was factorized");
    } catch (const SolverError& e) {
        CHECK_THAT(e.what(), Catch::Contains("not positive definite") && Catch::Contains("Schur complement"));
    }
}

TEST_CASE("Two-domain LL^T on a caller's partition; one that does not separate is rejected", "[sparse][two-domain]") {
    const int nx = 400, ny = 5;
    const SparseMatrix A = strip(nx, ny);
    // Grid column 150 (3 DOFs per node, nodes numbered i * ny + j) separates columns < 150 from > 150.
    std::vector<int> part(A.rows());
    for (int k = 0; k < A.rows(); ++k) {
        const int column = k / (3 * ny);
        part[k] = column < 150 ? 0 : column == 150 ? 2 : 1;
    }
    const CholmodSolver split(A, Kind::llt, Ordering::amd, Domains::two, part);
    REQUIRE(split.domains() == 2);
    const Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(A.rows(), 1.0, -1.0).array().cos();
    CHECK((split.solve(Eigen::VectorXd(A * x_true)) - x_true).norm() < 1e-10 * x_true.norm());
    // Column 150 moved to side 1: columns 149 and 150 are then coupled across the sides.
    std::vector<int> leaky = part;
    for (int& p : leaky) p = p == 2 ? 1 : p;
    CHECK_THROWS_AS(CholmodSolver(A, Kind::llt, Ordering::amd, Domains::two, leaky), InvalidParameter);
    CHECK_THROWS_AS(CholmodSolver(A, Kind::llt, Ordering::amd, Domains::two, std::vector<int>(10, 0)), InvalidParameter);
    CHECK_THROWS_AS(CholmodSolver(A, Kind::llt, Ordering::amd, Domains::one, std::vector<int>(10, 0)), InvalidParameter);
    std::vector<int> bad = part;
    bad[7] = 3;
    CHECK_THROWS_AS(CholmodSolver(A, Kind::llt, Ordering::amd, Domains::two, bad), InvalidParameter);
}

TEST_CASE("Two-domain LL^T falls back to the whole factorization when the separator is large", "[sparse][two-domain]") {
    // A square grid: its separator (one grid line, 1/12 of the rows) exceeds the limit.
    const SparseMatrix A = strip(12, 12);
    const CholmodSolver solver(A, Kind::llt, Ordering::amd, Domains::two);
    CHECK(solver.domains() == 1);
    const Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(A.rows(), 0.0, 1.0);
    CHECK((solver.solve(Eigen::VectorXd(A * x_true)) - x_true).norm() < 1e-10 * x_true.norm());
    // LDL^T is always whole; automatic does not split below kTwoDomainMinRows.
    CHECK(CholmodSolver(strip(400, 5), Kind::ldlt, Ordering::amd, Domains::two).domains() == 1);
    CHECK(CholmodSolver(strip(400, 5)).domains() == 1);
}

TEST_CASE("Two-domain LL^T inside a caller's parallel region runs its domains serially", "[sparse][two-domain]") {
    const SparseMatrix A = strip(400, 5);
    const Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(A.rows(), -2.0, 3.0);
    const Eigen::VectorXd b = A * x_true;
    double error = -1.0;
    int domains = 0;
#pragma omp parallel num_threads(2)
    {
#pragma omp single
        {
            const CholmodSolver split(A, Kind::llt, Ordering::amd, Domains::two);
            domains = split.domains();
            error = (split.solve(b) - x_true).norm() / x_true.norm();
        }
    }
    CHECK(domains == 2);
    CHECK(error >= 0.0);
    CHECK(error < 1e-10);
}

TEST_CASE("BLAS products split their rows over two threads when BLAS is single-threaded", "[sparse][two-domain]") {
    const Eigen::MatrixXd A = Eigen::MatrixXd::Random(9001, 13), B = Eigen::MatrixXd::Random(9001, 5);
    const Eigen::MatrixXd S = Eigen::MatrixXd::Random(13, 5);
    Eigen::MatrixXd C = Eigen::MatrixXd::Random(9001, 5);
    const Eigen::MatrixXd C_expect = C - A * S;
    const int before = start_with_two_openblas_threads();
    {
        const blas::SingleThreadedBlas serial;
        if (before > 0) CHECK(openblas_threads() == 1);
        CHECK((blas::at_b(A, B) - A.transpose() * B).norm() < 1e-12 * (A.norm() * B.norm()));
        CHECK((blas::a_b(A, S) - A * S).norm() < 1e-12 * (A.norm() * S.norm()));
        blas::subtract_a_b(C, A, S);
        CHECK((C - C_expect).norm() < 1e-12 * C_expect.norm());
        CHECK_THROWS_AS(blas::a_b(A, B), InvalidParameter);  // 13 columns against 9001 rows: an error, not a crash
        CHECK_THROWS_AS(blas::at_b(A, S), InvalidParameter);
    }
    CHECK(openblas_threads() == before);
}

TEST_CASE("Two-domain LL^T: every solve-kernel instruction set the CPU has agrees with the portable one", "[sparse][two-domain]") {
    // COILSPRING_KERNELS picks the kernels for a whole run (ctest runs the solver tests with the
    // portable ones forced as well); here all of them run in one process, on the same factor.
    using supernodal::KernelIsa;
    const int nx = 400, ny = 5;
    const SparseMatrix A = strip(nx, ny);
    const std::vector<double> spectrum = strip_eigenvalues(nx, ny);
    const double tol = test::direct_solve_tolerance(spectrum.back() / spectrum.front());
    Eigen::MatrixXd X_true(A.rows(), 9);  // a block of 8 and a single vector
    for (int j = 0; j < 9; ++j) X_true.col(j) = Eigen::VectorXd::LinSpaced(A.rows(), -2.0, 2.0).array().cos() * (j + 1);
    const Eigen::MatrixXd B = A * X_true;
    const CholmodSolver split(A, Kind::llt, Ordering::automatic, Domains::two);
    REQUIRE(split.domains() == 2);
    const SparseMatrix I = identity(A.rows());
    EigenRequest r;
    r.count = 8;
    const KernelIsa initial = supernodal::kernel_isa();
    REQUIRE(supernodal::select_kernel_isa(KernelIsa::portable));
    const Eigen::MatrixXd X_portable = split.solve(B);
    const EigenSolution e_portable = solve_eigen(A, I, split, 0.0, r);
    int variants = 0;
    for (KernelIsa isa : {KernelIsa::avx2, KernelIsa::avx512}) {
        if (!supernodal::select_kernel_isa(isa)) continue;  // the CPU lacks it
        ++variants;
        INFO("kernels " << supernodal::kernel_isa_name(isa));
        const Eigen::MatrixXd X = split.solve(B);
        CHECK((X - X_true).norm() < tol * X_true.norm());
        CHECK((X - X_portable).norm() < 2 * tol * X_true.norm());
        const EigenSolution e = solve_eigen(A, I, split, 0.0, r);
        REQUIRE(e.eigenvalues.size() == 8);
        for (int k = 0; k < 8; ++k) CHECK(e.eigenvalues(k) == Approx(e_portable.eigenvalues(k)).epsilon(test::eigenvalue_agreement()));
    }
    supernodal::select_kernel_isa(initial);
    CHECK((X_portable - X_true).norm() < tol * X_true.norm());
    WARN("vector kernel variants compared with the portable ones on this CPU: " << variants);
}
