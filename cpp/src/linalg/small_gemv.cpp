#include "linalg/small_gemv.hpp"

#include "linalg/supernodal_solve.hpp"

namespace coilspring::small {
namespace {

// V doubles as one native vector (GCC/Clang vector extension), loaded and stored unaligned.
template <int V>
struct Vec {
    typedef double type __attribute__((vector_size(V * sizeof(double))));
    typedef double unaligned __attribute__((vector_size(V * sizeof(double)), aligned(alignof(double)), may_alias));
};

// Rows in blocks of 4 V whose sums stay in four registers over all columns, then one block of
// 2 V and one of V rows, then single rows: one pass over A, y stored once. With Add the sums
// start from y (y += A x, summed in the same order).
template <int V, bool Add>
__attribute__((always_inline)) inline void gemv_rows(const double* A, long rows, long cols, long lda, const double* x,
                                                     double* y) {
    using v = typename Vec<V>::type;
    using u = typename Vec<V>::unaligned;
    // The sums' start (by reference: a vector return value would cross an ABI boundary).
    const auto start = [&](v& acc, long i) __attribute__((always_inline)) {
        if constexpr (Add) acc = *reinterpret_cast<const u*>(y + i);
        else acc = v{};
    };
    long i = 0;
    for (; i + 4 * V <= rows; i += 4 * V) {
        v acc0, acc1, acc2, acc3;
        start(acc0, i), start(acc1, i + V), start(acc2, i + 2 * V), start(acc3, i + 3 * V);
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
    if (i + 2 * V <= rows) {
        v acc0, acc1;
        start(acc0, i), start(acc1, i + V);
        for (long j = 0; j < cols; ++j) {
            const double* a = A + j * lda + i;
            const double xj = x[j];
            acc0 += *reinterpret_cast<const u*>(a) * xj;
            acc1 += *reinterpret_cast<const u*>(a + V) * xj;
        }
        *reinterpret_cast<u*>(y + i) = acc0;
        *reinterpret_cast<u*>(y + i + V) = acc1;
        i += 2 * V;
    }
    if (i + V <= rows) {
        v acc;
        start(acc, i);
        for (long j = 0; j < cols; ++j) acc += *reinterpret_cast<const u*>(A + j * lda + i) * x[j];
        *reinterpret_cast<u*>(y + i) = acc;
        i += V;
    }
    // The last 1 .. V-1 rows as the block of the last V rows: the rows it computes again come out
    // bit for bit the same (the same sum in the same order), so storing them again is harmless;
    // not with Add, which would add y twice.
    if constexpr (!Add) {
        if (i < rows && rows >= V) {
            i = rows - V;
            v acc = {};
            for (long j = 0; j < cols; ++j) acc += *reinterpret_cast<const u*>(A + j * lda + i) * x[j];
            *reinterpret_cast<u*>(y + i) = acc;
            i = rows;
        }
    }
    for (; i < rows; ++i) {
        double acc = Add ? y[i] : 0.0;
        for (long j = 0; j < cols; ++j) acc += A[j * lda + i] * x[j];
        y[i] = acc;
    }
}

template <bool Add>
void gemv_portable(const double* A, long rows, long cols, long lda, const double* x, double* y) {
    gemv_rows<2, Add>(A, rows, cols, lda, x, y);
}

#if COILSPRING_HAVE_VECTOR_VARIANTS
// The 4-wide vectors stay inside this function (never passed across an ABI boundary).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
template <bool Add>
__attribute__((target("avx2,fma"))) void gemv_avx2(const double* A, long rows, long cols, long lda, const double* x,
                                                     double* y) {
    gemv_rows<4, Add>(A, rows, cols, lda, x, y);
}
#pragma GCC diagnostic pop
#endif

template <bool Add>
void dispatch(const Eigen::Ref<const Eigen::MatrixXd>& A, const double* x, double* y) {
#if COILSPRING_HAVE_VECTOR_VARIANTS
    if (supernodal::avx2_variants())
        return gemv_avx2<Add>(A.data(), A.rows(), A.cols(), A.outerStride(), x, y);
#endif
    gemv_portable<Add>(A.data(), A.rows(), A.cols(), A.outerStride(), x, y);
}

}  // namespace

void gemv(const Eigen::Ref<const Eigen::MatrixXd>& A, const double* x, double* y) { dispatch<false>(A, x, y); }

void gemv_add(const Eigen::Ref<const Eigen::MatrixXd>& A, const double* x, double* y) { dispatch<true>(A, x, y); }

void gemm(Eigen::Ref<Eigen::MatrixXd> C, const Eigen::Ref<const Eigen::MatrixXd>& A,
          const Eigen::Ref<const Eigen::MatrixXd>& B) {
    for (Eigen::Index j = 0; j < B.cols(); ++j) gemv(A, B.col(j).data(), C.col(j).data());
}

}  // namespace coilspring::small
