#include "blas_products.hpp"

#include <string>

#include "coilspring/errors.hpp"

extern "C" void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                       const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
                       const double* beta, double* c, const int* ldc);

namespace coilspring::blas {
namespace {

// C = alpha op(A) op(B) + beta C, column-major with the strides of the Eigen references.
void gemm(bool transpose_a, const ConstRef& A, const ConstRef& B, double alpha, double beta,
          Eigen::Ref<Eigen::MatrixXd> C) {
    const int m = static_cast<int>(C.rows()), n = static_cast<int>(C.cols());
    const int k = static_cast<int>(transpose_a ? A.rows() : A.cols());
    if ((transpose_a ? A.cols() : A.rows()) != m || B.rows() != k || B.cols() != n)
        throw InvalidParameter("gemm", "operand sizes do not match");
    if (m == 0 || n == 0) return;
    if (k == 0) {
        if (beta == 0.0) C.setZero();
        else C *= beta;
        return;
    }
    const char ta = transpose_a ? 'T' : 'N', tb = 'N';
    const int lda = static_cast<int>(A.outerStride()), ldb = static_cast<int>(B.outerStride());
    const int ldc = static_cast<int>(C.outerStride());
    dgemm_(&ta, &tb, &m, &n, &k, &alpha, A.data(), &lda, B.data(), &ldb, &beta, C.data(), &ldc);
}

}  // namespace

Eigen::MatrixXd at_b(const ConstRef& A, const ConstRef& B) {
    Eigen::MatrixXd C(A.cols(), B.cols());
    gemm(true, A, B, 1.0, 0.0, C);
    return C;
}

Eigen::MatrixXd a_b(const ConstRef& A, const ConstRef& B) {
    Eigen::MatrixXd C(A.rows(), B.cols());
    gemm(false, A, B, 1.0, 0.0, C);
    return C;
}

void subtract_a_b(Eigen::Ref<Eigen::MatrixXd> C, const ConstRef& A, const ConstRef& B) {
    gemm(false, A, B, -1.0, 1.0, C);
}

}  // namespace coilspring::blas
