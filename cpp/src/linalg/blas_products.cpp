#include "linalg/blas_products.hpp"

#include <dlfcn.h>

#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "coilspring/common/errors.hpp"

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

// OpenBLAS's thread controls, looked up at run time: the BLAS is chosen by the system
// (Debian's alternatives), and under Python our module's libraries are not in the global
// symbol scope, so the library is found by its soname.
struct OpenBlasThreads {
    void (*set)(int) = nullptr;
    int (*get)() = nullptr;
    OpenBlasThreads() {
        void* lib = dlopen("libopenblas.so.0", RTLD_LAZY | RTLD_NOLOAD);
        void* scope = lib ? lib : RTLD_DEFAULT;
        set = reinterpret_cast<void (*)(int)>(dlsym(scope, "openblas_set_num_threads"));
        get = reinterpret_cast<int (*)()>(dlsym(scope, "openblas_get_num_threads"));
        if (!set || !get) set = nullptr, get = nullptr;
    }
};

const OpenBlasThreads& openblas_threads() {
    static const OpenBlasThreads threads;
    return threads;
}

// Two row halves on two OpenMP threads, when OpenBLAS runs on one thread (inside
// SingleThreadedBlas, or OPENBLAS_NUM_THREADS=1) and the operands are tall. Operands whose sizes
// do not match are not split, so that gemm's error is thrown outside a parallel region.
constexpr Eigen::Index kMinRowsToSplit = 4096;

bool split_rows(Eigen::Index rows, bool sizes_match) {
#ifdef _OPENMP
    if (!sizes_match || rows < kMinRowsToSplit || omp_in_parallel() || omp_get_max_threads() < 2) return false;
    const OpenBlasThreads& t = openblas_threads();
    return t.get && t.get() == 1;
#else
    return false;
#endif
}

// The rows [begin, end) of half h of `rows`.
std::pair<Eigen::Index, Eigen::Index> half_rows(Eigen::Index rows, int h) {
    const Eigen::Index mid = rows / 2;
    return h == 0 ? std::make_pair(Eigen::Index(0), mid) : std::make_pair(mid, rows);
}

// C = alpha A B + beta C, on the two row halves at once where split_rows allows.
void gemm_by_rows(const ConstRef& A, const ConstRef& B, double alpha, double beta, Eigen::Ref<Eigen::MatrixXd> C) {
    if (!split_rows(A.rows(), C.rows() == A.rows() && C.cols() == B.cols() && A.cols() == B.rows())) {
        gemm(false, A, B, alpha, beta, C);
        return;
    }
#pragma omp parallel for num_threads(2) schedule(static, 1)
    for (int h = 0; h < 2; ++h) {
        const auto [begin, end] = half_rows(A.rows(), h);
        gemm(false, A.middleRows(begin, end - begin), B, alpha, beta, C.middleRows(begin, end - begin));
    }
}

}  // namespace

OneThreadPool::OneThreadPool() {
    const OpenBlasThreads& t = openblas_threads();
    if (t.get && t.get() == 1) return;  // OpenMP's pool (an unknown BLAS may be threaded: serial)
    saved_ = Eigen::nbThreads();
    Eigen::setNbThreads(1);
}

OneThreadPool::~OneThreadPool() {
    if (saved_ > 0) Eigen::setNbThreads(saved_);
}

SingleThreadedBlas::SingleThreadedBlas() {
    const OpenBlasThreads& t = openblas_threads();
    if (!t.set) return;
    saved_ = t.get();
    if (saved_ > 1) t.set(1);
    else saved_ = 0;
}

SingleThreadedBlas::~SingleThreadedBlas() {
    if (saved_ > 0) openblas_threads().set(saved_);
}

Eigen::MatrixXd at_b(const ConstRef& A, const ConstRef& B) {
    Eigen::MatrixXd C(A.cols(), B.cols());
    if (!split_rows(A.rows(), A.rows() == B.rows())) {
        gemm(true, A, B, 1.0, 0.0, C);
        return C;
    }
    Eigen::MatrixXd second(A.cols(), B.cols());
#pragma omp parallel for num_threads(2) schedule(static, 1)
    for (int h = 0; h < 2; ++h) {
        const auto [begin, end] = half_rows(A.rows(), h);
        gemm(true, A.middleRows(begin, end - begin), B.middleRows(begin, end - begin), 1.0, 0.0, h == 0 ? C : second);
    }
    C += second;
    return C;
}

Eigen::MatrixXd a_b(const ConstRef& A, const ConstRef& B) {
    Eigen::MatrixXd C(A.rows(), B.cols());
    gemm_by_rows(A, B, 1.0, 0.0, C);
    return C;
}

void subtract_a_b(Eigen::Ref<Eigen::MatrixXd> C, const ConstRef& A, const ConstRef& B) {
    gemm_by_rows(A, B, -1.0, 1.0, C);
}

void multiply(Eigen::Ref<Eigen::MatrixXd> C, const ConstRef& A, const ConstRef& B) { gemm(false, A, B, 1.0, 0.0, C); }
void multiply_at_b(Eigen::Ref<Eigen::MatrixXd> C, const ConstRef& A, const ConstRef& B) {
    gemm(true, A, B, 1.0, 0.0, C);
}

}  // namespace coilspring::blas
