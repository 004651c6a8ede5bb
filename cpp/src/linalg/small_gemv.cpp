#include "linalg/small_gemv.hpp"

#include "linalg/supernodal_solve.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define COILSPRING_HAVE_AVX2_GEMV 1
#else
#define COILSPRING_HAVE_AVX2_GEMV 0
#endif

namespace coilspring::small {
namespace {

// V doubles as one native vector (GCC/Clang vector extension), loaded and stored unaligned.
template <int V>
struct Vec {
    typedef double type __attribute__((vector_size(V * sizeof(double))));
    typedef double unaligned __attribute__((vector_size(V * sizeof(double)), aligned(alignof(double)), may_alias));
};

// Rows in blocks of 4 V whose sums stay in four registers over all columns, then blocks of V
// rows, then single rows: one pass over A, y stored once.
template <int V>
__attribute__((always_inline)) inline void gemv_rows(const double* A, long rows, long cols, long lda, const double* x,
                                                     double* y) {
    using v = typename Vec<V>::type;
    using u = typename Vec<V>::unaligned;
    long i = 0;
    for (; i + 4 * V <= rows; i += 4 * V) {
        v acc0 = {}, acc1 = {}, acc2 = {}, acc3 = {};
        for (long j = 0; j < cols; ++j) {
            const double* a = A + j * lda + i;
            const double xj = x[j];
            acc0 += *reinterpret_cast<const u*>(a) * xj;
            acc1 += *reinterpret_cast<const u*>(a + V) * xj;
            acc2 += *reinterpret_cast<const u*>(a + 2 * V) * xj;
            acc3 += *reinterpret_cast<const u*>(a + 3 * V) * xj;
        }
        *reinterpret_cast<u*>(y + i) = acc0;
        *reinterpret_cast<u*>(y + i + V) = acc1;
        *reinterpret_cast<u*>(y + i + 2 * V) = acc2;
        *reinterpret_cast<u*>(y + i + 3 * V) = acc3;
    }
    for (; i + V <= rows; i += V) {
        v acc = {};
        for (long j = 0; j < cols; ++j) acc += *reinterpret_cast<const u*>(A + j * lda + i) * x[j];
        *reinterpret_cast<u*>(y + i) = acc;
    }
    for (; i < rows; ++i) {
        double acc = 0.0;
        for (long j = 0; j < cols; ++j) acc += A[j * lda + i] * x[j];
        y[i] = acc;
    }
}

void gemv_portable(const double* A, long rows, long cols, long lda, const double* x, double* y) {
    gemv_rows<2>(A, rows, cols, lda, x, y);
}

#if COILSPRING_HAVE_AVX2_GEMV
// The 4-wide vectors stay inside this function (never passed across an ABI boundary).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
__attribute__((target("avx2,fma"))) void gemv_avx2(const double* A, long rows, long cols, long lda, const double* x,
                                                     double* y) {
    gemv_rows<4>(A, rows, cols, lda, x, y);
}
#pragma GCC diagnostic pop
#endif

}  // namespace

void gemv(const Eigen::Ref<const Eigen::MatrixXd>& A, const double* x, double* y) {
#if COILSPRING_HAVE_AVX2_GEMV
    if (supernodal::kernel_isa() != supernodal::KernelIsa::portable)
        return gemv_avx2(A.data(), A.rows(), A.cols(), A.outerStride(), x, y);
#endif
    gemv_portable(A.data(), A.rows(), A.cols(), A.outerStride(), x, y);
}

void gemm(Eigen::Ref<Eigen::MatrixXd> C, const Eigen::Ref<const Eigen::MatrixXd>& A,
          const Eigen::Ref<const Eigen::MatrixXd>& B) {
    for (Eigen::Index j = 0; j < B.cols(); ++j) gemv(A, B.col(j).data(), C.col(j).data());
}

}  // namespace coilspring::small
