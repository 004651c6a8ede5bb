// The exact integrator's small matrix-vector product (small_gemv.hpp) against Eigen's, in every
// variant the CPU has, on the shapes that reach each of its row blocks and on strided blocks.
#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "linalg/small_gemv.hpp"
#include "linalg/supernodal_solve.hpp"

using coilspring::supernodal::KernelIsa;
namespace supernodal = coilspring::supernodal;

TEST_CASE("small gemv and gemv_add equal Eigen's product to the round-off of the sum", "[linalg][gemv]") {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const KernelIsa initial = supernodal::kernel_isa();
    int variants = 0;
    for (KernelIsa isa : {KernelIsa::portable, KernelIsa::avx2, KernelIsa::avx512}) {
        if (!supernodal::select_kernel_isa(isa)) continue;  // the CPU lacks it
        ++variants;
        INFO("kernels " << supernodal::kernel_isa_name(isa));
        for (int rows : {0, 1, 3, 4, 7, 8, 15, 16, 17, 31, 38, 40})
            for (int cols : {0, 1, 5, 36}) {
                // A block of a larger matrix: the leading dimension is not the row count.
                const Eigen::MatrixXd big = Eigen::MatrixXd::NullaryExpr(rows + 3, cols, [&] { return u(rng); });
                const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(cols, [&] { return u(rng); });
                const auto A = big.topRows(rows);
                Eigen::VectorXd y = Eigen::VectorXd::Constant(rows, std::nan(""));
                coilspring::small::gemv(A, x, y);
                const Eigen::VectorXd expected = A * x;
                // Two sums of the same cols products in other orders (and with or without FMA)
                // differ by at most 2 cols eps sum_j |a_ij x_j|.
                const Eigen::VectorXd bound =
                    2.0 * (cols + 1) * std::numeric_limits<double>::epsilon() * (A.cwiseAbs() * x.cwiseAbs());
                for (int i = 0; i < rows; ++i) {
                    INFO("rows " << rows << ", cols " << cols << ", row " << i);
                    CHECK(std::abs(y(i) - expected(i)) <= bound(i));
                }
                // gemv_add: the sums start from y (one more term in each).
                const Eigen::VectorXd y0 = Eigen::VectorXd::NullaryExpr(rows, [&] { return u(rng); });
                Eigen::VectorXd z = y0;
                coilspring::small::gemv_add(A, x.data(), z.data());
                const Eigen::VectorXd added = y0 + A * x;
                const Eigen::VectorXd add_bound =
                    2.0 * (cols + 2) * std::numeric_limits<double>::epsilon() * (A.cwiseAbs() * x.cwiseAbs() + y0.cwiseAbs());
                for (int i = 0; i < rows; ++i) {
                    INFO("gemv_add: rows " << rows << ", cols " << cols << ", row " << i);
                    CHECK(std::abs(z(i) - added(i)) <= add_bound(i));
                }
            }
    }
    supernodal::select_kernel_isa(initial);
    WARN("small gemv variants compared with Eigen's product on this CPU: " << variants);
}

TEST_CASE("small gemm equals Eigen's product column by column", "[linalg][gemv]") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int cols : {0, 1, 7, 40}) {
        const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(36, 18, [&] { return u(rng); });
        // B a corner of a larger matrix (its columns contiguous, outer stride 20), as the blocks use it.
        const Eigen::MatrixXd big = Eigen::MatrixXd::NullaryExpr(20, cols + 2, [&] { return u(rng); });
        const auto B = big.topLeftCorner(18, cols);
        Eigen::MatrixXd C = Eigen::MatrixXd::Constant(36, cols + 3, std::nan(""));
        coilspring::small::gemm(C.leftCols(cols), A, B);
        const Eigen::MatrixXd expected = A * B;
        const Eigen::MatrixXd bound = 2.0 * 19 * std::numeric_limits<double>::epsilon() * (A.cwiseAbs() * B.cwiseAbs());
        INFO("columns " << cols);
        CHECK(((C.leftCols(cols) - expected).cwiseAbs().array() <= bound.array()).all());
        CHECK(C.rightCols(3).array().isNaN().all());  // nothing written past the product
    }
}
