#pragma once
// y = A x for the small dense column-major matrices of the exact integrator's inner loops (a
// contact state's gap rows, bounds, modal coordinates: tens of rows and columns, called once or
// more per step). Eigen's product is built for the baseline x86-64 (SSE2) like the rest of the
// library; this one is also compiled for AVX2 with FMA and picks its variant with the sparse
// solve kernels' instruction set (supernodal::kernel_isa(): the CPU's best, or
// COILSPRING_KERNELS=portable for the baseline). The variants round differently (FMA), so a
// result agrees with Eigen's to the round-off of the sum, not bit for bit. Internal header.
#include <Eigen/Core>

namespace coilspring::small {

// y (A.rows()) = A x. x and y must not overlap.
void gemv(const Eigen::Ref<const Eigen::MatrixXd>& A, const double* x, double* y);

// y (A.rows()) += A x, the sums started from y (accumulating column by column into memory
// would make every column wait for the last one's stores). x and y must not overlap.
void gemv_add(const Eigen::Ref<const Eigen::MatrixXd>& A, const double* x, double* y);

inline void gemv(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& x,
                 Eigen::Ref<Eigen::VectorXd> y) {
    gemv(A, x.data(), y.data());
}

// C = A B column by column (each column one gemv): the block steps' products, where B has
// few columns and a BLAS call's set-up (packing, zeroing C) costs as much as the product.
// B's and C's columns must be contiguous (inner stride 1); C must not overlap A or B.
void gemm(Eigen::Ref<Eigen::MatrixXd> C, const Eigen::Ref<const Eigen::MatrixXd>& A,
          const Eigen::Ref<const Eigen::MatrixXd>& B);

}  // namespace coilspring::small
