#pragma once
// Tall dense products of the eigen solvers through BLAS dgemm (OpenBLAS at run time, the same
// library and threads CHOLMOD uses). Eigen's own products are parallelised with OpenMP; OpenMP
// threads running while OpenBLAS's threads still spin after a CHOLMOD call stalled each other
// (measured: a 60k x 96 x 16 product took 0.7-1.5 s instead of 10 ms), so the solver loops keep
// all threading inside OpenBLAS. Internal header.
#include <Eigen/Core>

namespace coilspring::blas {

using ConstRef = Eigen::Ref<const Eigen::MatrixXd>;

// A^T B
Eigen::MatrixXd at_b(const ConstRef& A, const ConstRef& B);
// A B
Eigen::MatrixXd a_b(const ConstRef& A, const ConstRef& B);
// C -= A B
void subtract_a_b(Eigen::Ref<Eigen::MatrixXd> C, const ConstRef& A, const ConstRef& B);
// C = A B into C's storage (one dgemm call; the exact integrator's block steps)
void multiply(Eigen::Ref<Eigen::MatrixXd> C, const ConstRef& A, const ConstRef& B);
// C = A^T B into C's storage
void multiply_at_b(Eigen::Ref<Eigen::MatrixXd> C, const ConstRef& A, const ConstRef& B);

// The solver loops take their threads from one pool only, while this lives: when OpenBLAS runs
// multi-threaded, Eigen's products (and symmetric_product, which follows Eigen::nbThreads())
// are made serial, for the stalls described above; when OpenBLAS is single-threaded (inside
// SingleThreadedBlas, as with a two-domain factor), Eigen keeps its OpenMP threads. Restored
// afterwards.
class OneThreadPool {
public:
    OneThreadPool();
    ~OneThreadPool();
    OneThreadPool(const OneThreadPool&) = delete;
    OneThreadPool& operator=(const OneThreadPool&) = delete;

private:
    int saved_ = 0;  // Eigen's thread count to restore; 0: nothing changed
};

// OpenBLAS single-threaded while it lives, restored afterwards: for BLAS calls made from
// several threads at once (the two-domain factorization), which would otherwise each start
// OpenBLAS's threads on the same two cores. A no-op for a BLAS without openblas_set_num_threads.
class SingleThreadedBlas {
public:
    SingleThreadedBlas();
    ~SingleThreadedBlas();
    SingleThreadedBlas(const SingleThreadedBlas&) = delete;
    SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

private:
    int saved_ = 0;  // 0: nothing to restore
};

}  // namespace coilspring::blas
